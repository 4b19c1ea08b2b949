"""The AILC's typed records, shared by the controller (:mod:`ailc.controllers.ailc`, which fills
them and reads its estimates from them) and its compiled kernel (:mod:`ailc.kernels.ailc`, which
reads and advances them). There is one copy of each quantity, reached by name.

- :class:`AILCState` (the kernel's ``handle``: what a sample advances): ``rec``, a one-element
  record array of :data:`STATE_DTYPE` (1/Delta_k, the filter states, S_hat, P_hat), ``w``
  (3, nodes) the weight estimates w_hat_1..3, and the scratch ``xi`` (3, nodes) and ``z`` (3, 3)
  of the networks' bases and inputs at the sample.
- :class:`AILCParams` (the kernel's ``params``: constants of a campaign): ``rec`` of
  :data:`PARAMS_DTYPE` (gains c_i, the scalar adaptation gains, dt, the filter, the boxes, the
  state bounds), ``gain`` (3, nodes) the diagonal Gamma's G1, G4, G6, and each network's geometry:
  ``centres`` (3, nodes, 3), ``inv_w`` (3, 3) 1/b per input, ``ev`` (3, 5) the recurrence block
  (:func:`ailc.controllers.rbf.even_spacing`), ``dims`` (3,) inputs per network and ``even`` (3,)
  whether its Gaussians go by the recurrence.

numba sees a record's fields as typed scalars at fixed offsets (``rec[0].S1``), so the compiled
loop reads each quantity directly; the array shapes do not depend on the node count's type, so
one compiled (and cached) kernel serves every network size. Plain numpy (no numba): building a
controller compiles nothing.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "TRACE_LABELS",
    "P_SIGN_AS_PRINTED",
    "P_SIGN_LYAPUNOV",
    "STATE_DTYPE",
    "PARAMS_DTYPE",
    "NET_DTYPE",
    "MAX_DIMS",
    "AILCState",
    "AILCParams",
    "new_records",
]

#: columns of the per-sample trace the kernel writes (rad, rad/s, s); COMMON_TRACE first
TRACE_LABELS = (
    "t",
    "x1",
    "x2",
    "x3",
    "yr",
    "z1",
    "z2",
    "z3",
    "u",
    "alpha1",
    "alpha2",
    "alpha1_dot",
    "alpha2_dot",
)

#: sign of the P laws as printed in eq. 24 and 26 (P_hat_dot = +G yr_dot z1, +G alpha2_dot z3)
P_SIGN_AS_PRINTED = 1.0
#: sign that makes V_dot's P-terms cancel (derived in the docs): P_hat_dot = -G (.) z
P_SIGN_LYAPUNOV = -1.0

#: most inputs of one network (two state components and time)
MAX_DIMS = 3

_F = np.float64
#: what a sample advances besides the weights: 1/Delta_k of the trial (set by begin_trial);
#: ``first`` 1 at a trial's first sample (the estimators restart), else 0; the estimators' states
#: a1_f, a2_f (rad, rad/s: the filtered alpha_i, or the previous alpha_i for the difference);
#: the estimates S_hat_1..3 and P_hat_1, P_hat_2
STATE_DTYPE = np.dtype(
    [("inv_delta", _F), ("first", np.int64), ("a1_f", _F), ("a2_f", _F)]
    + [(f"S{i}", _F) for i in (1, 2, 3)]
    + [("P1", _F), ("P2", _F)],
    align=True,
)
#: the constants: c1..c3 (1/s); dt, tau (s); filter_gain = 1 - exp(-dt/tau); p_sign (+1 as
#: printed, -1 Lyapunov); difference 1: alpha_dot by backward difference, 0: by the filter;
#: G2, G5, G7 (the S laws), G3, G8 (the P laws); the P boxes and the S bounds (+-inf: none); the
#: measured-state bounds x1_max..x3_max (rad, rad, rad/s; inf: none); time_input 1 when each
#: network has time (s) as its last input
PARAMS_DTYPE = np.dtype(
    [(f"c{i}", _F) for i in (1, 2, 3)]
    + [("dt", _F), ("tau", _F), ("filter_gain", _F), ("p_sign", _F), ("difference", np.int64)]
    + [(g, _F) for g in ("G2", "G5", "G7", "G3", "G8")]
    + [("P1_lo", _F), ("P1_hi", _F), ("P2_lo", _F), ("P2_hi", _F)]
    + [(f"S{i}_hi", _F) for i in (1, 2, 3)]
    + [(f"x{i}_max", _F) for i in (1, 2, 3)]
    + [("time_input", np.int64)],
    align=True,
)
#: one network's geometry: ``dims`` its inputs (<= MAX_DIMS); ``even`` 1: its Gaussians by the
#: recurrence on (q, D, d0..d2) of :func:`ailc.controllers.rbf.even_spacing`, 0: each node
#: directly; iw0..iw2 = 1/b per input (in the inputs' units' inverse; unused ones 0)
NET_DTYPE = np.dtype(
    [("dims", np.int64), ("even", np.int64), ("q", _F), ("D", _F)]
    + [(f"d{m}", _F) for m in range(MAX_DIMS)]
    + [(f"iw{m}", _F) for m in range(MAX_DIMS)],
    align=True,
)


class AILCState(NamedTuple):
    """The AILC kernel's ``handle`` (module docstring): ``rec`` (1,) of STATE_DTYPE, ``w`` (3,
    nodes) weight estimates, scratch ``xi`` (3, nodes)."""

    rec: np.ndarray
    w: np.ndarray
    xi: np.ndarray


class AILCParams(NamedTuple):
    """The AILC kernel's ``params`` (module docstring): ``rec`` (1,) of PARAMS_DTYPE, ``gain``
    (3, nodes), ``centres`` (3, nodes, MAX_DIMS), ``net`` (3,) of NET_DTYPE."""

    rec: np.ndarray
    gain: np.ndarray
    centres: np.ndarray
    net: np.ndarray


def new_records(nodes: int) -> tuple[AILCState, AILCParams]:
    """Zeroed records for networks of ``nodes`` nodes."""
    state = AILCState(np.zeros(1, STATE_DTYPE), np.zeros((3, nodes)), np.zeros((3, nodes)))
    params = AILCParams(
        np.zeros(1, PARAMS_DTYPE),
        np.zeros((3, nodes)),
        np.zeros((3, nodes, MAX_DIMS)),
        np.zeros(3, NET_DTYPE),
    )
    return state, params
