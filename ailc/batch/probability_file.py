"""Probability files: a falsification file whose keys follow distributions, validated like a
scenario (one line naming the file and the key)::

    name: paper_tuned_pf
    base: ../paper_tuned.yaml          # a scenario file (read from this file's folder) or a shipped name
    trials: 8                          # optional: the base scenario's trials replaced
    requirements: {...}                # optional: the base scenario's requirements block replaced
    keys:                              # the inputs: scenario key paths and their distributions
      plant.params.M_delta: {normal: [1.36, 0.1]}                 # mean, sd
      plant.params.Lbar_a: {lognormal: [-0.3, 0.1]}               # mean and sd of ln x
      controller.c1: {uniform: [20, 30]}                          # low, high
      reference.amplitude: {truncated_normal: [0.05, 0.01, 0.03, 0.07]}  # mean, sd, low, high
    correlation: [[1, 0.3, 0, 0], ...] # optional: the inputs' normal scores' correlation (keys' order)
    method: form_is                    # subset, form_is (default) or monte_carlo
    budget: 2000                       # the most campaigns (--budget replaces it)
    seed: 1
    batch: 100                         # campaigns flown together (OpenTURNS' block size)
    level_samples: 500                 # subset simulation: campaigns per level (default budget / 4)
    target_cov: 0.1                    # form_is, monte_carlo: stop at this c.o.v. (0: spend the budget)
    form_calls: 100                    # form_is: the most campaigns FORM's search spends

The estimate is :mod:`ailc.batch.reliability`'s; the requirements are the scenario's
(:mod:`ailc.scenario.requirements`): a case fails when its robustness is below 0.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ailc.batch.cases import requirement_base
from ailc.batch.reliability import MARGINALS, METHODS, P0, Marginal, Settings, joint
from ailc.core import schema
from ailc.core.errors import AILCError, ScenarioError
from ailc.core.fileio import read_yaml
from ailc.scenario.file import Scenario, folder_name

__all__ = ["Input", "ProbabilitySpec", "load_probability", "parse_probability", "SCHEMA", "MAX_BUDGET"]

#: at most this many campaigns in one estimate
MAX_BUDGET = 1_000_000
#: the method a file that names none flies (the one that meets benchmarks/probability.py's targets)
DEFAULT_METHOD = "form_is"


@dataclass(frozen=True)
class Input:
    """One uncertain key and its distribution."""

    key: str
    marginal: Marginal

    def text(self) -> str:
        return self.marginal.text()


@dataclass(frozen=True)
class ProbabilitySpec:
    """A validated probability file: the base scenario (its requirements the failure's definition),
    the inputs, their ``correlation`` (None: independent), the ``method`` and its settings."""

    name: str
    description: str
    source: str
    base: Scenario
    inputs: tuple[Input, ...]
    correlation: tuple[tuple[float, ...], ...] | None
    method: str
    settings: Settings
    raw: dict = field(default_factory=dict, repr=False)

    @property
    def keys(self) -> list[str]:
        return [i.key for i in self.inputs]

    @property
    def budget(self) -> int:
        return self.settings.budget

    def values(self, x) -> dict[str, Any]:
        """The key values at point ``x`` (one number per input, in its units)."""
        return {i.key: float(v) for i, v in zip(self.inputs, x)}

    def distribution(self):
        """The inputs' joint distribution (OpenTURNS)."""
        return joint(
            [i.marginal for i in self.inputs],
            None if self.correlation is None else [list(r) for r in self.correlation],
        )


def _marginal(path: str, v) -> Marginal:
    kinds = ", ".join(f"{{{k}: [{', '.join(a)}]}}" for k, a in MARGINALS.items())
    if not isinstance(v, dict) or len(v) != 1 or next(iter(v)) not in MARGINALS:
        schema.fail(path, f"must be one of {kinds}, got {schema.show(v)}")
    ((kind, args),) = v.items()
    names = MARGINALS[kind]
    a = schema.number_list(f"{path}.{kind}", args, length=len(names))
    if kind in ("normal", "lognormal", "truncated_normal") and not a[1] > 0:
        schema.fail(f"{path}.{kind}", f"{names[1]} must be > 0, got {schema.show(args)}")
    lo, hi = (a[0], a[1]) if kind == "uniform" else (a[2], a[3]) if kind == "truncated_normal" else (0, 1)
    if not lo < hi:
        schema.fail(f"{path}.{kind}", f"must have low < high, got {schema.show(args)}")
    return Marginal(kind, tuple(a))


_MARGINAL_JSON = {
    "oneOf": [
        {
            "type": "object",
            "required": [k],
            "additionalProperties": False,
            "properties": {
                k: {
                    "type": "array",
                    "items": {"type": "number"},
                    "minItems": len(a),
                    "maxItems": len(a),
                    "description": ", ".join(a),
                }
            },
        }
        for k, a in MARGINALS.items()
    ]
}


@schema.with_json(
    {
        "type": "object",
        "minProperties": 1,
        "additionalProperties": _MARGINAL_JSON,
        "description": "the inputs: scenario key paths and their distributions",
    }
)
def _keys(path, v) -> list[Input]:
    if not isinstance(v, dict) or not v:
        schema.fail(path, f"must be a mapping of key path to a distribution, got {schema.show(v)}")
    out = []
    for k, d in v.items():
        if not isinstance(k, str) or not k or any(not p for p in k.split(".")):
            schema.fail(path, f"must be a scenario key path like plant.params.M_delta, got {schema.show(k)}")
        if k.split(".")[0] in ("name", "output", "trials", "description", "requirements"):
            schema.fail(f"{path}.{k}", "is not a key a probability varies")
        out.append(Input(k, _marginal(f"{path}.{k}", d)))
    return out


@schema.with_json(
    {
        "type": "array",
        "items": {"type": "array", "items": {"type": "number", "minimum": -1, "maximum": 1}},
        "description": "the correlation matrix of the inputs' normal scores, in the keys' order "
        "(a Gaussian copula; for normal inputs their correlation)",
    }
)
def _correlation(path, v) -> tuple[tuple[float, ...], ...]:
    if not isinstance(v, list) or not all(isinstance(r, list) for r in v):
        schema.fail(path, f"must be a square matrix (a list of rows), got {schema.show(v)}")
    rows = tuple(tuple(schema.number_list(f"{path}[{i}]", r, length=len(v))) for i, r in enumerate(v))
    for i, r in enumerate(rows):
        if r[i] != 1.0:
            schema.fail(f"{path}[{i}][{i}]", f"a diagonal entry must be 1, got {r[i]:g}")
        for j, x in enumerate(r):
            if x != rows[j][i] or not -1.0 < x <= 1.0 or (i != j and x == 1.0):
                schema.fail(f"{path}[{i}][{j}]", f"must equal [{j}][{i}] and lie in (-1, 1), got {x:g}")
    return rows


_SPEC = {
    "name": folder_name,
    "description": schema.text,
    "base": schema.text,
    "trials": schema.whole(ge=1),
    "requirements": schema.Rule(
        schema.anything,
        {"type": "object", "description": "replaces the base scenario's requirements block (same keys)"},
    ),
    "keys": _keys,
    "correlation": _correlation,
    "method": schema.choice(METHODS),
    "budget": schema.whole(ge=1),
    "seed": schema.whole(ge=0),
    "batch": schema.whole(ge=1),
    "level_samples": schema.whole(ge=10),
    "target_cov": schema.bounded(ge=0.0),
    "form_calls": schema.whole(ge=4),
}
#: the probability file's keys
SCHEMA = schema.fields(_SPEC, required=("name", "base", "keys"))


def _base(s: dict, source: str, base_dir: Path, trials: int | None) -> Scenario:
    """The base scenario with the file's (or ``trials``') trials and requirements."""
    return requirement_base(s, source, base_dir, trials, "a probability of violation needs one")


def _settings(s: dict, source: str, budget: int | None) -> Settings:
    b = budget if budget is not None else s.get("budget", 2000)
    if b > MAX_BUDGET:
        raise ScenarioError(
            "budget", f"{b} campaigns is more than the {MAX_BUDGET} one estimate may fly", source
        )
    batch = min(s.get("batch", 100), b)
    least = -(-round(1 / P0) // batch) * batch  # the fewest a level may hold: 1 / P0, in whole batches
    level = s.get("level_samples", max(least, (b // 4) // batch * batch))
    if s.get("method", DEFAULT_METHOD) == "subset" and (level % batch or level * P0 < 1):
        raise ScenarioError(
            "level_samples",
            f"must be a multiple of batch ({batch}) and >= {round(1 / P0)}, got {level}",
            source,
        )
    return Settings(
        budget=b,
        seed=s.get("seed", 0),
        batch=batch,
        level_samples=level,
        target_cov=s.get("target_cov", 0.1),
        form_calls=min(s.get("form_calls", 100), max(4, b // 4)),  # FORM: at most a quarter of the budget
    )


def parse_probability(
    raw: Any, source: str, base_dir: Path, *, trials: int | None = None, budget: int | None = None
) -> ProbabilitySpec:
    """Validate a probability mapping (``source`` names it in errors; ``base`` is read from
    ``base_dir``); ``trials`` and ``budget`` (the command's options) replace the file's."""
    try:
        if not isinstance(raw, dict):
            schema.fail("", f"a probability file must be a mapping of keys, got {schema.show(raw)}")
        s = SCHEMA("", raw)
    except ScenarioError as err:
        raise err.with_source(source) from None
    inputs = tuple(s["keys"])
    corr = s.get("correlation")
    if corr is not None and len(corr) != len(inputs):
        raise ScenarioError(
            "correlation",
            f"must be {len(inputs)} x {len(inputs)} (one row per key), got {len(corr)} rows",
            source,
        )
    spec = ProbabilitySpec(
        name=s["name"],
        description=s.get("description", ""),
        source=source,
        base=_base(s, source, base_dir, trials),
        inputs=inputs,
        correlation=corr,
        method=s.get("method", DEFAULT_METHOD),
        settings=_settings(s, source, budget),
        raw=copy.deepcopy(raw),
    )
    try:
        dist = spec.distribution()
    except AILCError as err:
        raise ScenarioError("correlation", str(err).partition(": ")[2], source) from None
    _check_case(spec, list(dist.getMean()))
    return spec


def _check_case(spec: ProbabilitySpec, x) -> None:
    """The scenario at the inputs' mean is valid (every key exists and takes a number)."""
    values = spec.values(x)
    try:
        spec.base.with_overrides(values)
    except ScenarioError as err:
        raise ScenarioError(
            err.key,
            f"{err.message} (at the mean: "
            + ", ".join(f"{k} = {schema.show(v)}" for k, v in values.items())
            + ")",
            spec.source,
        ) from None


def load_probability(path: str | Path, **kw) -> ProbabilitySpec:
    """Read and validate a probability file (errors name it and the key)."""
    path = Path(path)
    raw = read_yaml(path, "probability")
    return parse_probability(raw, str(path), path.parent.resolve(), **kw)
