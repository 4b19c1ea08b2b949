"""Causes found by flying again (ailc.explain): ailc run names the cause of the printed design's
trial-2 divergence (the growth of 1/Delta_k) from a re-flight, within its budget or not at all;
ailc explain RUN agrees, writes its own folder and leaves the run folder as it was; a run that did
not fail has nothing to explain; the budget chooses the narrow suspects first. ``ailc.explain`` of a
campaign in memory is the explanation of its saved folder, and into a folder it writes the
command's bytes."""

from __future__ import annotations

import copy
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_findings_follow_their_rules

import ailc
from ailc.cli import main
from ailc.commands.explain.reflights import FROM_START, FROM_STATE, cost, judge_removal, within
from ailc.core.errors import AILCError
from ailc.core.findings import Experiment, LearningBar
from ailc.scenario.file import parse_scenario

HELD = "1/Delta_k held at trial k-1's"


def _cause(run_dir):
    summary = json.loads((run_dir / "summary.json").read_text())
    return next((f for f in summary["diagnosis"]["findings"] if f["key"] == "cause"), None)


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("explain") / "paper"
    assert main(["run", "paper", "--out", str(out), "--quiet"]) == 1  # trial 2 diverges, by design
    return out


def test_run_names_the_growth_of_the_robust_gain_from_a_re_flight(paper_run):
    f = _cause(paper_run)
    assert f["verdict"] == "yes" and f["numbers"]["saved_by"] == [HELD], f["text"]
    assert f["numbers"]["trial"] == 2 and f["numbers"]["reproduced"]
    # (flown here, now: reproduced bit for bit, not at a tolerance)
    assert f["numbers"]["compared"] == "flown on this host with the same versions: compared bit for bit"
    assert "its cause is the robust gain 1/Delta_k's growth into trial 2" in f["text"]
    assert "(cause)" in (paper_run / "report.md").read_text()
    assert assert_findings_follow_their_rules(paper_run) > 10


def test_explain_agrees_and_leaves_the_run_folder_as_it_was(paper_run, tmp_path, capsys):
    before = {p: p.read_bytes() for p in paper_run.rglob("*") if p.is_file()}
    out = tmp_path / "why"
    assert main(["explain", str(paper_run), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    assert {p: p.read_bytes() for p in paper_run.rglob("*") if p.is_file()} == before
    found = json.loads((out / "explain.json").read_text())
    assert found["finding"]["numbers"]["saved_by"] == _cause(paper_run)["numbers"]["saved_by"]
    assert found["flights"] >= 2 and (out / "explain.md").read_text().startswith("# Why trial 2 failed")
    assert assert_findings_follow_their_rules(out) == 1
    # another trial asked for: trial 1 ran to its end, so there is nothing to explain
    assert main(["explain", str(paper_run), "--trial", "1", "--out", str(tmp_path / "t1"), "--quiet"]) == 0
    assert json.loads((tmp_path / "t1" / "explain.json").read_text())["finding"]["verdict"] == "n/a"
    capsys.readouterr()
    assert main(["explain", str(paper_run), "--trial", "9", "--out", str(tmp_path / "t9")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--trial 9" in err and not (tmp_path / "t9").exists()


def test_the_budget_is_stated_and_never_guessed_past(tmp_path):
    assert main(["run", "paper", "--out", str(tmp_path / "b1"), "--quiet", "--explain-budget", "1"]) == 1
    f = _cause(tmp_path / "b1")
    assert f["verdict"] == "undetermined" and HELD in f["numbers"]["unflown_narrow"]
    assert "beyond the budget" in f["text"]
    assert main(["run", "paper", "--out", str(tmp_path / "b0"), "--quiet", "--explain-budget", "0"]) == 1
    assert _cause(tmp_path / "b0") is None


def test_within_flies_the_narrow_suspects_first_then_the_cheapest_broad():
    narrow, cheap, dear = (
        Experiment("n", ""),
        Experiment("b", "", broad=True),
        Experiment("d", "", broad=True, from_start=True),
    )
    deleted = Experiment("n", "", drop=("disturbances.gust",), from_start=True)
    # (either failure: the saves-it rule reads the recorded trial 1, so trial 1 is not flown again)
    assert cost(dear, 12, "diverged") == 12 and cost(cheap, 12, "missed the learning bar") == 1
    assert within([dear, cheap, narrow], 12, "diverged", 3) == ([None, narrow, cheap], [dear])
    assert within([dear, narrow], 12, "diverged", None) == ([None, narrow, dear], [])
    # a deletion flown from the start: after the narrow ones from the learned state, before the broad
    assert within([dear, cheap, deleted, narrow], 4, "diverged", None)[0] == [
        None,
        narrow,
        deleted,
        cheap,
        dear,
    ]
    assert within([cheap, deleted, narrow], 4, "diverged", 3) == ([None, narrow, cheap], [deleted])


def test_a_run_that_did_not_fail_has_nothing_to_explain(small, tmp_path):
    from conftest import write_yaml

    small["trials"], small["time"] = 2, {"T": 1.0, "dt": 0.001}
    path = write_yaml(tmp_path / "small.yaml", small)
    assert main(["run", str(path), "--out", str(tmp_path / "ok"), "--quiet"]) == 0
    assert _cause(tmp_path / "ok") is None  # nothing failed: no search, no finding
    assert main(["explain", str(tmp_path / "ok"), "--out", str(tmp_path / "why"), "--quiet"]) == 0
    assert json.loads((tmp_path / "why" / "explain.json").read_text())["finding"]["verdict"] == "n/a"


def test_explain_of_a_run_in_memory_is_explain_of_its_folder(tmp_path, monkeypatch, capsys, no_figures):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    r = ailc.run("paper", trials=3, overrides={"time.T": 1.0})  # trial 2 diverges (cheap: 1 s trials)
    e = ailc.explain(r, workers=1, progress=True)
    assert "explain: re-flight 1/" in capsys.readouterr().err
    assert list(work.iterdir()) == [] and e.folder is None and e.run is None and e.exit_code == 0
    assert e.trial == 2 and e.finding.verdict == "yes" and e.finding.numbers["saved_by"] == [HELD]
    assert e.headline.startswith("trial 2 diverged; its cause: the robust gain")
    assert list(e.to_pandas().index) == [o.name for o in e.explanation.outcomes]
    # its saved folder explained: the same explanation; a RunResult with a folder names it
    saved = r.save(tmp_path / "run")
    d = ailc.explain(tmp_path / "run", workers=1)
    assert d.explanation.to_json() == e.explanation.to_json() and d.run == str(tmp_path / "run")
    a, b = e.summary(), d.summary()
    assert a.pop("run") is None and b.pop("run") == str(tmp_path / "run") and a == b
    # into a folder: the function's (of the in-memory campaign) and the command's are the same bytes
    api = ailc.explain(saved, workers=1, out=tmp_path / "api")
    assert main(["explain", str(tmp_path / "run"), "--out", str(tmp_path / "cli"), "--workers", "1"]) == 0
    assert capsys.readouterr().out == f"{tmp_path / 'cli'}/explain.md: {e.headline}\n"
    for name in ("explain.json", "explain.md", "run.json"):
        assert (tmp_path / "api" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert api.folder == tmp_path / "api" and api.summary() == d.summary()
    # a campaign in memory, into the default folder: runs/explain_<scenario name>
    auto = ailc.explain(r, workers=1, out=ailc.AUTO)
    assert auto.folder == Path("runs/explain_paper") and auto.summary()["run"] is None
    assert "A campaign in memory (scenario `paper`)" in (work / "runs/explain_paper/explain.md").read_text()


def test_explain_bad_input_is_the_commands_one_line_error(paper_run, tmp_path, capsys):
    with pytest.raises(AILCError) as err:
        ailc.explain(paper_run, trial=0)
    assert str(err.value) == "--trial: a trial number >= 1, got 0"
    assert main(["explain", str(paper_run), "--trial", "0", "--out", str(tmp_path / "t0")]) == 2
    assert capsys.readouterr().err == "--trial: a trial number >= 1, got 0\n"
    unfinished = tmp_path / "unfinished"
    shutil.copytree(paper_run, unfinished)
    (unfinished / "summary.json").unlink()
    with pytest.raises(AILCError, match="the campaign has not finished .* ailc run --resume"):
        ailc.explain(unfinished, out=tmp_path / "u")
    assert not (tmp_path / "t0").exists() and not (tmp_path / "u").exists()


# --- the one rule of a cause, on failures whose cause is known ------------------------------------

OFF = "disturbances off"


def _one_cause(tiny):
    """tiny with a per-trial initial gamma error of up to 0.05 rad: trial 6 starts 0.0499 rad off, so
    its max|z1| is 10% of trial 1's where the bar asks 5%; deleted, the campaign learns to 2.9%. No
    other removal takes the offset away (the reference halved, c1-c3 halved, ailc init's design all
    start 0.05 rad off): exactly one cause."""
    tiny["disturbances"] = {"initial_error": {"gamma_rad": 0.05, "seed": 3, "per_trial": "vary"}}
    return tiny


def test_a_failure_with_exactly_one_cause_is_named_by_both_its_experiments(tiny, no_figures):
    r = ailc.run(parse_scenario(_one_cause(tiny), "<one cause>", None))
    e = ailc.explain(r, workers=1)
    f = e.finding
    assert e.trial == 6 and e.explanation.failed == "missed the learning bar"
    assert f.verdict == "yes" and f.numbers["saved_by"] == [OFF] and f.numbers["saved_by_broad"] == [], f.text
    assert f.numbers["reproduced"] and "bit for bit" in f.numbers["compared"]
    off = [o for o in e.explanation.outcomes if o.name == OFF]
    assert [o.flown for o in off] == [FROM_STATE, FROM_START] and all(o.saves for o in off)
    first = r.campaign.rows[0]["max_abs_z1"]
    assert off[1].row["trial"] == 6 and off[1].row["max_abs_z1"] <= 0.05 * first  # (the absolute bar)
    assert f"the bar: <= 0.05 x trial 1's {first:.3g}" in off[1].words and "saves it" in off[1].words
    # every other removal leaves trial 6 as far off as the offset, and says so
    others = [o for o in e.explanation.outcomes[1:] if o.saves is not None and o.name != OFF]
    assert others and all(not o.saves and o.words.endswith("not a cause") for o in others)
    assert "Flown from the start (trials 1..6 with the change" in f.text
    assert "its cause is the scenario's initial error (removed by: disturbances off)" in f.text


def _row(trial, z1, rms, diverged=0, stop=10.0):
    return {
        "trial": trial,
        "max_abs_z1": z1,
        "rms_z1": rms,
        "diverged": diverged,
        "stop_time": stop,
        "reason": "x",
    }


def test_a_removal_that_makes_trial_1_worse_does_not_save_trial_k():
    bar = LearningBar("t", z1_ratio=0.2, rms_ratio=0.5)
    first, recorded = _row(1, 0.004, 0.00182), _row(3, 0.0012, 0.000910)  # rms 50% of trial 1's: missed
    missed = "missed the learning bar"
    assert not judge_removal(missed, 3, (recorded,), recorded, first, bar).saves
    # the adaptation frozen: its own trial 1 far worse (rms 0.01: trial 3 would be 9% of it), its
    # trial 3 worse than without (0.000936 vs 0.000910): not a cause
    worse = judge_removal(missed, 3, (_row(3, 0.0008, 0.000936),), recorded, first, bar)
    assert not worse.saves and worse.words.endswith("not a cause")
    assert "rms 0.000936 vs 0.00091 without (the bar: <= 0.5 x trial 1's 0.00182 = 0.00091)" in worse.words
    # both parts read: rms within (0.0009 <= 0.00091) but max|z1| 0.0009 > 0.2 x 0.004 = 0.0008
    assert not judge_removal(missed, 3, (_row(3, 0.0009, 0.0009),), recorded, first, bar).saves
    good = judge_removal(missed, 3, (_row(3, 0.0008, 0.00091),), recorded, first, bar)  # (the ends: inside)
    assert good.saves and good.words.endswith("saves it")
    # flown from the start, it diverged in trial 1: said so, and not a cause
    early = judge_removal(missed, 3, (_row(1, 0.1, 0.1, diverged=1, stop=0.46),), recorded, first, bar)
    assert not early.saves and early.words.startswith("diverges in trial 1 at t = 0.46 s")
    # a diverged trial is saved by running to its end, whatever its ratios
    div = _row(3, 1.0, 1.0, diverged=1, stop=2.5)
    ran = judge_removal("diverged", 3, (_row(3, 0.5, 0.5),), div, first, bar)
    assert ran.saves and "where it diverged at t = 2.5 s without" in ran.words
    assert not judge_removal("diverged", 3, (_row(3, 0.5, 0.5, diverged=1, stop=2.7),), div, first, bar).saves


def test_the_re_flight_as_it_was_must_reproduce_the_recorded_trial(tiny, no_figures):
    from ailc.batch.runner import InlineRunner
    from ailc.commands.explain.reflights import explain as find_cause
    from ailc.core.version import host
    from ailc.flying.sameness import REL_TOL, sameness
    from ailc.judging.verdicts import diagnose

    s = parse_scenario(_one_cause(tiny), "<one cause>", None)
    r = ailc.run(s, explain_budget=0)
    here = host()
    elsewhere = {**here, "cpu": here["cpu"] + " (another)"}

    def explained(scale: float, how):
        c = copy.copy(r.campaign)
        c.rows = [dict(row) for row in c.rows]
        c.rows[5]["rms_z1"] *= scale
        return find_cause(s, c, diagnose(c, s), InlineRunner(), how=how).finding

    assert explained(1.0, sameness(here)).verdict == "yes"
    # the last bit changed: not the same flight on this host, the same on another (at rel. 1e-9)
    nudged = 1.0 + 1e-13
    same_host = explained(nudged, sameness(here))
    assert same_host.verdict == "undetermined" and not same_host.numbers["reproduced"]
    assert "did not come out the same" in same_host.text and "rms_z1 differ" in same_host.text
    other = explained(nudged, sameness(elsewhere))
    assert other.verdict == "yes" and other.numbers["reproduced"]
    assert f"compared at rel. {REL_TOL:g}" in other.text and "cpu differ" in other.numbers["compared"]
    # beyond the tolerance: not the same flight, wherever it was flown
    far = explained(1.0 + 1e-6, sameness(elsewhere))
    assert far.verdict == "undetermined" and "largest relative difference 1e-06" in far.text


def test_explain_flies_the_design_ailc_init_writes_halvings_and_all(tiny, monkeypatch):
    from ailc.commands.explain.reflights import experiments, flight_job, starter_controller, unchanged
    from ailc.commands.init import starter

    # trial 1 "fails" while c1 > 0.6: init halves the first design's c1 = 2 (3 Lbar_a = 2.22) twice
    monkeypatch.setattr(
        starter, "first_trial_trouble", lambda s, plant: "diverged (test)" if s.controller.c1 > 0.6 else None
    )
    made = ailc.init(parse_scenario(tiny, "<tiny>", None))
    c = made.scenario.raw["controller"]
    assert (c["c1"], c["c2"], c["c3"]) == (0.5, 1.0, 0.25) and made.warnings
    assert starter_controller(made.scenario) == starter.controller_block(made.design)
    assert starter_controller(made.scenario)["c1"] == 0.5  # (not the unhalved 2)
    # the case already flies init's design: that experiment is not flown, and says why
    s = made.scenario
    design = next(e for e in experiments(s, 3) if e.name.startswith("the design's numbers"))
    out = flight_job(s.raw, s.source, str(s.base_dir), 3, np.zeros(1), design)
    assert out.rows == () and out.error == "unchanged by it (the scenario already flies it)"
    # a case with other gains is changed by it (and flown)
    other = s.with_overrides({"controller.c1": 0.6})
    assert not unchanged(other, other.with_overrides({"controller": starter_controller(other)}))
