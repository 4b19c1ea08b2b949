"""``ailc run``: a scenario's campaign, judged, with the cause of a failing trial found by flying it
again, in memory or into a run folder (resumable).

    import ailc
    r = ailc.run("paper_tuned", trials=20)          # in memory: a RunResult, no file written
    r.diagnosis.bar_met, r.headline, r.to_pandas()  # the verdicts and the per-trial rows
    r.trace(20)["gamma"]                            # a kept trace by name (rad)
    r.save("runs/pt20")                             # the run folder ailc run writes
    ailc.run("paper_tuned", out="runs/pt")          # flown into the folder (checkpointed as it goes)
    ailc.run(resume="runs/pt", trials=400)          # ailc run --resume runs/pt --trials 400

A run folder holds ``scenario.yaml`` and ``run.json`` (what it is), ``trials.csv``, ``traces/``,
``checkpoint.npz`` (the store: :class:`ailc.flying.store.RunStore`), ``summary.json``, the
figures and ``report.md`` (:mod:`ailc.reports.run`), all written by the one run-folder writer
(:mod:`ailc.reports.runfolder`); a campaign saved from memory gives the same files as one flown
into the folder.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ailc.commands.explain.reflights import StartStates, explain_run
from ailc.commands.inputs import Out, check_trials, output_folder, path_arg, scenario_and_text, with_trials
from ailc.commands.result import CommandResult, interrupt_message, write_folder
from ailc.core.errors import AILCError
from ailc.core.fileio import MAX_YAML_BYTES, read_capped, read_json, read_npz
from ailc.core.findings import Diagnosis, Finding
from ailc.core.progress import Progress, showing
from ailc.flying.assembly import preflight
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult, Trace, trial_columns
from ailc.flying.store import (
    CHECKPOINT,
    hold_folder,
    load_run_scenario,
    read_marker,
    read_run_folder,
    remove_leftovers,
)
from ailc.reports.run import judge_run, run_figures, run_summary, write_run_report
from ailc.reports.runfolder import fly, prepare, store_of, write_campaign
from ailc.scenario.file import Scenario
from ailc.scenario.requirements import columns as requirement_columns

__all__ = ["run", "open_run", "RunResult", "EXPLAIN_BUDGET"]

#: the trials ``ailc run`` flies again, at most, to find the cause of a failing trial
EXPLAIN_BUDGET = 12


@dataclass(frozen=True, repr=False, kw_only=True)
class RunResult(CommandResult):
    """A campaign and its judgement: the :class:`~ailc.scenario.file.Scenario` flown, the
    :class:`~ailc.flying.results.CampaignResult` (rows, kept traces, the learned state), the
    :class:`~ailc.core.findings.Diagnosis` (the verdicts and the learning bar) and, when a trial
    failed and a re-flight named it, the ``cause`` finding; ``text`` is the scenario file's bytes
    as a run folder keeps them (None: its normalised mapping)."""

    kind = "run"
    document = "report.md"
    summary_file = "summary.json"

    scenario: Scenario
    campaign: CampaignResult
    diagnosis: Diagnosis
    cause: Finding | None = None
    text: bytes | None = None

    @property
    def exit_code(self) -> int:
        """0 when every trial ran, 1 when the campaign stopped on a diverged trial."""
        return 0 if self.campaign.success else 1

    @property
    def missed(self) -> bool:
        return not self.diagnosis.bar_met

    @property
    def headline(self) -> str:
        return self.diagnosis.headline

    def summary(self) -> dict[str, Any]:
        """summary.json's content (read back from the folder when it was written there)."""
        if self.folder is not None and (self.folder / self.summary_file).is_file():
            return read_json(self.folder / self.summary_file, "run summary")
        return run_summary(self.campaign, self.scenario, self.diagnosis)

    def to_pandas(self):
        """The per-trial rows (trials.csv) as a DataFrame indexed by trial; needs pandas."""
        return self.campaign.to_pandas()

    def trace(self, k: int) -> Trace:
        """Trial k's kept trace (:meth:`ailc.flying.results.CampaignResult.trace`)."""
        return self.campaign.trace(k)

    def plot(self) -> list:
        """The run report's figures (the paper's figures 2-9 and the plant's own)."""
        return [f.draw() for f in run_figures(self.campaign)]

    def _write(self, staging: Path, folder: Path) -> None:
        prepare(staging, self.scenario, self.text)
        write_campaign(staging, self.scenario, self.campaign)
        write_run_report(staging, self.campaign, self.scenario, self.diagnosis)

    def __repr__(self) -> str:
        c = self.campaign
        where = f"; {self.folder}" if self.folder is not None else "; in memory"
        return (
            f"RunResult({c.scenario_name!r}: {c.trials_run} of {c.trials_planned} trials, {c.status}; "
            f"learning bar {self.diagnosis.bar_words()}{where})"
        )


def run(
    scenario: Scenario | str | Path | None = None,
    *,
    trials: int | None = None,
    overrides: dict[str, Any] | None = None,
    out: Out = None,
    resume: str | Path | None = None,
    explain_budget: int = EXPLAIN_BUDGET,
    progress: bool = False,
) -> RunResult:
    """Fly a scenario's campaign (a :class:`Scenario`, a file, or a shipped scenario's name, with
    ``trials`` and dotted-key ``overrides``) and judge it: in memory (``out`` None), or into the
    run folder ``out`` (:data:`ailc.AUTO`: the scenario's ``output`` key), checkpointed as it
    flies; ``resume``: continue the run folder ``resume`` (``trials``: to that many). On a failing
    trial, its cause is searched by flying it again, at most ``explain_budget`` trials (0: no
    search). ``progress``: say what is being done on stderr."""
    if isinstance(explain_budget, bool) or not isinstance(explain_budget, int) or explain_budget < 0:
        raise AILCError(f"--explain-budget: a number of trials >= 0, got {explain_budget}")
    with showing(progress):
        if resume is not None:
            if scenario is not None or out is not None:
                raise AILCError("ailc run --resume DIR takes no scenario and no --out: the folder holds both")
            return _resume(resume, trials, explain_budget, progress)
        if scenario is None:
            raise AILCError("ailc run: give a SCENARIO file or the name of a shipped one (or --resume DIR)")
        s, text = scenario_and_text(scenario, trials, overrides)
        folder = output_folder(out, s.output)
        if folder is None:
            states = StartStates()
            result = run_campaign(s, progress=Progress(not progress), on_trial=states)
            cause = explain_run(s, result, states, explain_budget, _said if progress else None)
            return RunResult(
                scenario=s,
                campaign=result,
                diagnosis=judge_run(result, s, cause),
                cause=cause[0] if cause else None,
                text=text,
            )
        return _into(s, text, folder, explain_budget, progress, f"ailc run {scenario}")


def _into(
    s: Scenario, text: bytes | None, run_dir: Path, budget: int, progress: bool, again: str
) -> RunResult:
    """The campaign into the new run folder ``run_dir``: everything that can fail before its first
    trial checked (the plant built and trimmed, the controller resolved) before the folder changes."""
    plants = []

    def stage(staging: Path) -> None:
        plants.append(preflight(s)[0])
        prepare(staging, s, text)

    def campaign(_) -> RunResult:
        return _fly(s, text, run_dir, plants[0], store_of(s, run_dir), False, budget, progress)

    try:
        return write_folder(run_dir, "run", stage, then=campaign, again=again)
    finally:
        for plant in plants:
            plant.close()


def _saved_trials(run_dir: Path) -> int:
    """Trials the run folder's checkpoint holds (0 without one)."""
    try:
        return int(read_npz(run_dir / CHECKPOINT)["k_done"])
    except Exception:
        return 0


def _fly(
    s: Scenario, text: bytes | None, run_dir: Path, plant, store, resume: bool, budget: int, progress: bool
) -> RunResult:
    """The campaign into ``run_dir`` and its report; an interrupt says what is saved."""
    again = f"ailc run --resume {run_dir}"
    states = StartStates()
    try:
        try:
            result = fly(
                s,
                run_dir,
                plant=plant,
                progress=Progress(not progress),
                store=store,
                resume=resume,
                on_trial=states,
            )
        except KeyboardInterrupt as err:
            k = _saved_trials(run_dir)
            raise interrupt_message(
                err,
                f"interrupted after trial {k} of {s.trials}; trials 1-{k} are saved. Continue with: {again}"
                if k
                else f"interrupted before trial 1 ended; no trial is saved. Start it again with: {again}",
            )
        try:
            cause = explain_run(s, result, states, budget, _said if progress else None)
            diagnosis = judge_run(result, s, cause)
            write_run_report(run_dir, result, s, diagnosis)
        except KeyboardInterrupt as err:
            raise interrupt_message(
                err,
                f"interrupted while writing the report; all {result.trials_run} "
                f"trials are saved. Write it with: {again}",
            )
    finally:
        remove_leftovers(run_dir)  # what a write cut short by a signal may leave
    return RunResult(
        scenario=s,
        campaign=result,
        diagnosis=diagnosis,
        cause=cause[0] if cause else None,
        text=text,
        folder=run_dir,
    )


def _said(done: int, total: int) -> None:
    sys.stderr.write(f"cause of the failing trial: re-flight {done}/{total}\n")


def _resume_trials(asked: int | None, planned: int, k: int, stopped: bool) -> int:
    """The number of trials a resume runs to: the plan, or ``trials`` (extending the plan, or
    shortening it to no fewer than the trials done)."""
    if asked is None or asked == planned:
        return planned
    if asked < k:
        raise AILCError(
            f"--trials {asked}: {k} trials are done already (planned {planned}); a run folder is "
            f"never cut shorter: give more than {k}, or leave --trials out to continue to "
            f"{planned}"
        )
    if stopped:
        raise AILCError(
            f"--trials {asked}: the campaign stopped at the diverged trial {k}; it cannot be "
            "continued (leave --trials out to rewrite its report)"
        )
    if asked == k:
        raise AILCError(
            f"--trials {asked}: trials 1-{k} are done already, but trial {k} was not the last "
            f"planned, so its trace was not kept: give more than {k}, or leave --trials out "
            f"to continue to {planned}"
        )
    return asked


def _resume(folder: str | Path, trials: int | None, budget: int, progress: bool) -> RunResult:
    """``ailc run --resume DIR``: the folder locked and checked completely, then flown on."""
    run_dir = path_arg("--resume", folder)
    if trials is not None:
        check_trials(trials)
    lock = hold_folder(run_dir, "run")
    try:
        scenario = load_run_scenario(run_dir)
        planned = (read_marker(run_dir) or {}).get("trials")
        planned = planned if isinstance(planned, int) and planned >= 1 else scenario.trials
        plant, ctl = preflight(scenario)
        try:
            store = store_of(scenario, run_dir)
            columns = trial_columns(ctl, plant) + requirement_columns(scenario.requirements)
            saved = store.inspect(ctl.trace_labels, columns, ctl.state().size)
            K = _resume_trials(trials, planned, saved.k_done, saved.stopped)
            scenario = with_trials(scenario, K)
            if K != planned:
                store.replan(K, {1, K, *scenario.keep})
            text = read_capped(run_dir / "scenario.yaml", "scenario", MAX_YAML_BYTES)
            return _fly(scenario, text, run_dir, plant, store, True, budget, progress)
        finally:
            plant.close()
    except KeyboardInterrupt as err:
        if not hasattr(err, "message"):
            interrupt_message(
                err, f"interrupted before the campaign went on; nothing in {run_dir} was changed"
            )
        raise
    finally:
        lock.release()


def open_run(folder: str | Path) -> RunResult:
    """The finished run folder ``folder`` read back (``ailc run``'s, or one that compare, baselines
    or a sweep kept), checked before use (:func:`ailc.flying.store.read_run_folder`: one line,
    an AILCError, for a damaged or foreign folder): its scenario, campaign and the diagnosis its
    summary.json states."""
    folder = path_arg("open_run: folder", folder)
    read = read_run_folder(folder)
    scenario = load_run_scenario(folder)
    try:
        diagnosis = Diagnosis.from_json(read.summary["diagnosis"])
    except (ValueError, KeyError, TypeError, AttributeError) as err:
        raise AILCError(
            f"{folder / 'summary.json'}: damaged (its diagnosis: {type(err).__name__}); run its "
            f"scenario again into a new folder"
        ) from None
    cause = next((f for f in diagnosis.findings if f.key == "cause"), None)
    return RunResult(
        scenario=scenario,
        campaign=read.campaign,
        diagnosis=diagnosis,
        cause=cause,
        text=read.text,
        folder=folder,
    )
