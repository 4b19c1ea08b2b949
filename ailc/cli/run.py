"""``ailc run SCENARIO`` and ``ailc run --resume DIR``: a scenario's campaign into a run folder."""

from __future__ import annotations

import sys
from pathlib import Path

from ailc.cli.common import (
    add_strict,
    check_trials,
    interrupted,
    into_folder,
    load,
    out_arg,
    strict,
    with_trials,
)
from ailc.commands.explain.explain import StartStates, explain_run
from ailc.core.catalog import find_scenario
from ailc.core.errors import AILCError
from ailc.core.fileio import read_npz
from ailc.core.progress import Progress
from ailc.flying.assembly import preflight
from ailc.flying.results import trial_columns
from ailc.flying.store import CHECKPOINT, hold_folder, load_run_scenario, read_marker, remove_leftovers
from ailc.reports.run import finish_run
from ailc.reports.runfolder import fly, prepare, store_of
from ailc.scenario.requirements import columns as requirement_columns

__all__ = ["add_arguments", "main", "EXPLAIN_BUDGET"]

#: the trials ``ailc run`` flies again, at most, to find the cause of a failing trial
EXPLAIN_BUDGET = 12


def add_arguments(p, name: str) -> None:
    p.add_argument("scenario", nargs="?",
                   help="scenario YAML file, or the name of a shipped scenario (ailc list)")
    p.add_argument("--out", help="run folder (default: the scenario's output key)")
    p.add_argument("--trials", type=int, help="number of trials (overrides the scenario)")
    p.add_argument("--resume", metavar="DIR", help="continue an interrupted campaign in run folder DIR")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--explain-budget", type=int, default=EXPLAIN_BUDGET, metavar="TRIALS",
                   help="on a failing trial, search for its cause flying at most this many trials again "
                   f"(default {EXPLAIN_BUDGET}; 0: no search; ailc explain DIR has no budget)")
    add_strict(p)


def main(args) -> int:
    if args.explain_budget < 0:
        raise AILCError(f"--explain-budget: a number of trials >= 0, got {args.explain_budget}")
    if args.resume is not None:
        return _resume(args)
    if not args.scenario:
        raise AILCError("ailc run: give a SCENARIO file or the name of a shipped one (or --resume DIR)")
    path = find_scenario(args.scenario)
    scenario = with_trials(load(path), args.trials)
    text = path.read_bytes()                     # (read before anything changes: it may be in the folder)
    run_dir = out_arg(args.out, scenario.output)
    plants = []                                  # the plant built and checked before the folder changes

    def stage(staging: Path) -> None:
        plants.append(preflight(scenario)[0])
        prepare(staging, scenario, text)

    def campaign(_) -> int:
        return _fly(scenario, run_dir, plants[0], store_of(scenario, run_dir), False, args)

    try:
        return into_folder(run_dir, "run", stage, f"ailc run {args.scenario}", then=campaign)
    finally:
        for plant in plants:
            plant.close()


def _saved_trials(run_dir: Path) -> int:
    """Trials the run folder's checkpoint holds (0 without one)."""
    try:
        return int(read_npz(run_dir / CHECKPOINT)["k_done"])
    except Exception:
        return 0


def _fly(scenario, run_dir: Path, plant, store, resume: bool, args) -> int:
    """The campaign into ``run_dir`` and its report; the exit status (130/143 when interrupted)."""
    again = f"ailc run --resume {run_dir}"
    states = StartStates()
    try:
        try:
            result = fly(scenario, run_dir, plant=plant, progress=Progress(args.quiet), store=store,
                         resume=resume, on_trial=states)
        except KeyboardInterrupt as err:
            k = _saved_trials(run_dir)
            return interrupted(err, f"interrupted after trial {k} of {scenario.trials}; trials 1-{k} are "
                               f"saved. Continue with: {again}" if k else
                               f"interrupted before trial 1 ended; no trial is saved. Start it again with: "
                               f"{again}")
        try:
            cause = explain_run(scenario, result, states, args.explain_budget, None if args.quiet else _said)
            diagnosis = finish_run(result, scenario, run_dir, cause)
        except KeyboardInterrupt as err:
            return interrupted(err, f"interrupted while writing the report; all {result.trials_run} trials "
                               f"are saved. Write it with: {again}")
    finally:
        remove_leftovers(run_dir)        # what a write cut short by a signal may leave
    if not args.quiet:
        print(f"{run_dir}/report.md: {diagnosis.headline}")
    return strict(args, 0 if result.success else 1, not diagnosis.bar_met)


def _said(done: int, total: int) -> None:
    sys.stderr.write(f"cause of the failing trial: re-flight {done}/{total}\n")


def _resume_trials(asked: int | None, planned: int, k: int, stopped: bool) -> int:
    """The number of trials a resume runs to: the plan, or ``--trials`` (extending the plan, or
    shortening it to no fewer than the trials done)."""
    if asked is None or asked == planned:
        return planned
    if asked < k:
        raise AILCError(f"--trials {asked}: {k} trials are done already (planned {planned}); a run folder is "
                        f"never cut shorter: give more than {k}, or leave --trials out to continue to "
                        f"{planned}")
    if stopped:
        raise AILCError(f"--trials {asked}: the campaign stopped at the diverged trial {k}; it cannot be "
                        "continued (leave --trials out to rewrite its report)")
    if asked == k:
        raise AILCError(f"--trials {asked}: trials 1-{k} are done already, but trial {k} was not the last "
                        f"planned, so its trace was not kept: give more than {k}, or leave --trials out "
                        f"to continue to {planned}")
    return asked


def _resume(args) -> int:
    if args.scenario or args.out:
        raise AILCError("ailc run --resume DIR takes no scenario and no --out: the folder holds both")
    if not args.resume.strip():
        raise AILCError("--resume: must not be empty")
    if args.trials is not None:
        check_trials(args.trials)
    run_dir = Path(args.resume)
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
            K = _resume_trials(args.trials, planned, saved.k_done, saved.stopped)
            scenario = with_trials(scenario, K)
            if K != planned:
                store.replan(K, {1, K, *scenario.keep})
            return _fly(scenario, run_dir, plant, store, True, args)
        finally:
            plant.close()
    except KeyboardInterrupt as err:
        return interrupted(err, f"interrupted before the campaign went on; nothing in {run_dir} was changed")
    finally:
        lock.release()
