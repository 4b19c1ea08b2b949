"""ailc sweep: cases, rows and pass flags; the same sweep.csv bytes on every engine; resume
after SIGKILL; a case re-run alone reproduces its row; bad sweep files; a case that raises."""

import copy
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from conftest import REPO, write_yaml

from ailc.batch import case as case_mod
from ailc.batch.case import case_row
from ailc.batch.cases import load_sweep
from ailc.batch.runner import InlineRunner
from ailc.batch.sweep import run_sweep, start_sweep
from ailc.cli import main
from ailc.flying.results import CampaignResult
from ailc.judging.verdicts import diagnose
from ailc.scenario.file import load_scenario


@pytest.fixture
def base(small, tmp_path):
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.5, "dt": 0.001}, {"keep": []}
    return write_yaml(tmp_path / "base.yaml", raw)


@pytest.fixture
def slow_base(small, tmp_path):
    """A base whose 16 cases take long enough (about 2 s in all) for a test to stop a sweep midway:
    the small base's run in well under the 50 ms a test polls at once the loop is cached."""
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"], raw["traces"] = 20, {"T": 4.0, "dt": 0.001}, {"keep": []}
    return write_yaml(tmp_path / "base.yaml", raw)


def _sweep(tmp_path, base, **extra):
    raw = {
        "name": "t",
        "base": str(base),
        "grid": {"plant.params.M_delta": [1.0, 1.36], "controller.c1": [20, 23]},
        "monte_carlo": {
            "samples": 2,
            "seed": 3,
            "keys": {"reference.amplitude": {"uniform": [0.5, 1.0]}, "controller.c2": {"choice": [2, 3]}},
        },
        "pass": {"rms_ratio": 0.5},
    }
    raw.update(extra)
    return write_yaml(tmp_path / "sweep.yaml", raw)


def _rows(folder):
    return [r for r in yaml.safe_load(json.dumps(json.loads((folder / "sweep.json").read_text())["rows"]))]


def test_grid_times_monte_carlo_rows_columns_and_pass(base, tmp_path):
    f = _sweep(tmp_path, base)
    assert main(["sweep", str(f), "--out", str(tmp_path / "s"), "--workers", "1", "--quiet"]) == 0
    out = tmp_path / "s"
    header = (out / "sweep.csv").read_text().splitlines()[0].split(",")
    assert header[:5] == [
        "case",
        "plant.params.M_delta",
        "controller.c1",
        "reference.amplitude",
        "controller.c2",
    ]
    rows = _rows(out)
    assert [r["case"] for r in rows] == [f"c{i:04d}" for i in range(1, 9)]
    assert {(r["plant.params.M_delta"], r["controller.c1"]) for r in rows} == {
        (1.0, 20),
        (1.0, 23),
        (1.36, 20),
        (1.36, 23),
    }
    for r in rows:
        assert r["trials_run"] == 2 and 0.5 <= r["reference.amplitude"] <= 1.0
        assert r["controller.c2"] in (2, 3)
        assert r["rms_ratio"] == pytest.approx(r["rms_last"] / r["rms_first"], rel=1e-15)
        assert r["pass"] == int(r["rms_ratio"] <= 0.5 and not r["diverged"])
    # the same grid point, the two samples: the same draws at every grid point
    assert rows[0]["reference.amplitude"] == rows[2]["reference.amplitude"] == rows[4]["reference.amplitude"]
    assert rows[0]["reference.amplitude"] != rows[1]["reference.amplitude"]
    assert (out / "sweep.md").read_text().count("cases pass") == 1 and list(out.glob("sweep_*.png"))


def test_draws_depend_only_on_seed_and_sample(base, tmp_path):
    a = load_sweep(_sweep(tmp_path, base, grid={"controller.c1": [20]})).cases()
    more = load_sweep(
        _sweep(
            tmp_path,
            base,
            grid={"controller.c1": [20]},
            monte_carlo={
                "samples": 5,
                "seed": 3,
                "keys": {
                    "reference.amplitude": {"uniform": [0.5, 1.0]},
                    "controller.c2": {"choice": [2, 3]},
                    "controller.c3": {"normal": [40, 1]},
                },
            },
        )
    ).cases()
    for x, y in zip(a, more):
        assert x.values["reference.amplitude"] == y.values["reference.amplitude"]
        assert x.values["controller.c2"] == y.values["controller.c2"]


@pytest.mark.parametrize("engine", [["--workers", "2"], ["--dask", "local:2"]], ids=["pool2", "dask-local2"])
def test_the_same_sweep_csv_bytes_on_every_engine(base, tmp_path, engine):
    pytest.importorskip("distributed") if engine[0] == "--dask" else None
    f = _sweep(tmp_path, base)
    assert main(["sweep", str(f), "--out", str(tmp_path / "one"), "--workers", "1", "--quiet"]) == 0
    assert main(["sweep", str(f), "--out", str(tmp_path / "other"), *engine, "--quiet"]) == 0
    assert (tmp_path / "one" / "sweep.csv").read_bytes() == (tmp_path / "other" / "sweep.csv").read_bytes()
    assert json.loads((tmp_path / "other" / "sweep.json").read_text())["engine"].startswith(
        "Dask" if engine[0] == "--dask" else "local process pool"
    )


def test_resume_after_sigkill_gives_the_identical_sweep_csv(slow_base, tmp_path):
    f = _sweep(
        tmp_path,
        slow_base,
        monte_carlo={"samples": 4, "seed": 3, "keys": {"reference.amplitude": {"uniform": [0.5, 1.0]}}},
    )
    assert main(["sweep", str(f), "--out", str(tmp_path / "ref"), "--workers", "1", "--quiet"]) == 0
    cut = tmp_path / "cut"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ailc", "sweep", str(f), "--out", str(cut), "--workers", "1", "--quiet"],
        cwd=REPO,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 120
    while len(list((cut / "cases").glob("*.json"))) < 3 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = len(list((cut / "cases").glob("*.json")))
    assert 3 <= done < 16, done
    assert main(["sweep", "--resume", str(cut), "--workers", "2", "--quiet"]) == 0
    assert (cut / "sweep.csv").read_bytes() == (tmp_path / "ref" / "sweep.csv").read_bytes()


def test_ctrl_c_exits_130_and_resume_completes(slow_base, tmp_path):
    f = _sweep(
        tmp_path,
        slow_base,
        monte_carlo={"samples": 4, "seed": 3, "keys": {"reference.amplitude": {"uniform": [0.5, 1.0]}}},
    )
    cut = tmp_path / "cut"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ailc", "sweep", str(f), "--out", str(cut), "--workers", "2"],
        cwd=REPO,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 120
    while len(list((cut / "cases").glob("*.json"))) < 2 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and f"ailc sweep --resume {cut}" in err
    assert main(["sweep", "--resume", str(cut), "--workers", "1", "--quiet"]) == 0
    assert len(list((cut / "cases").glob("*.json"))) == 16 and (cut / "sweep.csv").is_file()


def test_a_case_re_run_alone_reproduces_its_row(base, tmp_path, chdir_tmp):
    f = _sweep(tmp_path, base, keep={"worst": 1})
    assert main(["sweep", str(f), "--out", "s", "--workers", "1", "--quiet"]) == 0
    rows = {r["case"]: r for r in _rows(chdir_tmp / "s")}
    assert main(["run", "s/cases/c0006.yaml", "--out", "again", "--quiet"]) in (0, 1)
    scenario = load_scenario(chdir_tmp / "s" / "cases" / "c0006.yaml")
    result = CampaignResult.load(chdir_tmp / "again")
    row = case_row(result, diagnose(result, scenario), load_sweep(f).criteria)
    expect = {k: v for k, v in rows["c0006"].items() if k in row}
    assert json.loads(json.dumps(row, allow_nan=True).replace("NaN", "null")) == expect
    kept = [p.name for p in (chdir_tmp / "s" / "runs").iterdir()]
    assert len(kept) == 1 and (chdir_tmp / "s" / "runs" / kept[0] / "report.md").is_file()


def test_a_case_that_raises_is_recorded_and_the_sweep_completes(base, tmp_path, monkeypatch):
    spec = load_sweep(_sweep(tmp_path, base))
    out = tmp_path / "s"
    cases = start_sweep(spec, out, "", None)
    real = case_mod.run_campaign
    calls = []

    def flaky(scenario, *a, **kw):
        calls.append(scenario.controller.c1)
        if scenario.plant["params"]["M_delta"] == 1.0 and scenario.controller.c1 == 23:
            raise RuntimeError("the plant caught fire")
        return real(scenario, *a, **kw)

    monkeypatch.setattr(case_mod, "run_campaign", flaky)
    result = run_sweep(spec, cases, out, InlineRunner())
    bad = [r for r in result.rows if r["error"]]
    assert len(result.rows) == 8 and len(bad) == 2 and len(calls) == 8 + 2  # each retried once
    assert all(r["error"] == "RuntimeError: the plant caught fire" and r["pass"] == 0 for r in bad)
    assert all(not r["error"] and np.isfinite(r["rms_ratio"]) for r in result.rows if r not in bad)


BAD = [
    ("name: x\n", "base: is required"),
    ("name: x\nbase: nowhere.yaml\ngrid: {controller.c1: [1]}\n", "base: no such scenario"),
    ("name: x\nbase: BASE\n", "grid: a sweep needs a grid, a monte_carlo, or both"),
    ("name: x\nbase: BASE\ngrid: {controller.c1: 3}\n", "grid.controller.c1: must be a non-empty list"),
    (
        "name: x\nbase: BASE\ngrid: {controller.c1: [-3]}\n",
        "controller.c1: must be > 0, got -3 (in case c0001",
    ),
    ("name: x\nbase: BASE\ngrid: {plant.params.nonsense: [1]}\n", "plant.params.nonsense: unknown key"),
    ("name: x\nbase: BASE\ngrid: {trials: [1, 2]}\n", "grid.trials: is not a key a sweep varies"),
    (
        "name: x\nbase: BASE\nmonte_carlo: {samples: 2, seed: 1, keys: {controller.c1: {gauss: [1, 2]}}}\n",
        "monte_carlo.keys.controller.c1.gauss: unknown distribution",
    ),
    (
        "name: x\nbase: BASE\nmonte_carlo: {samples: 2, seed: 1, keys: {controller.c1: {normal: [1, -2]}}}\n",
        "standard deviation must be > 0",
    ),
    (
        "name: x\nbase: BASE\nmonte_carlo: {samples: 0, seed: 1, keys: {controller.c1: {choice: [1]}}}\n",
        "monte_carlo.samples: must be >= 1",
    ),
    (
        "name: x\nbase: BASE\ngrid: {controller.c1: [20]}\npass: {rms_ratio: -1}\n",
        "pass.rms_ratio: must be > 0",
    ),
    ("name: x\nbase: BASE\ngrid: {controller.c1: [20]}\nkeep: some\n", "keep: must be none, all or"),
    ("name: x\nbase: BASE\ngrid: {controller.c1: [20]}\nfoo: 1\n", "foo: unknown key"),
    ("name: x\nbase: BASE\ngrid: {a.b: [1, 2, 3], c.d: [1, 2, 3]}\n" + "", "a: unknown key"),
    ("[1, 2\n", "not valid YAML"),
]


@pytest.mark.parametrize("text, words", BAD, ids=[w[:40] for _, w in BAD])
def test_bad_sweep_files_give_one_line_and_write_nothing(base, tmp_path, capsys, text, words):
    f = tmp_path / "bad.yaml"
    f.write_text(text.replace("BASE", str(base)))
    assert main(["sweep", str(f), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err and err.startswith(str(f)), err
    assert not (tmp_path / "out").exists()


def test_an_existing_folder_is_never_overwritten(base, tmp_path, capsys):
    f = _sweep(
        tmp_path,
        base,
        grid={"controller.c1": [20]},
        monte_carlo={"samples": 1, "seed": 1, "keys": {"controller.c2": {"choice": [3]}}},
    )
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "precious.txt").write_text("mine")
    assert main(["sweep", str(f), "--out", str(tmp_path / "busy"), "--quiet"]) == 2
    assert "not empty" in capsys.readouterr().err
    assert (tmp_path / "busy" / "precious.txt").read_text() == "mine"
    assert main(["sweep", str(f), "--out", str(tmp_path / "s"), "--workers", "1", "--quiet"]) == 0
    assert main(["sweep", str(f), "--out", str(tmp_path / "s"), "--quiet"]) == 2
    assert "--resume" in capsys.readouterr().err


def test_a_worker_reuses_its_plant_with_the_same_result(base, tmp_path):
    spec = load_sweep(
        _sweep(
            tmp_path,
            base,
            grid={"controller.c1": [20, 23]},
            monte_carlo={"samples": 1, "seed": 1, "keys": {"controller.c2": {"choice": [3]}}},
        )
    )
    cases = spec.cases()
    warm = [case_mod.run_case(c.scenario.data, "x", None, spec.criteria) for c in cases]
    case_mod._LOCAL.plant = None
    cold = [case_mod.run_case(cases[1].scenario.data, "x", None, spec.criteria)]
    assert json.dumps(warm[1]) == json.dumps(cold[0])


def test_cases_that_build_the_same_plant_run_together_with_the_same_bytes(base, tmp_path, monkeypatch):
    # the plant's key varies fastest in the grid: in case order, every case would build its plant
    f = _sweep(
        tmp_path,
        base,
        grid={"controller.c1": [20, 23], "plant.params.M_delta": [1.0, 1.36]},
        monte_carlo={"samples": 1, "seed": 1, "keys": {"controller.c2": {"choice": [3]}}},
    )
    builds = []
    real = case_mod.build_plant
    monkeypatch.setattr(case_mod, "build_plant", lambda *a: builds.append(1) or real(*a))
    from ailc.batch import sweep as run_mod  # (ailc.sweep is the API's function)

    for name, key in (("grouped", run_mod.plant_key), ("in_order", lambda s: str(id(s)))):
        monkeypatch.setattr(run_mod, "plant_key", key)
        case_mod._LOCAL.plant, builds[:] = None, []
        assert main(["sweep", str(f), "--out", str(tmp_path / name), "--workers", "1", "--quiet"]) == 0
        assert len(builds) == (2 if name == "grouped" else 4), name
    grouped, in_order = ((tmp_path / name / "sweep.csv").read_bytes() for name in ("grouped", "in_order"))
    assert grouped == in_order


def test_without_dask_the_error_names_the_extra(base, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    f = _sweep(tmp_path, base)
    assert main(["sweep", str(f), "--out", str(tmp_path / "s"), "--dask", "local:2", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install -e '.[dask]'" in err
    assert not (tmp_path / "s").exists()


def test_a_shipped_sweep_is_named_by_name():
    from ailc.core.catalog import find_sweep, shipped

    assert set(shipped("sweeps")) == {p.stem for p in (REPO / "scenarios" / "sweeps").glob("*.yaml")}
    for name in shipped("sweeps"):
        assert load_sweep(find_sweep(name)).cases()


def test_controller_type_is_a_sweep_axis_like_any_key(base, tmp_path):
    """The AILC against its no-learning self in one sweep (the same keys, another type)."""
    mc = {"samples": 1, "seed": 1, "keys": {"controller.c2": {"choice": [3]}}}
    grid = {"controller.type": ["ailc", "ailc_no_learning"]}
    spec = load_sweep(_sweep(tmp_path, base, grid=grid, monte_carlo=mc))
    cases = start_sweep(spec, tmp_path / "s", "", None)
    result = run_sweep(spec, cases, tmp_path / "s", InlineRunner())
    learn, fixed = result.rows
    assert learn["controller.type"] == "ailc" and learn["rms_ratio"] < 1.0
    assert fixed["controller.type"] == "ailc_no_learning" and fixed["rms_ratio"] == 1.0


def test_a_sweep_folder_in_use_is_refused(base, tmp_path, capsys):
    from ailc.flying.store import hold_folder

    f = _sweep(
        tmp_path,
        base,
        grid={"controller.c1": [20]},
        monte_carlo={"samples": 1, "seed": 1, "keys": {"controller.c2": {"choice": [3]}}},
    )
    assert main(["sweep", str(f), "--out", str(tmp_path / "s"), "--workers", "1", "--quiet"]) == 0
    lock = hold_folder(tmp_path / "s", "sweep")
    try:
        assert main(["sweep", "--resume", str(tmp_path / "s"), "--quiet"]) == 2
        assert "in use by another ailc command" in capsys.readouterr().err
    finally:
        lock.release()
