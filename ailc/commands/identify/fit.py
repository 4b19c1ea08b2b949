"""Identify the reduced model's parameters from flown data (any plant), by least squares.

The reduced model (eq. 1/2) in the coordinates the plants measure, x = (gamma, x2, q) with
x2 the angle of attack (a deviation from trim on JSBSim) and u the nose-up pitch-control
deflection (a deviation from trim on JSBSim)::

    gamma_dot + (g/VT) cos gamma = Lbar_a x2 + Lbar_0
    q_dot                        = M_alpha x2 + M_q q + M_delta u + M_0

Both are linear in the parameters. An excitation u (held over each sample) is flown open
loop on the plant; the sampled states are differenced over each sample, and the regressors
averaged over it (trapezoid), which is exact to second order for a held input. Each equation
is fitted by least squares, with R^2 for fit quality. :func:`replay` flies the fitted model
on another input sequence and compares it with the plant, the honest test of a fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import yaml

from ailc.core.errors import AILCError
from ailc.core.schema import LIMITS
from ailc.judging.verdicts import twin_quality
from ailc.plants.facts import Assumption3, ModelParams
from ailc.plants.reduced import ReducedPlant

__all__ = [
    "multistep",
    "fly_open_loop",
    "fit_reduced",
    "replay",
    "Fit",
    "LeastSquares",
    "Identification",
    "identify_plant",
    "check_excitation",
    "yaml_text",
]


def multistep(
    dt: float,
    T: float,
    amplitude: float,
    *,
    seed: int = 0,
    hold: tuple[float, ...] = (3.0, 2.0, 1.0, 1.0),
    unit: float = 1.0,
) -> np.ndarray:
    """A repeated 3-2-1-1 multistep input (rad), with signs and spacing drawn from ``seed``.

    Each block holds +-amplitude for hold[i]*unit seconds; blocks are separated by rests of
    random length so that the sequence excites a band of frequencies. Deterministic per seed.
    """
    rng = np.random.default_rng(seed)
    n = int(round(T / dt))
    u = np.zeros(n)
    t = 1.0
    while t < T - 1.0:
        sign = rng.choice((-1.0, 1.0))
        for i, h in enumerate(hold):
            a, b = int(round(t / dt)), int(round((t + h * unit) / dt))
            u[a : min(b, n)] = sign * amplitude * (1 if i % 2 == 0 else -1)
            t += h * unit
        t += rng.uniform(1.0, 3.0)
    return u


def fly_open_loop(plant, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Reset ``plant`` and fly the input sequence u (rad). Returns (x (n+1, 3), telemetry (n, k),
    samples flown).

    x[0] is the measured initial state, x[i+1] the state after sample i. Stops early on a
    non-zero plant status (:func:`_fly` also returns it).
    """
    return _fly(plant, u)[:3]


def _fly(plant, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, int]:
    """:func:`fly_open_loop` and the plant status that stopped it (0: flown to the end)."""
    n = len(u)
    x = np.empty((n + 1, 3))
    x[0] = plant.reset()
    step, handle, params = plant.kernel()
    telem = np.zeros((n, len(plant.telemetry_labels)))
    xi = x[0].copy()
    for i in range(n):
        code = step(handle, params, float(u[i]), i, xi, telem)
        if code != 0:
            return x[: i + 1], telem[:i], i, int(code)
        x[i + 1] = xi
    return x, telem, n, 0


@dataclass
class Fit:
    """Least-squares parameters (ModelParams keys) and R^2 of each equation."""

    params: dict
    r2: dict
    samples: int

    def model_params(self) -> ModelParams:
        return ModelParams(**self.params)


def _lstsq(A: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float]:
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    ss = np.sum((y - y.mean()) ** 2)
    return coef, float(1.0 - np.sum(res**2) / ss) if ss > 0 else float("nan")


def fit_reduced(
    x: np.ndarray, u: np.ndarray, dt: float, VT: float, g: float = 9.80665, *, moment_bias: bool = True
) -> Fit:
    """Fit Lbar_a, Lbar_0, M_alpha, M_q, M_delta (and M_0 unless ``moment_bias`` is False).

    x : (n+1, 3) states at the sample instants; u : (n,) inputs held over each sample (rad);
    dt (s); VT (m/s) and g (m/s^2) enter the known gravity term (g/VT) cos gamma.
    """
    n = len(u)
    x = np.asarray(x, dtype=float)[: n + 1]
    xd = np.diff(x, axis=0) / dt  # derivative over each sample
    xm = 0.5 * (x[1:] + x[:-1])  # regressors at the sample's middle
    gm = 0.5 * (np.cos(x[1:, 0]) + np.cos(x[:-1, 0]))
    y1 = xd[:, 0] + (g / VT) * gm
    (la, l0), r2_gamma = _lstsq(np.column_stack([xm[:, 1], np.ones(n)]), y1)
    cols = [xm[:, 1], xm[:, 2], u] + ([np.ones(n)] if moment_bias else [])
    coef, r2_q = _lstsq(np.column_stack(cols), xd[:, 2])
    ma, mq, md = coef[:3]
    m0 = coef[3] if moment_bias else 0.0
    params = {
        "Lbar_a": float(la),
        "Lbar_0": float(l0),
        "M_alpha": float(ma),
        "M_q": float(mq),
        "M_delta": float(md),
        "M_0": float(m0),
        "VT": float(VT),
        "g": float(g),
    }
    return Fit(params, {"gamma_eq": r2_gamma, "q_eq": r2_q}, n)


def replay(params: dict, x: np.ndarray, u: np.ndarray, dt: float) -> dict:
    """Fly the fitted reduced model on u from x[0]; return the rms and max error of each state."""
    model = ReducedPlant(ModelParams(**params), dt=dt, x0=tuple(x[0]), horizon=len(u) * dt, substeps=2)
    xm, _, n = fly_open_loop(model, u)
    m = min(len(xm), len(x))
    err = xm[:m] - x[:m]
    out = {}
    for i, name in enumerate(("gamma", "alpha", "q")):
        out[f"rms_{name}"] = float(np.sqrt(np.mean(err[:, i] ** 2)))
        out[f"max_{name}"] = float(np.max(np.abs(err[:, i])))
        out[f"rms_signal_{name}"] = float(np.sqrt(np.mean((x[:m, i] - x[0, i]) ** 2)))
    return out


@dataclass
class LeastSquares:
    """The least-squares fit of a plant: parameters, R^2 per equation, samples, the
    excitation it was fitted on, its replay error on a fresh one, and (JSBSim) how far V_T moved."""

    params: ModelParams
    r2: dict
    samples: int
    excitation: dict
    replay: dict
    max_abs_dV_mps: float | None = None

    @classmethod
    def from_json(cls, d: dict) -> "LeastSquares":
        return cls(
            ModelParams.from_mapping(d["params"]),
            d["r2"],
            d["samples"],
            d["excitation"],
            d["replay"],
            d.get("max_abs_dV_mps"),
        )

    def to_json(self) -> dict:
        d = {
            "params": self.params.as_dict(),
            "r2": self.r2,
            "samples": self.samples,
            "excitation": self.excitation,
            "replay": self.replay,
        }
        if self.max_abs_dV_mps is not None:
            d["max_abs_dV_mps"] = self.max_abs_dV_mps
        return d


@dataclass
class Identification:
    """Both identifications of a plant at its initial (trimmed) state.

    ``linearisation``: the plant's own small-perturbation model (None if it has none);
    ``least_squares``: the fit on a flown multistep; ``condition``: the trim point (JSBSim);
    ``bounds``: the plant's Assumption-3 bounds. Parameters are in the plants' coordinates
    (x2 and u deviations from trim on JSBSim, u nose-up).
    """

    least_squares: LeastSquares
    linearisation: ModelParams | None = None
    condition: dict = field(default_factory=dict)
    bounds: Assumption3 = field(default_factory=Assumption3)

    #: which identification a reduced twin uses when both exist: the plant's own tangent model
    #: at the trim point (exact for small perturbations, independent of any excitation,
    #: trimmed at x0 by construction); the least-squares fit is reported beside it
    TWIN_SOURCE = "linearisation"

    def twin(self) -> tuple[str, ModelParams]:
        """(source, parameters) of the reduced twin."""
        if self.linearisation is not None:
            return "linearisation", self.linearisation
        return "least_squares", self.least_squares.params

    def lbar0_absolute_alpha(self) -> float | None:
        """Lbar_0 of the linearisation in absolute alpha (JSBSim: Lbar_0 - Lbar_a alpha_trim)."""
        if self.linearisation is None or "alpha_trim" not in self.condition:
            return None
        return self.linearisation.Lbar_0 - self.linearisation.Lbar_a * self.condition["alpha_trim"]

    @classmethod
    def from_json(cls, d: dict) -> "Identification":
        lin = d.get("linearisation")
        return cls(
            LeastSquares.from_json(d["least_squares"]),
            ModelParams.from_mapping(lin["params"]) if lin else None,
            dict(d.get("condition") or {}),
            Assumption3.from_mapping((d.get("assumption3") or {}).get("bounds")),
        )

    def to_json(self) -> dict:
        """As ``ailc identify`` prints it and identification.json holds it."""
        out: dict = {"condition": dict(self.condition)}
        if self.linearisation is not None:
            lin = self.linearisation.as_dict()
            absolute = self.lbar0_absolute_alpha()
            if absolute is not None:
                lin["Lbar_0_absolute_alpha"] = absolute
            out["linearisation"] = {"params": lin}
        out["least_squares"] = self.least_squares.to_json()
        if self.bounds:
            checks = {
                name: _check_text(self.bounds, p)
                for name, p in (
                    ("linearisation", self.linearisation),
                    ("least_squares", self.least_squares.params),
                )
                if p is not None
            }
            out["assumption3"] = {"bounds": self.bounds.as_dict(), "checks": checks}
        return out


#: the shortest excitation, s: one 3-2-1-1 block (7 s) after the 1 s lead-in, and 1 s at the end
MIN_DURATION_S = 10.0
#: the largest amplitude, rad: the fit is of small perturbations (an elevator moves about 0.3 rad)
MAX_AMPLITUDE_RAD = 0.2


def check_excitation(T: float, amplitude: float, dt: float | None = None) -> None:
    """The excitation's length ``T`` (s) and ``amplitude`` (rad) as ``ailc identify`` takes them
    (``--duration``, ``--amplitude``), and, with the plant's ``dt``, its number of samples; a
    one-line AILCError otherwise."""
    if not (math.isfinite(T) and T >= MIN_DURATION_S):
        raise AILCError(
            f"--duration: must be a number of seconds >= {MIN_DURATION_S:g} (one 3-2-1-1 "
            f"multistep with a lead-in), got {T:g}"
        )
    if not (math.isfinite(amplitude) and 0 < amplitude <= MAX_AMPLITUDE_RAD):
        raise AILCError(
            f"--amplitude: must be > 0 and <= {MAX_AMPLITUDE_RAD:g} rad (a small perturbation), "
            f"got {amplitude:g}"
        )
    lim = LIMITS["samples"]
    if dt is not None and not T / dt <= lim.most:
        raise AILCError(
            f"--duration: {T:g} s at dt = {dt:g} s is {T / dt:.4g} samples; at most {lim.most:g} ({lim.why})"
        )


def identify_plant(plant, *, T: float = 40.0, amplitude: float = 0.01, seed: int = 1) -> Identification:
    """Both identifications of ``plant`` at its initial (trimmed) state (:class:`Identification`).

    The least-squares fit is :func:`fit_reduced` on a multistep of ``amplitude`` rad over
    ``T`` s (seed ``seed``), with R^2 and the replay error on a fresh multistep (seed + 1).
    """
    check_excitation(T, amplitude, plant.dt)
    facts = plant.facts()
    VT = facts.trim.get("VT_trim") or (facts.model.VT if facts.model else None)
    if VT is None:  # (a plug-in plant that states neither: the fit's lift terms need V_T)
        raise AILCError(
            f"{facts.label}: the plant states no trimmed airspeed (VT_trim) nor a reduced "
            "model with VT; the fit's lift terms need V_T (m/s)"
        )
    g = facts.model.g if facts.model is not None else 9.80665
    condition = {"aircraft": facts.details["aircraft"]} if "aircraft" in facts.details else {}
    condition.update(
        {
            k: facts.trim[k]
            for k in ("VT_trim", "altitude_trim_ft", "gamma_trim", "alpha_trim")
            if k in facts.trim
        }
    )
    linearisation = plant.linearise()
    u = multistep(plant.dt, T, amplitude, seed=seed)
    x, telem, n, code = _fly(plant, u)
    if n < len(u):
        raise RuntimeError(
            f"the excitation left the plant's envelope after {n * plant.dt:.1f} s: "
            f"{plant.status_message(code)}"
        )
    fit = fit_reduced(x, u, plant.dt, VT=float(VT), g=g)
    u2 = multistep(plant.dt, T, amplitude, seed=seed + 1)
    x2, _, n2 = fly_open_loop(plant, u2)
    dv = (
        float(np.max(np.abs(telem[:, plant.telemetry_labels.index("VT")] - VT)))
        if "VT" in plant.telemetry_labels
        else None
    )
    ls = LeastSquares(
        fit.model_params(),
        fit.r2,
        fit.samples,
        {"kind": "3-2-1-1 multistep", "amplitude_rad": amplitude, "T_s": T, "seed": seed},
        replay(fit.params, x2, u2[:n2], plant.dt),
        dv,
    )
    return Identification(ls, linearisation, condition, facts.bounds)


def _check_text(bounds: Assumption3, p: ModelParams) -> dict[str, str]:
    """Assumption 3 for ``p`` in words: "inside [lo, hi] (value)" or "OUTSIDE ..." per parameter."""
    inside = bounds.inside(p)
    b = bounds
    return {
        "a1 = Lbar_a": f"{'OUTSIDE' if inside['a1'] is False else 'inside'} [{b.a1_min}, {b.a1_max}] "
        f"({p.Lbar_a:.4g})",
        "a3 = M_delta": f"{'OUTSIDE' if inside['a3'] is False else 'inside'} [{b.a3_min}, {b.a3_max}] "
        f"({p.M_delta:.4g})",
    }


def _rounded(obj, digits: int = 6):
    """Floats to ``digits`` significant digits, for a readable YAML block."""
    if isinstance(obj, float):
        return float(f"{obj:.{digits}g}")
    if isinstance(obj, dict):
        return {k: _rounded(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_rounded(v, digits) for v in obj]
    return obj


def _fit_quality(result: dict) -> str:
    """The least-squares fit's replay on a fresh excitation, in words (a YAML comment)."""
    rep = (result.get("least_squares") or {}).get("replay") or {}
    rms, sig = rep.get("rms_gamma"), rep.get("rms_signal_gamma")
    if rms is None or not sig:
        return ""
    return f"# The fitted model, replayed on a fresh excitation, is {twin_quality(rms / sig)}.\n"


def yaml_text(ident: Identification, target: str) -> str:
    """What ``ailc identify TARGET`` prints: the identification as commented YAML, its numbers to
    6 significant digits, the fit's quality in words."""
    result = ident.to_json()
    header = (
        f"# ailc identify {target}\n"
        "# Reduced-model parameters (paper's convention: u = nose-up elevator, rad,\n"
        "# x2 = alpha; on JSBSim x2 and u are deviations from trim). Paste a `params` block into a\n"
        "# scenario's plant.params.\n"
    )
    text = header + yaml.safe_dump(_rounded(result), sort_keys=False, default_flow_style=None, width=100)
    return text + _fit_quality(result)
