"""Gaussian radial-basis-function networks (the paper's xi_i, section 3 and EQUATIONS item 6).

Node j of a network on an input z in R^d is::

    xi_j(z) = exp(-sum_m (z_m - C[j, m])^2 / (2 b_m^2))

with centres C (nodes x d) and a width b_m per input dimension. The paper's choice is the
same scalar centre c_j in every input dimension (centres evenly spaced in [-1, 1]) and one
width (5.3): :func:`diagonal_centres` builds that. The network output is w' xi(z).

:func:`rbf_layer` is the one implementation; it works on offsets into a flat array so that
the controller's per-sample kernel makes no array views (each costs ~10 ns in numba).
:func:`gaussian_basis` is its convenient array-in, array-out form.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["rbf_layer", "gaussian_basis", "diagonal_centres"]


@nb.njit(cache=True, inline="always")
def rbf_layer(mem, z_off, dims, c_off, iw_off, xi_off, nodes):
    """Write xi(z) into mem[xi_off : xi_off+nodes].

    z = mem[z_off : z_off+dims]; centres C (nodes, dims) row-major at c_off; 1/b per
    dimension at iw_off.
    """
    for j in range(nodes):
        s = 0.0
        for m in range(dims):
            e = (mem[z_off + m] - mem[c_off + j * dims + m]) * mem[iw_off + m]
            s += e * e
        mem[xi_off + j] = math.exp(-0.5 * s)


def gaussian_basis(z, centres, widths) -> np.ndarray:
    """xi(z) (nodes,) for input z (d,), centres (nodes, d) and widths b (d,) or scalar."""
    centres = np.atleast_2d(np.asarray(centres, dtype=float))
    nodes, dims = centres.shape
    inv_w = 1.0 / np.broadcast_to(np.asarray(widths, dtype=float), (dims,))
    mem = np.concatenate([np.asarray(z, dtype=float).reshape(dims), centres.ravel(), inv_w, np.zeros(nodes)])
    rbf_layer(mem, 0, dims, dims, dims + centres.size, dims + centres.size + dims, nodes)
    return mem[-nodes:].copy()


def diagonal_centres(nodes: int, ranges: list[tuple[float, float]]) -> np.ndarray:
    """Centres (nodes, d): node j sits at the j-th of ``nodes`` evenly spaced points of each range."""
    if nodes == 1:
        return np.array([[0.5 * (lo + hi) for lo, hi in ranges]])
    return np.column_stack([np.linspace(lo, hi, nodes) for lo, hi in ranges])
