"""ailc validate's warnings: on the shipped reduced scenarios only the paper's own inconsistency
(Assumption 3's printed a3M = 0.36 against M_delta = 1.36), and firing on a time network that misses
[0, T], a gamma network the reference leaves, Assumption 3 at the scenario's condition, a sensor
noise the laws amplify beyond the elevator's travel."""

import copy

import pytest
from conftest import REPO
from support import warnings_of

from ailc.flying.assembly import build_plant
from ailc.scenario.file import load_scenario, parse_scenario

PAPER_A3 = (
    "assumption 3: at this condition the plant's reduced model has a3 = 1.36 > a3_max = 0.36 "
    "(controller.bounds)"
)


def test_on_the_shipped_reduced_scenarios_only_the_papers_assumption3():
    for name in ("paper", "paper_tuned", "paper_tuned_initial_error"):
        warnings = warnings_of(load_scenario(REPO / "scenarios" / f"{name}.yaml"))
        assert len(warnings) == 1 and warnings[0].startswith(PAPER_A3), (name, warnings)
    s = load_scenario(REPO / "scenarios" / "paper_tuned.yaml")
    s = s.with_overrides({"controller.bounds.a3_max": 2.0})
    assert warnings_of(s) == []


def test_a_time_network_short_of_the_trial_and_a_reference_beyond_the_gamma_network(small):
    raw = copy.deepcopy(small)
    raw["controller"]["rbf"] = {"nodes": 9, "range": [-0.5, 0.5], "width": 1.0, "time": {"range": [0.0, 1.0]}}
    warnings = warnings_of(parse_scenario(raw))
    assert any(
        w.startswith("controller.rbf.time.range [0, 1] s does not span the trial [0, 3] s") for w in warnings
    )
    assert any(w.startswith("controller.rbf.gamma.range [-0.5, 0.5] rad does not contain") for w in warnings)


@pytest.mark.jsbsim
def test_jsbsim_reference_beyond_the_envelope_is_named():
    pytest.importorskip("jsbsim")
    s = load_scenario(REPO / "scenarios" / "jsbsim_737.yaml")
    assert warnings_of(s) == []
    steep = s.with_overrides({"reference.amplitude": 0.26, "reference.period": 10.0})  # 15 deg at 10 s
    w = warnings_of(steep)
    assert any(
        x.startswith("reference: its peak rate") and "more than the envelope leaves" in x for x in w
    ), w


def test_validate_prints_the_warnings_on_stderr_and_exits_0(small, tmp_path, capsys):
    from conftest import write_yaml

    from ailc.cli import main

    raw = copy.deepcopy(small)
    raw["controller"]["rbf"] = {"nodes": 9, "range": [-0.5, 0.5], "width": 1.0}
    f = write_yaml(tmp_path / "s.yaml", raw)
    assert main(["validate", str(f)]) == 0
    out, err = capsys.readouterr()
    assert "OK" in out and f"{f}: warning: controller.rbf.gamma.range" in err
    assert main(["validate", str(REPO / "scenarios" / "paper_tuned.yaml")]) == 0
    err = capsys.readouterr().err
    assert err.startswith(f"{REPO / 'scenarios' / 'paper_tuned.yaml'}: warning: {PAPER_A3}")


def test_an_actuator_hysteresis_wider_than_the_u_the_reference_asks_is_named():
    """The rule: the span of u_r must be at least the hysteresis width; silent without one."""
    import dataclasses

    from ailc.judging.advice import actuator_limits, demand, reference_samples

    s = load_scenario(REPO / "scenarios" / "paper_tuned.yaml")
    plant = build_plant(s, None)
    try:
        facts = plant.facts(linearise=True)
    finally:
        plant.close()
    d = demand(reference_samples(s, s.reference.offset), s.dt, facts.model)
    span = d.u[1] - d.u[0]
    assert span > 0
    assert actuator_limits(s, facts, facts.model) == []  # no hysteresis
    assert actuator_limits(s, dataclasses.replace(facts, u_hysteresis=0.99 * span), facts.model) == []
    w = actuator_limits(s, dataclasses.replace(facts, u_hysteresis=1.01 * span), facts.model)
    assert len(w) == 1 and f"over {span:.3g} rad" in w[0] and "limit-cycle" in w[0]
    assert actuator_limits(s, dataclasses.replace(facts, u_hysteresis=1.0), None) == []  # no model


@pytest.mark.jsbsim
def test_the_c172x_elevator_hysteresis_is_named_by_validate(tmp_path, capsys):
    """The shipped c172x's elevator (0.05 rad of hysteresis) against the 737's 3 deg reference."""
    pytest.importorskip("jsbsim")
    from ailc.cli import main

    assert main(["init", "c172x", "--out", str(tmp_path / "c.yaml")]) == 0
    capsys.readouterr()
    assert main(["validate", str(tmp_path / "c.yaml")]) == 0
    err = capsys.readouterr().err
    assert "warning: actuator: the reference asks u to move over" in err and "0.05 rad wide" in err


@pytest.mark.jsbsim
def test_jsbsim_warnings_from_the_numbers_validate_has():
    """Assumption 3 at another condition (the linearisation validate computes leaves the profile's
    box), a sensor noise the laws amplify beyond the elevator's travel, a raw turbulence property."""
    pytest.importorskip("jsbsim")
    from ailc.core.errors import ScenarioError

    s = load_scenario(REPO / "scenarios" / "jsbsim_737.yaml")
    high = s.with_overrides({"plant.overrides.flight_condition.altitude_ft": 40000.0})
    assert any(
        w.startswith(
            "assumption 3: at this condition the plant's reduced model has a1 = 0.299232 < a1_min = 0.385"
        )
        for w in warnings_of(high)
    ), warnings_of(high)
    noisy = s.with_overrides({"disturbances": {"sensor": {"noise": [0.001, 0.0, 0.0], "seed": 1}}})
    assert any(
        w.startswith("disturbances.sensor.noise: a noise of 0.001 on the measured gamma moves u by about")
        for w in warnings_of(noisy)
    )
    quiet = s.with_overrides({"disturbances": {"sensor": {"noise": [0.00001, 0.0, 0.0], "seed": 1}}})
    assert not any("sensor" in w for w in warnings_of(quiet))
    with pytest.raises(
        ScenarioError,
        match=r"plant.overrides.properties.atmosphere/turb-type: switches on "
        r"JSBSim's turbulence .* \(disturbances.turbulence\)$",
    ):
        s.with_overrides({"plant.overrides.properties": {"atmosphere/turb-type": 3}})
