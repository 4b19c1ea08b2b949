"""The layout of the AILC's arrays, shared by the controller (:mod:`ailc.controllers.ailc`, which
fills them) and its compiled kernel (:mod:`ailc.kernels.ailc`, which reads them).

Everything the kernel needs sits in one float array ``mem`` plus an int array ``lay`` of
offsets, so that one compiled call per sample is cheap also from a Python loop (JSBSim). The
scalar slots ``S_*`` sit at the head of ``mem``; the ``L_*`` entries of ``lay`` are offsets into
``mem``, then sizes. Plain constants (no numba): building a controller compiles nothing.
"""

from __future__ import annotations

__all__ = [
    "TRACE_LABELS",
    "N_SCALARS",
    "N_LAY",
    "DERIV_FILTER",
    "DERIV_DIFFERENCE",
    "P_SIGN_AS_PRINTED",
    "P_SIGN_LYAPUNOV",
    "S_C1",
    "S_C2",
    "S_C3",
    "S_INV_DELTA",
    "S_DT",
    "S_TAU",
    "S_P_SIGN",
    "S_DERIV",
    "S_P1_LO",
    "S_P1_HI",
    "S_P2_LO",
    "S_P2_HI",
    "S_A1_PREV",
    "S_A2_PREV",
    "S_FIRST",
    "S_FILTER_GAIN",
    "S_S1_HI",
    "S_S2_HI",
    "S_S3_HI",
    "S_X1_MAX",
    "S_X2_MAX",
    "S_X3_MAX",
    "L_EST",
    "L_GAIN",
    "L_C1",
    "L_C2",
    "L_C3",
    "L_IW1",
    "L_IW2",
    "L_IW3",
    "L_Z1",
    "L_Z2",
    "L_Z3",
    "L_XI1",
    "L_XI2",
    "L_XI3",
    "L_NODES",
    "L_D1",
    "L_D2",
    "L_D3",
    "L_TIME",
    "L_NEST",
    "L_EV1",
    "L_EV2",
    "L_EV3",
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

# Scalar slots at the head of mem.
(
    S_C1,
    S_C2,
    S_C3,
    S_INV_DELTA,
    S_DT,
    S_TAU,
    S_P_SIGN,
    S_DERIV,
    S_P1_LO,
    S_P1_HI,
    S_P2_LO,
    S_P2_HI,
    S_A1_PREV,
    S_A2_PREV,
    S_FIRST,
    S_FILTER_GAIN,
    S_S1_HI,
    S_S2_HI,
    S_S3_HI,
    S_X1_MAX,
    S_X2_MAX,
    S_X3_MAX,
) = range(22)
N_SCALARS = 22
DERIV_FILTER, DERIV_DIFFERENCE = 0.0, 1.0

# Entries of lay: offsets into mem, then sizes.
# Per-network entries are consecutive (L_C1 + i is network i's centres, i = 0, 1, 2). L_EV1 + i is
# network i's spacing block for the Gaussian recurrence (ailc.controllers.rbf.even_spacing), -1: direct form.
(
    L_EST,
    L_GAIN,
    L_C1,
    L_C2,
    L_C3,
    L_IW1,
    L_IW2,
    L_IW3,
    L_Z1,
    L_Z2,
    L_Z3,
    L_XI1,
    L_XI2,
    L_XI3,
    L_NODES,
    L_D1,
    L_D2,
    L_D3,
    L_TIME,
    L_NEST,
    L_EV1,
    L_EV2,
    L_EV3,
) = range(23)
N_LAY = 23
