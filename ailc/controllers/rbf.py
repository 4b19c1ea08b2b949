"""Gaussian radial-basis-function networks (the paper's xi_i, section 3 and EQUATIONS item 6).

Node j of a network on an input z in R^d is::

    xi_j(z) = exp(-sum_m (z_m - C[j, m])^2 / (2 b_m^2))

with centres C (nodes x d) and a width b_m per input dimension. The paper's choice is the
same scalar centre c_j in every input dimension (centres evenly spaced in [-1, 1]) and one
width (5.3): :func:`diagonal_centres` builds that. The network output is w' xi(z).

:func:`ailc.kernels.rbf.rbf_layer` is the one implementation (compiled; imported when a network is
evaluated, not when a controller is built); it indexes the rows of the AILC's per-network arrays
(:mod:`ailc.kernels.ailc_layout`) so that the controller's per-sample kernel makes no array views
(each costs ~10 ns in numba).
:func:`gaussian_basis` is its convenient array-in, array-out form.

Evenly spaced centres (C[j] = C[0] + j h, as :func:`diagonal_centres` gives) need three
exponentials per network instead of one per node: with e_m = (z_m - C[j*, m]) / b_m at the
node j* nearest z, d_m = h_m / b_m and D = sum d_m^2, the ratio of neighbouring nodes is
xi_{j+1} / xi_j = exp(e.d - (j - j* + 1/2) D) going up and xi_{j-1} / xi_j = exp(-e.d -
(j* - j + 1/2) D) going down: a product recurrence from xi_{j*} (the largest node, so nothing
underflows before its time) with the ratio itself multiplied by q = exp(-D) at each node.
Its result differs from the direct form by rounding only (bounded by :data:`RECURRENCE_TOL`,
checked by tests/kernels/test_fastpaths.py); :func:`even_spacing` says when centres allow it.
"""

from __future__ import annotations

import math

import numpy as np

from ailc.kernels.ailc_layout import MAX_DIMS, NET_DTYPE

__all__ = ["gaussian_basis", "diagonal_centres", "even_spacing", "set_geometry", "RECURRENCE_TOL"]

#: bound on |xi_recurrence - xi_direct| per node (xi <= 1; tests check it up to 250 nodes)
RECURRENCE_TOL = 1e-12


def even_spacing(centres, inv_w) -> np.ndarray | None:
    """The block (q, D, d_0 .. d_{dims-1}) that :func:`~ailc.kernels.rbf.rbf_layer` needs for its
    recurrence, or None when the centres (nodes, dims) are not evenly spaced (to 1e-12 of their span in every
    dimension), are fewer than 3, or all coincide. ``inv_w``: 1/b per dimension."""
    c = np.atleast_2d(np.asarray(centres, dtype=float))
    nodes, dims = c.shape
    if nodes < 3:
        return None
    h = (c[-1] - c[0]) / (nodes - 1)
    ideal = c[0] + np.arange(nodes)[:, None] * h
    span = np.maximum(np.abs(c[-1] - c[0]), np.maximum(np.abs(c[0]), np.abs(c[-1])))
    if not np.all(np.abs(c - ideal) <= 1e-12 * np.maximum(span, 1e-300)):
        return None
    d = h * np.broadcast_to(np.asarray(inv_w, dtype=float), (dims,))
    big_d = float(np.sum(d * d))
    if not (big_d > 0.0 and math.isfinite(big_d)):
        return None
    return np.concatenate([[math.exp(-big_d), big_d], d])


def gaussian_basis(z, centres, widths, *, recurrence: bool = True) -> np.ndarray:
    """xi(z) (nodes,) for input z (d,), centres (nodes, d) and widths b (d,) or scalar; by the
    recurrence where the centres are evenly spaced (unless ``recurrence`` is False)."""
    centres = np.atleast_2d(np.asarray(centres, dtype=float))
    nodes, dims = centres.shape
    inv_w = 1.0 / np.broadcast_to(np.asarray(widths, dtype=float), (dims,))
    ev = even_spacing(centres, inv_w) if recurrence else None
    if dims > MAX_DIMS:
        raise ValueError(f"a network takes at most {MAX_DIMS} inputs, got {dims}")
    from ailc.kernels.rbf import rbf_layer  # deferred (numba): building a controller compiles nothing

    geo, padded, zp = np.zeros(1, NET_DTYPE), np.zeros((1, nodes, MAX_DIMS)), np.zeros(MAX_DIMS)
    set_geometry(geo[0], inv_w, ev)
    padded[0, :, :dims] = centres
    zp[:dims] = np.asarray(z, dtype=float).reshape(dims)
    xi = np.zeros((1, nodes))
    rbf_layer(zp[0], zp[1], zp[2], geo[0], padded, xi, 0, nodes)
    return xi[0]


def set_geometry(rec, inv_w, ev: np.ndarray | None) -> None:
    """Fill a network's geometry record ``rec`` (NET_DTYPE of :mod:`ailc.kernels.ailc_layout`):
    1/b per input ``inv_w`` and the recurrence block ``ev`` of :func:`even_spacing` (None: the
    Gaussians directly)."""
    rec["dims"], rec["even"] = len(inv_w), int(ev is not None)
    for m, v in enumerate(inv_w):
        rec[f"iw{m}"] = v
    if ev is not None:
        rec["q"], rec["D"] = ev[0], ev[1]
        for m, v in enumerate(ev[2:]):
            rec[f"d{m}"] = v


def diagonal_centres(nodes: int, ranges: list[tuple[float, float]]) -> np.ndarray:
    """Centres (nodes, d): node j sits at the j-th of ``nodes`` evenly spaced points of each range."""
    if nodes == 1:
        return np.array([[0.5 * (lo + hi) for lo, hi in ranges]])
    return np.column_stack([np.linspace(lo, hi, nodes) for lo, hi in ranges])
