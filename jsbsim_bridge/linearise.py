"""JSBSim's own small-perturbation model, in the reduced model's terms.

``jsbsim.FGLinearization`` perturbs the FDM it runs on (its state and its initial condition) and
leaves dt = 0, and a restart does not clear all it leaves: the plant runs it on a fresh plant of
its configuration at the trimmed start (:meth:`jsbsim_bridge.plant.JSBSimPlant.linearise`).
From A and B (states Vt, Alpha, Theta, Q, ...; inputs ThtlCmd, DaCmd, DeCmd, DrCmd, looked up by name)::

    Lbar_a = -A[Alpha, Alpha]      M_alpha = A[Q, Alpha]      M_q = A[Q, Q]
    M_delta = B[Q, DeCmd] / (d elevator-cmd-norm -> nose-up rad at trim)

In the plants' deviation coordinates (x2 = alpha - alpha_trim, u from the trimmed elevator)
the trim balance gives Lbar_0 = (g/VT) cos gamma_trim and M_0 = 0; in absolute alpha it
would be Lbar_0 - Lbar_a alpha_trim.

A linearisation costs about 0.16 s (FGLinearization), a 20 s trial about 25 ms: :func:`cached`
keeps each one by a digest of everything that determines it (the plant computes the digest),
in this process and in the cache folder (:func:`cache_folder`), so that the campaigns of a
sweep's workers and repeated campaigns compute it once.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Callable

import jsbsim
import numpy as np

from ailc.core.fileio import write_json
from ailc.plants.facts import PARAM_NAMES, ModelParams
from jsbsim_bridge.fdm import TrimPoint
from jsbsim_bridge.profile import ElevatorMap

__all__ = ["reduced_model", "G", "cached", "cache_folder", "CACHE_ENV"]

#: the environment variable naming the cache folder (empty: keep linearisations in memory only)
CACHE_ENV = "AILC_CACHE_DIR"
_MEMORY: dict[str, ModelParams] = {}

G = 9.80665  # m/s^2, JSBSim's standard gravity


def reduced_model(fdm: jsbsim.FGFDMExec, trim: TrimPoint, elevator: ElevatorMap) -> ModelParams:
    """Reduced-model parameters of ``fdm`` (at its trimmed start ``trim``; it is perturbed)."""
    lin = jsbsim.FGLinearization(fdm)
    A, B, _, _ = (np.asarray(m) for m in lin.state_space)
    xs, us = list(lin.x_names), list(lin.u_names)
    ia, iq, ie = xs.index("Alpha"), xs.index("Q"), us.index("DeCmd")
    s_trim = trim.pitch_trim_norm  # the mapping's slope on the trimmed side
    rad_per_norm = elevator.rad_per_norm_neg if s_trim < 0 else elevator.rad_per_norm_pos
    up_per_norm = elevator.sign * rad_per_norm
    return ModelParams(
        Lbar_a=float(-A[ia, ia]),
        Lbar_0=float(G / trim.VT_mps * math.cos(trim.gamma_rad)),
        M_alpha=float(A[iq, ia]),
        M_q=float(A[iq, iq]),
        M_delta=float(B[iq, ie] / up_per_norm),
        M_0=0.0,
        VT=float(trim.VT_mps),
        g=G,
    )


def cache_folder() -> Path | None:
    """Where linearisations are kept between processes: ``$AILC_CACHE_DIR`` (empty: nowhere), else
    ``ailc-validate/linearisation`` in the user's cache folder (``$XDG_CACHE_HOME`` or ~/.cache)."""
    given = os.environ.get(CACHE_ENV)
    if given is not None:
        return Path(given) / "linearisation" if given else None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "ailc-validate" / "linearisation"


def _read(path: Path) -> ModelParams | None:
    try:
        d = json.loads(path.read_text())
        values = {k: float(d[k]) for k in PARAM_NAMES}
    except (OSError, ValueError, KeyError, TypeError):
        return None  # absent, or not one of ours: computed again
    return ModelParams(**values) if all(math.isfinite(v) for v in values.values()) else None


def cached(key: str, compute: Callable[[], ModelParams]) -> ModelParams:
    """The linearisation of digest ``key`` (hex): from this process, else from the cache folder, else
    ``compute()`` (then kept in both; a folder that cannot be written is skipped). The same inputs
    give the same floats, so a kept one is what ``compute()`` would return (JSON keeps them exactly)."""
    if key in _MEMORY:
        return _MEMORY[key]
    folder = cache_folder()
    path = None if folder is None else folder / f"{key}.json"
    model = None if path is None else _read(path)
    if model is None:
        model = compute()
        if path is not None:
            try:
                write_json(path, model.as_dict())
            except OSError:
                pass
    _MEMORY[key] = model
    return model
