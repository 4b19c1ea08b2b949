"""``ailc envelope``: the reduced model's parameters (JSBSim's linearisation at each trimmed point)
over a grid of true airspeed (m/s) x altitude (ft), and the Assumption-3 box that covers them, in
memory or into an envelope map folder. The grid machinery is ``ailc trim``'s
(:func:`ailc.commands.trim.map_profile`).

    import ailc
    e = ailc.envelope("737", speeds=[150, 200, 250], altitudes="10000,20000")  # in memory
    e.box, e.verdict, e.headline            # the covering box (Assumption3) and its verdict
    e.to_pandas()                           # one row per point (envelope_map.csv)
    e.save("runs/envelope_737")             # the folder ailc envelope writes

An envelope map folder holds ``run.json``, ``envelope_map.csv`` (one row per point),
``envelope.json`` (the box, its verdict and every point: :meth:`EnvelopeResult.summary`),
``envelope_map.png`` and ``report.md`` (:mod:`ailc.commands.trim.report`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ailc.commands.inputs import Out
from ailc.commands.trim import Axis, MapResult, map_profile
from ailc.commands.trim.report import (
    ENVELOPE_COLUMNS,
    box_verdict,
    envelope_figures,
    envelope_headline,
    envelope_summary,
    map_provenance,
    trim_table_text,
    write_envelope_map,
)
from ailc.plants.facts import Assumption3

__all__ = ["envelope", "EnvelopeResult"]


@dataclass(frozen=True, repr=False, kw_only=True)
class EnvelopeResult(MapResult):
    """An envelope map (:class:`~ailc.commands.trim.MapResult`, each usable point with its
    linearised reduced model): :attr:`box` covers them, :attr:`verdict` says whether the profile's
    own Assumption-3 box does."""

    kind = "envelope"
    summary_file = "envelope.json"
    table_file = "envelope_map.csv"
    columns = tuple(ENVELOPE_COLUMNS)

    @property
    def box(self) -> Assumption3 | None:
        """The Assumption-3 box covering every usable point, with the margin (None: no model)."""
        return box_verdict(list(self.points), self.target.bounds)[0]

    @property
    def verdict(self) -> tuple[str, ...]:
        """In words: the parameters' spans, the box, whether the profile's own box covers them."""
        return tuple(box_verdict(list(self.points), self.target.bounds)[1])

    @property
    def headline(self) -> str:
        return envelope_headline(list(self.points), self.box)

    @property
    def table(self) -> str:
        return trim_table_text(self.grid, list(self.points), "omega_n_radps", "short-period omega_n, rad/s")

    def summary(self) -> dict[str, Any]:
        """envelope.json's content (read back from the folder when it was written there)."""
        if self.folder is not None and (self.folder / self.summary_file).is_file():
            return json.loads((self.folder / self.summary_file).read_text())
        points = list(self.points)
        return envelope_summary(self.target, points, self.box, list(self.verdict), map_provenance())

    def plot(self) -> list:
        """The heat maps of the reduced model's parameters and the short period over the grid."""
        return [f.draw() for f in envelope_figures(self.target, self.grid, list(self.points))]

    def _write(self, staging: Path, folder: Path) -> None:
        write_envelope_map(staging, self.target, self.grid, list(self.points), self.engine)


def envelope(
    profile: str | Path,
    *,
    speeds: Axis = None,
    altitudes: Axis = None,
    workers: int | None = None,
    out: Out = None,
    progress: bool = False,
) -> EnvelopeResult:
    """Trim and linearise an aircraft profile (a shipped name such as ``737``, a profile file, or
    a JSBSim scenario) over a grid of true airspeed ``speeds`` (m/s) x ``altitudes`` (ft), each a
    list of numbers or the command line's text (as :func:`ailc.trim`), on ``workers`` processes
    (default: the cores); the Assumption-3 box that covers the points. In memory (``out`` None) or
    into the folder ``out`` (:data:`ailc.AUTO`: ``runs/envelope_<profile name>``). ``progress``:
    say what is being done on stderr."""
    return map_profile("envelope", EnvelopeResult, profile, speeds, altitudes, workers, out, progress)
