"""Baselines on JSBSim: every baseline, with the default design ``ailc baselines`` draws from the
plant's facts, completes every trial of the shipped jets and of one nobody tuned for (a 787-8
profile written here), inside the elevator's travel. Run with
``python -m pytest -m jsbsim tests/commands/test_baselines_jsbsim.py``."""

import json

import pytest

pytestmark = pytest.mark.jsbsim
pytest.importorskip("jsbsim")

from conftest import REPO  # noqa: E402

from ailc.cli import main  # noqa: E402

BASELINES = ("ailc_no_learning", "pd_ilc", "lqr", "pid")


def _profile_787(path):
    """The 737's profile made a 787-8's: its model and its pitch channel's +-0.35 rad (787-8.xml)."""
    text = (REPO / "aircraft" / "737.yaml").read_text()
    text = text.replace('model: "737"', 'model: "787-8"').replace("0.30", "0.35")
    text = text[: text.index("\nbounds:")] + "\n"  # its Assumption-3 bounds are the 737's
    path.write_text(text)
    return path


def _fly(target: str) -> dict:
    assert main(["baselines", target, "--out", "b", "--trials", "2", "--workers", "1", "--quiet"]) == 0
    return json.loads(open("b/baselines.json").read())


@pytest.mark.parametrize("target", ["jsbsim_737", "787-8"])
def test_every_baseline_completes_every_trial_with_its_default_design(target, chdir_tmp):
    if target == "787-8":
        assert main(["init", str(_profile_787(chdir_tmp / "b787.yaml")), "--out", "s787.yaml"]) == 0
        target = "s787.yaml"
    s = _fly(target)
    travel = s["designs"]["lqr"]["basis"]["u_range"]
    assert travel[0] < 0 < travel[1]
    for kind in BASELINES:
        n = s["numbers"][kind]
        assert (n["status"], n["complete_trials"]) == ("completed", 2), (kind, n["message"])
        assert n["max_abs_u"] < min(-travel[0], travel[1]) and n["sat_steps_total"] == 0, kind
