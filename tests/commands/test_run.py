"""``ailc.run``: in memory it writes nothing; into a folder it writes the run folder ``ailc run``
writes; a result saved from memory gives the same files as one flown into the folder; the result
reads back (``open_run``); bad input is the command line's one-line error."""

import json
import shutil

import numpy as np
import pytest
from conftest import write_yaml

import ailc
from ailc.cli import main
from ailc.core.errors import AILCError
from ailc.flying.campaign import run_campaign

#: the files of a run folder that equal campaigns give byte for byte
SAME = ("trials.csv", "checkpoint.npz", "scenario.yaml")


def _bytes(folder, names=SAME):
    out = {n: (folder / n).read_bytes() for n in names}
    out.update({f"traces/{p.name}": p.read_bytes() for p in sorted((folder / "traces").iterdir())})
    return out


def test_run_in_memory_is_the_campaign_loop_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    s = ailc.load("paper_tuned", trials=2, overrides={"time.T": 0.5, "controller.c1": 25})
    r = ailc.run(s)
    ref = run_campaign(s)
    assert r.campaign.rows == ref.rows and np.array_equal(r.campaign.state, ref.state)
    assert list(tmp_path.iterdir()) == [] and r.folder is None and r.paths == {}
    assert r.diagnosis.findings and r.exit_code == 0 and r.headline == r.diagnosis.headline
    assert r.summary()["diagnosis"] == r.diagnosis.to_json() and r.summary()["trials_run"] == 2
    assert repr(r).startswith("RunResult('paper_tuned': 2 of 2 trials, completed") and "in memory" in repr(r)
    figures = r.plot()
    from matplotlib.figure import Figure

    assert figures and all(isinstance(f, Figure) for f in figures)


def test_saved_from_memory_is_byte_for_byte_the_folder_flown_into(tmp_path, small):
    """The store writes a campaign saved from memory as it writes one flown into the folder."""
    small["trials"], small["traces"] = 4, {"keep": [2]}
    f = write_yaml(tmp_path / "s.yaml", small)
    flown = ailc.run(f, out=tmp_path / "flown")
    saved = ailc.run(f).save(tmp_path / "saved")
    assert saved.folder == tmp_path / "saved" and saved.paths["document"] == tmp_path / "saved" / "report.md"
    assert _bytes(tmp_path / "flown") == _bytes(tmp_path / "saved")
    a, b = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("flown", "saved"))
    for d in (a, b):
        del d["timing"], d["provenance"]
    assert a == b
    assert (tmp_path / "saved" / "report.md").is_file() and flown.summary()["status"] == "completed"


def test_the_function_into_a_folder_is_the_command(tmp_path, small, capsys):
    small["trials"] = 3
    f = write_yaml(tmp_path / "s.yaml", small)
    assert main(["run", str(f), "--out", str(tmp_path / "cli"), "--quiet"]) == 0
    r = ailc.run(f, out=tmp_path / "api")
    assert _bytes(tmp_path / "cli") == _bytes(tmp_path / "api")
    back = ailc.open_run(tmp_path / "api")
    assert back.campaign.rows == r.campaign.rows and back.diagnosis.to_json() == r.diagnosis.to_json()
    assert np.array_equal(back.campaign.x0_first, r.campaign.x0_first)


def test_resume_extends_a_saved_result_as_the_command_does(tmp_path, small):
    small["trials"] = 2
    f = write_yaml(tmp_path / "s.yaml", small)
    ailc.run(f).save(tmp_path / "a")
    ailc.run(f, out=tmp_path / "b")
    more_a = ailc.run(resume=tmp_path / "a", trials=4)
    more_b = ailc.run(resume=tmp_path / "b", trials=4)
    assert more_a.campaign.rows == more_b.campaign.rows and more_a.campaign.trials_run == 4
    assert _bytes(tmp_path / "a") == _bytes(tmp_path / "b")


def test_a_diverged_campaign_is_a_result_with_exit_code_1(tmp_path, small):
    small["trials"], small["divergence"] = 3, {"max_abs_u": 1e-6}
    r = ailc.run(write_yaml(tmp_path / "s.yaml", small), explain_budget=0)
    assert r.exit_code == 1 and not r.campaign.success and r.headline.startswith("stopped: ")


def test_save_refuses_a_folder_of_something_else_and_changes_nothing(tmp_path, small):
    r = ailc.run(ailc.load(write_yaml(tmp_path / "s.yaml", small), trials=1))
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    with pytest.raises(AILCError, match="not empty and not an ailc folder"):
        r.save(mine)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    shutil.rmtree(mine)


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"trials": 0}, "--trials: must be >= 1, got 0"),
        ({"explain_budget": -1}, "--explain-budget: a number of trials >= 0, got -1"),
        ({"overrides": {"controller.c1": -3}}, "controller.c1: must be > 0, got -3"),
        ({"overrides": [("controller.c1", 3)]}, "overrides: a mapping of dotted keys to values, got list"),
    ],
)
def test_bad_input_is_the_commands_one_line_error(kw, message):
    with pytest.raises(AILCError) as err:
        ailc.run("paper_tuned", **kw)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_run_folder_keeps_each_trace_once_and_reads_back_as_the_result(tmp_path):
    """The kept traces are in traces/ only (what resume reads is what readers read), and a folder
    of the older layout (all traces in one traces.npz) still loads to the same result."""
    from ailc.core.fileio import read_npz, write_json, write_npz
    from ailc.flying.results import CampaignResult, trace_key

    r = ailc.run(
        "paper_tuned", trials=3, overrides={"time.T": 0.5, "traces.keep": [2]}, out=tmp_path / "x"
    ).campaign
    d = tmp_path / "x"
    assert not (d / "traces.npz").exists()
    assert sorted(p.name for p in (d / "traces").iterdir()) == [
        "trial_0001.npz",
        "trial_0002.npz",
        "trial_0003.npz",
    ]
    new = CampaignResult.load(d)
    assert new.rows == r.rows and np.array_equal(new.state, r.state) and new.trace_labels == r.trace_labels
    for k, tr in r.traces.items():
        assert np.array_equal(new.traces[k].data, tr.data) and new.traces[k].labels == tr.labels
        assert np.array_equal(new.traces[k].telemetry, tr.telemetry)
    old = tmp_path / "old"  # as the older version wrote it
    shutil.copytree(d, old)
    arrays = {
        "trace_labels": np.array(r.trace_labels),
        "telemetry_labels": np.array(r.telemetry_labels, dtype="U32"),
        "estimates": read_npz(d / "checkpoint.npz")["estimates"],
    }
    for k, tr in r.traces.items():
        arrays.update({trace_key(k): tr.data, f"{trace_key(k)}_telemetry": tr.telemetry})
    write_npz(old / "traces.npz", arrays)
    summary = json.loads((old / "summary.json").read_text())
    del summary["trace_labels"]
    write_json(old / "summary.json", summary)
    (old / "checkpoint.npz").unlink()
    was = CampaignResult.load(old)
    assert was.rows == r.rows and np.array_equal(was.state, r.state) and sorted(was.traces) == [1, 2, 3]
    assert all(np.array_equal(was.traces[k].data, r.traces[k].data) for k in r.traces)
