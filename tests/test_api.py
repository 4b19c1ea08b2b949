"""The Python API: load, change a key, run, read the result and its figures, without the CLI."""

import numpy as np

import ailc
from ailc.campaign import run_campaign
from ailc.errors import AILCError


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
