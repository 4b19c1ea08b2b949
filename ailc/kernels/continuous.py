"""The compiled right-hand side of the continuous closed loop (:mod:`ailc.flying.continuous`, which
describes it): the reduced model, the laws and the adaptive laws as one ODE. Imported when a
continuous trial flies (numba), not when a scenario is read.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ailc.kernels import jit, laws
from ailc.kernels.ailc import network
from ailc.kernels.ailc_layout import TRACE_LABELS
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
def closed_loop(t, y, yr, yr_dot, st, pa, p, unc, dy, sig):
    """The closed loop's right-hand side at time t (s) for each column of y (n_state, m).

    Writes dy (n_state, m) and, when sig has rows, sig[j] = the trace row (TRACE_LABELS) of
    column j. ``st``, ``pa`` are a copy of the controller's records (its estimates are
    overwritten from y); ``p``, ``unc`` the reduced model's packed parameters and Delta table;
    yr, yr_dot (rad, rad/s) the reference at t.
    """
    # Long: the right-hand side is one fused loop over the columns (a call per law costs ~20%)
    pr, sr = pa.rec[0], st.rec[0]
    nodes = st.w.shape[1]
    ne = 3 * nodes + 5
    inv_d, tau, sign = sr.inv_delta, pr.tau, pr.p_sign
    d1, d2, d3 = uncertainty(unc, t)
    ia = 3 + ne  # the two filter states
    s_off = 3 * nodes
    w, xi, gain = st.w, st.xi, pa.gain
    for j in range(y.shape[1]):
        x1, x2, x3 = y[0, j], y[1, j], y[2, j]
        for net in range(3):
            for k in range(nodes):
                w[net, k] = y[3 + net * nodes + k, j]
        # the laws see the projected estimates
        S1 = min(y[3 + s_off, j], pr.S1_hi)
        S2 = min(y[4 + s_off, j], pr.S2_hi)
        S3 = min(y[5 + s_off, j], pr.S3_hi)
        P1 = min(max(y[6 + s_off, j], pr.P1_lo), pr.P1_hi)
        P2 = min(max(y[7 + s_off, j], pr.P2_lo), pr.P2_hi)

        z1 = x1 - yr  # eq. 6
        alpha1 = laws.virtual_law_21(network(st, pa, 0, x1, 0.0, t), z1, S1, inv_d, pr.c1, P1, yr_dot)
        alpha1_dot = (alpha1 - y[ia, j]) / tau  # command filter
        z2 = x2 - alpha1  # eq. 7
        alpha2 = laws.virtual_law_22(network(st, pa, 1, x1, x2, t), z1, z2, S2, inv_d, pr.c2, alpha1_dot)
        alpha2_dot = (alpha2 - y[ia + 1, j]) / tau
        z3 = x3 - alpha2  # eq. 8
        u = laws.control_law_23(network(st, pa, 2, x2, x3, t), z2, z3, S3, inv_d, pr.c3, P2, alpha2_dot)

        dy[0, j], dy[1, j], dy[2, j] = derivatives(x1, x2, x3, u, p, d1, d2, d3)  # eq. 2 / 39
        for net in range(3):  # eq. 24-26: w_i
            z = z1 if net == 0 else (z2 if net == 1 else z3)
            for k in range(nodes):
                dy[3 + net * nodes + k, j] = laws.weight_rate(gain[net, k], xi[net, k], z)
        dy[3 + s_off, j] = laws.s_rate(pr.G2, z1, inv_d)  # eq. 24: S1
        dy[4 + s_off, j] = laws.s_rate(pr.G5, z2, inv_d)  # eq. 25: S2
        dy[5 + s_off, j] = laws.s_rate(pr.G7, z3, inv_d)  # eq. 26: S3
        dy[6 + s_off, j] = _projected_rate(
            y[6 + s_off, j], laws.p_rate(pr.G3, yr_dot, z1, sign), pr.P1_lo, pr.P1_hi
        )  # eq. 24: P1
        dy[7 + s_off, j] = _projected_rate(
            y[7 + s_off, j], laws.p_rate(pr.G8, alpha2_dot, z3, sign), pr.P2_lo, pr.P2_hi
        )  # eq. 26: P2
        dy[ia, j], dy[ia + 1, j] = alpha1_dot, alpha2_dot  # tau a_f_dot
        if sig.shape[0] > 0:
            sig[j, 0], sig[j, 1], sig[j, 2], sig[j, 3], sig[j, 4] = t, x1, x2, x3, yr
            sig[j, 5], sig[j, 6], sig[j, 7], sig[j, 8] = z1, z2, z3, u
            sig[j, 9], sig[j, 10], sig[j, 11], sig[j, 12] = alpha1, alpha2, alpha1_dot, alpha2_dot


@nb.njit(cache=True)
def _rows(ts, Y, yr, yr_dot, st, pa, p, unc, trace):
    """Trace rows 0..len(ts)-1 from the solution Y (n_state, len(ts)) at the grid times ts."""
    dy = np.empty((Y.shape[0], 1))
    sig = np.empty((1, N_SIG))
    for n in range(ts.shape[0]):
        closed_loop(ts[n], Y[:, n : n + 1], yr[n], yr_dot[n], st, pa, p, unc, dy, sig)
        trace[n, :] = sig[0, :]


jit.guard(_projected_rate, closed_loop, _rows)
