"""What decides a result's bits is recorded (run.json's host), and one place decides how two results
compare: bit for bit on the same host and versions, at a stated relative tolerance elsewhere."""

from __future__ import annotations

import json
import math

import ailc
from ailc.core.version import git_commit, host
from ailc.flying.sameness import REL_TOL, compare_rows, sameness
from ailc.scenario.file import parse_scenario

ROW = {
    "samples": 500,
    "diverged": 0,
    "stop_time": 0.5,
    "max_abs_z1": 0.0499,
    "rms_z1": 0.0226,
    "max_abs_u": 1.5,
}
COLUMNS = tuple(ROW)


def test_the_host_is_recorded_in_run_json(tiny, tmp_path, no_figures):
    r = ailc.run(parse_scenario(tiny, "<tiny>", None), trials=1, out=tmp_path / "run", explain_budget=0)
    recorded = json.loads((r.folder / "run.json").read_text())["host"]
    assert recorded == host() and recorded["machine"] and recorded["libc"] is not None
    assert {"python", "numpy", "numba"} <= set(recorded["versions"])
    assert set(recorded["isa"]) <= {"sse4_2", "avx", "avx2", "fma", "avx512f"}
    assert sameness(recorded).exact  # (flown here, now)


def test_the_commit_is_read_without_git_and_never_fails(tmp_path):
    assert git_commit(tmp_path / "ailc") is None  # not a checkout
    sha = "0123456789abcdef0123456789abcdef01234567"
    git = tmp_path / ".git"
    (git / "refs/heads").mkdir(parents=True)
    (git / "HEAD").write_text("ref: refs/heads/main\n")
    (git / "refs/heads/main").write_text(sha + "\n")
    assert git_commit(tmp_path / "ailc") == sha
    (git / "refs/heads/main").unlink()  # packed
    (git / "packed-refs").write_text(f"# pack-refs\n{sha[::-1]} refs/heads/other\n{sha} refs/heads/main\n")
    assert git_commit(tmp_path / "ailc") == sha
    (git / "HEAD").write_bytes(b"\xff\xfe")  # damaged: None, no traceback
    assert git_commit(tmp_path / "ailc") is None
    # a worktree: .git is a file naming its folder, whose commondir holds the refs
    wt = tmp_path / "wt"
    (git / "worktrees/wt").mkdir(parents=True)
    (git / "worktrees/wt/HEAD").write_text(sha)
    wt.mkdir()
    (wt / ".git").write_text(f"gitdir: {git / 'worktrees/wt'}\n")
    assert git_commit(wt / "ailc") == sha


def test_same_host_bit_for_bit_another_host_at_the_stated_tolerance():
    here = host()
    same = sameness(dict(here), here)
    assert same.exact and same.why == "flown on this host with the same versions: compared bit for bit"
    nudged = {**ROW, "rms_z1": ROW["rms_z1"] * (1 + 1e-12)}
    assert compare_rows(ROW, ROW, COLUMNS, same).same
    c = compare_rows(nudged, ROW, COLUMNS, same)
    assert not c.same and c.differ == ("rms_z1",) and math.isclose(c.largest_rel, 1e-12, rel_tol=1e-3)
    # another CPU (or numpy, or libm): compared at rel. 1e-9, saying which parts differ
    other = sameness({**here, "cpu": "another", "versions": {**here["versions"], "numpy": "0.0"}}, here)
    assert not other.exact and other.rel_tol == REL_TOL == 1e-9
    assert (
        other.why == "flown on another host or versions (cpu, versions.numpy differ): compared at rel. 1e-09"
    )
    assert compare_rows(nudged, ROW, COLUMNS, other).same
    assert not compare_rows({**ROW, "rms_z1": ROW["rms_z1"] * (1 + 2e-9)}, ROW, COLUMNS, other).same
    # counts and flags exactly, wherever flown; NaN is NaN
    assert not compare_rows({**ROW, "samples": 499}, ROW, COLUMNS, other).same
    assert not compare_rows({**ROW, "diverged": 1}, ROW, COLUMNS, other).same
    nan = {**ROW, "max_abs_u": math.nan}
    assert (
        compare_rows(nan, dict(nan), COLUMNS, same).same and not compare_rows(nan, ROW, COLUMNS, other).same
    )
    # a folder that records no host (written before it was recorded): at the tolerance, saying so
    unknown = sameness(None, here)
    assert not unknown.exact and unknown.why.startswith("the host it was flown on is not recorded")


def test_a_folder_resumed_on_another_host_records_it_and_is_compared_at_the_tolerance(
    tiny, tmp_path, no_figures
):
    from ailc.commands.explain import _flown_on

    folder = tmp_path / "run"
    ailc.run(parse_scenario(tiny, "<tiny>", None), trials=1, out=folder, explain_budget=0)
    assert _flown_on(folder).exact and _flown_on(None).exact
    marker = json.loads((folder / "run.json").read_text())
    there = {**marker["host"], "cpu": "another"}
    (folder / "run.json").write_text(json.dumps({**marker, "host": there}))
    ailc.run(resume=folder, trials=2, explain_budget=0)
    marker = json.loads((folder / "run.json").read_text())
    assert marker["host"] == there and marker["resumed_on"] == [host()]  # (trial 2 was flown here)
    how = _flown_on(folder)
    assert (
        not how.exact and how.why == "flown on another host or versions (cpu differ): compared at rel. 1e-09"
    )
    # flown here first, resumed elsewhere: the trials flown there are not bit for bit either
    assert not sameness(host(), resumed_on=[there]).exact
    assert sameness(host(), resumed_on=[host()]).exact
