"""ailc sweep on JSBSim: a worker's reused FDM gives a fresh one's result (the rows, and the kept runs
flown in memory); the same sweep.csv bytes with 1 and 2 workers. Run with
``python -m pytest -m jsbsim tests/commands/test_sweep_jsbsim.py``."""

import json

import pytest
import yaml

pytestmark = pytest.mark.jsbsim
pytest.importorskip("jsbsim")

from conftest import REPO, same_result_files  # noqa: E402

import ailc  # noqa: E402
from ailc.batch import case as case_mod  # noqa: E402
from ailc.batch.cases import load_sweep  # noqa: E402
from ailc.cli import main  # noqa: E402


@pytest.fixture
def sweep(tmp_path):
    base = yaml.safe_load((REPO / "scenarios" / "jsbsim_737.yaml").read_text())
    base.update(trials=2, time={"T": 2.0, "dt": base["time"]["dt"]}, traces={"keep": []})
    base["controller"]["rbf"]["time"]["range"] = [0.0, 2.0]
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base))
    f = tmp_path / "sweep.yaml"
    f.write_text(
        yaml.safe_dump(
            {
                "name": "j",
                "base": "base.yaml",
                "grid": {"controller.c1": [1.8, 2.2], "reference.amplitude": [0.04, 0.05]},
                "pass": {"rms_ratio": 2.0},
            }
        )
    )
    return f


def test_reused_fdm_gives_the_fresh_result(sweep):
    spec = load_sweep(sweep)
    cases = spec.cases()
    case_mod._LOCAL.plant = None
    warm = [json.dumps(case_mod.run_case(c.scenario.data, "x", None, spec.criteria)) for c in cases]
    for c, w in zip(cases, warm):
        case_mod._LOCAL.plant[1].close()
        case_mod._LOCAL.plant = None
        assert json.dumps(case_mod.run_case(c.scenario.data, "x", None, spec.criteria)) == w


def test_one_and_two_workers_give_the_same_bytes(sweep, tmp_path):
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "a"), "--workers", "1", "--quiet"]) == 0
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "b"), "--workers", "2", "--quiet"]) == 0
    assert (tmp_path / "a" / "sweep.csv").read_bytes() == (tmp_path / "b" / "sweep.csv").read_bytes()


def test_kept_runs_flown_in_memory_on_a_reused_fdm_save_the_folders_bytes(sweep, tmp_path, monkeypatch):
    """keep: all in memory flies each case on the worker's reused FDM; the command flies each kept
    case on a fresh one: the saved run folders hold the same trials.csv, traces and checkpoint."""
    monkeypatch.setattr("ailc.reports.run.write_figures", lambda out, figures: {})
    raw = yaml.safe_load(sweep.read_text())
    sweep.write_text(yaml.safe_dump({**raw, "keep": "all"}))
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "cli"), "--workers", "1", "--quiet"]) == 0
    r = ailc.sweep(sweep, workers=1).save(tmp_path / "mem")
    assert r.kept == ("c0001", "c0002", "c0003", "c0004")
    assert (tmp_path / "cli" / "sweep.csv").read_bytes() == (tmp_path / "mem" / "sweep.csv").read_bytes()
    for case in r.kept:
        same_result_files(tmp_path / "cli" / "runs" / case, tmp_path / "mem" / "runs" / case)
