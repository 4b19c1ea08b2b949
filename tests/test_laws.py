"""Eq. 4 and 21-26 against hand-computed values, and the direction of every adaptive law."""

import pytest

from ailc import laws


@pytest.mark.parametrize("k,a,l,floor,expect", [
    (1, 1.0, 2, 0.0, 1.0), (3, 1.0, 2, 0.0, 1 / 9), (2, 5.0, 3, 0.0, 5 / 8), (10, 1.0, 2, 0.1, 0.1), (2, 1.0, 2, 0.1, 0.25),
], ids=["k1", "k3", "a5-l3", "floored", "above-floor"])
def test_delta_k_eq4(k, a, l, floor, expect):
    assert laws.delta_k(k, a, l, floor) == pytest.approx(expect, rel=1e-15)


def test_delta_k_is_a_convergent_series():
    assert sum(laws.delta_k(k, 1.0, 2, 0.0) for k in range(1, 20001)) < 1.6449341  # pi^2/6


def test_virtual_law_21():
    # alpha1 = -w1'xi1 - z1 S1 / Delta - c1 z1 + P1 yr_dot
    wxi, z1, S1, inv_d, c1, P1, yrd = 0.3, 0.02, 0.5, 4.0, 23.0, 1.2, 0.8
    assert laws.virtual_law_21(wxi, z1, S1, inv_d, c1, P1, yrd) == pytest.approx(-0.3 - 0.04 - 0.46 + 0.96, rel=1e-14)


def test_virtual_law_22():
    # alpha2 = -w2'xi2 - z2 S2 / Delta - c2 z2 + alpha1_dot - z1
    wxi, z1, z2, S2, inv_d, c2, a1d = -0.1, 0.02, -0.05, 0.4, 2.0, 3.0, 0.7
    assert laws.virtual_law_22(wxi, z1, z2, S2, inv_d, c2, a1d) == pytest.approx(0.1 + 0.04 + 0.15 + 0.7 - 0.02, rel=1e-14)


def test_control_law_23():
    # u = -w3'xi3 - z3 S3 / Delta - c3 z3 + P2 alpha2_dot - z2
    wxi, z2, z3, S3, inv_d, c3, P2, a2d = 0.2, -0.05, 0.01, 3.0, 10.0, 40.0, 0.5, -2.0
    assert laws.control_law_23(wxi, z2, z3, S3, inv_d, c3, P2, a2d) == pytest.approx(-0.2 - 0.3 - 0.4 - 1.0 + 0.05, rel=1e-14)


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


def test_lyapunov_sign_cancels_the_p_term():
    """The P1 part of V1_dot: a1 z1 yr_dot (P1_hat - P1) + a1 G3^-1 (P1_hat - P1) P1_hat_dot.

    With the Lyapunov sign the two cancel for any values; with the printed sign they add.
    """
    a1, G3 = 0.74, 0.1
    for z1, yrd, P1_hat in ((0.1, 0.8, 0.3), (-0.2, 1.0, 2.0), (0.05, -0.5, -1.0)):
        P1_err = P1_hat - 1 / a1
        for sign, cancels in ((laws.P_SIGN_LYAPUNOV, True), (laws.P_SIGN_AS_PRINTED, False)):
            term = a1 * z1 * yrd * P1_err + a1 / G3 * P1_err * laws.p_rate(G3, yrd, z1, sign)
            assert (abs(term) < 1e-12) == cancels
