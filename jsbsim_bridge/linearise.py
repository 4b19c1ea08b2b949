"""JSBSim's own small-perturbation model, in the reduced model's terms.

``jsbsim.FGLinearization`` perturbs the FDM it runs on and leaves dt = 0, so it always runs
on a fresh plant of the same profile, never on the one that flies. From A and B (states Vt,
Alpha, Theta, Q, ...; inputs ThtlCmd, DaCmd, DeCmd, DrCmd, looked up by name)::

    Lbar_a = -A[Alpha, Alpha]      M_alpha = A[Q, Alpha]      M_q = A[Q, Q]
    M_delta = B[Q, DeCmd] / (d elevator-cmd-norm -> nose-up rad at trim)

In the plants' deviation coordinates (x2 = alpha - alpha_trim, u from the trimmed elevator)
the trim balance gives Lbar_0 = (g/VT) cos gamma_trim and M_0 = 0; the absolute-alpha
Lbar_0 = (g/VT) cos gamma_trim - Lbar_a alpha_trim is reported beside it.
"""

from __future__ import annotations

import math

import jsbsim
import numpy as np

__all__ = ["linearise_profile", "G"]

G = 9.80665  # m/s^2, JSBSim's standard gravity


def linearise_profile(profile, dt: float = 1 / 120) -> dict:
    """Reduced-model parameters of ``profile`` at its trim point (a fresh FDM is built and closed)."""
    from .plant import JSBSimPlant

    plant = JSBSimPlant(profile, dt)
    try:
        fdm, trim, el = plant.fdm, plant.trim, profile.elevator
        lin = jsbsim.FGLinearization(fdm)
        A, B, _, _ = (np.asarray(m) for m in lin.state_space)
        xs, us = list(lin.x_names), list(lin.u_names)
        ia, iq, ie = xs.index("Alpha"), xs.index("Q"), us.index("DeCmd")
        s_trim = trim.pitch_trim_norm       # the mapping's slope on the trimmed side
        rad_per_norm = el.rad_per_norm_neg if s_trim < 0 else el.rad_per_norm_pos
        up_per_norm = el.sign * rad_per_norm
        la = -A[ia, ia]
        gv = G / trim.VT_mps * math.cos(trim.gamma_rad)
        return {
            "Lbar_a": float(la),
            "Lbar_0": float(gv),
            "M_alpha": float(A[iq, ia]),
            "M_q": float(A[iq, iq]),
            "M_delta": float(B[iq, ie] / up_per_norm),
            "M_0": 0.0,
            "VT": float(trim.VT_mps),
            "g": G,
            "Lbar_0_absolute_alpha": float(gv - la * trim.alpha_rad),
        }
    finally:
        plant.close()
