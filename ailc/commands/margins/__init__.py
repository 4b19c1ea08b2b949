"""``ailc margins``: the time-delay and gain margins of a learning loop, trial by trial, measured in
simulation (:mod:`ailc.commands.margins.search`), in memory or into a margins folder.

    import ailc
    m = ailc.margins("paper_tuned", trials=5, workers=2)   # in memory: a MarginsResult, no file
    m.headline, m.verdict                                 # the verdict in words
    m.own.trials[0].delay_margin_s(m.own.dt)              # trial 1's time-delay margin (s)
    m.to_pandas()                                         # per controller and trial: s and dB
    m.save("runs/margins_pt")                             # the folder ailc margins writes
    ailc.margins("paper_tuned", at="1,3", out=ailc.AUTO)  # into runs/margins_paper_tuned

A margins folder holds ``run.json`` (what it is), ``margins.json`` (every number:
:meth:`MarginsResult.summary`), ``margins.md`` and ``margins.png``
(:mod:`ailc.commands.margins.report`).
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from ailc.batch.designs import baseline_scenarios, controller_list, plant_facts
from ailc.batch.runner import make_runner
from ailc.commands.inputs import (
    Out,
    check_trials,
    check_workers,
    list_text,
    load,
    named_folder,
    output_folder,
)
from ailc.commands.margins.search import (
    ControllerMargins,
    MarginSettings,
    NoMargins,
    default_trials,
    run_margins,
)
from ailc.commands.result import CommandResult, into_folder
from ailc.core import cmdargs
from ailc.core.errors import AILCError
from ailc.core.progress import showing
from ailc.core.registry import plant_simulators
from ailc.core.schema import LIMITS
from ailc.core.version import provenance
from ailc.flying.results import require_pandas
from ailc.scenario.file import Scenario

__all__ = ["margins", "MarginsResult", "ControllerMargins", "MarginSettings"]


@dataclass(frozen=True, repr=False, kw_only=True)
class MarginsResult(CommandResult):
    """The margins of a scenario's campaign at the trials ``at``: the
    :class:`~ailc.scenario.file.Scenario` measured, each controller's
    :class:`~ailc.commands.margins.search.ControllerMargins` (the scenario's own first, then the
    baselines' with ``with_baselines``), the baselines ``skipped`` as (controller, why: its nominal
    campaign diverged before the first trial measured), and the ``verdict`` of the scenario's own
    controller in words (the report's verdict lines)."""

    kind = "margins"
    document = "margins.md"
    summary_file = "margins.json"

    scenario: Scenario
    at: tuple[int, ...]
    results: tuple[ControllerMargins, ...]
    skipped: tuple[tuple[str, str], ...] = ()
    verdict: tuple[str, ...] = ()

    @property
    def own(self) -> ControllerMargins:
        """The margins of the scenario's own controller."""
        return self.results[0]

    @property
    def by_controller(self) -> dict[str, ControllerMargins]:
        """Each controller's margins by its kind (``ailc``, ``lqr``, ...)."""
        return {r.controller_kind: r for r in self.results}

    @property
    def source(self) -> str:
        """The scenario's file, as the report names it."""
        return self.scenario.source

    @property
    def headline(self) -> str:
        return self.verdict[-1] if self.verdict else ""

    def summary(self) -> dict[str, Any]:
        """margins.json's content (read back from the folder when it was written there)."""
        if self.folder is not None and (self.folder / self.summary_file).is_file():
            return json.loads((self.folder / self.summary_file).read_text())
        return _report().margins_summary(
            list(self.results), self.source, list(self.skipped), provenance(self._simulators())
        )

    def to_pandas(self):
        """One row per controller and trial measured: ``controller``, ``trial``, the time-delay
        margin ``delay_margin_s`` (s) and the gain margins ``gain_down_db``, ``gain_up_db`` (dB;
        None where no failure was found within the search's range); needs pandas."""
        pd = require_pandas()
        rows = []
        for r in self.results:
            for t in r.to_json()["trials"]:
                rows.append(
                    {"controller": r.controller_kind, **{k: t[k] for k in _COLUMNS}},
                )
        return pd.DataFrame(rows, columns=["controller", *_COLUMNS])

    def plot(self) -> list:
        """The report's figure (the margins against trial k, the yardsticks drawn in)."""
        return [f.draw() for f in _report().margins_figures(list(self.results))]

    def _simulators(self) -> tuple[str, ...]:
        return plant_simulators([self.scenario.plant_type])

    def _write(self, staging: Path, folder: Path) -> None:
        _report().write_margins_report(
            list(self.results), staging, self.source, list(self.skipped), simulators=self._simulators()
        )

    def _marker(self) -> dict:
        return {"scenario_source": os.path.abspath(self.scenario.source or ".")}

    def __repr__(self) -> str:
        where = f"; {self.folder}" if self.folder is not None else "; in memory"
        kinds = ", ".join(r.controller_kind for r in self.results)
        return f"MarginsResult({self.scenario.name!r}: {kinds} at trials {list(self.at)}{where})"


def _report():
    """:mod:`ailc.commands.margins.report`, imported when a result is written, drawn or judged."""
    from ailc.commands.margins import report  # deferred (matplotlib: a search's worker imports this package)

    return report


#: the per-trial columns of :meth:`MarginsResult.to_pandas`
_COLUMNS = ("trial", "delay_margin_s", "gain_down_db", "gain_up_db")


def count_of(trials: int | str | None) -> int | None:
    """``--trials``: a count of trials (an int, or the command line's text); the list of trials to
    measure is ``at``."""
    if trials is None or not isinstance(trials, str):
        if trials is not None:
            check_trials(trials)
        return trials
    if "," in trials or ":" in trials:
        raise AILCError(
            f"--trials: a count of trials, got {trials[:40]!r}; the trials to measure are given "
            f"with --at, e.g. --at {trials.strip()[:40]}"
        )
    return int(cmdargs.number(trials, "--trials", lo=1, hi=LIMITS["trials"].most, integer=True))


def settings_of(error_ratio: float | str | None) -> MarginSettings:
    """The search's settings with ``--error-ratio`` (a finite number > 1, or its text)."""
    if error_ratio is None:
        return MarginSettings()
    text = error_ratio if isinstance(error_ratio, str) else str(error_ratio)
    return MarginSettings(error_ratio=cmdargs.number(text, "--error-ratio", gt=1.0))


def trials_of(at: str | Sequence[int] | None, planned: int) -> tuple[int, ...]:
    """The trials to measure: ``at`` (trial numbers within the campaign's 1..``planned``: a list,
    or the command line's LIST/RANGE text), else 1 and four spread up to the last."""
    if at is None:
        return tuple(default_trials(planned))
    return tuple(
        cmdargs.values(
            list_text(at),
            "--at",
            lo=1,
            hi=planned,
            most=planned,
            integer=True,
            how=f"trial numbers within the campaign's 1..{planned}: a list such as "
            "1,10,50 or a range start:stop:step such as 1:400:100",
        )
    )


def margins(
    scenario: Scenario | str | Path,
    *,
    at: str | Sequence[int] | None = None,
    trials: int | str | None = None,
    overrides: dict[str, Any] | None = None,
    error_ratio: float | str | None = None,
    with_baselines: bool = False,
    workers: int | None = None,
    dask: str | None = None,
    out: Out = None,
    progress: bool = False,
) -> MarginsResult:
    """The time-delay (s) and gain (dB) margins of a scenario's learning loop (a
    :class:`Scenario`, a file, or a shipped scenario's name, with ``trials`` in the campaign and
    dotted-key ``overrides``) at the trials ``at`` (a list of trial numbers or its text ``1,10,50``
    / ``1:400:100``; default: 1 and four spread up to the last): a trial fails beyond
    ``error_ratio`` x the nominal max|z1| (default 2); ``with_baselines``: also the baselines'
    margins; the searches on ``workers`` processes (default: the cores) or on the Dask cluster
    ``dask``. In memory (``out`` None) or into the folder ``out`` (:data:`ailc.AUTO`:
    ``runs/margins_<name>``). ``progress``: say what is being done on stderr."""
    with showing(progress):
        count = count_of(trials)  # every argument before the work
        settings = settings_of(error_ratio)
        check_workers(workers)
        s = load(scenario, trials=count, overrides=overrides)
        ks = trials_of(at, s.trials)
        folder = output_folder(out, named_folder("margins", s.name))
        scenarios = [s]
        if with_baselines:
            kinds = controller_list(None, s.controller_type)
            scenarios = list(baseline_scenarios(s, kinds, plant_facts(s)).values())
        if folder is None:
            return _measure(s, scenarios, ks, settings, workers, dask, progress)

        again = f"ailc margins {scenario if isinstance(scenario, (str, Path)) else s.source or s.name}"
        return into_folder(
            folder,
            "margins",
            lambda: _measure(s, scenarios, ks, settings, workers, dask, progress),
            scenario=s,
            again=again,
        )


def _measure(
    own: Scenario,
    scenarios: list[Scenario],
    at: tuple[int, ...],
    settings: MarginSettings,
    workers: int | None,
    dask: str | None,
    progress: bool,
) -> MarginsResult:
    """Every controller's margins on one runner; a baseline whose nominal campaign diverges before
    the first trial measured is skipped (the scenario's own: :class:`NoMargins`, an AILCError)."""
    results, skipped = [], []
    with make_runner(workers, dask=dask) as runner:
        for s in scenarios:

            def said(done: int, total: int, kind: str = s.controller_type) -> None:
                if progress:
                    sys.stderr.write(f"margins ({kind}): {done}/{total} searches\n")

            try:
                results.append(run_margins(s, list(at), runner, settings, said))
            except NoMargins as err:
                if s is own:
                    raise
                skipped.append((s.controller_type, str(err)))
    return MarginsResult(
        scenario=own,
        at=at,
        results=tuple(results),
        skipped=tuple(skipped),
        verdict=tuple(_report().verdict(results[0])),
    )
