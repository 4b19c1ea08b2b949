"""``ailc explain RUN [--trial K]``: :func:`ailc.explain` into its own folder (the cause of a run's
failing trial, found by flying it again with one suspect removed at a time)."""

from __future__ import annotations

from ailc.commands.explain import explain
from ailc.commands.inputs import DEFAULT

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


def main(args) -> int:
    result = explain(
        args.run,
        trial=args.trial,
        workers=args.workers,
        dask=args.dask,
        out=DEFAULT if args.out is None else args.out,
        progress=not args.quiet,
    )
    if not args.quiet:
        print(f"{result.folder}/explain.md: {result.headline}")
    return result.exit_code
