"""The Gaussian RBF network's compiled layer (the networks are described in :mod:`ailc.controllers.rbf`):
:func:`rbf_layer`, called by the controller's per-sample kernel and by
:func:`ailc.controllers.rbf.gaussian_basis`. Imported when a network is evaluated (numba), not when a
controller is built.
"""

from __future__ import annotations

import math

import numba as nb

from ailc.kernels import jit

__all__ = ["rbf_layer"]


@nb.njit(cache=True, inline="always")
def rbf_layer(mem, z_off, dims, c_off, iw_off, xi_off, nodes, ev_off):
    """Write xi(z) into mem[xi_off : xi_off+nodes].

    z = mem[z_off : z_off+dims]; centres C (nodes, dims) row-major at c_off; 1/b per
    dimension at iw_off. ``ev_off`` < 0: each node directly; else the offset of the block
    (q, D, d_0 .. d_{dims-1}) of :func:`ailc.controllers.rbf.even_spacing`: the recurrence of
    :mod:`ailc.controllers.rbf`.
    """
    if ev_off < 0:
        for j in range(nodes):
            s = 0.0
            for m in range(dims):
                e = (mem[z_off + m] - mem[c_off + j * dims + m]) * mem[iw_off + m]
                s += e * e
            mem[xi_off + j] = math.exp(-0.5 * s)
        return
    q, big_d = mem[ev_off], mem[ev_off + 1]
    num = 0.0  # (z - C[0]) . d / D: the nearest node, fractional
    for m in range(dims):
        num += (mem[z_off + m] - mem[c_off + m]) * mem[iw_off + m] * mem[ev_off + 2 + m]
    jf = num / big_d
    if not jf > 0.5:  # (also a NaN input: then every node is NaN)
        top = 0
    elif jf >= nodes - 0.5:
        top = nodes - 1
    else:
        top = int(jf + 0.5)
    s = 0.0
    ed = 0.0
    for m in range(dims):
        e = (mem[z_off + m] - mem[c_off + top * dims + m]) * mem[iw_off + m]
        s += e * e
        ed += e * mem[ev_off + 2 + m]
    peak = math.exp(-0.5 * s)
    mem[xi_off + top] = peak
    v, r = peak, math.exp(ed - 0.5 * big_d)
    for j in range(top + 1, nodes):
        v *= r
        mem[xi_off + j] = v
        r *= q
    v, r = peak, math.exp(-ed - 0.5 * big_d)
    for j in range(top - 1, -1, -1):
        v *= r
        mem[xi_off + j] = v
        r *= q


jit.guard(rbf_layer)
