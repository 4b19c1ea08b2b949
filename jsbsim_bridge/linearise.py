"""JSBSim's own small-perturbation model, in the reduced model's terms.

``jsbsim.FGLinearization`` perturbs the FDM it runs on and leaves dt = 0, so it always runs
on a fresh FDM of the same profile, never on the one that flies (the plant builds that FDM
and hands it here). From A and B (states Vt, Alpha, Theta, Q, ...; inputs ThtlCmd, DaCmd,
DeCmd, DrCmd, looked up by name)::

    Lbar_a = -A[Alpha, Alpha]      M_alpha = A[Q, Alpha]      M_q = A[Q, Q]
    M_delta = B[Q, DeCmd] / (d elevator-cmd-norm -> nose-up rad at trim)

In the plants' deviation coordinates (x2 = alpha - alpha_trim, u from the trimmed elevator)
the trim balance gives Lbar_0 = (g/VT) cos gamma_trim and M_0 = 0; in absolute alpha it
would be Lbar_0 - Lbar_a alpha_trim.
"""

from __future__ import annotations

import math

import jsbsim
import numpy as np

from ailc.plants.facts import ModelParams

from .fdm import TrimPoint
from .profile import ElevatorMap

__all__ = ["reduced_model", "G"]

G = 9.80665  # m/s^2, JSBSim's standard gravity


def reduced_model(fdm: jsbsim.FGFDMExec, trim: TrimPoint, elevator: ElevatorMap) -> ModelParams:
    """Reduced-model parameters of ``fdm`` (freshly trimmed at ``trim``; it is perturbed)."""
    lin = jsbsim.FGLinearization(fdm)
    A, B, _, _ = (np.asarray(m) for m in lin.state_space)
    xs, us = list(lin.x_names), list(lin.u_names)
    ia, iq, ie = xs.index("Alpha"), xs.index("Q"), us.index("DeCmd")
    s_trim = trim.pitch_trim_norm       # the mapping's slope on the trimmed side
    rad_per_norm = elevator.rad_per_norm_neg if s_trim < 0 else elevator.rad_per_norm_pos
    up_per_norm = elevator.sign * rad_per_norm
    return ModelParams(Lbar_a=float(-A[ia, ia]), Lbar_0=float(G / trim.VT_mps * math.cos(trim.gamma_rad)),
                       M_alpha=float(A[iq, ia]), M_q=float(A[iq, iq]), M_delta=float(B[iq, ie] / up_per_norm),
                       M_0=0.0, VT=float(trim.VT_mps), g=G)
