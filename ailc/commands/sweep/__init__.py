"""``ailc sweep``: a grid and/or Monte Carlo of whole campaigns on the one job runner, its pass rate
with a confidence bound, the kept cases' runs and one report, in memory or into a sweep folder
(resumable).

    import ailc
    s = ailc.sweep("paper_tuned_assumption3", trials=20)   # in memory: a SweepResult, nothing written
    s.passes.passed, s.headline, s.to_pandas()             # the pass summary, the rows by case
    s.runs                                                 # the kept cases' runs (keep: all / worst N)
    s.save("runs/sw")                                      # the sweep folder ailc sweep writes
    ailc.sweep("paper_tuned_assumption3", out=ailc.AUTO)   # into runs/sweep_<name>, resumable
    ailc.sweep(resume="runs/sweep_paper_tuned_assumption3")  # ailc sweep --resume DIR

A sweep folder holds the plan, each case's scenario and row (``cases/``: a case's row is written
when it finishes, what a resume keeps), ``sweep.csv``, ``sweep.json``, ``sweep.md`` with its
figures and ``runs/`` for the kept cases (:mod:`ailc.batch.sweep`); a sweep saved from memory
gives the same files as one flown into the folder.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ailc.batch.case import scenario_of as case_scenario
from ailc.batch.cases import Case, SweepSpec, load_sweep
from ailc.batch.runner import make_runner
from ailc.batch.sensitivity import Indices
from ailc.batch.sweep import (
    PLAN,
    PassSummary,
    SweepOutcome,
    case_source,
    check_free,
    clean_sweep,
    keep_flights,
    keep_runs,
    kept_cases,
    load_plan,
    new_sweep_folder,
    pass_summary,
    planned_trials,
    run_sweep,
    sweep_json,
    write_plan,
    write_records,
    write_results,
)
from ailc.commands.inputs import Out, check_trials, check_workers, named_folder, output_folder, path_arg
from ailc.commands.result import CommandResult, interrupt_message, write_folder, write_page
from ailc.commands.run import RunResult, open_run
from ailc.commands.sweep.report import sweep_figures, write_sweep_report
from ailc.commands.sweep.sensitivity import sobol_indices
from ailc.core.catalog import find_sweep
from ailc.core.errors import AILCError
from ailc.core.progress import Count, phase, showing
from ailc.flying.results import require_pandas
from ailc.flying.store import hold_folder
from ailc.reports.run import write_run_report
from ailc.reports.runfolder import prepare, write_campaign
from ailc.scenario.file import Scenario

__all__ = ["sweep", "SweepResult", "PassSummary"]


@dataclass(frozen=True, repr=False, kw_only=True)
class SweepResult(CommandResult):
    """A sweep: its :class:`~ailc.batch.cases.SweepSpec` and cases, every case's row in case order
    (``outcome``: :class:`~ailc.batch.sweep.SweepOutcome`; units: rad, rad/s, m/s), the pass summary
    (``passes``: sweep.json's ``summary``), the cases whose runs it keeps (``kept``, case order;
    :meth:`run`, :attr:`runs`), the Sobol' indices (``sobol``, when the sweep asks for
    ``sensitivity: sobol``) and the trials per case the sweep was given (``trials``, None: its
    own), as its plan records them."""

    kind = "sweep"
    document = "sweep.md"
    summary_file = "sweep.json"

    spec: SweepSpec
    cases: tuple[Case, ...]
    outcome: SweepOutcome
    passes: PassSummary
    kept: tuple[str, ...] = ()
    #: the kept cases' runs in memory (a result read from its folder reads them there: :meth:`run`)
    kept_runs: dict[str, RunResult] = field(default_factory=dict)
    sobol: tuple[Indices, ...] = ()
    trials: int | None = None

    @property
    def rows(self) -> list[dict]:
        """Every case's row (the columns of sweep.csv), in case order."""
        return self.outcome.rows

    @property
    def columns(self) -> list[str]:
        """sweep.csv's columns: the case, the varied keys, the measured columns."""
        return self.outcome.columns

    @property
    def missed(self) -> bool:
        """Whether a case failed its pass criteria (``--strict`` exits 4 then)."""
        return self.passes.passed < self.passes.cases

    @property
    def headline(self) -> str:
        s = self.passes
        return (
            f"{s.passed} of {s.cases} cases pass ({s.errors} errors, {s.diverged} diverged); "
            f"pass rate >= {100 * s.pass_rate_lower_95:.3g}% at 95% confidence"
        )

    def run(self, case: str) -> RunResult:
        """The kept run of case ``case`` (``c0003``): in memory, or read from the folder's
        ``runs/<case>``."""
        if case in self.kept_runs:
            return self.kept_runs[case]
        if case not in self.kept or self.folder is None:
            kept = ", ".join(self.kept) or "none"
            raise AILCError(f"case {case}: its run is not kept by sweep {self.spec.name} (kept: {kept})")
        return open_run(self.folder / "runs" / case)

    @property
    def runs(self) -> dict[str, RunResult]:
        """Every kept case's run, by case (read from the folder when not in memory)."""
        return {c: self.run(c) for c in self.kept}

    def summary(self) -> dict[str, Any]:
        """sweep.json's content (read back from the folder when it was written there)."""
        if self.folder is not None and (self.folder / self.summary_file).is_file():
            return json.loads((self.folder / self.summary_file).read_text())
        return sweep_json(self.outcome)

    def to_pandas(self):
        """The rows (sweep.csv) as a DataFrame indexed by case; needs pandas."""
        return require_pandas().DataFrame(self.rows).set_index("case")

    def plot(self) -> list:
        """The report's figures: the learning ratio against each key, over a two-key grid, its
        histogram, the Sobol' indices."""
        return [f.draw() for f in sweep_figures(self.outcome, self.sobol)]

    def save(self, folder: str | Path) -> SweepResult:
        """Write the sweep folder ``ailc sweep`` writes into ``folder`` (module docstring): the
        same plan, case files, sweep.csv and kept run folders as flying into it."""
        folder = Path(folder)
        runs = self.runs  # (read before the folder is replaced: it may be the one they are in)
        write_folder(
            folder, self.kind, lambda staging: self._write_with(staging, folder, runs), marker=self._marker()
        )
        moved = {
            c: dataclasses.replace(r, scenario=self._scenario(c, folder), folder=folder / "runs" / c)
            for c, r in runs.items()
        }
        return dataclasses.replace(self, folder=folder, kept_runs=moved)

    def _write(self, staging: Path, folder: Path) -> None:
        self._write_with(staging, folder, self.runs)

    def _write_with(self, staging: Path, folder: Path, runs: dict[str, RunResult]) -> None:
        """The folder's files into ``staging``, as the sweep folder ``folder`` holds them (its
        cases' scenario files named there)."""
        write_plan(staging, self.spec, self.spec.text, self.trials, list(self.cases))
        write_records(staging, self.outcome)
        for c, r in runs.items():
            run_dir, scenario = staging / "runs" / c, self._scenario(c, folder)
            prepare(run_dir, scenario)
            write_campaign(run_dir, scenario, r.campaign)
            write_run_report(run_dir, r.campaign, scenario, r.diagnosis)
        write_results(self.outcome, staging)
        write_sweep_report(self.outcome, staging, str(folder), self.sobol)

    def _scenario(self, case: str, folder: Path | None) -> Scenario:
        """Case ``case``'s scenario as its campaign reads it from its file in sweep folder ``folder``."""
        base = self.spec.base.base_dir
        raw = next(c for c in self.cases if c.id == case).scenario.data
        return case_scenario(raw, case_source(folder, case), str(base) if base else None)

    def _marker(self) -> dict:
        return {"source": self.spec.source}

    def __repr__(self) -> str:
        where = f"; {self.folder}" if self.folder is not None else "; in memory"
        return f"SweepResult({self.spec.name!r}: {self.headline}{where})"


def sweep(
    sweep_file: str | Path | None = None,
    *,
    trials: int | None = None,
    workers: int | None = None,
    dask: str | None = None,
    out: Out = None,
    resume: str | Path | None = None,
    progress: bool = False,
) -> SweepResult:
    """Fly every case of a sweep (a sweep file, or a shipped sweep's name; ``trials``: trials per
    case, overriding the sweep and its base scenario) on ``workers`` local processes (default: the
    cores) or on Dask (``dask``: ``local[:N]`` or a scheduler's address), and judge each against
    the sweep's pass criteria: in memory (``out`` None: nothing written), or into the new sweep
    folder ``out`` (:data:`ailc.AUTO`: ``runs/sweep_<name>``), each case's row written as it
    finishes; ``resume``: continue the sweep folder ``resume``. ``progress``: say what is being
    done on stderr."""
    check_workers(workers)
    with showing(progress):
        if resume is not None:
            if sweep_file or out is not None or trials is not None:
                raise AILCError(
                    "ailc sweep --resume DIR takes no sweep file, --out or --trials: the folder holds them"
                )
            return _resume(resume, workers, dask, progress)
        if not sweep_file:
            raise AILCError("ailc sweep: give a SWEEP file (or --resume DIR)")
        if trials is not None:
            check_trials(trials)
        spec = load_sweep(find_sweep(str(sweep_file)), trials)
        folder = output_folder(out, named_folder("sweep", spec.name))
        if folder is None:
            return _in_memory(spec, spec.cases(), trials, workers, dask, progress)
        check_free(folder)
        return _into(spec, spec.cases(), folder, None, trials, (workers, dask, progress))


def _count(runner, progress: bool) -> Count:
    return Count("sweep", "cases", workers=runner.workers, quiet=not progress)


def _said(spec: SweepSpec, cases: list[Case], runner) -> None:
    phase(f"sweep: {len(cases)} cases of {spec.base.trials} trials on {runner.engine}")


def _in_memory(
    spec: SweepSpec,
    cases: list[Case],
    trials: int | None,
    workers: int | None,
    dask: str | None,
    progress: bool,
) -> SweepResult:
    """Every case flown on the runner, its row kept in memory; the kept cases flown in memory."""
    try:
        with make_runner(workers, useful=len(cases), dask=dask) as runner:
            _said(spec, cases, runner)
            outcome = run_sweep(spec, cases, None, runner, _count(runner, progress))
            flights = keep_flights(outcome, cases, runner)
    except KeyboardInterrupt as err:
        raise interrupt_message(err, "interrupted; the sweep ran in memory: nothing was written or kept")
    result = _result(spec, cases, outcome, tuple(flights), trials, None)
    runs = {
        c: RunResult(scenario=result._scenario(c, None), campaign=f.campaign, diagnosis=f.diagnosis)
        for c, f in flights.items()
    }
    return dataclasses.replace(result, kept_runs=runs)


def _into(spec: SweepSpec, cases: list[Case], out: Path, lock, trials: int | None, how: tuple) -> SweepResult:
    """The cases not done yet flown into the sweep folder ``out`` (made as a whole first, when
    ``lock`` is None; else the folder whose lock is held), then sweep.csv, sweep.json, the kept
    runs and the report; ``how``: (workers, dask, progress)."""
    workers, dask, progress = how
    try:  # outside the runner, so that leaving it on an interrupt cancels the cases not started
        with make_runner(workers, useful=len(cases), dask=dask) as runner:
            if lock is None:  # the folder made as a whole, its lock kept
                lock = new_sweep_folder(spec, out, spec.text, trials, cases)
            _said(spec, cases, runner)
            outcome = run_sweep(spec, cases, out, runner, _count(runner, progress))
            write_results(outcome, out)
            keep_runs(outcome, cases, out, runner)
        result = _result(spec, cases, outcome, tuple(kept_cases(outcome)), trials, out)
        write_sweep_report(outcome, out, str(out), result.sobol)
        write_page(out, "sweep")
    except KeyboardInterrupt as err:
        if lock is None and not (out / PLAN).is_file():  # before the folder was in place: none of it left
            raise interrupt_message(
                err, f"interrupted before the sweep started; nothing in {out} was changed"
            )
        raise interrupt_message(
            err, f"interrupted; finished cases are saved. Continue with: ailc sweep --resume {out}"
        )
    finally:
        if lock is not None:
            lock.release()
    return result


def _result(
    spec: SweepSpec,
    cases: list[Case],
    outcome: SweepOutcome,
    kept: tuple[str, ...],
    trials: int | None,
    folder: Path | None,
) -> SweepResult:
    chosen = set(kept)
    return SweepResult(
        spec=spec,
        cases=tuple(cases),
        outcome=outcome,
        passes=pass_summary(outcome),
        kept=tuple(c.id for c in cases if c.id in chosen),
        sobol=sobol_indices(outcome),
        trials=trials,
        folder=folder,
    )


def _resume(folder: str | Path, workers: int | None, dask: str | None, progress: bool) -> SweepResult:
    """``ailc sweep --resume DIR``: the folder locked first, then its plan checked and its leftovers
    removed, then the cases not done flown."""
    out = path_arg("--resume", folder)
    lock = hold_folder(out, "sweep")  # one command per sweep folder at a time
    try:
        spec, cases = load_plan(out)
        clean_sweep(out)
        trials = planned_trials(out)
    except BaseException:
        lock.release()
        raise
    return _into(spec, cases, out, lock, trials, (workers, dask, progress))
