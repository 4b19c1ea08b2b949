"""The paper's control and adaptive laws, one plain function per equation.

Notation (EQUATIONS.md): z1 = x1 - yr, z2 = x2 - alpha1, z3 = x3 - alpha2; ``inv_delta`` is
1/Delta_k. Each function is numba-compiled and callable from Python, so tests check them
against hand-computed values and the controller's kernel (:mod:`ailc.kernels.ailc`) calls the very same
code in its per-sample kernel. Imported when a trial flies (numba), not when a controller is built.
"""

from __future__ import annotations

import numba as nb

from ailc.kernels import jit
from ailc.kernels.ailc_layout import (  # p_rate's two signs (plain constants)
    P_SIGN_AS_PRINTED,
    P_SIGN_LYAPUNOV,
)

__all__ = [
    "delta_k",
    "virtual_law_21",
    "virtual_law_22",
    "control_law_23",
    "weight_rate",
    "s_rate",
    "p_rate",
    "P_SIGN_AS_PRINTED",
    "P_SIGN_LYAPUNOV",
]


@nb.njit(cache=True, inline="always")
def delta_k(k, a, l, floor):
    """Eq. 4: Delta_k = a / k^l (k = 1, 2, ...), optionally held at or above ``floor`` (>= 0)."""
    return max(a / float(k) ** l, floor)


@nb.njit(cache=True, inline="always")
def virtual_law_21(wxi1, z1, S1, inv_delta, c1, P1, yr_dot):
    """Eq. 21: alpha1 = -w1' xi1 - (1/Delta_k) z1 S1 - c1 z1 + P1 yr_dot (rad); wxi1 = w1_hat' xi1."""
    return -wxi1 - inv_delta * z1 * S1 - c1 * z1 + P1 * yr_dot


@nb.njit(cache=True, inline="always")
def virtual_law_22(wxi2, z1, z2, S2, inv_delta, c2, alpha1_dot):
    """Eq. 22: alpha2 = -w2' xi2 - (1/Delta_k) z2 S2 - c2 z2 + alpha1_dot - z1 (rad/s); wxi2 = w2_hat' xi2."""
    return -wxi2 - inv_delta * z2 * S2 - c2 * z2 + alpha1_dot - z1


@nb.njit(cache=True, inline="always")
def control_law_23(wxi3, z2, z3, S3, inv_delta, c3, P2, alpha2_dot):
    """Eq. 23: u = -w3' xi3 - (1/Delta_k) z3 S3 - c3 z3 + P2 alpha2_dot - z2 (rad); wxi3 = w3_hat' xi3."""
    return -wxi3 - inv_delta * z3 * S3 - c3 * z3 + P2 * alpha2_dot - z2


@nb.njit(cache=True, inline="always")
def weight_rate(gain, xi, z):
    """Weight laws of eq. 24-26, one component: w_hat_ij_dot = Gamma_jj xi_j z_i (Gamma diagonal)."""
    return gain * xi * z


@nb.njit(cache=True, inline="always")
def s_rate(gain, z, inv_delta):
    """S laws of eq. 24-26: S_hat_i_dot = G z_i^2 / Delta_k (never negative)."""
    return gain * z * z * inv_delta


@nb.njit(cache=True, inline="always")
def p_rate(gain, signal, z, sign):
    """P laws of eq. 24 and 26: P_hat_dot = sign * G * signal * z.

    eq. 24: P1_hat_dot = sign G3 yr_dot z1; eq. 26: P2_hat_dot = sign G8 alpha2_dot z3.
    ``sign`` is +1 as printed (P_SIGN_AS_PRINTED) or -1 (P_SIGN_LYAPUNOV).
    """
    return sign * gain * signal * z


jit.guard(delta_k, virtual_law_21, virtual_law_22, control_law_23, weight_rate, s_rate, p_rate)
