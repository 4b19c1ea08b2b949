"""ailc validate's warnings: silent on the shipped reduced scenarios, and firing on a time
network that misses [0, T] and a gamma network the reference leaves."""

import copy

import pytest

from ailc.advice import advice
from ailc.scenario import build_plant, load_scenario, parse_scenario
from conftest import REPO


def _advice(s):
    plant = build_plant(s, None)
    try:
        return advice(s, plant)
    finally:
        plant.close()


def test_silent_on_the_shipped_reduced_scenarios():
    for name in ("paper", "paper_tuned", "paper_tuned_initial_error"):
        assert _advice(load_scenario(REPO / "scenarios" / f"{name}.yaml")) == [], name


def test_a_time_network_short_of_the_trial_and_a_reference_beyond_the_gamma_network(small):
    raw = copy.deepcopy(small)
    raw["controller"]["rbf"] = {"nodes": 9, "range": [-0.5, 0.5], "width": 1.0, "time": {"range": [0.0, 1.0]}}
    warnings = _advice(parse_scenario(raw))
    assert any(w.startswith("controller.rbf.time.range [0, 1] s does not span the trial [0, 3] s")
               for w in warnings)
    assert any(w.startswith("controller.rbf.gamma.range [-0.5, 0.5] rad does not contain") for w in warnings)


@pytest.mark.jsbsim
def test_jsbsim_reference_beyond_the_envelope_is_named():
    pytest.importorskip("jsbsim")
    s = load_scenario(REPO / "scenarios" / "jsbsim_737.yaml")
    assert _advice(s) == []
    steep = s.with_overrides({"reference.amplitude": 0.26, "reference.period": 10.0})   # 15 deg at 10 s
    w = _advice(steep)
    assert any(x.startswith("reference: its peak rate") and "more than the envelope leaves" in x
               for x in w), w


def test_validate_prints_the_warnings_on_stderr_and_exits_0(small, tmp_path, capsys):
    from ailc.cli import main
    from conftest import write_yaml

    raw = copy.deepcopy(small)
    raw["controller"]["rbf"] = {"nodes": 9, "range": [-0.5, 0.5], "width": 1.0}
    f = write_yaml(tmp_path / "s.yaml", raw)
    assert main(["validate", str(f)]) == 0
    out, err = capsys.readouterr()
    assert "OK" in out and f"{f}: warning: controller.rbf.gamma.range" in err
    assert main(["validate", str(REPO / "scenarios" / "paper_tuned.yaml")]) == 0
    assert capsys.readouterr().err == ""
