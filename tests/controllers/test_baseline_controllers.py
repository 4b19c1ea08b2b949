"""The baseline controllers: ailc_no_learning, pd_ilc, lqr, pid (contract, design, learning, resume)."""

import copy

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
from conftest import same_result_files, write_yaml

from ailc.batch.designs import baseline_section, design_basis, plant_facts
from ailc.cli import main
from ailc.controllers.base import LinearFeedback, check_controller
from ailc.controllers.linear_design import (
    GAMMA_TOLERANCE,
    U_ASK_FACTOR,
    Basis,
    Weights,
    design_weights,
    linear_radius,
    state_space,
)
from ailc.controllers.pid import DAMPING, PHASE_MARGIN, ZERO_RATIO, PIDConfig, damper_gain, design_pid
from ailc.core.errors import ScenarioError
from ailc.core.registry import controller_class
from ailc.flying.campaign import run_campaign
from ailc.plants.facts import Assumption3, ModelParams
from ailc.scenario.file import parse_scenario

BASELINES = ("ailc_no_learning", "pd_ilc", "lqr", "pid")


def baseline(small: dict, kind: str, **keys) -> dict:
    """The small scenario flown by baseline ``kind`` (its section replaced; the AILC's kept
    for ailc_no_learning), designed on the plant's own parameters."""
    s = copy.deepcopy(small)
    if kind == "ailc_no_learning":
        s["controller"]["type"] = kind
    else:
        s["controller"] = {"type": kind, "model": dict(s["plant"]["params"]), **keys}
    return s


def linear(small: dict, kind: str, trials: int, **keys) -> dict:
    """A reduced plant that is its own linear design model: no gravity term (VT huge), no
    constant, no uncertainty; a small faded-in reference."""
    s = copy.deepcopy(small)
    s["plant"] = {
        "type": "reduced",
        "params": {
            "Lbar_0": 0.0,
            "Lbar_a": 0.74,
            "M_alpha": 0.1,
            "M_q": -0.02,
            "M_delta": 1.36,
            "VT": 1e9,
            "g": 9.8,
        },
    }
    s["reference"] = {"amplitude": 0.05, "omega": 1.0, "ramp_tau": 0.3}
    s["trials"] = trials
    return baseline(s, kind, **keys)


@pytest.mark.parametrize("kind", BASELINES)
def test_check_controller_passes_for_every_baseline(small, kind):
    s = parse_scenario(baseline(small, kind))
    ctl = controller_class(kind).build(s.controller, s.dt, Assumption3(), "<test>")
    assert ctl.kind == kind
    check_controller(ctl, s.dt)


@pytest.mark.parametrize(
    "kind, key, value, expect",
    [
        ("pd_ilc", "learning_gain_p", "big", "controller.learning_gain_p: must be a number"),
        ("pd_ilc", "lead", -1, "controller.lead: must be >= 0"),
        ("pd_ilc", "q_cutoff", 0.0, "controller.q_cutoff: must be > 0"),
        ("pd_ilc", "learning_gain_i", 1.0, "controller.learning_gain_i: unknown key"),
        ("lqr", "weights", {"gamma": -1.0}, "controller.weights.gamma: must be > 0"),
        ("lqr", "weights", {"integral": 0}, "controller.weights.integral: must be > 0"),
        ("lqr", "feedforward", "yes", "controller.feedforward: must be one of model, none"),
        ("lqr", "model", {"Lbar_a": 0.7}, "controller.model.M_alpha: is required"),
    ],
)
def test_bad_controller_keys_give_the_one_line_error(small, chdir_tmp, capsys, kind, key, value, expect):
    data = baseline(small, kind, **{key: value})
    with pytest.raises(ScenarioError, match=expect.replace(".", r"\.")):
        parse_scenario(data, "x.yaml")
    f = write_yaml(chdir_tmp / "x.yaml", data)
    assert main(["run", str(f), "--out", "r", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expect in err and not (chdir_tmp / "r").exists()


def test_pd_ilc_q_cutoff_beyond_nyquist_is_refused_at_build(small):
    s = parse_scenario(baseline(small, "pd_ilc", q_cutoff=600.0), "x.yaml")
    with pytest.raises(ScenarioError, match=r"x\.yaml: controller\.q_cutoff: must be below the Nyquist"):
        controller_class("pd_ilc").build(s.controller, s.dt, Assumption3(), "x.yaml")


def test_no_learning_trials_are_identical(small):
    s = parse_scenario({**baseline(small, "ailc_no_learning"), "trials": 3, "traces": {"keep": [2]}})
    r = run_campaign(s)
    assert r.success and r.trials_run == 3
    first = {k: v for k, v in r.rows[0].items() if k != "trial"}
    for row in r.rows[1:]:
        assert {k: v for k, v in row.items() if k != "trial"} == first
    for k in (2, 3):
        np.testing.assert_array_equal(r.traces[k].data, r.traces[1].data)
    # ... and the AILC itself does learn from the same start: its trial 2 differs
    ailc = run_campaign(parse_scenario({**small, "trials": 2}))
    assert ailc.rows[0]["max_abs_z1"] == r.rows[0]["max_abs_z1"]
    assert ailc.rows[1]["max_abs_z1"] < r.rows[1]["max_abs_z1"]


def test_lqr_gains_are_scipys_and_the_closed_loop_is_stable(small):
    s = parse_scenario(
        baseline(small, "lqr", weights={"gamma": 1e4, "alpha": 1.0, "q": 0.5, "integral": 1e3, "u": 2.0})
    )
    ctl = controller_class("lqr").build(s.controller, s.dt, Assumption3())
    m, dt = ModelParams(**small["plant"]["params"]), s.dt
    A = np.array([[0, m.Lbar_a, 0], [0, -m.Lbar_a, 1], [0, m.M_alpha, m.M_q]])
    B = np.array([[0], [0], [m.M_delta]])
    np.testing.assert_array_equal(state_space(m)[0], A)
    Ad, Bd, *_ = scipy.signal.cont2discrete((A, B, np.eye(3), np.zeros((3, 1))), dt)
    np.testing.assert_array_equal(ctl.design.Ad, Ad)  # linear_design.zoh: scipy's operations exactly
    np.testing.assert_array_equal(ctl.design.Bd, Bd)
    Aa = np.vstack([np.hstack([Ad, np.zeros((3, 1))]), [[dt, 0, 0, 1]]])
    Ba = np.vstack([Bd, [[0]]])
    Q, R = np.diag([1e4, 1.0, 0.5, 1e3]), np.array([[2.0]])
    X = scipy.linalg.solve_discrete_are(Aa, Ba, Q, R)
    K = np.linalg.inv(R + Ba.T @ X @ Ba) @ Ba.T @ X @ Aa
    np.testing.assert_allclose(ctl.design.K, K, rtol=1e-9)
    np.testing.assert_allclose(ctl.gains[:4], K[0], rtol=1e-9)
    assert np.max(np.abs(np.linalg.eigvals(Aa - Ba @ K))) < 1 and ctl.design.stable
    # the open loop is unstable (M_alpha > 0): the feedback is what stabilises it
    assert np.max(np.abs(np.linalg.eigvals(Aa))) > 1


def test_lqr_tracks_and_every_trial_is_the_same(small):
    r = run_campaign(parse_scenario({**baseline(small, "lqr"), "trials": 2}))
    assert r.success
    assert r.rows[0]["max_abs_z1"] == r.rows[1]["max_abs_z1"] < 0.05


def test_pd_ilc_converges_monotonically_when_the_condition_holds(small):
    s = parse_scenario(linear(small, "pd_ilc", 8))
    ctl = controller_class("pd_ilc").build(s.controller, s.dt, Assumption3())
    assert ctl.ilc.holds and ctl.ilc.rho <= 0.9 and ctl.ilc.lead > 0
    r = run_campaign(s)
    rms, mx = r.column("rms_z1"), r.column("max_abs_z1")
    assert r.success and np.all(r.column("ilc_rho") < 1)
    assert np.all(np.diff(rms) < 0), rms
    assert rms[-1] < 0.2 * rms[0]
    assert np.all(np.diff(r.column("uff_change")[1:]) < 0)  # the updates shrink: a contraction
    assert mx[-1] < mx[0]


def test_pd_ilc_does_not_converge_when_the_condition_is_violated(small):
    """L_p = 2.5 / P(1): |1 - L P| = 1.5 at DC, where Q = 1, so rho > 1: the error grows (it
    settles, measured, at 6.5 times trial 1's rms: the learning makes it worse)."""
    probe = parse_scenario(linear(small, "pd_ilc", 1))
    dc = controller_class("pd_ilc").build(probe.controller, probe.dt, Assumption3()).ilc.dc_gain
    s = parse_scenario(linear(small, "pd_ilc", 8, learning_gain_p=2.5 / dc))
    ctl = controller_class("pd_ilc").build(s.controller, s.dt, Assumption3())
    assert not ctl.ilc.holds and ctl.ilc.rho >= 1.4
    r = run_campaign(s)
    rms = r.column("rms_z1")
    assert r.column("ilc_rho")[0] >= 1.4
    assert not np.all(np.diff(rms) < 0)
    assert rms[-1] > 2 * rms[0] or not r.success


@pytest.mark.parametrize("kind", BASELINES)
def test_same_scenario_twice_is_bit_identical(small, chdir_tmp, kind):
    f = write_yaml(chdir_tmp / "s.yaml", {**baseline(small, kind), "trials": 3})
    assert main(["run", str(f), "--out", "a", "--quiet"]) == 0
    assert main(["run", str(f), "--out", "b", "--quiet"]) == 0
    same_result_files(chdir_tmp / "a", chdir_tmp / "b")


@pytest.mark.parametrize("kind", BASELINES)
def test_resume_after_interrupt_is_identical(small, tmp_path, kind):
    s = parse_scenario({**baseline(small, kind), "trials": 4})
    ref = run_campaign(s, tmp_path / "ref")
    ref.save(tmp_path / "ref")

    def boom(k, K, row):
        if k == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_campaign(s, tmp_path / "cut", progress=boom)
    resumed = run_campaign(s, tmp_path / "cut", resume=True)
    resumed.save(tmp_path / "cut")
    same_result_files(tmp_path / "ref", tmp_path / "cut")
    np.testing.assert_array_equal(resumed.state, ref.state)


# --- the default designs from the plant's facts ------------------------------------------------

BASIS = {"gamma": 0.05, "time": 3.0, "alpha": 0.02, "q": 0.03, "u_ask": 0.01, "u_range": [-0.35, 0.25]}


def test_bryson_weights_come_from_the_basis_by_the_stated_rule():
    b = Basis.from_mapping(BASIS)
    w, rules = design_weights({}, b, integral=True)
    tol = GAMMA_TOLERANCE * 0.05
    assert w.gamma == pytest.approx(1 / tol**2) and w.integral == pytest.approx(1 / (tol * 3.0) ** 2)
    assert w.alpha == pytest.approx(1 / 0.02**2) and w.q == pytest.approx(1 / 0.03**2)
    assert w.u == pytest.approx(1 / 0.25**2)  # the shorter side of the travel
    assert "shorter side" in rules["u"] and "peak deviation" in rules["gamma"]
    # a weight given replaces its rule; no travel: U_ASK_FACTOR x the u the reference asks
    w2, rules2 = design_weights({"q": 7.0}, Basis.from_mapping({**BASIS, "u_range": None}), integral=False)
    assert w2.q == 7.0 and rules2["q"] == "given" and "integral" not in rules2
    assert w2.u == pytest.approx(1 / (U_ASK_FACTOR * 0.01) ** 2)
    # without a basis: the old fixed rule (1 mrad, 1 rad)
    assert design_weights({}, None, True)[0] == Weights()


def test_design_basis_of_a_sine_is_the_references_own_scales(small):
    """A pure sine A sin(w t) on a model without gravity: peak deviation A, time scale 1/w,
    alpha_r = A w cos(w t)/Lbar_a, q_r = y_r_dot + alpha_r_dot (half-spans A w/Lbar_a and
    A w sqrt(1 + (w/Lbar_a)^2)); the plant's u range is the travel (none on the reduced model)."""
    A, w = 0.05, 0.5
    s = copy.deepcopy(small)
    s["plant"]["params"].update(VT=1e9, Lbar_0=0.0)
    s["reference"] = {"amplitude": A, "omega": w}
    s["time"] = {"T": 4 * np.pi / w, "dt": 0.001}
    scen = parse_scenario(s)
    facts = plant_facts(scen)
    b = design_basis(scen, facts)
    la = facts.model.Lbar_a
    assert b.gamma == pytest.approx(A, rel=1e-6) and b.time == pytest.approx(1 / w, rel=1e-6)
    assert b.alpha == pytest.approx(A * w / la, rel=1e-5)
    assert b.q == pytest.approx(A * w * np.hypot(1, w / la), rel=1e-3)
    assert b.u_range is None and b.u_ask > 0
    section = baseline_section(scen, "lqr", facts)
    assert section["basis"] == b.as_dict() and section["model"] == facts.model.as_dict()
    assert (
        controller_class("lqr")
        .build(parse_scenario({**s, "controller": section}).controller, 0.001, Assumption3())
        .design.stable
    )


# --- pid: the classical autopilot ---------------------------------------------------------------

JET = ModelParams(Lbar_a=0.641, Lbar_0=0.0, M_alpha=-2.635, M_q=-1.03, M_delta=2.436, VT=1e9)


def _zeta(m: ModelParams, k: float) -> float:
    return ModelParams(**{**m.as_dict(), "M_q": m.M_q - m.M_delta * k}).short_period()[1]


@pytest.mark.parametrize(
    "model, case",
    [
        (JET, "brought to"),  # 737-like: zeta 0.46 -> 0.7
        (ModelParams(), "least damping"),  # the paper's unstable airframe
        (ModelParams(Lbar_a=1.0, M_alpha=-1.0, M_q=-3.0, M_delta=2.0), "without it"),  # damped enough
    ],
    ids=["jet", "paper", "damped"],
)
def test_pitch_damper_rule(model, case):
    k, why = damper_gain(model, DAMPING)
    assert case in why
    if case == "brought to":
        assert _zeta(model, k) == pytest.approx(DAMPING, abs=1e-9) and _zeta(model, 0) < DAMPING
    elif case == "least damping":
        z = _zeta(model, k)
        assert z > DAMPING and z < _zeta(model, 0.9 * k) and z < _zeta(model, 1.1 * k)
    else:
        assert k == 0.0 and _zeta(model, 0) >= DAMPING


def test_pid_crossover_meets_its_phase_margin_and_the_margins_agree_with_the_closed_loop():
    """Rule 3: at the crossover |L| = 1 and the phase is -180 + 60 deg, evaluated directly on the
    sampled gamma loop (the damped airframe's frequency response, the PI with its forward-Euler
    integrator); the PI's zero 5 x below it; the loop broken at the elevator loses stability at
    its gain margin, as the closed loop's spectral radius with that gain says."""
    dt = 1 / 120
    d = design_pid(PIDConfig(model=JET), dt)
    A, B, C = state_space(JET)
    Ad, Bd, *_ = scipy.signal.cont2discrete((A, B, C, np.zeros((1, 1))), dt)
    Ad = Ad - Bd @ np.array([[0.0, 0.0, d.K_q]])
    z = np.exp(1j * d.crossover * dt)
    L = (d.K_p + d.K_i * dt / (z - 1)) * (C @ np.linalg.solve(z * np.eye(3) - Ad, Bd))[0, 0]
    assert abs(L) == pytest.approx(1.0, abs=1e-9)
    assert np.degrees(np.angle(L)) == pytest.approx(-180 + PHASE_MARGIN, abs=1e-6)
    assert d.phase_margin == pytest.approx(PHASE_MARGIN, abs=1e-6)
    assert d.K_i == pytest.approx(d.K_p * d.crossover / ZERO_RATIO)
    assert d.damped_zeta == pytest.approx(DAMPING, abs=1e-9)
    fb = LinearFeedback(np.array([d.K_p, 0.0, d.K_q, d.K_i]), True)
    gm = d.gain_margin_up
    assert linear_radius(JET, fb, dt, 0, 1.0) < 1 and d.gain_margin_down is None
    assert linear_radius(JET, fb, dt, 0, 0.999 * gm) < 1 < linear_radius(JET, fb, dt, 0, 1.001 * gm)
    # a given crossover: |L| = 1 there, its phase margin what it is
    d2 = design_pid(PIDConfig(model=JET, crossover=1.0), dt)
    assert d2.crossover == 1.0 and d2.phase_margin < PHASE_MARGIN
    with pytest.raises(ScenarioError, match="crossover: must be below the Nyquist"):
        design_pid(PIDConfig(model=JET, crossover=400.0), dt)


def test_pid_law_sample_by_sample_and_its_anti_windup(small):
    """u_lin = u_ff - (K_p z1 + K_i xi + K_q (q - q_r)) at every sample, u = u_lin clipped to the
    travel, and xi integrates z1 except while u_lin is beyond the travel and z1 pushes it further."""
    s = copy.deepcopy(small)
    s["controller"] = {
        "type": "pid",
        "model": dict(s["plant"]["params"]),
        "basis": {**BASIS, "u_range": [-2.0, 1.5]},
    }
    s["trials"] = 1
    r = run_campaign(parse_scenario(s))
    tr = r.traces[1]
    col = {c: tr.data[:, i] for i, c in enumerate(tr.labels)}
    ctl = controller_class("pid").build(parse_scenario(s).controller, 0.001, Assumption3())
    d = ctl.design
    want = col["u_ff"] - (d.K_p * col["z1"] + d.K_i * col["xi"] + d.K_q * (col["x3"] - col["q_r"]))
    np.testing.assert_allclose(col["u_lin"], want, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(col["u"], np.clip(col["u_lin"], -2.0, 1.5))
    sat = (col["u_lin"] > 1.5) | (col["u_lin"] < -2.0)
    assert sat.sum() > 10 and not sat.all()  # the travel is reached, and left again
    push = -d.K_i * col["z1"]
    held = ((col["u_lin"] > 1.5) & (push > 0)) | ((col["u_lin"] < -2.0) & (push < 0))
    step = np.diff(col["xi"])
    np.testing.assert_array_equal(step[held[:-1]], 0.0)
    np.testing.assert_allclose(step[~held[:-1]], 0.001 * col["z1"][:-1][~held[:-1]], rtol=1e-9, atol=1e-15)
