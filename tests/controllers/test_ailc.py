"""The sampled controller: one sample by hand, Assumption 5, the derivative estimators, projection.

Consecutive samples within a trial, by hand, are in tests/kernels/test_laws_wiring.py."""

import math

import numpy as np
import pytest

from ailc.controllers.ailc import AILC, TRACE_LABELS, AILCConfig
from ailc.controllers.rbf import diagonal_centres, gaussian_basis
from ailc.flying.trial import SampledTrial
from ailc.plants.facts import ModelParams
from ailc.plants.reduced import ReducedPlant


def small_config(**kw):
    n = 3
    base = dict(
        c1=2.0,
        c2=3.0,
        c3=4.0,
        G1=np.array([1.0, 2.0, 3.0]),
        G2=5.0,
        G3=0.7,
        G4=np.array([0.5, 0.5, 0.5]),
        G5=6.0,
        G6=np.array([4.0, 1.0, 2.0]),
        G7=7.0,
        G8=0.9,
        nodes=n,
        ranges={"gamma": (-1, 1), "alpha": (-0.5, 0.5), "q": (-2, 2)},
        widths={"gamma": 0.8, "alpha": 0.4, "q": 1.5},
        w1_0=np.array([0.1, -0.2, 0.3]),
        w2_0=np.array([0.05, 0.0, -0.05]),
        w3_0=np.array([1.0, 0.5, -0.5]),
        S_0=(0.2, 0.3, 0.4),
        P_0=(0.6, 0.8),
        delta_a=2.0,
        delta_l=2,
        derivative="difference",
    )
    base.update(kw)
    return AILCConfig(**base)


def test_one_sample_by_hand():
    cfg = small_config()
    dt = 0.01
    ctl = AILC(cfg, dt)
    ctl.begin_trial(2)  # Delta_2 = 2 / 4 = 0.5
    inv_d = 2.0
    x, t, yr, yrd = np.array([0.1, 0.05, -0.3]), 0.0, 0.08, 0.9
    w1, w2, w3 = cfg.w1_0, cfg.w2_0, cfg.w3_0
    (S1, S2, S3), (P1, P2) = cfg.S_0, cfg.P_0
    xi1 = gaussian_basis([x[0]], diagonal_centres(3, [(-1, 1)]), [0.8])
    xi2 = gaussian_basis(x[:2], diagonal_centres(3, [(-1, 1), (-0.5, 0.5)]), [0.8, 0.4])
    xi3 = gaussian_basis(x[1:], diagonal_centres(3, [(-0.5, 0.5), (-2, 2)]), [0.4, 1.5])
    z1 = x[0] - yr
    a1 = -w1 @ xi1 - inv_d * z1 * S1 - 2.0 * z1 + P1 * yrd  # (21)
    z2 = x[1] - a1
    a1d = 0.0  # first sample of a trial
    a2 = -w2 @ xi2 - inv_d * z2 * S2 - 3.0 * z2 + a1d - z1  # (22)
    z3 = x[2] - a2
    a2d = 0.0
    u = -w3 @ xi3 - inv_d * z3 * S3 - 4.0 * z3 + P2 * a2d - z2  # (23)
    row = np.zeros(len(TRACE_LABELS))
    assert ctl.step(x, t, yr, yrd, row) == pytest.approx(u, rel=1e-13)
    assert row[TRACE_LABELS.index("alpha1")] == pytest.approx(a1, rel=1e-13)
    assert row[TRACE_LABELS.index("z3")] == pytest.approx(z3, rel=1e-13)
    # (24)-(26), forward Euler over dt, Lyapunov P sign (the default)
    e = ctl.split()
    np.testing.assert_allclose(e["w1"], w1 + dt * cfg.G1 * xi1 * z1, rtol=1e-13)
    np.testing.assert_allclose(e["w2"], w2 + dt * cfg.G4 * xi2 * z2, rtol=1e-13)
    np.testing.assert_allclose(e["w3"], w3 + dt * cfg.G6 * xi3 * z3, rtol=1e-13)
    S_expect = [S1 + dt * 5.0 * z1**2 * inv_d, S2 + dt * 6.0 * z2**2 * inv_d, S3 + dt * 7.0 * z3**2 * inv_d]
    np.testing.assert_allclose(e["S"], S_expect, rtol=1e-13)
    np.testing.assert_allclose(e["P"], [P1 - dt * 0.7 * yrd * z1, P2 - dt * 0.9 * a2d * z3], rtol=1e-13)


def test_difference_estimator_second_sample():
    ctl = AILC(small_config(), 0.01)
    ctl.begin_trial(1)
    rows = np.zeros((2, len(TRACE_LABELS)))
    ctl.step([0.1, 0.0, 0.0], 0.0, 0.0, 0.5, rows[0])
    ctl.step([0.12, 0.01, 0.1], 0.01, 0.005, 0.5, rows[1])
    i, j = TRACE_LABELS.index("alpha1"), TRACE_LABELS.index("alpha1_dot")
    assert rows[1, j] == pytest.approx((rows[1, i] - rows[0, i]) / 0.01, rel=1e-12)


def test_command_filter_tracks_a_ramp_derivative():
    """With alpha1 a ramp of slope s, the estimate settles at s (dt/tau) / (1 - exp(-dt/tau)).

    That is s (1 + dt/(2 tau) + ...): the sampled filter's known half-sample lag.
    """
    tau, dt = 0.02, 1e-3
    ctl = AILC(
        small_config(
            derivative="filter",
            tau=tau,
            G1=np.full(3, 1e-30),
            G2=1e-30,
            G3=1e-30,
            G4=np.full(3, 1e-30),
            G5=1e-30,
            G6=np.full(3, 1e-30),
            G7=1e-30,
            G8=1e-30,
            w1_0=np.zeros(3),
            S_0=(0.0, 0.0, 0.0),
            P_0=(0.0, 0.0),
        ),
        dt,
    )
    ctl.begin_trial(1)
    row = np.zeros(len(TRACE_LABELS))
    for n in range(400):  # alpha1 = -c1 z1 = -2 (0 - yr) = 2 yr, yr = 0.5 t: slope 1.0
        t = n * dt
        ctl.step([0.0, 0.0, 0.0], t, 0.5 * t, 0.0, row)
    r = dt / tau
    assert row[TRACE_LABELS.index("alpha1_dot")] == pytest.approx(r / -math.expm1(-r), rel=1e-6)


def test_p_sign_as_printed_flips_the_p_update():
    dt = 0.01
    rows = np.zeros(len(TRACE_LABELS))
    out = {}
    for sign in ("lyapunov", "as_printed"):
        ctl = AILC(small_config(p_sign=sign), dt)
        ctl.begin_trial(1)
        ctl.step([0.1, 0.0, 0.0], 0.0, 0.0, 1.0, rows)
        out[sign] = ctl.split()["P"][0] - 0.6
    assert out["lyapunov"] == pytest.approx(-out["as_printed"]) and out["lyapunov"] < 0  # z1 > 0, yr_dot > 0


def test_projection_holds_p_and_s_in_their_boxes():
    ctl = AILC(small_config(G3=1e6, G7=1e6, P1_bounds=(0.5, 0.61), S_max=(10.0, 10.0, 0.41)), 0.01)
    ctl.begin_trial(1)
    ctl.step([0.5, 0.3, 1.0], 0.0, 0.0, -1.0, np.zeros(len(TRACE_LABELS)))
    e = ctl.split()
    assert e["P"][0] == 0.61 and e["S"][2] == 0.41


def test_time_input_is_appended_to_every_networks_input():
    """rbf.time: xi1(x1, t), xi2(x1, x2, t), xi3(x2, x3, t), Gaussian in t with the time range's
    centres and width. First sample by hand at two times (rel 1e-13 on alpha1, alpha2, u: each
    network checked through the law it feeds); the two times give different values."""
    ranges = {"gamma": (-1, 1), "alpha": (-0.5, 0.5), "q": (-2, 2), "time": (0, 2)}
    widths = {"gamma": 0.8, "alpha": 0.4, "q": 1.5, "time": 0.5}
    cfg = small_config(time_input=True, ranges=ranges, widths=widths)
    x, yr, yrd, inv_d = np.array([0.1, 0.05, -0.3]), 0.08, 0.9, 0.5  # trial 1: Delta_1 = 2
    (S1, S2, S3), (P1, _) = cfg.S_0, cfg.P_0

    def xi(z, names):
        c = np.column_stack([np.linspace(*ranges[m], 3) for m in names])
        b = np.array([widths[m] for m in names])
        return np.exp(-0.5 * np.sum(((np.asarray(z) - c) / b) ** 2, axis=1))

    outs = []
    for t in (0.3, 1.1):
        z1 = x[0] - yr
        a1 = -cfg.w1_0 @ xi([x[0], t], ["gamma", "time"]) - inv_d * z1 * S1 - 2.0 * z1 + P1 * yrd
        z2 = x[1] - a1
        a2 = -cfg.w2_0 @ xi([x[0], x[1], t], ["gamma", "alpha", "time"]) - inv_d * z2 * S2 - 3.0 * z2 - z1
        z3 = x[2] - a2
        u = -cfg.w3_0 @ xi([x[1], x[2], t], ["alpha", "q", "time"]) - inv_d * z3 * S3 - 4.0 * z3 - z2
        ctl = AILC(cfg, 0.01)
        ctl.begin_trial(1)
        row = np.zeros(len(TRACE_LABELS))
        assert ctl.step(x, t, yr, yrd, row) == pytest.approx(u, rel=1e-13)
        assert row[TRACE_LABELS.index("alpha1")] == pytest.approx(a1, rel=1e-13)
        assert row[TRACE_LABELS.index("alpha2")] == pytest.approx(a2, rel=1e-13)
        outs.append((a1, a2, u))
    assert all(abs(p - q) > 1e-3 * abs(p) for p, q in zip(*outs))


def test_assumption_5_estimates_carry_over_and_plant_resets():
    """Trial k starts with the estimates trial k-1 ended with; the plant restarts at x0."""
    plant = ReducedPlant(ModelParams(), dt=1e-3, x0=(0.0, 0.0, 0.0), horizon=1.0)
    ctl = AILC(small_config(derivative="filter", tau=0.05, delta_floor=0.1), 1e-3)
    n = 1000
    t = np.arange(n) * 1e-3
    ref = np.column_stack([0.1 * np.sin(t), 0.1 * np.cos(t)])
    trace = np.zeros((n, len(TRACE_LABELS)))
    telem = np.zeros((n, 0))
    ends = []
    for k in (1, 2, 3):
        ctl.begin_trial(k)
        start = ctl.estimates()
        if ends:
            np.testing.assert_array_equal(start, ends[-1])
        done, code, x0, _ = SampledTrial()(plant, ctl, ref, 1e6, [10, 10, 100], trace, telem)
        assert code == 0 and done == n
        np.testing.assert_array_equal(x0, [0.0, 0.0, 0.0])
        np.testing.assert_array_equal(trace[0, 1:4], [0.0, 0.0, 0.0])
        ends.append(ctl.estimates())
        assert not np.array_equal(ends[-1], start)  # it learned something within the trial


def test_kernel_reads_and_writes_the_controllers_own_records():
    """One copy: the kernel's handle and params are the controller's records, the estimates the
    kernel advances are what estimates() reads, and each scalar gain sits in its named field."""
    cfg = small_config(S_max=(0.25, 0.35, 0.45), P1_bounds=(0.1, 0.9))
    ctl = AILC(cfg, 0.01)
    k = ctl.kernel()
    assert k.handle is ctl.records[0] and k.params is ctl.records[1]
    p = ctl.records[1].rec[0]
    named = {g: p[g] for g in ("G2", "G3", "G5", "G7", "G8")}
    assert named == {"G2": 5.0, "G3": 0.7, "G5": 6.0, "G7": 7.0, "G8": 0.9}
    assert (p["S1_hi"], p["S2_hi"], p["S3_hi"], p["P1_lo"], p["P1_hi"]) == (0.25, 0.35, 0.45, 0.1, 0.9)
    assert np.array_equal(ctl.records[1].gain, [cfg.G1, cfg.G4, cfg.G6])
    ctl.begin_trial(1)
    before = ctl.estimates()
    ctl.step(np.array([0.1, -0.05, 0.2]), 0.0, 0.0, 0.3)
    after = ctl.estimates()
    s = ctl.records[0].rec[0]
    assert np.array_equal(after[-5:], [s["S1"], s["S2"], s["S3"], s["P1"], s["P2"]])
    assert np.array_equal(after[:9], ctl.records[0].w.ravel())
    assert not np.array_equal(after, before) and s["first"] == 0
    ctl.set_estimates(before)
    assert np.array_equal(ctl.estimates(), before) and ctl.records[0].w[2, 0] == cfg.w3_0[0]
