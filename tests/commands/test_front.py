"""The Python API: load, change a key, run, read the result and its figures, without the CLI."""


import numpy as np

import ailc
from ailc.core.errors import AILCError
from ailc.flying.campaign import run_campaign


def test_run_in_memory_equals_the_campaign_loop_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    s = ailc.load("paper_tuned", trials=2, overrides={"time.T": 0.5, "controller.c1": 25})
    r = ailc.run(s)
    ref = run_campaign(s)
    assert r.rows == ref.rows and np.array_equal(r.state, ref.state)
    assert list(tmp_path.iterdir()) == []
    assert ailc.diagnose(r, s).findings and ailc.figures(r)[0].name.startswith("fig02")


def test_run_into_a_folder_writes_the_run_folder(tmp_path):
    r = ailc.run("paper_tuned", trials=1, overrides={"time.T": 0.3}, out=tmp_path / "x")
    assert r.trials_run == 1 and (tmp_path / "x" / "report.md").is_file()
    assert (tmp_path / "x" / "trials.csv").is_file()


def test_bad_keys_are_the_usual_one_line_error():
    try:
        ailc.load("paper_tuned", overrides={"controller.c1": -3})
    except AILCError as err:
        assert str(err).endswith("controller.c1: must be > 0, got -3")
    else:
        raise AssertionError("no error")


def test_a_run_folder_keeps_each_trace_once_and_reads_back_as_the_result(tmp_path):
    """Issue 12: the kept traces are in traces/ only (what resume reads is what readers read), and
    a folder of the older layout (all traces in one traces.npz) still loads to the same result."""
    import json
    import shutil

    from ailc.core.fileio import read_npz, write_json, write_npz
    from ailc.flying.results import CampaignResult, trace_key

    r = ailc.run("paper_tuned", trials=3, overrides={"time.T": 0.5, "traces.keep": [2]}, out=tmp_path / "x")
    d = tmp_path / "x"
    assert not (d / "traces.npz").exists()
    assert sorted(p.name for p in (d / "traces").iterdir()) == ["trial_0001.npz", "trial_0002.npz",
                                                                 "trial_0003.npz"]
    new = CampaignResult.load(d)
    assert new.rows == r.rows and np.array_equal(new.state, r.state) and new.trace_labels == r.trace_labels
    for k, tr in r.traces.items():
        assert np.array_equal(new.traces[k].data, tr.data) and new.traces[k].labels == tr.labels
        assert np.array_equal(new.traces[k].telemetry, tr.telemetry)
    old = tmp_path / "old"                        # as the older version wrote it
    shutil.copytree(d, old)
    arrays = {"trace_labels": np.array(r.trace_labels),
              "telemetry_labels": np.array(r.telemetry_labels, dtype="U32"),
              "estimates": read_npz(d / "checkpoint.npz")["estimates"]}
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
