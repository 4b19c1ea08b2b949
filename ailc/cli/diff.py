"""``ailc diff A B``: :func:`ailc.diff` of two run folders (or two sweep folders) into a folder."""

from __future__ import annotations

from ailc.commands.diff import diff
from ailc.commands.inputs import DEFAULT

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("a", metavar="A", help="a run folder (or a sweep folder)")
    p.add_argument("b", metavar="B", help="another of the same kind")
    p.add_argument("--out", help="output folder (default: runs/diff_<A's name>_<B's name>)")


def main(args) -> int:
    result = diff(args.a, args.b, out=DEFAULT if args.out is None else args.out)
    print(f"{result.folder}/diff.md: {result.headline}")
    return result.exit_code
