"""The AILC's per-sample kernel: laws (21)-(23), adaptive laws (24)-(26), compiled.

The kernel takes two typed records (:mod:`ailc.kernels.ailc_layout`): the state it advances
(:class:`~ailc.kernels.ailc_layout.AILCState`: 1/Delta_k, the estimators, the estimates) and the
constants (:class:`~ailc.kernels.ailc_layout.AILCParams`); :mod:`ailc.controllers.ailc` builds
both and reads its estimates from them. Imported when a trial flies (numba), not when a
controller is built.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ailc.kernels import jit, laws
from ailc.kernels.ailc_layout import TRACE_LABELS
from ailc.kernels.controller import sample_head
from ailc.kernels.rbf import rbf_layer

__all__ = ["controller_step", "network", "TRACE_LABELS"]


@nb.njit(cache=True, inline="always")
def _derivative(first, difference, prev, alpha, tau, gain, dt):
    """alpha_dot estimate (filter or backward difference) and the estimator's next state."""
    if first:
        return 0.0, alpha
    if not difference:
        return (alpha - prev) / tau, prev + gain * (alpha - prev)
    return (alpha - prev) / dt, alpha


@nb.njit(cache=True, inline="always")
def _clip(v, lo, hi):
    """Clip v to [lo, hi]; a NaN stays NaN (so divergence is still seen)."""
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v


@nb.njit(cache=True, inline="always")
def network(st, pa, net, a, b, t):
    """Network ``net``'s output w_hat' xi on its input: (a) for net 0, (a, b) for the others, each
    with time t (s) appended when the networks take it (pa.net[net].dims says); its basis is
    left in st.xi[net]."""
    w, xi, nodes = st.w, st.xi, st.w.shape[1]
    if net == 0:
        rbf_layer(a, t, 0.0, pa.net[0], pa.centres, xi, 0, nodes)
    else:
        rbf_layer(a, b, t, pa.net[net], pa.centres, xi, net, nodes)
    out = 0.0
    for j in range(nodes):
        out += w[net, j] * xi[net, j]
    return out


@nb.njit(cache=True)
def controller_step(st, pa, x, t, yr, yr_dot, trace, n):
    """One controller sample on the records ``st`` (AILCState) and ``pa`` (AILCParams). Returns u
    (rad); writes trace row n (TRACE_LABELS).

    A measured state beyond the bounds pa.rec x1_max..x3_max (or NaN) is not acted on
    (:func:`ailc.kernels.controller.sample_head`): u = NaN is returned, estimates untouched.
    """
    p, s = pa.rec[0], st.rec[0]
    if not sample_head(trace, n, t, x, yr, p.x1_max, p.x2_max, p.x3_max):
        return np.nan
    x1, x2, x3 = x[0], x[1], x[2]
    inv_d, first, diff = s.inv_delta, s.first != 0, p.difference != 0
    tau, fgain, dt = p.tau, p.filter_gain, p.dt
    S1, S2, S3, P1, P2 = s.S1, s.S2, s.S3, s.P1, s.P2

    z1 = x1 - yr  # eq. 6
    alpha1 = laws.virtual_law_21(network(st, pa, 0, x1, 0.0, t), z1, S1, inv_d, p.c1, P1, yr_dot)
    alpha1_dot, s.a1_f = _derivative(first, diff, s.a1_f, alpha1, tau, fgain, dt)
    z2 = x2 - alpha1  # eq. 7
    alpha2 = laws.virtual_law_22(network(st, pa, 1, x1, x2, t), z1, z2, S2, inv_d, p.c2, alpha1_dot)
    alpha2_dot, s.a2_f = _derivative(first, diff, s.a2_f, alpha2, tau, fgain, dt)
    z3 = x3 - alpha2  # eq. 8
    u = laws.control_law_23(network(st, pa, 2, x2, x3, t), z2, z3, S3, inv_d, p.c3, P2, alpha2_dot)
    s.first = 0

    # Adaptive laws (24)-(26), one forward-Euler step over the sample. No rate depends on
    # the estimate it moves, so each estimate is advanced in place.
    w, xi, gain = st.w, st.xi, pa.gain
    for j in range(w.shape[1]):  # eq. 24: w_1
        w[0, j] += dt * laws.weight_rate(gain[0, j], xi[0, j], z1)
    for j in range(w.shape[1]):  # eq. 25: w_2
        w[1, j] += dt * laws.weight_rate(gain[1, j], xi[1, j], z2)
    for j in range(w.shape[1]):  # eq. 26: w_3
        w[2, j] += dt * laws.weight_rate(gain[2, j], xi[2, j], z3)
    # S (eq. 24-26) and P (eq. 24, 26), with the optional bound on S and box on P
    s.S1 = _clip(S1 + dt * laws.s_rate(p.G2, z1, inv_d), -np.inf, p.S1_hi)
    s.S2 = _clip(S2 + dt * laws.s_rate(p.G5, z2, inv_d), -np.inf, p.S2_hi)
    s.S3 = _clip(S3 + dt * laws.s_rate(p.G7, z3, inv_d), -np.inf, p.S3_hi)
    s.P1 = _clip(P1 + dt * laws.p_rate(p.G3, yr_dot, z1, p.p_sign), p.P1_lo, p.P1_hi)
    s.P2 = _clip(P2 + dt * laws.p_rate(p.G8, alpha2_dot, z3, p.p_sign), p.P2_lo, p.P2_hi)

    trace[n, 5], trace[n, 6], trace[n, 7], trace[n, 8] = z1, z2, z3, u
    trace[n, 9], trace[n, 10], trace[n, 11], trace[n, 12] = alpha1, alpha2, alpha1_dot, alpha2_dot
    return u


jit.guard(_derivative, _clip, network, controller_step)
