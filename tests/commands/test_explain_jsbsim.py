"""The failures of the shipped JSBSim scenarios, each with a cause confirmed by a re-flight in
ailc run's budget: the 737 without a floor on Delta_k (trial 12: the growth of 1/Delta_k), with
sensor noise (trial 26: the sensor model), with the paper's printed design (trial 1: the design's
numbers); every finding of their reports follows its rule."""

from __future__ import annotations

import json

import pytest
from conftest import assert_findings_follow_their_rules

from ailc.cli import main

pytestmark = pytest.mark.jsbsim


@pytest.mark.parametrize(
    "scenario, trials, trial, cause",
    [
        ("jsbsim_737_no_floor", 13, 12, ["1/Delta_k held at trial k-1's"]),
        ("jsbsim_737_sensor_noise", 27, 26, ["ideal sensor and actuator"]),
        ("jsbsim_737_paper_gains", 1, 1, ["the design's numbers replaced by ailc init's"]),
    ],
)
def test_each_shipped_failure_has_a_cause_from_a_re_flight(scenario, trials, trial, cause, tmp_path):
    out = tmp_path / scenario
    assert main(["run", scenario, "--trials", str(trials), "--out", str(out), "--quiet"]) == 1
    summary = json.loads((out / "summary.json").read_text())
    f = next(f for f in summary["diagnosis"]["findings"] if f["key"] == "cause")
    n = f["numbers"]
    assert f["verdict"] == "yes" and n["trial"] == trial and n["reproduced"], f["text"]
    assert (n["saved_by"] or n["saved_by_broad"]) == cause, f["text"]
    assert assert_findings_follow_their_rules(out) > 10
