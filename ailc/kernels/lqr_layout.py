"""The layout of the linear laws' kernel arrays, shared by the ``lqr``, ``pd_ilc`` and ``pid``
controllers (which fill them: :mod:`ailc.controllers.lqr`, :mod:`ailc.controllers.pd_ilc`,
:mod:`ailc.controllers.pid`) and their compiled kernels (:mod:`ailc.kernels.lqr`,
:mod:`ailc.kernels.pd_ilc`, :mod:`ailc.kernels.pid`, which read them). Plain
constants (no numba): building a controller compiles nothing.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "G_KG",
    "G_KA",
    "G_KQ",
    "G_KI",
    "G_INV_LA",
    "G_DT",
    "N_GAINS",
    "M_XI",
    "M_AR_PREV",
    "M_FIRST",
    "M_X1",
    "M_X2",
    "M_X3",
    "N_MEM",
    "PDILCParams",
    "P_KP",
    "P_KQ",
    "P_KI",
    "P_INV_LA",
    "P_DT",
    "P_LO",
    "P_HI",
    "P_FF_QD",
    "P_FF_A",
    "P_FF_Q",
    "N_PID",
    "M_QR_PREV",
    "N_MEM_PID",
]

# gains (constant per controller): K_gamma, K_alpha, K_q, K_int, 1/Lbar_a (0: no feed-forward), dt
G_KG, G_KA, G_KQ, G_KI, G_INV_LA, G_DT = range(6)
N_GAINS = 6
# the pid's gains: K_p (rad/rad), K_q (rad s/rad), K_i (1/s), 1/Lbar_a (0: no feed-forward), dt (s), the
# travel u_lo, u_hi (rad; -inf, inf: none), the feed-forward's 1/M_delta, -M_alpha/M_delta, -M_q/M_delta
P_KP, P_KQ, P_KI, P_INV_LA, P_DT, P_LO, P_HI, P_FF_QD, P_FF_A, P_FF_Q = range(10)
N_PID = 10
# mem (the per-trial state; the pid's too): xi, previous alpha_r, first-sample flag, state bounds
M_XI, M_AR_PREV, M_FIRST, M_X1, M_X2, M_X3 = range(6)
N_MEM = 6
# the pid's mem: the above and the previous q_r
M_QR_PREV = 6
N_MEM_PID = 7


class PDILCParams(NamedTuple):
    """The PD-type ILC kernel's constants: the LQR feedback gains (G_* slots) and the learned
    feed-forward u_ff (rad) per sample of the trial."""

    gains: np.ndarray
    u_ff: np.ndarray
