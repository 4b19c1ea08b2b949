"""The AILC's per-sample kernel: laws (21)-(23), adaptive laws (24)-(26), compiled.

Everything the kernel needs sits in one float array ``mem`` plus an int array ``lay`` of
offsets (:mod:`ailc.controllers.ailc` builds both; their layout, the ``S_*`` slots and ``L_*``
entries, is :mod:`ailc.kernels.ailc_layout`). Imported when a trial flies
(numba), not when a controller is built.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ailc.kernels import jit, laws
from ailc.kernels.ailc_layout import (
    DERIV_FILTER,
    L_C1,
    L_D1,
    L_EST,
    L_EV1,
    L_GAIN,
    L_IW1,
    L_NODES,
    L_TIME,
    L_XI1,
    L_Z1,
    S_A1_PREV,
    S_A2_PREV,
    S_C1,
    S_C2,
    S_C3,
    S_DERIV,
    S_DT,
    S_FILTER_GAIN,
    S_FIRST,
    S_INV_DELTA,
    S_P1_HI,
    S_P1_LO,
    S_P2_HI,
    S_P2_LO,
    S_P_SIGN,
    S_S1_HI,
    S_TAU,
    S_X1_MAX,
    S_X2_MAX,
    S_X3_MAX,
    TRACE_LABELS,
)
from ailc.kernels.controller import sample_head
from ailc.kernels.rbf import rbf_layer

__all__ = ["controller_step", "TRACE_LABELS"]


@nb.njit(cache=True, inline="always")
def _derivative(mem, slot, alpha):
    """alpha_dot estimate (filter or backward difference); updates the estimator's state."""
    dt = mem[S_DT]
    if mem[S_FIRST] != 0.0:
        mem[slot] = alpha
        return 0.0
    if mem[S_DERIV] == DERIV_FILTER:
        tau = mem[S_TAU]
        rate = (alpha - mem[slot]) / tau
        mem[slot] += mem[S_FILTER_GAIN] * (alpha - mem[slot])
        return rate
    rate = (alpha - mem[slot]) / dt
    mem[slot] = alpha
    return rate


@nb.njit(cache=True, inline="always")
def _clip(v, lo, hi):
    """Clip v to [lo, hi]; a NaN stays NaN (so divergence is still seen)."""
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v


@nb.njit(cache=True, inline="always")
def network(mem, lay, net, x, t):
    """Fill network ``net``'s input and basis in mem; return its output w_hat' xi."""
    nodes = lay[L_NODES]
    d = lay[L_D1 + net]
    z_off, c_off, iw_off, xi_off = lay[L_Z1 + net], lay[L_C1 + net], lay[L_IW1 + net], lay[L_XI1 + net]
    # xi1(x1), xi2(x1, x2), xi3(x2, x3), each optionally with time appended.
    first = 0 if net < 2 else 1
    mem[z_off] = x[first]
    if net > 0:
        mem[z_off + 1] = x[first + 1]
    if lay[L_TIME] != 0:
        mem[z_off + d - 1] = t
    rbf_layer(mem, z_off, d, c_off, iw_off, xi_off, nodes, lay[L_EV1 + net])
    w_off = lay[L_EST] + net * nodes
    out = 0.0
    for j in range(nodes):
        out += mem[w_off + j] * mem[xi_off + j]
    return out


@nb.njit(cache=True)
def controller_step(mem, lay, x, t, yr, yr_dot, trace, n):
    """One controller sample. Returns u (rad); writes trace row n (TRACE_LABELS).

    A measured state beyond the bounds in S_X1_MAX..S_X3_MAX (or NaN) is not acted on
    (:func:`ailc.kernels.controller.sample_head`): u = NaN is returned, estimates untouched.
    """
    if not sample_head(trace, n, t, x, yr, mem[S_X1_MAX], mem[S_X2_MAX], mem[S_X3_MAX]):
        return np.nan
    nodes = lay[L_NODES]
    e0 = lay[L_EST]  # estimates: w1, w2, w3 (nodes each), S1, S2, S3, P1, P2
    g0 = lay[L_GAIN]  # gains, same layout: G1, G4, G6 diagonals, G2, G5, G7, G3, G8
    iS = e0 + 3 * nodes
    iP = iS + 3
    inv_d = mem[S_INV_DELTA]

    z1 = x[0] - yr  # eq. 6
    alpha1 = laws.virtual_law_21(network(mem, lay, 0, x, t), z1, mem[iS], inv_d, mem[S_C1], mem[iP], yr_dot)
    alpha1_dot = _derivative(mem, S_A1_PREV, alpha1)
    z2 = x[1] - alpha1  # eq. 7
    alpha2 = laws.virtual_law_22(
        network(mem, lay, 1, x, t), z1, z2, mem[iS + 1], inv_d, mem[S_C2], alpha1_dot
    )
    alpha2_dot = _derivative(mem, S_A2_PREV, alpha2)
    z3 = x[2] - alpha2  # eq. 8
    u = laws.control_law_23(
        network(mem, lay, 2, x, t), z2, z3, mem[iS + 2], inv_d, mem[S_C3], mem[iP + 1], alpha2_dot
    )
    mem[S_FIRST] = 0.0

    # Adaptive laws (24)-(26), one forward-Euler step over the sample. No rate depends on
    # the estimate it moves, so each estimate is advanced in place.
    dt = mem[S_DT]
    for net in range(3):  # eq. 24, 25, 26: w_i
        z = z1 if net == 0 else (z2 if net == 1 else z3)
        xi_off = lay[L_XI1 + net]
        for j in range(nodes):
            i = net * nodes + j
            mem[e0 + i] += dt * laws.weight_rate(mem[g0 + i], mem[xi_off + j], z)
    s_off = 3 * nodes
    mem[iS] += dt * laws.s_rate(mem[g0 + s_off], z1, inv_d)  # eq. 24, S1
    mem[iS + 1] += dt * laws.s_rate(mem[g0 + s_off + 1], z2, inv_d)  # eq. 25, S2
    mem[iS + 2] += dt * laws.s_rate(mem[g0 + s_off + 2], z3, inv_d)  # eq. 26, S3
    sign = mem[S_P_SIGN]
    mem[iP] += dt * laws.p_rate(mem[g0 + s_off + 3], yr_dot, z1, sign)  # eq. 24, P1
    mem[iP + 1] += dt * laws.p_rate(mem[g0 + s_off + 4], alpha2_dot, z3, sign)  # eq. 26, P2
    # optional box projection
    mem[iP] = _clip(mem[iP], mem[S_P1_LO], mem[S_P1_HI])
    mem[iP + 1] = _clip(mem[iP + 1], mem[S_P2_LO], mem[S_P2_HI])
    for i in range(3):
        mem[iS + i] = _clip(mem[iS + i], -np.inf, mem[S_S1_HI + i])

    trace[n, 5], trace[n, 6], trace[n, 7], trace[n, 8] = z1, z2, z3, u
    trace[n, 9], trace[n, 10], trace[n, 11], trace[n, 12] = alpha1, alpha2, alpha1_dot, alpha2_dot
    return u


jit.guard(_derivative, _clip, network, controller_step)
