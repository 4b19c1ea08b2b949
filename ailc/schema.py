"""The one schema toolkit: validators for scenario, sweep and aircraft-profile files.

A validator is a function ``check(path, value) -> cleaned value`` that raises
:class:`~ailc.errors.ScenarioError` naming the key ``path`` (e.g. ``controller.c1``); the
caller attributes the error to its file (:meth:`ScenarioError.with_source`). Leaf validators
(:func:`number`, :func:`integer`, :func:`text`, ...) are combined into mappings by
:func:`mapping` (a spec of key -> validator) or :class:`Section` (a spec with required keys
and defaults, which can also validate a partial mapping such as a profile's overrides).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .errors import ScenarioError

__all__ = [
    "Validator", "fail", "show", "number", "positive", "non_negative", "integer", "text", "boolean", "choice",
    "optional", "number_list", "interval", "mapping", "vector", "gamma_diag", "Section",
]

Validator = Callable[[str, Any], Any]


def fail(path: str, msg: str):
    """Raise the ScenarioError for key ``path``."""
    raise ScenarioError(path, msg)


def show(v) -> str:
    """A value as the error message quotes it."""
    return repr(v) if isinstance(v, str) else json.dumps(v) if isinstance(v, (list, dict)) else str(v)


def number(path, v, *, gt=None, ge=None, le=None, finite=True) -> float:
    """A real number (not a bool), finite unless ``finite=False``, within the given bounds."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        fail(path, f"must be a number, got {show(v)}")
    v = float(v)
    if finite and not math.isfinite(v):
        fail(path, f"must be finite, got {v}")
    if gt is not None and not v > gt:
        fail(path, f"must be > {gt:g}, got {v:g}")
    if ge is not None and not v >= ge:
        fail(path, f"must be >= {ge:g}, got {v:g}")
    if le is not None and not v <= le:
        fail(path, f"must be <= {le:g}, got {v:g}")
    return v


def positive(path, v) -> float:
    return number(path, v, gt=0)


def non_negative(path, v) -> float:
    return number(path, v, ge=0)


def integer(path, v, *, ge=None) -> int:
    if isinstance(v, bool) or not (isinstance(v, int) or (isinstance(v, float) and v.is_integer())):
        fail(path, f"must be an integer, got {show(v)}")
    v = int(v)
    if ge is not None and v < ge:
        fail(path, f"must be >= {ge}, got {v}")
    return v


def text(path, v) -> str:
    if not isinstance(v, str):
        fail(path, f"must be a string, got {show(v)}")
    return v


def boolean(path, v) -> bool:
    if not isinstance(v, bool):
        fail(path, f"must be true or false, got {show(v)}")
    return v


def choice(options) -> Validator:
    def check(path, v):
        if v not in options:
            fail(path, f"must be one of {', '.join(map(str, options))}; got {show(v)}")
        return v
    return check


def optional(check: Validator) -> Validator:
    """``check``, or null (None)."""
    return lambda path, v: None if v is None else check(path, v)


def number_list(path, v, *, length=None, **bounds) -> list[float]:
    if not isinstance(v, list):
        fail(path, f"must be a list of numbers, got {show(v)}")
    if length is not None and len(v) != length:
        fail(path, f"must have {length} entries, got {len(v)}")
    return [number(f"{path}[{i}]", x, **bounds) for i, x in enumerate(v)]


def interval(path, v) -> tuple[float, float]:
    lo, hi = number_list(path, v, length=2)
    if not lo < hi:
        fail(path, f"must be [low, high] with low < high, got {show(v)}")
    return lo, hi


def _key(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


def mapping(path, v, spec: dict[str, Validator], required=()) -> dict:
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


def vector(nodes) -> Validator:
    """A scalar (every node) or a list of ``nodes`` numbers."""
    def check(path, v):
        if isinstance(v, list):
            return np.array(number_list(path, v, length=nodes))
        return np.full(nodes, number(path, v))
    return check


def gamma_diag(nodes) -> Validator:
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
    return check


@dataclass(frozen=True)
class Section:
    """A mapping of named fields, each a validator or a nested Section.

    Every key not in ``defaults`` is required. Called as a validator it checks a complete
    mapping and fills in the defaults; :meth:`partial` checks a partial one (overrides:
    only the keys present, no defaults, nothing required).
    """

    fields: dict[str, Validator | Section]
    defaults: dict[str, Any] = field(default_factory=dict)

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
