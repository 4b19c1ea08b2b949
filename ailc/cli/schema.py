"""``ailc schema [KIND]``: the JSON Schema of a scenario, profile or sweep file, for an editor;
``ailc schema [KIND] --write DIR`` writes it (every kind without KIND) into DIR and says the line
that names it at the top of a YAML file (:mod:`ailc.commands.schema.json_schema`)."""

from __future__ import annotations

import sys
from pathlib import Path

from ailc.commands.schema.json_schema import EDITOR_COMMENT, KINDS, document, text, write
from ailc.core.errors import AILCError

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
    if args.write is None:
        sys.stdout.write(text(args.kind or "scenario"))
        return 0
    if not args.write.strip():
        raise AILCError("--write: must not be empty")
    kinds = (args.kind,) if args.kind else KINDS
    for kind in kinds:
        document(kind)  # an unknown kind is refused before anything is written
    for kind, path in zip(kinds, write(Path(args.write), kinds)):
        print(
            f"{path}: the {kind} file's schema; a YAML file names it in its first line as "
            f"{EDITOR_COMMENT}{Path(path).resolve().as_posix()}"
        )
    return 0
