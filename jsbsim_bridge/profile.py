"""Aircraft profiles: one YAML file per jet in ``aircraft/`` (see ``aircraft/737.yaml``).

A profile names the JSBSim model and holds everything the bridge needs to fly it as an
AILC plant: the trimmed flight condition, how ``fcs/elevator-cmd-norm`` maps to
``fcs/elevator-pos-rad`` in the model's pitch channel, the elevator limits the bridge
applies, the autothrottle gains (Assumption 1), the flight envelope (a trial that leaves it
is stopped) and the bounds of Assumption 3 the controller may use.

:func:`load_profile` reads a profile, applies a scenario's ``overrides`` and validates
every key; a bad value raises :class:`ailc.core.errors.ScenarioError` naming the file the value
came from and its key path (``aircraft/737.yaml: autothrottle.kp: must be >= 0, got -1``;
``scenarios/x.yaml: plant.overrides.envelope.min_agl_m: ...``).
"""

from __future__ import annotations

import dataclasses
import os
import pathlib
from dataclasses import dataclass, field
from typing import Callable

from ailc.core import schema
from ailc.core.catalog import display, resolve
from ailc.core.errors import AILCError, ScenarioError
from ailc.core.fileio import read_yaml
from ailc.core.units import FT

__all__ = [
    "AircraftProfile",
    "KeyOrigin",
    "FlightCondition",
    "ElevatorMap",
    "AutothrottleGains",
    "Envelope",
    "Bounds",
    "jsbsim_model_file",
    "load_profile",
]


@dataclass(frozen=True)
class FlightCondition:
    """Trim point: true airspeed (m/s), altitude above sea level (ft), flight-path angle (deg)."""

    VT_mps: float
    altitude_ft: float
    gamma_deg: float

    def text(self) -> str:
        """The condition in words, for error messages."""
        return f"VT {self.VT_mps:g} m/s, {self.altitude_ft:g} ft, gamma {self.gamma_deg:g} deg"


@dataclass(frozen=True)
class ElevatorMap:
    """The model's elevator channel and the limits the bridge applies.

    With s = ``fcs/elevator-cmd-norm`` + ``fcs/pitch-trim-cmd-norm`` clipped to
    [``norm_sum_min``, ``norm_sum_max``], the model sets ``fcs/elevator-pos-rad`` =
    ``rad_per_norm_neg`` * s for s < 0 and ``rad_per_norm_pos`` * s for s >= 0. The nose-up
    deflection is ``sign`` * ``fcs/elevator-pos-rad`` (JSBSim's positive elevator is nose
    down, so sign = -1). ``nose_up_limit_rad`` and ``nose_down_limit_rad`` are absolute
    deflections from neutral (rad, both > 0), not deviations from the trimmed elevator;
    ``rate_limit_radps`` (rad/s) is None for no rate limit.

    An actuator between the mapping and the surface (the c172x's) is described by
    ``bias_rad`` (rad added to the mapped position), ``clip_rad`` ((min, max) of
    ``fcs/elevator-pos-rad``, rad, or None), ``lag_per_s`` (its first-order lag, 1/s, or
    None) and ``hysteresis_rad`` (its hysteresis width, rad): the steady position is
    clip(mapped(s) + bias) to within half the hysteresis width.
    """

    sign: int
    rad_per_norm_neg: float
    rad_per_norm_pos: float
    norm_sum_min: float
    norm_sum_max: float
    nose_up_limit_rad: float
    nose_down_limit_rad: float
    rate_limit_radps: float | None
    bias_rad: float = 0.0
    clip_rad: tuple[float, float] | None = None
    lag_per_s: float | None = None
    hysteresis_rad: float = 0.0

    def position_rad(self, norm_sum: float) -> float:
        """Steady ``fcs/elevator-pos-rad`` the model produces for s = cmd + trim (rad)."""
        s = min(max(norm_sum, self.norm_sum_min), self.norm_sum_max)
        pos = s * (self.rad_per_norm_neg if s < 0.0 else self.rad_per_norm_pos) + self.bias_rad
        return pos if self.clip_rad is None else min(max(pos, self.clip_rad[0]), self.clip_rad[1])

    def reach_rad(self) -> tuple[float, float]:
        """(nose-up, nose-down) deflection the model can reach, rad from neutral."""
        neg = -self.position_rad(self.norm_sum_min)  # reached with s < 0
        pos = self.position_rad(self.norm_sum_max)  # reached with s > 0
        return (neg, pos) if self.sign < 0 else (pos, neg)


@dataclass(frozen=True)
class AutothrottleGains:
    """PI autothrottle on all engines (Assumption 1).

    throttle = throttle_trim + kp (V0 - V) + ki integral(V0 - V) dt
    + k_sin_gamma (sin gamma - sin gamma_trim), V in m/s, clipped to [0, 1].
    Units: kp 1/(m/s), ki 1/m, k_sin_gamma 1 (throttle per unit sin gamma).
    """

    kp: float
    ki: float
    k_sin_gamma: float = 0.0


@dataclass(frozen=True)
class Envelope:
    """A trial is stopped when it leaves this envelope (alpha absolute, rad; m; m/s).

    ``speed_band_mps`` (lo, hi), when given, is the speed band relative to the trimmed
    airspeed: speed_min_mps = VT + lo and speed_max_mps = VT + hi follow the condition
    (:meth:`at`)."""

    alpha_min_rad: float
    alpha_max_rad: float
    min_agl_m: float
    speed_min_mps: float
    speed_max_mps: float
    speed_band_mps: tuple[float, float] | None = None

    def at(self, VT_mps: float) -> "Envelope":
        """This envelope at trimmed airspeed ``VT_mps`` (m/s): a relative band moves, an absolute
        one stays."""
        if self.speed_band_mps is None:
            return self
        lo, hi = self.speed_band_mps
        return dataclasses.replace(self, speed_min_mps=max(0.0, VT_mps + lo), speed_max_mps=VT_mps + hi)


@dataclass(frozen=True)
class Bounds:
    """Assumption 3: a1 = Lbar_a in [a1_min, a1_max] (1/s), a3 = M_delta in [a3_min, a3_max] (1/s^2)."""

    a1_min: float
    a1_max: float
    a3_min: float
    a3_max: float


@dataclass(frozen=True)
class KeyOrigin:
    """Where each profile value came from: the profile file, or the scenario's overrides."""

    profile_source: str
    scenario_source: str | None = "<scenario>"
    overrides_key: str = "plant.overrides"
    #: dotted key paths present in the overrides (every level, e.g. "elevator", "elevator.sign")
    overridden: frozenset[str] = frozenset()

    def error(self, keys: str | list[str], message: str, fallback: str | None = None) -> ScenarioError:
        """A ScenarioError about ``keys``: the first overridden one, else ``fallback`` or the first."""
        keys = [keys] if isinstance(keys, str) else keys
        for k in keys:
            if k in self.overridden:
                return ScenarioError(f"{self.overrides_key}.{k}", message, self.scenario_source)
        return ScenarioError(fallback or keys[0], message, self.profile_source)


@dataclass(frozen=True)
class AircraftProfile:
    """A validated aircraft profile (see the module docstring); ``source`` is its file."""

    source: str
    model: str
    description: str
    flight: FlightCondition
    elevator: ElevatorMap
    autothrottle: AutothrottleGains
    envelope: Envelope
    #: Assumption 3's bounds, or None (needed only by a controller that uses them)
    bounds: Bounds | None
    #: JSBSim properties set after every reset, before the trim (e.g. fcs/fbw-override)
    properties: dict[str, float] = field(default_factory=dict)
    #: factors on named aerodynamic functions of the model (``CLalpha``: 1.1), for dispersion
    aero_scale: dict[str, float] = field(default_factory=dict)
    origin: KeyOrigin | None = None
    #: the user's own JSBSim aircraft folder (absolute), or None for the wheel's aircraft/<model>
    model_dir: str | None = None

    def model_file(self) -> pathlib.Path:
        """The JSBSim model file this profile flies."""
        return jsbsim_model_file(self.model, self.model_dir)

    def at_condition(self, VT_mps: float, altitude_ft: float) -> "AircraftProfile":
        """This profile trimmed at another airspeed (m/s) and altitude (ft), same gamma; a
        relative speed band follows (:meth:`Envelope.at`)."""
        flight = FlightCondition(float(VT_mps), float(altitude_ft), self.flight.gamma_deg)
        return dataclasses.replace(self, flight=flight, envelope=self.envelope.at(flight.VT_mps))

    def error(self, keys: str | list[str], message: str, fallback: str | None = None) -> ScenarioError:
        """A ScenarioError about profile key(s) ``keys``, blamed on the file they came from."""
        return (self.origin or KeyOrigin(self.source)).error(keys, message, fallback)

    def label(self) -> str:
        """The profile file, and the scenario when it overrides some keys (for messages)."""
        o = self.origin
        if o is None or not o.overridden:
            return self.source
        return f"{self.source} (with {o.overrides_key} from {o.scenario_source or 'the scenario'})"


# --------------------------------------------------------------------------- checks


def _number(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False) -> schema.Validator:
    """A finite real number in [lo, hi] (or (lo, hi] when lo_open)."""
    return schema.bounded(gt=lo if lo_open else None, ge=None if lo_open else lo, le=hi)


@schema.with_json({"enum": [-1, 1], "description": "nose-up deflection = sign * fcs/elevator-pos-rad"})
def _sign(path, v) -> int:
    if v not in (-1, 1) or isinstance(v, bool):
        schema.fail(path, f"must be -1 or 1, got {v!r}")
    return int(v)


@schema.with_json(
    {
        "type": ["string", "integer"],
        "pattern": "^[^./\\\\][^/\\\\]*$",
        "description": "a JSBSim model name: a folder under the jsbsim wheel's aircraft/",
    }
)
def _model_name(path, v) -> str:
    """A JSBSim model name: a folder name under aircraft/ (YAML reads ``737`` as a number: allowed)."""
    if isinstance(v, int) and not isinstance(v, bool):
        v = str(v)
    if not isinstance(v, str) or not v or any(c in v for c in "/\\") or v.startswith("."):
        schema.fail(path, f'must be the name of a JSBSim aircraft (e.g. "737"), got {v!r}')
    return v


@schema.with_json(
    {
        "type": "object",
        "additionalProperties": {"type": "number"},
        "description": "JSBSim property name -> number, set after every reset, before the trim",
    }
)
def _properties(path, v) -> dict[str, float]:
    if not isinstance(v, dict):
        schema.fail(path, f"must be a mapping of JSBSim property name to number, got {v!r}")
    out = {}
    for name, value in v.items():
        if not isinstance(name, str) or not name:
            schema.fail(path, f"property names must be strings, got {name!r}")
        world = next(
            (part for prefix, part in ATMOSPHERE_PROPERTIES if name.lower().startswith(prefix)), None
        )
        if world is not None:
            schema.fail(
                f"{path}.{name}",
                f"switches on JSBSim's {world} behind the tool's back (it would "
                "not be reported as a disturbance, nor seeded per trial, nor repeated): give it in "
                f"the scenario's disturbances block (disturbances.{world})",
            )
        out[name] = schema.number(f"{path}.{name}", value)
    return out


#: property prefixes (lower case) of JSBSim's own departures from a repeated world, and the
#: scenario's ``disturbances`` part that flies them: a profile may not set them raw
ATMOSPHERE_PROPERTIES = (
    ("atmosphere/turb", "turbulence"),
    ("atmosphere/turbulence/", "turbulence"),
    ("atmosphere/wind", "wind"),
    ("atmosphere/psiw", "wind"),
    ("atmosphere/gust", "gust"),
    ("atmosphere/randomseed", "turbulence"),
    ("simulation/randomseed", "turbulence"),
)


_POSITIVE = _number(0.0, lo_open=True)
_NON_NEGATIVE = _number(0.0)


@schema.with_json(
    {
        "type": "array",
        "items": {"type": "number"},
        "minItems": 2,
        "maxItems": 2,
        "description": "[low, high] with low <= 0 <= high",
    }
)
def _around_zero(path, v) -> tuple[float, float]:
    """[lo, hi] with lo <= 0 <= hi (a band about a value, or a clip about neutral)."""
    lo, hi = schema.interval(path, v)
    if not lo <= 0.0 <= hi:
        schema.fail(path, f"must be [low, high] with low <= 0 <= high, got {schema.show(v)}")
    return lo, hi


@schema.with_json(
    {
        "type": "string",
        "minLength": 1,
        "description": "a JSBSim aircraft folder holding <model>.xml, relative to the profile file",
    }
)
def _folder(path, v) -> str:
    """A folder's path (relative to the profile file), checked when the profile is loaded."""
    return schema.line(path, v)


@schema.with_json(
    {
        "type": "object",
        "additionalProperties": {"type": "number", "exclusiveMinimum": 0, "maximum": 100},
        "description": "aerodynamic function name (CLalpha) -> factor in (0, 100]",
    }
)
def _aero_scale(path, v) -> dict[str, float]:
    """Function name (``CLalpha`` or ``aero/coefficient/CLalpha``) -> factor in (0, 100]."""
    if not isinstance(v, dict):
        schema.fail(path, f"must be a mapping of aerodynamic function name to factor, got {v!r}")
    return {str(name): schema.number(f"{path}.{name}", f, gt=0.0, le=100.0) for name, f in v.items()}


#: the profile's schema (the scenario schema's toolkit, :mod:`ailc.core.schema`)
SCHEMA = schema.Section(
    {
        "model": _model_name,
        "model_dir": schema.optional(_folder),
        "description": schema.text,
        "flight_condition": schema.Section(
            {
                "VT_mps": _POSITIVE,
                "altitude_ft": _number(-1000.0, 100000.0),
                "gamma_deg": _number(-30.0, 30.0),
            }
        ),
        "properties": _properties,
        "aero_scale": _aero_scale,
        "elevator": schema.Section(
            {
                "sign": _sign,
                "rad_per_norm_neg": _POSITIVE,
                "rad_per_norm_pos": _POSITIVE,
                "norm_sum_min": _number(-10.0, 0.0),
                "norm_sum_max": _number(0.0, 10.0),
                "nose_up_limit_rad": _number(0.0, 1.5, lo_open=True),
                "nose_down_limit_rad": _number(0.0, 1.5, lo_open=True),
                "rate_limit_radps": schema.optional(_POSITIVE),
                "bias_rad": _number(-0.5, 0.5),
                "clip_rad": schema.optional(_around_zero),
                "lag_per_s": schema.optional(_POSITIVE),
                "hysteresis_rad": _number(0.0, 0.5),
            },
            defaults={"bias_rad": 0.0, "clip_rad": None, "lag_per_s": None, "hysteresis_rad": 0.0},
        ),
        "autothrottle": schema.Section(
            {
                "kp": _NON_NEGATIVE,
                "ki": _NON_NEGATIVE,
                "k_sin_gamma": _number(),
            },
            defaults={"k_sin_gamma": 0.0},
        ),
        "envelope": schema.Section(
            {
                "alpha_min_rad": _number(-1.5, 1.5),
                "alpha_max_rad": _number(-1.5, 1.5),
                "min_agl_m": _NON_NEGATIVE,
                "speed_min_mps": schema.optional(_NON_NEGATIVE),
                "speed_max_mps": schema.optional(_POSITIVE),
                "speed_band_mps": schema.optional(_around_zero),
            },
            defaults={"speed_min_mps": None, "speed_max_mps": None, "speed_band_mps": None},
        ),
        "bounds": schema.Section(
            {  # optional (default None): only a controller that uses them needs them
                "a1_min": _POSITIVE,
                "a1_max": _POSITIVE,
                "a3_min": _POSITIVE,
                "a3_max": _POSITIVE,
            }
        ),
    },
    defaults={"description": "", "properties": {}, "aero_scale": {}, "bounds": None, "model_dir": None},
)


def _merge(base: dict, overrides: dict) -> dict:
    """Deep-merge ``overrides`` onto ``base`` (mappings merge, everything else replaces)."""
    out = dict(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _speed_band(fc: dict, env: dict, fail: Callable[[list[str], str], None]) -> None:
    """The speed band: absolute (speed_min_mps and speed_max_mps) or relative
    (speed_band_mps, which then sets both); the condition inside it."""
    absolute = [k for k in ("speed_min_mps", "speed_max_mps") if env[k] is not None]
    if env["speed_band_mps"] is not None:
        if absolute:
            fail(
                [f"envelope.{absolute[0]}", "envelope.speed_band_mps"],
                "give either envelope.speed_band_mps (relative to flight_condition.VT_mps) or "
                "envelope.speed_min_mps and speed_max_mps (absolute), not both",
            )
        lo, hi = env["speed_band_mps"]
        if not lo < 0.0 < hi:
            fail(
                ["envelope.speed_band_mps"],
                f"must be [low, high] with low < 0 < high (m/s about "
                f"flight_condition.VT_mps), got [{lo:g}, {hi:g}]",
            )
        env["speed_min_mps"], env["speed_max_mps"] = max(0.0, fc["VT_mps"] + lo), fc["VT_mps"] + hi
        return
    if len(absolute) < 2:
        missing = "envelope.speed_max_mps" if absolute == ["speed_min_mps"] else "envelope.speed_min_mps"
        fail(
            [missing],
            "missing: give envelope.speed_min_mps and speed_max_mps (m/s, absolute), or "
            "envelope.speed_band_mps: [low, high] (m/s about flight_condition.VT_mps, e.g. [-50, 50])",
        )
    if not env["speed_min_mps"] < fc["VT_mps"] < env["speed_max_mps"]:
        fail(
            ["flight_condition.VT_mps", "envelope.speed_min_mps", "envelope.speed_max_mps"],
            f"{fc['VT_mps']:g} m/s is outside the envelope's speed band [envelope.speed_min_mps, "
            f"envelope.speed_max_mps] = [{env['speed_min_mps']:g}, {env['speed_max_mps']:g}] m/s; an "
            "absolute band does not follow the condition: move it with flight_condition.VT_mps, or "
            "give envelope.speed_band_mps: [low, high] (m/s about VT_mps) instead",
        )


def _cross_check(d: dict, fail: Callable[[list[str], str], None]) -> None:
    """Checks that involve several keys; ``fail(keys, message)`` blames the first key given.
    Fills in the absolute speed band from a relative one."""
    fc, el, env, b = d["flight_condition"], d["elevator"], d["envelope"], d["bounds"]
    if env["alpha_min_rad"] >= env["alpha_max_rad"]:
        fail(
            ["envelope.alpha_max_rad", "envelope.alpha_min_rad"],
            f"must be > envelope.alpha_min_rad ({env['alpha_min_rad']:g}), got {env['alpha_max_rad']:g}",
        )
    _speed_band(fc, env, fail)
    if fc["altitude_ft"] * FT <= env["min_agl_m"]:
        fail(
            ["flight_condition.altitude_ft", "envelope.min_agl_m"],
            f"{fc['altitude_ft']:g} ft is below the envelope's minimum height {env['min_agl_m']:g} m",
        )
    for lo, hi in (("a1_min", "a1_max"), ("a3_min", "a3_max")):
        if b is not None and b[lo] > b[hi]:
            fail([f"bounds.{hi}", f"bounds.{lo}"], f"must be >= bounds.{lo} ({b[lo]:g}), got {b[hi]:g}")
    emap = ElevatorMap(**el)
    for limit, reach in zip(("nose_up_limit_rad", "nose_down_limit_rad"), emap.reach_rad()):
        if el[limit] > reach + 1e-12:
            fail(
                [
                    f"elevator.{limit}",
                    "elevator.rad_per_norm_neg",
                    "elevator.rad_per_norm_pos",
                    "elevator.clip_rad",
                    "elevator.bias_rad",
                ],
                f"{el[limit]:g} rad is beyond what the elevator mapping reaches ({reach:g} rad)",
            )


def _paths(tree: dict, prefix: str = "") -> set[str]:
    """Dotted paths of every key in a nested mapping."""
    out = set()
    for key, value in tree.items():
        out.add(prefix + key)
        if isinstance(value, dict):
            out |= _paths(value, f"{prefix}{key}.")
    return out


# --------------------------------------------------------------------------- files


def jsbsim_model_file(model: str, model_dir: str | os.PathLike | None = None) -> pathlib.Path:
    """The model file of JSBSim aircraft ``model``: in ``model_dir`` (a user's aircraft folder),
    else in the data the jsbsim wheel ships."""
    if model_dir is not None:
        return pathlib.Path(model_dir) / f"{model}.xml"
    import jsbsim  # deferred (jsbsim): a profile with its own model folder is read without it

    return pathlib.Path(jsbsim.get_default_root_dir()) / "aircraft" / model / f"{model}.xml"


def _read_yaml(path: pathlib.Path, source: str) -> dict:
    try:
        data = read_yaml(path, "aircraft profile")
    except AILCError as err:  # it names the file already
        raise ScenarioError("", str(err).split(": ", 1)[-1], source) from None
    if not isinstance(data, dict):
        raise ScenarioError("", f"an aircraft profile must be a mapping, got {type(data).__name__}", source)
    return data


def load_profile(
    name: str,
    overrides: dict | None = None,
    *,
    source: str | None = "<scenario>",
    key: str = "plant.aircraft",
    base_dir: pathlib.Path | None = None,
) -> AircraftProfile:
    """Load and validate the profile ``name`` (a shipped name or a path, read from ``base_dir``:
    :func:`ailc.core.catalog.resolve`) with a scenario's ``overrides`` applied.

    ``source`` and ``key`` locate ``name`` in the scenario (for a missing file); errors in
    the profile are reported against the profile file, errors in ``overrides`` against
    ``source`` under ``plant.overrides.``. Checks that the JSBSim model exists, but does
    not load it.
    """
    path = resolve("aircraft", name, base_dir, key, source)
    prof_src = display(path)
    over_key = key.rsplit(".", 1)[0] + ".overrides"
    try:
        base = SCHEMA("", _read_yaml(path, prof_src))
    except ScenarioError as err:
        raise err.with_source(prof_src) from None
    try:
        over = {} if overrides is None else SCHEMA.partial(over_key, overrides)
    except ScenarioError as err:
        raise err.with_source(source) from None
    merged = _merge(base, over)
    origin = KeyOrigin(prof_src, source, over_key, frozenset(_paths(over)))

    def fail_cross(keys: list[str], msg: str) -> None:
        raise origin.error(keys, msg)

    _cross_check(merged, fail_cross)
    model, model_dir = merged["model"], merged["model_dir"]
    if model_dir is not None:  # relative to the file that gave it
        given = "model_dir" in origin.overridden
        folder = (pathlib.Path(base_dir or ".") if given else path.parent) / model_dir
        model_dir = os.path.abspath(folder)
        if not pathlib.Path(model_dir).is_dir():
            raise origin.error(
                "model_dir",
                f"no folder {display(pathlib.Path(model_dir))} (a JSBSim "
                "aircraft "
                f"folder holding {model}.xml; relative paths are read from the "
                f"{'scenario' if given else 'profile'}'s folder)",
            )
    file = jsbsim_model_file(model, model_dir)
    if not file.is_file():
        raise origin.error(
            ["model", "model_dir"] if model_dir else "model",
            f"JSBSim has no aircraft {model!r} (no {display(file) if model_dir else file})",
        )
    return AircraftProfile(
        source=prof_src,
        model=model,
        description=merged["description"],
        flight=FlightCondition(**merged["flight_condition"]),
        elevator=ElevatorMap(**merged["elevator"]),
        autothrottle=AutothrottleGains(**merged["autothrottle"]),
        envelope=Envelope(**merged["envelope"]),
        bounds=None if merged["bounds"] is None else Bounds(**merged["bounds"]),
        properties=merged["properties"],
        aero_scale=merged["aero_scale"],
        origin=origin,
        model_dir=model_dir,
    )
