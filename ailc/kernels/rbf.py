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
def _direct(z0, z1, z2, g, centres, xi, net, nodes):
    """Each node's Gaussian directly (:func:`rbf_layer`)."""
    dims = g.dims
    for j in range(nodes):
        s = 0.0
        e = (z0 - centres[net, j, 0]) * g.iw0
        s += e * e
        if dims > 1:
            e = (z1 - centres[net, j, 1]) * g.iw1
            s += e * e
        if dims > 2:
            e = (z2 - centres[net, j, 2]) * g.iw2
            s += e * e
        xi[net, j] = math.exp(-0.5 * s)


@nb.njit(cache=True, inline="always")
def rbf_layer(z0, z1, z2, g, centres, xi, net, nodes):
    """Write xi(z) of network ``net`` into xi[net, :nodes].

    z = (z0, z1, z2)[: g.dims] the input; ``g`` the network's geometry (a NET_DTYPE record of
    :mod:`ailc.kernels.ailc_layout`); centres[net] (nodes, >= dims) the centres C. g.even 0: each
    node directly; 1: by the recurrence of :mod:`ailc.controllers.rbf` on (q, D, d0..) of
    :func:`ailc.controllers.rbf.even_spacing`. The arrays are indexed, never sliced (a view costs
    ~10 ns in numba), and the input dimensions are written out (a loop over them cost ~25%).
    """
    # Long: the input dimensions written out (three branches) in the hot path of every sample
    if g.even == 0:
        _direct(z0, z1, z2, g, centres, xi, net, nodes)
        return
    dims, q, big_d = g.dims, g.q, g.D
    num = 0.0  # (z - C[0]) . d / D: the nearest node, fractional
    num += (z0 - centres[net, 0, 0]) * g.iw0 * g.d0
    if dims > 1:
        num += (z1 - centres[net, 0, 1]) * g.iw1 * g.d1
    if dims > 2:
        num += (z2 - centres[net, 0, 2]) * g.iw2 * g.d2
    jf = num / big_d
    if not jf > 0.5:  # (also a NaN input: then every node is NaN)
        top = 0
    elif jf >= nodes - 0.5:
        top = nodes - 1
    else:
        top = int(jf + 0.5)
    s = 0.0
    ed = 0.0
    e = (z0 - centres[net, top, 0]) * g.iw0
    s += e * e
    ed += e * g.d0
    if dims > 1:
        e = (z1 - centres[net, top, 1]) * g.iw1
        s += e * e
        ed += e * g.d1
    if dims > 2:
        e = (z2 - centres[net, top, 2]) * g.iw2
        s += e * e
        ed += e * g.d2
    peak = math.exp(-0.5 * s)
    xi[net, top] = peak
    v, r = peak, math.exp(ed - 0.5 * big_d)
    for j in range(top + 1, nodes):
        v *= r
        xi[net, j] = v
        r *= q
    v, r = peak, math.exp(-ed - 0.5 * big_d)
    for j in range(top - 1, -1, -1):
        v *= r
        xi[net, j] = v
        r *= q


jit.guard(_direct, rbf_layer)
