"""Scenario files: schema, validation and the resolved :class:`Scenario`.

Every key is checked. A bad value raises :class:`~ailc.errors.ScenarioError` whose text
names the file and the key path, e.g. ``scenarios/x.yaml: controller.c1: must be > 0, got -3``.
The schema, with defaults, is documented in ``scenarios/README.md``.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from .controller import ControllerConfig
from .errors import AILCError, ScenarioError
from .reference import SineReference

__all__ = ["Scenario", "load_scenario", "parse_scenario", "plant_class", "build_plant"]

PLANT_GROUP = "ailc.plants"


# --- small validators -------------------------------------------------------------------
# Each takes (value, key path) and returns the cleaned value or raises ScenarioError.

def _fail(path: str, msg: str):
    raise ScenarioError(path, msg)


def _show(v) -> str:
    return repr(v) if isinstance(v, str) else json.dumps(v) if isinstance(v, (list, dict)) else str(v)


def number(path, v, *, gt=None, ge=None, le=None, finite=True) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        _fail(path, f"must be a number, got {_show(v)}")
    v = float(v)
    if finite and not math.isfinite(v):
        _fail(path, f"must be finite, got {v}")
    if gt is not None and not v > gt:
        _fail(path, f"must be > {gt:g}, got {v:g}")
    if ge is not None and not v >= ge:
        _fail(path, f"must be >= {ge:g}, got {v:g}")
    if le is not None and not v <= le:
        _fail(path, f"must be <= {le:g}, got {v:g}")
    return v


def integer(path, v, *, ge=None) -> int:
    if isinstance(v, bool) or not (isinstance(v, int) or (isinstance(v, float) and v.is_integer())):
        _fail(path, f"must be an integer, got {_show(v)}")
    v = int(v)
    if ge is not None and v < ge:
        _fail(path, f"must be >= {ge}, got {v}")
    return v


def text(path, v) -> str:
    if not isinstance(v, str):
        _fail(path, f"must be a string, got {_show(v)}")
    return v


def _boolean(path, v) -> bool:
    if not isinstance(v, bool):
        _fail(path, f"must be true or false, got {_show(v)}")
    return v


def choice(options):
    def check(path, v):
        if v not in options:
            _fail(path, f"must be one of {', '.join(map(str, options))}; got {_show(v)}")
        return v
    return check


def number_list(path, v, *, length=None, **bounds) -> list[float]:
    if not isinstance(v, list):
        _fail(path, f"must be a list of numbers, got {_show(v)}")
    if length is not None and len(v) != length:
        _fail(path, f"must have {length} entries, got {len(v)}")
    return [number(f"{path}[{i}]", x, **bounds) for i, x in enumerate(v)]


def interval(path, v) -> tuple[float, float]:
    lo, hi = number_list(path, v, length=2)
    if not lo < hi:
        _fail(path, f"must be [low, high] with low < high, got {_show(v)}")
    return lo, hi


def mapping(path, v, spec: dict[str, Callable], required=()) -> dict:
    """Check a mapping against ``spec`` (key -> validator(path, value)); unknown keys fail."""
    if v is None:
        v = {}
    if not isinstance(v, dict):
        _fail(path, f"must be a mapping, got {_show(v)}")
    out = {}
    for key in v:
        if key not in spec:
            where = f"{path}.{key}" if path else str(key)
            _fail(where, f"unknown key (expected one of: {', '.join(spec)})")
    for key in required:
        if key not in v:
            _fail(f"{path}.{key}" if path else key, "is required")
    for key, check in spec.items():
        if key in v:
            out[key] = check(f"{path}.{key}" if path else key, v[key])
    return out


def vector(nodes):
    """A scalar (every node) or a list of ``nodes`` numbers."""
    def check(path, v):
        if isinstance(v, list):
            return np.array(number_list(path, v, length=nodes))
        return np.full(nodes, number(path, v))
    return check


def gamma_diag(nodes):
    """A positive-definite diagonal Gamma: a scalar, a diagonal (list) or a diagonal matrix."""
    def check(path, v):
        if isinstance(v, list) and v and all(isinstance(r, list) for r in v):
            m = np.array([number_list(f"{path}[{i}]", r, length=len(v)) for i, r in enumerate(v)])
            if m.shape != (nodes, nodes):
                _fail(path, f"must be {nodes}x{nodes}, got {m.shape[0]}x{m.shape[1]}")
            if np.any(m - np.diag(np.diag(m))):
                _fail(path, "must be diagonal (the adaptive laws use a diagonal Gamma, as the paper's are)")
            d = np.diag(m)
        elif isinstance(v, list):
            d = np.array(number_list(path, v, length=nodes))
        else:
            d = np.full(nodes, number(path, v))
        if np.any(d <= 0):
            _fail(path, f"must be positive definite (every diagonal entry > 0), got {_show(d.tolist())}")
        return d
    return check


# --- the scenario -----------------------------------------------------------------------

@dataclass
class Scenario:
    """A validated scenario. ``data`` is the normalised mapping (what the run folder saves)."""

    name: str
    description: str
    source: str
    plant_type: str
    plant: dict
    reference: SineReference
    reference_offset_initial: bool
    T: float
    dt: float
    controller: ControllerConfig
    trials: int
    keep: list[int]
    max_abs_u: float
    max_abs_x: tuple[float, float, float]
    output: str
    data: dict = field(repr=False)
    #: project P1_hat, P2_hat on [1/a1_max, 1/a1_min] and [1/a3_max, 1/a3_min] (Assumption 3;
    #: the bounds from controller.bounds, else from the plant, e.g. the aircraft profile)
    P_from_assumption3: bool = False
    bounds: dict = field(default_factory=dict)   # Assumption 3: a1_min, a1_max, a3_min, a3_max

    @property
    def n_samples(self) -> int:
        """Samples per trial, N = round(T/dt)."""
        return int(round(self.T / self.dt))

    def resume_digest(self) -> str:
        """Digest of everything but the number of trials: a campaign may be resumed with more."""
        data = {k: v for k, v in self.data.items() if k not in ("trials", "output")}
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()

    def with_trials(self, trials: int) -> "Scenario":
        data = dict(self.data, trials=trials)
        out = parse_scenario(data, self.source)
        out.source = self.source
        return out


def _uncertainty_terms(path, v):
    if not isinstance(v, list):
        _fail(path, f"must be a list of terms like {{amp: 0.01, sin: 2.0}}, got {_show(v)}")
    return [mapping(f"{path}[{i}]", t, {"amp": number, "sin": number, "cos": number}, required=("amp",))
            for i, t in enumerate(v)]


REDUCED_PARAMS = ("Lbar_a", "Lbar_0", "M_alpha", "M_q", "M_delta", "M_0", "VT", "g")


def _reduced_plant(path, v) -> dict:
    spec = {
        "type": text,
        "params": lambda p, x: mapping(p, x, {
            "Lbar_a": lambda q, y: number(q, y, gt=0), "Lbar_0": number, "M_alpha": number, "M_q": number,
            "M_delta": lambda q, y: number(q, y, gt=0), "M_0": number,
            "VT": lambda q, y: number(q, y, gt=0), "g": lambda q, y: number(q, y, gt=0),
        }, required=("Lbar_a", "Lbar_0", "M_alpha", "M_q", "M_delta", "VT", "g")),
        "uncertainty": lambda p, x: mapping(p, x, {k: _uncertainty_terms for k in ("Delta1", "Delta2", "Delta3")}),
        "substeps": lambda p, x: integer(p, x, ge=1),
        "initial_state": lambda p, x: number_list(p, x, length=3),
    }
    out = mapping(path, v, spec, required=("params",))
    out["params"].setdefault("M_0", 0.0)
    unc = out.get("uncertainty", {})
    out["uncertainty"] = {k: unc.get(k, []) for k in ("Delta1", "Delta2", "Delta3")}
    out.setdefault("substeps", 1)
    out.setdefault("initial_state", [0.0, 0.0, 0.0])
    return out


def plant_class(name: str):
    """The Plant class registered under ``name`` in the ``ailc.plants`` entry-point group."""
    eps = {ep.name: ep for ep in entry_points(group=PLANT_GROUP)}
    if name not in eps:
        raise ScenarioError("plant.type", f"unknown plant {name!r} (installed: {', '.join(sorted(eps)) or 'none'})")
    try:
        return eps[name].load()
    except ImportError as err:   # e.g. jsbsim missing
        raise ScenarioError("plant.type", f"plant {name!r} cannot be loaded: {err}") from None


def _controller(path, v, nodes_default=9) -> dict:
    if not isinstance(v, dict):
        _fail(path, f"must be a mapping, got {_show(v)}")
    rbf_raw = v.get("rbf") or {}
    nodes = integer(f"{path}.rbf.nodes", rbf_raw.get("nodes", nodes_default), ge=1) if isinstance(rbf_raw, dict) else nodes_default
    pos = lambda p, x: number(p, x, gt=0)
    nonneg = lambda p, x: number(p, x, ge=0)
    dim = lambda p, x: mapping(p, x, {"range": interval, "width": pos})
    spec = {
        "c1": pos, "c2": pos, "c3": pos,
        "G1": gamma_diag(nodes), "G2": pos, "G3": pos, "G4": gamma_diag(nodes), "G5": pos,
        "G6": gamma_diag(nodes), "G7": pos, "G8": pos,
        "rbf": lambda p, x: mapping(p, x, {
            "nodes": lambda q, y: integer(q, y, ge=1), "range": interval, "width": pos,
            "gamma": dim, "alpha": dim, "q": dim, "time": dim}),
        "initial": lambda p, x: mapping(p, x, {
            "w1": vector(nodes), "w2": vector(nodes), "w3": vector(nodes),
            "S1": nonneg, "S2": nonneg, "S3": nonneg, "P1": number, "P2": number}),
        "delta_k": lambda p, x: mapping(p, x, {
            "a": pos, "l": lambda q, y: integer(q, y, ge=2), "floor": nonneg}, required=("a", "l")),
        "p_law_sign": choice(("lyapunov", "as_printed")),
        "derivative": lambda p, x: mapping(p, x, {"method": choice(("filter", "difference")), "tau": pos}),
        "bounds": lambda p, x: mapping(p, x, {k: pos for k in ("a1_min", "a1_max", "a3_min", "a3_max")}),
        "projection": lambda p, x: mapping(p, x, {
            "P1": interval, "P2": interval, "P_from_assumption3": _boolean,
            "S_max": lambda q, y: number_list(q, y, length=3, gt=0)}),
    }
    return mapping(path, v, spec, required=("c1", "c2", "c3", "G1", "G2", "G3", "G4", "G5", "G6", "G7", "G8", "delta_k"))


def _controller_config(c: dict, T: float) -> ControllerConfig:
    rbf = c.get("rbf", {})
    nodes = rbf.get("nodes", 9)
    base_range = rbf.get("range", (-1.0, 1.0))
    base_width = rbf.get("width", 5.3)
    ranges, widths = {}, {}
    for name in ("gamma", "alpha", "q"):
        d = rbf.get(name, {})
        ranges[name], widths[name] = d.get("range", base_range), d.get("width", base_width)
    time_input = "time" in rbf
    if time_input:
        ranges["time"] = rbf["time"].get("range", (0.0, T))
        widths["time"] = rbf["time"].get("width", T / max(nodes - 1, 1))
    init = c.get("initial", {})
    zeros = np.zeros(nodes)
    dk = c["delta_k"]
    der = c.get("derivative", {})
    proj = c.get("projection", {})
    if proj.get("P_from_assumption3") and ("P1" in proj or "P2" in proj):
        _fail("controller.projection.P_from_assumption3", "give either P1/P2 boxes or P_from_assumption3, not both")
    return ControllerConfig(
        c1=c["c1"], c2=c["c2"], c3=c["c3"],
        G1=c["G1"], G2=c["G2"], G3=c["G3"], G4=c["G4"], G5=c["G5"], G6=c["G6"], G7=c["G7"], G8=c["G8"],
        nodes=nodes, ranges=ranges, widths=widths, time_input=time_input,
        w1_0=init.get("w1", zeros), w2_0=init.get("w2", zeros), w3_0=init.get("w3", zeros),
        S_0=tuple(init.get(k, 0.1) for k in ("S1", "S2", "S3")),
        P_0=tuple(init.get(k, 0.01) for k in ("P1", "P2")),
        delta_a=dk["a"], delta_l=dk["l"], delta_floor=dk.get("floor", 0.0),
        p_sign=c.get("p_law_sign", "lyapunov"),
        derivative=der.get("method", "filter"), tau=der.get("tau", 0.01),
        P1_bounds=proj.get("P1"), P2_bounds=proj.get("P2"),
        S_max=tuple(proj["S_max"]) if "S_max" in proj else None,
    )


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, tuple):
        return list(v)
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_jsonable(x) for x in v]
    return v


def parse_scenario(raw: Any, source: str = "<scenario>") -> Scenario:
    """Validate a scenario mapping (as loaded from YAML); ``source`` names it in errors."""
    try:
        return _parse(raw)
    except ScenarioError as err:
        # Errors inside another file (an aircraft profile) keep that file's name.
        raise (err.with_source(source) if err.source in (None, "<scenario>") else err) from None


def _parse(raw: Any) -> Scenario:
    if not isinstance(raw, dict):
        _fail("", f"a scenario must be a mapping of keys, got {_show(raw)}")
    top = {
        "name": text, "description": text,
        "plant": lambda p, v: v,            # checked below, by plant type
        "reference": lambda p, v: mapping(p, v, {
            "amplitude": number, "omega": lambda q, y: number(q, y, gt=0), "period": lambda q, y: number(q, y, gt=0),
            "phase": number, "offset": lambda q, y: y if y == "initial" else number(q, y),
            "ramp_tau": lambda q, y: number(q, y, ge=0)}),
        "time": lambda p, v: mapping(p, v, {"T": lambda q, y: number(q, y, gt=0), "dt": lambda q, y: number(q, y, gt=0)},
                                     required=("T", "dt")),
        "controller": lambda p, v: v,       # checked below (node count first)
        "trials": lambda p, v: integer(p, v, ge=1),
        "traces": lambda p, v: mapping(p, v, {"keep": lambda q, y: [integer(f"{q}[{i}]", k, ge=1) for i, k in enumerate(y)]
                                             if isinstance(y, list) else _fail(q, f"must be a list of trial numbers, got {_show(y)}")}),
        "divergence": lambda p, v: mapping(p, v, {
            "max_abs_u": lambda q, y: number(q, y, gt=0),
            "max_abs_state": lambda q, y: number_list(q, y, length=3, gt=0) if isinstance(y, list) else [number(q, y, gt=0)] * 3}),
        "output": text,
    }
    s = mapping("", raw, top, required=("name", "plant", "reference", "time", "controller", "trials"))
    T, dt = s["time"]["T"], s["time"]["dt"]
    if dt > T:
        _fail("time.dt", f"must be <= time.T ({T:g} s), got {dt:g}")

    plant_raw = s["plant"]
    if not isinstance(plant_raw, dict) or "type" not in plant_raw:
        _fail("plant.type" if isinstance(plant_raw, dict) else "plant", "is required (reduced or jsbsim)")
    ptype = text("plant.type", plant_raw["type"])
    if ptype == "reduced":
        plant = _reduced_plant("plant", plant_raw)
    else:
        cls = plant_class(ptype)
        plant = {k: v for k, v in plant_raw.items()}
        cls.validate_config({k: v for k, v in plant.items() if k != "type"}, source=None)

    ref = s["reference"]
    if "omega" in ref and "period" in ref:
        _fail("reference.period", "give either reference.omega or reference.period, not both")
    omega = ref.get("omega", 2 * math.pi / ref["period"] if "period" in ref else 1.0)
    offset = ref.get("offset", 0.0)
    reference = SineReference(amplitude=ref.get("amplitude", 1.0), omega=omega, phase=ref.get("phase", 0.0),
                              offset=0.0 if offset == "initial" else offset, ramp_tau=ref.get("ramp_tau", 0.0))

    ctrl = _controller("controller", s["controller"])
    cfg = _controller_config(ctrl, T)
    trials = s["trials"]
    div = s.get("divergence", {})
    data = _jsonable({**s, "plant": plant, "controller": ctrl})
    return Scenario(
        name=s["name"], description=s.get("description", ""), source="", plant_type=ptype, plant=plant,
        reference=reference, reference_offset_initial=offset == "initial", T=T, dt=dt, controller=cfg,
        trials=trials, keep=sorted(set(s.get("traces", {}).get("keep", []))),
        max_abs_u=div.get("max_abs_u", 1e6), max_abs_x=tuple(div.get("max_abs_state", [10.0, 10.0, 100.0])),
        output=s.get("output", f"runs/{s['name']}"), data=data, bounds=ctrl.get("bounds", {}),
        P_from_assumption3=ctrl.get("projection", {}).get("P_from_assumption3", False),
    )


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file. Raises AILCError / ScenarioError."""
    path = Path(path)
    source = str(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise AILCError(f"{source}: no such scenario file") from None
    except IsADirectoryError:
        raise AILCError(f"{source}: is a folder, not a scenario file") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise AILCError(f"{source}: not valid YAML{where}: {getattr(err, 'problem', err)}") from None
    scenario = parse_scenario(raw, source)
    scenario.source = source
    return scenario


def build_plant(scenario: Scenario, run_dir: Path | None):
    """Instantiate the scenario's plant (may raise AILCError, e.g. a JSBSim trim failure)."""
    cfg = {k: v for k, v in scenario.plant.items() if k != "type"}
    cls = plant_class(scenario.plant_type)
    return cls.from_config(cfg, dt=scenario.dt, T=scenario.T, run_dir=run_dir, source=scenario.source or "<scenario>")
