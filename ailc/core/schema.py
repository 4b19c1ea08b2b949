"""The one schema toolkit: validators for scenario, sweep and aircraft-profile files.

A validator is a function ``check(path, value) -> cleaned value`` that raises
:class:`~ailc.core.errors.ScenarioError` naming the key ``path`` (e.g. ``controller.c1``); the
caller attributes the error to its file (:meth:`ScenarioError.with_source`). Leaf validators
(:func:`number`, :func:`integer`, :func:`text`, ...) are combined into mappings by
:func:`mapping` (a spec of key -> validator) or :class:`Section` (a spec with required keys
and defaults, which can also validate a partial mapping such as a profile's overrides).

Every validator carries its JSON Schema (draft 2020-12) fragment, so that ``ailc schema``
derives the editor's schema from these definitions instead of a second copy: the leaf
functions have a ``json_schema`` attribute, the constructors (:func:`bounded`, :func:`whole`,
:func:`numbers`, :func:`fields`, :func:`choice`, :func:`optional`, ...) return a :class:`Rule`
that holds one, and :func:`json_schema` reads them (a :class:`Section` gives its keys, required
keys and defaults). A custom validator without one maps to ``{}`` (anything), described by its
docstring's first line; :func:`with_json` attaches one to a custom function.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Callable, Generic, NoReturn, ParamSpec, Protocol, TypeVar, cast

import numpy as np

from ailc.core.errors import ScenarioError

__all__ = [
    "Validator",
    "Described",
    "fail",
    "show",
    "number",
    "positive",
    "non_negative",
    "integer",
    "text",
    "boolean",
    "choice",
    "optional",
    "number_list",
    "interval",
    "mapping",
    "vector",
    "gamma_diag",
    "Section",
    "LIMITS",
    "Limit",
    "at_most",
    "line",
    "Rule",
    "with_json",
    "bounded",
    "whole",
    "numbers",
    "fields",
    "json_schema",
    "by_kind",
    "anything",
    "partial_json",
]

Validator = Callable[[str, Any], Any]

#: a JSON Schema fragment, or a callable returning one (for a schema known only later)
JsonFragment = dict | Callable[[], dict]

_P = ParamSpec("_P")
_R = TypeVar("_R", covariant=True)


class Described(Protocol, Generic[_P, _R]):
    """A validator function that carries its JSON Schema fragment as ``json_schema`` (what
    :func:`with_json` makes of a function; the leaf validators below are such)."""

    @property
    def json_schema(self) -> JsonFragment: ...

    def __call__(self, *args: _P.args, **kwargs: _P.kwargs) -> _R: ...


class Rule:
    """A validator ``check(path, value)`` with its JSON Schema fragment ``json`` (a dict, or a
    callable returning one, for a schema known only later, e.g. from the registry)."""

    __slots__ = ("check", "json")

    def __init__(self, check: Validator, json: JsonFragment):
        self.check, self.json = check, json

    def __call__(self, path: str, v):
        return self.check(path, v)

    @property
    def json_schema(self) -> dict:
        return self.json() if callable(self.json) else self.json


def with_json(js: JsonFragment) -> Callable[[Callable[_P, _R]], Described[_P, _R]]:
    """Decorator: the custom validator below carries ``js`` as its JSON Schema fragment."""

    def attach(check: Callable[_P, _R]) -> Described[_P, _R]:
        setattr(check, "json_schema", js)  # (a function's attribute; Described says it has one)
        return cast("Described[_P, _R]", check)

    return attach


def _bounds_json(gt=None, ge=None, le=None) -> dict:
    out = {}
    if gt is not None:
        out["exclusiveMinimum"] = gt
    if ge is not None:
        out["minimum"] = ge
    if le is not None:
        out["maximum"] = le
    return out


@dataclass(frozen=True)
class Limit:
    """An upper bound on a size: ``most`` of ``what``, and ``why`` (memory or time)."""

    most: float
    what: str
    why: str


#: upper bounds on every size a scenario sets, from memory and time (errors state them)
LIMITS = {
    "samples": Limit(
        1_000_000,
        "samples per trial (time.T / time.dt)",
        "a trial's trace buffers take about 0.5 kB per sample: 0.5 GB at the limit",
    ),
    "rk4_steps": Limit(
        4_000_000,
        "RK4 sub-steps per trial (samples x plant.substeps)",
        "the model's uncertainty table takes 48 bytes per sub-step: 0.2 GB at the limit",
    ),
    "trials": Limit(100_000, "trials", "every trial's row is kept in memory and in trials.csv"),
    "kept_samples": Limit(
        5_000_000,
        "kept trace samples (kept trials x samples per trial)",
        "kept traces are held in memory, about 0.2 kB per sample: 1 GB at the limit",
    ),
    "nodes": Limit(
        1000,
        "RBF nodes per network",
        "each sample evaluates 3 networks of this many Gaussians: 1000 nodes cost about 50 us",
    ),
    "delta_l": Limit(
        20,
        "as the exponent l of Delta_k = a/k^l",
        "k^l must stay a finite number for every trial k up to the trials limit",
    ),
}

#: the longest excerpt of a value an error message quotes
EXCERPT = 60


def fail(path: str, msg: str) -> NoReturn:
    """Raise the ScenarioError for key ``path``."""
    raise ScenarioError(path, msg)


def show(v) -> str:
    """A value as the error message quotes it (at most :data:`EXCERPT` characters of it)."""
    if isinstance(v, str):
        text = repr(v)
    elif isinstance(v, (list, dict)):
        try:
            text = json.dumps(v, default=str)
        except (ValueError, RecursionError):
            text = f"a {type(v).__name__}"
    elif isinstance(v, int) and not isinstance(v, bool) and v.bit_length() > 200:
        text = f"an integer of about {int(v.bit_length() * 0.30103)} digits"
    else:
        text = str(v)
    return text if len(text) <= EXCERPT else text[:EXCERPT] + "..."


def at_most(path: str, value: float, limit: str) -> None:
    """Fail at ``path`` when ``value`` exceeds ``LIMITS[limit]`` (the message says the limit and why)."""
    lim = LIMITS[limit]
    if not value <= lim.most:
        shown = show(value) if isinstance(value, int) and value > 1e15 else f"{value:.4g}"
        fail(path, f"gives {shown} {lim.what}; at most {lim.most:g} ({lim.why})")


@with_json({"type": "number"})
def number(path, v, *, gt=None, ge=None, le=None, finite=True) -> float:
    """A real number (not a bool), finite unless ``finite=False``, within the given bounds."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        fail(path, f"must be a number, got {show(v)}")
    try:
        v = float(v)
    except OverflowError:
        fail(path, f"must be a number within +-1.8e308, got {show(v)}")
    if finite and not math.isfinite(v):
        fail(path, f"must be finite, got {v}")
    if gt is not None and not v > gt:
        fail(path, f"must be > {gt:g}, got {v:g}")
    if ge is not None and not v >= ge:
        fail(path, f"must be >= {ge:g}, got {v:g}")
    if le is not None and not v <= le:
        fail(path, f"must be <= {le:g}, got {v:g}")
    return v


@with_json({"type": "number", "exclusiveMinimum": 0})
def positive(path, v) -> float:
    return number(path, v, gt=0)


@with_json({"type": "number", "minimum": 0})
def non_negative(path, v) -> float:
    return number(path, v, ge=0)


@with_json({"type": "integer"})
def integer(path, v, *, ge=None, limit: str | None = None) -> int:
    """An integer (an integral float too), >= ``ge``, at most ``LIMITS[limit]``."""
    if isinstance(v, bool) or not (isinstance(v, int) or (isinstance(v, float) and v.is_integer())):
        fail(path, f"must be an integer, got {show(v)}")
    v = int(v)
    if ge is not None and v < ge:
        fail(path, f"must be >= {ge}, got {show(v)}")
    if limit is not None and v > LIMITS[limit].most:
        lim = LIMITS[limit]
        fail(path, f"must be <= {lim.most:g} {lim.what}, got {show(v)} ({lim.why})")
    return v


@with_json({"type": "string"})
def text(path, v) -> str:
    if not isinstance(v, str):
        fail(path, f"must be a string, got {show(v)}")
    return v


@with_json(
    {
        "type": "string",
        "minLength": 1,
        "pattern": "^[^\\x00-\\x1f\\x7f]*$",
        "description": "one line, not empty",
    }
)
def line(path, v) -> str:
    """A non-empty string on one line, without control characters (a name, a folder)."""
    v = text(path, v)
    if not v.strip():
        fail(path, "must not be empty")
    if any(ord(c) < 32 or ord(c) == 127 for c in v):
        fail(path, f"must be one line without control characters, got {show(v)}")
    return v


@with_json({"type": "boolean"})
def boolean(path, v) -> bool:
    if not isinstance(v, bool):
        fail(path, f"must be true or false, got {show(v)}")
    return v


def choice(options) -> Rule:
    def check(path, v):
        if v not in options:
            fail(path, f"must be one of {', '.join(map(str, options))}; got {show(v)}")
        return v

    return Rule(check, {"enum": list(options)})


def optional(check: Validator) -> Rule:
    """``check``, or null (None)."""
    return Rule(
        lambda path, v: None if v is None else check(path, v),
        lambda: {"anyOf": [json_schema(check), {"type": "null"}]},
    )


@with_json({})
def anything(path, v):
    """Any value (checked elsewhere)."""
    return v


def bounded(*, gt=None, ge=None, le=None) -> Rule:
    """:func:`number` within the given bounds, as a validator."""
    return Rule(
        lambda path, v: number(path, v, gt=gt, ge=ge, le=le), {"type": "number", **_bounds_json(gt, ge, le)}
    )


def whole(*, ge=None, limit: str | None = None) -> Rule:
    """:func:`integer` >= ``ge``, at most ``LIMITS[limit]``, as a validator."""
    js = {"type": "integer", **_bounds_json(ge=ge, le=None if limit is None else LIMITS[limit].most)}
    return Rule(lambda path, v: integer(path, v, ge=ge, limit=limit), js)


def numbers(*, length=None, **bounds) -> Rule:
    """:func:`number_list` (``length`` numbers, each within ``bounds``), as a validator."""
    js = {"type": "array", "items": {"type": "number", **_bounds_json(**bounds)}}
    if length is not None:
        js.update(minItems=length, maxItems=length)
    return Rule(lambda path, v: number_list(path, v, length=length, **bounds), js)


def fields(spec: Mapping[str, Validator], required=(), doc: str = "") -> Rule:
    """:func:`mapping` of ``spec`` with ``required`` keys, as a validator (``doc``: its description)."""

    def js():
        out = {
            "type": "object" if required else ["object", "null"],
            "properties": {k: json_schema(r) for k, r in spec.items()},
            "additionalProperties": False,
        }
        if required:
            out["required"] = list(required)
        if doc:
            out["description"] = doc
        return out

    return Rule(lambda path, v: mapping(path, v, spec, required), js)


@with_json({"type": "array", "items": {"type": "number"}})
def number_list(path, v, *, length=None, **bounds) -> list[float]:
    if not isinstance(v, list):
        fail(path, f"must be a list of numbers, got {show(v)}")
    if length is not None and len(v) != length:
        fail(path, f"must have {length} entries, got {len(v)}")
    return [number(f"{path}[{i}]", x, **bounds) for i, x in enumerate(v)]


@with_json(
    {
        "type": "array",
        "items": {"type": "number"},
        "minItems": 2,
        "maxItems": 2,
        "description": "[low, high] with low < high",
    }
)
def interval(path, v) -> tuple[float, float]:
    lo, hi = number_list(path, v, length=2)
    if not lo < hi:
        fail(path, f"must be [low, high] with low < high, got {show(v)}")
    return lo, hi


def _key(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


def mapping(path, v, spec: Mapping[str, Validator], required=()) -> dict:
    """Check a mapping against ``spec`` (key -> validator(path, value)); unknown keys fail."""
    if v is None:
        v = {}
    if not isinstance(v, dict):
        fail(path, f"must be a mapping, got {show(v)}")
    for key in v:
        if key not in spec:
            fail(_key(path, key), f"unknown key (expected one of: {', '.join(spec)})")
    for key in required:
        if key not in v:
            fail(_key(path, key), "is required")
    return {key: check(_key(path, key), v[key]) for key, check in spec.items() if key in v}


def vector(nodes) -> Rule:
    """A scalar (every node) or a list of ``nodes`` numbers."""

    def check(path, v):
        if isinstance(v, list):
            return np.array(number_list(path, v, length=nodes))
        return np.full(nodes, number(path, v))

    return Rule(
        check,
        {
            "anyOf": [{"type": "number"}, {"type": "array", "items": {"type": "number"}}],
            "description": "a number (every node) or a list of one number per node",
        },
    )


def gamma_diag(nodes) -> Rule:
    """A positive-definite diagonal Gamma: a scalar, a diagonal (list) or a diagonal matrix."""

    def check(path, v):
        if isinstance(v, list) and v and all(isinstance(r, list) for r in v):
            m = np.array([number_list(f"{path}[{i}]", r, length=len(v)) for i, r in enumerate(v)])
            if m.shape != (nodes, nodes):
                fail(path, f"must be {nodes}x{nodes}, got {m.shape[0]}x{m.shape[1]}")
            if np.any(m - np.diag(np.diag(m))):
                fail(path, "must be diagonal (the adaptive laws use a diagonal Gamma, as the paper's are)")
            d = np.diag(m)
        elif isinstance(v, list):
            d = np.array(number_list(path, v, length=nodes))
        else:
            d = np.full(nodes, number(path, v))
        if np.any(d <= 0):
            fail(path, f"must be positive definite (every diagonal entry > 0), got {show(d.tolist())}")
        return d

    pos = {"type": "number", "exclusiveMinimum": 0}
    return Rule(
        check,
        {
            "anyOf": [
                pos,
                {"type": "array", "items": pos},
                {"type": "array", "items": {"type": "array", "items": {"type": "number"}}},
            ],
            "description": "a positive diagonal Gamma: a number, its diagonal, a matrix",
        },
    )


@dataclass(frozen=True)
class Section:
    """A mapping of named fields, each a validator or a nested Section.

    Every key not in ``defaults`` is required. Called as a validator it checks a complete
    mapping and fills in the defaults; :meth:`partial` checks a partial one (overrides:
    only the keys present, no defaults, nothing required).
    """

    fields: Mapping[str, Validator | Section]
    defaults: dict[str, Any] = field(default_factory=dict)
    #: the section's description in its JSON Schema
    doc: str = ""

    def __call__(self, path: str, v) -> dict:
        return self._check(path, v, partial=False)

    def partial(self, path: str, v) -> dict:
        return self._check(path, v, partial=True)

    def _check(self, path: str, v, *, partial: bool) -> dict:
        if not isinstance(v, dict):
            fail(path, f"must be a mapping, got {show(v)}")
        out = {}
        for key, value in v.items():
            rule = self.fields.get(key)
            if rule is None:
                fail(_key(path, key), f"unknown key (expected one of: {', '.join(self.fields)})")
            if isinstance(rule, Section):
                out[key] = rule._check(_key(path, key), value, partial=partial)
            else:
                out[key] = rule(_key(path, key), value)
        if not partial:
            for key in self.fields:
                if key not in out:
                    if key not in self.defaults:
                        fail(_key(path, key), "missing")
                    out[key] = self.defaults[key]
        return out


def json_schema(rule) -> dict:
    """The JSON Schema fragment of a validator (a :class:`Section`, a :class:`Rule`, a function
    with a ``json_schema`` attribute; anything else: ``{}``, described by its docstring)."""
    if isinstance(rule, Section):
        return _section_json(rule)
    js = getattr(rule, "json_schema", None)
    if js is not None:
        return copy.deepcopy(js() if callable(js) else js)
    doc = (rule.__doc__ or "").strip() if callable(rule) and hasattr(rule, "__code__") else ""
    return {"description": doc.splitlines()[0]} if doc else {}


def partial_json(sec: Section) -> dict:
    """The JSON Schema of what :meth:`Section.partial` accepts (overrides: nothing required)."""
    return _section_json(sec, partial=True)


def _section_json(sec: Section, partial: bool = False) -> dict:
    props = {}
    for key, rule in sec.fields.items():
        props[key] = _section_json(rule, partial) if isinstance(rule, Section) else json_schema(rule)
        if key in sec.defaults and not partial:
            props[key]["default"] = _plain(sec.defaults[key])
    out = {"type": "object", "properties": props, "additionalProperties": False}
    required = [k for k in sec.fields if k not in sec.defaults]
    if required and not partial:
        out["required"] = required
    if sec.doc:
        out["description"] = sec.doc
    return out


def _plain(v):
    """A default as JSON data (tuples as lists, arrays as lists)."""
    return json.loads(json.dumps(v, default=lambda x: x.tolist() if hasattr(x, "tolist") else list(x)))


def by_kind(key: str, kinds: dict[str, dict], default: str | None = None) -> dict:
    """JSON Schema of a mapping whose ``key`` (e.g. ``type``) picks the schema of the rest:
    ``kinds`` maps each value to its object schema (without ``key``); ``default`` is the kind
    when ``key`` is absent (None: ``key`` is required)."""
    out: dict[str, Any] = {"type": "object", "properties": {key: {"enum": list(kinds)}}, "allOf": []}
    if default is None:
        out["required"] = [key]
    else:
        out["properties"][key]["default"] = default
    for name, js in kinds.items():
        then = copy.deepcopy(js)
        then.setdefault("properties", {})[key] = {"const": name}
        cond: dict[str, Any] = {"properties": {key: {"const": name}}}
        if name != default:
            cond["required"] = [key]
        out["allOf"].append({"if": cond, "then": then})
    return out
