"""Sweep files: a base scenario, a grid, a Monte Carlo, the pass criteria; validated, expanded
into cases.

A sweep file is YAML (validated like a scenario: an unknown key, a wrong type or an
out-of-range value is one line naming the file and the key path)::

    name: paper_tuned_assumption3
    base: ../paper_tuned.yaml          # a scenario file (read from this file's folder) or a shipped name
    trials: 100                        # optional: the base scenario's trials replaced
    grid:                              # axes: scenario key paths and their values; cases = product
      plant.params.M_delta: [0.5, 1.0, 1.36, 2.0]
    monte_carlo:                       # optional, combinable with a grid (every grid point x samples)
      samples: 20
      seed: 1
      keys:
        controller.c1: {uniform: [15, 30]}
        plant.params.M_q: {normal: [-0.02, 0.005]}
        reference.amplitude: {truncated_normal: [1.0, 0.2, 0.5, 1.5]}   # mean, std, low, high
        disturbances.gust.seed: {choice: [1, 2, 3]}
    pass: {rms_ratio: 0.1, max_ratio: 0.2, max_sat_steps: 0, max_abs_dV: 1.0}   # default: the learning bar
    keep: {worst: 3}                   # run folders kept: none (default), {worst: N} or all
    sensitivity: sobol                 # optional: the Monte Carlo by Saltelli's design, Sobol' indices

Monte Carlo draws of case sample i and key K come from ``SeedSequence(seed, spawn_key=(i,
crc32(K)))`` alone: adding samples or keys never changes the earlier draws. Every case's
scenario is validated before anything runs, so a bad value fails at once, naming the case.
"""

from __future__ import annotations

import copy
import itertools
import math
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ailc.batch.controllers import TYPE_KEY, CaseControllers, case_controllers
from ailc.batch.sensitivity import is_power_of_two, saltelli_values
from ailc.core import schema
from ailc.core.catalog import resolve
from ailc.core.errors import ScenarioError
from ailc.core.fileio import parse_yaml, read_user_text
from ailc.scenario.file import Scenario, folder_name, load_scenario

__all__ = [
    "Distribution",
    "PassCriteria",
    "SweepSpec",
    "Case",
    "load_sweep",
    "parse_sweep",
    "requirement_base",
    "MAX_CASES",
]

#: at most this many cases in one sweep (each is a whole campaign)
MAX_CASES = 100_000


@dataclass(frozen=True)
class Distribution:
    """A Monte Carlo distribution: ``uniform`` [low, high], ``normal`` [mean, std],
    ``truncated_normal`` [mean, std, low, high], or ``choice`` [values...]."""

    kind: str
    args: tuple

    def draw(self, rng: np.random.Generator):
        a = self.args
        if self.kind == "uniform":
            return float(rng.uniform(a[0], a[1]))
        if self.kind == "normal":
            return float(rng.normal(a[0], a[1]))
        if self.kind == "truncated_normal":
            mean, std, lo, hi = a
            import scipy.stats  # deferred (scipy): a sweep file is read without it

            return float(
                scipy.stats.truncnorm.ppf(
                    rng.uniform(), (lo - mean) / std, (hi - mean) / std, loc=mean, scale=std
                )
            )
        return copy.deepcopy(a[int(rng.integers(len(a)))])

    def text(self) -> str:
        return f"{self.kind}({', '.join(map(str, self.args))})"


@dataclass(frozen=True)
class PassCriteria:
    """What a case must meet; None fields are not asked. With no criteria given, the plant's
    learning bar (``bar``) decides."""

    rms_ratio: float | None = None  # last rms z1 / trial 1's <=
    max_ratio: float | None = None  # last max|z1| / trial 1's <=
    max_sat_steps: int | None = None  # saturated samples in the last trial <=
    max_abs_dV: float | None = None  # largest |V_T - trim| over the campaign <= (m/s)
    requirements: bool = False  # the base scenario's requirements hold (robustness >= 0)
    bar: bool = True

    def text(self) -> str:
        if self.bar:
            return "the plant's learning bar (as in every run report), nothing diverged"
        parts = ["nothing diverged"]
        if self.rms_ratio is not None:
            parts.append(f"last rms z1 <= {self.rms_ratio:g} x trial 1's")
        if self.max_ratio is not None:
            parts.append(f"last max|z1| <= {self.max_ratio:g} x trial 1's")
        if self.max_sat_steps is not None:
            parts.append(f"at most {self.max_sat_steps} saturated samples in the last trial")
        if self.max_abs_dV is not None:
            parts.append(f"|V_T - trim| <= {self.max_abs_dV:g} m/s in every trial")
        if self.requirements:
            parts.append("every requirement of the base scenario holds (its robustness >= 0)")
        return ", ".join(parts)


@dataclass(frozen=True)
class Case:
    """One case: its id (``c0001``), the values it sets (key path -> value), its scenario."""

    id: str
    values: dict
    scenario: Scenario = field(repr=False, compare=False)


@dataclass
class SweepSpec:
    """A validated sweep file."""

    name: str
    description: str
    source: str
    base: Scenario
    grid: dict[str, list]
    samples: int
    seed: int
    draws: dict[str, Distribution]
    criteria: PassCriteria
    keep: str | int  # "none", "all" or N (the N worst)
    raw: dict = field(default_factory=dict, repr=False)
    #: the sweep file's text as read (what a sweep folder's plan keeps)
    text: str = field(default="", repr=False)
    sensitivity: str = ""  # "sobol": the Monte Carlo drawn by Saltelli's design

    @property
    def keys(self) -> list[str]:
        """The varied key paths, grid axes first."""
        return list(self.grid) + [k for k in self.draws if k not in self.grid]

    def cases(self) -> list[Case]:
        """Every case, in a fixed order: grid points (last axis fastest) x Monte Carlo samples; with
        ``sensitivity: sobol``, Saltelli's design instead (:mod:`ailc.batch.sensitivity`). A case whose
        ``controller.type`` is varied flies that type's default design (:mod:`.controllers`)."""
        ctl = self._controllers()
        if self.sensitivity:
            draws = {k: (d.kind, d.args) for k, d in self.draws.items()}
            return [
                Case(f"c{i + 1:04d}", v, _case_scenario(self, f"c{i + 1:04d}", v, ctl))
                for i, v in enumerate(saltelli_values(draws, self.samples, self.seed))
            ]
        points = list(itertools.product(*self.grid.values())) if self.grid else [()]
        out: list[Case] = []
        for gi, point in enumerate(points):
            for s in range(max(1, self.samples)):
                values = dict(zip(self.grid, point))
                for key, dist in self.draws.items():
                    rng = np.random.default_rng(
                        np.random.SeedSequence(self.seed, spawn_key=(s, zlib.crc32(key.encode())))
                    )
                    values[key] = dist.draw(rng)
                cid = f"c{len(out) + 1:04d}"
                out.append(Case(cid, values, _case_scenario(self, cid, values, ctl)))
        return out

    def _controllers(self) -> CaseControllers | None:
        """Each type's section when ``controller.type`` is a grid axis or a Monte Carlo choice."""
        if TYPE_KEY in self.grid:
            return case_controllers(self.base, self.grid[TYPE_KEY], f"grid.{TYPE_KEY}", self.source)
        if TYPE_KEY in self.draws:
            d = self.draws[TYPE_KEY]
            key = f"monte_carlo.keys.{TYPE_KEY}"
            if d.kind != "choice":
                raise ScenarioError(key, f"must be a choice of controller types, got {d.text()}", self.source)
            return case_controllers(self.base, list(d.args), key, self.source)
        return None


def _case_scenario(spec: SweepSpec, cid: str, values: dict, ctl: CaseControllers | None = None) -> Scenario:
    try:
        return spec.base.with_overrides(values if ctl is None else ctl.overrides(values))
    except ScenarioError as err:
        raise ScenarioError(
            err.key,
            f"{err.message} (in case {cid}: "
            + ", ".join(f"{k} = {schema.show(v)}" for k, v in values.items())
            + ")",
            spec.source,
        ) from None


def _values(path, v) -> list:
    if not isinstance(v, list) or not v:
        schema.fail(path, f"must be a non-empty list of values, got {schema.show(v)}")
    return v


def _key_path(path, key) -> str:
    if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
        schema.fail(path, f"must be a scenario key path like plant.params.M_delta, got {schema.show(key)}")
    if key.split(".")[0] in ("name", "output", "trials", "description"):
        schema.fail(f"{path}.{key}", "is not a key a sweep varies (trials: use the sweep's trials key)")
    return key


_KEY_PATH = {"pattern": "^[^.]+(\\.[^.]+)*$", "description": "a scenario key path like plant.params.M_delta"}
_VALUES = {"type": "array", "minItems": 1}


@schema.with_json(
    {
        "type": "object",
        "propertyNames": _KEY_PATH,
        "additionalProperties": _VALUES,
        "description": "axes: scenario key paths and their values; cases = their product",
    }
)
def _grid(path, v) -> dict:
    if not isinstance(v, dict):
        schema.fail(path, f"must be a mapping of key path to a list of values, got {schema.show(v)}")
    return {_key_path(path, k): _values(f"{path}.{k}", x) for k, x in v.items()}


_DIST_ARGS = {"uniform": 2, "normal": 2, "truncated_normal": 4}


def _distribution_json() -> dict:
    """One of {uniform: [low, high]}, {normal: [mean, std]}, {truncated_normal: [...]}, {choice: [...]}."""

    def one(kind, n):
        args = {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n}
        return {
            "type": "object",
            "required": [kind],
            "additionalProperties": False,
            "properties": {kind: args},
        }

    return {
        "oneOf": [
            *(one(k, n) for k, n in _DIST_ARGS.items()),
            {
                "type": "object",
                "required": ["choice"],
                "additionalProperties": False,
                "properties": {"choice": _VALUES},
            },
        ]
    }


def _distribution(path, v) -> Distribution:
    if not isinstance(v, dict) or len(v) != 1:
        schema.fail(
            path,
            "must be one of {uniform: [low, high]}, {normal: [mean, std]}, "
            "{truncated_normal: [mean, std, low, high]}, {choice: [values]}; got " + schema.show(v),
        )
    ((kind, args),) = v.items()
    p = f"{path}.{kind}"
    if kind == "choice":
        return Distribution("choice", tuple(_values(p, args)))
    if kind not in _DIST_ARGS:
        schema.fail(p, f"unknown distribution (expected one of: {', '.join([*_DIST_ARGS, 'choice'])})")
    a = schema.number_list(p, args, length=_DIST_ARGS[kind])
    if kind == "uniform" and not a[0] < a[1]:
        schema.fail(p, f"must be [low, high] with low < high, got {schema.show(a)}")
    if kind != "uniform" and not a[1] > 0:
        schema.fail(f"{p}[1]", f"the standard deviation must be > 0, got {a[1]:g}")
    if kind == "truncated_normal" and not a[2] < a[3]:
        schema.fail(p, f"needs low < high, got {schema.show(a)}")
    return Distribution(kind, tuple(a))


_MC_KEYS = schema.Rule(
    schema.anything,
    lambda: {
        "type": "object",
        "minProperties": 1,
        "propertyNames": _KEY_PATH,
        "additionalProperties": _distribution_json(),
    },
)
_MC = schema.fields(
    {"samples": schema.whole(ge=1), "seed": schema.whole(ge=0), "keys": _MC_KEYS},
    required=("samples", "seed", "keys"),
)


@schema.with_json(_MC.json)
def _monte_carlo(path, v) -> dict:
    out = _MC(path, v)
    keys = out["keys"]
    if not isinstance(keys, dict) or not keys:
        schema.fail(
            f"{path}.keys", "must be a mapping of key path to a distribution, got " + schema.show(keys)
        )
    out["keys"] = {
        _key_path(f"{path}.keys", k): _distribution(f"{path}.keys.{k}", d) for k, d in keys.items()
    }
    return out


_WORST = schema.fields({"worst": schema.whole(ge=1)}, required=("worst",))


@schema.with_json(
    lambda: {
        "anyOf": [{"enum": ["none", "all"]}, schema.json_schema(_WORST)],
        "description": "run folders kept: none (default), {worst: N} or all",
    }
)
def _keep(path, v):
    if v in ("none", "all"):
        return v
    if isinstance(v, dict):
        return _WORST(path, v)["worst"]
    schema.fail(path, f"must be none, all or {{worst: N}}, got {schema.show(v)}")


_SPEC = {
    "name": folder_name,
    "description": schema.text,
    "base": schema.text,
    "trials": schema.whole(ge=1, limit="trials"),
    "grid": _grid,
    "monte_carlo": _monte_carlo,
    "pass": schema.fields(
        {
            "rms_ratio": schema.positive,
            "max_ratio": schema.positive,
            "max_sat_steps": schema.whole(ge=0),
            "max_abs_dV": schema.positive,
            "requirements": schema.boolean,
        },
        doc="what a case must meet (default: the plant's learning bar)",
    ),
    "keep": _keep,
    "sensitivity": schema.choice(("sobol",)),
}
#: the sweep file's keys (grid or monte_carlo, or both, checked in parse_sweep)
SCHEMA = schema.fields(_SPEC, required=("name", "base"))


def parse_sweep(raw: Any, source: str, base_dir: Path, trials: int | None = None) -> SweepSpec:
    """Validate a sweep mapping (``source`` names it in errors; ``base`` is read from
    ``base_dir``); ``trials`` (``--trials``) replaces the sweep's and the base's."""
    try:
        if not isinstance(raw, dict):
            schema.fail("", f"a sweep must be a mapping of keys, got {schema.show(raw)}")
        s = SCHEMA("", raw)
        if "grid" not in s and "monte_carlo" not in s:
            schema.fail("grid", "a sweep needs a grid, a monte_carlo, or both")
        mc = s.get("monte_carlo", {})
        both = set(s.get("grid", {})) & set(mc.get("keys", {}))
        if both:
            schema.fail(f"monte_carlo.keys.{sorted(both)[0]}", "is also a grid axis")
        _check_sensitivity(s)
    except ScenarioError as err:
        raise err.with_source(source) from None
    base_path = _base_path(s["base"], base_dir, source)
    base = load_scenario(base_path)
    n = trials if trials is not None else s.get("trials")
    if n is not None:
        base = base.with_overrides({"trials": n})
    crit = s.get("pass")
    criteria = PassCriteria(**crit, bar=False) if crit else PassCriteria()
    if criteria.requirements and not base.requirements:
        raise ScenarioError("pass.requirements", "the base scenario has no requirements block", source)
    spec = SweepSpec(
        name=s["name"],
        description=s.get("description", ""),
        source=source,
        base=base,
        grid=s.get("grid", {}),
        samples=mc.get("samples", 0),
        seed=mc.get("seed", 0),
        draws=mc.get("keys", {}),
        criteria=criteria,
        keep=s.get("keep", "none"),
        raw=copy.deepcopy(raw),
        sensitivity=s.get("sensitivity", ""),
    )
    _check_cases(spec)
    return spec


def _check_cases(spec: SweepSpec) -> None:
    """At most :data:`MAX_CASES` cases, the error naming the key that makes them too many (Saltelli's
    design flies samples x (keys + 2) cases)."""
    points = math.prod(len(v) for v in spec.grid.values())
    per = len(spec.draws) + 2 if spec.sensitivity else 1
    n = points * max(1, spec.samples) * per
    if n <= MAX_CASES:
        return
    why = f"more than the {MAX_CASES} cases one sweep may hold (each is a whole campaign); split the sweep"
    if spec.samples * per > MAX_CASES:
        key = "monte_carlo.samples"
        what = f"{spec.samples} samples" + (f" x ({len(spec.draws)} keys + 2)" if per > 1 else "")
    elif points > MAX_CASES or not spec.samples:
        key, what = "grid", f"{points} grid points"
    else:
        key, what = "monte_carlo.samples", f"{points} grid points x {spec.samples * per} samples = {n} cases"
    raise ScenarioError(key, f"{what} is {why}", spec.source)


def _check_sensitivity(s: dict) -> None:
    """``sensitivity: sobol`` needs a Monte Carlo of N = 2^m samples and no grid."""
    if "sensitivity" not in s:
        return
    if "grid" in s or "monte_carlo" not in s:
        schema.fail("sensitivity", "sobol needs a monte_carlo (its keys and distributions) and no grid")
    if not is_power_of_two(s["monte_carlo"]["samples"]):
        schema.fail(
            "monte_carlo.samples",
            "with sensitivity: sobol, a power of two >= 2 (Saltelli's design "
            f"flies samples x (keys + 2) cases), got {s['monte_carlo']['samples']}",
        )


def _base_path(name: str, base_dir: Path, source: str) -> Path:
    return Path(resolve("scenarios", name, base_dir, "base", source))


def requirement_base(s: dict, source: str, base_dir: Path, trials: int | None, needs: str) -> Scenario:
    """The base scenario of a falsification or probability file's mapping ``s`` (``base`` read
    from ``base_dir``), with the file's (or ``trials``') trials and requirements; refused when it
    has no requirements, saying why the file's kind ``needs`` one."""
    base = load_scenario(_base_path(s["base"], base_dir, source))
    overrides: dict[str, Any] = {}
    n = trials if trials is not None else s.get("trials")
    if n is not None:
        overrides["trials"] = n
    if "requirements" in s:
        overrides["requirements"] = s["requirements"]
    if overrides:
        try:
            base = base.with_overrides(overrides)
        except ScenarioError as err:
            raise (err.with_source(source) if err.key.startswith("requirements") else err) from None
    if not base.requirements:
        raise ScenarioError(
            "requirements",
            f"neither this file nor its base scenario has a requirements block: {needs}",
            source,
        )
    return base


def load_sweep(path: str | Path, trials: int | None = None) -> SweepSpec:
    """Read and validate a sweep file (errors name it and the key); its text is read once
    (:func:`~ailc.core.fileio.read_user_text`: size-capped) and kept in :attr:`SweepSpec.text`."""
    path = Path(path)
    text = read_user_text(path, "sweep")
    spec = parse_sweep(parse_yaml(text, path), str(path), path.parent.resolve(), trials)
    spec.text = text
    return spec
