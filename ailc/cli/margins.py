"""``ailc margins SCENARIO``: :func:`ailc.margins` into a margins folder (time-delay and gain margins
of the learning loop, trial by trial)."""

from __future__ import annotations

from ailc.commands.inputs import DEFAULT
from ailc.commands.margins import margins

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


def main(args) -> int:
    result = margins(
        args.scenario,
        at=args.at,
        trials=args.trials,
        error_ratio=args.error_ratio,
        with_baselines=args.baselines,
        workers=args.workers,
        dask=args.dask,
        out=DEFAULT if args.out is None else args.out,
        progress=not args.quiet,
    )
    if not args.quiet:
        print(f"{result.folder}/margins.md: {result.headline}")
    return result.exit_code
