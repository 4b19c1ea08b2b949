"""The shipped paper scenarios against the paper's section-4 values, read from the YAML files.

The section-4 numbers are written out here once (from the paper, as EQUATIONS.md restates
it), independently of the scenario files, and each shipped file is checked
against them: as data (model, uncertainties, x(0), reference, Assumption-3 bounds, trials) and
by flying the parsed controller beside the hand-written laws of tests/hand_ailc.py built from
these numbers (gains, RBF settings and initial estimates as the controller actually uses them).
"""

import math

import numpy as np
import pytest
import yaml
from conftest import REPO
from hand_ailc import HandAILC

from ailc.controllers.ailc import AILC, TRACE_LABELS
from ailc.scenario.file import load_scenario

# Section 4 of Zhang, Tian, Yan (2022), as printed.
MODEL = {"Lbar_0": -0.1, "Lbar_a": 0.74, "M_alpha": 0.1, "M_q": -0.02, "M_delta": 1.36, "VT": 200.0, "g": 9.8}
DELTA = {  # Delta_i(t) of section 4
    "Delta1": lambda t: 0.01 * np.sin(2 * t),
    "Delta2": lambda t: 0.1 * np.cos(2 * t),
    "Delta3": lambda t: 0.05 * np.sin(t) * np.cos(2 * t),
}
GAINS = dict(
    c=(23.0, 3.0, 40.0),
    G1=[42, 0.1, 0.1, 2, 2, 0.1, 0.1, 0.1, 0.1],
    G2=70.0,
    G3=0.1,
    G4=[37] + [0.1] * 8,
    G5=1.0,
    G6=[40] + [0.1] * 8,
    G7=1000.0,
    G8=0.1,
)
RBF = dict(
    nodes=9,
    ranges={"gamma": (-1.0, 1.0), "alpha": (-1.0, 1.0), "q": (-1.0, 1.0)},
    widths={"gamma": 5.3, "alpha": 5.3, "q": 5.3},
)
INITIAL = dict(
    w0=(
        [11.6, 0.1, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01],
        [1, 0.001, 0.01, 0.01, 0.001, 0.01, 0.01, 0.01, 0.001],
        [30, 0.01, 0.1, 0.01, 0.01, 0.01, 0.00, 0.01, 0.009],
    ),
    S0=(0.1, 0.1, 0.1),
    P0=(0.01, 0.01),
)
BOUNDS = {"a1_max": 0.74, "a3_max": 0.36}  # Assumption 3 as printed
ITERATIONS = 400

# What each file chooses where the paper is silent, or (paper_tuned) changes on purpose;
# docs/DESIGN.md and the files' comments give the reasons.
CHOICES = {
    "paper": dict(p_sign=+1.0, tau=0.01, dt=1e-4, delta_floor=0.0, S_max=None, ramp_tau=None),
    "paper_tuned": dict(p_sign=-1.0, tau=0.05, dt=1e-3, delta_floor=0.1, S_max=(1.0, 1.0, 1.0), ramp_tau=0.3),
}
SCENARIOS = sorted(CHOICES)


def path(name):
    return REPO / "scenarios" / f"{name}.yaml"


def raw(name):
    return yaml.safe_load(path(name).read_text())


def delta_from_terms(terms, t):
    """Delta_i(t) from a scenario's term list [{amp, sin, cos}] (an absent factor is 1)."""
    out = np.zeros_like(t)
    for term in terms:
        v = term["amp"] * np.ones_like(t)
        if "sin" in term:
            v = v * np.sin(term["sin"] * t)
        if "cos" in term:
            v = v * np.cos(term["cos"] * t)
        out += v
    return out


@pytest.mark.parametrize("name", SCENARIOS)
def test_model_uncertainties_and_initial_state_are_section_4(name):
    """Parameters exactly as printed (no constant moment), each Delta_i equal to the paper's
    formula at 200 times over the trial (abs 1e-15), x(0) = 0 every trial."""
    s = load_scenario(path(name))
    assert s.plant["params"] == dict(MODEL, M_0=0.0)
    t = np.linspace(0.0, s.T, 200)
    for key, formula in DELTA.items():
        shipped = delta_from_terms(s.plant["uncertainty"][key], t)
        np.testing.assert_allclose(shipped, formula(t), rtol=0, atol=1e-15, err_msg=key)
    assert list(s.plant["initial_state"]) == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("name", SCENARIOS)
def test_reference_bounds_rbf_and_iterations_are_section_4(name):
    """y_r = sin t (paper_tuned fades it in, its documented change), the Assumption-3 bounds as
    printed, 9 Gaussian nodes on [-1, 1] of width 5.3, 400 iterations."""
    r = raw(name)
    ramp = CHOICES[name]["ramp_tau"]
    assert r["reference"] == ({"amplitude": 1.0, "omega": 1.0} | ({"ramp_tau": ramp} if ramp else {}))
    assert r["controller"]["bounds"] == BOUNDS
    assert r["controller"]["rbf"] == {"nodes": RBF["nodes"], "range": [-1.0, 1.0], "width": 5.3}
    assert r["trials"] == ITERATIONS


def test_paper_tuned_differs_from_paper_only_where_it_says_so():
    """Every leaf of the two files compared: the differences are the five documented changes
    (plus name, description, output) and nothing else. This also covers what flying
    paper_tuned cannot show: with its S_hat <= 1 the S laws' gains G2, G5, G7 are masked by the
    projection within the first samples, whereas paper.yaml's flight sees them."""

    def leaves(d, prefix=""):
        out = {}
        for k, v in d.items():
            out.update(leaves(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
        return out

    a, b = leaves(raw("paper")), leaves(raw("paper_tuned"))
    differ = {k for k in a.keys() | b.keys() if a.get(k) != b.get(k)}
    assert differ == {
        "name",
        "description",
        "output",
        "reference.ramp_tau",
        "time.dt",
        "controller.delta_k.floor",
        "controller.p_law_sign",
        "controller.derivative.tau",
        "controller.projection.S_max",
    }


def hand_controller(name):
    """The paper's laws with section 4's numbers and the file's documented choices."""
    c = CHOICES[name]
    return HandAILC(
        **GAINS,
        **RBF,
        **INITIAL,
        delta_a=1.0,
        delta_l=2,
        delta_floor=c["delta_floor"],
        p_sign=c["p_sign"],
        derivative="filter",
        tau=c["tau"],
        dt=c["dt"],
        S_max=c["S_max"],
    )


@pytest.mark.parametrize("name", SCENARIOS)
def test_parsed_controller_flies_the_section_4_gains_networks_and_initial_estimates(name):
    """The scenario's controller (as parsed from the file) beside the hand laws built from the
    numbers above: equal initial estimates (exactly), then 5 samples of trial 1 and 30 of trial
    5 (1/Delta_5 = 25 for paper, 10 with paper_tuned's floor) with equal u, alpha_i_dot (rel
    1e-10) and estimate increments (rel 1e-8: a mistyped gain or weight changes them by far more).
    """
    s = load_scenario(path(name))
    c = CHOICES[name]
    assert s.dt == c["dt"] and s.T == pytest.approx(2 * math.pi, rel=1e-15)
    ctl, hand = AILC(s.controller, s.dt), hand_controller(name)
    np.testing.assert_array_equal(ctl.estimates(), hand.estimates())
    row = np.zeros(len(TRACE_LABELS))
    cols = [TRACE_LABELS.index(n) for n in ("alpha1_dot", "alpha2_dot")]
    for k, samples in ((1, 5), (5, 30)):
        ctl.begin_trial(k)
        hand.begin_trial(k)
        for n in range(samples):
            t = n * s.dt
            x = np.array([0.2 * np.sin(40 * t), 0.05 + 0.1 * np.cos(30 * t), 0.3 * np.sin(50 * t + 0.2)])
            yr, yrd = np.sin(t + 0.3), np.cos(t + 0.3)
            before, h_before = ctl.estimates(), hand.estimates()
            u = ctl.step(x, t, yr, yrd, row)
            h = hand.step(x, t, yr, yrd)
            assert u == pytest.approx(h["u"], rel=1e-10), (k, n)
            rates = [h["alpha1_dot"], h["alpha2_dot"]]
            assert row[cols] == pytest.approx(rates, rel=1e-10, abs=1e-12), (k, n)
            np.testing.assert_allclose(
                ctl.estimates() - before,
                hand.estimates() - h_before,
                rtol=1e-8,
                atol=1e-15,
                err_msg=f"trial {k}, sample {n}",
            )
