"""``ailc report FOLDER`` on a damaged or foreign folder (issue 36): the folder, its marker and its
files are checked first, so a damaged summary or table is one line, exit 2, and the page it had is
kept as it was (a page is rendered whole, then written to a temporary file and renamed); a page that
is a symbolic link is refused, its target untouched; the API's wrong arguments are the project's
one-line error. The first cases of each table are the issue's; the others new cases of the class."""

import copy
import json
import os
import shutil

import pytest
from conftest import SMALL, write_yaml
from support import one_line_error, snapshot

import ailc
from ailc.cli import main
from ailc.core.errors import AILCError


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    raw = copy.deepcopy(SMALL)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.5, "dt": 0.001}, {"keep": [2]}
    write_yaml(d / "s.yaml", raw)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("ailc.reports.run.write_figures", lambda out, figures: {})
        assert main(["run", str(d / "s.yaml"), "--out", str(d / "R"), "--quiet"]) in (0, 1)
    return d / "R"


def _fifo(p):
    p.unlink()
    os.mkfifo(p)


def _set(path, key, value):
    """summary.json at ``path`` with ``key`` set to ``value``."""
    path.write_text(json.dumps({**json.loads(path.read_text()), key: value}))


DAMAGE = {
    "summary.json a list": ("summary.json", lambda p: p.write_text("[]")),
    "summary.json without kept_traces": (
        "summary.json",
        lambda p: p.write_text(
            json.dumps({k: v for k, v in json.loads(p.read_text()).items() if k != "kept_traces"})
        ),
    ),
    "trials.csv binary": ("trials.csv", lambda p: p.write_bytes(b"\xff\xfe\x00\x01garbage")),
    "trials.csv empty": ("trials.csv", lambda p: p.write_text("")),
    # new cases
    "summary.json not JSON": ("summary.json", lambda p: p.write_text("{garbage")),
    "summary.json a FIFO": ("summary.json", _fifo),
    "trials.csv nan digits": ("trials.csv", lambda p: p.write_text(p.read_text().replace("0.", "nan", 3))),
    "run.json a list": ("run.json", lambda p: p.write_text("[1]")),
    "run.json of another tool": ("run.json", lambda p: p.write_text('{"tool": "x", "kind": "run"}')),
    "a trace a FIFO": ("traces/trial_0002.npz", _fifo),
    # what only the run folders' one checked reader sees (each gave a page before)
    "summary.json trials_run a float": ("summary.json", lambda p: _set(p, "trials_run", 1e308)),
    "summary.json findings a string": ("summary.json", lambda p: _set(p, "diagnosis", {"findings": "x"})),
}


@pytest.mark.parametrize("case", list(DAMAGE))
def test_a_damaged_folder_is_one_line_exit_2_and_its_page_is_kept(case, finished, tmp_path, capsys):
    d = tmp_path / "R"
    shutil.copytree(finished, d)
    name, damage = DAMAGE[case]
    damage(d / name)
    before = snapshot(d)
    assert main(["report", str(d)]) == 2
    one_line_error(capsys, str(d))
    assert snapshot(d) == before  # the page as it was; no temporary file left
    with pytest.raises(AILCError):
        ailc.report(d)


def test_a_symlinked_page_is_refused_and_its_target_untouched(finished, tmp_path, capsys):
    d = tmp_path / "R"
    shutil.copytree(finished, d)
    mine = tmp_path / "mine.html"
    mine.write_text("a user's page")
    (d / "report.html").unlink()
    (d / "report.html").symlink_to(mine)
    assert main(["report", str(d)]) == 2
    one_line_error(capsys, f"{d / 'report.html'}: a symbolic link")
    assert mine.read_text() == "a user's page" and (d / "report.html").is_symlink()


def test_a_foreign_folder_and_wrong_arguments_are_one_line(finished, tmp_path, capsys):
    (tmp_path / "f").mkdir()
    (tmp_path / "f" / "summary.json").write_text("{}")
    assert main(["report", str(tmp_path / "f")]) == 2
    one_line_error(capsys, "not a folder of ailc")
    for args, kw, words in [
        ((5,), {}, "ailc report: FOLDER: a path (a str or a Path), got int"),
        ((None,), {}, "ailc report: FOLDER: a path"),
        ((" ",), {}, "must not be empty"),
        ((tmp_path / "nowhere",), {}, "no such folder"),
        ((finished,), {"everything": "yes"}, "everything: True or False"),
    ]:
        with pytest.raises(AILCError) as e:
            ailc.report(*args, **kw)
        assert words in str(e.value) and "\n" not in str(e.value), str(e.value)
    assert sorted(os.listdir(tmp_path / "f")) == ["summary.json"]


def test_an_undamaged_folder_gets_the_same_page_again(finished, tmp_path):
    d = tmp_path / "R"
    shutil.copytree(finished, d)
    before = (d / "report.html").read_bytes()
    (d / "report.html").unlink()
    r = ailc.report(d)
    assert r.of == "run" and r.path == d / "report.html" and r.path.read_bytes() == before
    assert r.size == len(before) and not [p for p in os.listdir(d) if p.endswith(".tmp")]


def test_all_checks_every_run_folder_inside_before_writing_any_page(finished, tmp_path, capsys):
    d, elsewhere = tmp_path / "R", tmp_path / "elsewhere"
    shutil.copytree(finished, d)
    shutil.copytree(finished, elsewhere)
    (d / "worst").symlink_to(elsewhere, target_is_directory=True)  # a run folder inside, linked
    (d / "report.html").write_text("the page before")
    before, theirs = snapshot(d), snapshot(elsewhere)
    assert main(["report", str(d), "--all"]) == 2
    one_line_error(capsys, f"{d / 'worst'}: a symbolic link")
    assert snapshot(d) == before and snapshot(elsewhere) == theirs
    (d / "worst").unlink()
    shutil.copytree(finished, d / "worst")
    (d / "worst" / "summary.json").write_text("[]")  # damaged: found by the run folders' reader
    before = snapshot(d)  # before any page is written
    assert main(["report", str(d), "--all"]) == 2
    one_line_error(capsys, f"{d / 'worst' / 'summary.json'}: damaged")
    assert snapshot(d) == before and (d / "report.html").read_text() == "the page before"
