"""Identification on JSBSim (jsbsim marker): linearisation against the reference values, least
squares against the linearisation, and the YAML block a scenario can use as is."""

import copy

import pytest
import yaml
from conftest import REPO, SMALL

import ailc
from ailc.cli import main
from ailc.scenario.file import parse_scenario

pytestmark = pytest.mark.jsbsim

#: JSBSim's linearisation at 200 m/s, 20,000 ft (shared/notes/JSBSIM.md), delta = nose-up rad
REFERENCE = {
    "737": {"Lbar_a": 0.641, "M_alpha": -2.64, "M_q": -1.03, "M_delta": 2.44},
    "A320": {"Lbar_a": 0.671, "M_alpha": -8.02, "M_q": -0.43, "M_delta": 2.76},
}
#: stated tolerance of the least-squares fit against the linearisation (relative), on the 737.
#: M_q is the least excited and takes up what the reduced model leaves out (alpha_dot, speed);
#: on the A320 its fit differs by 11% (-0.379 against -0.425), the rest by less than 5%.
LS_TOLERANCE = {"Lbar_a": 0.05, "M_alpha": 0.05, "M_q": 0.10, "M_delta": 0.05}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """What ``ailc identify PROFILE --out FILE`` wrote, by jet."""
    out = {}
    for jet in REFERENCE:
        f = tmp_path_factory.mktemp("id") / f"{jet}.yaml"
        assert main(["identify", str(REPO / "aircraft" / f"{jet}.yaml"), "--out", str(f)]) == 0
        out[jet] = f.read_text()
    return out


@pytest.fixture(scope="module")
def identified(written):
    return {jet: yaml.safe_load(text) for jet, text in written.items()}


def test_the_function_in_memory_is_what_the_command_writes(tmp_path, monkeypatch):
    """(From one working folder: a profile inside it is named relative to it.)"""
    monkeypatch.chdir(tmp_path)
    r = ailc.identify("737")
    assert list(tmp_path.iterdir()) == []
    assert main(["identify", "737", "--out", "737.yaml"]) == 0
    assert r.text == (tmp_path / "737.yaml").read_text() and r.text.startswith("# ailc identify 737\n")
    assert r.identification.twin()[0] == "linearisation" and r.summary()["condition"]["aircraft"]


@pytest.mark.parametrize("jet", list(REFERENCE))
def test_linearisation_matches_the_reference_values(identified, jet):
    lin = identified[jet]["linearisation"]["params"]
    for k, v in REFERENCE[jet].items():
        assert lin[k] == pytest.approx(v, rel=0.01, abs=0.005), k


def test_least_squares_agrees_with_the_linearisation(identified):
    ls, lin = identified["737"]["least_squares"], identified["737"]["linearisation"]["params"]
    for k, tol in LS_TOLERANCE.items():
        assert ls["params"][k] == pytest.approx(lin[k], rel=tol), k
    assert ls["r2"]["gamma_eq"] > 0.99 and ls["r2"]["q_eq"] > 0.95
    assert ls["replay"]["rms_gamma"] < 0.25 * ls["replay"]["rms_signal_gamma"]
    assert ls["max_abs_dV_mps"] < 1.0  # the autothrottle held V_T during the excitation


def test_assumption3_is_checked_against_the_profile(identified):
    checks = identified["737"]["assumption3"]["checks"]["linearisation"]
    assert all(v.startswith("inside") for v in checks.values())


def test_the_params_block_is_a_scenarios_plant_params(identified):
    data = copy.deepcopy(SMALL)
    data["plant"]["params"] = {k: v for k, v in identified["737"]["least_squares"]["params"].items()}
    s = parse_scenario(data, "identified")
    assert s.plant["params"]["M_delta"] == identified["737"]["least_squares"]["params"]["M_delta"]


def test_identify_a_missing_profile_is_exit_2(capsys):
    assert main(["identify", "aircraft/nope.yaml"]) == 2
    assert capsys.readouterr().err == "aircraft/nope.yaml: no such file\n"
