"""``ailc baselines``: the scenario's own controller against the baselines (``ailc_no_learning``,
``pd_ilc``, ``lqr``, ``pid``, each with its default design drawn from the plant's facts), on the
same plant; with ``tune``, every controller's design knobs tuned with the same optimiser and
budget; with ``sweep``, every controller over the same cases of a sweep.

    import ailc
    r = ailc.baselines("paper_tuned", trials=5)        # in memory: a BaselinesResult, no file written
    r.headline, r.to_pandas()                           # the verdicts, the per-controller numbers
    r.campaigns["lqr"].rows, r.diagnoses["lqr"]         # each controller's campaign and its judgement
    r.save("runs/bl")                                   # the folder ailc baselines writes
    t = ailc.baselines("paper_tuned", trials=3, tune=8)  # t.tuning: default against tuned
    w = ailc.baselines("paper_tuned", sweep="paper_tuned_assumption3", out=ailc.AUTO)
    w.pass_rates, w.comparisons["pid"]["losses"]       # a BaselineSweepResult

A comparison's folder holds one run folder per controller (``<controller>/``, as ``ailc run``
writes it, resumable with ``ailc run --resume``), ``baselines_plan.json``, ``baselines.json``
(every number), ``baselines.md`` with its figures, and with ``tune`` ``tuning.json``,
``tuning.md`` and ``tuning/<controller>/eNNNN.yaml`` (each evaluation's scenario). A sweep's
folder holds ``cases/`` (each flown case's scenario and row), ``baselines_sweep.csv``, ``.json``,
``.md`` and its figure. Units: rad, rad/s, s, m/s.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ailc.batch.cases import Case, load_sweep
from ailc.batch.designs import baseline_scenarios, controller_list, plant_facts
from ailc.batch.runner import make_runner
from ailc.batch.sweep import SweepOutcome
from ailc.commands.baselines.campaigns import baselines_summary, fly_baselines, write_baselines
from ailc.commands.baselines.sweep import (
    BaselineSweep,
    baseline_sweep_spec,
    fly_baseline_sweep,
    sweep_summary,
    write_baseline_sweep,
    write_cases,
)
from ailc.commands.baselines.tuning import Tuning, run_tuning, tune_budget, tuned_headline, write_tuning
from ailc.commands.inputs import Out, check_workers, load, load_file, named_folder, output_folder
from ailc.commands.result import CommandResult, write_folder
from ailc.core.catalog import find_sweep
from ailc.core.errors import AILCError
from ailc.core.findings import Diagnosis
from ailc.core.progress import Count, phase, showing
from ailc.flying.results import CampaignResult, require_pandas
from ailc.plants.facts import PlantFacts
from ailc.reports.run import judge_run
from ailc.scenario.file import Scenario

__all__ = ["baselines", "BaselinesResult", "BaselineSweepResult"]


@dataclass(frozen=True, repr=False, kw_only=True)
class BaselinesResult(CommandResult):
    """The comparison: the scenario read (``scenario``), each controller's scenario, campaign
    (:class:`~ailc.flying.results.CampaignResult`) and judgement (:class:`~ailc.core.findings.Diagnosis`),
    keyed by controller, the scenario's own first; ``comparison``: every number, what
    ``baselines.json`` holds (the verdicts, the table's numbers, the designs); ``tuning``: with
    ``tune``, every controller's tuning (what ``tuning.json`` holds: ``tuning.summary``)."""

    kind = "baselines"
    document = "baselines.md"
    summary_file = "baselines.json"

    scenario: Scenario
    scenarios: dict[str, Scenario]
    campaigns: dict[str, CampaignResult]
    diagnoses: dict[str, Diagnosis]
    comparison: dict[str, Any]
    tuning: Tuning | None = None

    @property
    def controllers(self) -> list[str]:
        """The controllers flown, the scenario's own first."""
        return list(self.scenarios)

    @property
    def exit_code(self) -> int:
        """0 when every controller's campaign ran every trial, 1 when one stopped on a diverged trial."""
        return int(self.comparison["exit_code"])

    @property
    def missed(self) -> bool:
        """Whether the scenario's own controller missed its learning bar."""
        return bool(self.comparison["missed_bar"])

    @property
    def headline(self) -> str:
        """Each baseline beaten or not (last-trial rms z1 ratio); with the tuning, default ->
        tuned last-trial rms z1 (rad) per controller."""
        line = self.comparison["headline"]
        return line if self.tuning is None else tuned_headline(line, self.tuning.summary)

    def summary(self) -> dict[str, Any]:
        """baselines.json's content (a copy)."""
        return copy.deepcopy(self.comparison)

    def to_pandas(self):
        """The per-controller numbers (baselines.json's ``numbers`` without the per-trial series),
        one row per controller; needs pandas."""
        pd = require_pandas()
        return pd.DataFrame(
            {
                k: {n: v for n, v in d.items() if not isinstance(v, (dict, list))}
                for k, d in self.comparison["numbers"].items()
            }
        ).T

    def plot(self) -> list:
        """baselines.md's figures: the learning curves, the last trials, the control effort."""
        # deferred (start-up): matplotlib, when figures are drawn
        from ailc.commands.baselines.report import baselines_figures

        return [f.draw() for f in baselines_figures(self.comparison, self.campaigns)]

    def _write(self, staging: Path, folder: Path) -> None:
        write_baselines(staging, self.scenarios, self.campaigns, self.diagnoses, self.comparison)
        if self.tuning is not None:
            write_tuning(staging, self.tuning)

    def _marker(self) -> dict:
        return {"scenario_source": os.path.abspath(self.scenario.source or ".")}


@dataclass(frozen=True, repr=False, kw_only=True)
class BaselineSweepResult(CommandResult):
    """Every controller over the same cases of a sweep: the scenario read, ``plan`` (the sweep as
    given and as flown, with ``controller.type`` its first axis), the flown ``cases`` and their
    rows (``flown``), each controller's rows in the sweep's case order (``rows``, each with its
    case id as given, ``case``, and as flown, ``flown_case``), and ``comparison``: every number,
    what ``baselines_sweep.json`` holds (pass rates with their bounds, wins and losses)."""

    kind = "baselines_sweep"
    document = "baselines_sweep.md"
    summary_file = "baselines_sweep.json"

    scenario: Scenario
    plan: BaselineSweep
    cases: list[Case]
    flown: SweepOutcome
    rows: dict[str, list[dict[str, Any]]]
    comparison: dict[str, Any]

    @property
    def controllers(self) -> list[str]:
        """The controllers flown, the scenario's own first."""
        return list(self.plan.kinds)

    @property
    def pass_rates(self) -> dict[str, float]:
        """Each controller's pass rate over the cases (0..1)."""
        return {k: s["pass_rate"] for k, s in self.comparison["controllers_summary"].items()}

    @property
    def comparisons(self) -> dict[str, dict[str, list[str]]]:
        """Per baseline the cases (ids as given) the scenario's own controller wins, loses and ties
        (``wins``, ``losses``, ``ties``)."""
        return self.comparison["comparisons"]

    @property
    def exit_code(self) -> int:
        return int(self.comparison["exit_code"])

    @property
    def missed(self) -> bool:
        """Whether a case of the scenario's own controller missed the sweep's pass criteria."""
        return bool(self.comparison["missed_bar"])

    @property
    def headline(self) -> str:
        return self.comparison["headline"]

    def summary(self) -> dict[str, Any]:
        """baselines_sweep.json's content (a copy)."""
        return copy.deepcopy(self.comparison)

    def to_pandas(self):
        """Every case of every controller (baselines_sweep.csv's rows), indexed by controller and
        case; needs pandas."""
        pd = require_pandas()
        table = [{"controller": k, **r} for k in self.controllers for r in self.rows[k]]
        return pd.DataFrame(table).set_index(["controller", "case"])

    def plot(self) -> list:
        """baselines_sweep.md's figure (each case's last-trial rms z1, own against each baseline)."""
        # deferred (start-up): matplotlib, when figures are drawn
        from ailc.commands.baselines.sweep_report import baseline_sweep_figures

        return [f.draw() for f in baseline_sweep_figures(self.comparison, self.rows)]

    def _write(self, staging: Path, folder: Path) -> None:
        write_cases(staging, self.cases, self.flown)
        write_baseline_sweep(staging, self.plan, self.flown, self.comparison, self.rows, str(folder))

    def _marker(self) -> dict:
        return {"scenario_source": os.path.abspath(self.scenario.source or ".")}


def baselines(
    scenario: Scenario | str | Path,
    *,
    trials: int | None = None,
    overrides: dict[str, Any] | None = None,
    controllers: list[str] | str | None = None,
    workers: int | None = None,
    sweep: str | Path | None = None,
    tune: int | str | None = None,
    dask: str | None = None,
    out: Out = None,
    progress: bool = False,
) -> BaselinesResult | BaselineSweepResult:
    """Fly the scenario (a :class:`Scenario`, a file, or a shipped scenario's name, with ``trials``
    and dotted-key ``overrides``) with its own controller and each baseline of ``controllers``
    (names, or the command line's comma-separated text; default: all), one campaign each on
    ``workers`` processes, and compare them: a :class:`BaselinesResult`. ``tune``: also tune each
    controller's design knobs within that many campaigns (a whole number; the command line's
    text is read as ``--tune``), on ``dask`` (a scheduler's address) if given.

    ``sweep`` (a sweep file, or a shipped sweep's name): instead, every controller over the same
    cases of that sweep around the scenario, on ``workers`` processes or ``dask``: a
    :class:`BaselineSweepResult` (its cases flown into ``out`` as they finish, or in memory).

    ``out``: None (the result in memory, nothing written), a folder, or :data:`ailc.AUTO`
    (``runs/baselines_<scenario name>``, ``runs/baselines_sweep_<sweep name>``). ``progress``:
    say what is being done on stderr. Bad input raises AILCError with the command line's message."""
    with showing(progress):
        s = load(scenario, trials=trials, overrides=overrides)
        check_workers(workers)
        budget = tune_budget(None if tune is None else str(tune))
        kinds = controller_list(_names(controllers), s.controller_type)
        if sweep is not None:
            if budget is not None:
                raise AILCError(
                    "--tune and --sweep: one at a time (the sweep flies each controller's default design)"
                )
            _flies_its_file(scenario, s, overrides)
            return _sweep(s, kinds, str(sweep), trials, workers, dask, out, progress, _named(scenario))
        if dask is not None and budget is None:
            raise AILCError(
                "--dask: only with --sweep or --tune (the plain comparison flies one campaign per controller)"
            )
        facts = plant_facts(s)
        scenarios = baseline_scenarios(s, kinds, facts)
        folder = output_folder(out, named_folder("baselines", s.name))
        fly = functools.partial(_compare, s, scenarios, facts, budget, workers, dask, progress, folder)
        if folder is None:
            return fly(None)
        again = f"ailc baselines {_named(scenario)}"
        return dataclasses.replace(
            write_folder(folder, "baselines", fly, scenario=s, again=again), folder=folder
        )


def _compare(
    s: Scenario,
    scenarios: dict[str, Scenario],
    facts: PlantFacts,
    budget: int | None,
    workers: int | None,
    dask: str | None,
    progress: bool,
    folder: Path | None,
    staging: Path | None,
) -> BaselinesResult:
    """Every controller's campaign, the comparison and the tuning (``budget``), each part written
    into ``staging`` (unless None: in memory), the new folder ``folder``, as soon as it is done."""
    campaigns = fly_baselines(scenarios, workers=workers, quiet=not progress)
    if staging is not None:
        phase("baselines: writing the report")
    result = BaselinesResult(
        scenario=s,
        scenarios=scenarios,
        campaigns=campaigns,
        diagnoses={k: judge_run(campaigns[k], sk) for k, sk in scenarios.items()},
        comparison=baselines_summary(scenarios, campaigns),
    )
    if staging is not None and folder is not None:
        result._write(staging, folder)
    if budget is None:
        return result
    tuning = run_tuning(scenarios, facts, budget, workers=workers, dask=dask)
    if staging is not None:
        write_tuning(staging, tuning)
    return dataclasses.replace(result, tuning=tuning)


def _sweep(
    s: Scenario,
    kinds: list[str],
    sweep: str,
    trials: int | None,
    workers: int | None,
    dask: str | None,
    out: Out,
    progress: bool,
    named: str,
) -> BaselineSweepResult:
    """``--sweep``: every controller over the same cases, into the folder ``out``."""
    if not sweep.strip():
        raise AILCError("--sweep: must not be empty")
    bs = baseline_sweep_spec(load_sweep(find_sweep(sweep), trials), s, kinds, trials)
    phase(f"baselines: {len(kinds)} controllers' default designs beside {s.name}")
    cases = bs.spec.cases()  # every case validated before anything is written
    folder = output_folder(out, named_folder("baselines_sweep", bs.sweep.name))

    def fly(staging: Path | None) -> BaselineSweepResult:
        with make_runner(workers, useful=len(cases), dask=dask) as runner:
            phase(
                f"baselines: {len(cases) // len(kinds)} cases x {len(kinds)} controllers of "
                f"{bs.spec.base.trials} trials on {runner.engine}"
            )
            count = Count("baselines", "cases", workers=runner.workers, quiet=not progress)
            flown = fly_baseline_sweep(bs, cases, staging, runner, count)
        comparison, rows = sweep_summary(bs, cases, flown)
        if staging is not None:
            write_baseline_sweep(staging, bs, flown, comparison, rows, str(folder))
        return BaselineSweepResult(
            scenario=s, plan=bs, cases=cases, flown=flown, rows=rows, comparison=comparison
        )

    if folder is None:
        return fly(None)

    again = f"ailc baselines {named} --sweep {sweep}"
    result = write_folder(folder, "baselines_sweep", fly, scenario=s, again=again)
    return dataclasses.replace(result, folder=folder)


def _names(controllers: list[str] | str | None) -> str | None:
    """``controllers`` as the command line's comma-separated text (None: all)."""
    if controllers is None or isinstance(controllers, str):
        return controllers
    if isinstance(controllers, (list, tuple)) and all(isinstance(n, str) for n in controllers):
        return ",".join(controllers)
    raise AILCError(f"--controllers: a list of controller names, got {controllers!r}")


def _named(scenario: Scenario | str | Path) -> str:
    """The scenario as the command line names it (to run the command again)."""
    if isinstance(scenario, Scenario):
        return str(scenario.source or scenario.name)
    return str(scenario)


def _flies_its_file(given: Scenario | str | Path, s: Scenario, overrides: dict[str, Any] | None) -> None:
    """A sweep flies around the scenario's file (its base): refuse a scenario that is not its
    file as read (overrides, or a Scenario changed in memory), whose changes it would drop."""
    why = "overrides= are" if overrides else ""
    if not why and isinstance(given, Scenario):
        try:
            same = _keys(load_file(Path(str(s.source))).raw) == _keys(s.raw)
        except (AILCError, OSError):
            same = False
        why = "" if same else "a Scenario changed in memory (or without its file) is"
    if why:
        raise AILCError(
            f"ailc.baselines(sweep=...): the sweep flies around the scenario's file; {why} not "
            "applied to it: write them into a scenario file, or vary them as the sweep's keys"
        )


def _keys(raw: dict) -> dict:
    """A scenario's mapping without its trials (which the sweep takes apart)."""
    return {k: v for k, v in raw.items() if k != "trials"}
