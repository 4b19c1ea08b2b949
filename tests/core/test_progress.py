"""Issue 29: the tool says what it is doing (ailc.core.progress): phase lines, numba's compiling said
when (and only when) numba compiles, an estimate of the time left that leaves the start-up out,
--quiet silent, the API silent unless progress=True; and the smaller command-line items:
--version, validate telling files apart by content, suggestions, ailc list's columns."""

from __future__ import annotations

import importlib.util
import os
import re
import sys

import pytest
from conftest import REPO, SMALL, write_yaml

import ailc
from ailc.cli import main
from ailc.commands.validate import KINDS, kind_of
from ailc.core import progress
from ailc.kernels import jit


def test_the_pace_leaves_out_each_workers_first_item():
    """Two workers, each item 10 s, the first two after 5 s of start-up each: finished at 15,
    15.1, 25, 25.1, ... The time left is (items left) x 5 s as soon as a whole round is known."""
    pace = progress.Pace(workers=2)
    for t in (15.0, 15.1):
        pace.done(t)
        assert pace.left(6) is None  # only the start-up known yet
    pace.done(25.0)
    assert pace.left(5) == pytest.approx(25.0)
    pace.done(25.1)
    assert pace.left(4) == pytest.approx(20.0)
    one = progress.Pace(workers=1)
    for t in (40.0, 41.0, 42.0):  # a 39 s compile in the first trial, then 1 s each
        one.done(t)
    assert one.left(10) == pytest.approx(10.0)


def test_progress_lines_say_the_time_left_and_are_plain_in_a_log(capsys):
    p = progress.Progress(every=0.0)
    row = {"max_abs_z1": 0.1, "rms_z1": 0.05, "max_abs_u": 1.0, "diverged": 0}
    for k in (1, 2, 3):
        p(k, 10, row)
    err = capsys.readouterr().err
    assert "\r" not in err and err.count("\n") == 3
    assert "trial 1/10" in err.splitlines()[0] and "left" not in err.splitlines()[0]
    assert re.search(r"trial 3/10 .*left\)$", err.splitlines()[2])


def test_phases_are_said_when_shown_and_only_the_workers_own_in_a_worker(capsys, monkeypatch):
    progress.phase("not shown")
    with progress.showing(True):
        progress.phase("loading")
        assert os.environ[progress.ENV] == str(os.getpid())
        with progress.showing(False):
            progress.phase("quiet inside")
    monkeypatch.setenv(progress.ENV, "1")  # a worker: another process switched it on
    progress.phase("the parent's phase")
    progress.phase("compiling", workers=True)
    assert capsys.readouterr().err.splitlines() == ["loading", f"worker {os.getpid()}: compiling"]


def _kernel_module(folder, name):
    path = folder / f"{name}.py"
    path.write_text("import numba\n\n@numba.njit(cache=True)\ndef twice(x):\n    return 2.0 * x\n")
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_compiling_is_said_when_numba_compiles_and_not_when_it_loads_its_cache(tmp_path, monkeypatch, capsys):
    """numba's compile event is the detection: a kernel compiled is said, the same kernel loaded
    from numba's cache (in a new dispatcher, as in a new process) is not."""
    monkeypatch.setattr(jit, "_ROOTS", {*jit._ROOTS, str(tmp_path)})
    monkeypatch.setattr(jit._LISTENER, "said", False)
    with progress.showing(True):
        assert _kernel_module(tmp_path, "k1").twice(2.0) == 4.0
        first = capsys.readouterr().err
        sys.modules.pop("k1", None)
        monkeypatch.setattr(jit._LISTENER, "said", False)
        assert _kernel_module(tmp_path, "k1").twice(3.0) == 6.0  # the cache written by the first
        second = capsys.readouterr().err
    assert first.startswith("compiling the kernels (numba; once after an install") and second == ""


def test_quiet_says_nothing_and_a_run_says_its_trials(tmp_path, chdir_tmp, capsys):
    raw = dict(SMALL, trials=2, time={"T": 0.5, "dt": 0.001}, traces={"keep": []})
    f = write_yaml(tmp_path / "s.yaml", raw)
    assert main(["run", str(f), "--out", "q", "--quiet"]) == 0
    assert capsys.readouterr().err == ""
    assert main(["run", str(f), "--out", "v"]) == 0
    err = capsys.readouterr().err
    assert "trial 1/2" in err and "trial 2/2" in err and "drawing 8 figures for the report" in err
    ailc.run(f, out="api")  # the API: silent by default
    assert capsys.readouterr().err == ""
    ailc.run(f, progress=True)
    assert "trial 2/2" in capsys.readouterr().err


def test_version_names_ailc_numpy_numba_and_jsbsim(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"ailc {ailc.__version__} python ") and " numba " in out and " jsbsim " in out


def test_validate_tells_the_kinds_apart_by_content(capsys):
    assert [
        kind_of(c)[0] for c in ({"base": "x"}, {"model": "737"}, {"model_dir": "m"}, {"plant": {}}, [])
    ] == ["sweep", "aircraft profile", "aircraft profile", "scenario", "scenario"]
    assert KINDS[-1][1] == ()  # the last row takes every other file
    assert main(["validate", "paper_tuned_assumption3"]) == 0
    assert "OK (sweep paper_tuned_assumption3: 12 cases of 150 trials" in capsys.readouterr().out
    assert main(["validate", str(REPO / "scenarios" / "paper_tuned.yaml")]) == 0


@pytest.mark.jsbsim
def test_validate_builds_and_trims_an_aircraft_profile(capsys):
    assert main(["validate", "737"]) == 0
    out = capsys.readouterr()
    assert "OK (aircraft profile: JSBSim 737 built and trimmed" in out.out


@pytest.mark.parametrize(
    "arg,said",
    [
        ("paper_tuned.yaml", "no such scenario file; did you mean the shipped scenario 'paper_tuned'"),
        ("paper_tund", "did you mean 'paper_tuned' or 'paper'"),
    ],
)
def test_a_missing_scenario_suggests_the_shipped_one(arg, said, chdir_tmp, capsys):
    assert main(["run", arg]) == 2
    err = capsys.readouterr().err
    assert said in err and err.count("\n") == 1


def test_list_aligns_every_description(capsys):
    assert main(["list"]) == 0
    rows = [
        line
        for line in capsys.readouterr().out.splitlines()
        if line.startswith("  ") and not line.startswith("  (")
    ]
    starts = {len(line) - len(line[2:].split(" ", 1)[1].lstrip()) for line in rows if " " in line[2:]}
    assert len(rows) > 15 and len(starts) == 1 and all(len(line) <= 110 for line in rows)


def test_to_pandas_says_how_to_install_pandas_when_it_is_missing(monkeypatch):
    from ailc.core.errors import AILCError
    from ailc.flying.results import require_pandas

    assert require_pandas().__name__ == "pandas"
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if it were not installed
    with pytest.raises(AILCError, match="to_pandas needs pandas, an optional dependency: pip install pandas"):
        require_pandas()
