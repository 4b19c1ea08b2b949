"""``ailc schema [KIND]``: the JSON Schema of a scenario, profile, sweep or probability file, for an editor;
``ailc schema [KIND] --write DIR`` writes it (every kind without KIND) into DIR and says the line
that names it at the top of a YAML file (:func:`ailc.schema`)."""

from __future__ import annotations

import sys

from ailc.commands.schema import schema

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("kind", nargs="?", help="scenario (default), profile or sweep")
    p.add_argument(
        "--write",
        metavar="DIR",
        help="write the schema (of every kind, without KIND) into DIR "
        "as KIND.schema.json, instead of printing it",
    )


def main(args) -> int:
    result = schema(args.kind, write=args.write)
    if args.write is None:
        sys.stdout.write(result.text)
    for line in result.lines:
        print(line)
    return 0
