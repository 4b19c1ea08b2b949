"""Reference trajectories y_r(t) for the flight-path angle, sampled for a trial.

Every shape gives y_r, y_r_dot and y_r_ddot (rad, rad/s, rad/s^2) at the sample times, and
starts with y_r_dot(0) = 0 and y_r_ddot(0) = 0 unless its docstring says why not, so that it
is compatible with a trimmed initial state (Assumption 5: the plant starts at rest):

- ``sine`` (the paper's): offset + r(t) A sin(omega t + phase), faded in by
  r(t) = (1 - exp(-t/ramp_tau))^2 (y_r_dot(0) = 0; y_r_ddot(0) = 2 A sin(phase)/ramp_tau^2,
  zero for phase 0);
- ``step``: a smoothed step of ``amplitude`` starting at ``start_s``, rising over ``rise_s``
  along the quintic smoothstep S(s) = 10 s^3 - 15 s^4 + 6 s^5 (S' = S'' = 0 at both ends);
- ``doublet``: +amplitude for ``width_s``, then -amplitude for ``width_s``, then back to 0,
  every edge the same smoothed step;
- ``ramp_hold``: a ramp to ``amplitude`` over ``ramp_s`` from ``start_s``, then held; its two
  corners are rounded over ``blend_s`` (the slope is a smoothed step up and down, integrated
  in closed form);
- ``sines``: a sum of sines, faded in together as ``sine`` is;
- ``table``: a CSV of t (s), y_r (rad), interpolated by a cubic spline whose end slopes are
  clamped to zero (``scipy.interpolate.CubicSpline``, ``bc_type="clamped"``): y_r_dot(0) = 0,
  y_r_ddot(0) is the spline's (not forced to zero: a C2 spline cannot also be clamped in
  curvature).

:func:`validate` checks a scenario's ``reference`` mapping (keys per shape); :func:`from_config`
builds the typed reference.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ailc.core import schema
from ailc.core.errors import AILCError
from ailc.core.fileio import read_user_text

__all__ = [
    "Reference",
    "SineReference",
    "StepReference",
    "DoubletReference",
    "RampHoldReference",
    "SinesReference",
    "TableReference",
    "SHAPES",
    "validate",
    "from_config",
    "smoothstep",
    "MAX_TABLE_BYTES",
    "MAX_TABLE_ROWS",
]

#: the largest reference table read (bytes) and its most lines (the most samples a trial has)
MAX_TABLE_BYTES = 16 << 20
MAX_TABLE_ROWS = 1_000_000


def smoothstep(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The quintic smoothstep S(s) on [0, 1] (0 before, 1 after) and its first two derivatives."""
    s = np.clip(s, 0.0, 1.0)
    return (
        s**3 * (10.0 - 15.0 * s + 6.0 * s * s),
        30.0 * s * s * (1.0 - s) ** 2,
        60.0 * s * (1.0 - s) * (1.0 - 2.0 * s),
    )


def _edge(t, start, rise):
    """A smoothed unit step at ``start`` rising over ``rise`` s: (y, y_dot, y_ddot)."""
    S, S1, S2 = smoothstep((t - start) / rise)
    return S, S1 / rise, S2 / rise**2


@dataclass(frozen=True)
class Reference:
    """A reference shape: offset + shape(t). Subclasses give :meth:`shape`."""

    offset: float = 0.0

    def with_offset(self, offset: float) -> "Reference":
        return replace(self, offset=offset)

    def shape(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError

    def sample(self, t: np.ndarray) -> np.ndarray:
        """(len(t), 3) array of yr, yr_dot, yr_ddot at times t (s)."""
        t = np.asarray(t, dtype=float)
        y, yd, ydd = self.shape(t)
        return np.column_stack([self.offset + y, yd, ydd])

    def text(self) -> str:
        """The reference in words, for the report."""
        raise NotImplementedError

    @property
    def peak(self) -> float:
        """The largest |y_r - offset| over the shape (rad): what the RBF ranges must cover."""
        raise NotImplementedError


@dataclass(frozen=True)
class SineReference(Reference):
    """yr(t) = offset + ramp(t) * amplitude * sin(omega t + phase); rad, rad/s, s."""

    amplitude: float = 1.0
    omega: float = 1.0
    phase: float = 0.0
    ramp_tau: float = 0.0

    def shape(self, t):
        A, w = self.amplitude, self.omega
        s, c = np.sin(w * t + self.phase), np.cos(w * t + self.phase)
        y, yd, ydd = A * s, A * w * c, -A * w * w * s
        if self.ramp_tau > 0:
            e = np.exp(-t / self.ramp_tau)
            r = (1 - e) ** 2
            rd = 2 * (1 - e) * e / self.ramp_tau
            rdd = (2 * e * e - 2 * (1 - e) * e) / self.ramp_tau**2
            y, yd, ydd = r * y, rd * y + r * yd, rdd * y + 2 * rd * yd + r * ydd
        return y, yd, ydd

    def text(self) -> str:
        return f"y_r = {self.offset:g} + {self.amplitude:g} sin({self.omega:g} t + {self.phase:g})" + (
            f" faded in by (1 - exp(-t/{self.ramp_tau:g}))^2 so that y_r_dot(0) = 0"
            if self.ramp_tau > 0
            else ""
        )

    @property
    def peak(self) -> float:
        return abs(self.amplitude)


@dataclass(frozen=True)
class StepReference(Reference):
    """A smoothed step of ``amplitude`` (rad) from ``start_s`` over ``rise_s`` (s)."""

    amplitude: float = 0.05
    start_s: float = 0.0
    rise_s: float = 1.0

    def shape(self, t):
        y, yd, ydd = _edge(t, self.start_s, self.rise_s)
        return self.amplitude * y, self.amplitude * yd, self.amplitude * ydd

    def text(self) -> str:
        return (
            f"y_r = {self.offset:g} + a smoothed step of {self.amplitude:g} rad from "
            f"t = {self.start_s:g} s, rising over {self.rise_s:g} s (quintic smoothstep)"
        )

    @property
    def peak(self) -> float:
        return abs(self.amplitude)


@dataclass(frozen=True)
class DoubletReference(Reference):
    """+amplitude for ``width_s``, -amplitude for ``width_s``, then 0; edges over ``rise_s``."""

    amplitude: float = 0.05
    start_s: float = 0.0
    width_s: float = 2.0
    rise_s: float = 0.5

    def shape(self, t):
        a, b, c = (_edge(t, self.start_s + k * self.width_s, self.rise_s) for k in range(3))
        return tuple(self.amplitude * (a[i] - 2.0 * b[i] + c[i]) for i in range(3))

    def text(self) -> str:
        return (
            f"y_r = {self.offset:g} + a doublet of +-{self.amplitude:g} rad from t = {self.start_s:g} s, "
            f"{self.width_s:g} s each way, edges over {self.rise_s:g} s"
        )

    @property
    def peak(self) -> float:
        return abs(self.amplitude)


@dataclass(frozen=True)
class RampHoldReference(Reference):
    """A ramp to ``amplitude`` over ``ramp_s`` from ``start_s``, corners rounded over ``blend_s``."""

    amplitude: float = 0.05
    start_s: float = 0.0
    ramp_s: float = 5.0
    blend_s: float = 1.0

    def shape(self, t):
        # slope v = (A/ramp) (S((t - t0)/b) - S((t - t0 - ramp)/b)); y = its integral, in closed form
        b, k = self.blend_s, self.amplitude / self.ramp_s

        def integral(start):
            s = np.clip((t - start) / b, 0.0, 1.0)
            inside = b * (2.5 * s**4 - 3.0 * s**5 + s**6)  # b * (integral of S from 0 to s)
            return inside + np.maximum(t - start - b, 0.0)  # after the corner: slope 1

        up = _edge(t, self.start_s, b)
        down = _edge(t, self.start_s + self.ramp_s, b)
        y = k * (integral(self.start_s) - integral(self.start_s + self.ramp_s))
        return y, k * (up[0] - down[0]), k * (up[1] - down[1])

    def text(self) -> str:
        return (
            f"y_r = {self.offset:g} + a ramp to {self.amplitude:g} rad over {self.ramp_s:g} s from "
            f"t = {self.start_s:g} s, then held; corners rounded over {self.blend_s:g} s"
        )

    @property
    def peak(self) -> float:
        return abs(self.amplitude)


@dataclass(frozen=True)
class SinesReference(Reference):
    """Sum of ``terms`` (amplitude rad, omega rad/s, phase rad), faded in as :class:`SineReference`."""

    terms: tuple[tuple[float, float, float], ...] = ()
    ramp_tau: float = 0.0

    def shape(self, t):
        parts = [SineReference(0.0, a, w, p, self.ramp_tau).shape(t) for a, w, p in self.terms]
        return tuple(sum(p[i] for p in parts) for i in range(3))

    def text(self) -> str:
        sines = " + ".join(f"{a:g} sin({w:g} t + {p:g})" for a, w, p in self.terms)
        return f"y_r = {self.offset:g} + {sines}" + (
            f", faded in by (1 - exp(-t/{self.ramp_tau:g}))^2" if self.ramp_tau > 0 else ""
        )

    @property
    def peak(self) -> float:
        return float(sum(abs(a) for a, _, _ in self.terms))


@dataclass(frozen=True)
class TableReference(Reference):
    """y_r from a table of (t s, y_r rad), a clamped cubic spline; held at its last value."""

    t: tuple[float, ...] = (0.0, 1.0)
    y: tuple[float, ...] = (0.0, 0.0)
    source: str = ""

    @functools.cached_property
    def _spline(self):
        import scipy.interpolate  # deferred (scipy): a table reference only

        return scipy.interpolate.CubicSpline(self.t, self.y, bc_type="clamped")

    def shape(self, t):
        spline = self._spline
        tt = np.clip(t, self.t[0], self.t[-1])
        after = t > self.t[-1]
        y, yd, ydd = spline(tt), spline(tt, 1), spline(tt, 2)
        return y, np.where(after, 0.0, yd), np.where(after, 0.0, ydd)

    def text(self) -> str:
        return (
            f"y_r = {self.offset:g} + the table {self.source} ({len(self.t)} points, "
            f"{self.t[0]:g} to {self.t[-1]:g} s), a cubic spline clamped to zero slope at both ends"
        )

    @property
    def peak(self) -> float:
        return float(np.max(np.abs(self.y)))


# ------------------------------------------------------------------ the scenario's keys


@schema.with_json(
    {
        "anyOf": [{"type": "number"}, {"const": "initial"}],
        "description": "rad, or initial: the plant's gamma at t = 0",
    }
)
def _offset(path, v):
    return v if v == "initial" else schema.number(path, v)


_COMMON: dict[str, schema.Validator] = {"shape": schema.anything, "offset": _offset}
_TAU = schema.bounded(ge=0, le=1e6)  # (its square must stay finite)


def _non_empty(path, v) -> list:
    if not isinstance(v, list) or not v:
        schema.fail(
            path,
            f"must be a non-empty list of terms like {{amplitude: 0.02, period: 10}}, got {schema.show(v)}",
        )
    return v


_TERM = schema.fields(
    {"amplitude": schema.number, "omega": schema.positive, "period": schema.positive, "phase": schema.number},
    required=("amplitude",),
)


@schema.with_json(lambda: {"type": "array", "minItems": 1, "items": schema.json_schema(_TERM)})
def _terms(path, v) -> list:
    """A non-empty list of sine terms."""
    return [_TERM(f"{path}[{i}]", x) for i, x in enumerate(_non_empty(path, v))]


SHAPES: dict[str, dict[str, schema.Validator]] = {
    "sine": {
        "amplitude": schema.number,
        "omega": schema.positive,
        "period": schema.positive,
        "phase": schema.number,
        "ramp_tau": _TAU,
    },
    "step": {"amplitude": schema.number, "start_s": schema.non_negative, "rise_s": schema.positive},
    "doublet": {
        "amplitude": schema.number,
        "start_s": schema.non_negative,
        "width_s": schema.positive,
        "rise_s": schema.positive,
    },
    "ramp_hold": {
        "amplitude": schema.number,
        "start_s": schema.non_negative,
        "ramp_s": schema.positive,
        "blend_s": schema.positive,
    },
    "sines": {"terms": _terms, "ramp_tau": _TAU},
    "table": {"file": schema.text},
}


def _omega(path, m: dict) -> float:
    if "omega" in m and "period" in m:
        schema.fail(f"{path}.period", f"give either {path}.omega or {path}.period, not both")
    return m.get("omega", 2 * math.pi / m["period"] if "period" in m else 1.0)


def _json() -> dict:
    """The reference section's JSON Schema: the keys of its ``shape`` (default sine)."""
    kinds = {}
    for shape, spec in SHAPES.items():
        js = schema.json_schema(schema.fields({k: v for k, v in {**_COMMON, **spec}.items() if k != "shape"}))
        if shape == "table":
            js["required"] = ["file"]
        kinds[shape] = js
    return schema.by_kind("shape", kinds, default="sine")


@schema.with_json(_json)
def validate(path: str, raw, base_dir: Path | None = None) -> dict:
    """Check a scenario's ``reference`` mapping (``shape`` default ``sine``); return it normalised
    (a table's file made absolute, its numbers read and checked)."""
    if not isinstance(raw, dict):
        schema.fail(path, f"must be a mapping, got {schema.show(raw)}")
    shape = raw.get("shape", "sine")
    if shape not in SHAPES:
        schema.fail(f"{path}.shape", f"must be one of {', '.join(SHAPES)}; got {schema.show(shape)}")
    out = schema.mapping(path, raw, {**_COMMON, **SHAPES[shape]})  # ("shape" stays as given)
    if shape == "sine":
        _omega(path, out)
    if shape == "sines":
        for i, term in enumerate(out["terms"]):
            _omega(f"{path}.terms[{i}]", term)
    if shape == "ramp_hold" and out.get("blend_s", 1.0) > out.get("ramp_s", 5.0) / 2:
        schema.fail(f"{path}.blend_s", f"must be at most half of {path}.ramp_s, got {out['blend_s']:g}")
    if shape == "doublet" and out.get("rise_s", 0.5) > out.get("width_s", 2.0):
        schema.fail(f"{path}.rise_s", f"must be at most {path}.width_s, got {out['rise_s']:g}")
    if shape == "table":
        if "file" not in out:
            schema.fail(f"{path}.file", "is required for shape: table (a CSV of t, y_r)")
        p = Path(out["file"])
        p = p if p.is_absolute() else (base_dir or Path.cwd()) / p
        out["file"] = str(p.resolve())
        out["t"], out["y"] = _read_table(f"{path}.file", p)
    return out


def _read_table(path: str, file: Path) -> tuple[list[float], list[float]]:
    try:
        text = read_user_text(file, "reference table", MAX_TABLE_BYTES)
    except AILCError as err:
        schema.fail(path, str(err))
    if text.count("\n") > MAX_TABLE_ROWS:  # (before the rows are parsed)
        schema.fail(path, f"{file}: more than {MAX_TABLE_ROWS} lines, the most a reference table may have")
    rows = []
    for i, line in enumerate(text.splitlines()):
        parts = [p.strip() for p in line.split(",")]
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            rows.append((float(parts[0]), float(parts[1])))
        except (ValueError, IndexError):
            if rows:  # a header line is allowed only first
                schema.fail(path, f"{file}, line {i + 1}: expected 't, y_r' numbers, got {line[:40]!r}")
    if len(rows) < 2:
        schema.fail(path, f"{file}: needs at least two rows of t (s), y_r (rad)")
    t, y = (list(c) for c in zip(*rows))
    if not all(math.isfinite(v) for v in t + y):
        schema.fail(path, f"{file}: every t and y_r must be finite")
    if any(b <= a for a, b in zip(t, t[1:])):
        schema.fail(path, f"{file}: t must increase strictly")
    return t, y


def from_config(ref: dict) -> tuple[Reference, bool]:
    """The typed reference of a validated mapping, and whether its offset is the trial's
    initial gamma (``offset: initial``)."""
    initial = ref.get("offset", 0.0) == "initial"
    offset = 0.0 if initial else float(ref.get("offset", 0.0))
    shape = ref.get("shape", "sine")
    a = ref.get("amplitude")
    if shape == "sine":
        return SineReference(
            offset,
            1.0 if a is None else a,
            _omega("reference", ref),
            ref.get("phase", 0.0),
            ref.get("ramp_tau", 0.0),
        ), initial
    if shape == "step":
        return StepReference(
            offset, 0.05 if a is None else a, ref.get("start_s", 0.0), ref.get("rise_s", 1.0)
        ), initial
    if shape == "doublet":
        return DoubletReference(
            offset,
            0.05 if a is None else a,
            ref.get("start_s", 0.0),
            ref.get("width_s", 2.0),
            ref.get("rise_s", 0.5),
        ), initial
    if shape == "ramp_hold":
        return RampHoldReference(
            offset,
            0.05 if a is None else a,
            ref.get("start_s", 0.0),
            ref.get("ramp_s", 5.0),
            ref.get("blend_s", 1.0),
        ), initial
    if shape == "sines":
        terms = tuple((t["amplitude"], _omega("reference", t), t.get("phase", 0.0)) for t in ref["terms"])
        return SinesReference(offset, terms, ref.get("ramp_tau", 0.0)), initial
    return TableReference(offset, tuple(ref["t"]), tuple(ref["y"]), ref["file"]), initial
