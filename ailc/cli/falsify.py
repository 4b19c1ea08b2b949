"""``ailc falsify FILE`` and ``ailc falsify --resume DIR``: :func:`ailc.falsify` into a
falsification folder (search an uncertainty box for a case that violates the requirements)."""

from __future__ import annotations

from ailc.commands.falsify import falsify
from ailc.commands.inputs import DEFAULT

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


def main(args) -> int:
    resume = args.resume or None
    if resume is not None:
        out = args.out or None
    else:
        out = DEFAULT if args.out is None else args.out
    result = falsify(
        args.file or None,
        budget=args.budget,
        compare=args.compare,
        trials=args.trials,
        workers=args.workers,
        dask=args.dask,
        out=out,
        resume=resume,
        progress=not args.quiet,
    )
    if not args.quiet:
        print(f"{result.folder}/falsify.md: {result.headline}")
    return result.exit_code
