"""``ailc margins SCENARIO``: time-delay and gain margins of the learning loop, trial by trial."""

from __future__ import annotations

import sys
from pathlib import Path

from ..baselines import baseline_scenarios, controller_list, plant_facts
from ..catalog import find_scenario
from ..errors import AILCError
from ..margins import MarginSettings, NoMargins, default_trials, run_margins
from ..report.margins import write_margins_report
from ..runner import make_runner
from .common import check_workers, into_folder, load, out_arg

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("scenario", help="scenario YAML file, or the name of a shipped one")
    p.add_argument("--out", help="output folder (default: runs/margins_<scenario name>)")
    p.add_argument("--trials", help="comma-separated trials (default: 1 and four spread up to the last)")
    p.add_argument("--error-ratio", type=float, help="a trial fails beyond this x the nominal max|z1| "
                   "(default 2)")
    p.add_argument("--baselines", action="store_true", help="also the baselines' margins, side by side")
    p.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run the searches on Dask (as ailc sweep --dask)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _trials(text: str | None, planned: int) -> list[int]:
    """The trials to measure: ``--trials`` (a comma-separated list), else the default spread."""
    if not text:
        return default_trials(planned)
    try:
        return sorted({int(x) for x in text.split(",") if x.strip()})
    except ValueError:
        raise AILCError(f"--trials: a comma-separated list of trial numbers, got {text!r}") from None


def main(args) -> int:
    scenario = load(find_scenario(args.scenario))
    trials = _trials(args.trials, scenario.trials)
    if args.error_ratio is not None and not args.error_ratio > 1.0:
        raise AILCError(f"--error-ratio: must be > 1, got {args.error_ratio}")
    settings = MarginSettings(**({"error_ratio": args.error_ratio} if args.error_ratio else {}))
    check_workers(args.workers)
    out = out_arg(args.out, f"runs/margins_{scenario.name}")
    scenarios = [scenario]
    if args.baselines:
        kinds = controller_list(None, scenario.controller_type)
        scenarios = list(baseline_scenarios(scenario, kinds, plant_facts(scenario)).values())

    def work(staging: Path) -> list[str]:
        results, skipped = [], []
        with make_runner(args.workers, dask=args.dask) as runner:
            for s in scenarios:
                def progress(done, total, kind=s.controller_type):
                    if not args.quiet:
                        sys.stderr.write(f"margins ({kind}): {done}/{total} searches\n")
                try:
                    results.append(run_margins(s, trials, runner, settings, progress))
                except NoMargins as err:
                    if s is scenario:
                        raise
                    skipped.append((s.controller_type, str(err)))
        return write_margins_report(results, staging, scenario.source, skipped)

    verdict = into_folder(out, "margins", work, f"ailc margins {args.scenario}", scenario=scenario)
    if isinstance(verdict, int):
        return verdict
    if not args.quiet:
        print(f"{out}/margins.md: {verdict[-1]}")
    return 0
