"""Falsification files: a base scenario, the uncertain keys and their box, the requirements,
the optimiser and the budget; validated like a scenario (one line naming the file and key)::

    name: paper_tuned_assumption3
    base: ../paper_tuned.yaml          # a scenario file (read from this file's folder) or a shipped name
    trials: 60                         # optional: the base scenario's trials replaced
    requirements: {...}                # optional: the base scenario's requirements block replaced
    keys:                              # the uncertainty box: the same key paths as a sweep's
      plant.params.M_delta: {uniform: [0.27, 2.72]}
      disturbances.gust.seed: {choice: [1, 2, 3]}
    optimizer: {method: differential_evolution, seed: 1, popsize: 8, init: corners}
    # or a sampler that models the response, the box's corners flown first as their own stage:
    # optimizer: {method: tpe, seed: 1, batch: 4, startup: 4, corners: true}   (tpe: the default)
    budget: 60                         # campaigns the optimiser may fly (--budget replaces it)
    compare: random                    # the same budget on uniform random samples too (or none)

The search runs in the unit cube, one coordinate per key: ``uniform: [low, high]`` maps x in
[0, 1] to low + x (high - low), ``choice: [v1, ..., vn]`` to v_i with i = floor(x n) (the last
for x = 1). Random sampling draws x uniformly, so it is uniform over the box and the choices.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ailc.batch.cases import requirement_base
from ailc.core import schema
from ailc.core.errors import ScenarioError
from ailc.core.fileio import parse_yaml, read_record, read_yaml
from ailc.scenario.file import Scenario, folder_name

__all__ = [
    "Box",
    "Optimizer",
    "FalsifySpec",
    "load_falsification",
    "parse_falsification",
    "MAX_BUDGET",
    "METHODS",
    "FalsifyPlan",
    "CaseRecord",
    "read_plan",
    "read_plan_record",
    "read_case_record",
]

#: at most this many campaigns in one search
MAX_BUDGET = 100_000
#: the optimisers: scipy's differential evolution, Optuna's TPE and CMA-ES, a Gaussian-process Bayesian
#: optimisation on scikit-learn (gp) (:mod:`ailc.batch.optimise`)
METHODS = ("differential_evolution", "tpe", "cmaes", "gp")
#: the method a file that names none flies, chosen by measurement (benchmarks/falsify_search.py: on
#: two boxes where 2-4% fails and no corner does, the median first violation over seeds 1-10 was
#: 11.5 and 19.5 evaluations, random sampling's 41 and 24; gp's 11 and 21.5, with a dependency more)
DEFAULT_METHOD = "tpe"


@dataclass(frozen=True)
class Box:
    """One uncertain key: ``uniform`` (low, high) or ``choice`` (values)."""

    key: str
    kind: str
    args: tuple

    def value(self, x: float):
        """The key's value at unit coordinate ``x`` in [0, 1]."""
        if self.kind == "uniform":
            lo, hi = self.args
            return float(lo + x * (hi - lo))
        n = len(self.args)
        return copy.deepcopy(self.args[min(int(math.floor(x * n)), n - 1)])

    def text(self) -> str:
        return f"{self.kind}({', '.join(map(str, self.args))})"


@dataclass(frozen=True)
class Optimizer:
    """The search: ``method``, its ``seed``; for differential evolution the population per key
    (``popsize``: scipy's differential_evolution holds popsize x d members) and the initial
    population (``init``: latinhypercube, sobol, or corners: the 2^d corners of the box first,
    then a Latin hypercube, as Breach starts its falsification); for the samplers (tpe, cmaes,
    gp) the candidates asked and flown together (``batch``: CMA-ES's generation; fixed, not
    the worker count, so the search is the same on any runner) and TPE's uniform or the Gaussian
    process's Sobol start (``startup`` points). ``corners``: the 2^d corners flown first as a
    stage of their own (evaluations ``c0001``..., counted in the budget, told to a sampler before
    it starts)."""

    method: str = DEFAULT_METHOD
    seed: int = 0
    popsize: int = 8
    init: str = "corners"
    corners: bool = False
    batch: int = 4
    startup: int = 4

    def text(self) -> str:
        first = "; the box's corners first" if self.corners else ""
        if self.method == "differential_evolution":
            return (
                f"{self.method} (seed {self.seed}, population {self.popsize} per key, initial: {self.init})"
                + first
            )
        start = {"tpe": f", {self.startup} uniform first", "gp": f", {self.startup} Sobol first"}
        start_text = start.get(self.method, "")
        return f"{self.method} (seed {self.seed}, batches of {self.batch}{start_text}){first}"


@dataclass
class FalsifySpec:
    """A validated falsification file."""

    name: str
    description: str
    source: str
    base: Scenario
    boxes: list[Box]
    optimizer: Optimizer
    budget: int
    compare: str  # "random" or "none"
    raw: dict = field(default_factory=dict, repr=False)

    @property
    def keys(self) -> list[str]:
        return [b.key for b in self.boxes]

    def values(self, x) -> dict[str, Any]:
        """The key values at unit-cube point ``x`` (one coordinate per key)."""
        return {b.key: b.value(float(xi)) for b, xi in zip(self.boxes, x)}


def _key_path(path, key) -> str:
    if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
        schema.fail(path, f"must be a scenario key path like plant.params.M_delta, got {schema.show(key)}")
    if key.split(".")[0] in ("name", "output", "trials", "description", "requirements"):
        schema.fail(f"{path}.{key}", "is not a key a falsification varies")
    return key


def _box(path, key, v) -> Box:
    p = f"{path}.{key}"
    if not isinstance(v, dict) or len(v) != 1 or next(iter(v)) not in ("uniform", "choice"):
        schema.fail(
            p,
            "must be {uniform: [low, high]} or {choice: [values]} (a search needs a bounded box), "
            f"got {schema.show(v)}",
        )
    ((kind, args),) = v.items()
    if kind == "uniform":
        return Box(key, kind, schema.interval(f"{p}.uniform", args))
    if not isinstance(args, list) or not args:
        schema.fail(f"{p}.choice", f"must be a non-empty list of values, got {schema.show(args)}")
    return Box(key, kind, tuple(args))


_BOX_JSON = {
    "oneOf": [
        {
            "type": "object",
            "required": ["uniform"],
            "additionalProperties": False,
            "properties": {
                "uniform": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
            },
        },
        {
            "type": "object",
            "required": ["choice"],
            "additionalProperties": False,
            "properties": {"choice": {"type": "array", "minItems": 1}},
        },
    ]
}


@schema.with_json(
    {
        "type": "object",
        "minProperties": 1,
        "additionalProperties": _BOX_JSON,
        "description": "the uncertainty box: scenario key paths and their ranges",
    }
)
def _keys(path, v) -> list[Box]:
    if not isinstance(v, dict) or not v:
        schema.fail(
            path,
            f"must be a mapping of key path to {{uniform: [low, high]}} or {{choice: [...]}}, "
            f"got {schema.show(v)}",
        )
    return [_box(path, _key_path(path, k), x) for k, x in v.items()]


_OPT = schema.fields(
    {
        "method": schema.choice(METHODS),
        "seed": schema.whole(ge=0),
        "popsize": schema.whole(ge=1),
        "init": schema.choice(("corners", "latinhypercube", "sobol")),
        "corners": schema.boolean,
        "batch": schema.whole(ge=1),
        "startup": schema.whole(ge=0),
    },
    doc="the optimiser (scipy's differential_evolution, Optuna's tpe or cmaes, gp: a Gaussian "
    "process) and its seed",
)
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
    "optimizer": _OPT,
    "budget": schema.whole(ge=1),
    "compare": schema.choice(("random", "none")),
}
#: the falsification file's keys
SCHEMA = schema.fields(_SPEC, required=("name", "base", "keys"))


def parse_falsification(
    raw: Any,
    source: str,
    base_dir: Path,
    *,
    trials: int | None = None,
    budget: int | None = None,
    compare: str | None = None,
) -> FalsifySpec:
    """Validate a falsification mapping (``source`` names it in errors; ``base`` is read from
    ``base_dir``); ``trials``, ``budget`` and ``compare`` (the command's options) replace the file's."""
    try:
        if not isinstance(raw, dict):
            schema.fail("", f"a falsification file must be a mapping of keys, got {schema.show(raw)}")
        s = SCHEMA("", raw)
    except ScenarioError as err:
        raise err.with_source(source) from None
    needs = "a falsification searches for a case that violates one"
    base = requirement_base(s, source, base_dir, trials, needs)
    b = budget if budget is not None else s.get("budget", 60)
    if b > MAX_BUDGET:
        raise ScenarioError(
            "budget", f"{b} campaigns is more than the {MAX_BUDGET} one search may fly", source
        )
    spec = FalsifySpec(
        name=s["name"],
        description=s.get("description", ""),
        source=source,
        base=base,
        boxes=s["keys"],
        optimizer=_optimizer(s.get("optimizer", {}), len(s["keys"]), b, source),
        budget=b,
        compare=compare or s.get("compare", "none"),
        raw=copy.deepcopy(raw),
    )
    for i in range(min(3, spec.budget)):  # every corner and the centre are valid scenarios
        _check_case(
            spec, [float(i % 2), float((i // 2) % 2)] * len(spec.boxes) if i < 2 else [0.5] * len(spec.boxes)
        )
    return spec


def _optimizer(o: dict, d: int, budget: int, source: str) -> Optimizer:
    """The optimiser of a file's ``optimizer`` block: a corner stage makes differential evolution's
    initial population a Latin hypercube unless ``init`` is given (else it flies the corners
    twice); the corners must fit the budget. A block that names no method but differential
    evolution's own settings (``init``, ``popsize``) is differential evolution's, as before."""
    if "method" not in o and ("init" in o or "popsize" in o):
        o = {**o, "method": "differential_evolution"}
    if o.get("corners") and o.get("method", DEFAULT_METHOD) == "differential_evolution":
        o = {"init": "latinhypercube", **o}
        if o["init"] == "corners":
            raise ScenarioError(
                "optimizer.init", "corners flies the corners the corner stage flew already", source
            )
    if o.get("corners") and 2**d > budget:
        raise ScenarioError(
            "optimizer.corners", f"the box's {2**d} corners do not fit the budget of {budget}", source
        )
    return Optimizer(**o)


def _check_case(spec: FalsifySpec, x) -> None:
    values = spec.values(x[: len(spec.boxes)])
    try:
        spec.base.with_overrides(values)
    except ScenarioError as err:
        raise ScenarioError(
            err.key,
            f"{err.message} (at " + ", ".join(f"{k} = {schema.show(v)}" for k, v in values.items()) + ")",
            spec.source,
        ) from None


def load_falsification(path: str | Path, **kw) -> FalsifySpec:
    """Read and validate a falsification file (errors name it and the key)."""
    path = Path(path)
    raw = read_yaml(path, "falsification")
    return parse_falsification(raw, str(path), path.parent.resolve(), **kw)


# --- a falsification folder's records, read back for --resume ---------------------------------------

#: the options a plan records (what the command line's --trials, --budget, --compare gave)
PLAN_OPTIONS = ("trials", "budget", "compare")
#: the methods an evaluation's record may name
RECORD_METHODS = ("optimizer", "random")
_AGAIN = "start the falsification again in a new folder"


@dataclass(frozen=True)
class FalsifyPlan:
    """What a falsification folder's plan holds, checked: the spec (the file's text parsed again
    with the folder it was read from, ``base_dir``), the file's ``text`` and the ``options``
    given (``trials``, ``budget``, ``compare``: None when not given)."""

    spec: FalsifySpec
    text: str
    options: dict[str, Any]
    base_dir: Path


@dataclass(frozen=True)
class CaseRecord:
    """One evaluation's record (``cases/eNNNN.json``), checked: its ``id``, ``method``, ``batch``,
    unit-cube point ``x`` (one coordinate per key, in [0, 1]) and the ``row`` as recorded
    (every column of falsify.csv, NaN as JSON's null)."""

    id: str
    method: str
    batch: int
    x: tuple[float, ...]
    row: dict[str, Any]


def _whole_or_none(v) -> bool:
    return v is None or (isinstance(v, int) and not isinstance(v, bool) and v >= 1)


def read_plan_record(
    path: Path, kind: str, what: str, options: dict[str, Callable[[Any], bool]], again: str
) -> tuple[dict, dict[str, Any]]:
    """The plan ``path`` of a folder of ``kind`` (a falsification's, a probability's: ``what``),
    read and checked before anything is flown or changed: a mapping of the tool and ``kind`` with
    the file's ``text`` (a string), its ``source`` and ``base_dir``, and ``options`` holding every
    key of ``options`` and no other, each accepted by its check (None: not given). The plan and
    the options; a one-line AILCError naming the file otherwise
    (``again``: what to do)."""
    plan = read_record(
        path,
        what,
        {"tool": str, "kind": str, "source": str, "text": str, "base_dir": str, "options": dict},
        again,
    )
    given = plan["options"]
    bad = sorted(set(given) - set(options))
    if plan["tool"] != "ailc" or plan["kind"] != kind:
        raise ScenarioError("", f"damaged (not a {what} of ailc); {again}", str(path))
    if bad:
        raise ScenarioError(
            "options", f"damaged (an option {bad[0][:40]!r} ailc never records); {again}", str(path)
        )
    missing = [k for k in options if k not in given]
    if missing:  # (ailc records every option, None when not given)
        raise ScenarioError("options", f"damaged ({missing[0]} missing); {again}", str(path))
    opts = {k: given[k] for k in options}
    wrong = [k for k, ok in options.items() if not ok(opts[k])]
    if wrong:
        raise ScenarioError("options", f"damaged ({wrong[0]} of the wrong type or value); {again}", str(path))
    return plan, opts


def read_plan(path: Path) -> FalsifyPlan:
    """The plan ``path`` (``falsify_plan.json``) of a falsification folder, read and checked
    (:func:`read_plan_record`: the options :data:`PLAN_OPTIONS`, trials and budget whole numbers
    >= 1, compare random or none); the text is then validated as a falsification file is. A
    one-line AILCError naming the file otherwise."""
    checks = {
        "trials": _whole_or_none,
        "budget": _whole_or_none,
        "compare": lambda v: v in (None, "random", "none"),
    }
    plan, opts = read_plan_record(path, "falsify", "falsification plan", checks, _AGAIN)
    raw = parse_yaml(plan["text"], f"{path} (its text)")
    spec = parse_falsification(raw, plan["source"], Path(plan["base_dir"]), **opts)
    return FalsifyPlan(spec, plan["text"], opts, Path(plan["base_dir"]))


def read_case_record(
    path: Path,
    spec: FalsifySpec | Any,
    *,
    methods: tuple[str, ...] = RECORD_METHODS,
    cube: bool = True,
    again: str = _AGAIN,
) -> CaseRecord:
    """Evaluation record ``path`` (``cases/eNNNN.json``; a probability's ``cases/pNNNN.json``) of a
    search of ``spec`` (anything with ``keys``), read and checked: a mapping whose ``eval`` is the
    file's name, ``method`` one of ``methods``, ``batch`` an integer >= 0, ``x`` a point with one
    coordinate per key (of the unit cube; ``cube`` False: finite numbers, a probability's inputs
    in their units), and every key present. A one-line AILCError otherwise (``again``: what to do)."""
    row = read_record(path, "evaluation record", {"eval": str, "method": str, "batch": int, "x": list}, again)
    keys = list(spec.keys)
    problem = None
    if row["eval"] != path.stem:
        problem = f"eval {row['eval'][:20]!r} is not the file's name"
    elif row["method"] not in methods:
        problem = f"method {row['method'][:20]!r}"
    elif row["batch"] < 0:
        problem = "batch < 0"
    elif len(row["x"]) != len(keys) or not all(
        isinstance(v, (int, float))
        and not isinstance(v, bool)
        and math.isfinite(v)
        and (not cube or 0.0 <= v <= 1.0)
        for v in row["x"]
    ):
        where = "the unit cube" if cube else "finite numbers"
        problem = f"x is not a point of {where} with {len(keys)} coordinates"
    else:
        missing = [k for k in keys if k not in row]
        problem = f"{missing[0]} missing" if missing else None
    if problem is not None:
        raise ScenarioError("", f"damaged ({problem}); {again}", str(path))
    return CaseRecord(row["eval"], row["method"], row["batch"], tuple(float(v) for v in row["x"]), row)
