"""``ailc schema [KIND]``: the JSON Schema of a scenario, profile or sweep file, for an editor."""

from __future__ import annotations

import sys

from ..json_schema import text

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("kind", nargs="?", default="scenario", help="scenario (default), profile or sweep")


def main(args) -> int:
    sys.stdout.write(text(args.kind))
    return 0
