"""Laws (21)-(26) as the controller wires them, checked over consecutive samples inside trials.

Two independent checks of the wiring (issue 14):

* a hand implementation (tests/hand_ailc.py, plain numpy, nothing shared with ``ailc``) flown
  side by side with AILC over several samples of two trials, after the command filter has
  moved (alpha1_dot, alpha2_dot != 0), every gain at a distinct value;
* the Lyapunov derivative V_dot of eq. 18-20 evaluated on the controller's own u and estimate
  rates: on a plant that meets the paper's assumptions exactly it must equal
  -a3 (c1 z1^2 + c2 z2^2 + c3 z3^2), whatever the state and estimates. That is what the
  P-law sign is for, and any wrongly wired term leaves a residual.
"""

import numpy as np
import pytest
from hand_ailc import HandAILC

from ailc.controllers.ailc import AILC, TRACE_LABELS, AILCConfig
from ailc.kernels.reduced import derivatives
from ailc.plants.facts import ModelParams

COL = {name: i for i, name in enumerate(TRACE_LABELS)}
SIGNS = {"lyapunov": -1.0, "as_printed": 1.0}

# Every gain distinct (within and across Gamma_1..Gamma_8), so a swapped index changes the numbers.
SETTINGS = dict(
    c1=2.5,
    c2=3.5,
    c3=4.5,
    G1=[1.3, 2.9, 4.7],
    G2=5.5,
    G3=0.7,
    G4=[0.6, 1.9, 3.1],
    G5=6.5,
    G6=[5.3, 0.8, 2.4],
    G7=7.5,
    G8=0.9,
    nodes=3,
    ranges={"gamma": (-1.0, 1.0), "alpha": (-0.5, 0.5), "q": (-2.0, 2.0), "time": (0.0, 0.3)},
    widths={"gamma": 0.8, "alpha": 0.4, "q": 1.5, "time": 0.15},
    w1_0=[0.1, -0.2, 0.3],
    w2_0=[0.05, 0.15, -0.05],
    w3_0=[1.0, 0.5, -0.5],
    S_0=(0.2, 0.3, 0.4),
    P_0=(0.6, 0.8),
    delta_a=2.0,
    delta_l=2,
    delta_floor=0.0,
    tau=0.03,
)
DT = 0.01


def configs(derivative="filter", p_sign="lyapunov", time_input=False):
    """(AILCConfig, HandAILC) built from the same plain SETTINGS."""
    s = SETTINGS
    arrays = {k: np.array(v) for k, v in s.items() if isinstance(v, list)}
    cfg = AILCConfig(**{**s, **arrays}, p_sign=p_sign, derivative=derivative, time_input=time_input)
    gains = {k: s[k] for k in ("G1", "G2", "G3", "G4", "G5", "G6", "G7", "G8")}
    hand = HandAILC(
        c=(s["c1"], s["c2"], s["c3"]),
        **gains,
        nodes=s["nodes"],
        ranges=s["ranges"],
        widths=s["widths"],
        w0=(s["w1_0"], s["w2_0"], s["w3_0"]),
        S0=s["S_0"],
        P0=s["P_0"],
        delta_a=s["delta_a"],
        delta_l=s["delta_l"],
        delta_floor=s["delta_floor"],
        p_sign=SIGNS[p_sign],
        derivative=derivative,
        tau=s["tau"],
        dt=DT,
        time_input=time_input,
    )
    return cfg, hand


def measured(t):
    """A smooth state sequence (gamma, alpha, q) and reference (yr, yr_dot) fed to both controllers."""
    x = np.array([0.05 + 0.3 * np.sin(2.1 * t), -0.1 + 0.2 * np.cos(1.7 * t), 0.8 * np.sin(3.3 * t + 0.4)])
    return x, 0.25 * np.sin(1.3 * t), 0.325 * np.cos(1.3 * t)


@pytest.mark.parametrize(
    "derivative,p_sign,time_input",
    [
        ("filter", "lyapunov", False),
        ("filter", "as_printed", True),
        ("difference", "lyapunov", False),
    ],
    ids=["filter-lyapunov", "filter-time-input-as-printed", "difference-lyapunov"],
)
def test_consecutive_samples_match_the_hand_written_laws(derivative, p_sign, time_input):
    """6 samples of trial 1, then 25 of trial 3 (1/Delta_3 = 4.5): every output, every trace
    column and every estimate increment agree with tests/hand_ailc.py.

    Tolerances: rel 1e-11 on u, z_i, alpha_i, alpha_i_dot (the two implementations differ in
    rounding only); rel 1e-9 on the per-sample estimate increments dt * rate (a difference of
    two nearby numbers). The test also checks that it can see each term: from the second sample
    on, every term of (21), (22), (23) is at least 1e-5 of its law's largest term (so dropping
    one changes the law's value by more than 2e-6 relative, 1e5 times the tolerance), and
    every estimate moves at every sample.
    """
    cfg, hand = configs(derivative, p_sign, time_input)
    ctl = AILC(cfg, DT)
    row = np.zeros(len(TRACE_LABELS))
    names = ("z1", "z2", "z3", "alpha1", "alpha2", "alpha1_dot", "alpha2_dot", "u")
    smallest = {law: np.inf for law in ("terms21", "terms22", "terms23")}
    for k, samples in ((1, 6), (3, 25)):
        ctl.begin_trial(k)
        hand.begin_trial(k)
        for n in range(samples):
            t = n * DT
            x, yr, yrd = measured(t)
            before = ctl.estimates()
            np.testing.assert_allclose(before, hand.estimates(), rtol=1e-11, atol=1e-14)
            h_before = hand.estimates()
            u = ctl.step(x, t, yr, yrd, row)
            h = hand.step(x, t, yr, yrd)
            got = {name: row[COL[name]] for name in names}
            got["u"] = u
            for name in names:
                assert got[name] == pytest.approx(h[name], rel=1e-11, abs=1e-14), (k, n, name)
            np.testing.assert_allclose(
                ctl.estimates() - before,
                hand.estimates() - h_before,
                rtol=1e-9,
                atol=0,
                err_msg=f"estimate increments, trial {k}, sample {n}",
            )
            if n >= 1:
                assert h["alpha1_dot"] != 0.0 and h["alpha2_dot"] != 0.0
                for law in smallest:
                    terms = np.abs(h[law])
                    smallest[law] = min(smallest[law], terms.min() / terms.max())
                assert np.all(hand.estimates() != h_before)
    assert min(smallest.values()) > 1e-5, smallest


def test_each_trial_restarts_the_derivative_estimate_but_not_the_estimates():
    """Sample 0 of a trial: alpha_i_dot = 0 (filter restarted at alpha_f = alpha), while the
    estimates are the ones the previous trial ended with (Assumption 5)."""
    cfg, _ = configs("filter")
    ctl = AILC(cfg, DT)
    row = np.zeros(len(TRACE_LABELS))
    ctl.begin_trial(1)
    for n in range(5):
        x, yr, yrd = measured(n * DT)
        ctl.step(x, n * DT, yr, yrd, row)
    assert row[COL["alpha1_dot"]] != 0.0 and row[COL["alpha2_dot"]] != 0.0
    end = ctl.estimates()
    ctl.begin_trial(2)
    np.testing.assert_array_equal(ctl.estimates(), end)
    x, yr, yrd = measured(0.0)
    ctl.step(x, 0.0, yr, yrd, row)
    assert row[COL["alpha1_dot"]] == 0.0 and row[COL["alpha2_dot"]] == 0.0


# --- the Lyapunov derivative ---------------------------------------------------------------

A1, A3 = 0.74, 1.36  # a1 = Lbar_a, a3 = M_delta of section 4


def lyapunov_derivative(hand, x, yr, yrd, ctl_row, u, e_before, e_after, x_dot, w_star, dt):
    """V_dot of eq. 20 (V2, V1 of eq. 19, 18 inside) with S* = sigma_M^2 = 0, P1 = 1/a1, P2 = 1/a3.

    V = (a3/a1) z1^2/2 + a3 z2^2/2 + z3^2/2 + (a3/2) [sum_i w_i~' Gamma^-1 w_i~ + sum_i S_i~^2/G
        + P1~^2/G3 + P2~^2/G8]. z_i from the measured state and the controller's alpha_i;
    z2_dot = x2_dot - alpha1_dot, z3_dot = x3_dot - alpha2_dot with the alpha_i_dot the laws used;
    estimate rates = (after - before) / dt, the controller's own forward-Euler step.
    """
    n = len(w_star[0])
    z1, z2, z3 = x[0] - yr, x[1] - ctl_row[COL["alpha1"]], x[2] - ctl_row[COL["alpha2"]]
    rate = (e_after - e_before) / dt
    w_hat = [e_before[i * n : (i + 1) * n] for i in range(3)]
    w_rate = [rate[i * n : (i + 1) * n] for i in range(3)]
    S_hat, S_rate = e_before[3 * n : 3 * n + 3], rate[3 * n : 3 * n + 3]
    P_hat, P_rate = e_before[3 * n + 3 :], rate[3 * n + 3 :]
    errors = (
        A3 / A1 * z1 * (x_dot[0] - yrd)
        + A3 * z2 * (x_dot[1] - ctl_row[COL["alpha1_dot"]])
        + z3 * (x_dot[2] - ctl_row[COL["alpha2_dot"]])
    )
    weights = sum((w_hat[i] - w_star[i]) @ (w_rate[i] / hand.G_w[i]) for i in range(3))
    robust = sum(S_hat[i] * S_rate[i] / hand.G_S[i] for i in range(3))
    p_terms = (P_hat[0] - 1 / A1) * P_rate[0] / hand.G_P[0] + (P_hat[1] - 1 / A3) * P_rate[1] / hand.G_P[1]
    return errors + A3 * (weights + robust + p_terms), (z1, z2, z3)


def ideal_plant(hand, w_star):
    """x_dot of eq. 2 with W1 = a1 w1*' xi1, W2 = w2*' xi2, W3 = a3 w3*' xi3 exactly (sigma_i = 0)."""

    def x_dot(x, t, u):
        xi1, xi2, xi3 = hand.xi(x, t)
        return np.array(
            [A1 * x[1] + A1 * w_star[0] @ xi1, x[2] + w_star[1] @ xi2, A3 * u + A3 * w_star[2] @ xi3]
        )

    return x_dot


def reduced_plant_no_uncertainty():
    """x_dot of the shipped reduced model (eq. 2/39), section-4 parameters, Delta_i = 0."""
    p = ModelParams(Lbar_a=A1, Lbar_0=-0.1, M_alpha=0.1, M_q=-0.02, M_delta=A3, VT=200.0, g=9.8).packed()
    return lambda x, t, u: np.array(derivatives(x[0], x[1], x[2], u, p, 0.0, 0.0, 0.0))


def lyapunov_points(p_sign, plant, n_points=40, seed=7):
    """(V_dot, z, residual terms of the plant) at random mid-trial points: random state,
    reference and estimates (P_hat far from 1/a_i on both sides), the second sample of trial 2
    (so alpha1_dot, alpha2_dot are the filter's, not 0)."""
    rng = np.random.default_rng(seed)
    cfg, hand = configs("filter", p_sign)
    w_star = [rng.uniform(-0.5, 0.5, 3) for _ in range(3)]
    if plant != "ideal":
        w_star = [np.zeros(3)] * 3
    x_dot = ideal_plant(hand, w_star) if plant == "ideal" else reduced_plant_no_uncertainty()
    out = []
    for _ in range(n_points):
        ctl = AILC(cfg, DT)
        ctl.begin_trial(2)
        est = np.concatenate([rng.uniform(-1, 1, 9), rng.uniform(0, 1, 3), rng.uniform(-2, 3, 2)])
        ctl.set_estimates(est)
        row = np.zeros(len(TRACE_LABELS))
        x, t, (yr, yrd) = rng.uniform(-0.4, 0.4, 3), 0.1, rng.uniform(-0.3, 0.3, 2)
        x_prev = x - DT * rng.uniform(-2, 2, 3)
        ctl.step(x_prev, t - DT, yr - DT * yrd, yrd, row)  # primes the command filters
        before = ctl.estimates()
        u = ctl.step(x, t, yr, yrd, row)
        xd = x_dot(x, t, u)
        v_dot, z = lyapunov_derivative(hand, x, yr, yrd, row, u, before, ctl.estimates(), xd, w_star, DT)
        # The part of V_dot from W_i not of the networks' form (the reduced model, w* = 0): z_i W_i.
        residual = 0.0
        if plant != "ideal":
            W = (xd[0] - A1 * x[1], xd[1] - x[2], xd[2] - A3 * u)
            residual = A3 / A1 * z[0] * W[0] + A3 * z[1] * W[1] + z[2] * W[2]
        out.append((v_dot, np.array(z), residual, row[COL["alpha2_dot"]]))
    return out


@pytest.mark.parametrize("plant", ["ideal", "reduced-model"])
def test_lyapunov_sign_makes_v_dot_the_negative_definite_part_only(plant):
    """With the Lyapunov P sign, V_dot = -a3 (c1 z1^2 + c2 z2^2 + c3 z3^2) + R, where R is the
    plant's part the networks do not represent (R = 0 on the ideal plant, so V_dot <= 0 there).

    Every term of (21)-(26) and both P laws enter V_dot; the identity holds only if each one is
    wired as the paper's proof needs. Tolerance: 1e-9 of the largest of |V_dot| and the
    c-terms, at 40 random points.
    """
    c1, c2, c3 = SETTINGS["c1"], SETTINGS["c2"], SETTINGS["c3"]
    for v_dot, z, residual, a2d in lyapunov_points("lyapunov", plant):
        definite = -A3 * (c1 * z[0] ** 2 + c2 * z[1] ** 2 + c3 * z[2] ** 2)
        assert a2d != 0.0
        assert v_dot == pytest.approx(definite + residual, abs=1e-9 * max(abs(v_dot), abs(definite)))
        if plant == "ideal":
            assert v_dot < 0


def test_printed_p_sign_lets_v_grow_on_the_ideal_plant():
    """With the P laws as printed (+), V_dot is no longer negative definite: it has the terms
    2 a3 (P1~ z1 yr_dot + P2~ z3 alpha2_dot) of either sign, and V grows at some of the points
    (on the plant that meets every assumption of the proof)."""
    c1, c2, c3 = SETTINGS["c1"], SETTINGS["c2"], SETTINGS["c3"]
    points = lyapunov_points("as_printed", "ideal")
    excess = [v_dot + A3 * (c1 * z[0] ** 2 + c2 * z[1] ** 2 + c3 * z[2] ** 2) for v_dot, z, _, _ in points]
    assert max(excess) > 0.01 and min(excess) < -0.01  # the P~ terms take both signs
    assert any(v_dot > 0 for v_dot, *_ in points)
