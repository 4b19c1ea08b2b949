"""Reference shapes: each against its formula, its derivatives against the shape itself
(finite differences), and its initial derivatives (at rest at t = 0 unless stated)."""

import math

import numpy as np
import pytest

from ailc.core.errors import ScenarioError
from ailc.scenario import reference as R

SHAPES = {
    "sine": {"amplitude": 0.05, "period": 10.0, "ramp_tau": 1.0},
    "step": {"amplitude": 0.05, "start_s": 0.0, "rise_s": 2.0},
    "doublet": {"amplitude": 0.03, "start_s": 1.0, "width_s": 3.0, "rise_s": 1.0},
    "ramp_hold": {"amplitude": 0.05, "start_s": 0.0, "ramp_s": 6.0, "blend_s": 1.0},
    "sines": {
        "terms": [{"amplitude": 0.02, "period": 10.0}, {"amplitude": 0.01, "omega": 2.0}],
        "ramp_tau": 1.0,
    },
}


def _ref(shape, **extra):
    return R.from_config(R.validate("reference", {"shape": shape, **SHAPES[shape], **extra}))[0]


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_derivatives_are_the_shapes_and_it_starts_at_rest(shape):
    ref = _ref(shape)
    t = np.linspace(0.0, 15.0, 150_001)
    y, yd, ydd = ref.sample(t).T
    h = t[1] - t[0]
    assert np.allclose(np.gradient(y, h)[2:-2], yd[2:-2], atol=1e-6)
    # the third derivative jumps at a smoothstep's edges: the difference there is off by h y'''
    assert np.allclose(np.gradient(yd, h)[2:-2], ydd[2:-2], atol=1e-3)
    assert yd[0] == 0.0 and abs(ydd[0]) < 1e-12 and y[0] == 0.0


def test_shapes_reach_their_values():
    t = np.array([0.0, 1.0, 2.0, 50.0])
    step = _ref("step").sample(t)[:, 0]
    assert step[0] == 0.0 and step[1] == pytest.approx(0.025) and step[2] == step[3] == pytest.approx(0.05)
    d = _ref("doublet").sample(np.array([0.5, 3.0, 6.0, 10.5]))[:, 0]
    assert d[0] == 0.0 and d[1] == pytest.approx(0.03) and d[2] == pytest.approx(-0.03) and d[3] == 0.0
    r = _ref("ramp_hold").sample(np.array([3.0, 6.0 + 1.0, 30.0]))
    assert r[0, 1] == pytest.approx(0.05 / 6.0) and r[1, 0] == pytest.approx(0.05) and r[2, 1] == 0.0
    assert r[0, 0] == pytest.approx(0.05 / 6.0 * (3.0 - 0.5))  # the ramp, delayed half a blend
    s = R.SineReference(0.0, 0.05, 1.0, 0.0, 0.0).sample(np.array([math.pi / 2]))[0]
    assert s[0] == pytest.approx(0.05) and s[1] == pytest.approx(0.0, abs=1e-15)


def test_table_is_a_clamped_spline(tmp_path):
    f = tmp_path / "yr.csv"
    f.write_text("t, y_r\n0, 0\n2, 0.02\n4, 0.05\n6, 0.05\n")
    ref, initial = R.from_config(R.validate("reference", {"shape": "table", "file": "yr.csv"}, tmp_path))
    y = ref.sample(np.array([0.0, 2.0, 4.0, 6.0, 9.0]))
    assert not initial and np.allclose(y[:, 0], [0, 0.02, 0.05, 0.05, 0.05]) and abs(y[0, 1]) < 1e-15
    assert y[4, 1] == 0.0 and y[4, 2] == 0.0  # held after the table


@pytest.mark.parametrize(
    "raw, key",
    [
        ({"shape": "square"}, "reference.shape"),
        ({"shape": "step", "rise_s": 0}, "reference.rise_s"),
        ({"shape": "step", "omega": 1}, "reference.omega"),
        ({"shape": "ramp_hold", "ramp_s": 2, "blend_s": 1.5}, "reference.blend_s"),
        ({"shape": "doublet", "width_s": 1, "rise_s": 2}, "reference.rise_s"),
        ({"shape": "sines", "terms": []}, "reference.terms"),
        ({"shape": "sines", "terms": [{"omega": 1}]}, "reference.terms[0].amplitude"),
        ({"shape": "table"}, "reference.file"),
        ({"shape": "table", "file": "nope.csv"}, "reference.file"),
        ({"omega": 1, "period": 2}, "reference.period"),
    ],
)
def test_bad_references_name_the_key(raw, key, tmp_path):
    with pytest.raises(ScenarioError) as err:
        R.validate("reference", raw, tmp_path)
    assert err.value.key == key, str(err.value)


def test_a_scenario_flies_a_step(small):
    import copy

    from ailc.flying.campaign import run_campaign
    from ailc.scenario.file import parse_scenario

    raw = copy.deepcopy(small)
    raw.update(
        trials=2,
        time={"T": 2.0, "dt": 0.001},
        traces={"keep": []},
        reference={"shape": "step", "amplitude": 0.2, "rise_s": 1.0},
    )
    s = parse_scenario(raw)
    r = run_campaign(s)
    yr = r.traces[2]["yr"]
    assert r.success and yr[0] == 0.0 and yr[-1] == pytest.approx(0.2)
    assert "smoothed step of 0.2 rad" in s.reference.text()
