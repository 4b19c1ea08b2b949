"""``ailc init TARGET``: :func:`ailc.init` into a file (default: init_<name>.yaml here)."""

from __future__ import annotations

import sys

from ailc.cli.common import one_line
from ailc.commands.init import init
from ailc.commands.inputs import DEFAULT

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("target", help="aircraft profile (a shipped name or a file) or a scenario (its plant)")
    p.add_argument("--out", help="the scenario file to write (default: init_<name>.yaml here)")
    p.add_argument(
        "--reference",
        help="the reference's keys as YAML, e.g. '{amplitude: 0.03, period: 30}' "
        "(default: 3 deg over a 20 s period)",
    )
    p.add_argument("--T", type=float, help="trial length, s (default: the reference's period)")
    p.add_argument("--force", action="store_true", help="replace an existing file")


def main(args) -> int:
    out = DEFAULT if args.out is None else args.out
    result = init(args.target, out=out, reference=args.reference, T=args.T, force=args.force)
    for warning in result.warnings:
        sys.stderr.write(f"{result.path}: warning: {one_line(warning)}\n")
    print(f"{result.path}: {result.headline}")
    return 0
