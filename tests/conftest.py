import copy
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

REPO = Path(__file__).resolve().parents[1]

# A small, fast reduced-model scenario (paper parameters, tuned design, short trials).
SMALL = {
    "name": "small",
    "plant": {
        "type": "reduced",
        "params": {
            "Lbar_0": -0.1,
            "Lbar_a": 0.74,
            "M_alpha": 0.1,
            "M_q": -0.02,
            "M_delta": 1.36,
            "VT": 200.0,
            "g": 9.8,
        },
        "uncertainty": {
            "Delta1": [{"amp": 0.01, "sin": 2.0}],
            "Delta2": [{"amp": 0.1, "cos": 2.0}],
            "Delta3": [{"amp": 0.05, "sin": 1.0, "cos": 2.0}],
        },
    },
    "reference": {"amplitude": 1.0, "omega": 1.0, "ramp_tau": 0.3},
    "time": {"T": 3.0, "dt": 0.001},
    "controller": {
        "c1": 23,
        "c2": 3,
        "c3": 40,
        "G1": [42, 0.1, 0.1, 2, 2, 0.1, 0.1, 0.1, 0.1],
        "G2": 70,
        "G3": 0.1,
        "G4": [37, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1],
        "G5": 1,
        "G6": [40, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1],
        "G7": 1000,
        "G8": 0.1,
        "initial": {
            "w1": [11.6, 0.1, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01],
            "w2": [1, 0.001, 0.01, 0.01, 0.001, 0.01, 0.01, 0.01, 0.001],
            "w3": [30, 0.01, 0.1, 0.01, 0.01, 0.01, 0.0, 0.01, 0.009],
        },
        "delta_k": {"a": 1.0, "l": 2, "floor": 0.1},
        "derivative": {"method": "filter", "tau": 0.05},
        "projection": {"S_max": [1.0, 1.0, 1.0]},
    },
    "trials": 8,
    "traces": {"keep": [3]},
}


@pytest.fixture
def small():
    """A deep copy of the small scenario mapping, to modify freely."""
    return copy.deepcopy(SMALL)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def numbers(obj):
    """Every number in a JSON tree (bools excluded)."""
    if isinstance(obj, dict):
        for v in obj.values():
            yield from numbers(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from numbers(v)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield obj


def write_yaml(path: Path, data) -> Path:
    import yaml

    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture
def chdir_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def result_files(folder: Path, checkpoint: bool = True) -> list[str]:
    """The files of a run folder that hold its results, relative: trials.csv, the kept traces
    (traces/trial_NNNN.npz) and (``checkpoint``) checkpoint.npz."""
    folder = Path(folder)
    traces = sorted(str(p.relative_to(folder)) for p in (folder / "traces").glob("trial_*.npz"))
    return ["trials.csv", *traces] + (["checkpoint.npz"] if checkpoint else [])


def same_result_files(a: Path, b: Path, checkpoint: bool = True) -> None:
    """Assert that run folders ``a`` and ``b`` hold byte-identical results (:func:`result_files`)."""
    names = result_files(a, checkpoint)
    assert names == result_files(b, checkpoint) and len(names) > 1 + checkpoint, (names, result_files(b))
    for name in names:
        assert (Path(a) / name).read_bytes() == (Path(b) / name).read_bytes(), name


def findings_in(obj):
    """Every finding (a mapping with key, verdict, numbers and rule) in a JSON tree."""
    if isinstance(obj, dict):
        if {"key", "verdict", "numbers", "rule"} <= obj.keys():
            yield obj
        for v in obj.values():
            yield from findings_in(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from findings_in(v)


def assert_findings_follow_their_rules(folder: Path) -> int:
    """Every finding in every JSON file under ``folder`` has the verdict its rule gives on its own
    numbers, as the file holds them, and states that rule; returns how many were checked."""
    import json

    from ailc.commands.explain import explain  # noqa: F401  (registers the cause rule)
    from ailc.core.findings import RULES

    n = 0
    for path in sorted(Path(folder).rglob("*.json")):
        for f in findings_in(json.loads(path.read_text())):
            rule = RULES[f["key"]]
            assert rule.verdict(f["numbers"]) == f["verdict"], (path, f["key"], f["verdict"], f["text"])
            assert f["rule"] == rule.statement, (path, f["key"])
            n += 1
    return n


@pytest.fixture
def tiny():
    """The small scenario with 0.5 s trials: 500 samples, a few ms per trial."""
    s = copy.deepcopy(SMALL)
    s["time"]["T"] = 0.5
    s["trials"] = 6
    s["traces"] = {"keep": [2]}
    return s


@pytest.fixture
def no_figures(monkeypatch):
    """Figures cost a second a run and are not what these tests are about (a test file that flies
    many tiny campaigns uses it: ``pytestmark = pytest.mark.usefixtures("no_figures")``)."""
    monkeypatch.setattr("ailc.reports.run.write_figures", lambda run_dir, figures: {})
