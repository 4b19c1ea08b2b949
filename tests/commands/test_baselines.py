"""``ailc baselines``: one folder with a run folder per controller, baselines.md and .json;
bad input is one line, exit 2, nothing written."""

import copy
import json

import numpy as np
import pytest
from conftest import write_yaml

from ailc.batch.designs import controller_list
from ailc.cli import main
from ailc.commands.baselines.baselines import beats_from, trials_to_fraction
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
