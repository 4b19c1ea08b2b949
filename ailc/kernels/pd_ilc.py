"""The compiled step of the PD-type ILC (:mod:`ailc.controllers.pd_ilc`): the LQR feedback of
:mod:`ailc.kernels.lqr` plus the learned feed-forward. Imported when a trial flies
(numba), not when a controller is built.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ailc.kernels import jit
from ailc.kernels.controller import sample_head
from ailc.kernels.lqr import lqr_feedback
from ailc.kernels.lqr_layout import M_X1, M_X2, M_X3

__all__ = ["pd_ilc_step"]


@nb.njit(cache=True)
def pd_ilc_step(mem, params, x, t, yr, yr_dot, trace, n):
    """One sample: u = u_fb + u_ff[n] (rad); params a :class:`~ailc.kernels.lqr_layout.PDILCParams`."""
    if not sample_head(trace, n, t, x, yr, mem[M_X1], mem[M_X2], mem[M_X3]):
        return np.nan
    u_ff = params.u_ff
    u_fb, z1, alpha_r, q_r, _ = lqr_feedback(mem, params.gains, x, yr, yr_dot)
    u = u_fb + u_ff[n]
    trace[n, 5], trace[n, 6], trace[n, 7], trace[n, 8], trace[n, 9], trace[n, 10] = (
        z1,
        u,
        u_fb,
        u_ff[n],
        alpha_r,
        q_r,
    )
    return u


jit.guard(pd_ilc_step)
