"""``ailc trim``: an aircraft profile trimmed over a grid of true airspeed (m/s) x altitude (ft),
one job per point (:mod:`ailc.commands.trim.maps`), in memory or into a trim map folder; and the
grid machinery ``ailc envelope`` shares (:func:`map_profile`, :class:`MapResult`).

    import ailc
    t = ailc.trim("737", speeds="150:250:50", altitudes=[10000, 20000])  # in memory: a TrimResult
    print(t.table)                          # the table ailc trim prints (alpha at trim, deg)
    t.points[0].usable, t.to_pandas()       # each point's trim; one row per point (trim_map.csv)
    t.save("runs/trim_737")                 # the folder ailc trim writes
    ailc.trim("737", out=ailc.AUTO)         # into runs/trim_737

A trim map folder holds ``run.json`` (what it is), ``trim_map.csv`` (one row per point),
``trim_map.png`` and ``report.md`` (:mod:`ailc.commands.trim.report`). These fly JSBSim: the plant
class's ``trim_condition`` (:attr:`ailc.plants.base.Plant.trims`) does the work at each point.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, ClassVar, Sequence, TypeVar

from ailc.batch.runner import make_runner
from ailc.commands.inputs import Out, check_workers, list_text, named_folder, output_folder, resolve_target
from ailc.commands.result import CommandResult, into_folder
from ailc.commands.trim.maps import Grid, MapTarget, grid_from_options, grid_options, run_grid
from ailc.commands.trim.report import (
    TRIM_COLUMNS,
    map_rows,
    trim_figures,
    trim_headline,
    trim_table_text,
    write_trim_map,
)
from ailc.core.errors import AILCError
from ailc.core.progress import phase, showing
from ailc.core.registry import plant_class
from ailc.flying.results import require_pandas
from ailc.plants.facts import TrimResult as TrimPoint

__all__ = ["trim", "TrimResult", "MapResult", "TrimPoint", "map_profile", "map_target"]

#: a grid axis: numbers (m/s or ft), or the command line's LIST/RANGE text (``150:250:50``)
Axis = str | Sequence[float] | None


@dataclass(frozen=True, repr=False, kw_only=True)
class MapResult(CommandResult):
    """What a map of a profile over a grid holds: the profile's ``target`` (its label, its own
    condition, its Assumption-3 bounds), the ``plant_type`` and plant section ``plant`` mapped, the
    :class:`~ailc.commands.trim.maps.Grid`, every point's :class:`TrimPoint` (altitude-major,
    speed-minor, as ``grid.points``) and the job runner's ``engine`` in words (the report says it)."""

    document = "report.md"
    #: the folder's table of points, relative to it
    table_file: ClassVar[str] = ""
    #: the columns of that table (:meth:`to_pandas`)
    columns: ClassVar[tuple[str, ...]] = ()

    target: MapTarget
    plant_type: str
    plant: dict
    grid: Grid
    points: tuple[TrimPoint, ...]
    engine: str

    @property
    def usable(self) -> int:
        """How many points trim inside the profile's envelope and elevator limits."""
        return sum(p.usable for p in self.points)

    @property
    def table(self) -> str:
        """The text table the command line prints (altitude rows x airspeed columns)."""
        raise NotImplementedError

    def rows(self) -> list[dict[str, Any]]:
        """One mapping per grid point, as the folder's table holds it (:attr:`table_file`)."""
        return [dict(zip(self.columns, row)) for row in map_rows(list(self.points), self._envelope)]

    def to_pandas(self):
        """One row per grid point in the columns of the folder's table (trim_map.csv or
        envelope_map.csv: speeds m/s, altitudes ft, angles rad, ``trimmed``/``usable`` yes or no
        as there); needs pandas."""
        pd = require_pandas()
        return pd.DataFrame(map_rows(list(self.points), self._envelope), columns=list(self.columns))

    @property
    def _envelope(self) -> bool:
        return self.kind == "envelope"

    def _marker(self) -> dict:
        return {"profile": self.target.label}

    def __repr__(self) -> str:
        where = f"; {self.folder}" if self.folder is not None else "; in memory"
        return f"{type(self).__name__}({self.target.label}: {self.headline}{where})"


@dataclass(frozen=True, repr=False, kw_only=True)
class TrimResult(MapResult):
    """A trim map (:class:`MapResult`): where the profile trims, its alpha, elevator and throttle
    there, and why a point fails."""

    kind = "trim"
    table_file = "trim_map.csv"
    columns = tuple(TRIM_COLUMNS)

    @property
    def headline(self) -> str:
        return trim_headline(list(self.points))

    @property
    def table(self) -> str:
        return trim_table_text(self.grid, list(self.points))

    def summary(self) -> dict[str, Any]:
        """What trim_map.csv holds: the profile and one mapping per grid point (:data:`TRIM_COLUMNS`)."""
        return {"tool": "ailc", "kind": "trim", "profile": self.target.label, "points": self.rows()}

    def plot(self) -> list:
        """The heat maps of alpha, elevator and throttle at trim over the grid."""
        return [f.draw() for f in trim_figures(self.target, self.grid, list(self.points))]

    def _write(self, staging: Path, folder: Path) -> None:
        write_trim_map(staging, self.target, self.grid, list(self.points), self.engine)


def map_target(profile: str) -> tuple[str, dict]:
    """(plant type, ``plant`` mapping) that ``ailc trim`` and ``ailc envelope`` map: of a shipped
    profile's name, a profile file, or a scenario (file or shipped name) whose plant class trims
    (:attr:`Plant.trims`)."""
    t = resolve_target(str(profile))
    kind = t.plant["type"]
    if not plant_class(kind).trims:
        raise AILCError(
            f"{profile}: a {kind} scenario; ailc trim and ailc envelope map a JSBSim "
            "aircraft profile (a shipped name, a profile file, or a JSBSim scenario)"
        )
    return kind, {k: v for k, v in t.plant.items() if k != "type"}


def _said(kind: str, progress: bool) -> Callable[[int, int], None]:
    """``said(done, total)`` on stderr, at most once a second (and the last point)."""
    t0, last = time.perf_counter(), [-1.0]

    def said(done: int, total: int) -> None:
        now = time.perf_counter()
        if progress and (done == total or now - last[0] >= 1.0):
            last[0] = now
            sys.stderr.write(f"{kind}: {done}/{total} points ({now - t0:.1f} s)\n")

    return said


M = TypeVar("M", bound=MapResult)


def map_profile(
    kind: str,
    result: type[M],
    profile: str | Path,
    speeds: Axis,
    altitudes: Axis,
    workers: int | None,
    out: Out,
    progress: bool,
) -> M:
    """``ailc trim`` (``kind`` trim) or ``ailc envelope`` (envelope: each point linearised too):
    the profile over the grid, one job per point, as ``result`` (built from the fields of
    :class:`MapResult`), in memory or into the folder ``out`` (:data:`ailc.AUTO`:
    ``runs/<kind>_<profile name>``)."""
    with showing(progress):
        check_workers(workers)
        options = grid_options(list_text(speeds), list_text(altitudes))  # every argument before the work
        plant_type, cfg = map_target(str(profile))
        target = plant_class(plant_type).map_target(cfg)
        grid = grid_from_options(options, target)
        folder = output_folder(out, named_folder(kind, Path(str(cfg["aircraft"])).stem))

        def fly() -> M:
            with make_runner(workers, useful=len(grid.points)) as runner:
                phase(f"{kind}: {len(grid.points)} points on {runner.engine} (JSBSim trims each)")
                points = run_grid(
                    plant_type,
                    cfg,
                    None,
                    grid,
                    runner,
                    linearise=kind == "envelope",
                    progress=_said(kind, progress),
                )
                engine = runner.engine
            return result(
                target=target,
                plant_type=plant_type,
                plant=cfg,
                grid=grid,
                points=tuple(points),
                engine=engine,
            )

        if folder is None:
            return fly()
        return into_folder(
            folder, kind, fly, marker={"profile": target.label}, again=f"ailc {kind} {profile}"
        )


def trim(
    profile: str | Path,
    *,
    speeds: Axis = None,
    altitudes: Axis = None,
    workers: int | None = None,
    out: Out = None,
    progress: bool = False,
) -> TrimResult:
    """Trim an aircraft profile (a shipped name such as ``737``, a profile file, or a JSBSim
    scenario) over a grid of true airspeed ``speeds`` (m/s) x ``altitudes`` (ft): each a list of
    numbers or the command line's text (a LIST ``150,200,250`` or a RANGE ``start:stop:step``, stop
    included; default: 7 speeds around the profile's, 5 altitudes from 0 to twice its), one JSBSim
    trim per point on ``workers`` processes (default: the cores). In memory (``out`` None) or into
    the folder ``out`` (:data:`ailc.AUTO`: ``runs/trim_<profile name>``). ``progress``: say what is
    being done on stderr."""
    return map_profile("trim", TrimResult, profile, speeds, altitudes, workers, out, progress)
