"""Disturbances on the reduced model: off changes nothing, on changes the flight, realisations
repeat or vary as asked, delays shift by exactly their samples, sizes are as stated."""

import copy
import math

import numpy as np
import pytest
import scipy.signal

from ailc.core.errors import ScenarioError
from ailc.flying.assembly import build_plant
from ailc.flying.campaign import run_campaign
from ailc.judging.verdicts import check_repetition
from ailc.plants import disturbances as dist
from ailc.plants.base import check_plant
from ailc.plants.disturbed import Disturbed
from ailc.plants.facts import PlantFacts
from ailc.plants.reduced import ReducedPlant
from ailc.scenario.file import parse_scenario


def _short(small, trials=3, **block):
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"] = trials, {"T": 1.0, "dt": 0.001}
    raw["traces"] = {"keep": list(range(1, trials + 1))}
    if block:
        raw["disturbances"] = block
    return parse_scenario(raw)


def _same(a, b):
    return (
        a.rows == b.rows
        and sorted(a.traces) == sorted(b.traces)
        and all(np.array_equal(a.traces[k].data, b.traces[k].data) for k in a.traces)
    )


PARTS_ON = {
    "gust": {"gust": {"sigma_mps": 2.0, "seed": 1}},
    "cosine_gust": {"cosine_gust": {"amplitude_mps": 4.0, "start_s": 0.2, "length_s": 0.3}},
    "sensor_noise": {"sensor": {"noise": [1e-4, 1e-4, 1e-4], "seed": 2}},
    "sensor_bias": {"sensor": {"bias": [1e-3, 0.0, 0.0]}},
    "sensor_quantum": {"sensor": {"quantum": [1e-3, 1e-3, 1e-3]}},
    "sensor_delay": {"sensor": {"delay_samples": 1}},
    "actuator_delay": {"actuator": {"delay_samples": 1}},
    "actuator_lag": {"actuator": {"lag_s": 0.002}},
    "actuator_gain": {"actuator": {"gain": 0.9}},
    "initial_error": {"initial_error": {"gamma_rad": 0.01, "seed": 3}},
}


def test_off_is_bit_identical_to_no_block(small):
    """No block, an empty block, and every wrapper with its neutral values: the same bits."""
    base = run_campaign(_short(small))
    for block in (
        {},
        {"actuator": {}, "sensor": {}},
        {"cosine_gust": {"amplitude_mps": 0.0, "start_s": 0.0, "length_s": 1.0}},
    ):
        s = _short(small)
        s = parse_scenario({**s.raw, "disturbances": block})
        r = run_campaign(s)
        strip = [{k: v for k, v in row.items() if k in base.columns} for row in r.rows]
        assert strip == base.rows, block
        for k in base.traces:
            assert np.array_equal(r.traces[k].data, base.traces[k].data), block


@pytest.mark.parametrize("part", sorted(PARTS_ON))
def test_each_part_changes_the_flight(small, part):
    base = run_campaign(_short(small, trials=1))
    r = run_campaign(_short(small, trials=1, **PARTS_ON[part]))
    assert r.success
    assert not np.array_equal(r.traces[1].data, base.traces[1].data), part


def test_repeat_repeats_and_vary_varies_and_both_rerun_identically(small):
    for policy in ("repeat", "vary"):
        block = {
            "gust": {"sigma_mps": 1.0, "seed": 4, "per_trial": policy},
            "sensor": {"noise": [1e-4, 1e-4, 1e-4], "seed": 4, "per_trial": policy},
            "initial_error": {"alpha_rad": 0.005, "seed": 4, "per_trial": policy},
        }
        s = _short(small, trials=3, **block)
        a, b = run_campaign(s), run_campaign(s)
        assert _same(a, b), policy
        tel = [a.traces[k]["gust"] for k in (1, 2, 3)]
        gusts_equal = all(np.array_equal(tel[0], t) for t in tel[1:])
        init = {a.rows[i]["init_dalpha"] for i in range(3)}
        assert gusts_equal == (policy == "repeat") and (len(init) == 1) == (policy == "repeat"), policy


def test_vary_draws_depend_only_on_seed_and_trial(small):
    """A campaign resumed at trial 3 draws what an uninterrupted one drew (no hidden stream)."""
    s = _short(small, trials=4, gust={"sigma_mps": 1.0, "seed": 9, "per_trial": "vary"})
    plant = build_plant(s, None)
    plant.begin_trial(3)
    late = plant._gust.copy()
    for k in (1, 2, 3):
        plant.begin_trial(k)
    assert np.array_equal(plant._gust, late)


def test_resume_gives_the_uninterrupted_result(small, tmp_path):
    block = {
        "gust": {"sigma_mps": 1.0, "seed": 4, "per_trial": "vary"},
        "sensor": {"noise": [1e-4, 1e-4, 1e-4], "seed": 4, "per_trial": "vary"},
        "actuator": {"lag_s": 0.001},
        "initial_error": {"q_radps": 0.01, "seed": 1, "per_trial": "vary"},
    }
    small["reference"]["offset"] = "initial"  # (from the undisturbed initial gamma: not trial 3's noisy one)
    s = _short(small, trials=4, **block)
    ref = run_campaign(s, tmp_path / "ref")
    assert ref.success and ref.trials_run == 4

    def stop(k, K, row):
        if k == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_campaign(s, tmp_path / "cut", progress=stop)
    resumed = run_campaign(s, tmp_path / "cut", resume=True)
    assert _same(ref, resumed)


def _plant(**parts):
    p = ReducedPlant(dt=0.01, x0=(0.01, 0.02, -0.01))
    return Disturbed(p, dist.from_config(dist.validate("d", parts, "reduced", p.disturbance_inputs)), 200)


def _fly(plant, us):
    plant.begin_trial(1)
    x = plant.reset().copy()
    step, handle, params = plant.kernel()
    telem = np.zeros((len(us), len(plant.telemetry_labels)))
    xs = [x.copy()]
    for n, u in enumerate(us):
        assert step(handle, params, float(u), n, x, telem) == 0
        xs.append(x.copy())
    return np.array(xs), telem


def test_sensor_delay_shifts_by_exactly_its_samples():
    us = 0.05 * np.sin(np.arange(120) * 0.1)
    true_x, tel0 = _fly(_plant(sensor={}), us)
    for d in (1, 3, 7):
        sensed, tel = _fly(_plant(sensor={"delay_samples": d}), us)
        truth = tel[:, -3:]
        assert np.array_equal(truth, tel0[:, -3:])  # the plant flies the same
        assert np.array_equal(sensed[d:], true_x[: len(true_x) - d])  # sensed(n) = true(n - d)
        assert np.all(sensed[:d] == true_x[0])  # the reset state before that


def test_actuator_delay_shifts_by_exactly_its_samples_and_lag_is_zoh_exact():
    us = np.linspace(-0.1, 0.1, 50)
    for d in (1, 4):
        _, tel = _fly(_plant(actuator={"delay_samples": d}), us)
        applied = tel[:, -1]
        assert np.array_equal(applied[d:], us[:-d]) and np.all(applied[:d] == 0.0)
    tau, dt = 0.05, 0.01
    (
        _,
        _,
        _,
        _,
    ) = None, None, None, None
    ad = scipy.signal.cont2discrete(([1.0], [tau, 1.0]), dt, method="zoh")
    pole = -ad[1][1]
    assert dist.ActuatorSpec(0, tau, 1.0).lag_pole(dt) == pytest.approx(pole, rel=1e-14)
    _, tel = _fly(_plant(actuator={"lag_s": tau, "gain": 2.0}), np.ones(40))
    expect = 2.0 * (1.0 - pole ** np.arange(1, 41))  # the step response at sample ends
    assert np.allclose(tel[:, -1], expect, rtol=0, atol=1e-14)


def test_sensor_bias_and_quantum_are_what_the_controller_sees():
    us = 0.02 * np.ones(30)
    sensed, tel = _fly(_plant(sensor={"bias": [1e-3, -2e-3, 0.0], "quantum": [0.0, 0.0, 1e-3]}), us)
    truth = np.vstack([tel[:, -3:], sensed[-1:] * np.nan])[: len(sensed)]
    assert np.allclose(sensed[:-1, 0] - truth[:-1, 0], 1e-3, atol=1e-15)
    assert np.allclose(sensed[:-1, 1] - truth[:-1, 1], -2e-3, atol=1e-15)
    assert np.allclose(sensed[:, 2] / 1e-3, np.round(sensed[:, 2] / 1e-3), atol=1e-9)


def test_dryden_gust_has_the_stated_rms_and_the_cosine_gust_its_peak():
    d = dist.from_config({"gust": {"sigma_mps": 1.5, "length_m": 533.4, "seed": 11, "per_trial": "vary"}})
    w = np.concatenate([dist.vertical_gust(d, 200.0, 0.01, 60_000, k) for k in range(1, 6)])
    # 3000 s of gust with a 2.7 s correlation time: ~1000 independent stretches, rms within ~5%
    assert np.sqrt(np.mean(w * w)) == pytest.approx(1.5, rel=0.06)
    Ad, Bd, C, D, P = dist.dryden_filter(1.5, 533.4, 200.0, 0.01)
    assert (C @ P @ C.T).item() == pytest.approx(1.5**2, rel=1e-12)
    c = dist.from_config({"cosine_gust": {"amplitude_mps": 3.0, "start_s": 1.0, "length_s": 2.0}})
    w = dist.vertical_gust(c, 200.0, 0.001, 4000, 1)
    assert w.max() == pytest.approx(3.0, abs=1e-12) and np.argmax(w) == 2000
    assert np.all(w[:1000] == 0.0) and np.all(w[3001:] == 0.0)


def test_gust_enters_the_reduced_model_as_alpha_over_vt():
    """A constant updraft w is a step of w/V_T in the aerodynamic alpha: the first step equals
    the plain model started at alpha + w/V_T, less the kinematic alpha change."""
    p = ReducedPlant(dt=0.01)
    p.set_gust(np.full(5, 2.0))
    p.reset()
    x1, _ = p.step(0.0)
    q = ReducedPlant(dt=0.01, x0=(0.0, 2.0 / 200.0, 0.0))
    q.reset()
    x2, _ = q.step(0.0)
    assert x1[0] == pytest.approx(x2[0], abs=1e-15)  # gamma_dot: same lift
    assert x1[2] == pytest.approx(x2[2], abs=1e-15)  # q_dot: same moment
    assert x1[1] == pytest.approx(x2[1] - 2.0 / 200.0, abs=1e-15)  # alpha itself is not moved


def test_wrapped_plant_honours_the_plant_contract():
    check_plant(
        _plant(
            gust={"sigma_mps": 1.0, "seed": 1},
            sensor={"noise": [1e-4] * 3, "seed": 1},
            actuator={"delay_samples": 2, "lag_s": 0.02},
        )
    )


BAD = [
    ({"turbulence": {"severity": 3, "seed": 1}}, "disturbances.turbulence", "no turbulence input"),
    ({"wind": {"north_mps": 3}}, "disturbances.wind", "no wind input"),
    ({"gust": {"sigma_mps": 1}}, "disturbances.gust.seed", "is required"),
    ({"gust": {"sigma_mps": 1, "seed": 1, "per_trial": "often"}}, "disturbances.gust.per_trial", "one of"),
    ({"sensor": {"noise": 0.1}}, "disturbances.sensor.seed", "is required"),
    ({"sensor": {"delay_samples": -1}}, "disturbances.sensor.delay_samples", ">= 0"),
    ({"sensor": {"delay_samples": 10**9}}, "disturbances.sensor.delay_samples", "<= 100000"),
    ({"actuator": {"gain": 0}}, "disturbances.actuator.gain", "> 0"),
    ({"actuator": {"lagg_s": 1}}, "disturbances.actuator.lagg_s", "unknown key"),
    ({"initial_error": {"VT_mps": 1, "seed": 1}}, "disturbances.initial_error.VT_mps", "no airspeed"),
    ({"fog": {}}, "disturbances.fog", "unknown key"),
    ([1, 2], "disturbances", "must be a mapping"),
]


@pytest.mark.parametrize("block, key, words", BAD, ids=[b[1] + ":" + b[2] for b in BAD])
def test_bad_disturbances_name_the_key(small, block, key, words):
    raw = {**copy.deepcopy(small), "disturbances": block}
    with pytest.raises(ScenarioError) as err:
        parse_scenario(raw, "s.yaml")
    text = str(err.value)
    assert text.startswith(f"s.yaml: {key}: ") and words in text, text


def test_true_and_sensed_error_are_both_reported(small):
    r = run_campaign(_short(small, trials=1, sensor={"bias": [0.01, 0.0, 0.0]}))
    row, tr = r.rows[0], r.traces[1]
    z1_true = tr["gamma_true"] - tr["yr"]
    assert row["rms_z1"] == pytest.approx(float(np.sqrt(np.mean(z1_true**2))), rel=1e-12)
    assert row["rms_z1_sensed"] == pytest.approx(float(np.sqrt(np.mean(tr["z1"] ** 2))), rel=1e-12)
    assert row["rms_z1"] != row["rms_z1_sensed"]


def _rows(rms):
    return [
        {"trial": k + 1, "rms_z1": v, "max_abs_z1": 2 * v, "diverged": 0, "samples": 10, "reason": ""}
        for k, v in enumerate(rms)
    ]


def test_floor_is_told_from_a_failure_to_learn():
    facts = PlantFacts("reduced", "reduced model", 0.01, disturbances=(("sensor", "noise"),), varied=True)
    rng = np.random.default_rng(0)
    floor = list(np.geomspace(1.0, 0.05, 20)) + list(0.05 * (1 + 0.05 * rng.standard_normal(30)))
    assert check_repetition(_rows(floor), facts).verdict == "partly"
    rising = list(np.geomspace(1.0, 0.05, 20)) + list(np.geomspace(0.05, 0.5, 30))
    assert check_repetition(_rows(rising), facts).verdict == "no"
    falling = list(np.geomspace(1.0, 0.01, 50))
    f = check_repetition(_rows(falling), facts)
    assert f.verdict == "partly" and "still falling" in f.text
    diverged = _rows(floor)
    diverged[-1]["diverged"] = 1
    assert check_repetition(diverged, facts).verdict == "no"
    same = PlantFacts("reduced", "reduced model", 0.01, disturbances=(("sensor", "bias"),), varied=False)
    assert check_repetition(_rows(falling), same).verdict == "yes"  # repeated, and learned
    assert check_repetition(_rows(rising), same).verdict == "partly"  # repeated, not learned
    assert check_repetition(diverged, same).verdict == "no"  # repeated, yet diverged
    assert math.isfinite(check_repetition(_rows(floor), facts).numbers["floor_ratio"])
