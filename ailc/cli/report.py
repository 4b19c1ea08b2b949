"""``ailc report FOLDER``: :func:`ailc.report`, a folder's report.html written again from its files."""

from __future__ import annotations

from ailc.commands.report import report

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument(
        "folder", metavar="FOLDER", help="a folder an ailc command wrote (run, sweep, falsify, ...)"
    )
    p.add_argument(
        "--all",
        action="store_true",
        dest="everything",
        help="also the pages of the run folders inside it (a sweep's kept cases, a falsification's worst)",
    )


def main(args) -> int:
    result = report(args.folder, everything=args.everything)
    print(f"{result.path}: {result.headline}")
    return result.exit_code
