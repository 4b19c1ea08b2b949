"""``ailc sweep SWEEP`` and ``ailc sweep --resume DIR``: a grid and/or Monte Carlo of whole
campaigns on the one job runner, one report."""

from __future__ import annotations

import shutil
from pathlib import Path

from ..catalog import find_sweep
from ..errors import AILCError
from ..progress import Count, phase
from ..report.sweep import write_sweep_report
from ..runner import make_runner
from ..store import hold_folder
from ..sweep.run import (PLAN, check_free, keep_runs, load_plan, run_sweep, start_sweep,
                         write_results)
from ..sweep.spec import load_sweep
from .common import check_trials, check_workers, interrupted

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("sweep", nargs="?", help="sweep YAML file, or the name of a shipped one (ailc list)")
    p.add_argument("--out", help="sweep folder (default: runs/sweep_<name>); must not exist or be empty")
    p.add_argument("--workers", type=int, help="local worker processes (default: the cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on Dask: local[:N] (a LocalCluster on this "
                   "machine) or an existing scheduler's address (tcp://host:8786); needs the dask extra")
    p.add_argument("--trials", type=int, help="trials per case (overrides the sweep and its base scenario)")
    p.add_argument("--resume", metavar="DIR", help="continue an interrupted sweep in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _plan(args):
    """(spec, cases, out, the sweep file's text or None on resume), every case validated first."""
    if args.resume:
        if args.sweep or args.out or args.trials is not None:
            raise AILCError("ailc sweep --resume DIR takes no sweep file, --out or --trials: "
                            "the folder holds them")
        out = Path(args.resume)
        spec, cases = load_plan(out)
        return spec, cases, out, None
    if not args.sweep:
        raise AILCError("ailc sweep: give a SWEEP file (or --resume DIR)")
    if args.trials is not None:
        check_trials(args.trials)
    path = find_sweep(args.sweep)
    spec = load_sweep(path, args.trials)
    out = Path(args.out or f"runs/sweep_{spec.name}")
    check_free(out)
    return spec, spec.cases(), out, path.read_text()


def main(args) -> int:
    check_workers(args.workers)
    spec, cases, out, text = _plan(args)
    lock = None
    try:        # outside the runner, so that leaving it on an interrupt cancels the cases not started
        with make_runner(args.workers, useful=len(cases), dask=args.dask) as runner:
            if text is not None:
                start_sweep(spec, out, text, args.trials, cases)
            lock = hold_folder(out, "sweep")        # one command per sweep folder at a time
            phase(f"sweep: {len(cases)} cases of {spec.base.trials} trials on {runner.engine}")
            result = run_sweep(spec, cases, out, runner, Count("sweep", "cases", workers=runner.workers,
                                                               quiet=args.quiet))
            write_results(result, out)
            keep_runs(result, cases, out, runner)
        s = write_sweep_report(result, out, str(out))
    except KeyboardInterrupt as err:
        if not (out / PLAN).is_file():      # stopped while the folder was being made
            shutil.rmtree(out, ignore_errors=True)
            return interrupted(err, "interrupted before the sweep started; nothing written")
        return interrupted(err, "interrupted; finished cases are saved. Continue with: "
                           f"ailc sweep --resume {out}")
    finally:
        if lock is not None:
            lock.release()
    if not args.quiet:
        print(f"{out}/sweep.md: {s['passed']} of {s['cases']} cases pass ({s['errors']} errors, "
              f"{s['diverged']} diverged); pass rate >= {100 * s['pass_rate_lower_95']:.3g}% "
              "at 95% confidence")
    return 0
