"""Trim and envelope maps: an aircraft profile trimmed (and linearised) over a grid of true
airspeed (m/s) x altitude (ft).

``ailc trim PROFILE`` and ``ailc envelope PROFILE`` (:mod:`ailc.cli`) parse the grid with
:func:`parse_grid` (a LIST ``150,200,250`` or a RANGE ``start:stop:step``, stop included),
run one job per grid point on the one job runner (:mod:`ailc.batch.runner`): the plant class's
``trim_condition`` classmethod (the JSBSim plant's, reached through
:func:`ailc.core.registry.plant_class`) returns a :class:`TrimResult` per point; and
:mod:`ailc.commands.trim.report` writes the folder (table, figures, report).

The envelope map adds, at every point that trims, the reduced model's parameters from the
plant's linearisation (what ``ailc identify`` uses for the twin: :meth:`Identification.twin`),
the short-period frequency and damping of their (alpha, q) matrix
(:func:`ailc.scenario.twin.model_properties`), and the Assumption-3 box that covers every trimmed
point (:func:`covering_box`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

from ailc.core import cmdargs
from ailc.core.errors import AILCError
from ailc.core.registry import plant_class
from ailc.plants.facts import Assumption3, MapTarget, TrimResult

__all__ = [
    "TrimResult",
    "MapTarget",
    "Grid",
    "parse_grid",
    "default_grid",
    "grid_options",
    "grid_from_options",
    "check_size",
    "GRID_MOST",
    "run_grid",
    "covering_box",
    "BOX_MARGIN",
]

#: the most grid points a map takes (each is one JSBSim load and trim, a few tens of ms; an
#: envelope point also linearises)
GRID_MOST = 2000
#: the margin the covering Assumption-3 box leaves around the trimmed points' a1 and a3 (fraction)
BOX_MARGIN = 0.10


@dataclass(frozen=True)
class Grid:
    """The grid: true airspeeds (m/s) and altitudes (ft), each ascending and distinct."""

    speeds_mps: tuple[float, ...]
    altitudes_ft: tuple[float, ...]
    points: tuple[tuple[float, float], ...] = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "points", tuple((v, h) for h in self.altitudes_ft for v in self.speeds_mps))


def parse_grid(text: str, option: str, *, lo: float, hi: float, unit: str) -> tuple[float, ...]:
    """The values of ``option`` (``--speeds``): a LIST ``150,200,250``, a RANGE
    ``start:stop:step`` (stop included when the steps reach it), or a list of both
    (``80,150:250:50``), each in [lo, hi] ``unit``, at most :data:`GRID_MOST`; sorted, distinct
    (the one parser of command-line lists, :func:`ailc.core.cmdargs.values`). A one-line AILCError
    otherwise."""
    return cmdargs.values(text, option, lo=lo, hi=hi, most=GRID_MOST, unit=unit)


def default_grid(VT_mps: float, altitude_ft: float, floor_ft: float = 0.0) -> Grid:
    """The grid around a profile's condition: 7 airspeeds from 0.5 to 1.25 x VT, 5 altitudes
    from 0 to 2 x the altitude (at least 10,000 ft; steps rounded to 5 m/s and 1,000 ft), the
    lowest raised to ``floor_ft`` (rounded up to 1,000 ft; the envelope's minimum height)."""
    dv = max(5.0, 5.0 * round(VT_mps / 8 / 5.0))
    speeds = tuple(v for v in (VT_mps + dv * k for k in range(-4, 3)) if v > 0)
    top = max(10000.0, 2.0 * altitude_ft)
    dh = max(1000.0, 1000.0 * round(top / 4 / 1000.0))
    floor = min(1000.0 * math.ceil(floor_ft / 1000.0 - 1e-9), altitude_ft)
    alts = tuple(sorted({max(floor, altitude_ft + dh * k) for k in range(-2, 3)}))
    return Grid(speeds, alts)


def grid_options(speeds: str | None, altitudes: str | None) -> tuple[tuple | None, tuple | None]:
    """``--speeds`` (m/s) and ``--altitudes`` (ft) parsed (:func:`parse_grid`); None where not given."""
    return (
        None if speeds is None else parse_grid(speeds, "--speeds", lo=1.0, hi=1000.0, unit="m/s"),
        None
        if altitudes is None
        else parse_grid(altitudes, "--altitudes", lo=-1000.0, hi=100000.0, unit="ft"),
    )


def grid_from_options(options: tuple[tuple | None, tuple | None], target: MapTarget) -> Grid:
    """The grid of :func:`grid_options`, each axis not given from :func:`default_grid` around
    the profile's condition."""
    d = default_grid(target.VT_mps, target.altitude_ft, target.floor_ft)
    grid = Grid(options[0] or d.speeds_mps, options[1] or d.altitudes_ft)
    check_size(grid)
    return grid


def check_size(grid: Grid) -> None:
    """At most :data:`GRID_MOST` points."""
    if len(grid.points) > GRID_MOST:
        raise AILCError(f"--speeds x --altitudes: {len(grid.points)} grid points; at most {GRID_MOST}")


def run_grid(
    plant_type: str,
    cfg: dict,
    base_dir: str | None,
    grid: Grid,
    runner,
    *,
    linearise: bool = False,
    progress=None,
) -> list[TrimResult]:
    """Every grid point's :class:`TrimResult` (altitude-major, speed-minor order), one job per
    point on ``runner`` (the plant class's ``trim_condition``); ``progress(done, total)`` after
    each finished point."""
    check_size(grid)
    # the job is the plant class's own classmethod: a worker imports the plant's module, not this
    # package (whose result types import the report toolkit and the campaign's compiled code)
    job = functools.partial(
        plant_class(plant_type).trim_condition,
        base_dir=Path(base_dir) if base_dir else None,
        linearise=linearise,
    )
    futures = {runner.submit(job, cfg, v, h): i for i, (v, h) in enumerate(grid.points)}
    out: dict[int, TrimResult] = {}  # grid index -> its result, as they finish
    for done, f in enumerate(runner.as_completed(futures), 1):
        out[futures[f]] = f.result()
        if progress is not None:
            progress(done, len(futures))
    return [out[i] for i in range(len(futures))]


def covering_box(results: list[TrimResult], margin: float = BOX_MARGIN) -> Assumption3 | None:
    """The Assumption-3 box [a1_min, a1_max] x [a3_min, a3_max] (a1 = Lbar_a, a3 = M_delta)
    that covers every usable point's linearisation, widened by ``margin`` (fraction) on both
    sides (the low ends kept > 0); None when no point has a model."""
    models = [r.model for r in results if r.usable and r.model is not None]
    if not models:
        return None
    a1 = [m.Lbar_a for m in models]
    a3 = [m.M_delta for m in models]
    if min(a1) <= 0 or min(a3) <= 0:
        return Assumption3(min(a1), max(a1), min(a3), max(a3))  # Assumption 3 fails: say it as is
    return Assumption3(
        min(a1) * (1 - margin), max(a1) * (1 + margin), min(a3) * (1 - margin), max(a3) * (1 + margin)
    )
