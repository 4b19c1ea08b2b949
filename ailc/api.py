"""The Python API for notebooks and scripts: the same campaign, results and report as the
command line, without it.

    import ailc
    s = ailc.load("paper_tuned", trials=20, overrides={"controller.c1": 25})
    r = ailc.run(s)                         # a CampaignResult (rows, traces, estimates)
    r.column("rms_z1"); r.traces[1]["z1"]   # per-trial numbers (rad); a kept trace
    d = ailc.diagnose(r, s)                 # the verdicts the run report states
    for f in ailc.figures(r): f.draw()      # the report's figures as matplotlib figures

``ailc.run(s, out="runs/x")`` writes a whole run folder, as ``ailc run`` does. Errors are
:class:`ailc.errors.AILCError` with the one-line text the command line prints.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .campaign import run_campaign
from .catalog import find_scenario
from .findings import Diagnosis
from .progress import Progress
from .report.run import run_figures
from .results import CampaignResult
from .runfolder import fly_into, prepare
from .scenario import Scenario, load_scenario
from .verdicts import diagnose as _diagnose

__all__ = ["load", "run", "diagnose", "figures"]


def load(scenario: str | Path, *, trials: int | None = None, overrides: dict[str, Any] | None = None
         ) -> Scenario:
    """A scenario from a file or a shipped name, with ``trials`` and dotted-key ``overrides``
    (``{"plant.params.M_delta": 2.0}``) applied and validated."""
    s = load_scenario(find_scenario(str(scenario)))
    changes = dict(overrides or {})
    if trials is not None:
        changes["trials"] = trials
    return s.with_overrides(changes) if changes else s


def run(scenario: Scenario | str | Path, *, trials: int | None = None,
        overrides: dict[str, Any] | None = None, out: str | Path | None = None,
        progress: bool = False) -> CampaignResult:
    """Fly the scenario's campaign (a :class:`Scenario`, a file or a shipped name); in memory,
    or into the run folder ``out`` with its report. Returns the :class:`CampaignResult`."""
    s = scenario if isinstance(scenario, Scenario) else load(scenario)
    if trials is not None or overrides:
        s = s.with_overrides({**(overrides or {}), **({"trials": trials} if trials is not None else {})})
    callback = Progress() if progress else None
    if out is None:
        return run_campaign(s, progress=callback)
    prepare(Path(out), s)
    return fly_into(s, Path(out), progress=callback)[0]


def diagnose(result: CampaignResult, scenario: Scenario) -> Diagnosis:
    """The verdicts on a campaign, as its run report states them."""
    return _diagnose(result, scenario)


def figures(result: CampaignResult) -> list:
    """The run report's figures (:class:`ailc.report.figures.Figure`: ``name``, ``caption``,
    ``draw()`` -> a matplotlib figure)."""
    return run_figures(result)
