"""What every command of ``ailc`` shares: one-line messages, the common options' checks, the
scenario a command reads, and the one interrupt and output-folder helper (:func:`into_folder`,
:func:`interrupted`: exit 130 on Ctrl-C, 143 on SIGTERM, nothing of a new folder left behind)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

from ailc.commands.inputs import check_trials, check_workers, with_trials
from ailc.commands.inputs import load_file as load
from ailc.commands.result import MISSED_BAR
from ailc.core.errors import AILCError
from ailc.flying.staging import into_new_folder
from ailc.scenario.file import Scenario

__all__ = [
    "Parser",
    "one_line",
    "say",
    "interrupted",
    "check_trials",
    "check_workers",
    "with_trials",
    "out_arg",
    "load",
    "into_folder",
    "summary_status",
    "add_strict",
    "strict",
    "MISSED_BAR",
]


def add_strict(p) -> None:
    """The ``--strict`` option of a command that flies campaigns."""
    p.add_argument(
        "--strict",
        action="store_true",
        help=f"exit {MISSED_BAR} when every campaign completed "
        "but one missed its learning bar (for CI; without it such a run exits 0)",
    )


def strict(args, status: int, missed: bool) -> int:
    """``status``, or :data:`MISSED_BAR` under ``--strict`` when it is 0 and a bar was ``missed``."""
    return MISSED_BAR if status == 0 and missed and getattr(args, "strict", False) else status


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


def interrupted(err: KeyboardInterrupt, message: str) -> int:
    """Say ``message`` for an interrupt and return its exit status: 130 (Ctrl-C) or 143 (SIGTERM)."""
    say(message)
    return getattr(err, "exit_code", 130)


def out_arg(value: str | None, default: str) -> Path:
    """The output folder: ``--out`` if given (not empty), else ``default``."""
    if value is not None and not value.strip():
        raise AILCError("--out: must not be empty")
    return Path(value if value is not None else default)


def into_folder(
    out: Path,
    kind: str,
    work: Callable[[Path], object],
    again: str,
    *,
    scenario: Scenario | None = None,
    marker: dict | None = None,
    then: Callable[[object], object] | None = None,
):
    """:func:`ailc.flying.staging.into_new_folder` for a command: ``work(staging)`` into a fresh
    staging folder of ``out``, put in place as a whole, then ``then(work's result)`` there. On an
    interrupt before the folder is in place, ``out`` stays as it was and the exit status is
    returned (an int), the command to run ``again`` said. Returns then's result (else work's)."""
    return into_new_folder(
        out,
        kind,
        work,
        scenario=scenario,
        marker=marker,
        then=then,
        on_interrupt=lambda err: interrupted(
            err, f"interrupted; nothing in {out} was changed. Run again: {again}"
        ),
    )


def summary_status(summary, document: Path, args) -> int:
    """The exit status of a command that wrote ``document`` from ``summary`` (a dict with
    ``headline``, ``exit_code`` and ``missed_bar``, as compare.json and baselines.json hold; an int:
    the status of an interrupt, passed on), its headline said unless ``--quiet``."""
    if isinstance(summary, int):
        return summary
    if not args.quiet:
        print(f"{document}: {summary['headline']}")
    return strict(args, summary["exit_code"], summary["missed_bar"])
