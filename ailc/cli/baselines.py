"""``ailc baselines SCENARIO`` (``--tune BUDGET``, ``--sweep SWEEP``): :func:`ailc.baselines` into
a folder."""

from __future__ import annotations

from ailc.cli.common import add_strict, out_arg
from ailc.commands.baselines import baselines
from ailc.commands.inputs import DEFAULT

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("scenario", help="scenario YAML file, or the name of a shipped one")
    p.add_argument("--out", help="output folder (default: runs/baselines_<scenario name>)")
    p.add_argument("--trials", type=int, help="number of trials (overrides the scenario)")
    p.add_argument(
        "--controllers", help="comma-separated baselines to fly beside the scenario's own (default: all)"
    )
    p.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    p.add_argument(
        "--sweep",
        metavar="SWEEP",
        help="fly every controller over the same cases of this sweep "
        "file (or shipped sweep's name) around the scenario: pass rates, wins and losses "
        "(default --out: runs/baselines_sweep_<sweep name>)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument(
        "--tune",
        metavar="BUDGET",
        help="also tune each controller's design knobs with the same "
        "optimiser and BUDGET campaigns per controller on the nominal case (tuning.md)",
    )
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="with --sweep or --tune: run their campaigns on Dask (as ailc sweep --dask)",
    )
    add_strict(p)


def main(args) -> int:
    result = baselines(
        args.scenario,
        trials=args.trials,
        controllers=args.controllers,
        workers=args.workers,
        sweep=args.sweep,
        tune=args.tune,
        dask=args.dask,
        out=DEFAULT if args.out is None else out_arg(args.out, ""),
        progress=not args.quiet,
    )
    if not args.quiet:
        print(f"{result.folder}/{result.document}: {result.headline}")
    return result.strict_exit_code(args.strict)
