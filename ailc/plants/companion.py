"""A plant's companion: what a plant adds to judging and reporting, kept off its contract.

The Plant contract (:mod:`ailc.plants.base`) simulates; a plant class names its companion
(:attr:`Plant.companion`), a :class:`PlantCompanion` that holds the learning bar a campaign on
the plant must meet, its own findings on a campaign's trial rows, the report sections and
figures it adds, and its warnings before a campaign. Sections and figures are data
(:class:`Section`, :class:`TracePanels`), drawn by the report toolkit (:mod:`ailc.reports`), so
that a companion imports neither matplotlib nor the report modules. This module sits in the
vocabulary layer beside :mod:`ailc.core.findings`.
"""

from __future__ import annotations

from dataclasses import dataclass

from ailc.core.findings import Finding, LearningBar

__all__ = ["PlantCompanion", "Section", "Panel", "TracePanels", "sample_rows", "NO_COMPANION"]


@dataclass(frozen=True)
class Section:
    """A report section: ``## title``, a paragraph, and a table (``header``, ``rows``; none when
    ``header`` is empty)."""

    title: str
    text: str
    header: tuple[str, ...] = ()
    rows: tuple[tuple, ...] = ()


@dataclass(frozen=True)
class Panel:
    """One panel of a :class:`TracePanels` figure: a trace or telemetry column against t, its y
    label, and a horizontal line at ``hline`` (None: none) labelled ``hline_label``."""

    column: str
    ylabel: str
    hline: float | None = None
    hline_label: str = ""


@dataclass(frozen=True)
class TracePanels:
    """A figure of stacked panels sharing t: each :class:`Panel` over the kept ``trials`` (the
    first dashed, the others solid), saved as ``name`` with ``caption``."""

    name: str
    caption: str
    trials: tuple[int, ...]
    panels: tuple[Panel, ...]


class PlantCompanion:
    """What a plant adds beyond simulating (none of it by default): the :class:`LearningBar`
    of a campaign on it (None: the plant states none), its findings, report sections, figures,
    and warnings. ``result`` is a :class:`ailc.flying.results.CampaignResult`, ``facts`` a
    :class:`ailc.plants.facts.PlantFacts`."""

    def __init__(self, learning_bar: LearningBar | None = None):
        self.learning_bar = learning_bar

    def findings(self, rows: list[dict]) -> list[Finding]:
        """The plant's own verdicts on a campaign's trial rows."""
        return []

    def sections(self, result) -> list[Section]:
        """Sections the run report adds for this plant."""
        return []

    def figures(self, result) -> list[TracePanels]:
        """Figures the run report adds for this plant."""
        return []

    def advice(self, facts, reference) -> list[str]:
        """Warnings before a campaign (``ailc validate``) on what the plant can follow:
        ``reference`` is (N, 3) of y_r, y_r_dot, y_r_ddot (rad, rad/s, rad/s^2)."""
        return []


#: the companion of a plant that adds nothing
NO_COMPANION = PlantCompanion()


def sample_rows(n: int) -> list[int]:
    """Indices of rows to show of ``n``: the first 5, ~10 in between, the last 5."""
    if n <= 20:
        return list(range(n))
    mid = sorted(set(round(i * (n - 1) / 10) for i in range(1, 10)))
    return sorted(set(list(range(5)) + mid + list(range(n - 5, n))))
