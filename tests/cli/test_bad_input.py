"""Issue 13, the second list: no traceback, and no unclear message. Every bad input is one line
naming the file and the key, exit 2; signals end with 130 or 143 and a resumable folder; exit 1
means a diverged trial and nothing else. Table-driven over sets of bad inputs."""

from __future__ import annotations

import copy
import errno
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import pytest
from conftest import REPO, write_yaml
from support import interrupt_at, one_line_error, same_results, snapshot

from ailc.cli import main
from ailc.core.interrupt import Interrupted, from_c, signals_as_exceptions

pytestmark = pytest.mark.usefixtures("no_figures")

BIG = 10**400
ROOT = os.geteuid() == 0


def setkey(d, dotted, value):
    *parents, leaf = dotted.split(".")
    for p in parents:
        d = d.setdefault(p, {})
    d[leaf] = value


# --- numbers: huge, and finite but absurd -------------------------------------------------------------

NUMBERS = [
    ("time.T", BIG, "time.T: must be a number within +-1.8e308, got an integer of about 400 digits"),
    ("controller.c1", BIG, "controller.c1: must be a number within"),
    ("plant.params.M_delta", -BIG, "plant.params.M_delta: must be a number within"),
    ("trials", BIG, "trials: must be <= 100000 trials, got an integer of about 400 digits"),
    ("time.T", 1e300, "time: gives 1e+303 samples per trial (time.T / time.dt); at most 1e+06"),
    ("time.T", 1e5, "time: gives 1e+08 samples per trial"),
    ("time.dt", 1e-300, "time: gives 5e+299 samples per trial"),
    ("plant.substeps", 1e300, "plant.substeps: gives an integer of about 302 digits RK4 sub-steps"),
    ("plant.substeps", 10000, "plant.substeps: gives 5e+06 RK4 sub-steps per trial"),
    ("controller.delta_k.l", 1e300, "controller.delta_k.l: must be <= 20 as the exponent l"),
    ("controller.rbf.nodes", 1e300, "controller.rbf.nodes: must be <= 1000 RBF nodes per network"),
    ("controller.rbf.nodes", 10**8, "controller.rbf.nodes: must be <= 1000"),
    ("reference.ramp_tau", 1e300, "reference.ramp_tau: must be <= 1e+06, got 1e+300"),
    ("traces.keep", list(range(1, 10001)), "traces.keep: gives 6e+06 kept trace samples"),
]


@pytest.mark.parametrize("key,value,expect", NUMBERS, ids=[f"{k}={str(v)[:12]}" for k, v, _ in NUMBERS])
def test_huge_and_absurd_numbers_are_one_line_errors_stating_the_limit(
    tiny, chdir_tmp, capsys, key, value, expect
):
    if key == "traces.keep" and isinstance(value, list) and len(value) > 1:
        tiny["trials"], tiny["time"]["T"] = 10000, 0.6
    setkey(tiny, key, value)
    f = write_yaml(chdir_tmp / "bad.yaml", tiny)
    t0 = time.perf_counter()
    assert main(["validate", str(f)]) == 2
    err = one_line_error(capsys, f"{f}: {expect}")
    assert len(err) < 400 and time.perf_counter() - t0 < 5


# --- YAML ----------------------------------------------------------------------------------------------

BOMB = "".join(f"{a}: &{a} [{', '.join([f'*{b}'] * 10)}]\n" for b, a in zip("abcdefgh", "bcdefghi"))
YAMLS = {
    "alias bomb": ("a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + BOMB).encode(),
    "self alias": b"a: &a [*a]\n",
    "duplicate key": b"name: one\nname: two\n",
    "not UTF-8": b"name: caf\xe9\n",
    "UTF-16": "name: x\n".encode("utf-16"),
    "binary": bytes(range(256)),
    "NUL byte": b"name: x\x00\n",
    "control character": b"name: \x07\n",
    "5000-digit integer": b"trials: " + b"9" * 5000 + b"\n",
    "nested 1200 deep": b"a: " + b"[" * 1200 + b"]" * 1200 + b"\n",
    "2 MB": b"name: '" + b"x" * 2_000_000 + b"'\n",
    "a huge key quoted": b"name: x\n? " + b"y" * 100_000 + b"\n: 1\n",
}
YAML_ERRORS = {
    "alias bomb": "expands to more than 100000 values",
    "self alias": "an alias refers to the value",
    "duplicate key": "(line 2, column 1): duplicate key 'name'",
    "not UTF-8": "not UTF-8 text (byte 0xe9",
    "UTF-16": "UTF-16 or UTF-32 text; save it as UTF-8",
    "binary": "holds a NUL byte",
    "NUL byte": "holds a NUL byte (offset 7)",
    "control character": "not valid YAML",
    "5000-digit integer": "Exceeds the limit (4300 digits)",
    "nested 1200 deep": "nest",
    "2 MB": "larger than 1048576 bytes",
    "a huge key quoted": "yyyyy...: unknown key",
}


@pytest.mark.parametrize("name", list(YAMLS))
def test_bad_yaml_is_one_short_line_in_well_under_a_second(chdir_tmp, capsys, name):
    f = chdir_tmp / "bad.yaml"
    f.write_bytes(YAMLS[name])
    for argv in (["validate", str(f)], ["run", str(f)], ["identify", str(f)], ["sweep", str(f)]):
        t0 = time.perf_counter()
        assert main(argv) == 2
        err = one_line_error(capsys, f"{f}: ", YAML_ERRORS[name] if argv[0] != "sweep" else "")
        assert len(err) < 400 and time.perf_counter() - t0 < 3, (argv, err)
    assert sorted(os.listdir(chdir_tmp)) == ["bad.yaml"]


@pytest.mark.parametrize("kind", ["symlink loop", "under a file", "a folder", "unreadable", "fifo"])
def test_unreadable_scenario_files_are_one_line(tiny, chdir_tmp, capsys, kind):
    if kind == "unreadable" and ROOT:
        pytest.skip("root reads a chmod 000 file")
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    path, expect = {
        "symlink loop": ("loop.yaml", "too many levels of symbolic links"),
        "under a file": ("s.yaml/x.yaml", "a part of the path is a file, not a folder"),
        "a folder": ("dir.yaml", "is a folder, not a scenario file"),
        "unreadable": ("s.yaml", "permission denied"),
        "fifo": ("fifo.yaml", "not a regular file"),
    }[kind]
    if kind == "symlink loop":
        os.symlink("loop.yaml", chdir_tmp / "loop.yaml")
    elif kind == "a folder":
        (chdir_tmp / "dir.yaml").mkdir()
    elif kind == "unreadable":
        f.chmod(0)
    elif kind == "fifo":
        os.mkfifo(chdir_tmp / "fifo.yaml")
    for argv in (["validate", path], ["run", path]):
        assert main(argv) == 2
        one_line_error(capsys, f"{path}: ", expect)


# --- keys named rightly, nothing silently accepted -------------------------------------------------

SILENT = [
    (
        "controller.bounds",
        {"a1_min": 2.0, "a1_max": 1.0, "a3_min": 1.0, "a3_max": 2.0},
        "controller.bounds.a1_max: must be >= controller.bounds.a1_min (2), got 1",
    ),
    ("controller.bounds", {"a3_min": 3.0, "a3_max": 2.0}, "controller.bounds.a3_max: must be >="),
    ("name", "two\nlines", "name: must be one line without control characters, got 'two\\nlines'"),
    ("name", "", "name: must not be empty"),
    ("output", "", "output: must not be empty"),
    ("output", "a\rb", "output: must be one line"),
    ("controller.rbf.nodes", 1e300, "controller.rbf.nodes:"),  # (it was blamed on controller.G1)
]


@pytest.mark.parametrize("key,value,expect", SILENT, ids=[f"{k}={v!r}"[:30] for k, v, _ in SILENT])
def test_what_was_silently_accepted_or_wrongly_named_is_refused_by_its_key(
    tiny, chdir_tmp, capsys, key, value, expect
):
    setkey(tiny, key, value)
    f = write_yaml(chdir_tmp / "bad.yaml", tiny)
    assert main(["validate", str(f)]) == 2
    one_line_error(capsys, f"{f}: {expect}")


def test_validate_runs_the_checks_run_makes_before_its_first_trial(tiny, chdir_tmp, capsys):
    tiny["controller"]["projection"] = {"P_from_assumption3": True}
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["validate", str(f)]) == 2
    one_line_error(capsys, "controller.projection.P_from_assumption3: the bounds of Assumption 3 lack")
    tiny["controller"]["bounds"] = {"a1_min": 0.5, "a1_max": 1.0, "a3_min": 1.0, "a3_max": 2.0}
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["validate", str(f)]) == 0
    assert (
        "checked as run checks before its first trial: reduced model built, controller ailc resolved"
        in capsys.readouterr().out
    )


# --- identify --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args,expect",
    [
        (["--duration", "0"], "--duration: must be a number of seconds >= 10"),
        (["--duration", "-5"], "--duration: must be"),
        (["--duration", "nan"], "--duration: must be"),
        (["--duration", "inf"], "--duration: must be"),
        (["--duration", "1e-9"], "--duration: must be"),
        (["--duration", "1e7"], "--duration: 1e+07 s at dt = 0.001 s is 1e+10 samples; at most 1e+06"),
        (["--amplitude", "0"], "--amplitude: must be > 0 and <= 0.2 rad"),
        (["--amplitude", "-0.01"], "--amplitude: must be > 0"),
        (["--amplitude", "nan"], "--amplitude: must be > 0"),
        (["--out", "."], ".: is a folder; give a file name"),
        (["--out", "s.yaml/x.yaml"], "s.yaml/x.yaml: s.yaml is a file, not a folder"),
        (["--out", "/proc/ailc/x.yaml"], "/proc/ailc/x.yaml: cannot write in /proc"),
        (["--out", ""], "--out: must not be empty"),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_identify_checks_its_arguments_before_the_work(tiny, chdir_tmp, capsys, monkeypatch, args, expect):
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    if "--out" in args:  # checked before the identification runs: it must never start
        monkeypatch.setattr("ailc.commands.identify.identify_plant", lambda *a, **k: pytest.fail("ran first"))
    assert main(["identify", str(f), *args]) == 2
    one_line_error(capsys, expect)


# --- --out under a file, read-only, /proc -----------------------------------------------------------


@pytest.mark.parametrize(
    "out,expect",
    [
        ("s.yaml/D", "s.yaml/D: "),
        ("s.yaml", "s.yaml: exists and is not a folder"),
        ("/proc/ailc-test", "/proc/ailc-test: cannot write in /proc"),
        ("/proc/self", "not empty and not an ailc folder"),
        ("ro/D", "ro/D: cannot write in"),
    ],
)
@pytest.mark.parametrize("command", ["run", "compare"])
def test_an_output_folder_that_cannot_be_written_is_one_line(tiny, chdir_tmp, capsys, command, out, expect):
    if out.startswith("ro/") and ROOT:
        pytest.skip("root writes into a read-only folder")
    (chdir_tmp / "ro").mkdir(mode=0o555)
    if command == "compare":
        s = {k: v for k, v in tiny.items() if k != "plant"}
        s["plant"] = {"type": "jsbsim", "aircraft": "737"}
    else:
        s = tiny
    f = write_yaml(chdir_tmp / "s.yaml", s)
    assert main([command, str(f), "--out", out, "--quiet"]) == 2
    one_line_error(capsys, expect)
    assert sorted(os.listdir(chdir_tmp)) == ["ro", "s.yaml"]


# --- corrupt run folders on resume ------------------------------------------------------------------


def _corrupt(d, how):
    ck, csv = d / "checkpoint.npz", d / "trials.csv"
    data = ck.read_bytes()
    if how == "checkpoint truncated":
        ck.write_bytes(data[: len(data) // 2])
    elif how == "checkpoint bit-flipped":
        i = len(data) // 2  # inside the estimates' data
        ck.write_bytes(data[:i] + bytes([data[i] ^ 0x10]) + data[i + 1 :])
    elif how == "checkpoint empty":
        ck.write_bytes(b"")
    elif how == "checkpoint garbage":
        ck.write_bytes(os.urandom(len(data)))
    elif how == "checkpoint missing a key":
        from ailc.core.fileio import read_npz, write_npz

        arrays = read_npz(ck)
        del arrays["k_done"]
        write_npz(ck, arrays)
    elif how == "checkpoint a folder":
        ck.unlink()
        ck.mkdir()
    elif how == "trials.csv missing":
        csv.unlink()
    elif how == "trials.csv garbled":
        csv.write_bytes(csv.read_bytes().replace(b"0.", b"x."))
    elif how == "trials.csv a folder":
        csv.unlink()
        csv.mkdir()
    elif how == "trials.csv shorter":
        csv.write_bytes(csv.read_bytes()[:-40])
    elif how == "a trace missing":
        (d / "traces" / "trial_0002.npz").unlink()
    elif how == "a trace garbage":
        (d / "traces" / "trial_0002.npz").write_bytes(b"PK\x03\x04 not an archive")
    elif how == "run.json damaged":
        (d / "run.json").write_text("{not json")
    elif how == "scenario.yaml missing":
        (d / "scenario.yaml").unlink()


CORRUPT = {
    "checkpoint truncated": "checkpoint.npz: damaged",
    "checkpoint bit-flipped": "checkpoint.npz: damaged",
    "checkpoint empty": "checkpoint.npz: damaged",
    "checkpoint garbage": "checkpoint.npz: damaged",
    "checkpoint missing a key": "checkpoint.npz: damaged (k_done missing",
    "checkpoint a folder": "checkpoint.npz: damaged",
    "trials.csv missing": "trials.csv: missing, but",
    "trials.csv garbled": "trials.csv: damaged",
    "trials.csv a folder": "trials.csv: not a file",
    "trials.csv shorter": "trials.csv: shorter",
    "a trace missing": "traces/trial_0002.npz: missing",
    "a trace garbage": "traces/trial_0002.npz: damaged",
    "run.json damaged": "run.json: damaged",
    "scenario.yaml missing": "scenario.yaml: missing",
}


@pytest.fixture(scope="module")
def interrupted_folder(tmp_path_factory):
    """A run folder Ctrl-C'd after trial 3 of 6 (built once for the table below)."""
    import conftest
    from _pytest.monkeypatch import MonkeyPatch

    base = tmp_path_factory.mktemp("base")
    s = copy.deepcopy(conftest.SMALL)
    s["time"]["T"], s["trials"], s["traces"] = 0.5, 6, {"keep": [2]}
    f = write_yaml(base / "s.yaml", s)
    mp = MonkeyPatch()
    try:
        mp.setattr("ailc.reports.run.write_figures", lambda run_dir, figures: {})
        interrupt_at(mp, 3)
        cwd = os.getcwd()
        os.chdir(base)
        try:
            assert main(["run", str(f), "--out", "D", "--quiet"]) == 130
        finally:
            os.chdir(cwd)
    finally:
        mp.undo()
    return base / "D"


@pytest.mark.parametrize("how", list(CORRUPT))
def test_a_corrupt_run_folder_is_refused_naming_the_file_and_left_as_it_was(
    interrupted_folder, chdir_tmp, capsys, how
):
    d = chdir_tmp / "D"
    shutil.copytree(interrupted_folder, d)
    _corrupt(d, how)
    before = snapshot(d)
    assert main(["run", "--resume", "D", "--quiet"]) == 2
    err = one_line_error(capsys, CORRUPT[how])
    assert len(err) < 400
    assert snapshot(d) == before  # nothing changed (no NUL padding, no lock file)


def test_leftovers_and_a_stray_file_in_traces_do_not_stop_a_resume(interrupted_folder, chdir_tmp, capsys):
    d = chdir_tmp / "D"
    shutil.copytree(interrupted_folder, d)
    (d / "traces" / "notes.txt").write_text("mine")
    (d / "traces" / "trial_0004.npz").write_bytes(b"written, then killed before its checkpoint")
    (d / ".trials.csv.x1.tmp").write_text("half")
    (d / "traces" / ".trial_0004.npz.x2.tmp").write_text("half")
    assert main(["run", "--resume", "D", "--quiet"]) == 0
    assert sorted(p.name for p in d.rglob("*tmp")) == []
    assert (d / "traces" / "notes.txt").read_text() == "mine"
    assert main(["run", str(interrupted_folder.parent / "s.yaml"), "--out", "R", "--quiet"]) == 0
    same_results(d, chdir_tmp / "R")


# --- signals, disk, exit 1 only for a diverged trial ----------------------------------------------


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_a_signal_ends_with_its_status_and_a_resumable_folder(tiny, chdir_tmp, capsys, sig, code):
    tiny["trials"], tiny["time"]["T"] = 100000, 0.5
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen(
        [sys.executable, "-m", "ailc", "run", str(f), "--out", "D", "--quiet"],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    csv = chdir_tmp / "D" / "trials.csv"
    deadline = time.time() + 60
    while time.time() < deadline and (not csv.exists() or csv.read_bytes().count(b"\n") < 4):
        time.sleep(0.02)
    assert main(["run", str(f), "--out", "D", "--quiet"]) == 2  # item 5 across processes
    one_line_error(capsys, f"in use by another ailc command (pid {proc.pid})")
    proc.send_signal(sig)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == code, err
    assert "Traceback" not in err and "are saved. Continue with: ailc run --resume D" in err
    assert not any(p.name.endswith(".tmp") for p in (chdir_tmp / "D").rglob("*"))
    assert not (chdir_tmp / "D" / ".ailc.lock").exists()
    from ailc.core.fileio import read_npz

    k = int(read_npz(chdir_tmp / "D" / "checkpoint.npz")["k_done"])
    assert main(["run", "--resume", "D", "--trials", str(k + 2), "--quiet"]) == 0
    assert main(["run", str(f), "--out", "R", "--trials", str(k + 2), "--quiet"]) == 0
    same_results(chdir_tmp / "D", chdir_tmp / "R")


def test_a_signal_inside_a_callback_from_c_is_delivered_once_it_returned():
    def callback():  # stands for JSBSim's logger, which C++ calls
        signal.raise_signal(signal.SIGINT)  # the handler runs here, inside the callback...
        return "returned normally"

    from_c(callback)
    with pytest.raises(Interrupted) as info:
        with signals_as_exceptions():
            assert callback() == "returned normally"  # ... and does not raise there,
            time.sleep(1.0)  # but a moment later
    assert info.value.exit_code == 130
    signal.signal(signal.SIGINT, signal.default_int_handler)  # (the block leaves it ignored)


def test_interrupted_before_the_first_checkpoint_says_so_and_resume_starts_it(
    tiny, chdir_tmp, capsys, monkeypatch
):
    import ailc.flying.campaign

    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    with monkeypatch.context() as m:
        m.setattr(
            ailc.flying.campaign.SampledTrial, "__call__", lambda *a: (_ for _ in ()).throw(KeyboardInterrupt)
        )
        assert main(["run", str(f), "--out", "D", "--quiet"]) == 130
    err = capsys.readouterr().err
    assert (
        "interrupted before trial 1 ended; no trial is saved. Start it again with: ailc run --resume D" in err
    )
    assert "completed trials are saved" not in err
    assert main(["run", "--resume", "D", "--quiet"]) == 0
    assert main(["run", str(f), "--out", "R", "--quiet"]) == 0
    same_results(chdir_tmp / "D", chdir_tmp / "R")


def test_interrupted_while_writing_the_report_resume_writes_it(tiny, chdir_tmp, capsys, monkeypatch):
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    with monkeypatch.context() as m:
        m.setattr("ailc.reports.run.write_figures", lambda *a: (_ for _ in ()).throw(Interrupted(15)))
        assert main(["run", str(f), "--out", "D", "--quiet"]) == 143
    assert (
        "interrupted while writing the report; all 6 trials are saved. Write it with: "
        "ailc run --resume D" in capsys.readouterr().err
    )
    assert not (chdir_tmp / "D" / "report.md").exists()
    assert main(["run", "--resume", "D", "--quiet"]) == 0
    assert (chdir_tmp / "D" / "report.md").is_file()


def test_disk_full_is_one_line_exit_3_and_the_folder_stays_resumable(tiny, chdir_tmp, capsys, monkeypatch):
    from ailc.flying.store import RunStore

    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    original = RunStore.checkpoint

    def full(self, columns, row, state, k, *a):
        if k == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self.run_dir / "checkpoint.npz"))
        return original(self, columns, row, state, k, *a)

    with monkeypatch.context() as m:
        m.setattr(RunStore, "checkpoint", full)
        assert main(["run", str(f), "--out", "D", "--quiet"]) == 3
    one_line_error(capsys, "D/checkpoint.npz: No space left on device", "resumable")
    assert main(["run", "--resume", "D", "--quiet"]) == 0
    assert main(["run", str(f), "--out", "R", "--quiet"]) == 0
    same_results(chdir_tmp / "D", chdir_tmp / "R")


def test_exit_1_is_a_diverged_trial(tiny, chdir_tmp):
    tiny["controller"]["p_law_sign"] = "as_printed"
    tiny["controller"]["delta_k"] = {"a": 1.0, "l": 2}
    del tiny["controller"]["projection"]
    tiny["time"]["T"], tiny["trials"] = 3.0, 50
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["run", str(f), "--out", "D", "--quiet"]) == 1
    assert main(["run", "--resume", "D", "--quiet"]) == 1  # a stopped run stays stopped
    assert main(["run", "--resume", "D", "--trials", "60", "--quiet"]) == 2


# --- leftovers ---------------------------------------------------------------------------------------


def test_stale_jsbsim_work_folders_and_staging_folders_are_removed(tiny, chdir_tmp):
    from jsbsim_bridge.plant import remove_stale_work_folders

    tmp = chdir_tmp / "tmp"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    for name in (f"ailc-jsbsim-{dead.pid}-abc", f"ailc-jsbsim-{os.getppid()}-def", "ailc-jsbsim-old"):
        (tmp / name / "aircraft").mkdir(parents=True)
    assert [p.name for p in remove_stale_work_folders(tmp)] == [f"ailc-jsbsim-{dead.pid}-abc"]
    assert sorted(os.listdir(tmp)) == [f"ailc-jsbsim-{os.getppid()}-def", "ailc-jsbsim-old"]
    stale = chdir_tmp / ".D.new-x1y2"  # a killed run's staging folder
    stale.mkdir()
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["run", str(f), "--out", "D", "--quiet", "--trials", "1"]) == 0
    assert not stale.exists()
    assert tempfile.gettempdir()


# --- issue 36: names that are not one folder name, hostile formulas, from the command line -------


def _tree(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize("command", ["sweep", "falsify"])
@pytest.mark.parametrize("name", ["../../../X", ".escape", "a\\b"])
def test_a_sweep_or_falsification_named_out_of_runs_is_refused_by_its_key(
    tiny, chdir_tmp, capsys, command, name
):
    """Not the scenario's name: the sweep file's and the falsification file's, by the same rule."""
    work = chdir_tmp / "a" / "b"
    work.mkdir(parents=True)
    os.chdir(work)
    tiny["trials"] = 1
    base = write_yaml(work / "base.yaml", tiny)
    spec = {"name": name, "base": str(base), "keys": {"reference.amplitude": {"uniform": [0.5, 1.0]}}}
    if command == "sweep":
        spec = {"name": name, "base": str(base), "grid": {"controller.c1": [20, 23]}}
    else:
        spec |= {"requirements": {"r": {"over": "trials", "formula": "always(max_abs_z1 <= 9)"}}, "budget": 2}
    f = write_yaml(work / f"{command}.yaml", spec)
    before = _tree(chdir_tmp)
    for argv in (
        ([command, str(f), "--quiet"], ["validate", str(f)]) if command == "sweep" else ([command, str(f)],)
    ):
        assert main(argv) == 2
        one_line_error(capsys, f"{f}: name: names a folder (runs/<name>), so it must be one folder name")
    assert _tree(chdir_tmp) == before


@pytest.mark.parametrize(
    "formula, words",
    [
        ("always(abs(u) >= \u22121)", "U+2212"),
        ("always(u \u2264 1)", "U+2264 (LESS-THAN OR EQUAL TO)"),
        ("eventually[-2:1](abs(u) <= 1)", "is negative"),
        ("always[0:0.00" + "1" * 300 + "](abs(u) <= 1)", "digits) is not a whole number"),
        ("not " * 120 + "(u <= 1)", "nested too deeply"),
        ("always(u <= 1) or " * 200 + "always(u <= 1)", "characters long"),
    ],
)
def test_a_hostile_formula_is_one_line_from_run_and_validate_with_nothing_else_on_stderr(
    tiny, chdir_tmp, capfd, formula, words
):
    tiny["requirements"] = {"r": {"over": "trace", "formula": formula}}
    f = write_yaml(chdir_tmp / "bad.yaml", tiny)
    for argv in (["validate", str(f)], ["run", str(f), "--out", "r", "--quiet"]):
        t0 = time.perf_counter()
        assert main(argv) == 2
        assert time.perf_counter() - t0 < 5
        out, err = capfd.readouterr()
        assert out == "" and err.count("\n") == 1 and err.startswith(f"{f}: requirements.r.formula: "), err
        assert words in err and "token recognition" not in err
    assert not (chdir_tmp / "r").exists()
