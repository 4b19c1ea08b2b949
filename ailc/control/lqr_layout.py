"""The layout of the LQR kernels' arrays, shared by the ``lqr`` and ``pd_ilc`` controllers (which
fill them: :mod:`ailc.control.lqr`, :mod:`ailc.control.pd_ilc`) and their compiled kernels
(:mod:`ailc.control.lqr_kernel`, :mod:`ailc.control.pd_ilc_kernel`, which read them). Plain
constants (no numba): building a controller compiles nothing.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["G_KG", "G_KA", "G_KQ", "G_KI", "G_INV_LA", "G_DT", "N_GAINS", "M_XI", "M_AR_PREV", "M_FIRST",
           "M_X1", "M_X2", "M_X3", "N_MEM", "PDILCParams"]

# gains (constant per controller): K_gamma, K_alpha, K_q, K_int, 1/Lbar_a (0: no feed-forward), dt
G_KG, G_KA, G_KQ, G_KI, G_INV_LA, G_DT = range(6)
N_GAINS = 6
# mem (the per-trial state): xi, previous alpha_r, first-sample flag, state bounds
M_XI, M_AR_PREV, M_FIRST, M_X1, M_X2, M_X3 = range(6)
N_MEM = 6


class PDILCParams(NamedTuple):
    """The PD-type ILC kernel's constants: the LQR feedback gains (G_* slots) and the learned
    feed-forward u_ff (rad) per sample of the trial."""

    gains: np.ndarray
    u_ff: np.ndarray
