"""``ailc margins SCENARIO``: time-delay and gain margins of the learning loop, trial by trial."""

from __future__ import annotations

import sys
from pathlib import Path

from ailc.batch.designs import baseline_scenarios, controller_list, plant_facts
from ailc.batch.runner import make_runner
from ailc.cli.common import check_workers, into_folder, load, out_arg, with_trials
from ailc.commands.margins.margins import MarginSettings, NoMargins, default_trials, run_margins
from ailc.commands.margins.report import write_margins_report
from ailc.core import cmdargs
from ailc.core.catalog import find_scenario
from ailc.core.errors import AILCError
from ailc.core.schema import LIMITS

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("scenario", help="scenario YAML file, or the name of a shipped one")
    p.add_argument("--out", help="output folder (default: runs/margins_<scenario name>)")
    p.add_argument(
        "--at",
        metavar="LIST",
        help="the trials to measure: a list 1,10,50 or a range "
        "start:stop:step such as 1:400:100 (default: 1 and four spread up to the last)",
    )
    p.add_argument(
        "--trials",
        metavar="N",
        help="trials in the campaign, a count (overrides the scenario's); the trials to measure are --at",
    )
    p.add_argument(
        "--error-ratio",
        metavar="R",
        help="a trial fails beyond R x the nominal max|z1|: a "
        "finite number > 1 (default 2; to judge by divergence alone, give a large one: 1e6)",
    )
    p.add_argument("--baselines", action="store_true", help="also the baselines' margins, side by side")
    p.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run the searches on Dask (as ailc sweep --dask)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _count(text: str | None) -> int | None:
    """``--trials``: a count of trials (the list of trials to measure is ``--at``)."""
    if text is None:
        return None
    if "," in text or ":" in text:
        raise AILCError(
            f"--trials: a count of trials, got {text[:40]!r}; the trials to measure are given "
            f"with --at, e.g. --at {text.strip()[:40]}"
        )
    return int(cmdargs.number(text, "--trials", lo=1, hi=LIMITS["trials"].most, integer=True))


def _trials(text: str | None, planned: int) -> list[int]:
    """The trials to measure: ``--at`` (a list or range of trial numbers within the campaign's
    1..``planned``), else the default spread."""
    if text is None:
        return default_trials(planned)
    return list(
        cmdargs.values(
            text,
            "--at",
            lo=1,
            hi=planned,
            most=planned,
            integer=True,
            how=f"trial numbers within the campaign's 1..{planned}: a list such as "
            "1,10,50 or a range start:stop:step such as 1:400:100",
        )
    )


def main(args) -> int:
    count = _count(args.trials)  # every argument before the work
    ratio = None if args.error_ratio is None else cmdargs.number(args.error_ratio, "--error-ratio", gt=1.0)
    settings = MarginSettings(**({"error_ratio": ratio} if ratio is not None else {}))
    check_workers(args.workers)
    scenario = with_trials(load(find_scenario(args.scenario)), count)
    trials = _trials(args.at, scenario.trials)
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
