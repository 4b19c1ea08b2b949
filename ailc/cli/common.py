"""What the modules of the command line share: argparse with one-line usage errors (exit 2), a
message on a line of its own, the ``--strict`` option and the ``--out`` check. The work is the
commands' (:mod:`ailc.commands`); a module here parses, calls, prints and returns the exit code."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ailc.commands.result import MISSED_BAR
from ailc.core.errors import AILCError

__all__ = ["Parser", "one_line", "say", "out_arg", "add_strict"]


def add_strict(p) -> None:
    """The ``--strict`` option of a command that flies campaigns (its result's
    :meth:`~ailc.commands.result.CommandResult.strict_exit_code`)."""
    p.add_argument(
        "--strict",
        action="store_true",
        help=f"exit {MISSED_BAR} when every campaign completed "
        "but one missed its learning bar (for CI; without it such a run exits 0)",
    )


class Parser(argparse.ArgumentParser):
    """argparse with its usage errors as one line and exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {one_line(message)}\n")


def one_line(text: object, most: int = 600) -> str:
    """``text`` (or an error's message: its ``str``) on one line, at most ``most`` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= most else text[:most] + "..."


def say(text: str) -> None:
    """A message on stderr, on a line of its own."""
    sys.stderr.write(f"\n{one_line(text)}\n")


def out_arg(value: str | None, default: str) -> Path:
    """The output folder: ``--out`` if given (not empty), else ``default``."""
    if value is not None and not value.strip():
        raise AILCError("--out: must not be empty")
    return Path(value if value is not None else default)
