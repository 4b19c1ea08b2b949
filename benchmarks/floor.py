"""The floors the benchmarks measure the project against: the best hand-written code for the same
arithmetic, checked to give the same result bit for bit (benchmarks/bench.py, throughput.py).

:func:`reduced_floor` is the reduced model's closed loop (the AILC of a scenario with the state-only
networks, the command filter, no P box, evenly spaced centres; the reduced model by RK4 with
tabulated Delta_i, one sub-step, no gust) written as one numba function over local variables: the
scalars in registers across samples, the weights in three plain arrays, the Gaussians by the
recurrence written out per network, the RK4 written out, the same trace row written per sample. It
reads nothing of the project's kernels or layouts (only the controller's configuration, to build
its centres and gains), so that it stays a floor however the project's kernels are written; each
operation is in the project's order, so that it ends where the project does bit for bit (the
benchmarks check: trace, estimates, final state).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ailc.controllers.rbf import diagonal_centres, even_spacing

__all__ = ["FloorInputs", "reduced_floor", "fly_floor", "floor_trial"]


class FloorInputs:
    """What :func:`reduced_floor` needs, taken from a controller's configuration and a plant."""

    def __init__(self, ctl, plant, k: int):
        cfg = ctl.config
        if cfg.time_input or cfg.derivative != "filter" or cfg.P1_bounds is not None or cfg.P2_bounds:
            raise ValueError("the floor is written for state-only networks, the filter, no P box")
        pp = plant.kernel().params
        if pp.substeps != 1 or len(pp.gust) or pp.dtab is None:
            raise ValueError("the floor is written for one RK4 sub-step, tabulated Delta_i, no gust")
        n = cfg.nodes
        self.c = np.array(
            [
                cfg.c1,
                cfg.c2,
                cfg.c3,
                ctl.dt,
                cfg.tau,
                -np.expm1(-ctl.dt / cfg.tau),
                1.0 / ctl.delta(k),
                -1.0 if cfg.p_sign == "lyapunov" else 1.0,
                cfg.G2,
                cfg.G5,
                cfg.G7,
                cfg.G3,
                cfg.G8,
            ]
            + list(cfg.S_max if cfg.S_max is not None else (np.inf,) * 3)
        )
        self.gains = np.array([cfg.G1, cfg.G4, cfg.G6], dtype=float).reshape(3, n)
        geo = []  # per network: (c0 (2,), inv_w (2,), d (2,), q, D)
        for i in range(3):
            names = cfg.NETWORK_INPUTS[i]
            centres = diagonal_centres(n, [tuple(cfg.ranges[m]) for m in names])
            inv_w = [1.0 / cfg.widths[m] for m in names]
            ev = even_spacing(centres, inv_w)
            if ev is None:
                raise ValueError("the floor is written for evenly spaced centres")
            dims = len(names)
            row = np.zeros(2 * n + 6)
            row[0], row[1] = ev[0], ev[1]
            row[2 : 2 + dims] = ev[2:]
            row[4 : 4 + dims] = inv_w
            row[6 : 6 + n * dims] = centres.ravel()  # (n, dims) row-major
            geo.append(row)
        self.geo = np.array(geo)
        self.p, self.dtab = pp.p, pp.dtab


@nb.njit(cache=True, inline="always")
def _gauss(geo, net, nodes, dims, a, b, xi):
    """xi (nodes,) of network ``net`` at (a) or (a, b), by the recurrence, and w . xi outside."""
    q, big_d, d0, d1, iw0, iw1 = geo[net, 0], geo[net, 1], geo[net, 2], geo[net, 3], geo[net, 4], geo[net, 5]
    c00 = geo[net, 6]
    num = 0.0
    num += (a - c00) * iw0 * d0
    if dims == 2:
        num += (b - geo[net, 7]) * iw1 * d1
    jf = num / big_d
    if not jf > 0.5:
        top = 0
    elif jf >= nodes - 0.5:
        top = nodes - 1
    else:
        top = int(jf + 0.5)
    e = (a - geo[net, 6 + top * dims]) * iw0
    s = 0.0
    ed = 0.0
    s += e * e
    ed += e * d0
    if dims == 2:
        e = (b - geo[net, 7 + top * dims]) * iw1
        s += e * e
        ed += e * d1
    peak = math.exp(-0.5 * s)
    xi[top] = peak
    v, r = peak, math.exp(ed - 0.5 * big_d)
    for j in range(top + 1, nodes):
        v *= r
        xi[j] = v
        r *= q
    v, r = peak, math.exp(-ed - 0.5 * big_d)
    for j in range(top - 1, -1, -1):
        v *= r
        xi[j] = v
        r *= q


@nb.njit(cache=True, inline="always")
def _dot(w, xi, nodes):
    out = 0.0
    for j in range(nodes):
        out += w[j] * xi[j]
    return out


@nb.njit(cache=True, inline="always")
def _rk4(x1, x2, x3, u, r, h, gv, la, l0, ma, mq, md, m0, dtab):
    """eq. 2 by RK4 over the held sample from (x1, x2, x3), Delta_i from the table rows r, r+1, r+2."""
    k11 = la * x2 + (-gv * math.cos(x1) + l0) + dtab[r, 0]
    k12 = x3 + (gv * math.cos(x1) - l0 - la * x2) + dtab[r, 1]
    k13 = md * u + (ma * x2 + mq * x3 + m0) + dtab[r, 2]
    y1, y2, y3 = x1 + 0.5 * h * k11, x2 + 0.5 * h * k12, x3 + 0.5 * h * k13
    cy = math.cos(y1)
    k21 = la * y2 + (-gv * cy + l0) + dtab[r + 1, 0]
    k22 = y3 + (gv * cy - l0 - la * y2) + dtab[r + 1, 1]
    k23 = md * u + (ma * y2 + mq * y3 + m0) + dtab[r + 1, 2]
    y1, y2, y3 = x1 + 0.5 * h * k21, x2 + 0.5 * h * k22, x3 + 0.5 * h * k23
    cy = math.cos(y1)
    k31 = la * y2 + (-gv * cy + l0) + dtab[r + 1, 0]
    k32 = y3 + (gv * cy - l0 - la * y2) + dtab[r + 1, 1]
    k33 = md * u + (ma * y2 + mq * y3 + m0) + dtab[r + 1, 2]
    y1, y2, y3 = x1 + h * k31, x2 + h * k32, x3 + h * k33
    cy = math.cos(y1)
    k41 = la * y2 + (-gv * cy + l0) + dtab[r + 2, 0]
    k42 = y3 + (gv * cy - l0 - la * y2) + dtab[r + 2, 1]
    k43 = md * u + (ma * y2 + mq * y3 + m0) + dtab[r + 2, 2]
    x1 += h / 6.0 * (k11 + 2.0 * k21 + 2.0 * k31 + k41)
    x2 += h / 6.0 * (k12 + 2.0 * k22 + 2.0 * k32 + k42)
    x3 += h / 6.0 * (k13 + 2.0 * k23 + 2.0 * k33 + k43)
    return x1, x2, x3


@nb.njit(cache=True)
def reduced_floor(c, gains, geo, w, sp, p, dtab, x, yr, yr_dot, max_x, max_abs_u, trace):
    """The floor (module docstring). ``w`` (3, nodes) and ``sp`` (S1, S2, S3, P1, P2) are the
    estimates, advanced in place; ``x`` the state (3,), advanced in place. Returns the samples
    flown (a bound broken: the sample whose row shows it)."""
    # Long: one fused loop is the point of a floor
    nodes = w.shape[1]
    c1, c2, c3, dt, tau, fgain, inv_d, sign = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
    G2, G5, G7, G3, G8, s1_hi, s2_hi, s3_hi = c[8], c[9], c[10], c[11], c[12], c[13], c[14], c[15]
    S1, S2, S3, P1, P2 = sp[0], sp[1], sp[2], sp[3], sp[4]
    w1, w2, w3, g1, g4, g6 = w[0], w[1], w[2], gains[0], gains[1], gains[2]
    xi1, xi2, xi3 = np.empty(nodes), np.empty(nodes), np.empty(nodes)
    gv = p[7] / p[6]
    la, l0, ma, mq, md, m0 = p[0], p[1], p[2], p[3], p[4], p[5]
    a1f = a2f = 0.0
    x1, x2, x3 = x[0], x[1], x[2]
    mx1, mx2, mx3 = max_x[0], max_x[1], max_x[2]
    done = len(yr)
    for n in range(len(yr)):
        t = n * dt
        trace[n, 0], trace[n, 1], trace[n, 2], trace[n, 3], trace[n, 4] = t, x1, x2, x3, yr[n]
        if not (abs(x1) <= mx1 and abs(x2) <= mx2 and abs(x3) <= mx3):
            trace[n, 5:] = np.nan
            done = n + 1
            break
        yrn, yrdn = yr[n], yr_dot[n]
        z1 = x1 - yrn
        _gauss(geo, 0, nodes, 1, x1, 0.0, xi1)
        alpha1 = -_dot(w1, xi1, nodes) - inv_d * z1 * S1 - c1 * z1 + P1 * yrdn
        if n == 0:
            a1d, a1f = 0.0, alpha1
        else:
            a1d = (alpha1 - a1f) / tau
            a1f += fgain * (alpha1 - a1f)
        z2 = x2 - alpha1
        _gauss(geo, 1, nodes, 2, x1, x2, xi2)
        alpha2 = -_dot(w2, xi2, nodes) - inv_d * z2 * S2 - c2 * z2 + a1d - z1
        if n == 0:
            a2d, a2f = 0.0, alpha2
        else:
            a2d = (alpha2 - a2f) / tau
            a2f += fgain * (alpha2 - a2f)
        z3 = x3 - alpha2
        _gauss(geo, 2, nodes, 2, x2, x3, xi3)
        u = -_dot(w3, xi3, nodes) - inv_d * z3 * S3 - c3 * z3 + P2 * a2d - z2
        for j in range(nodes):
            w1[j] += dt * (g1[j] * xi1[j] * z1)
        for j in range(nodes):
            w2[j] += dt * (g4[j] * xi2[j] * z2)
        for j in range(nodes):
            w3[j] += dt * (g6[j] * xi3[j] * z3)
        S1 += dt * (G2 * z1 * z1 * inv_d)
        S2 += dt * (G5 * z2 * z2 * inv_d)
        S3 += dt * (G7 * z3 * z3 * inv_d)
        P1 += dt * (sign * G3 * yrdn * z1)
        P2 += dt * (sign * G8 * a2d * z3)
        S1 = s1_hi if S1 > s1_hi else S1
        S2 = s2_hi if S2 > s2_hi else S2
        S3 = s3_hi if S3 > s3_hi else S3
        trace[n, 5], trace[n, 6], trace[n, 7], trace[n, 8] = z1, z2, z3, u
        trace[n, 9], trace[n, 10], trace[n, 11], trace[n, 12] = alpha1, alpha2, a1d, a2d
        if not abs(u) <= max_abs_u:
            done = n + 1
            break
        x1, x2, x3 = _rk4(x1, x2, x3, u, 2 * n, dt, gv, la, l0, ma, mq, md, m0, dtab)
        if not (math.isfinite(x1) and math.isfinite(x2) and math.isfinite(x3)):
            done = n + 1
            break
    x[0], x[1], x[2] = x1, x2, x3
    sp[0], sp[1], sp[2], sp[3], sp[4] = S1, S2, S3, P1, P2
    return done


def fly_floor(inputs: FloorInputs, start_est: np.ndarray, x0, ref, max_x, max_abs_u, trace) -> tuple:
    """Fly the floor from the estimate vector ``start_est`` ([w1, w2, w3, S, P]) and state ``x0``;
    returns (samples, final x, final estimate vector)."""
    n = inputs.gains.shape[1]
    w = np.ascontiguousarray(start_est[: 3 * n].reshape(3, n)).copy()
    sp = np.ascontiguousarray(start_est[3 * n :]).copy()
    x = np.asarray(x0, dtype=float).copy()
    yr, yrd = np.ascontiguousarray(ref[:, 0]), np.ascontiguousarray(ref[:, 1])
    done = reduced_floor(
        inputs.c, inputs.gains, inputs.geo, w, sp, inputs.p, inputs.dtab, x, yr, yrd,
        np.asarray(max_x, dtype=float), float(max_abs_u), trace,
    )  # fmt: skip
    return done, x, np.concatenate([w.ravel(), sp])


def floor_trial(s, plant, ctl, ref):
    """A function flying :func:`reduced_floor` (the best hand-written loop of the same
    arithmetic) from the campaign's start as :func:`bench.reduced_trial` flies the project's trial;
    returns (final x, final estimates, trace)."""
    start, x0 = ctl.state(), np.asarray(plant.reset(), dtype=float).copy()
    inputs = FloorInputs(ctl, plant, 1)
    trace = np.zeros((len(ref), 13))

    def trial():
        done, x, est = fly_floor(inputs, start, x0, ref, s.max_abs_x, s.max_abs_u, trace)
        assert done == len(ref), done
        return x, est, trace

    return trial
