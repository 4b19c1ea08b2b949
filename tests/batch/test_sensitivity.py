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
