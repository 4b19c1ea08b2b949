"""``ailc validate FILE``: :func:`ailc.validate`, its OK line on stdout and a scenario's warnings
on stderr (exit 0; a file that fails its checks is one line and exit 2)."""

from __future__ import annotations

import sys

from ailc.cli.common import one_line
from ailc.commands.validate import validate

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument(
        "scenario",
        metavar="FILE",
        help="a scenario, aircraft profile, sweep, falsification or probability YAML file, or the name of "
        "a shipped one",
    )


def main(args) -> int:
    result = validate(args.scenario)
    print(result.line)
    for w in result.warnings:  # valid, but likely not to work: said, not refused (exit 0)
        sys.stderr.write(f"{result.source}: warning: {one_line(w)}\n")
    return result.exit_code
