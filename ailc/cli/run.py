"""``ailc run SCENARIO`` and ``ailc run --resume DIR``: :func:`ailc.run` into a run folder."""

from __future__ import annotations

from ailc.cli.common import add_strict, out_arg
from ailc.commands.inputs import DEFAULT
from ailc.commands.run import EXPLAIN_BUDGET, run

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument(
        "scenario", nargs="?", help="scenario YAML file, or the name of a shipped scenario (ailc list)"
    )
    p.add_argument("--out", help="run folder (default: the scenario's output key)")
    p.add_argument("--trials", type=int, help="number of trials (overrides the scenario)")
    p.add_argument("--resume", metavar="DIR", help="continue an interrupted campaign in run folder DIR")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument(
        "--explain-budget",
        type=int,
        default=EXPLAIN_BUDGET,
        metavar="TRIALS",
        help="on a failing trial, search for its cause flying at most this many trials again "
        f"(default {EXPLAIN_BUDGET}; 0: no search; ailc explain DIR has no budget)",
    )
    add_strict(p)


def main(args) -> int:
    out = (
        None
        if args.resume is not None and args.out is None
        else (DEFAULT if args.out is None else out_arg(args.out, ""))
    )
    result = run(
        args.scenario,
        trials=args.trials,
        out=out,
        resume=args.resume,
        explain_budget=args.explain_budget,
        progress=not args.quiet,
    )
    if not args.quiet:
        print(f"{result.folder}/report.md: {result.headline}")
    return result.strict_exit_code(args.strict)
