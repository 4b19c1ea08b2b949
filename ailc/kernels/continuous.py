"""The compiled right-hand side of the continuous closed loop (:mod:`ailc.flying.continuous`, which
describes it): the reduced model, the laws and the adaptive laws as one ODE. Imported when a
continuous trial flies (numba), not when a scenario is read.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ailc.kernels import jit, laws
from ailc.kernels.ailc import network
from ailc.kernels.ailc_layout import (
    L_EST,
    L_GAIN,
    L_NEST,
    L_NODES,
    L_XI1,
    S_C1,
    S_C2,
    S_C3,
    S_INV_DELTA,
    S_P1_HI,
    S_P1_LO,
    S_P2_HI,
    S_P2_LO,
    S_P_SIGN,
    S_S1_HI,
    S_TAU,
    TRACE_LABELS,
)
from ailc.kernels.reduced import derivatives, uncertainty

__all__ = ["closed_loop", "N_SIG"]

#: columns of a trace row (the sampled AILC's, :data:`ailc.kernels.ailc_layout.TRACE_LABELS`)
N_SIG = len(TRACE_LABELS)


@nb.njit(cache=True, inline="always")
def _projected_rate(value, rate, lo, hi):
    """Continuous-time projection on [lo, hi]: no rate that would leave the box."""
    if (value >= hi and rate > 0.0) or (value <= lo and rate < 0.0):
        return 0.0
    return rate


@nb.njit(cache=True)
def closed_loop(t, y, yr, yr_dot, work, lay, p, unc, dy, sig):
    """The closed loop's right-hand side at time t (s) for each column of y (n_state, m).

    Writes dy (n_state, m) and, when sig has rows, sig[j] = the trace row (TRACE_LABELS) of
    column j. ``work`` is a copy of the controller's ``mem`` (scalars, gains, centres; its
    estimate slots are overwritten); ``p``, ``unc`` the reduced model's packed parameters and
    Delta table; yr, yr_dot (rad, rad/s) the reference at t.
    """
    nodes, e0, ne, g0 = lay[L_NODES], lay[L_EST], lay[L_NEST], lay[L_GAIN]
    iS, iP = e0 + 3 * nodes, e0 + 3 * nodes + 3
    inv_d, tau, sign = work[S_INV_DELTA], work[S_TAU], work[S_P_SIGN]
    d1, d2, d3 = uncertainty(unc, t)
    ia = 3 + ne  # the two filter states
    x = np.empty(3)
    for j in range(y.shape[1]):
        x[0], x[1], x[2] = y[0, j], y[1, j], y[2, j]
        for i in range(ne):
            work[e0 + i] = y[3 + i, j]
        for i in range(3):  # the laws see the projected estimates
            work[iS + i] = min(work[iS + i], work[S_S1_HI + i])
        work[iP] = min(max(work[iP], work[S_P1_LO]), work[S_P1_HI])
        work[iP + 1] = min(max(work[iP + 1], work[S_P2_LO]), work[S_P2_HI])

        z1 = x[0] - yr  # eq. 6
        alpha1 = laws.virtual_law_21(
            network(work, lay, 0, x, t), z1, work[iS], inv_d, work[S_C1], work[iP], yr_dot
        )
        alpha1_dot = (alpha1 - y[ia, j]) / tau  # command filter
        z2 = x[1] - alpha1  # eq. 7
        alpha2 = laws.virtual_law_22(
            network(work, lay, 1, x, t), z1, z2, work[iS + 1], inv_d, work[S_C2], alpha1_dot
        )
        alpha2_dot = (alpha2 - y[ia + 1, j]) / tau
        z3 = x[2] - alpha2  # eq. 8
        u = laws.control_law_23(
            network(work, lay, 2, x, t), z2, z3, work[iS + 2], inv_d, work[S_C3], work[iP + 1], alpha2_dot
        )

        dy[0, j], dy[1, j], dy[2, j] = derivatives(x[0], x[1], x[2], u, p, d1, d2, d3)  # eq. 2 / 39
        for net in range(3):  # eq. 24-26: w_i
            z = z1 if net == 0 else (z2 if net == 1 else z3)
            xi_off = lay[L_XI1 + net]
            for k in range(nodes):
                i = net * nodes + k
                dy[3 + i, j] = laws.weight_rate(work[g0 + i], work[xi_off + k], z)
        s_off = 3 * nodes
        for i, z in enumerate((z1, z2, z3)):  # eq. 24-26: S_i
            dy[3 + s_off + i, j] = laws.s_rate(work[g0 + s_off + i], z, inv_d)
        dy[3 + s_off + 3, j] = _projected_rate(
            y[3 + s_off + 3, j],  # eq. 24: P1
            laws.p_rate(work[g0 + s_off + 3], yr_dot, z1, sign),
            work[S_P1_LO],
            work[S_P1_HI],
        )
        dy[3 + s_off + 4, j] = _projected_rate(
            y[3 + s_off + 4, j],  # eq. 26: P2
            laws.p_rate(work[g0 + s_off + 4], alpha2_dot, z3, sign),
            work[S_P2_LO],
            work[S_P2_HI],
        )
        dy[ia, j], dy[ia + 1, j] = alpha1_dot, alpha2_dot  # tau a_f_dot
        if sig.shape[0] > 0:
            sig[j, 0], sig[j, 1], sig[j, 2], sig[j, 3], sig[j, 4] = t, x[0], x[1], x[2], yr
            sig[j, 5], sig[j, 6], sig[j, 7], sig[j, 8] = z1, z2, z3, u
            sig[j, 9], sig[j, 10], sig[j, 11], sig[j, 12] = alpha1, alpha2, alpha1_dot, alpha2_dot


@nb.njit(cache=True)
def _rows(ts, Y, yr, yr_dot, work, lay, p, unc, trace):
    """Trace rows 0..len(ts)-1 from the solution Y (n_state, len(ts)) at the grid times ts."""
    dy = np.empty((Y.shape[0], 1))
    sig = np.empty((1, N_SIG))
    for n in range(ts.shape[0]):
        closed_loop(ts[n], Y[:, n : n + 1], yr[n], yr_dot[n], work, lay, p, unc, dy, sig)
        trace[n, :] = sig[0, :]


jit.guard(_projected_rate, closed_loop, _rows)
