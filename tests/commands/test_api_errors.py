"""The Python API's argument checking (issue 36): every function ``ailc`` exports refuses a wrong
argument with the project's one-line :class:`~ailc.core.errors.AILCError` (not a ValueError,
TypeError, AttributeError or KeyError from deep inside), before any work and writing nothing;
``out=DIR`` is refused exactly as ``--out DIR`` is; ``out=AUTO`` writes a fresh folder each call."""

import json
import os

import pytest
from conftest import write_yaml

import ailc
from ailc.cli import main
from ailc.core.errors import AILCError

pytestmark = pytest.mark.usefixtures("no_figures")

S = "s.yaml"  # the tiny scenario, written into the working folder by the fixture

#: function -> wrong calls (args, kwargs, words of the one-line error)
BAD = {
    "load": [
        ((5,), {}, "5: no such scenario file"),
        ((S,), {"overrides": [("trials", 2)]}, "overrides: a mapping of dotted keys"),
        ((S,), {"overrides": {5: 1}}, "overrides: a key is a dotted name"),
        ((S,), {"overrides": {"controller..c1": 1}}, "overrides: a key is a dotted name"),
        ((S,), {"trials": "3"}, "--trials: a whole number"),
    ],
    "run": [
        ((S,), {"out": 5}, "--out: a folder (a path), ailc.AUTO or None, got int"),
        ((S,), {"out": "  "}, "--out: must not be empty"),
        ((), {"resume": 5}, "--resume: a path"),
        ((S,), {"trials": 2.5}, "--trials: a whole number"),
        ((S,), {"progress": "yes"}, "progress: True or False"),
        ((S,), {"explain_budget": None}, "--explain-budget"),
    ],
    "open_run": [
        ((5,), {}, "open_run: folder: a path"),
        ((None,), {}, "open_run: folder: a path"),
        (("nowhere",), {}, "not a run folder"),
    ],
    "validate": [
        ((5,), {}, "ailc validate: a file, the name of a shipped one or a Scenario, got int"),
        (("nowhere.yaml",), {}, "nowhere.yaml"),
    ],
    "identify": [((S,), {"out": 5}, "--out: a path"), ((S,), {"duration": -1}, "duration")],
    "compare": [
        ((S,), {"overrides": [1]}, "overrides: a mapping"),
        ((S,), {}, "ailc compare needs a jsbsim scenario"),
    ],
    "baselines": [((S,), {"controllers": ["nope"]}, "nope"), ((S,), {"workers": "2"}, "--workers")],
    "sweep": [((), {}, "give a SWEEP"), ((), {"resume": 5}, "--resume: a path")],
    "falsify": [((), {}, "give a falsification FILE"), ((), {"resume": 5}, "--resume: a path")],
    "probability": [
        ((), {}, "give a probability FILE"),
        ((), {"resume": 5}, "--resume: a path"),
        ((S,), {"budget": "many"}, "--budget: a number of campaigns"),
    ],
    "report": [
        ((5,), {}, "ailc report: FOLDER: a path"),
        (("nowhere",), {}, "nowhere: no such folder"),
        ((".",), {"everything": "yes"}, "everything: True or False"),
    ],
    "margins": [((S,), {"at": [0]}, "--at"), ((S,), {"error_ratio": -1}, "--error-ratio")],
    "explain": [(("nowhere",), {}, "nowhere"), ((S,), {"workers": 0}, "--workers")],
    "diff": [((5, 6), {}, "ailc diff: A: a path"), ((None, "x"), {}, "ailc diff: A: a path")],
    "trim": [(("737",), {"workers": 0}, "--workers"), (("737",), {"out": 5}, "--out: a folder")],
    "envelope": [(("737",), {"workers": 0}, "--workers"), (("737",), {"out": []}, "--out: a folder")],
    "init": [((S,), {"T": -1}, "--T: must be a number of seconds > 0"), ((S,), {"out": 5}, "--out: a path")],
    "schema": [(("nope",), {}, "nope"), ((), {"write": 5}, "--write: a path")],
    "shipped": [],  # (no arguments)
}
CALLS = [(name, a, kw, words) for name, calls in BAD.items() for a, kw, words in calls]


def test_every_exported_function_is_tried():
    functions = {
        n for n in ailc.__all__ if callable(getattr(ailc, n)) and not isinstance(getattr(ailc, n), type)
    }
    assert functions == set(BAD)


@pytest.fixture
def scenario_here(tiny, chdir_tmp):
    tiny["trials"] = 1
    write_yaml(chdir_tmp / S, tiny)
    return chdir_tmp


@pytest.mark.parametrize("name, args, kwargs, words", CALLS, ids=[f"{c[0]}-{i}" for i, c in enumerate(CALLS)])
def test_a_wrong_argument_is_one_line_and_nothing_is_written(scenario_here, name, args, kwargs, words):
    with pytest.raises(AILCError) as e:
        getattr(ailc, name)(*args, **kwargs)
    assert words in str(e.value) and "\n" not in str(e.value), str(e.value)
    assert sorted(os.listdir(scenario_here)) == [S]


def test_a_missing_trace_or_column_names_what_is_kept(scenario_here):
    r = ailc.run(S, explain_budget=0)
    for k, words in (
        (5, "trial 5's trace is not kept (kept: 1"),
        (True, "a trial number"),
        ("1", "a trial number"),
    ):
        with pytest.raises(AILCError, match=r"kept: 1") as e:
            r.trace(k)
        assert words in str(e.value) and isinstance(e.value, KeyError) and "\n" not in str(e.value)
    with pytest.raises(AILCError, match="has no column 'nope' \\(it has: t, gamma"):
        r.trace(1)["nope"]


# --- out=: the command line's check, in the one place; AUTO a fresh folder ------------------------


def _mine(folder, files=("report.md", "trials.csv")):
    folder.mkdir()
    for f in files:
        (folder / f).write_text(f"my own {f}\n")
    return {f: (folder / f).read_text() for f in files}


@pytest.mark.parametrize("kind", ["a user's folder", "a falsify folder", "a sweep folder"])
def test_out_refuses_what_the_command_line_refuses_and_changes_nothing(scenario_here, capsys, kind):
    folder = scenario_here / "dir"
    before = _mine(folder)
    if kind != "a user's folder":
        (folder / "run.json").write_text(json.dumps({"tool": "ailc", "kind": kind.split()[1]}))
        before["run.json"] = (folder / "run.json").read_text()
    with pytest.raises(AILCError) as api:
        ailc.run(S, out=folder, explain_budget=0)
    assert main(["run", S, "--out", str(folder), "--quiet"]) == 2
    assert capsys.readouterr().err == f"{api.value}\n"  # the same check, the same words
    r = ailc.run(S, explain_budget=0)
    with pytest.raises(AILCError) as saved:
        r.save(folder)
    assert str(saved.value) == str(api.value)
    assert {f: (folder / f).read_text() for f in before} == before
    assert sorted(os.listdir(folder)) == sorted(before)


def test_auto_writes_a_fresh_folder_each_call_and_the_command_line_replaces_its_own(scenario_here):
    first = ailc.run(S, out=ailc.AUTO, explain_budget=0)
    (scenario_here / "runs" / "small" / "note.txt").write_text("kept")
    second = ailc.run(S, out=ailc.AUTO, explain_budget=0)
    (scenario_here / "runs" / "small-3").write_text("a file where -3 would go")
    third = ailc.run(S, out=ailc.AUTO, explain_budget=0)
    assert [str(r.folder) for r in (first, second, third)] == ["runs/small", "runs/small-2", "runs/small-4"]
    assert (scenario_here / "runs" / "small" / "note.txt").read_text() == "kept"
    assert all((r.folder / "report.md").is_file() for r in (first, second, third))
    from ailc.commands.inputs import AUTO, DEFAULT, output_folder

    (scenario_here / "runs" / "empty").mkdir()
    assert output_folder(AUTO, "runs/empty") == output_folder(DEFAULT, "runs/empty")  # empty: free
    assert str(output_folder(DEFAULT, "runs/small")) == "runs/small"
    # the command line's default is as before: its own kind of folder replaced as a whole
    assert main(["run", S, "--quiet"]) == 0
    assert not (scenario_here / "runs" / "small" / "note.txt").exists()
    assert not (scenario_here / "runs" / "small-5").exists()
