"""``ailc.diff``: in memory it writes nothing; into a folder it writes the folder ``ailc diff``
writes; a result saved from memory gives the same files; run and sweep results that have a folder
are compared by it; bad input is the command line's one-line error."""

import copy
import json
import os
import shutil
from pathlib import Path

import pytest
from conftest import SMALL, write_yaml

import ailc
from ailc.cli import main


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """Two run folders (2 and 3 trials of one scenario) and two sweep folders (one sweep twice)."""
    d = tmp_path_factory.mktemp("diff")
    raw = copy.deepcopy(SMALL)
    raw.update(trials=2, time={"T": 0.5, "dt": 0.001}, traces={"keep": []})
    f = write_yaml(d / "s.yaml", raw)
    sw = write_yaml(d / "sw.yaml", {"name": "t", "base": str(f), "grid": {"controller.c1": [20, 23]}})
    with pytest.MonkeyPatch.context() as mp:  # (the folders' figures are not what is compared)
        for where in ("ailc.reports.run", "ailc.commands.sweep.report"):
            mp.setattr(f"{where}.write_figures", lambda out, figures: {})
        ailc.run(f, out=d / "a")
        ailc.run(f, trials=3, out=d / "b")
        for name in ("sa", "sb"):
            ailc.sweep(sw, workers=1, out=d / name)
    return d


def _json(path):
    out = json.loads(path.read_text())
    out.pop("made")
    return out


def test_diff_in_memory_writes_nothing_and_is_the_commands_comparison(folders, tmp_path, monkeypatch, capsys):
    a, b = folders / "a", folders / "b"
    assert main(["diff", str(a), str(b), "--out", str(tmp_path / "cli")]) == 0
    printed = capsys.readouterr().out.strip()
    monkeypatch.chdir(tmp_path / "cli")  # (not empty: nothing new must appear in it)
    before = sorted(p.name for p in (tmp_path / "cli").iterdir())
    d = ailc.diff(a, b)
    assert sorted(p.name for p in (tmp_path / "cli").iterdir()) == before and d.folder is None
    assert d.headline == "2 of 2 trials identical; 1 verdict changed" and d.exit_code == 0
    assert printed == f"{tmp_path / 'cli'}/diff.md: {d.headline}"
    summary = dict(d.summary())
    assert summary.pop("made")["ailc"] == ailc.__version__ and summary == _json(
        tmp_path / "cli" / "diff.json"
    )
    assert d.compared == "run" and d.common == 2 and d.identical == 2
    assert [v["key"] for v in d.verdicts_changed] == ["learning"]
    assert sorted(d.campaigns) == ["a", "b"] and d.campaigns["b"].trials_run == 3
    assert list(d.to_pandas().index)[:2] == ["max_abs_z1", "rms_z1"]
    from matplotlib.figure import Figure

    figures = d.plot()
    assert len(figures) == 1 and isinstance(figures[0], Figure)
    saved = d.save(tmp_path / "saved")
    assert saved.folder == tmp_path / "saved"
    assert json.loads((tmp_path / "saved" / "diff.json").read_text()) == d.summary()
    assert _json(tmp_path / "saved" / "diff.json") == _json(tmp_path / "cli" / "diff.json")
    for name in ("run.json", "diff_learning.png"):
        assert (tmp_path / "saved" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_diff_into_a_folder_is_the_command_and_takes_results_with_a_folder(folders, chdir_tmp):
    ra, rb = ailc.open_run(folders / "a"), ailc.open_run(folders / "b")
    d = ailc.diff(ra, rb, out=ailc.AUTO)
    assert d.folder == Path("runs/diff_a_b")  # (runs/diff_<A's name>_<B's name>, as the command's default)
    assert main(["diff", str(folders / "a"), str(folders / "b"), "--out", "cli"]) == 0
    assert _json(chdir_tmp / "cli" / "diff.json") == _json(d.folder / "diff.json")
    mine, theirs = ((chdir_tmp / x / "diff.md").read_text().splitlines()[:-1] for x in (d.folder, "cli"))
    assert mine == theirs  # (but the date line)


def test_diff_of_two_sweeps(folders, tmp_path, monkeypatch):
    monkeypatch.setattr("ailc.commands.sweep.report.write_figures", lambda out, figures: {})
    sa = ailc.sweep(resume=folders / "sa", workers=1)  # (a result with a folder; its report written again)
    d = ailc.diff(sa, folders / "sb")
    assert d.compared == "sweep" and d.headline == "2 of 2 cases identical; 0 verdicts changed"
    assert list(d.to_pandas().index) == ["c0001", "c0002"] and d.campaigns == {}
    assert main(["diff", str(folders / "sa"), str(folders / "sb"), "--out", str(tmp_path / "cli")]) == 0
    assert _json(tmp_path / "cli" / "diff.json") == {k: v for k, v in d.summary().items() if k != "made"}


def test_bad_input_is_the_commands_one_line_error(folders, tmp_path, small):
    with pytest.raises(ailc.AILCError, match=r"^nowhere: no such folder$"):
        ailc.diff("nowhere", folders / "a")
    with pytest.raises(ailc.AILCError, match="is a run folder and .* a sweep folder: ailc diff compares two"):
        ailc.diff(folders / "a", folders / "sa")
    with pytest.raises(ailc.AILCError, match=r"^--out: must not be empty$"):
        ailc.diff(folders / "a", folders / "b", out=" ")
    small.update(trials=1, time={"T": 0.2, "dt": 0.001})
    with pytest.raises(
        ailc.AILCError, match="^ailc diff: A is a run result in memory: save it to a folder first$"
    ):
        ailc.diff(ailc.run(write_yaml(tmp_path / "s.yaml", small)), folders / "a")
    assert not (tmp_path / "runs").exists()


def _fifo(p):
    p.unlink()
    os.mkfifo(p)


SWEEP_DAMAGE = {  # a sweep folder's sweep.json, damaged (issue 36: new cases of a damaged folder read)
    "a list": lambda p: p.write_text("[]"),
    "rows that are not mappings": lambda p: p.write_text(json.dumps({"rows": [1, 2]})),
    "rows without their case": lambda p: p.write_text(json.dumps({"rows": [{"pass": 1}]})),
    "a FIFO": _fifo,
    "not UTF-8": lambda p: p.write_bytes(b"\xff\xfe\x00{"),
}


@pytest.mark.parametrize("case", list(SWEEP_DAMAGE))
def test_a_damaged_sweep_folder_is_refused_in_one_line(case, folders, tmp_path, capsys):
    d = tmp_path / "sa"
    shutil.copytree(folders / "sa", d)
    SWEEP_DAMAGE[case](d / "sweep.json")
    assert main(["diff", str(d), str(folders / "sb")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and f"{d / 'sweep.json'}" in err, err
