"""Campaigns: error falls over trials, bit-identical reruns, resume after a kill, clean stop on divergence."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import REPO, same_result_files, write_yaml

from ailc.cli import main
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult
from ailc.scenario.file import parse_scenario


def test_tracking_error_falls(small, tmp_path):
    """8 trials of the small scenario: max|z1| and rms(z1) fall in every trial; at trial 8
    max|z1| <= 0.0477 rad and rms(z1) <= 0.0256 rad (measured 0.04629 and 0.02484, +3 %;
    trial 1: 0.471 and 0.182). The old bar, max|z1| < 20 % of trial 1's (0.094 rad), passed
    wrong laws that this one fails: P laws removed (+5.4 % at trial 8), P1 sign flipped (+8.7 %),
    alpha1_dot dropped from eq. 22 (+16 %), the robust term dropped from eq. 21 (+43 %)."""
    s = parse_scenario(small)
    result = run_campaign(s, tmp_path)
    z, rms = result.column("max_abs_z1"), result.column("rms_z1")
    assert result.success and result.trials_run == 8
    assert np.all(np.diff(z) < 0) and np.all(np.diff(rms) < 0)
    assert z[-1] <= 0.0477 and rms[-1] <= 0.0256


def test_kept_traces_are_first_last_and_listed(small, tmp_path):
    result = run_campaign(parse_scenario(small), tmp_path)
    assert sorted(result.traces) == [1, 3, 8]
    assert result.traces[8].data.shape == (3000, 13)


def test_same_scenario_twice_is_bit_identical(small, chdir_tmp):
    f = write_yaml(chdir_tmp / "s.yaml", small)
    assert main(["run", str(f), "--out", "a", "--quiet"]) == 0
    assert main(["run", str(f), "--out", "b", "--quiet"]) == 0
    same_result_files(chdir_tmp / "a", chdir_tmp / "b")


@pytest.mark.parametrize("half_row", [False, True], ids=["clean-stop", "row-past-checkpoint"])
def test_resume_after_interrupt_in_process(small, tmp_path, half_row):
    """Interrupted after trial 4 (and, in the second case, killed while appending the next
    row, after the checkpoint): the resumed campaign ends identical to an uninterrupted one."""
    s = parse_scenario(small)
    ref = run_campaign(s, tmp_path / "ref")
    ref.save(tmp_path / "ref")

    def boom(k, K, row):
        if k == 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_campaign(s, tmp_path / "cut", progress=boom)
    if half_row:
        with open(tmp_path / "cut" / "trials.csv", "a") as f:
            f.write("5,0.123,half a row")
    resumed = run_campaign(s, tmp_path / "cut", resume=True)
    resumed.save(tmp_path / "cut")
    same_result_files(tmp_path / "ref", tmp_path / "cut")


def test_resume_after_sigkill(small, chdir_tmp):
    small["trials"] = 300
    f = write_yaml(chdir_tmp / "s.yaml", small)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    cmd = [sys.executable, "-m", "ailc", "run", str(f), "--quiet"]
    proc = subprocess.Popen(cmd + ["--out", "cut"], env=env)
    ck = chdir_tmp / "cut" / "trials.csv"
    deadline = time.time() + 120
    while time.time() < deadline and (not ck.exists() or len(ck.read_text().splitlines()) < 6):
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (chdir_tmp / "cut" / "summary.json").exists(), "finished before it could be killed"
    assert subprocess.run(cmd[:3] + ["run", "--resume", "cut", "--quiet"], env=env).returncode == 0
    assert subprocess.run(cmd + ["--out", "ref"], env=env).returncode == 0
    same_result_files(chdir_tmp / "ref", chdir_tmp / "cut")


def test_resume_can_extend_a_finished_campaign(small, tmp_path):
    s = parse_scenario(small)
    full = run_campaign(s.with_overrides({"trials": 10}), tmp_path / "full")
    run_campaign(s.with_overrides({"trials": 6}), tmp_path / "ext")
    ext = run_campaign(s.with_overrides({"trials": 10}), tmp_path / "ext", resume=True)
    assert [r["max_abs_z1"] for r in ext.rows] == [r["max_abs_z1"] for r in full.rows]
    np.testing.assert_array_equal(ext.state, full.state)


def test_divergence_stops_cleanly_with_exit_1(small, chdir_tmp, capsys):
    # The paper's printed P sign, no floor and no projection: unstable within a few trials.
    small["controller"]["p_law_sign"] = "as_printed"
    small["controller"]["delta_k"] = {"a": 1.0, "l": 2}
    del small["controller"]["projection"]
    small["trials"] = 50
    f = write_yaml(chdir_tmp / "s.yaml", small)
    assert main(["run", str(f), "--out", "d", "--quiet"]) == 1
    res = CampaignResult.load(chdir_tmp / "d")
    k = res.trials_run
    assert res.status == "diverged" and 1 <= k < 50
    assert res.rows[-1]["diverged"] == 1 and all(r["diverged"] == 0 for r in res.rows[:-1])
    assert res.rows[-1]["reason"]
    assert k in res.traces
    report = (chdir_tmp / "d" / "report.md").read_text()
    assert f"trial {k} diverged" in report and "fig02_max_abs_z1.png" in report


def test_bad_resume_folder(chdir_tmp, capsys):
    assert main(["run", "--resume", "nowhere"]) == 2
    assert "not a run folder" in capsys.readouterr().err


def test_a_state_beyond_its_bound_stops_the_trial_and_names_it(small, tmp_path):
    small["divergence"] = {"max_abs_state": [10.0, 0.05, 100.0]}  # alpha may not pass 0.05 rad
    res = run_campaign(parse_scenario(small), tmp_path)
    row = res.rows[-1]
    assert res.status == "diverged" and res.trials_run == 1
    assert row["reason"].startswith("|alpha| = ") and "0.05" in row["reason"]
    assert np.isfinite(row["max_abs_z1"]) and row["samples"] < 3000
    # the refused sample is recorded with its state, the controller's columns NaN
    last = res.traces[1].data[-1]
    assert abs(last[2]) > 0.05 and np.isnan(last[5:]).all()
