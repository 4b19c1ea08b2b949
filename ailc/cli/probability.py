"""``ailc probability FILE`` and ``ailc probability --resume DIR``: :func:`ailc.probability` into
a probability folder (the probability that a scenario violates its requirements when its keys
follow stated distributions)."""

from __future__ import annotations

from ailc.commands.inputs import DEFAULT
from ailc.commands.probability import probability

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("file", nargs="?", help="probability YAML file, or the name of a shipped one (ailc list)")
    p.add_argument("--budget", type=int, help="the most campaigns to fly (default: the file's, else 2000)")
    p.add_argument("--out", help="probability folder (default: runs/probability_<name>)")
    p.add_argument("--workers", type=int, help="local worker processes (default: the cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on Dask: local[:N] or a scheduler's address")
    p.add_argument(
        "--trials", type=int, help="trials per campaign (overrides the file and its base scenario)"
    )
    p.add_argument("--resume", metavar="DIR", help="continue an interrupted estimate in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def main(args) -> int:
    resume = args.resume or None
    if resume is not None:
        out = args.out or None
    else:
        out = DEFAULT if args.out is None else args.out
    result = probability(
        args.file or None,
        budget=args.budget,
        trials=args.trials,
        workers=args.workers,
        dask=args.dask,
        out=out,
        resume=resume,
        progress=not args.quiet,
    )
    if not args.quiet:
        print(f"{result.folder}/probability.md: {result.headline}")
    return result.exit_code
