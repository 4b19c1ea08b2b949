"""``ailc baselines --sweep``: every controller over the same cases (common random numbers), the
pass rate per controller with its Clopper-Pearson bound, the own controller's wins and losses;
``controller.type`` as a sweep axis with each type's default design; bad input is one line."""

import copy
import csv
import json

import pytest
import scipy.stats
import yaml
from conftest import write_yaml
from support import check_gfm

import ailc
from ailc.batch.cases import load_sweep
from ailc.batch.designs import baseline_scenarios, plant_facts
from ailc.cli import main
from ailc.commands.baselines.sweep import outcome
from ailc.scenario.file import load_scenario

ALL = ["ailc", "ailc_no_learning", "pd_ilc", "lqr", "pid"]


@pytest.fixture
def base(small, tmp_path):
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.5, "dt": 0.001}, {"keep": []}
    return write_yaml(tmp_path / "base.yaml", raw)


def _sweep(tmp_path, base, **extra):
    raw = {
        "name": "t",
        "base": str(base),
        "grid": {"plant.params.M_delta": [1.0, 1.36]},
        "monte_carlo": {
            "samples": 1,
            "seed": 3,
            "keys": {"reference.amplitude": {"uniform": [0.5, 1.0]}, "controller.c1": {"uniform": [20, 25]}},
        },
        "pass": {"rms_ratio": 0.5},
    }
    raw.update(extra)
    return write_yaml(tmp_path / "sweep.yaml", raw)


def _csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_every_controller_flies_the_same_cases(base, tmp_path, capsys):
    f = _sweep(tmp_path, base)
    out = tmp_path / "b"
    assert (
        main(["baselines", str(base), "--sweep", str(f), "--out", str(out), "--workers", "2", "--quiet"]) == 0
    )
    rows = _csv(out / "baselines_sweep.csv")
    assert [r["controller"] for r in rows] == [k for k in ALL for _ in range(2)]
    keys = ["plant.params.M_delta", "reference.amplitude", "controller.c1"]
    for cid in ("c0001", "c0002"):
        mine = [r for r in rows if r["case"] == cid]
        assert len({tuple(r[k] for k in keys) for r in mine}) == 1  # the same values for all
        flown = {
            r["controller"]: yaml.safe_load((out / "cases" / f"{r['flown_case']}.yaml").read_text())
            for r in mine
        }
        for kind, s in flown.items():  # what each flew: the values, and its own section
            assert s["controller"].get("type", "ailc") == kind
            assert s["reference"]["amplitude"] == flown["ailc"]["reference"]["amplitude"]
            assert s["plant"] == flown["ailc"]["plant"]
        assert (
            flown["ailc_no_learning"]["controller"]["c1"]
            == flown["ailc"]["controller"]["c1"]
            == pytest.approx(float(mine[0]["controller.c1"]))
        )
        assert "c1" not in flown["lqr"]["controller"]
    assert len({r["plant.params.M_delta"] for r in rows}) == 2
    s = json.loads((out / "baselines_sweep.json").read_text())
    assert s["controllers"] == ALL and s["sweep"]["cases"] == 2
    for kind in ALL:
        mine = [r for r in rows if r["controller"] == kind]
        k, n = sum(int(r["pass"]) for r in mine), len(mine)
        c = s["controllers_summary"][kind]
        assert (c["passed"], c["cases"]) == (k, n)
        exact = scipy.stats.beta.ppf(0.05, k, n - k + 1) if k else 0.0
        assert c["pass_rate_lower_95"] == pytest.approx(exact, rel=1e-9, abs=1e-12)
    # wins and losses, from the rows: the smaller last rms z1 wins
    own = {r["case"]: float(r["rms_last"]) for r in rows if r["controller"] == "ailc"}
    for kind in ALL[1:]:
        theirs = {r["case"]: float(r["rms_last"]) for r in rows if r["controller"] == kind}
        comp = s["comparisons"][kind]
        assert comp["wins"] == [c for c in own if own[c] < theirs[c]]
        assert comp["losses"] == [c for c in own if own[c] > theirs[c]]
    assert s["comparisons"]["ailc_no_learning"]["wins"] == ["c0001", "c0002"]  # learning helps
    assert s["comparisons"]["pd_ilc"]["losses"]  # in 2 trials of 0.5 s, the PD-ILC is ahead
    md = (out / "baselines_sweep.md").read_text()
    assert check_gfm(md) >= 3 and "## Pass rate" in md and "## Wins and losses" in md
    assert "(bls_last_rms.png)" in md and (out / "bls_last_rms.png").stat().st_size > 1000
    assert f"| ailc | {s['controllers_summary']['ailc']['passed']} of 2 |" in md
    assert "for `ailc_no_learning`, `lqr`, `pid` the error fell below" in md  # (pd_ilc learns)
    # the rows do not depend on the runner; the sweep's base is replaced by the scenario (and said so)
    other = yaml.safe_load(base.read_text())
    other["plant"]["params"]["M_alpha"] = 0.3
    g = _sweep(tmp_path, write_yaml(tmp_path / "other.yaml", other))
    assert (
        main(
            [
                "baselines",
                str(base),
                "--sweep",
                str(g),
                "--out",
                str(tmp_path / "b1"),
                "--workers",
                "1",
                "--controllers",
                "lqr",
                "--quiet",
            ]
        )
        == 0
    )
    assert "other.yaml` replaced by the scenario" in (tmp_path / "b1" / "baselines_sweep.md").read_text()
    one = _csv(tmp_path / "b1" / "baselines_sweep.csv")
    assert [r["controller"] for r in one] == ["ailc", "ailc", "lqr", "lqr"]
    drop = lambda r: {k: v for k, v in r.items() if k != "flown_case"}  # noqa: E731
    assert [drop(r) for r in one] == [drop(r) for r in rows if r["controller"] in ("ailc", "lqr")]


def test_a_diverged_campaign_loses():
    ok = {"error": "", "diverged": 0, "rms_last": 0.2}
    better = {**ok, "rms_last": 0.1}
    gone = {"error": "", "diverged": 1, "rms_last": 0.01}  # (its last complete trial was small)
    failed = {"error": "RuntimeError: x", "diverged": 0, "rms_last": float("nan")}
    assert outcome(better, ok) == "win" and outcome(ok, better) == "loss" and outcome(ok, ok) == "tie"
    assert outcome(ok, gone) == "win" and outcome(gone, ok) == "loss" and outcome(gone, failed) == "tie"
    assert outcome(failed, ok) == "loss"


def test_controller_type_as_a_sweep_axis(base, tmp_path):
    f = _sweep(tmp_path, base, grid={"controller.type": ["ailc", "lqr"]})
    spec = load_sweep(f)
    cases = spec.cases()
    assert [c.scenario.controller_type for c in cases] == ["ailc", "lqr"]
    nominal = load_scenario(base)
    lqr = baseline_scenarios(nominal, ["lqr"], plant_facts(nominal))["lqr"].raw["controller"]
    assert cases[1].scenario.raw["controller"] == lqr  # the default design, as baselines'
    assert cases[0].scenario.raw["controller"]["c1"] == cases[0].values["controller.c1"]
    assert main(["sweep", str(f), "--out", str(tmp_path / "s"), "--workers", "1", "--quiet"]) == 0
    rows = _csv(tmp_path / "s" / "sweep.csv")
    assert [r["controller.type"] for r in rows] == ["ailc", "lqr"]
    assert all(r["trials_run"] == "2" for r in rows)
    # a Monte Carlo choice of types: each case's type drawn, its default design flown
    g = _sweep(
        tmp_path,
        base,
        grid={"plant.params.M_delta": [1.0]},
        monte_carlo={"samples": 6, "seed": 1, "keys": {"controller.type": {"choice": ["pid", "ailc"]}}},
    )
    drawn = load_sweep(g).cases()
    assert {c.scenario.controller_type for c in drawn} == {"pid", "ailc"}
    assert all(c.scenario.controller_type == c.values["controller.type"] for c in drawn)


@pytest.mark.parametrize(
    "extra, key",
    [
        ({"grid": {"controller.type": ["ailc", "nope"]}}, "grid.controller.type"),
        (
            {"monte_carlo": {"samples": 2, "seed": 1, "keys": {"controller.type": {"uniform": [0, 1]}}}},
            "monte_carlo.keys.controller.type",
        ),
    ],
)
def test_a_bad_type_axis_is_one_line_naming_the_key(base, tmp_path, capsys, extra, key):
    f = _sweep(tmp_path, base, **extra)
    assert main(["sweep", str(f), "--out", str(tmp_path / "s"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{f}: {key}:" in err and not (tmp_path / "s").exists()


@pytest.mark.parametrize(
    "extra, args, expect",
    [
        ({}, ["--sweep", "no_such_sweep"], "no_such_sweep"),
        (
            {"grid": {"controller.type": ["ailc", "lqr"]}},
            [],
            "sweep.yaml: grid.controller.type: ailc baselines --sweep varies the controller itself",
        ),
        ({"grid": {"plant.params.M_delta": [-1.0]}}, [], "sweep.yaml: plant.params.M_delta"),
        ({}, ["--dask", "local:1", "--sweep", ""], "--sweep: must not be empty"),
    ],
)
def test_bad_input_is_one_line_exit_2_nothing_written(base, tmp_path, capsys, extra, args, expect):
    f = _sweep(tmp_path, base, **extra)
    argv = ["baselines", str(base), "--out", str(tmp_path / "b"), "--quiet"]
    argv += args if "--sweep" in args else ["--sweep", str(f), *args]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and expect in err, err
    assert not (tmp_path / "b").exists()
    assert main(["baselines", str(base), "--dask", "local:1", "--out", str(tmp_path / "b")]) == 2


def test_an_interrupt_or_a_failing_report_leaves_nothing(base, tmp_path, capsys, monkeypatch):
    import ailc.commands.baselines.sweep as bsw

    f = _sweep(tmp_path, base)
    calls = []

    def cut(*args, **kw):  # interrupted once the cases have flown, before the report
        real(*args, **kw)
        calls.append(1)
        raise KeyboardInterrupt

    real = bsw.run_sweep
    monkeypatch.setattr(bsw, "run_sweep", cut)
    argv = [
        "baselines",
        str(base),
        "--sweep",
        str(f),
        "--out",
        str(tmp_path / "b"),
        "--workers",
        "1",
        "--controllers",
        "lqr",
        "--quiet",
    ]
    assert main(argv) == 130 and calls
    assert "nothing in" in capsys.readouterr().err and not (tmp_path / "b").exists()
    monkeypatch.setattr(bsw, "run_sweep", real)
    import ailc.commands.baselines.sweep_report as report

    monkeypatch.setattr(report, "render_baseline_sweep", lambda *a: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        main(argv)
    assert not (tmp_path / "b").exists()


def _files(folder):
    """Every file of a folder but its marker and figure, by relative path: its bytes (the JSON
    summary's without its timing and provenance)."""
    out = {}
    for p in sorted(folder.rglob("*")):
        rel = str(p.relative_to(folder))
        if p.is_dir() or rel in ("run.json", "bls_last_rms.png"):
            continue
        out[rel] = p.read_bytes()
        if rel == "baselines_sweep.json":
            s = json.loads(out[rel])
            del s["timing"], s["provenance"]
            out[rel] = s
    return out


def test_the_function_into_a_folder_is_the_command_and_saves_alike(base, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("ailc.commands.baselines.sweep_report.write_figures", lambda out, figures: {})
    f = _sweep(tmp_path, base)
    argv = ["baselines", str(base), "--sweep", str(f), "--controllers", "lqr", "--workers", "1"]
    assert main([*argv, "--out", str(tmp_path / "cli")]) == 0
    said = capsys.readouterr().out.strip()
    r = ailc.baselines(base, sweep=f, controllers=["lqr"], workers=1, out=tmp_path / "fn")
    assert isinstance(r, ailc.BaselineSweepResult) and r.folder == tmp_path / "fn"
    assert said == f"{tmp_path / 'cli'}/baselines_sweep.md: {r.headline}"
    cli = _files(tmp_path / "cli")
    assert "cases/c0004.json" in cli and "baselines_sweep.csv" in cli
    mine = _files(tmp_path / "fn")
    md = "baselines_sweep.md"  # (it names its folder in the re-run commands)
    assert mine.pop(md).replace(b"/fn/", b"/cli/") == cli.pop(md) and mine == cli
    saved = r.save(tmp_path / "saved")
    again = _files(tmp_path / "saved")
    assert (
        again.pop(md).replace(b"/saved/", b"/cli/") == (tmp_path / "cli" / md).read_bytes() and again == cli
    )
    assert saved.folder == tmp_path / "saved"
    memory = ailc.baselines(base, sweep=f, controllers=["lqr"], workers=1)  # in memory: nothing written
    assert memory.folder is None and memory.rows == r.rows
    memory.save(tmp_path / "from_memory")
    kept = _files(tmp_path / "from_memory")
    assert kept.pop(md).replace(b"/from_memory/", b"/cli/") == (tmp_path / "cli" / md).read_bytes()
    assert kept == cli
    s = r.summary()
    del s["timing"], s["provenance"]
    assert s == cli["baselines_sweep.json"]
    assert r.controllers == ["ailc", "lqr"] and set(r.pass_rates) == {"ailc", "lqr"}
    assert r.comparisons["lqr"] == s["comparisons"]["lqr"] and r.exit_code == 0
    assert r.missed == (s["controllers_summary"]["ailc"]["passed"] < 2)
    table = r.to_pandas()
    assert len(table) == 4 and table.loc[("lqr", "c0002"), "flown_case"] == "c0004"
