"""Eq. 4 and 21-26 against hand-computed values, the direction of every adaptive law, and the
P-law sign judged by the Lyapunov derivative it is chosen for."""

import numpy as np
import pytest

from ailc.kernels import laws


@pytest.mark.parametrize(
    "k,a,l,floor,expect",
    [
        (1, 1.0, 2, 0.0, 1.0),
        (3, 1.0, 2, 0.0, 1 / 9),
        (2, 5.0, 3, 0.0, 5 / 8),
        (10, 1.0, 2, 0.1, 0.1),
        (2, 1.0, 2, 0.1, 0.25),
    ],
    ids=["k1", "k3", "a5-l3", "floored", "above-floor"],
)
def test_delta_k_eq4(k, a, l, floor, expect):
    assert laws.delta_k(k, a, l, floor) == pytest.approx(expect, rel=1e-15)


def test_delta_k_is_a_convergent_series():
    assert sum(laws.delta_k(k, 1.0, 2, 0.0) for k in range(1, 20001)) < 1.6449341  # pi^2/6


def test_virtual_law_21():
    # alpha1 = -w1'xi1 - z1 S1 / Delta - c1 z1 + P1 yr_dot
    wxi, z1, S1, inv_d, c1, P1, yrd = 0.3, 0.02, 0.5, 4.0, 23.0, 1.2, 0.8
    expect = -0.3 - 0.04 - 0.46 + 0.96
    assert laws.virtual_law_21(wxi, z1, S1, inv_d, c1, P1, yrd) == pytest.approx(expect, rel=1e-14)


def test_virtual_law_22():
    # alpha2 = -w2'xi2 - z2 S2 / Delta - c2 z2 + alpha1_dot - z1
    wxi, z1, z2, S2, inv_d, c2, a1d = -0.1, 0.02, -0.05, 0.4, 2.0, 3.0, 0.7
    expect = 0.1 + 0.04 + 0.15 + 0.7 - 0.02
    assert laws.virtual_law_22(wxi, z1, z2, S2, inv_d, c2, a1d) == pytest.approx(expect, rel=1e-14)


def test_control_law_23():
    # u = -w3'xi3 - z3 S3 / Delta - c3 z3 + P2 alpha2_dot - z2
    wxi, z2, z3, S3, inv_d, c3, P2, a2d = 0.2, -0.05, 0.01, 3.0, 10.0, 40.0, 0.5, -2.0
    expect = -0.2 - 0.3 - 0.4 - 1.0 + 0.05
    assert laws.control_law_23(wxi, z2, z3, S3, inv_d, c3, P2, a2d) == pytest.approx(expect, rel=1e-14)


def test_weight_law_direction():
    # w_hat_dot = Gamma xi z: grows with a positive error on an active node, shrinks with a negative one.
    assert laws.weight_rate(42.0, 0.5, 0.1) == pytest.approx(2.1)
    assert laws.weight_rate(42.0, 0.5, -0.1) == pytest.approx(-2.1)


def test_s_law_never_decreases():
    # S_hat_dot = G z^2 / Delta_k >= 0, and scales with 1/Delta_k.
    assert laws.s_rate(70.0, -0.1, 4.0) == pytest.approx(70 * 0.01 * 4)
    assert laws.s_rate(70.0, 0.1, 4.0) == laws.s_rate(70.0, -0.1, 4.0) > 0


def test_p_law_signs():
    # As printed: P1_hat_dot = +G3 yr_dot z1. Lyapunov: P1_hat_dot = -G3 yr_dot z1.
    assert laws.p_rate(0.1, 2.0, 0.5, laws.P_SIGN_AS_PRINTED) == pytest.approx(0.1)
    assert laws.p_rate(0.1, 2.0, 0.5, laws.P_SIGN_LYAPUNOV) == pytest.approx(-0.1)


# Section 4's a1 = Lbar_a, a3 = M_delta, and gains of the same size as the paper's.
A1, A3, C1, C3 = 0.74, 1.36, 23.0, 40.0
G1, G2, G3 = np.array([42.0, 0.1, 2.0]), 70.0, 0.1
G6, G7, G8 = np.array([40.0, 0.3, 0.1]), 1000.0, 0.2


def v1_dot(sign, z1, z2, yrd, xi1, w1_hat, w1_star, S1_hat, P1_hat, inv_d):
    """V1_dot of eq. 18 on the z1 subsystem of a plant that meets the assumptions exactly.

    z1_dot = a1 x2 + W1 - yr_dot with x2 = z2 + alpha1 (eq. 21), W1 = a1 w1*' xi1 (sigma1 = 0,
    so S1 = sigma_M^2 = 0); the estimates move by the laws of eq. 24 with P-law sign ``sign``.
    """
    alpha1 = laws.virtual_law_21(w1_hat @ xi1, z1, S1_hat, inv_d, C1, P1_hat, yrd)
    z1_dot = A1 * (z2 + alpha1) + A1 * w1_star @ xi1 - yrd
    w_rate = np.array([laws.weight_rate(g, x, z1) for g, x in zip(G1, xi1)])
    S_rate, P_rate = laws.s_rate(G2, z1, inv_d), laws.p_rate(G3, yrd, z1, sign)
    estimates = (w1_hat - w1_star) @ (w_rate / G1) + S1_hat * S_rate / G2 + (P1_hat - 1 / A1) * P_rate / G3
    return z1 * z1_dot + A1 * estimates


def v3_dot(sign, z2, z3, alpha2_dot, xi3, w3_hat, w3_star, S3_hat, P2_hat, inv_d):
    """The z3 part of V_dot (eq. 20): z3^2/2 + (a3/2) (w3~' G6^-1 w3~ + S3~^2/G7 + P2~^2/G8),
    along z3_dot = a3 u + W3 - alpha2_dot, u of eq. 23, W3 = a3 w3*' xi3, laws of eq. 26."""
    u = laws.control_law_23(w3_hat @ xi3, z2, z3, S3_hat, inv_d, C3, P2_hat, alpha2_dot)
    z3_dot = A3 * u + A3 * w3_star @ xi3 - alpha2_dot
    w_rate = np.array([laws.weight_rate(g, x, z3) for g, x in zip(G6, xi3)])
    S_rate, P_rate = laws.s_rate(G7, z3, inv_d), laws.p_rate(G8, alpha2_dot, z3, sign)
    estimates = (w3_hat - w3_star) @ (w_rate / G6) + S3_hat * S_rate / G7 + (P2_hat - 1 / A3) * P_rate / G8
    return z3 * z3_dot + A3 * estimates


def random_points(n=50, seed=3):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        z, ff = rng.uniform(-0.5, 0.5, 2), rng.uniform(-2, 2)  # errors; yr_dot or alpha2_dot
        yield (
            z,
            ff,
            rng.uniform(0, 1, 3),
            rng.uniform(-1, 1, 3),
            rng.uniform(-1, 1, 3),
            rng.uniform(0, 1),
            rng.uniform(-3, 3),
            rng.uniform(1, 10),
        )


def test_lyapunov_p_signs_leave_only_the_negative_definite_part_of_v_dot():
    """With P_hat_dot = -G (.) z (both P laws), V1_dot = -a1 c1 z1^2 + a1 z1 z2 and the z3 part
    of V_dot is -a3 c3 z3^2 - a3 z2 z3 for any estimates, whatever P_hat - P is: the cross terms
    a1 z1 z2 and -a3 z2 z3 are the ones eq. 22 and 23 cancel (-z1, -z2). Tolerance 1e-12
    relative to the c-term."""
    for (za, zb), ff, xi, w_hat, w_star, S_hat, P_hat, inv_d in random_points():
        expect1 = -A1 * C1 * za**2 + A1 * za * zb
        got1 = v1_dot(laws.P_SIGN_LYAPUNOV, za, zb, ff, xi, w_hat, w_star, S_hat, P_hat, inv_d)
        assert got1 == pytest.approx(expect1, abs=1e-12 * A1 * C1 * za**2)
        expect3 = -A3 * C3 * zb**2 - A3 * za * zb
        got3 = v3_dot(laws.P_SIGN_LYAPUNOV, za, zb, ff, xi, w_hat, w_star, S_hat, P_hat, inv_d)
        assert got3 == pytest.approx(expect3, abs=1e-12 * A3 * C3 * zb**2)


def test_printed_p_signs_let_v1_and_the_z3_part_of_v_grow_near_zero_error():
    """As printed (+), V1_dot (with z2 = 0) and the z3 part of V_dot (with z2 = 0) are positive at
    some points: near z = 0 the terms 2 a (P_hat - P) (.) z, linear in z, outweigh -a c z^2, so
    the proof's decrease fails, for P1 and for P2 separately (errors up to 0.01 rad here)."""
    up1 = up3 = 0
    for (za, _), ff, xi, w_hat, w_star, S_hat, P_hat, inv_d in random_points():
        za *= 0.02
        up1 += v1_dot(laws.P_SIGN_AS_PRINTED, za, 0.0, ff, xi, w_hat, w_star, S_hat, P_hat, inv_d) > 0
        up3 += v3_dot(laws.P_SIGN_AS_PRINTED, 0.0, za, ff, xi, w_hat, w_star, S_hat, P_hat, inv_d) > 0
    assert up1 >= 10 and up3 >= 10
