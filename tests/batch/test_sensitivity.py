"""sensitivity: sobol in a sweep: Saltelli's design (SALib's order) mapped through each key's
distribution, SALib's indices on a function whose answer is known, and the section of sweep.md
for a small reduced-model sweep; a sweep that cannot have it is one line naming the key."""

import copy
import json

import numpy as np
import pytest
from conftest import write_yaml

from ailc.batch import sensitivity
from ailc.cli import main


def test_the_design_is_saltellis_in_salibs_order():
    draws = {"a": ("uniform", (2.0, 4.0)), "b": ("choice", (1, 2, 3, 4)), "c": ("normal", (0.0, 1.0))}
    v = sensitivity.saltelli_values(draws, 8, seed=5)
    assert len(v) == 8 * (3 + 2)
    assert all(2 <= x["a"] <= 4 and x["b"] in (1, 2, 3, 4) and np.isfinite(x["c"]) for x in v)
    for j in range(8):  # A, AB_1..AB_d, B: AB_i is A with key i from B
        block = v[5 * j : 5 * j + 5]
        A, B = block[0], block[-1]
        for i, k in enumerate(draws):
            assert block[1 + i] == {q: (B[q] if q == k else A[q]) for q in draws}
    assert v == sensitivity.saltelli_values(draws, 8, seed=5) != sensitivity.saltelli_values(draws, 8, seed=6)


def test_indices_of_a_known_function():
    """y = a + 0.1 b^2 (c has no effect): a's first-order and total index near 1, c's near 0."""
    draws = {k: ("uniform", (0.0, 1.0)) for k in "abc"}
    v = sensitivity.saltelli_values(draws, 512, seed=1)
    y = [x["a"] + 0.1 * x["b"] ** 2 for x in v]
    ind = sensitivity.sobol("y", y, list(draws), 512, seed=1)
    assert not ind.undetermined
    assert ind.first[0] == pytest.approx(0.987, abs=0.05) and ind.total[0] == pytest.approx(0.987, abs=0.05)
    assert abs(ind.first[2]) < 0.02 and abs(ind.total[2]) < 0.02 and 0 < ind.total[1] < 0.05
    assert all(c >= 0 for c in ind.first_conf + ind.total_conf)
    assert "same value" in sensitivity.sobol("y", [1.0] * len(v), list(draws), 512, 1).undetermined
    y[3] = float("nan")
    assert "no value" in sensitivity.sobol("y", y, list(draws), 512, 1).undetermined


@pytest.fixture
def base(small, tmp_path):
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.5, "dt": 0.001}, {"keep": []}
    raw["requirements"] = {
        "learned": {"over": "trials", "at": "last", "formula": "always(max_abs_z1 <= 0.2)"}
    }
    return write_yaml(tmp_path / "base.yaml", raw)


def test_a_sobol_sweep_reports_the_indices(base, tmp_path):
    keys = {"plant.params.M_delta": {"uniform": [0.5, 2.5]}, "reference.amplitude": {"uniform": [0.2, 2.0]}}
    f = write_yaml(
        tmp_path / "s.yaml",
        {
            "name": "s",
            "base": str(base),
            "sensitivity": "sobol",
            "pass": {"requirements": True},
            "monte_carlo": {"samples": 4, "seed": 2, "keys": keys},
        },
    )
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--workers", "1", "--quiet"]) in (0, 1)
    rows = json.loads((tmp_path / "o" / "sweep.json").read_text())["rows"]
    design = sensitivity.saltelli_values({k: ("uniform", tuple(d["uniform"])) for k, d in keys.items()}, 4, 2)
    assert [{k: r[k] for k in keys} for r in rows] == design  # the cases flown are Saltelli's
    md = (tmp_path / "o" / "sweep.md").read_text()
    assert "## Which uncertainty matters (Sobol' indices)" in md and "N = 4 samples x (2 keys + 2) = 16" in md
    assert "which Saltelli's are not" in md  # the pass-rate bound is caveated
    got = json.loads((tmp_path / "o" / "sobol.json").read_text())
    assert [o["outcome"] for o in got["outcomes"]] == ["learning ratio", "robustness", "pass"]
    rob = got["outcomes"][1]
    assert set(rob["keys"]) == {"plant.params.M_delta", "reference.amplitude"}


@pytest.mark.parametrize(
    "extra, words",
    [
        ({"grid": {"controller.c1": [20, 23]}}, "sensitivity: sobol needs a monte_carlo"),
        (
            {"monte_carlo": {"samples": 3, "seed": 1, "keys": {"controller.c1": {"uniform": [20, 23]}}}},
            "monte_carlo.samples: with sensitivity: sobol, a power of two",
        ),
        (
            {
                "sensitivity": "morris",
                "monte_carlo": {"samples": 4, "seed": 1, "keys": {"controller.c1": {"uniform": [20, 23]}}},
            },
            "sensitivity: ",
        ),
    ],
)
def test_a_sweep_that_cannot_have_sobol_indices_is_one_line(base, tmp_path, capsys, extra, words):
    raw = {"name": "s", "base": str(base), "sensitivity": "sobol", **extra}
    f = write_yaml(tmp_path / "bad.yaml", raw)
    assert main(["sweep", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(str(f)) and words in err, err
    assert not (tmp_path / "o").exists()


# --- Ishigami: the indices are known in closed form ---------------------------------------------
# Y = sin x1 + a sin^2 x2 + b x3^4 sin x1, x_i ~ U(-pi, pi), a = 7, b = 0.1 (Ishigami and Homma 1990;
# Saltelli et al. 2008, 4.8): V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2, V1 = (1 + b pi^4/5)^2 / 2,
# V2 = a^2/8, V3 = 0, V13 = 8 b^2 pi^8 / 225; S_i = V_i / V, total ST1 = (V1 + V13)/V, ST2 = S2,
# ST3 = V13/V. First-order and total differ for x1 and x3, so a swap of the two is caught.
_A, _B, _PI = 7.0, 0.1, np.pi
_V1, _V2, _V13 = 0.5 * (1 + _B * _PI**4 / 5) ** 2, _A**2 / 8, 8 * _B**2 * _PI**8 / 225
_V = _A**2 / 8 + _B * _PI**4 / 5 + _B**2 * _PI**8 / 18 + 0.5
ISHIGAMI_FIRST = {"x1": _V1 / _V, "x2": _V2 / _V, "x3": 0.0}
ISHIGAMI_TOTAL = {"x1": (_V1 + _V13) / _V, "x2": _V2 / _V, "x3": _V13 / _V}


def _ishigami(x1, x2, x3):
    return np.sin(x1) + _A * np.sin(x2) ** 2 + _B * x3**4 * np.sin(x1)


def test_the_closed_form_is_the_one_quoted():
    assert ISHIGAMI_FIRST["x1"] == pytest.approx(0.3139, abs=1e-4)
    assert ISHIGAMI_FIRST["x2"] == pytest.approx(0.4424, abs=1e-4)
    assert ISHIGAMI_TOTAL["x1"] == pytest.approx(0.5576, abs=1e-4)
    assert ISHIGAMI_TOTAL["x3"] == pytest.approx(0.2437, abs=1e-4)


def test_ishigamis_indices_go_to_their_keys_first_order_and_total_apart():
    """Keys given out of sorted order (x3, x1, x2): a design that sorted its keys, or indices read
    in another order, would give x3 the indices of x1; S1 and ST swapped would give x3 0.24 first."""
    draws = {k: ("uniform", (-_PI, _PI)) for k in ("x3", "x1", "x2")}
    n = 2048
    v = sensitivity.saltelli_values(draws, n, seed=3)
    y = [float(_ishigami(x["x1"], x["x2"], x["x3"])) for x in v]
    ind = sensitivity.sobol("y", y, list(draws), n, seed=3)
    assert ind.keys == ("x3", "x1", "x2") and not ind.undetermined
    got_first, got_total = dict(zip(ind.keys, ind.first)), dict(zip(ind.keys, ind.total))
    for k in ("x1", "x2", "x3"):
        assert got_first[k] == pytest.approx(ISHIGAMI_FIRST[k], abs=0.03), (k, got_first)
        assert got_total[k] == pytest.approx(ISHIGAMI_TOTAL[k], abs=0.03), (k, got_total)
    assert got_total["x3"] - got_first["x3"] > 0.15  # x3 acts only with x1


def test_a_sobol_sweeps_design_and_indices_keep_the_files_key_order(base, tmp_path, monkeypatch):
    """Through the sweep: load_sweep's design (SweepSpec.cases) and sobol_indices, with an outcome
    that is one key's value standing in for the flown one. The file lists its keys out of sorted
    order: a design or an analysis that sorted them would give the index to another key."""
    from ailc.batch.cases import load_sweep
    from ailc.commands.sweep import sensitivity as sweep_sensitivity

    ranges = {
        "reference.omega": (0.5, 1.5),
        "controller.c1": (20.0, 26.0),
        "plant.params.M_delta": (1.0, 2.0),
    }
    f = write_yaml(
        tmp_path / "s.yaml",
        {
            "name": "s",
            "base": str(base),
            "sensitivity": "sobol",
            "monte_carlo": {
                "samples": 32,
                "seed": 4,
                "keys": {k: {"uniform": list(r)} for k, r in ranges.items()},
            },
        },
    )
    spec = load_sweep(f)
    assert list(spec.draws) == list(ranges)  # the file's order, not sorted
    cases = spec.cases()
    design = sensitivity.saltelli_values({k: ("uniform", r) for k, r in ranges.items()}, 32, 4)
    assert [c.values for c in cases] == design
    assert [c.scenario.data["controller"]["c1"] for c in cases[:5]] == [
        d["controller.c1"] for d in design[:5]
    ]
    y = [c.values["controller.c1"] for c in cases]  # only the middle key matters
    monkeypatch.setattr(sweep_sensitivity, "outcomes", lambda result: {"y": y})
    (ind,) = sweep_sensitivity.sobol_indices(type("R", (), {"spec": spec})())
    assert ind.keys == tuple(ranges)
    first, total = dict(zip(ind.keys, ind.first)), dict(zip(ind.keys, ind.total))
    assert first["controller.c1"] == pytest.approx(1.0, abs=0.1) and total["controller.c1"] == pytest.approx(
        1.0, abs=0.1
    )
    assert all(
        abs(first[k]) < 0.1 and abs(total[k]) < 0.1 for k in ("reference.omega", "plant.params.M_delta")
    )
