"""``ailc sweep SWEEP`` and ``ailc sweep --resume DIR``: :func:`ailc.sweep` into a sweep folder (a
grid and/or Monte Carlo of whole campaigns on the one job runner, one report)."""

from __future__ import annotations

from ailc.cli.common import add_strict
from ailc.commands.inputs import DEFAULT
from ailc.commands.sweep import sweep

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


def main(args) -> int:
    # an empty --out is the default folder (and no --out at all with --resume), as it always was
    out = (args.out or None) if args.resume is not None else (args.out or DEFAULT)
    result = sweep(
        args.sweep,
        trials=args.trials,
        workers=args.workers,
        dask=args.dask,
        out=out,
        resume=args.resume,
        progress=not args.quiet,
    )
    if not args.quiet:
        print(f"{result.folder}/sweep.md: {result.headline}")
    return result.strict_exit_code(args.strict)
