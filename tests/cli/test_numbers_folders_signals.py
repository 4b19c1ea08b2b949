"""Issue 25, the third round: nothing half-read, nothing mixed, no orphans. One table per class:

1. numbers, lists and ranges of command arguments (one parser, checks before arithmetic);
2. folders read back (a damaged sweep folder; a changed base; leftovers; a user's folder);
3. user files read size-capped, regular files only;
4. workers that die with their parent, exit statuses of signals;
5. the output-folder lock taken with the folder's creation (two commands started together);
6. sample limits before allocation;
7. messages that name the right place;
8. the platform: no fcntl, the licence.

Each case is one line naming the file and key (exit 2) or 3 for the OS; nothing is changed.
The campaigns are tiny (0.2-0.5 s trials, 2 trials) and figures are not drawn.
"""

from __future__ import annotations

import copy
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import REPO, SMALL, write_yaml
from support import one_line_error, snapshot

from ailc.batch import sweep as sweep_run
from ailc.batch.sweep import PLAN
from ailc.cli import main
from ailc.core import cmdargs
from ailc.core.errors import AILCError
from ailc.core.fileio import MAX_YAML_BYTES, FolderLock
from ailc.scenario.reference import MAX_TABLE_BYTES

pytestmark = pytest.mark.usefixtures("no_figures")


def _tiny(trials=2, T=0.5) -> dict:
    s = copy.deepcopy(SMALL)
    s["time"]["T"], s["trials"], s["traces"] = T, trials, {"keep": []}
    return s


def _sweep_file(folder: Path, base: Path, **extra) -> Path:
    raw = {
        "name": "t",
        "base": str(base),
        "grid": {"controller.c1": [20, 23, 26]},
        "pass": {"rms_ratio": 0.5},
    }
    raw.update(extra)
    return write_yaml(folder / "sweep.yaml", raw)


def _group(pgid: int) -> list[int]:
    """The live (not zombie) processes of process group ``pgid``."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = Path(f"/proc/{d}/stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[2]) == pgid and fields[0] != "Z":
                out.append(int(d))
    return out


# --- 1. command-line numbers, lists and ranges -------------------------------------------------------

ARGS = [
    (["trim", "737", "--speeds", "1:1000:1e-320"], "--speeds: '1:1000:1e-320' gives more than 2000 values"),
    (["trim", "737", "--speeds", "1e400:1e400:1"], "--speeds: '1e400' is not a finite number"),
    (["trim", "737", "--altitudes", "1e400:1e400:1"], "--altitudes: '1e400' is not a finite number"),
    (["envelope", "737", "--speeds", "1:1000:1e-320"], "--speeds: '1:1000:1e-320' gives more than"),
    (["envelope", "737", "--altitudes=-1e400:0:1"], "--altitudes: '-1e400' is not a finite number"),
    (["trim", "737", "--speeds", "100:200:inf"], "--speeds: 'inf' is not a finite number"),
    (["trim", "737", "--speeds", "1e308:1e308:1e-308"], "--speeds: 1e+308 m/s is outside [1, 1000] m/s"),
    (["trim", "737", "--speeds", "1_000"], "--speeds: '1_000' is not a number or a range"),
    (["trim", "737", "--altitudes", "10,000"], "--altitudes: '000' has a leading zero"),
    (["trim", "737", "--speeds", "0x10"], "--speeds: '0x10' is not a number or a range"),
    (["trim", "737", "--speeds", "\u0661\u0662\u0663"], "is not a number or a range"),  # (float reads 123)
    (["trim", "737", "--speeds", ",".join(["100"] * 2500)], "--speeds: 2500 values; at most 2000"),
    (["margins", "paper_tuned", "--at", ","], "--at: '' is not a number or a range"),
    (["margins", "paper_tuned", "--at", " "], "--at: must not be empty"),
    (["margins", "paper_tuned", "--at", "0,5"], "--at: 0 is outside [1, 400]"),
    (["margins", "paper_tuned", "--at", "401"], "--at: 401 is outside [1, 400]"),
    (["margins", "paper_tuned", "--at", "2.5"], "--at: '2.5' is not a whole number or a range"),
    (["margins", "paper_tuned", "--at", "1:400:0"], "a range needs step > 0"),
    (["margins", "paper_tuned", "--at", "1:1e400:1"], "--at: '1e400' is not a finite number"),
    (["margins", "paper_tuned", "--at", "9" * 400], "is outside [1, 400]"),
    (
        ["margins", "paper_tuned", "--trials", "1,10,50"],
        "--trials: a count of trials, got '1,10,50'; the trials to measure are given with --at, "
        "e.g. --at 1,10",
    ),
    (["margins", "paper_tuned", "--trials", "1:5:1"], "--at 1:5:1"),
    (["margins", "paper_tuned", "--trials", "0"], "--trials: 0 is outside [1, 100000]"),
    (["margins", "paper_tuned", "--error-ratio", "inf"], "--error-ratio: 'inf' is not a finite number"),
    (["margins", "paper_tuned", "--error-ratio", "nan"], "--error-ratio: 'nan' is not a finite number"),
    (["margins", "paper_tuned", "--error-ratio", "1e400"], "--error-ratio: '1e400' is not a finite number"),
    (["margins", "paper_tuned", "--error-ratio", "1"], "--error-ratio: must be > 1, got 1"),
]


@pytest.mark.parametrize("argv,expect", ARGS, ids=[" ".join(a[2:])[:30] for a, _ in ARGS])
def test_command_line_numbers_are_one_line_errors_before_any_work(chdir_tmp, capsys, argv, expect):
    assert main(argv) == 2
    one_line_error(capsys, expect)
    assert os.listdir(chdir_tmp) == []


ACCEPTED = [
    ("80, 150:250:50 ,200", {}, (80.0, 150.0, 200.0, 250.0)),
    ("1.5:2.0:0.25", {}, (1.5, 1.75, 2.0)),
    ("60:125:10", {}, (60.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0)),
    ("0.1:0.3:0.1", {}, (0.1, 0.2, 0.3)),  # (the stop reached within 1e-9 of a step)
    ("1e3,.5e3", {}, (500.0, 1000.0)),
    ("1:10:3,10", {"integer": True}, (1, 4, 7, 10)),
    ("+5,0", {"integer": True, "lo": 0}, (0, 5)),
]


@pytest.mark.parametrize("text,kw,values", ACCEPTED, ids=[t for t, _, _ in ACCEPTED])
def test_what_the_one_parser_accepts(text, kw, values):
    kw = {"lo": 0.1, "hi": 1000.0, "most": 100, **kw}
    assert cmdargs.values(text, "--x", **kw) == values


# --- 2. a sweep folder read back ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory):
    """A finished sweep of three tiny cases (its base and file beside it) and its sweep.csv."""
    d = tmp_path_factory.mktemp("sweep")
    base = write_yaml(d / "base.yaml", _tiny())
    f = _sweep_file(d, base)
    assert main(["sweep", str(f), "--out", str(d / "S"), "--workers", "1", "--quiet"]) == 0
    return d / "S"


@pytest.fixture
def cut_sweep(finished_sweep, tmp_path, monkeypatch):
    """A copy of the finished sweep with cases 2 and 3 to fly again (as a killed sweep leaves it)."""
    monkeypatch.setattr("ailc.commands.sweep.report.write_sweep_figures", lambda *a, **k: {}, raising=False)
    d = tmp_path / "S"
    shutil.copytree(finished_sweep, d)
    for name in ("c0002.json", "c0003.json", "../sweep.csv", "../sweep.json", "../sweep.md"):
        (d / "cases" / name).unlink(missing_ok=True)
    return d


def _edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _put(path: Path, text: str) -> None:
    path.write_text(text)


def _set(**keys):
    """A damage: these keys of the JSON file set."""
    return lambda p: _edit(p, lambda d: d.update(keys))


def _drop(key: str):
    """A damage: this key of the JSON file removed."""
    return lambda p: _edit(p, lambda d: d.pop(key))


def _folder(path: Path) -> None:
    path.unlink()
    path.mkdir()


PL, ROW = PLAN, "cases/c0001.json"
DAMAGED = {
    "plan a list": (PL, lambda p: _put(p, "[1, 2]"), "damaged (a list, not the mapping a sweep plan is)"),
    "plan null": (PL, lambda p: _put(p, "null"), "damaged (a null, not the mapping"),
    "plan not JSON": (PL, lambda p: _put(p, "{"), "damaged (not JSON"),
    "plan a folder": (PL, _folder, "is a folder, not a sweep plan file"),
    "plan without source": (PL, _drop("source"), "damaged (source missing)"),
    "plan without base_dir": (PL, _drop("base_dir"), "(base_dir missing)"),
    "plan base_dir a number": (PL, _set(base_dir=3), "(base_dir is 3, not a string)"),
    "plan source a list": (PL, _set(source=["x"]), '(source is ["x"]'),
    "plan trials a string": (PL, _set(trials="5"), '(trials is "5", not an integer or null)'),
    "plan trials zero": (PL, _set(trials=0), "trials out of range"),
    "plan cases a float": (PL, _set(cases=3.5), "(cases is 3.5, not an int"),
    "plan cases true": (PL, _set(cases=True), "(cases is true, not an int"),
    "plan text not YAML": (PL, _set(text="[1, 2"), "its sweep no longer reads"),
    "plan text a list": (PL, _set(text="[1, 2]"), "a sweep must be a mapping"),
    "plan without digest": (PL, _drop("digest"), "(digest missing)"),
    "plan of a run": (PL, _set(kind="run"), "out of range"),
    "row {}": (ROW, lambda p: _put(p, "{}"), "c0001.json: damaged (case missing)"),
    "row [1]": (ROW, lambda p: _put(p, "[1]"), "c0001.json: damaged (a list, not the mapping a case row is)"),
    "row null": (ROW, lambda p: _put(p, "null"), "c0001.json: damaged (a null"),
    "row a string": (ROW, lambda p: _put(p, '"x"'), "c0001.json: damaged (a str"),
    "row not JSON": (ROW, lambda p: _put(p, '{"case": "c0001", '), "c0001.json: damaged (not JSON"),
    "row of another case": (ROW, _set(case="c0003"), "not the row of case c0001"),
    "row without a column": (ROW, _drop("rms_first"), "(rms_first missing)"),
    "row without its value": (ROW, _drop("controller.c1"), "controller.c1 missing"),
    "row a list in a column": (ROW, _set(rms_first=[1]), "(rms_first is [1]"),
    "row error a number": (ROW, _set(error=3), "(error is 3, not a string)"),
    "row file a folder": (ROW, _folder, "c0001.json: is a folder, not a case row file"),
    "row a symlink loop": (ROW, lambda p: (p.unlink(), os.symlink(p.name, p)), "too many levels of symbolic"),
    "cases a file": ("cases", lambda p: (shutil.rmtree(p), _put(p, "x")), "cases: damaged (not a folder"),
    "run.json a list": ("run.json", lambda p: _put(p, "[1]"), "run.json: damaged (a list"),
    "run.json missing": ("run.json", lambda p: p.unlink(), "not a sweep folder of ailc"),
}


@pytest.mark.parametrize("name", list(DAMAGED))
def test_a_damaged_sweep_folder_is_one_line_and_left_as_it_was(cut_sweep, capsys, name):
    where, damage, expect = DAMAGED[name]
    damage(cut_sweep / where)
    before = snapshot(cut_sweep)
    assert main(["sweep", "--resume", str(cut_sweep), "--workers", "1", "--quiet"]) == 2
    err = one_line_error(capsys, expect)
    assert str(cut_sweep) in err
    assert snapshot(cut_sweep) == before


def _with_table(d: Path) -> dict:
    (d / "ref.csv").write_text("t, y_r\n0, 0\n0.1, 0.01\n0.2, 0.0\n")
    s = _tiny()
    s["reference"] = {"shape": "table", "file": "ref.csv"}
    return s


CHANGED = {
    "a gain": (
        lambda d: _tiny(),
        lambda d, s: s["controller"].update(c3=41),
        "the base scenario (or a case's values)",
    ),
    "the trials": (lambda d: _tiny(), lambda d, s: s.update(trials=3), "the base scenario"),
    "the sample period": (lambda d: _tiny(), lambda d, s: s["time"].update(dt=0.002), "the base scenario"),
    "its reference table": (
        _with_table,
        lambda d, s: (d / "ref.csv").write_text("t, y_r\n0, 0\n0.2, 0.02\n"),
        "the base scenario",
    ),
}


@pytest.mark.parametrize("name", list(CHANGED))
def test_a_sweep_whose_base_changed_is_refused_and_nothing_is_mixed(tmp_path, capsys, name):
    make, change, expect = CHANGED[name]
    s = make(tmp_path)
    base = write_yaml(tmp_path / "base.yaml", s)
    f = _sweep_file(tmp_path, base)
    out = tmp_path / "S"
    assert main(["sweep", str(f), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    for name_ in ("c0002.json", "c0003.json"):
        (out / "cases" / name_).unlink()
    change(tmp_path, s)
    write_yaml(base, s)
    before = snapshot(out)
    assert main(["sweep", "--resume", str(out), "--workers", "1", "--quiet"]) == 2
    one_line_error(capsys, f"{out}: {expect}", "changed since the sweep started", "cannot be resumed")
    assert snapshot(out) == before


def test_a_changed_pass_criterion_in_the_plan_is_refused(cut_sweep, capsys):
    _edit(cut_sweep / PLAN, lambda d: d.update(text=d["text"].replace("rms_ratio: 0.5", "rms_ratio: 0.4")))
    assert main(["sweep", "--resume", str(cut_sweep), "--workers", "1", "--quiet"]) == 2
    one_line_error(capsys, "the pass criteria changed since the sweep started")


def test_resume_removes_the_sweeps_temporary_files_and_gives_the_same_csv(finished_sweep, cut_sweep):
    leftovers = [
        cut_sweep / "cases" / ".c0002.json.k3j2.tmp",
        cut_sweep / ".sweep.csv.x1.tmp",
        cut_sweep / ".run.json.zz.tmp",
    ]
    for p in leftovers:
        p.write_text("half")
    (cut_sweep / "cases" / "notes.txt").write_text("mine")  # (not a leftover: kept)
    assert main(["sweep", "--resume", str(cut_sweep), "--workers", "1", "--quiet"]) == 0
    assert not any(p.exists() for p in leftovers)
    assert (cut_sweep / "cases" / "notes.txt").read_text() == "mine"
    assert (cut_sweep / "sweep.csv").read_bytes() == (finished_sweep / "sweep.csv").read_bytes()
    assert not list(cut_sweep.parent.glob(".S.*"))


@pytest.mark.parametrize(
    "out", ["mine", "new", "a/b/new"], ids=["a folder the user made", "a new folder", "new parents"]
)
def test_an_interrupt_before_the_plan_exists_leaves_the_out_folder_as_it_was(
    tmp_path, monkeypatch, capsys, out
):
    base = write_yaml(tmp_path / "base.yaml", _tiny())
    f = _sweep_file(tmp_path, base)
    (tmp_path / "mine").mkdir()
    before = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))

    def stop(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_run, "write_marker", stop)
    assert main(["sweep", str(f), "--out", str(tmp_path / out), "--workers", "1", "--quiet"]) == 130
    assert "nothing in" in capsys.readouterr().err
    assert sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*")) == before
    assert (tmp_path / "mine").is_dir()


# --- 3. user files: size-capped, regular files only --------------------------------------------------


def _user_file(kind: str, d: Path, most: int) -> str:
    if kind == "/dev/zero":
        return "/dev/zero"
    p = d / f"{kind.replace(' ', '_')}.yaml"
    if kind == "a FIFO":
        os.mkfifo(p)
    elif kind == "a folder":
        p.mkdir()
    else:
        with open(p, "wb") as fh:
            fh.write(b"#" + b" " * most + b"\n")
    return str(p)


KINDS = {
    "/dev/zero": "not a regular file",
    "a FIFO": "not a regular file",
    "a folder": "is a folder",
    "too large": "larger than",
}
READERS = {
    "scenario": (MAX_YAML_BYTES, lambda d, p: ["validate", p]),
    "sweep file": (MAX_YAML_BYTES, lambda d, p: ["sweep", p, "--out", str(d / "S")]),
    "sweep base": (
        MAX_YAML_BYTES,
        lambda d, p: [
            "sweep",
            str(write_yaml(d / "sw.yaml", {"name": "x", "base": p, "grid": {"controller.c1": [20]}})),
            "--out",
            str(d / "S"),
        ],
    ),
    "aircraft profile": (
        MAX_YAML_BYTES,
        lambda d, p: [
            "validate",
            str(write_yaml(d / "j.yaml", {**_tiny(), "plant": {"type": "jsbsim", "aircraft": p}})),
        ],
    ),
    "reference table": (
        MAX_TABLE_BYTES,
        lambda d, p: [
            "validate",
            str(write_yaml(d / "r.yaml", {**_tiny(), "reference": {"shape": "table", "file": p}})),
        ],
    ),
}


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("reader", list(READERS))
def test_every_user_file_is_read_size_capped_and_only_if_regular(tmp_path, capsys, reader, kind):
    most, argv = READERS[reader]
    p = _user_file(kind, tmp_path, most)
    t0 = time.perf_counter()
    assert main(argv(tmp_path, p)) == 2
    err = one_line_error(capsys, f"{p}: ", KINDS[kind])
    assert time.perf_counter() - t0 < 5 and len(err) < 400, err
    assert not (tmp_path / "S").exists()


# --- 4. signals: workers die with their parent; SIGTERM is 143 ---------------------------------------


@pytest.mark.parametrize(
    "sig,code", [(signal.SIGKILL, -signal.SIGKILL), (signal.SIGTERM, 143)], ids=["SIGKILL", "SIGTERM"]
)
def test_a_signal_to_a_sweep_with_two_workers_leaves_no_process(tmp_path, sig, code):
    s = _tiny(trials=20000, T=2.0)  # cases of a minute and more: in flight
    base = write_yaml(tmp_path / "base.yaml", s)
    f = _sweep_file(tmp_path, base)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "ailc",
            "sweep",
            str(f),
            "--out",
            str(tmp_path / "S"),
            "--workers",
            "2",
            "--quiet",
        ],
        cwd=REPO,
        start_new_session=True,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        while len(_group(proc.pid)) < 4 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)  # the command, 2 workers and the tracker
        time.sleep(1.0)
        assert proc.poll() is None and len(_group(proc.pid)) >= 3
        os.kill(proc.pid, sig)
        t0 = time.monotonic()
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == code, err
        assert time.monotonic() - t0 < 20  # the cases in flight are ended, not waited for
        deadline = time.monotonic() + 5
        while _group(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _group(proc.pid) == []
        if sig == signal.SIGTERM:
            assert "Traceback" not in err and "ailc sweep --resume" in err
    finally:
        for pid in _group(proc.pid):
            os.kill(pid, signal.SIGKILL)


# --- 5. the lock taken with the folder's creation ----------------------------------------------------

RACE = {
    "run": (["run", "s{i}.yaml", "--out", "NEW", "--quiet"], "in use by another ailc command (pid {winner})"),
    "sweep": (["sweep", "sweep{i}.yaml", "--out", "NEW", "--workers", "1", "--quiet"], "NEW"),
}
#: a command that waits, once it has checked the output folder, until the other has checked it too:
#: the window between checking a new folder and locking it, held open
_RACER = """
import glob, os, sys, time
import ailc.flying.store
from ailc.batch import sweep as sweep_run
from ailc.cli import main
import ailc.cli.{command}


def barrier(check):
    def checked(*a, **k):
        out = check(*a, **k)
        open(f"checked{{os.getpid()}}", "w").close()
        t0 = time.monotonic()
        while len(glob.glob("checked*")) < 2 and time.monotonic() - t0 < 10:
            time.sleep(0.001)
        return out
    return checked


ailc.flying.store.check_output = barrier(ailc.flying.store.check_output)
sweep_run.check_free = barrier(sweep_run.check_free)
sys.exit(main({argv!r}))
"""


@pytest.mark.parametrize("command", list(RACE))
def test_two_commands_started_together_into_a_new_folder_one_proceeds(chdir_tmp, command):
    """Two commands into one new folder, each with its own scenario (or sweep), both inside the
    window between checking the folder and locking it: one proceeds, the other is refused naming
    it, and the folder holds the winner's files only (nothing of the other's is mixed in)."""
    argv, expect = RACE[command]
    for i in range(2):
        write_yaml(chdir_tmp / f"s{i}.yaml", _tiny(trials=20 + i, T=0.5))
        _sweep_file(chdir_tmp, chdir_tmp / f"s{i}.yaml").rename(chdir_tmp / f"sweep{i}.yaml")
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", _RACER.format(command=command, argv=[a.format(i=i) for a in argv])],
            stderr=subprocess.PIPE,
            text=True,
            cwd=chdir_tmp,
        )
        for i in range(2)
    ]
    results = [(p.pid, p.wait(timeout=120), p.stderr.read()) for p in procs]
    assert len(list(chdir_tmp.glob("checked*"))) == 2  # both were inside the window
    assert sorted(c for _, c, _ in results) == [0, 2], results
    i = next(i for i, (_, c, _) in enumerate(results) if c == 0)
    loser_err = results[1 - i][2]
    assert loser_err.count("\n") == 1 and expect.format(winner=results[i][0]) in loser_err, loser_err
    if command == "run":
        assert (chdir_tmp / "NEW" / "scenario.yaml").read_bytes() == (chdir_tmp / f"s{i}.yaml").read_bytes()
    else:
        plan = json.loads((chdir_tmp / "NEW" / PLAN).read_text())
        assert plan["text"] == (chdir_tmp / f"sweep{i}.yaml").read_text()
        case = yaml.safe_load((chdir_tmp / "NEW" / "cases" / "c0001.yaml").read_text())
        assert case["trials"] == 20 + i
    assert not list(chdir_tmp.glob(".NEW.*"))


# --- 6. sample limits before allocation --------------------------------------------------------------

SAMPLES = [
    (["--T", "1e9"], "--T: T = 1e+09 s at dt = 0.001 s gives 1e+12 samples per trial"),
    (["--T", "1e300"], "--T: T = 1e+300 s"),
    (["--T", "2000"], "--T: T = 2000 s at dt = 0.001 s gives 2e+06 samples per trial"),
    (["--reference", "{period: 1000000000}"], "--reference (its period sets T): T = 1e+09 s"),
    (["--reference", "{period: 1.0e+9, amplitude: 0.01}"], "gives 1e+12 samples per trial"),
    (["--reference", "{shape: sines, terms: [{amplitude: 0.01, omega: 1.0e-9}]}"], "samples per trial"),
    (["--T", "0.0001"], "--T: T = 0.0001 s is shorter than the sample period dt = 0.001 s"),
    (["--reference", "{period: 0.0005}"], "--reference (its period sets T): T = 0.0005 s is shorter than"),
]


@pytest.mark.parametrize("args,expect", SAMPLES, ids=[" ".join(a)[:40] for a, _ in SAMPLES])
def test_init_names_the_sample_limit_before_allocating(chdir_tmp, capsys, args, expect):
    assert main(["init", "paper_tuned", "--out", "x.yaml", *args]) == 2
    one_line_error(capsys, expect, "needs at least one sample" if "shorter" in expect else "at most 1e+06")
    assert os.listdir(chdir_tmp) == []


# --- 7. messages that name the right place -----------------------------------------------------------

PLACES = [
    ({"trials": 100001}, "{f}: trials: must be <= 100000 trials, got 100001"),
    (
        {"monte_carlo": {"samples": 1000000000, "seed": 1, "keys": {"controller.c2": {"choice": [3]}}}},
        "{f}: monte_carlo.samples: 1000000000 samples is more than the 100000 cases",
    ),
    (
        {"grid": {"controller.c1": list(range(1, 401)), "controller.c2": list(range(1, 401))}},
        "{f}: grid: 160000 grid points is more than the 100000 cases",
    ),
    (
        {
            "monte_carlo": {"samples": 2000, "seed": 1, "keys": {"controller.c2": {"choice": [3]}}},
            "grid": {"controller.c1": list(range(1, 101))},
        },
        "{f}: monte_carlo.samples: 100 grid points x 2000 samples = 200000 cases is more than",
    ),
    ({"grid": {"controller.c1": [20, -1]}}, "{f}: controller.c1: must be > 0, got -1 (in case c0002"),
    ({"grid": {"time.T": [1e9]}}, "{f}: time: gives 1e+12 samples per trial"),
]


@pytest.mark.parametrize("extra,expect", PLACES, ids=[e.split(": ")[1] for _, e in PLACES])
def test_a_sweeps_limits_are_blamed_on_the_sweep_file_and_its_key(tmp_path, capsys, extra, expect):
    base = write_yaml(tmp_path / "base.yaml", _tiny())
    f = _sweep_file(tmp_path, base, **extra)
    t0 = time.perf_counter()
    assert main(["sweep", str(f), "--out", str(tmp_path / "S")]) == 2
    one_line_error(capsys, expect.format(f=f))
    assert time.perf_counter() - t0 < 10 and not (tmp_path / "S").exists()


# --- 8. the platform ---------------------------------------------------------------------------------


def test_the_package_imports_without_fcntl():
    code = (
        "import sys; sys.modules['fcntl'] = None\n"
        "import ailc, ailc.cli, ailc.core.fileio, ailc.flying.store, ailc.batch.runner\n"
        "import ailc.batch.sweep, ailc.cli.sweep\n"
        "assert ailc.core.fileio.fcntl is None\nprint('ok')\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


def test_without_fcntl_a_run_works_and_the_lock_holds_by_pid(chdir_tmp, monkeypatch, capsys):
    monkeypatch.setattr("ailc.core.fileio.fcntl", None)
    monkeypatch.setattr("ailc.core.fileio.msvcrt", None)
    f = write_yaml(chdir_tmp / "s.yaml", _tiny())
    assert main(["run", str(f), "--out", "D", "--quiet"]) == 0
    code = (
        "import sys, time; sys.modules['fcntl'] = None\nfrom ailc.core.fileio import FolderLock\n"
        "FolderLock('D')\nprint('held', flush=True)\ntime.sleep(60)"
    )
    holder = subprocess.Popen([sys.executable, "-c", code], cwd=chdir_tmp, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(AILCError, match=rf"in use by another ailc command \(pid {holder.pid}\)"):
            FolderLock(chdir_tmp / "D")
    finally:
        holder.kill()
        holder.wait()
    FolderLock(chdir_tmp / "D").release()  # (its holder is gone: the pid is stale)


def test_the_licence_file_is_the_declared_one():
    text = (REPO / "LICENSE").read_text()
    assert text.startswith("MIT License") and "Permission is hereby granted, free of charge" in text
    assert 'license = { text = "MIT" }' in (REPO / "pyproject.toml").read_text()
    assert "Platforms" in (REPO / "README.md").read_text()


# --- issue 36: the command line's minors ---------------------------------------------------------------


@pytest.mark.parametrize(
    "command,hint",
    [
        ("run", " (the folder stays resumable with ailc run --resume DIR)"),
        ("sweep", " (the folder stays resumable with ailc sweep --resume DIR)"),
        ("falsify", " (the folder stays resumable with ailc falsify --resume DIR)"),
        ("list", ""),  # the case: a command with no folder to resume
        ("diff", ""),
        ("validate", ""),
    ],
)
def test_an_os_error_says_how_to_resume_only_where_a_folder_can_be_resumed(
    command, hint, monkeypatch, capsys
):
    import errno

    import ailc.cli

    def full(args):
        raise OSError(errno.ENOSPC, "No space left on device", "D/trials.csv")

    module = ailc.cli._module(command)
    monkeypatch.setattr(module, "main", full)
    monkeypatch.setattr(
        ailc.cli.Parser,
        "parse_args",
        lambda self, argv: __import__("argparse").Namespace(command=command, quiet=True),
    )
    assert main([command]) == 3
    assert capsys.readouterr().err == f"D/trials.csv: No space left on device{hint}\n"


@pytest.mark.parametrize(
    "after",
    [
        "ailc.core.version",  # ailc/__init__.py's imports (python -m ailc)
        "ailc.cli.common",  # ailc.cli's second of imports
        "ailc.commands.run",  # the command's module, imported by main() (seconds)
    ],
)
def test_ctrl_c_while_the_command_starts_is_one_line_and_130(tmp_path, after):
    s = _tiny(trials=2, T=0.5)
    f = write_yaml(tmp_path / "s.yaml", s)
    proc = subprocess.Popen(  # (-X importtime: a line on stderr as each module is imported)
        [
            sys.executable,
            "-X",
            "importtime",
            "-m",
            "ailc",
            "run",
            str(f),
            "--out",
            str(tmp_path / "D"),
            "--quiet",
        ],
        cwd=REPO,
        stderr=subprocess.PIPE,
        text=True,
    )
    for line in proc.stderr:  # (the signal sent once ``after`` is imported)
        if line.split("|")[-1].strip() == after:
            break
    proc.send_signal(signal.SIGINT)
    err = "".join(
        x for x in proc.communicate(timeout=120)[1].splitlines(True) if not x.startswith("import time:")
    )
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip().count("\n") == 0, err
    assert not (tmp_path / "D").exists()


def test_a_sweep_from_a_program_on_standard_input_runs_in_this_process_with_one_warning(tmp_path):
    """``python -`` < script calling ailc.sweep with workers: spawned workers cannot import a
    ``__main__`` read from stdin (the pool broke: BrokenProcessPool); the jobs run in this process."""
    base = write_yaml(tmp_path / "base.yaml", _tiny(trials=2, T=0.2))
    f = _sweep_file(tmp_path, base)
    program = f"import ailc\nr = ailc.sweep({str(f)!r}, workers=2)\nprint(len(r.rows))\n"
    proc = subprocess.run(
        [sys.executable, "-"],
        input=program,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "3"
    warnings = [line for line in proc.stderr.splitlines() if line.startswith("warning:")]
    assert warnings == [
        "warning: the jobs run in this process (workers 1): spawned workers cannot import a program "
        "read from standard input (python -); save it to a file to use more workers"
    ]
