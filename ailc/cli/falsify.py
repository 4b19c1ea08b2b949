"""``ailc falsify FILE`` and ``ailc falsify --resume DIR``: search an uncertainty box for a case
that violates the requirements, every evaluation a campaign on the one runner; one report."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import yaml

from ailc.batch.case import run_case
from ailc.batch.runner import make_runner
from ailc.cli.common import check_trials, check_workers, interrupted, into_folder, out_arg
from ailc.commands.falsify.report import write_falsify_report
from ailc.commands.falsify.search import (
    CASES,
    CRITERIA,
    SearchProgress,
    load_plan,
    run_search,
    start_falsification,
    write_results,
)
from ailc.commands.falsify.spec import load_falsification
from ailc.core.catalog import find_falsification
from ailc.core.errors import AILCError
from ailc.flying.store import hold_folder

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument(
        "file", nargs="?", help="falsification YAML file, or the name of a shipped one (ailc list)"
    )
    p.add_argument(
        "--budget", type=int, help="campaigns the optimiser may fly (default: the file's, else 60)"
    )
    p.add_argument(
        "--compare",
        choices=("random", "none"),
        help="random: spend the same budget on uniform random samples too (default: the file's)",
    )
    p.add_argument("--out", help="falsification folder (default: runs/falsify_<name>)")
    p.add_argument("--workers", type=int, help="local worker processes (default: the cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on Dask: local[:N] or a scheduler's address")
    p.add_argument(
        "--trials", type=int, help="trials per campaign (overrides the file and its base scenario)"
    )
    p.add_argument("--resume", metavar="DIR", help="continue an interrupted falsification in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _options(args) -> dict:
    if args.budget is not None and args.budget < 1:
        raise AILCError(f"--budget: a number of campaigns >= 1, got {args.budget}")
    if args.trials is not None:
        check_trials(args.trials)
    return {"trials": args.trials, "budget": args.budget, "compare": args.compare}


def main(args) -> int:
    check_workers(args.workers)
    if args.resume:
        if args.file or args.out or args.trials is not None or args.budget is not None or args.compare:
            raise AILCError(
                "ailc falsify --resume DIR takes no file, --out, --trials, --budget or "
                "--compare: the folder holds them"
            )
        out = Path(args.resume)
        lock = hold_folder(out, "falsify")
        try:
            spec, _ = load_plan(out)
            return _search(spec, out, args)
        finally:
            lock.release()
    if not args.file:
        raise AILCError("ailc falsify: give a falsification FILE (or --resume DIR)")
    options = _options(args)
    path = find_falsification(args.file)
    spec = load_falsification(path, **options)
    text = path.read_text()
    out = out_arg(args.out, f"runs/falsify_{spec.name}")

    def stage(staging: Path) -> None:
        start_falsification(spec, staging, text, options)

    return into_folder(
        out,
        "falsify",
        stage,
        f"ailc falsify {args.file}",
        marker={"source": spec.source},
        then=lambda _: _search(spec, out, args),
    )


def _search(spec, out: Path, args) -> int:
    """The search into folder ``out``, its results and report; the exit status."""
    try:
        with make_runner(args.workers, useful=max(2, spec.budget), dask=args.dask) as runner:
            result = run_search(spec, out, runner, SearchProgress(args.quiet))
            write_results(result, out)
            worst = _fly_worst(result, out, runner)
        s = write_falsify_report(result, out, str(out), worst)
    except KeyboardInterrupt as err:
        return interrupted(
            err, f"interrupted; finished evaluations are saved. Continue with: ailc falsify --resume {out}"
        )
    if not args.quiet:
        w = s["worst"]
        what = (
            "no evaluation has a robustness"
            if w is None
            else f"worst robustness {w['robustness']:.6g} at {w['eval']}"
            + (f" (violates {w['violated']})" if w["violated"] else " (no violation found)")
        )
        print(f"{out}/falsify.md: {what}")
    return 0


def _fly_worst(result, out: Path, runner) -> dict | None:
    """Fly the worst case again into ``out/worst`` (a full run folder, :mod:`ailc.reports.runfolder`); its
    summary.json's requirements."""
    w = result.worst
    if w is None:
        return None
    run_dir = out / "worst"
    shutil.rmtree(run_dir, ignore_errors=True)  # (a resumed search's earlier attempt)
    base_dir = str(result.spec.base.base_dir) if result.spec.base.base_dir else None
    scenario_file = out / CASES / f"{w['eval']}.yaml"
    data = yaml.safe_load(scenario_file.read_text())
    runner.submit(run_case, data, str(scenario_file), base_dir, CRITERIA, str(run_dir)).result()
    return json.loads((run_dir / "summary.json").read_text()).get("requirements")
