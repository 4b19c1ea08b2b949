"""``ailc baselines``: one folder with a run folder per controller, baselines.md and .json;
bad input is one line, exit 2, nothing written. ``ailc.baselines``: in memory it writes nothing;
saved, or flown into a folder, it gives the command's folder (run folders byte for byte)."""

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import same_result_files, write_yaml

import ailc
from ailc.batch.designs import controller_list
from ailc.cli import main
from ailc.commands.baselines.campaigns import beats_from, trials_to_fraction
from ailc.core.errors import AILCError
from ailc.flying.results import CampaignResult

ALL = ["ailc", "ailc_no_learning", "pd_ilc", "lqr", "pid"]


def test_baselines_writes_one_folder_with_every_number(small, chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "s.yaml", small)
    assert main(["baselines", str(f), "--out", "a", "--trials", "3", "--workers", "2", "--quiet"]) == 0
    out = chdir_tmp / "a"
    for kind in ALL:
        for name in ("report.md", "trials.csv", "summary.json", "scenario.yaml", "checkpoint.npz"):
            assert (out / kind / name).is_file(), (kind, name)
        assert CampaignResult.load(out / kind).controller_kind == kind
    for name in (
        "baselines.md",
        "baselines.json",
        "bl_learning_curves.png",
        "bl_last_trial.png",
        "bl_effort.png",
    ):
        assert (out / name).is_file(), name
    s = json.loads((out / "baselines.json").read_text())
    assert s["controllers"] == ALL and s["own"] == "ailc" and set(s["verdicts"]) == set(ALL[1:])
    nl = s["numbers"]["ailc_no_learning"]
    assert nl["first_rms_z1"] == nl["last_rms_z1"] and nl["trials_to_10pct_rms"] is None
    assert s["numbers"]["ailc"]["first_rms_z1"] == nl["first_rms_z1"]  # the same trial 1
    assert s["numbers"]["pd_ilc"]["last_rms_z1"] < s["numbers"]["pd_ilc"]["first_rms_z1"]
    assert s["designs"]["pd_ilc"]["condition_holds"] and s["designs"]["lqr"]["stable"]
    assert s["verdicts"]["ailc_no_learning"]["beats"] is True
    md = (out / "baselines.md").read_text()
    assert "## Verdict" in md and "trials to 10%" in md and "bl_learning_curves.png" in md
    for v in s["verdicts"].values():
        assert v["text"] in md
    # every default-design value with its rule beside it (the basis, the weights, the pid's gains)
    assert s["designs"]["lqr"]["basis"] == s["designs"]["pid"]["basis"] and "Design basis" in md
    for k, w in s["designs"]["lqr"]["weights"].items():
        assert w["rule"].startswith("Bryson: 1/x^2") and f"weight on {k}: " in md
    assert "crossover w_c = " in md and s["designs"]["pid"]["rules"]["crossover"] in md
    assert "unclipped (the plant has no elevator limit)" in md and "[-, -]" not in md  # a reduced plant
    # results do not depend on the runner: inline gives the same numbers
    assert main(["baselines", str(f), "--out", "b", "--trials", "3", "--workers", "1", "--quiet"]) == 0
    assert (out / "baselines.json").read_bytes() == (chdir_tmp / "b" / "baselines.json").read_bytes()


def test_baselines_a_subset_and_resumable_run_folders(small, chdir_tmp):
    f = write_yaml(chdir_tmp / "s.yaml", small)
    assert (
        main(
            [
                "baselines",
                str(f),
                "--out",
                "a",
                "--trials",
                "2",
                "--controllers",
                "lqr",
                "--workers",
                "1",
                "--quiet",
            ]
        )
        == 0
    )
    s = json.loads((chdir_tmp / "a" / "baselines.json").read_text())
    assert s["controllers"] == ["ailc", "lqr"] and not (chdir_tmp / "a" / "pd_ilc").exists()
    # each run folder is a run folder: it can be extended with ailc run --resume
    assert main(["run", "--resume", str(chdir_tmp / "a" / "lqr"), "--quiet"]) == 0


@pytest.mark.parametrize(
    "args, expect",
    [
        (
            ["--controllers", "mpc"],
            "--controllers: unknown controller 'mpc' (choose from: ailc, ailc_no_learning",
        ),
        (["--trials", "0"], "--trials: must be >= 1, got 0"),
        (["--workers", "0"], "--workers: must be >= 1, got 0"),
    ],
)
def test_bad_input_is_one_line_exit_2_nothing_written(small, chdir_tmp, capsys, args, expect):
    f = write_yaml(chdir_tmp / "s.yaml", small)
    assert main(["baselines", str(f), "--out", "a", "--quiet", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expect in err, err
    assert not (chdir_tmp / "a").exists()


def test_bad_scenarios_are_one_line_exit_2(small, chdir_tmp, capsys):
    assert main(["baselines", "nowhere.yaml", "--out", "a"]) == 2
    assert "no such scenario file" in capsys.readouterr().err
    lqr = copy.deepcopy(small)
    lqr["controller"] = {"type": "lqr", "model": dict(small["plant"]["params"])}
    f = write_yaml(chdir_tmp / "l.yaml", lqr)
    assert main(["baselines", str(f), "--out", "a", "--controllers", "ailc_no_learning"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ailc_no_learning reuses the scenario's AILC section" in err
    bad = copy.deepcopy(small)
    bad["controller"]["c1"] = -1
    f = write_yaml(chdir_tmp / "b.yaml", bad)
    assert main(["baselines", str(f), "--out", "a"]) == 2
    assert "controller.c1: must be > 0" in capsys.readouterr().err
    assert not (chdir_tmp / "a").exists()


def test_controller_list_and_the_numbers_rules():
    assert controller_list(None, "ailc") == ALL
    assert controller_list("lqr, pd_ilc", "ailc") == ["ailc", "pd_ilc", "lqr"]
    assert controller_list("pid", "ailc") == ["ailc", "pid"]
    with pytest.raises(AILCError, match="unknown controller"):
        controller_list(",", "ailc")
    assert trials_to_fraction(np.array([1.0, 0.5, 0.1, 0.05])) == 3
    assert trials_to_fraction(np.array([1.0, 0.5])) is None
    assert beats_from(np.array([3.0, 2.0, 1.0, 0.5]), np.array([1.5, 1.5, 1.5, 1.5])) == 3
    assert beats_from(np.array([1.0, 2.0, 1.0]), np.array([1.5, 1.5, 1.5])) == 3
    assert beats_from(np.array([1.0, 2.0]), np.array([1.5, 1.5])) is None


# --- ailc.baselines, the function -------------------------------------------------------------


def _run_folders_alike(a, b, kinds):
    """Each controller's run folder in ``a`` and ``b``: the same results byte for byte, the same
    scenario and summary (but its provenance)."""
    for kind in kinds:
        same_result_files(a / kind, b / kind)
        assert (a / kind / "scenario.yaml").read_bytes() == (b / kind / "scenario.yaml").read_bytes()
        x, y = (json.loads((d / kind / "summary.json").read_text()) for d in (a, b))
        for d in (x, y):
            del d["provenance"], d["timing"]
        assert x == y, kind


@pytest.fixture
def no_report_figures(no_figures, monkeypatch):
    """No figures in the run folders nor beside baselines.md (seconds each; the same files else)."""
    monkeypatch.setattr("ailc.commands.baselines.report.write_figures", lambda out, figures: {})


def test_the_function_in_memory_writes_nothing_and_saves_the_commands_folder(
    tiny, chdir_tmp, no_report_figures
):
    tiny["trials"] = 3
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    r = ailc.baselines(f, controllers=["lqr"], workers=1)
    assert [p.name for p in chdir_tmp.iterdir()] == ["s.yaml"] and r.folder is None and r.paths == {}
    assert isinstance(r, ailc.BaselinesResult) and r.controllers == ["ailc", "lqr"]
    assert r.campaigns["lqr"].controller_kind == "lqr" and r.campaigns["ailc"].trials_run == 3
    assert r.diagnoses["ailc"].bar_met is not r.missed and r.exit_code == 0 and r.tuning is None
    assert r.headline == r.summary()["headline"] and "lqr: " in r.headline
    assert repr(r) == f"BaselinesResult({r.headline}; in memory)"
    table = r.to_pandas()
    assert list(table.index) == r.controllers and table.loc["lqr", "trials_run"] == 3
    assert "per_trial" not in table.columns
    from matplotlib.figure import Figure

    assert len(figures := r.plot()) == 3 and all(isinstance(x, Figure) for x in figures)
    # the command's folder, and the same saved from memory
    argv = ["baselines", str(f), "--out", "cli", "--controllers", "lqr", "--workers", "1", "--quiet"]
    assert main(argv) == 0
    saved = r.save(chdir_tmp / "saved")
    assert (
        saved.folder == chdir_tmp / "saved"
        and saved.paths["document"] == chdir_tmp / "saved" / "baselines.md"
    )
    cli, mine = chdir_tmp / "cli", chdir_tmp / "saved"
    _run_folders_alike(cli, mine, r.controllers)
    for name in ("baselines.json", "baselines_plan.json", "baselines.md"):
        assert (cli / name).read_bytes() == (mine / name).read_bytes(), name
    assert r.summary() == json.loads((cli / "baselines.json").read_text())
    assert sorted(p.name for p in cli.iterdir()) == sorted(p.name for p in mine.iterdir())
    # the saved folder's run folders are run folders: ailc run --resume extends one
    assert main(["run", "--resume", str(mine / "lqr"), "--trials", "4", "--quiet"]) == 0


def test_the_function_into_a_folder_is_the_command_and_tunes(tiny, chdir_tmp, capsys, no_report_figures):
    tiny["trials"] = 2
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    argv = ["baselines", str(f), "--controllers", "pid", "--tune", "2", "--workers", "1"]
    assert main([*argv, "--out", "cli"]) == 0
    said = capsys.readouterr().out.strip()
    r = ailc.baselines(f, controllers="pid", tune=2, workers=1, out=ailc.AUTO)
    assert r.folder == Path("runs/baselines_small") and said == f"cli/baselines.md: {r.headline}"
    assert "; tuned (rms z1, rad): ailc " in r.headline and r.headline.startswith(r.summary()["headline"])
    cli, mine = chdir_tmp / "cli", chdir_tmp / r.folder
    _run_folders_alike(cli, mine, ["ailc", "pid"])
    for name in (
        "baselines.json",
        "tuning.json",
        "tuning.md",
        "tuning/pid/e0001.yaml",
        "tuning/ailc/tuned.yaml",
    ):
        assert (cli / name).read_bytes() == (mine / name).read_bytes(), name
    t = r.tuning.summary
    assert t == json.loads((cli / "tuning.json").read_text()) and t["budget"] == 2
    assert [e.eval for e in r.tuning.results["pid"].evaluations] == ["e0001", "e0002"]
    # saved again from the result: the same folder
    again = r.save(chdir_tmp / "again")
    assert (again.folder / "tuning.json").read_bytes() == (cli / "tuning.json").read_bytes()
    assert (again.folder / "tuning" / "pid" / "e0002.yaml").is_file()


def test_the_functions_exit_code_and_strict(tiny, chdir_tmp, no_report_figures):
    """The scenario's own controller learns nothing (ailc_no_learning): its learning bar missed,
    what --strict exits 4 on; every campaign complete: exit code 0."""
    tiny["trials"], tiny["controller"]["type"] = 2, "ailc_no_learning"
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    r = ailc.baselines(f, controllers=["lqr"], workers=1)
    assert r.controllers == ["ailc_no_learning", "lqr"] and not r.diagnoses["ailc_no_learning"].bar_met
    assert r.missed and r.exit_code == 0 and r.strict_exit_code(True) == 4 and r.strict_exit_code(False) == 0
    assert r.summary()["missed_bar"] is True and r.summary()["exit_code"] == 0
    argv = ["baselines", str(f), "--controllers", "lqr", "--workers", "1", "--quiet", "--out", "a"]
    assert main([*argv, "--strict"]) == 4 and main(argv) == 0


@pytest.mark.parametrize(
    "kw, expect",
    [
        (
            {"controllers": ["mpc"]},
            "--controllers: unknown controller 'mpc' (choose from: ailc, ailc_no_learning",
        ),
        (
            {"controllers": "mpc"},
            "--controllers: unknown controller 'mpc' (choose from: ailc, ailc_no_learning",
        ),
        ({"controllers": [1]}, "--controllers: a list of controller names, got [1]"),
        ({"tune": 0}, "--tune: 0 is outside [1, 10000]"),
        ({"tune": "ten"}, "--tune: 'ten' is not a whole number"),
        ({"trials": 0}, "--trials: must be >= 1, got 0"),
        ({"workers": 0}, "--workers: must be >= 1, got 0"),
        ({"dask": "local:1"}, "--dask: only with --sweep or --tune"),
        ({"sweep": "x", "tune": 2}, "--tune and --sweep: one at a time"),
        ({"sweep": " "}, "--sweep: must not be empty"),
        ({"out": " "}, "--out: must not be empty"),
        (
            {"sweep": "paper_tuned_assumption3", "overrides": {"controller.c1": 20}},
            "the sweep flies around the scenario's file; overrides= are not applied",
        ),
    ],
)
def test_the_functions_bad_input_is_the_commands_message(small, chdir_tmp, kw, expect):
    f = write_yaml(chdir_tmp / "s.yaml", small)
    with pytest.raises(AILCError) as err:
        ailc.baselines(f, **kw)
    assert expect in str(err.value) and "\n" not in str(err.value)
    assert [p.name for p in chdir_tmp.iterdir()] == ["s.yaml"]
