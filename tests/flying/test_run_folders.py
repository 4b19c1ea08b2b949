"""Issue 13, the seven data-loss items: nothing in a folder is lost, half-written or mixed.

Each test names its item. The campaigns are the small scenario cut to 0.5 s trials, and the
figures are not drawn (``no_figures``), so that the whole file takes a few seconds.
"""

from __future__ import annotations

import copy
import os
import shutil

import numpy as np
import pytest
from conftest import write_yaml
from support import interrupt_at, interrupted_run, one_line_error, same_results, snapshot

import ailc
from ailc.cli import main
from ailc.core.fileio import FolderLock, read_npz

pytestmark = pytest.mark.usefixtures("no_figures")

# --- 1 ------------------------------------------------------------------------------------------


def test_1_a_run_folders_own_scenario_into_its_own_folder(tiny, chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["run", str(f), "--out", "D", "--quiet"]) == 0
    first = snapshot(chdir_tmp / "D")
    assert main(["run", "D/scenario.yaml", "--out", "D", "--quiet"]) == 0
    again = snapshot(chdir_tmp / "D")
    assert again["scenario.yaml"] == f.read_bytes()
    for name in ("trials.csv", "traces/trial_0001.npz", "traces/trial_0006.npz"):
        assert again[name] == first[name], name
    assert main(["run", "--resume", "D", "--quiet"]) == 0  # and it is still a run folder


# --- 2 ------------------------------------------------------------------------------------------


def test_2_a_run_that_fails_before_its_first_trial_leaves_the_old_results(tiny, chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["run", str(f), "--out", "D", "--quiet"]) == 0
    before = snapshot(chdir_tmp / "D")
    bad = copy.deepcopy(tiny)
    bad["controller"]["projection"] = {"P_from_assumption3": True}  # no bounds: only run found it
    g = write_yaml(chdir_tmp / "bad.yaml", bad)
    assert main(["run", str(g), "--out", "D", "--quiet"]) == 2
    one_line_error(capsys, "controller.projection.P_from_assumption3")
    assert snapshot(chdir_tmp / "D") == before
    assert not [p for p in chdir_tmp.iterdir() if p.name.startswith(".D.")]  # no staging folder left


def test_2_old_results_are_replaced_as_a_whole(tiny, chdir_tmp):
    """A new run into an old folder: after its checks, the folder is swapped whole, and an
    interrupted new run leaves the new (resumable) folder, never a mix of the two."""
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["run", str(f), "--out", "D", "--quiet", "--trials", "2"]) == 0
    tiny["controller"]["c1"] = 20.0
    g = write_yaml(chdir_tmp / "t.yaml", tiny)
    assert main(["run", str(g), "--out", "D", "--quiet", "--trials", "3"]) == 0
    assert (chdir_tmp / "D" / "scenario.yaml").read_bytes() == g.read_bytes()
    assert main(["run", str(g), "--out", "R", "--quiet", "--trials", "3"]) == 0
    same_results(chdir_tmp / "D", chdir_tmp / "R")
    assert snapshot(chdir_tmp / "D").keys() == snapshot(chdir_tmp / "R").keys()


# --- 3 ------------------------------------------------------------------------------------------


def test_3_trials_are_recorded_resume_continues_to_them_extends_and_never_shrinks(
    tiny, chdir_tmp, capsys, monkeypatch
):
    f = write_yaml(chdir_tmp / "s.yaml", tiny)  # the scenario says 6 trials
    for n in (4, 7):
        assert main(["run", str(f), "--out", f"ref{n}", "--trials", str(n), "--quiet"]) == 0
    with monkeypatch.context() as m:
        interrupt_at(m, 2)
        assert main(["run", str(f), "--out", "D", "--trials", "4", "--quiet"]) == 130
    err = capsys.readouterr().err
    assert "interrupted after trial 2 of 4; trials 1-2 are saved. Continue with: ailc run --resume D" in err
    assert main(["run", "--resume", "D", "--quiet"]) == 0  # to the 4 planned, not 6
    same_results(chdir_tmp / "D", chdir_tmp / "ref4")
    assert main(["run", "--resume", "D", "--quiet"]) == 0  # a finished run stays finished
    same_results(chdir_tmp / "D", chdir_tmp / "ref4")
    before = snapshot(chdir_tmp / "D")
    for n, expect in ((3, "4 trials are done already"), (4, None)):
        code = main(["run", "--resume", "D", "--trials", str(n), "--quiet"])
        assert code == (2 if expect else 0)
        if expect:
            one_line_error(capsys, f"--trials {n}: ", expect, "never cut shorter")
            assert snapshot(chdir_tmp / "D") == before
    assert main(["run", "--resume", "D", "--trials", "7", "--quiet"]) == 0  # explicit extension
    same_results(chdir_tmp / "D", chdir_tmp / "ref7")
    assert not (chdir_tmp / "D" / "traces" / "trial_0004.npz").exists()  # no stale last trace
    assert sorted(p.name for p in (chdir_tmp / "D" / "traces").iterdir()) == sorted(
        p.name for p in (chdir_tmp / "ref7" / "traces").iterdir()
    )
    assert main(["run", "--resume", "D", "--quiet"]) == 0  # the plan is now 7
    same_results(chdir_tmp / "D", chdir_tmp / "ref7")


# --- 4 ------------------------------------------------------------------------------------------


def test_4_the_digest_covers_the_package_version(tiny, chdir_tmp, capsys, monkeypatch):
    """(The aircraft profile and model files: tests/jsbsim_bridge/test_bad_input_jsbsim.py.)"""
    interrupted_run(tiny, chdir_tmp, capsys, monkeypatch, 2)
    before = snapshot(chdir_tmp / "D")
    monkeypatch.setattr(ailc.core.version, "__version__", "99.0")
    assert main(["run", "--resume", "D", "--quiet"]) == 2
    one_line_error(
        capsys, "D: the ailc version changed since checkpoint.npz was written", "cannot be resumed"
    )
    assert snapshot(chdir_tmp / "D") == before


# --- 5 ------------------------------------------------------------------------------------------


def test_5_a_folder_in_use_is_refused_naming_the_holder(tiny, chdir_tmp, capsys, monkeypatch):
    f = interrupted_run(tiny, chdir_tmp, capsys, monkeypatch, 2)
    before = snapshot(chdir_tmp / "D")
    holder = FolderLock(chdir_tmp / "D")  # as another ailc process holds it
    try:
        for argv in (["run", str(f), "--out", "D"], ["run", "--resume", "D"]):
            assert main(argv + ["--quiet"]) == 2
            one_line_error(capsys, "D: in use by another ailc command", f"(pid {os.getpid()})")
        assert snapshot(chdir_tmp / "D") == {**before, ".ailc.lock": f"{os.getpid()}\n".encode()}
    finally:
        holder.release()
    assert not (chdir_tmp / "D" / ".ailc.lock").exists()
    assert main(["run", "--resume", "D", "--quiet"]) == 0
    assert not (chdir_tmp / "D" / ".ailc.lock").exists()  # removed at the end


# --- 6 ------------------------------------------------------------------------------------------


def test_6_a_folder_that_is_not_a_run_folder_is_refused(tiny, chdir_tmp, capsys):
    d = chdir_tmp / "mine"
    (d / "traces").mkdir(parents=True)
    for name in ("report.md", "summary.json", "fig01.png", "traces/x.npz"):
        (d / name).write_text("my own work")
    before = snapshot(d)
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["run", str(f), "--out", "mine", "--quiet"]) == 2
    one_line_error(capsys, "mine: not empty and not an ailc folder", "nothing in it was changed")
    tiny["output"] = "mine"
    g = write_yaml(chdir_tmp / "t.yaml", tiny)
    for argv in (["validate", str(g)], ["run", str(g), "--quiet"]):
        assert main(argv) == 2
        one_line_error(capsys, "mine: not empty and not an ailc folder")
    assert snapshot(d) == before
    tiny["output"] = ""
    g = write_yaml(chdir_tmp / "e.yaml", tiny)
    for argv in (["validate", str(g)], ["run", str(g)]):
        assert main(argv) == 2
        one_line_error(capsys, "output: must not be empty")
    assert main(["run", str(f), "--out", ""]) == 2
    one_line_error(capsys, "--out: must not be empty")
    assert sorted(p.name for p in chdir_tmp.iterdir()) == ["e.yaml", "mine", "s.yaml", "t.yaml"]


# --- 7 ------------------------------------------------------------------------------------------


def test_7_a_missing_piece_of_a_run_folder_is_an_error_naming_it(tiny, chdir_tmp, capsys, monkeypatch):
    interrupted_run(tiny, chdir_tmp, capsys, monkeypatch, 3)
    shutil.rmtree(chdir_tmp / "D" / "traces")
    before = snapshot(chdir_tmp / "D")
    assert main(["run", "--resume", "D", "--quiet"]) == 2
    one_line_error(capsys, "D/traces/trial_0001.npz: missing", "ailc run D/scenario.yaml --out D")
    assert snapshot(chdir_tmp / "D") == before
    assert main(["run", "D/scenario.yaml", "--out", "D", "--quiet"]) == 0  # what the message says
    assert sorted(p.name for p in (chdir_tmp / "D" / "traces").iterdir()) == [
        "trial_0001.npz",
        "trial_0002.npz",
        "trial_0006.npz",
    ]
    assert np.isfinite(read_npz(chdir_tmp / "D" / "traces" / "trial_0001.npz")["data"]).any()


# --- checkpoints by time (issue 12) ---------------------------------------------------------------


def test_a_resume_after_skipped_checkpoints_gives_the_uninterrupted_result(tiny, chdir_tmp, monkeypatch):
    """Checkpoints are written by time, not after every trial: a SIGKILL after trial 5, when only
    trial 1's checkpoint is written (the folder copied as the kill leaves it: no flush, rows 2-5
    and the kept trace of trial 3 past the checkpoint), resumes from trial 2 and ends identical."""
    import ailc.flying.store
    from ailc.core.progress import Progress

    tiny["traces"] = {"keep": [3]}
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["run", str(f), "--out", "ref", "--quiet"]) == 0
    monkeypatch.setattr(ailc.flying.store, "CHECKPOINT_EVERY_S", float("inf"))
    original = Progress.__call__

    def call(self, k, K, row):
        if k == 5 and not (chdir_tmp / "killed").exists():
            shutil.copytree(
                chdir_tmp / "D", chdir_tmp / "killed", ignore=shutil.ignore_patterns(".ailc.lock")
            )
        return original(self, k, K, row)

    monkeypatch.setattr(Progress, "__call__", call)
    assert main(["run", str(f), "--out", "D", "--quiet"]) == 0
    killed = chdir_tmp / "killed"
    assert int(read_npz(killed / "checkpoint.npz")["k_done"]) == 1
    assert len((killed / "trials.csv").read_text().splitlines()) == 1 + 5
    assert (killed / "traces" / "trial_0003.npz").is_file()
    same_results(chdir_tmp / "D", chdir_tmp / "ref")  # the end was flushed
    assert main(["run", "--resume", "killed", "--quiet"]) == 0
    same_results(killed, chdir_tmp / "ref")
    assert sorted(p.name for p in (killed / "traces").iterdir()) == sorted(
        p.name for p in (chdir_tmp / "ref" / "traces").iterdir()
    )


def test_an_interrupt_writes_the_last_trials_checkpoint(tiny, chdir_tmp, monkeypatch, capsys):
    """Ctrl-C between two timed checkpoints: the last completed trial's checkpoint is written
    on the way out, so all trials done are saved."""
    import ailc.flying.store

    monkeypatch.setattr(ailc.flying.store, "CHECKPOINT_EVERY_S", float("inf"))
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    interrupt_at(monkeypatch, 4)
    assert main(["run", str(f), "--out", "D", "--quiet"]) == 130
    assert "trials 1-4 are saved" in capsys.readouterr().err
    assert int(read_npz(chdir_tmp / "D" / "checkpoint.npz")["k_done"]) == 4


# --- issue 36: damaged and foreign finished run folders, read back by one checked reader ----------


def _fifo(p):
    p.unlink()
    os.mkfifo(p)


def _to_dev_zero(p):
    p.unlink()
    p.symlink_to("/dev/zero")


def _huge_member(p):
    """A trace whose array header claims 10^12 values (the member holds a few): allocating it first
    would take the memory; the header is checked against the member's size first."""
    import io
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as zf:
        header = {"descr": "<f8", "fortran_order": False, "shape": (10**6, 10**6)}
        member = io.BytesIO()
        np.lib.format.write_array_header_1_0(member, header)
        zf.writestr("data.npy", member.getvalue() + b"\0" * 64)
    p.write_bytes(buf.getvalue())


def _edit_summary(change):
    def edit(p):
        import json

        d = json.loads(p.read_text())
        p.write_text(json.dumps(change(d)))

    return edit


DAMAGE = {  # file -> damage; the first six are the issue's, the rest new cases of the class
    "summary []": ("summary.json", lambda p: p.write_text("[]")),
    "summary without kept_traces": ("summary.json", _edit_summary(lambda d: d.pop("kept_traces") and d)),
    "binary rows": ("trials.csv", lambda p: p.write_bytes(p.read_bytes() + b"\x00\xff\xfe\x01,\x02\n")),
    "nan rows": ("trials.csv", lambda p: p.write_text(p.read_text() + ",".join(["nan"] * 30) + "\n")),
    "garbage npz": ("traces/trial_0001.npz", lambda p: p.write_bytes(b"PK\x03\x04 not an archive")),
    "/dev/zero npz": ("traces/trial_0001.npz", _to_dev_zero),
    "header-only trials.csv": ("trials.csv", lambda p: p.write_text(p.read_text().splitlines()[0] + "\n")),
    "run.json of another kind": ("run.json", lambda p: p.write_text('{"tool": "ailc", "kind": "sweep"}')),
    # new cases
    "trials.csv a FIFO": ("trials.csv", _fifo),
    "summary.json a FIFO": ("summary.json", _fifo),
    "npz header of 10^12 values": ("traces/trial_0001.npz", _huge_member),
    "kept trace beyond the trials run": (
        "summary.json",
        _edit_summary(lambda d: {**d, "kept_traces": [1, 99]}),
    ),
    "status of no campaign": ("summary.json", _edit_summary(lambda d: {**d, "status": "exploded"})),
    "a row of fewer cells": ("trials.csv", lambda p: p.write_text(p.read_text() + "3,0.1\n")),
    "findings not mappings": ("summary.json", _edit_summary(lambda d: {**d, "diagnosis": {"findings": [5]}})),
    "scenario.yaml /dev/zero": ("scenario.yaml", _to_dev_zero),
}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished run folder (2 trials) and a good one to diff against."""
    from conftest import SMALL

    d = tmp_path_factory.mktemp("finished")
    s = copy.deepcopy(SMALL)
    s["time"]["T"], s["trials"], s["traces"] = 0.5, 2, {"keep": []}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("ailc.reports.run.write_figures", lambda out, figures: {})
        ailc.run(write_yaml(d / "s.yaml", s), out=d / "good")
    return d / "good"


@pytest.mark.parametrize("case", list(DAMAGE))
def test_a_damaged_or_foreign_run_folder_is_refused_in_one_line_by_every_reader(
    case, finished, tmp_path, capsys
):
    name, damage = DAMAGE[case]
    d = tmp_path / "D"
    shutil.copytree(finished, d)
    damage(d / name)
    before = snapshot(d)
    with pytest.raises(ailc.AILCError) as err:
        ailc.open_run(d)
    assert "\n" not in str(err.value) and str(d) in str(err.value)
    with pytest.raises(ailc.AILCError) as err:
        ailc.explain(d)
    assert "\n" not in str(err.value)
    assert main(["diff", str(d), str(finished)]) == 2
    one_line_error(capsys, str(d))
    assert snapshot(d) == before  # nothing changed (nor removed) in the folder read
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]


@pytest.mark.parametrize("name", ["trials.csv", "traces"])
def test_resume_refuses_a_symlink_where_it_cuts_appends_or_removes(
    name, tiny, chdir_tmp, capsys, monkeypatch
):
    """A resume truncates trials.csv and removes traces it does not list: through a link, in a user's
    file or folder. Refused in one line; the link's target untouched."""
    interrupted_run(tiny, chdir_tmp, capsys, monkeypatch, 3)
    d, mine = chdir_tmp / "D", chdir_tmp / "mine"
    shutil.move(d / name, mine)
    if name == "traces":
        (mine / "trial_0099.npz").write_bytes(b"a user's file")
    (d / name).symlink_to(mine.resolve(), target_is_directory=name == "traces")
    theirs = snapshot(mine) if mine.is_dir() else mine.read_bytes()
    assert main(["run", "--resume", "D", "--quiet"]) == 2
    one_line_error(capsys, f"D/{name}: a symbolic link")
    assert (snapshot(mine) if mine.is_dir() else mine.read_bytes()) == theirs


RESUME_DAMAGE = {  # new cases of the class for ailc run --resume (the checkpoint's reader)
    "trials.csv a FIFO": ("trials.csv", _fifo),
    "checkpoint /dev/zero": ("checkpoint.npz", _to_dev_zero),
    "a trace's header of 10^12 values": ("traces/trial_0001.npz", _huge_member),
    "binary rows": ("trials.csv", lambda p: p.write_bytes(b"\x00\xff" * 50 + p.read_bytes())),
}


@pytest.mark.parametrize("case", list(RESUME_DAMAGE))
def test_resume_of_a_damaged_run_folder_is_one_line_and_changes_nothing(
    case, tiny, chdir_tmp, capsys, monkeypatch
):
    interrupted_run(tiny, chdir_tmp, capsys, monkeypatch, 3)
    name, damage = RESUME_DAMAGE[case]
    damage(chdir_tmp / "D" / name)
    before = snapshot(chdir_tmp / "D")
    assert main(["run", "--resume", "D", "--quiet"]) == 2
    one_line_error(capsys, f"D/{name}")
    assert snapshot(chdir_tmp / "D") == before
