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

A cache entry carries its own key and a checksum of its numbers (``{"key": digest, "params":
{...}, "sha256": ...}``) and is used only when both agree with what is asked: an entry of
another configuration (copied under this one's name), an edited number, an older entry, a
file that is not a regular file (a FIFO, a device such as /dev/zero) or not JSON is a miss,
said in one warning line on stderr and computed again (a linearisation is re-derivable, so a
bad entry is never an error, and never used).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
from pathlib import Path
from typing import Any, Callable

import jsbsim
import numpy as np

from ailc.core.errors import AILCError
from ailc.core.fileio import read_json, write_json
from ailc.plants.facts import PARAM_NAMES, ModelParams
from jsbsim_bridge.fdm import TrimPoint
from jsbsim_bridge.profile import ElevatorMap

__all__ = ["reduced_model", "G", "cached", "cache_folder", "CACHE_ENV", "entry", "check_entry"]

#: the environment variable naming the cache folder (empty: keep linearisations in memory only)
CACHE_ENV = "AILC_CACHE_DIR"
_MEMORY: dict[str, ModelParams] = {}
#: the largest cache entry read (one is ~ 400 bytes)
_MOST_BYTES = 1 << 16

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


def _checksum(key: str, params: dict[str, float]) -> str:
    """sha256 of an entry's key and numbers (floats by repr: exact)."""
    text = json.dumps(
        {"key": key, "params": {k: repr(float(params[k])) for k in PARAM_NAMES}}, sort_keys=True
    )
    return hashlib.sha256(text.encode()).hexdigest()


def entry(key: str, model: ModelParams) -> dict[str, Any]:
    """The cache entry of ``model``, the linearisation of digest ``key``: its key, its numbers
    and their checksum."""
    params = {k: float(v) for k, v in model.as_dict().items() if k in PARAM_NAMES}
    return {"key": key, "params": params, "sha256": _checksum(key, params)}


def check_entry(data: Any, key: str) -> ModelParams:
    """The linearisation an entry's content ``data`` holds, if it is the entry of digest ``key``
    (:func:`entry`): a ValueError saying what is wrong otherwise (another key, a checksum that
    does not match its numbers, a number missing or not finite, not an entry at all)."""
    if not isinstance(data, dict) or not {"key", "params", "sha256"} <= set(data):
        raise ValueError("not an entry of this version (no key, params and sha256)")
    if data["key"] != key:
        raise ValueError("the entry of another configuration (its key is not its file's)")
    params = data["params"]
    if not isinstance(params, dict) or any(
        isinstance(params.get(k), bool) or not isinstance(params.get(k), (int, float)) for k in PARAM_NAMES
    ):
        raise ValueError("a parameter missing or not a number")
    values = {k: float(params[k]) for k in PARAM_NAMES}
    if not all(math.isfinite(v) for v in values.values()):
        raise ValueError("a parameter not finite")
    if data["sha256"] != _checksum(key, values):
        raise ValueError("its numbers do not match its checksum (edited or damaged)")
    return ModelParams(**values)


def _read(path: Path, key: str) -> ModelParams | None:
    """The entry of ``key`` at ``path``: None when absent or not to be used (then said in one line)."""
    if not os.path.lexists(path):
        return None
    try:
        return check_entry(read_json(path, "linearisation cache entry", most=_MOST_BYTES), key)
    except (AILCError, ValueError) as err:
        why = " ".join(str(err).split())[:200]
        sys.stderr.write(f"warning: linearisation cache: {path}: {why}; ignored, computed again\n")
        return None


def cached(key: str, compute: Callable[[], ModelParams]) -> ModelParams:
    """The linearisation of digest ``key`` (hex): from this process, else from the cache folder
    (an entry checked against ``key``: :func:`check_entry`), else ``compute()`` (then kept in
    both; a folder that cannot be written is skipped). The same inputs give the same floats, so
    a kept one is what ``compute()`` would return (JSON keeps them exactly)."""
    if key in _MEMORY:
        return _MEMORY[key]
    folder = cache_folder()
    path = None if folder is None else folder / f"{key}.json"
    model = None if path is None else _read(path, key)
    if model is None:
        model = compute()
        if path is not None:
            try:
                write_json(path, entry(key, model))
            except OSError:
                pass
    _MEMORY[key] = model
    return model
