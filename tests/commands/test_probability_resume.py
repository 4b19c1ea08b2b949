"""``ailc probability --resume`` on a damaged or foreign probability folder, and a probability file's
``name`` (issue 36's classes, on the command that came after their fixes): the plan and every
campaign's record and scenario are read and checked first, by falsify's readers, so a damaged one is
one line, exit 2, and nothing in the folder is flown, removed or written; where the estimate writes
(``cases/``, ``cases/worst.yaml``, its results) a symbolic link is refused, its target untouched; a
``name`` that would lead the default folder out of ``runs/`` is refused when the file is read."""

import copy
import json
import os
import shutil

import pytest
import yaml
from conftest import SMALL, write_yaml
from support import one_line_error, snapshot

import ailc
from ailc.cli import main
from ailc.core.errors import AILCError

PLAN = "probability_plan.json"


def _spec(base):
    return {
        "name": "t",
        "base": str(base),
        "keys": {
            "plant.params.M_delta": {"normal": [1.5, 0.3]},
            "reference.amplitude": {"normal": [1.0, 0.2]},
        },
        "requirements": {"elevator": {"over": "trace", "formula": "always(abs(u) <= 2400)", "scale": 1000}},
        "method": "monte_carlo",
        "budget": 6,
        "batch": 3,
        "target_cov": 0.0,
        "seed": 2,
    }


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    d = tmp_path_factory.mktemp("probability")
    raw = copy.deepcopy(SMALL)
    raw["trials"], raw["time"], raw["traces"] = 2, {"T": 0.5, "dt": 0.001}, {"keep": []}
    return write_yaml(d / "base.yaml", raw)


@pytest.fixture(scope="module")
def finished(base):
    f = write_yaml(base.parent / "p.yaml", _spec(base))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("ailc.commands.probability.report.write_figures", lambda out, figures: {})
        assert (
            main(["probability", str(f), "--out", str(base.parent / "P"), "--workers", "1", "--quiet"]) == 0
        )
    return base.parent / "P"


def _json_edit(change):
    def edit(p):
        p.write_text(json.dumps(change(json.loads(p.read_text()))))

    return edit


def _options(**kw):
    return _json_edit(lambda d: {**d, "options": {**d["options"], **kw}})


def _text(**kw):
    return _json_edit(lambda d: {**d, "text": yaml.safe_dump(yaml.safe_load(d["text"]) | kw)})


def _fifo(p):
    p.unlink()
    os.mkfifo(p)


DAMAGE = {
    "plan a list": (PLAN, lambda p: p.write_text("[1, 2]")),
    "plan without source": (PLAN, _json_edit(lambda d: d.pop("source") and d)),
    "plan without base_dir": (PLAN, _json_edit(lambda d: d.pop("base_dir") and d)),
    "plan with an extra option": (PLAN, _options(workers=3)),
    "plan text: 5": (PLAN, _json_edit(lambda d: {**d, "text": 5})),
    "plan budget a word": (PLAN, _options(budget="many")),
    "plan without its trials option": (
        PLAN,
        _json_edit(lambda d: {**d, "options": {k: v for k, v in d["options"].items() if k != "trials"}}),
    ),
    "plan trials 0": (PLAN, _options(trials=0)),
    "plan budget true": (PLAN, _options(budget=True)),
    "plan of a falsification": (PLAN, _json_edit(lambda d: {**d, "kind": "falsify"})),
    "plan text not YAML": (PLAN, _json_edit(lambda d: {**d, "text": "keys: [unclosed"})),
    "plan's name out of runs/": (PLAN, _text(name="/../../../X")),
    "plan's method unknown": (PLAN, _text(method="bayes")),
    "p0002.json a list": ("cases/p0002.json", lambda p: p.write_text("[1, 2]")),
    "p0001.json without method": ("cases/p0001.json", _json_edit(lambda d: d.pop("method") and d)),
    "p0001.json the optimizer's": ("cases/p0001.json", _json_edit(lambda d: {**d, "method": "optimizer"})),
    "p0001.json x of one coordinate": ("cases/p0001.json", _json_edit(lambda d: {**d, "x": [1.5]})),
    "p0001.json x null": ("cases/p0001.json", _json_edit(lambda d: {**d, "x": [None, 1.0]})),
    "p0002.json of another campaign": ("cases/p0002.json", _json_edit(lambda d: {**d, "eval": "p0009"})),
    "p0003.json a FIFO": ("cases/p0003.json", _fifo),
    "p0001.yaml not text": ("cases/p0001.yaml", lambda p: p.write_bytes(b"\xff\xfe\x00garbage")),
}


@pytest.mark.parametrize("case", list(DAMAGE))
def test_a_damaged_probability_folder_is_refused_in_one_line_before_anything_changes(
    case, finished, tmp_path, capsys
):
    d = tmp_path / "P"
    shutil.copytree(finished, d)
    name, damage = DAMAGE[case]
    damage(d / name)
    before = snapshot(d)
    assert main(["probability", "--resume", str(d), "--workers", "1", "--quiet"]) == 2
    one_line_error(capsys, str(d))
    assert snapshot(d) == before  # nothing flown, removed or written


@pytest.mark.parametrize("link", ["cases", "cases/worst.yaml", "probability.json"])
def test_a_symlink_where_probability_writes_is_refused_and_its_target_untouched(
    link, finished, tmp_path, capsys
):
    d = tmp_path / "P"
    shutil.copytree(finished, d)
    target = tmp_path / "elsewhere"
    shutil.move(d / link, target)
    if target.is_dir():
        (target / "mine.txt").write_text("a user's file")
    (d / link).symlink_to(target, target_is_directory=target.is_dir())
    before, theirs = snapshot(d), (snapshot(target) if target.is_dir() else target.read_bytes())
    assert main(["probability", "--resume", str(d), "--workers", "1", "--quiet"]) == 2
    one_line_error(capsys, f"{d / link}: a symbolic link")
    assert snapshot(d) == before
    assert (snapshot(target) if target.is_dir() else target.read_bytes()) == theirs


def test_an_undamaged_finished_folder_still_resumes_to_the_same_bytes(finished, tmp_path):
    d = tmp_path / "P"
    shutil.copytree(finished, d)
    before = (d / "probability.json").read_bytes()
    p = ailc.probability(resume=d, workers=1)
    assert (
        p.campaigns == 6
        and p.timing["campaigns_this_run"] == 0
        and [r["eval"] for r in p.failing] == ["p0003"]
    )
    assert (d / "cases" / "worst.yaml").read_bytes() == (finished / "cases" / "worst.yaml").read_bytes()
    assert (d / "probability.json").read_bytes() == before and p.summary()["p_f"] == p.p_f
    assert (finished / "report.html").is_file()  # (the page, written as falsify writes its own)


@pytest.mark.parametrize("name", ["/../../../X", "../X", "..", "a/b", ".hidden", " t"])
def test_a_name_that_leaves_runs_is_refused_when_the_file_is_read(name, base, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    f = write_yaml(tmp_path / "bad.yaml", _spec(base) | {"name": name})
    assert main(["probability", str(f), "--quiet"]) == 2
    one_line_error(capsys, "bad.yaml", "name: names a folder")
    with pytest.raises(AILCError, match="name: names a folder"):
        ailc.probability(f, out=ailc.AUTO)
    assert sorted(os.listdir(tmp_path)) == ["bad.yaml"]
    assert not (tmp_path.parent / "X").exists() and not (base.parent / "X").exists()


def test_the_api_refuses_wrong_arguments_in_one_line_writing_nothing(base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    f = write_yaml(tmp_path / "p.yaml", _spec(base))
    for args, kw, words in [
        ((), {"resume": 5}, "--resume: a path (a str or a Path), got int"),
        ((), {"resume": " "}, "--resume: must not be empty"),
        ((f,), {"out": 5}, "--out: a folder (a path), ailc.AUTO or None, got int"),
        ((f,), {"budget": 1.5}, "--budget: a number of campaigns"),
        ((f,), {"trials": "2"}, "--trials: "),
        ((f,), {"progress": "yes"}, "progress: True or False"),
        ((tmp_path / "p.yaml",), {"resume": tmp_path}, "takes no file"),
    ]:
        with pytest.raises(AILCError) as e:
            ailc.probability(*args, **kw)
        assert words in str(e.value) and "\n" not in str(e.value), str(e.value)
    assert sorted(os.listdir(tmp_path)) == ["p.yaml"]
