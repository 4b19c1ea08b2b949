"""``ailc compare SCENARIO``: :func:`ailc.compare` into a compare folder (a JSBSim scenario and its
identified reduced-model twin, one report)."""

from __future__ import annotations

from ailc.cli.common import add_strict
from ailc.commands.compare import compare
from ailc.commands.inputs import DEFAULT

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("scenario", help="scenario YAML file (plant.type: jsbsim), or the name of a shipped one")
    p.add_argument("--out", help="output folder (default: runs/compare_<scenario name>)")
    p.add_argument("--trials", type=int, help="number of trials on both plants (overrides the scenario)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    add_strict(p)


def main(args) -> int:
    # --out is checked (not empty) after the scenario, as ever: compare's function checks it
    out = DEFAULT if args.out is None else args.out
    result = compare(args.scenario, trials=args.trials, out=out, progress=not args.quiet)
    if not args.quiet:
        print(f"{result.paths['document']}: {result.headline}")
    return result.strict_exit_code(args.strict)
