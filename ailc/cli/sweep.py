"""``ailc sweep SWEEP`` and ``ailc sweep --resume DIR``: a grid and/or Monte Carlo of whole
campaigns on the one job runner, one report."""

from __future__ import annotations

from pathlib import Path

from ailc.batch.cases import load_sweep
from ailc.batch.runner import make_runner
from ailc.batch.sweep import (
    PLAN,
    check_free,
    clean_sweep,
    keep_runs,
    load_plan,
    new_sweep_folder,
    run_sweep,
    write_results,
)
from ailc.cli.common import add_strict, check_trials, check_workers, interrupted, strict
from ailc.commands.sweep.report import write_sweep_report
from ailc.core.catalog import find_sweep
from ailc.core.errors import AILCError
from ailc.core.progress import Count, phase
from ailc.flying.store import hold_folder

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("sweep", nargs="?", help="sweep YAML file, or the name of a shipped one (ailc list)")
    p.add_argument("--out", help="sweep folder (default: runs/sweep_<name>); must not exist or be empty")
    p.add_argument("--workers", type=int, help="local worker processes (default: the cores)")
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on Dask: local[:N] (a LocalCluster on this "
        "machine) or an existing scheduler's address (tcp://host:8786); needs the dask extra",
    )
    p.add_argument("--trials", type=int, help="trials per case (overrides the sweep and its base scenario)")
    p.add_argument("--resume", metavar="DIR", help="continue an interrupted sweep in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    add_strict(p)


def _plan(args):
    """(spec, cases, out, the lock of ``out`` or None) of a new sweep (every case validated, the
    folder checked, not yet made) or of ``--resume DIR`` (the folder locked first, then its plan
    checked and its leftovers removed)."""
    if args.resume is not None:
        if args.sweep or args.out or args.trials is not None:
            raise AILCError(
                "ailc sweep --resume DIR takes no sweep file, --out or --trials: the folder holds them"
            )
        if not args.resume.strip():
            raise AILCError("--resume: must not be empty")
        out = Path(args.resume)
        lock = hold_folder(out, "sweep")  # one command per sweep folder at a time
        try:
            spec, cases = load_plan(out)
            clean_sweep(out)
        except BaseException:
            lock.release()
            raise
        return spec, cases, out, lock
    if not args.sweep:
        raise AILCError("ailc sweep: give a SWEEP file (or --resume DIR)")
    if args.trials is not None:
        check_trials(args.trials)
    spec = load_sweep(find_sweep(args.sweep), args.trials)
    out = Path(args.out or f"runs/sweep_{spec.name}")
    check_free(out)
    return spec, spec.cases(), out, None


def main(args) -> int:
    check_workers(args.workers)
    spec, cases, out, lock = _plan(args)
    try:  # outside the runner, so that leaving it on an interrupt cancels the cases not started
        with make_runner(args.workers, useful=len(cases), dask=args.dask) as runner:
            if lock is None:  # the folder made as a whole, its lock kept
                lock = new_sweep_folder(spec, out, spec.text, args.trials, cases)
            phase(f"sweep: {len(cases)} cases of {spec.base.trials} trials on {runner.engine}")
            result = run_sweep(
                spec, cases, out, runner, Count("sweep", "cases", workers=runner.workers, quiet=args.quiet)
            )
            write_results(result, out)
            keep_runs(result, cases, out, runner)
        s = write_sweep_report(result, out, str(out))
    except KeyboardInterrupt as err:
        if lock is None and not (out / PLAN).is_file():  # before the folder was in place: none of it left
            return interrupted(err, f"interrupted before the sweep started; nothing in {out} was changed")
        return interrupted(
            err, f"interrupted; finished cases are saved. Continue with: ailc sweep --resume {out}"
        )
    finally:
        if lock is not None:
            lock.release()
    if not args.quiet:
        print(
            f"{out}/sweep.md: {s['passed']} of {s['cases']} cases pass ({s['errors']} errors, "
            f"{s['diverged']} diverged); pass rate >= {100 * s['pass_rate_lower_95']:.3g}% "
            "at 95% confidence"
        )
    return strict(args, 0, s["passed"] < s["cases"])
