"""``ailc compare`` on JSBSim: a short comparison of scenarios/jsbsim_737.yaml end to end; the
function in memory, saved, and into its folder.

Run with ``python -m pytest -m jsbsim tests/commands/test_compare_jsbsim.py`` (deselected by default).
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest
import yaml

pytestmark = pytest.mark.jsbsim

jsbsim = pytest.importorskip("jsbsim")

from conftest import REPO, numbers, write_yaml  # noqa: E402

import ailc  # noqa: E402
from ailc.cli import main  # noqa: E402
from ailc.commands.compare.sides import CLAIMS, SIDES  # noqa: E402
from ailc.core.fileio import read_npz  # noqa: E402
from ailc.flying.results import CampaignResult  # noqa: E402

SCENARIO = REPO / "scenarios" / "jsbsim_737.yaml"
TRIALS = 3
SECTIONS = ("## 1. Open loop", "## 2. Closed loop", "## 3. The paper's airframe", "## 4. Verdicts")
FIGURES = (
    "cmp_open_loop.png",
    "cmp_open_loop_error.png",
    "cmp_learning.png",
    "cmp_trials.png",
    "cmp_effort.png",
)


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare_jsbsim") / "cmp"
    rc = main(["compare", str(SCENARIO), "--trials", str(TRIALS), "--out", str(out), "--quiet"])
    return out, rc, json.loads((out / "compare.json").read_text())


def test_short_compare_report_has_all_four_sections_and_its_figures(compared):
    out, rc, summary = compared
    assert (
        rc
        == summary["exit_code"]
        == (0 if summary["status"]["jsbsim"] == summary["status"]["reduced"] == "completed" else 1)
    )
    text = (out / "compare.md").read_text()
    for heading in SECTIONS:
        assert heading in text, heading
    for name in FIGURES:
        assert (out / name).stat().st_size > 10_000, name
        assert f"]({name})" in text, name


def test_compare_json_numbers_are_finite(compared):
    _, _, s = compared
    assert all(math.isfinite(x) for x in numbers(s))
    for side in SIDES:
        d = s["closed_loop"][side]["diagnosis"]
        for key in (
            "first_max_abs_z1",
            "last_max_abs_z1",
            "z1_ratio",
            "max_abs_u_overall",
            "final_P1",
            "final_P2",
        ):
            assert isinstance(d[key], float) and math.isfinite(d[key]), (side, key)
        assert set(s["closed_loop"][side]["verdicts"]) == set(CLAIMS)
        assert len(s["closed_loop"][side]["per_trial"]["sat_steps"]) == TRIALS
    for key in ("multistep", "trial1"):
        for state in ("gamma", "alpha", "q"):
            e = s["open_loop"][key]["errors"]["reduced"][state]
            assert e["rms"] > 0 and e["rms"] < e["rms_signal"], (key, state)  # close, but not the same plant
    tw = s["parameters"]["twin"]["properties"]
    assert tw["stable"] and 0.5 < tw["omega_n_radps"] < 5 and 0.1 < tw["zeta"] < 1
    assert s["plants"]["jsbsim"]["u_range"][0] < 0 < s["plants"]["jsbsim"]["u_range"][1]


def test_both_run_folders_are_complete(compared):
    out, _, _ = compared
    for side in SIDES:
        for name in (
            "report.md",
            "summary.json",
            "trials.csv",
            "traces/trial_0001.npz",
            "scenario.yaml",
            "fig02_max_abs_z1.png",
        ):
            assert (out / side / name).is_file(), (side, name)
        result = CampaignResult.load(out / side)
        assert result.trials_run == TRIALS and "sat_steps" in result.columns


def test_twin_is_the_linearisation_at_the_jsbsim_trim(compared):
    out, _, s = compared
    ident = json.loads((out / "identification.json").read_text())
    lin = ident["identification"]["linearisation"]["params"]
    twin = yaml.safe_load((out / "reduced" / "scenario.yaml").read_text())
    for k in ("Lbar_a", "Lbar_0", "M_alpha", "M_q", "M_delta", "M_0", "VT", "g"):
        assert twin["plant"]["params"][k] == lin[k] == s["parameters"]["twin"]["params"][k], k
    assert twin["plant"]["initial_state"] == ident["x0"] and ident["x0"][1] == 0.0
    assert twin["plant"]["uncertainty"] == {"Delta1": [], "Delta2": [], "Delta3": []}
    full = yaml.safe_load((out / "jsbsim" / "scenario.yaml").read_text())
    for key in ("reference", "time", "trials", "divergence"):
        assert twin[key] == full[key], key
    assert {k: v for k, v in twin["controller"].items() if k != "bounds"} == {
        k: v for k, v in full["controller"].items() if k != "bounds"
    }


def test_open_loop_replay_of_trial_1_is_the_closed_loop_trial(compared):
    """Replaying the elevator JSBSim applied in trial 1 flies trial 1 again (bit-identical re-trim)."""
    out, _, _ = compared
    ol = read_npz(out / "open_loop.npz")
    tr = CampaignResult.load(out / "jsbsim").traces[1]
    x_ol = ol["trial1_x_jsbsim"]
    x_cl = np.column_stack([tr["x1"], tr["x2"], tr["x3"]])
    assert np.max(np.abs(x_ol[: len(x_cl)] - x_cl)) < 1e-9


def test_a_trim_failure_is_exit_2_and_writes_nothing(tmp_path, capsys):
    data = yaml.safe_load(SCENARIO.read_text())
    data["plant"]["overrides"] = {"flight_condition": {"altitude_ft": 45000.0}}
    f = write_yaml(tmp_path / "high.yaml", data)
    out = tmp_path / "out"
    assert main(["compare", str(f), "--trials", "1", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "could not trim" in err[0]
    assert not out.exists()


# --- ailc.compare in memory, saved, and into its folder ------------------------------------------------


@pytest.fixture(scope="module")
def two_ways(tmp_path_factory):
    """A 2-trial comparison in memory (from an empty working folder) then saved, and the same flown
    into its folder by the function (as the command does), from that working folder too (a file
    inside it is named relative to it): (in memory, saved, flown, that folder)."""
    here, cwd = tmp_path_factory.mktemp("in_memory"), os.getcwd()
    base = tmp_path_factory.mktemp("two_ways")
    os.chdir(here)
    try:
        in_memory = ailc.compare(SCENARIO, trials=2)
        assert list(here.iterdir()) == []
        flown = ailc.compare(SCENARIO, trials=2, out=base / "flown")
    finally:
        os.chdir(cwd)
    saved = in_memory.save(base / "saved")
    return in_memory, saved, flown, here


def test_in_memory_writes_nothing_and_saves_the_folder_flown_into(two_ways):
    in_memory, saved, flown, here = two_ways
    assert list(here.iterdir()) == [] and in_memory.folder is None and flown.folder.name == "flown"
    a, b = saved.folder, flown.folder
    names = sorted(str(p.relative_to(a)) for p in a.rglob("*") if p.is_file())
    assert names == sorted(str(p.relative_to(b)) for p in b.rglob("*") if p.is_file())
    varying = {f"{side}/{name}" for side in SIDES for name in ("report.md", "summary.json")}
    assert {"open_loop.npz", "jsbsim/checkpoint.npz", "jsbsim/traces/trial_0002.npz"} <= set(names)
    for name in sorted(set(names) - varying):  # the run folders' dates and wall times aside
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    for side in SIDES:
        x, y = (json.loads((d / side / "summary.json").read_text()) for d in (a, b))
        for d in (x, y):
            del d["timing"], d["provenance"]
        assert x == y, side


def test_the_result_is_the_folders_json(two_ways):
    in_memory, saved, flown, _ = two_ways
    on_disk = json.loads((flown.folder / "compare.json").read_text())
    assert in_memory.summary() == saved.summary() == flown.summary() == on_disk
    assert in_memory.exit_code == on_disk["exit_code"] and in_memory.missed == on_disk["missed_bar"]
    assert in_memory.headline == on_disk["headline"] and in_memory.jsbsim.campaign.trials_run == 2
    assert in_memory.reduced.scenario.plant_type == "reduced"
    table = in_memory.to_pandas()
    assert list(table.index) == list(SIDES) and list(table["trials_run"]) == [2, 2]
