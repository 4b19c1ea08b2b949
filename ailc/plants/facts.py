"""Typed facts about a plant: the reduced model's parameters, Assumption 3, :class:`PlantFacts`.

These cross module boundaries instead of dicts read by string key: the campaign resolves the
controller's projection from :class:`Assumption3`, the verdict engine checks it against a
:class:`ModelParams`, identify and compare report both, and every result saves its plant's
:class:`PlantFacts` (``summary.json``, key ``plant``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "ModelParams",
    "PARAM_NAMES",
    "SUMMARY_PARAMS",
    "Assumption3",
    "PlantFacts",
    "TrimResult",
    "MapTarget",
]


@dataclass(frozen=True)
class ModelParams:
    """Parameters of the reduced model, eq. 1/2 (the defaults are the paper's section 4).

    Units: Lbar_a, Lbar_0 1/s; M_alpha, M_delta, M_0 1/s^2 (M_delta per rad of nose-up
    deflection); M_q 1/s; VT m/s; g m/s^2. a1 = Lbar_a and a3 = M_delta (Assumption 3).
    """

    Lbar_a: float = 0.74
    Lbar_0: float = -0.1
    M_alpha: float = 0.1
    M_q: float = -0.02
    M_delta: float = 1.36
    M_0: float = 0.0
    VT: float = 200.0
    g: float = 9.8

    def as_dict(self) -> dict[str, float]:
        return {k: float(getattr(self, k)) for k in PARAM_NAMES}

    def summary(self) -> str:
        """The airframe in one line: Lbar_a, Lbar_0, M_alpha, M_q, M_delta to 4 digits."""
        return ", ".join(f"{k} = {getattr(self, k):.4g}" for k in SUMMARY_PARAMS)

    @classmethod
    def from_mapping(cls, d: dict) -> "ModelParams":
        """From a mapping holding (at least) the parameter names; other keys are ignored."""
        return cls(**{k: float(d[k]) for k in PARAM_NAMES if k in d})

    def packed(self) -> np.ndarray:
        """The parameters as the reduced model's kernel reads them (PARAM_NAMES order)."""
        return np.array([getattr(self, k) for k in PARAM_NAMES], dtype=float)

    def short_period(self) -> tuple[float | None, float | None]:
        """(omega_n rad/s, zeta) of the (alpha, q) subsystem of eq. 2 at constant gamma, x_dot =
        [[-Lbar_a, 1], [M_alpha, M_q]] x + [0, M_delta] u: the roots of s^2 + (Lbar_a - M_q) s +
        (-M_alpha - Lbar_a M_q). (None, None) when the constant term is not positive (real roots
        of opposite sign: statically unstable, no short-period oscillation)."""
        A = np.array([[-self.Lbar_a, 1.0], [self.M_alpha, self.M_q]])
        det, tr = float(np.linalg.det(A)), float(np.trace(A))
        wn = math.sqrt(det) if det > 0 else None
        return wn, (-tr / (2 * wn) if wn else None)


#: the reduced model's parameter names, in the order of :class:`ModelParams`
PARAM_NAMES = tuple(f.name for f in dataclasses.fields(ModelParams))
#: the parameters that describe an airframe in a one-line summary (M_0, VT, g left out)
SUMMARY_PARAMS = PARAM_NAMES[:5]

_BOUND_NAMES = ("a1_min", "a1_max", "a3_min", "a3_max")


@dataclass(frozen=True)
class Assumption3:
    """Assumption 3: a1 = Lbar_a in [a1_min, a1_max] (1/s), a3 = M_delta in [a3_min, a3_max]
    (1/s^2). A bound may be absent (None)."""

    a1_min: float | None = None
    a1_max: float | None = None
    a3_min: float | None = None
    a3_max: float | None = None

    @classmethod
    def from_mapping(cls, d: dict | None) -> "Assumption3":
        d = d or {}
        return cls(**{k: (None if d.get(k) is None else float(d[k])) for k in _BOUND_NAMES})

    def as_dict(self) -> dict[str, float]:
        """The bounds that are given (absent ones left out)."""
        return {k: getattr(self, k) for k in _BOUND_NAMES if getattr(self, k) is not None}

    def __bool__(self) -> bool:
        return bool(self.as_dict())

    def missing(self) -> list[str]:
        """Names of the absent bounds."""
        return [k for k in _BOUND_NAMES if not getattr(self, k)]

    def or_else(self, other: "Assumption3") -> "Assumption3":
        """These bounds if any is given, else ``other`` (the scenario's over the plant's)."""
        return self if self else other

    def check(self, params: ModelParams | dict) -> list[str]:
        """Violations of the bounds by a1 = Lbar_a and a3 = M_delta, in words (empty: holds)."""
        p = params if isinstance(params, dict) else params.as_dict()
        bad = []
        for name, key in (("a1", "Lbar_a"), ("a3", "M_delta")):
            val = p.get(key)
            lo, hi = getattr(self, f"{name}_min"), getattr(self, f"{name}_max")
            if val is None:
                continue
            if lo is not None and val < lo:
                bad.append(f"{name} = {val:g} < {name}_min = {lo:g}")
            if hi is not None and val > hi:
                bad.append(f"{name} = {val:g} > {name}_max = {hi:g}")
        return bad

    def inside(self, params: ModelParams | dict) -> dict[str, bool | None]:
        """Per parameter (a1, a3): inside its bounds, or None when it has none."""
        p = params if isinstance(params, dict) else params.as_dict()
        out = {}
        for name, key in (("a1", "Lbar_a"), ("a3", "M_delta")):
            lo, hi = getattr(self, f"{name}_min"), getattr(self, f"{name}_max")
            out[name] = (
                None
                if lo is None and hi is None
                else bool((lo is None or p[key] >= lo) and (hi is None or p[key] <= hi))
            )
        return out


@dataclass(frozen=True)
class PlantFacts:
    """What a plant tells the rest of the tool about itself.

    kind : the registry name ("reduced", "jsbsim"); label : for reports ("reduced model",
    "JSBSim 737"); dt : sample period, s; x0 : measured initial state (gamma, alpha, q) in
    rad, rad, rad/s; u_range : (u_min, u_max) rad the actuator can apply (None: unlimited);
    bounds : the plant's own Assumption-3 bounds (e.g. from an aircraft profile); model :
    the plant's reduced model (its own parameters, or JSBSim's linearisation; None if not
    known); trim : the absolute trimmed values (JSBSim; SI units in the names); rows :
    (setting, value) rows for the report's table of choices; details : anything else,
    JSON-able, kept in summary.json; source : the file the plant was built from (an aircraft
    profile; "" when none); disturbances : (part, what it does) rows of the departures from a
    perfectly repeated world that are on (:mod:`ailc.plants.disturbances`); varied : True when one
    of them draws a new realisation every trial.
    """

    kind: str
    label: str
    dt: float
    x0: tuple[float, ...] = (0.0, 0.0, 0.0)
    u_range: tuple[float, float] | None = None
    bounds: Assumption3 = field(default_factory=Assumption3)
    model: ModelParams | None = None
    trim: dict[str, float] = field(default_factory=dict)
    rows: tuple[tuple[str, str], ...] = ()
    details: dict[str, Any] = field(default_factory=dict)
    source: str = ""
    disturbances: tuple[tuple[str, str], ...] = ()
    varied: bool = False
    #: (low, high) of x2 = alpha (rad; a deviation from trim on JSBSim) the plant's envelope
    #: allows (None: no envelope); what a reference's alpha is checked against (ailc.judging.advice)
    alpha_range: tuple[float, float] | None = None
    #: width (rad) of the actuator's hysteresis: a change of u smaller than it may not move the
    #: surface (0: none); what a reference's u is checked against (ailc.judging.advice)
    u_hysteresis: float = 0.0

    def with_model(self, model: ModelParams | None) -> "PlantFacts":
        return dataclasses.replace(self, model=model)

    def to_json(self) -> dict:
        d = dataclasses.asdict(self)
        d["bounds"] = self.bounds.as_dict()
        d["model"] = self.model.as_dict() if self.model else None
        d["rows"] = [list(r) for r in self.rows]
        d["disturbances"] = [list(r) for r in self.disturbances]
        return d

    @classmethod
    def from_json(cls, d: dict) -> "PlantFacts":
        return cls(
            kind=d["kind"],
            label=d["label"],
            dt=float(d["dt"]),
            x0=tuple(d.get("x0", (0.0, 0.0, 0.0))),
            u_range=tuple(d["u_range"]) if d.get("u_range") else None,
            bounds=Assumption3.from_mapping(d.get("bounds")),
            model=ModelParams.from_mapping(d["model"]) if d.get("model") else None,
            trim=dict(d.get("trim") or {}),
            rows=tuple(tuple(r) for r in d.get("rows", ())),
            details=dict(d.get("details") or {}),
            source=d.get("source", ""),
            disturbances=tuple(tuple(r) for r in d.get("disturbances", ())),
            varied=bool(d.get("varied", False)),
            alpha_range=tuple(d["alpha_range"]) if d.get("alpha_range") else None,
            u_hysteresis=float(d.get("u_hysteresis") or 0.0),
        )


@dataclass(frozen=True)
class TrimResult:
    """One grid point: the condition (true airspeed m/s, altitude ft), whether JSBSim trimmed
    there, whether the plant may fly it (``usable``: trimmed inside the profile's envelope and
    elevator limits), the trimmed values (absolute: alpha, gamma rad; elevator the nose-up
    deflection from neutral, rad; throttle 1; NaN when not trimmed), the ``reason`` when it is
    not usable (from JSBSim's trim report, or the check that refused it), and the reduced
    model's parameters from the plant's linearisation when asked for (envelope)."""

    VT_mps: float
    altitude_ft: float
    trimmed: bool
    usable: bool
    alpha_rad: float = math.nan
    elevator_rad: float = math.nan
    throttle: float = math.nan
    gamma_rad: float = math.nan
    reason: str = ""
    model: ModelParams | None = None


@dataclass(frozen=True)
class MapTarget:
    """What a map is of: the profile (``label``, for messages and reports), its own flight
    condition (m/s, ft, deg), its Assumption-3 bounds (may be empty), and its envelope in words."""

    label: str
    VT_mps: float
    altitude_ft: float
    gamma_deg: float
    bounds: Assumption3
    envelope: str
    #: the lowest altitude the envelope allows (ft above sea level; its minimum height above
    #: flat ground at sea level)
    floor_ft: float = 0.0
