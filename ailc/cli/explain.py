"""``ailc explain RUN [--trial K]``: the cause of a run's failing trial, found by flying it again
with one suspect removed at a time (:mod:`ailc.explain`), into its own folder."""

from __future__ import annotations

import sys
from pathlib import Path

from ailc.batch.runner import make_runner
from ailc.cli.common import check_workers, into_folder, out_arg
from ailc.commands.explain.explain import explain
from ailc.commands.explain.report import write_explain_report
from ailc.core.errors import AILCError
from ailc.flying.results import CampaignResult
from ailc.flying.store import hold_folder, load_run_scenario
from ailc.judging.verdicts import diagnose

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("run", help="a run folder (written by ailc run)")
    p.add_argument(
        "--trial",
        type=int,
        help="the trial to explain (default: the failing one: the diverged "
        "trial, else the last when the run missed its learning bar)",
    )
    p.add_argument("--out", help="output folder (default: runs/explain_<run folder name>)")
    p.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="fly the re-flights on Dask (as ailc sweep --dask)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _read(run_dir: Path):
    """The scenario and the result of the finished run folder ``run_dir``."""
    scenario = load_run_scenario(run_dir)
    if not (run_dir / "summary.json").is_file():
        raise AILCError(
            f"{run_dir}: the campaign has not finished (no summary.json); finish it first: "
            f"ailc run --resume {run_dir}"
        )
    try:
        return scenario, CampaignResult.load(run_dir)
    except (OSError, ValueError, KeyError) as err:
        raise AILCError(f"{run_dir}: cannot be read back ({type(err).__name__}: {err})") from None


def main(args) -> int:
    check_workers(args.workers)
    if args.trial is not None and args.trial < 1:
        raise AILCError(f"--trial: a trial number >= 1, got {args.trial}")
    run_dir = Path(args.run)
    lock = hold_folder(run_dir, "run")
    try:
        scenario, result = _read(run_dir)
    finally:
        lock.release()
    out = out_arg(args.out, f"runs/explain_{run_dir.resolve().name}")

    def said(done: int, total: int) -> None:
        if not args.quiet:
            sys.stderr.write(f"explain: re-flight {done}/{total}\n")

    def work(staging: Path) -> str:
        diagnosis = diagnose(result, scenario)
        with make_runner(args.workers, useful=12, dask=args.dask) as runner:
            found = explain(scenario, result, diagnosis, runner, k=args.trial, progress=said)
        return write_explain_report(found, staging, str(run_dir), scenario.name)

    line = into_folder(
        out, "explain", work, f"ailc explain {args.run}", marker={"run": str(run_dir.resolve())}
    )
    if isinstance(line, int):
        return line
    if not args.quiet:
        print(f"{out}/explain.md: {line}")
    return 0
