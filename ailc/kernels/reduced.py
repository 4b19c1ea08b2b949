"""The reduced model's compiled functions (the model is described in :mod:`ailc.plants.reduced`):
eq. 2 with f_i of eq. 39 (:func:`derivatives`), the Delta_i(t) (:func:`uncertainty`), RK4 over a
held sample (:func:`rk4_sample`) and the plant's kernel step. Imported when a trial flies
(numba), not when the plant is built.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ailc.kernels import jit

__all__ = ["derivatives", "uncertainty", "uncertainty_samples", "rk4_sample", "reduced_step"]

# Index of each parameter in the packed parameter vector (ModelParams.packed, PARAM_NAMES order).
LA, L0, MALPHA, MQ, MDELTA, M0, VT, G = range(8)


@nb.njit(cache=True, inline="always")
def _delta(table_i, t):
    """Delta_i(t) = sum amp * sin(ws t) * cos(wc t) (absent factors are 1)."""
    s = 0.0
    for j in range(table_i.shape[0]):
        term = table_i[j, 0]
        if not math.isnan(table_i[j, 1]):
            term *= math.sin(table_i[j, 1] * t)
        if not math.isnan(table_i[j, 2]):
            term *= math.cos(table_i[j, 2] * t)
        s += term
    return s


@nb.njit(cache=True, inline="always")
def uncertainty(unc, t):
    """(Delta1, Delta2, Delta3) at time t (s)."""
    return _delta(unc[0], t), _delta(unc[1], t), _delta(unc[2], t)


@nb.njit(cache=True, inline="always")
def derivatives(x1, x2, x3, u, p, d1, d2, d3):
    """Right-hand side of eq. 2 (f_i of eq. 39) given Delta_i = (d1, d2, d3). Returns x_dot."""
    return _rhs(x1, x2, x3, u, p[G] / p[VT], p[LA], p[L0], p[MALPHA], p[MQ], p[MDELTA], p[M0], d1, d2, d3)


@nb.njit(cache=True, inline="always")
def _rhs(x1, x2, x3, u, gv, la, l0, m_alpha, m_q, m_delta, m0, d1, d2, d3):
    """:func:`derivatives` on the parameters unpacked, gv = g/V_T (1/s)."""
    c = math.cos(x1)
    f1 = -gv * c + l0  # eq. 39, f1
    f2 = gv * c - l0 - la * x2  # eq. 39, f2
    f3 = m_alpha * x2 + m_q * x3 + m0  # eq. 39, f3 (M_q multiplies x3 = q)
    return (
        la * x2 + f1 + d1,  # eq. 2: a1 x2 + W1
        x3 + f2 + d2,  # eq. 2: x3 + W2
        m_delta * u + f3 + d3,
    )  # eq. 2: a3 u + W3


@nb.njit(cache=True)
def uncertainty_samples(unc: np.ndarray, dt: float, substeps: int, n_samples: int) -> np.ndarray:
    """Delta_i at every RK4 stage time of n_samples samples: (2*n_samples*substeps + 1, 3).

    Row r holds Delta at t = r * h / 2 with h = dt/substeps. The Delta_i depend on t only,
    and every trial samples the same times, so the table is computed once per plant.
    """
    table = np.empty((2 * n_samples * substeps + 1, 3))
    h = dt / substeps
    for r in range(table.shape[0]):
        table[r, 0], table[r, 1], table[r, 2] = uncertainty(unc, r * 0.5 * h)
    return table


@nb.njit(cache=True, inline="always")
def _stage_delta(dtab, unc, r, t):
    if r < dtab.shape[0]:
        return dtab[r, 0], dtab[r, 1], dtab[r, 2]
    return uncertainty(unc, t)


@nb.njit(cache=True, inline="always")
def rk4_sample(n, x, u, dt, substeps, p, unc, dtab, da):
    """Integrate eq. 2 over sample n, t in [n dt, (n+1) dt], with u held; classical RK4 on
    ``substeps`` sub-steps, in place on x. ``dtab`` (see :func:`uncertainty_samples`) holds
    precomputed Delta_i (it may be empty: then they are evaluated here). ``da`` (rad) is an
    angle-of-attack perturbation held over the sample (a vertical gust w_g/V_T): the forces
    and moments of eq. 2 see alpha + da wherever alpha enters them (0.0: none, exactly)."""
    h = dt / substeps
    x1, x2, x3 = x[0], x[1], x[2]
    # the parameters unpacked once (the same values: g/V_T divided once, as every stage divided it)
    gv, la, l0, ma, mq, md, m0 = p[G] / p[VT], p[LA], p[L0], p[MALPHA], p[MQ], p[MDELTA], p[M0]
    tabulated = 2 * (n + 1) * substeps < dtab.shape[0]  # every stage of the sample in the table
    for j in range(substeps):
        r = 2 * (n * substeps + j)
        t = r * 0.5 * h
        if tabulated:
            da1, da2, da3 = dtab[r, 0], dtab[r, 1], dtab[r, 2]
            db1, db2, db3 = dtab[r + 1, 0], dtab[r + 1, 1], dtab[r + 1, 2]
            dc1, dc2, dc3 = dtab[r + 2, 0], dtab[r + 2, 1], dtab[r + 2, 2]
        else:
            da1, da2, da3 = _stage_delta(dtab, unc, r, t)
            db1, db2, db3 = _stage_delta(dtab, unc, r + 1, t + 0.5 * h)
            dc1, dc2, dc3 = _stage_delta(dtab, unc, r + 2, t + h)
        # x2 enters eq. 2 only through the aerodynamic terms (Lbar_a, M_alpha): alpha + da there.
        k11, k12, k13 = _rhs(x1, x2 + da, x3, u, gv, la, l0, ma, mq, md, m0, da1, da2, da3)
        k21, k22, k23 = _rhs(
            x1 + 0.5 * h * k11,
            x2 + 0.5 * h * k12 + da,
            x3 + 0.5 * h * k13,
            u,
            gv,
            la,
            l0,
            ma,
            mq,
            md,
            m0,
            db1,
            db2,
            db3,
        )
        k31, k32, k33 = _rhs(
            x1 + 0.5 * h * k21,
            x2 + 0.5 * h * k22 + da,
            x3 + 0.5 * h * k23,
            u,
            gv,
            la,
            l0,
            ma,
            mq,
            md,
            m0,
            db1,
            db2,
            db3,
        )
        k41, k42, k43 = _rhs(
            x1 + h * k31, x2 + h * k32 + da, x3 + h * k33, u, gv, la, l0, ma, mq, md, m0, dc1, dc2, dc3
        )
        x1 += h / 6.0 * (k11 + 2.0 * k21 + 2.0 * k31 + k41)
        x2 += h / 6.0 * (k12 + 2.0 * k22 + 2.0 * k32 + k42)
        x3 += h / 6.0 * (k13 + 2.0 * k23 + 2.0 * k33 + k43)
    x[0], x[1], x[2] = x1, x2, x3


@nb.njit(cache=True)
def reduced_step(handle, params, u, n, x, telem):
    """Plant kernel (see ailc.plants.base): handle = state (3,), params a
    :class:`ailc.plants.reduced.ReducedParams`; its ``gust`` holds w_g/V_T (rad) per sample
    (empty: no gust)."""
    gust = params.gust
    rk4_sample(
        n,
        handle,
        u,
        params.dt,
        params.substeps,
        params.p,
        params.unc,
        params.dtab,
        gust[n] if n < gust.shape[0] else 0.0,
    )
    x[0], x[1], x[2] = handle[0], handle[1], handle[2]
    if not (math.isfinite(x[0]) and math.isfinite(x[1]) and math.isfinite(x[2])):
        return 1
    return 0


jit.guard(uncertainty_samples, reduced_step)
