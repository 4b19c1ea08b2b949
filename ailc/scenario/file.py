"""Scenario files: the top-level schema, validation and the resolved :class:`Scenario`.

Every key is checked. A bad value raises :class:`~ailc.core.errors.ScenarioError` whose text
names the file and the key path, e.g. ``scenarios/x.yaml: controller.c1: must be > 0, got -3``.
The ``plant`` section is validated by the plant class that ``plant.type`` names, the
``controller`` section by the controller class of ``controller.type`` (default ``ailc``),
both found in :mod:`ailc.core.registry`. The schema, with defaults, is documented in
``scenarios/README.md``.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ailc.core import schema, version
from ailc.core.errors import ScenarioError
from ailc.core.fileio import read_yaml
from ailc.core.registry import CONTROLLER_GROUP, PLANT_GROUP, controller_class, names, plant_class
from ailc.plants import disturbances as dist_mod
from ailc.plants.facts import Assumption3, PlantFacts
from ailc.scenario import reference as ref_mod
from ailc.scenario import requirements as req_mod
from ailc.scenario import timemode
from ailc.scenario.frozen import ReadOnly, freeze

__all__ = ["Scenario", "load_scenario", "parse_scenario", "DEFAULT_CONTROLLER", "folder_name"]

DEFAULT_CONTROLLER = "ailc"


@dataclass
class Scenario:
    """A validated scenario. ``data`` is the normalised mapping (what the run folder saves).

    ``plant`` is the validated plant section (its class validates it), ``controller`` the
    typed configuration of the controller of kind ``controller_type``.

    Read-only, so that every command flies and compares the scenario that was validated:
    ``data``, ``raw``, ``plant`` and ``keep`` are frozen (:mod:`ailc.scenario.frozen`), and setting
    an attribute but ``source`` (what the scenario is named by) raises
    :class:`~ailc.scenario.frozen.ReadOnly`; a changed scenario is :meth:`with_overrides`'s (validated
    again). ``copy.deepcopy(s.data)`` is a plain, changeable copy.
    """

    name: str
    description: str
    source: str
    plant_type: str
    plant: dict
    controller_type: str
    controller: Any
    reference: ref_mod.Reference
    reference_offset_initial: bool
    T: float
    dt: float
    trials: int
    keep: list[int]
    max_abs_u: float
    max_abs_x: tuple[float, float, float]
    output: str
    data: dict = field(repr=False)
    #: the departures from a perfectly repeated world that are on (:mod:`ailc.plants.disturbances`)
    disturbances: dist_mod.Disturbances = field(default_factory=dist_mod.Disturbances)
    #: the mapping as given (before normalisation), what :meth:`with_overrides` edits
    raw: dict = field(default_factory=dict, repr=False)
    #: the folder relative paths in the scenario are read from (its file's; None: the current folder)
    base_dir: Path | None = None
    #: ``time.mode``: "sampled" (the controller sampled every dt) or "continuous" (ailc.flying.continuous)
    time_mode: str = "sampled"
    #: solve_ivp's method and tolerances for the continuous mode (``time.solver``)
    solver: timemode.SolverSettings = field(default_factory=timemode.SolverSettings)
    #: the ``requirements`` block: named STL formulas (:mod:`ailc.scenario.requirements`); () when none
    requirements: tuple = ()

    def __post_init__(self) -> None:
        for name in ("data", "raw", "plant", "keep"):
            object.__setattr__(self, name, freeze(getattr(self, name)))
        object.__setattr__(self, "_sealed", True)

    def __setattr__(self, name: str, value: Any) -> None:
        if name != "source" and self.__dict__.get("_sealed"):
            raise ReadOnly(
                f"Scenario.{name} is read-only: a changed scenario is "
                "scenario.with_overrides({'dotted.key': value}) (validated again)"
            )
        object.__setattr__(self, name, value)

    def __deepcopy__(self, memo) -> "Scenario":
        return self  # (read-only: a copy is the same scenario)

    @property
    def n_samples(self) -> int:
        """Samples per trial, N = round(T/dt)."""
        return int(round(self.T / self.dt))

    def resume_parts(self) -> dict[str, str]:
        """Digests of what determines the result, but the number of trials (a campaign may be
        resumed with more): the scenario, what its plant reads besides it (a JSBSim plant: the
        resolved aircraft profile, the model files' content, JSBSim's version) and ailc's version."""
        data = {k: v for k, v in self.data.items() if k not in ("trials", "output")}
        plant = plant_class(self.plant_type).provenance(
            {k: v for k, v in self.plant.items() if k != "type"}, self.base_dir
        )
        return {"scenario": _sha(data), "plant": _sha(plant), "version": version.__version__}

    def resume_digest(self) -> str:
        """One digest of :meth:`resume_parts` (what a run folder's checkpoint records)."""
        return _sha(self.resume_parts())

    def with_overrides(self, overrides: dict[str, Any], drop: tuple[str, ...] = ()) -> "Scenario":
        """The scenario with dotted keys set (``{"plant.params.M_delta": 2.0}``) and ``drop``
        keys removed, validated again (errors name this scenario's file). The keys apply to
        the mapping as given, so that e.g. a new node count re-expands scalar gains."""
        data = copy.deepcopy(self.raw)
        for key, value in overrides.items():
            *parents, leaf = key.split(".")
            node = data
            for i, p in enumerate(parents):
                node = node.setdefault(p, {})
                if not isinstance(node, dict):
                    raise ScenarioError(
                        ".".join(parents[: i + 1]),
                        f"is not a mapping: cannot set {key}",
                        self.source or "<scenario>",
                    )
            node[leaf] = copy.deepcopy(value)
        for key in drop:
            *parents, leaf = key.split(".")
            node = data
            for p in parents:
                node = node.get(p, {})
            node.pop(leaf, None)
        out = parse_scenario(data, self.source or "<scenario>", self.base_dir)
        out.source = self.source
        return out

    def assumption3(self, facts: PlantFacts) -> Assumption3:
        """The Assumption-3 bounds in force: the controller's (``controller.bounds``), else the
        plant's (e.g. its aircraft profile's)."""
        return getattr(self.controller, "bounds", Assumption3()).or_else(facts.bounds)


def _sha(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()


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


def parse_scenario(raw: Any, source: str = "<scenario>", base_dir: Path | None = None) -> Scenario:
    """Validate a scenario mapping (as loaded from YAML); ``source`` names it in errors and
    relative paths in it are read from ``base_dir`` (None: the current folder)."""
    try:
        return _parse(raw, base_dir)
    except ScenarioError as err:
        # Errors inside another file (an aircraft profile) keep that file's name.
        raise (err.with_source(source) if err.source in (None, "<scenario>") else err) from None


@schema.with_json(
    {
        "type": "string",
        "minLength": 1,
        "pattern": "^[^./\\\\\\x00-\\x1f\\x7f][^/\\\\\\x00-\\x1f\\x7f]*$",
        "description": "a name a default output folder is made of (runs/<name>): one folder name, "
        "without / or \\, not starting with a dot",
    }
)
def folder_name(path, v) -> str:
    """A name that a default output folder is made of (``runs/<name>``, ``runs/sweep_<name>``):
    one folder name of at most 200 characters, without a path separator or a control character,
    not starting with a dot (so not ``..`` either) and not blank; the one rule for a scenario's,
    a sweep's and a falsification's ``name`` (:func:`ailc.commands.inputs.named_folder`)."""
    v = schema.line(path, v)
    why = (
        "holds a path separator (/ or \\)"
        if "/" in v or "\\" in v
        else "starts with a dot"
        if v.startswith(".")
        else "is blank at an end"
        if v != v.strip()
        else "is longer than 200 characters"
        if len(v) > 200
        else ""
    )
    if why:
        schema.fail(
            path,
            f"names a folder (runs/<name>), so it must be one folder name: it {why}; got {schema.show(v)}",
        )
    return v


@schema.with_json({"type": "array", "items": {"type": "integer", "minimum": 1}})
def _keep(path, v):
    if not isinstance(v, list):
        schema.fail(path, f"must be a list of trial numbers, got {schema.show(v)}")
    return [schema.integer(f"{path}[{i}]", k, ge=1) for i, k in enumerate(v)]


@schema.with_json(
    {
        "anyOf": [
            {"type": "number", "exclusiveMinimum": 0},
            {
                "type": "array",
                "items": {"type": "number", "exclusiveMinimum": 0},
                "minItems": 3,
                "maxItems": 3,
            },
        ]
    }
)
def _max_abs_state(path, v):
    if isinstance(v, list):
        return schema.number_list(path, v, length=3, gt=0)
    return [schema.positive(path, v)] * 3


def _registered(group: str, load, default: str | None) -> dict:
    """The JSON Schema of the plant or controller section: each registered class's own."""
    return schema.by_kind(
        "type", {n: schema.json_schema(load(n).config_schema()) for n in names(group)}, default
    )


_TOP = {
    "name": folder_name,
    "description": schema.text,
    # checked by the plant's class
    "plant": schema.Rule(schema.anything, lambda: _registered(PLANT_GROUP, plant_class, None)),
    "reference": schema.Rule(schema.anything, ref_mod.validate.json_schema),  # (keys per shape)
    "time": schema.fields(
        {
            "T": schema.positive,
            "dt": schema.positive,
            "mode": schema.choice(timemode.MODES),
            "solver": timemode.validate_solver,
        },
        required=("T", "dt"),
        doc="the trial: T and dt in s",
    ),
    # checked by the controller's class
    "controller": schema.Rule(
        schema.anything, lambda: _registered(CONTROLLER_GROUP, controller_class, DEFAULT_CONTROLLER)
    ),
    "trials": schema.whole(ge=1, limit="trials"),
    "traces": schema.fields({"keep": _keep}),
    "divergence": schema.fields({"max_abs_u": schema.positive, "max_abs_state": _max_abs_state}),
    "output": schema.line,
    # checked against the plant's inputs (ailc.plants.disturbances)
    "disturbances": schema.Rule(schema.anything, dist_mod.validate.json_schema),
    # checked against the signals the campaign has (ailc.scenario.requirements)
    "requirements": schema.Rule(schema.anything, req_mod.validate.json_schema),
}
#: the scenario file's top level (its sections checked further by their owners in _parse)
SCHEMA = schema.fields(_TOP, required=("name", "plant", "reference", "time", "controller", "trials"))


def _section(raw, key: str, default_type: str | None) -> tuple[str, dict]:
    """(type, the section without ``type``) of the ``plant`` or ``controller`` section."""
    if not isinstance(raw, dict):
        schema.fail(key, f"must be a mapping, got {schema.show(raw)}")
    if "type" not in raw and default_type is None:
        schema.fail(f"{key}.type", "is required (reduced or jsbsim)")
    kind = schema.text(f"{key}.type", raw.get("type", default_type))
    return kind, {k: v for k, v in raw.items() if k != "type"}


def _check_sizes(s: dict, plant: dict, n: int) -> None:
    """The bounds of :data:`ailc.core.schema.LIMITS` that involve several keys (n samples per trial)."""
    if isinstance(plant.get("substeps"), int):
        schema.at_most("plant.substeps", n * plant["substeps"], "rk4_steps")
    K = s["trials"]
    kept = len({1, K} | {k for k in s.get("traces", {}).get("keep", []) if k <= K})
    schema.at_most("traces.keep", kept * n, "kept_samples")


def _parse(raw: Any, base_dir: Path | None) -> Scenario:
    if not isinstance(raw, dict):
        schema.fail("", f"a scenario must be a mapping of keys, got {schema.show(raw)}")
    s = SCHEMA("", raw)
    s["reference"] = ref_mod.validate("reference", s["reference"], base_dir)
    reference, offset_initial = ref_mod.from_config(s["reference"])
    T, dt = s["time"]["T"], s["time"]["dt"]
    if dt > T:
        schema.fail("time.dt", f"must be <= time.T ({T:g} s), got {dt:g}")
    schema.at_most("time", T / dt, "samples")
    ptype, plant_raw = _section(s["plant"], "plant", None)
    pcls = plant_class(ptype)
    plant = {"type": ptype, **pcls.validate_config("plant", plant_raw, base_dir=base_dir)}
    _check_sizes(s, plant, int(round(T / dt)))
    if "disturbances" in s:
        s["disturbances"] = dist_mod.validate(
            "disturbances", s["disturbances"], ptype, pcls.disturbance_inputs
        )
    ctype, ctrl_raw = _section(s["controller"], "controller", DEFAULT_CONTROLLER)
    ccls = controller_class(ctype)
    ctrl = ccls.validate_config("controller", ctrl_raw)
    config = ccls.config_from(ctrl, T)
    if "type" in s["controller"]:
        ctrl = {"type": ctype, **ctrl}
    timemode.check_scenario(s["time"], pcls, ccls, config, dist_mod.from_config(s.get("disturbances")))
    div = s.get("divergence", {})
    data = _jsonable({**s, "plant": plant, "controller": ctrl})
    return Scenario(
        name=s["name"],
        description=s.get("description", ""),
        source="",
        plant_type=ptype,
        plant=plant,
        controller_type=ctype,
        controller=config,
        reference=reference,
        reference_offset_initial=offset_initial,
        T=T,
        dt=dt,
        trials=s["trials"],
        keep=sorted(set(s.get("traces", {}).get("keep", []))),
        max_abs_u=div.get("max_abs_u", 1e6),
        max_abs_x=tuple(div.get("max_abs_state", [10.0, 10.0, 100.0])),
        output=s.get("output", f"runs/{s['name']}"),
        data=data,
        raw=copy.deepcopy(raw),
        base_dir=base_dir,
        disturbances=dist_mod.from_config(s.get("disturbances")),
        time_mode=s["time"].get("mode", "sampled"),
        solver=timemode.SolverSettings(**s["time"].get("solver", {})),
        requirements=req_mod.from_scenario(s, pcls, ccls, dist_mod.from_config(s.get("disturbances"))),
    )


def load_scenario(path: str | Path, base_dir: Path | None = None) -> Scenario:
    """Read and validate a scenario YAML file; relative paths in it are read from its folder
    (or ``base_dir``: a run folder's copy names the original's). Raises AILCError / ScenarioError."""
    path = Path(path)
    source = str(path)
    raw = read_yaml(path, "scenario")
    scenario = parse_scenario(raw, source, Path(os.path.abspath(base_dir or path.parent)))
    scenario.source = source
    return scenario
