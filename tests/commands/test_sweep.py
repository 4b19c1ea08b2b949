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


# --- ailc.sweep, the library function --------------------------------------------------------------


def _no_figures(monkeypatch):
    """The reports' figures cost a second each and are not what these tests compare."""
    for where in ("ailc.reports.run", "ailc.commands.sweep.report", "ailc.commands.sweep.sensitivity"):
        monkeypatch.setattr(f"{where}.write_figures", lambda out, figures: {})


def _small_sweep(tmp_path, base, **extra):
    mc = {"samples": 2, "seed": 1, "keys": {"controller.c2": {"choice": [2, 3]}}}
    return _sweep(tmp_path, base, grid={"controller.c1": [20, 23]}, monte_carlo=mc, **extra)


def _folder_bytes(folder, runs=True):
    """What equal sweeps hold byte for byte: the plan, the marker, every case's scenario and record,
    sweep.csv, and of each kept run folder its scenario and results (trials.csv, traces, checkpoint)."""
    names = ["sweep_plan.json", "run.json", "sweep.csv"]
    names += sorted(str(p.relative_to(folder)) for p in (folder / "cases").iterdir())
    for run in sorted((folder / "runs").iterdir()) if runs and (folder / "runs").is_dir() else ():
        names += [str(p.relative_to(folder)) for p in sorted(run.rglob("*")) if p.suffix in (".csv", ".npz")]
        names.append(str((run / "scenario.yaml").relative_to(folder)))
    return {n: (folder / n).read_bytes() for n in names}


def _without_timing(summary):
    return {k: v for k, v in summary.items() if k != "timing"}


@pytest.mark.parametrize("keep", ["all", {"worst": 1}], ids=["keep all", "keep worst 1"])
def test_a_sweep_in_memory_writes_nothing_and_saved_is_the_folder_the_command_writes(
    base, tmp_path, monkeypatch, keep
):
    import ailc

    _no_figures(monkeypatch)
    f = _small_sweep(tmp_path, base, keep=keep)
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")
    r = ailc.sweep(f, workers=1)
    assert list((tmp_path / "work").iterdir()) == [] and r.folder is None and r.paths == {}
    assert [row["case"] for row in r.rows] == ["c0001", "c0002", "c0003", "c0004"]
    assert r.kept == (("c0001", "c0002", "c0003", "c0004") if keep == "all" else (r.kept[0],))
    run = r.runs[r.kept[0]]
    assert isinstance(run, ailc.RunResult) and run.campaign.trials_run == 2 and run.folder is None
    assert main(["sweep", str(f), "--out", str(tmp_path / "cli"), "--workers", "1", "--quiet"]) == 0
    saved = r.save(tmp_path / "saved")
    assert (
        saved.folder == tmp_path / "saved"
        and saved.runs[r.kept[0]].folder == tmp_path / "saved/runs" / r.kept[0]
    )
    cli, mine = _folder_bytes(tmp_path / "cli"), _folder_bytes(tmp_path / "saved")
    assert sorted(cli) == sorted(mine) and any(n.startswith("runs/") for n in cli)
    assert [n for n in cli if cli[n] != mine[n]] == []
    folder = json.loads((tmp_path / "cli" / "sweep.json").read_text())
    assert _without_timing(r.summary()) == _without_timing(folder) == _without_timing(saved.summary())
    assert folder["summary"] == r.passes.to_json() and (tmp_path / "saved" / "sweep.md").is_file()


def test_into_a_folder_the_function_is_the_command_and_its_result_reads_back(
    base, tmp_path, capsys, monkeypatch
):
    import ailc

    _no_figures(monkeypatch)
    f = _small_sweep(tmp_path, base, keep={"worst": 1})
    assert main(["sweep", str(f), "--out", str(tmp_path / "cli"), "--workers", "1"]) == 0
    printed = capsys.readouterr().out.strip()
    r = ailc.sweep(f, workers=1, out=tmp_path / "api")
    assert _folder_bytes(tmp_path / "cli") == _folder_bytes(tmp_path / "api")
    assert printed == f"{tmp_path / 'cli'}/sweep.md: {r.headline}" and r.folder == tmp_path / "api"
    s = r.passes
    assert r.exit_code == 0 and r.missed == (s.passed < s.cases) and s.cases == 4
    assert r.strict_exit_code(True) == (4 if r.missed else 0)
    run = r.run(r.kept[0])  # read from the folder
    assert run.folder == tmp_path / "api" / "runs" / r.kept[0] and run.campaign.trials_run == 2
    with pytest.raises(ailc.AILCError, match="its run is not kept by sweep t"):
        r.run("c0009")
    df = r.to_pandas()
    assert list(df.index) == [row["case"] for row in r.rows] and df.loc["c0002", "controller.c1"] == 20
    figures = r.plot()
    from matplotlib.figure import Figure

    assert figures and all(isinstance(fig, Figure) for fig in figures)
    assert repr(r).startswith("SweepResult('t': ") and str(tmp_path / "api") in repr(r)


def test_a_case_failing_its_criteria_is_missed_and_strict_exits_4(base, tmp_path, monkeypatch):
    import ailc

    _no_figures(monkeypatch)
    f = _small_sweep(tmp_path, base, **{"pass": {"rms_ratio": 1e-9}})
    r = ailc.sweep(f, workers=1)
    assert r.passes.passed == 0 and r.missed and r.exit_code == 0 and r.strict_exit_code(True) == 4
    assert main(["sweep", str(f), "--out", str(tmp_path / "s"), "--workers", "1", "--quiet", "--strict"]) == 4
    assert main(["sweep", str(f), "--out", str(tmp_path / "t"), "--workers", "1", "--quiet"]) == 0


def test_a_saved_sweep_resumed_ends_byte_identical(base, tmp_path, monkeypatch):
    """A sweep saved from memory, two of its cases taken away as a kill leaves them, resumed by
    the function: the same sweep.csv and case records as the command's whole sweep."""
    import ailc

    _no_figures(monkeypatch)
    f = _small_sweep(tmp_path, base, keep={"worst": 1})
    assert main(["sweep", str(f), "--out", str(tmp_path / "cli"), "--workers", "1", "--quiet"]) == 0
    cut = ailc.sweep(f, workers=1).save(tmp_path / "cut").folder
    for name in ("cases/c0002.json", "cases/c0004.json", "sweep.csv", "sweep.json", "sweep.md"):
        (cut / name).unlink()
    r = ailc.sweep(resume=cut, workers=1)
    assert r.folder == cut and r.outcome.timing["cases_this_run"] == 2
    assert _folder_bytes(tmp_path / "cli") == _folder_bytes(cut)
    with pytest.raises(
        ailc.AILCError, match="ailc sweep --resume DIR takes no sweep file, --out or --trials"
    ):
        ailc.sweep(resume=cut, trials=3)


def test_the_sobol_indices_in_memory_are_those_the_folder_holds(base, tmp_path, monkeypatch):
    import ailc

    _no_figures(monkeypatch)
    mc = {"samples": 2, "seed": 1, "keys": {"controller.c2": {"uniform": [2.0, 3.0]}}}
    f = _sweep(tmp_path, base, grid=None, monte_carlo=mc, sensitivity="sobol")
    raw = yaml.safe_load(f.read_text())
    del raw["grid"]
    f.write_text(yaml.safe_dump(raw))
    r = ailc.sweep(f, workers=1)
    assert len(r.rows) == 2 * 3 and [i.outcome for i in r.sobol] == ["learning ratio", "pass"]
    r.save(tmp_path / "s")
    held = json.loads((tmp_path / "s" / "sobol.json").read_text())["outcomes"]
    assert held == json.loads(json.dumps([i.to_json() for i in r.sobol]))


def test_bad_input_is_the_commands_one_line_error_and_an_interrupt_says_so(base, tmp_path, monkeypatch):
    import ailc

    with pytest.raises(ailc.AILCError, match=r"^ailc sweep: give a SWEEP file \(or --resume DIR\)$"):
        ailc.sweep()
    with pytest.raises(ailc.AILCError, match=r"^--trials: must be >= 1, got 0$"):
        ailc.sweep(_small_sweep(tmp_path, base), trials=0)
    with pytest.raises(ailc.AILCError, match=r"^--workers: must be >= 1, got 0$"):
        ailc.sweep(_small_sweep(tmp_path, base), workers=0)

    def stop(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("ailc.commands.sweep.run_sweep", stop)
    with pytest.raises(KeyboardInterrupt) as err:
        ailc.sweep(_small_sweep(tmp_path, base), workers=1)
    assert err.value.message == "interrupted; the sweep ran in memory: nothing was written or kept"
    with pytest.raises(KeyboardInterrupt) as err:
        ailc.sweep(_small_sweep(tmp_path, base), workers=1, out=tmp_path / "s")
    assert (
        err.value.message
        == f"interrupted; finished cases are saved. Continue with: ailc sweep --resume {tmp_path / 's'}"
    )
