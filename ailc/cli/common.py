"""What every command of ``ailc`` shares: one-line messages, the common options' checks, the
scenario a command reads, and the one interrupt and output-folder helper (:func:`into_folder`,
:func:`interrupted`: exit 130 on Ctrl-C, 143 on SIGTERM, nothing of a new folder left behind)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

from ailc.core.errors import AILCError
from ailc.core.schema import LIMITS
from ailc.flying.staging import into_new_folder
from ailc.flying.store import read_marker
from ailc.scenario.file import Scenario, load_scenario

__all__ = ["Parser", "one_line", "say", "interrupted", "check_trials", "check_workers", "with_trials",
           "out_arg", "load", "into_folder", "summary_status", "add_strict", "strict", "MISSED_BAR"]

#: the exit status of ``--strict`` when every campaign completed but one missed its learning bar (or a
#: sweep case its pass criteria); without ``--strict`` such a command exits 0
MISSED_BAR = 4


def add_strict(p) -> None:
    """The ``--strict`` option of a command that flies campaigns."""
    p.add_argument("--strict", action="store_true", help=f"exit {MISSED_BAR} when every campaign completed "
                   "but one missed its learning bar (for CI; without it such a run exits 0)")


def strict(args, status: int, missed: bool) -> int:
    """``status``, or :data:`MISSED_BAR` under ``--strict`` when it is 0 and a bar was ``missed``."""
    return MISSED_BAR if status == 0 and missed and getattr(args, "strict", False) else status


class Parser(argparse.ArgumentParser):
    """argparse with its usage errors as one line and exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {one_line(message)}\n")


def one_line(text: str, most: int = 600) -> str:
    """``text`` on one line, at most ``most`` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= most else text[:most] + "..."


def say(text: str) -> None:
    """A message on stderr, on a line of its own."""
    sys.stderr.write(f"\n{one_line(text)}\n")


def interrupted(err: KeyboardInterrupt, message: str) -> int:
    """Say ``message`` for an interrupt and return its exit status: 130 (Ctrl-C) or 143 (SIGTERM)."""
    say(message)
    return getattr(err, "exit_code", 130)


def check_trials(trials: int) -> None:
    """``--trials``: a count of trials within the limit."""
    lim = LIMITS["trials"]
    if trials < 1:
        raise AILCError(f"--trials: must be >= 1, got {trials}")
    if trials > lim.most:
        raise AILCError(f"--trials: must be <= {lim.most:g}, got {trials} ({lim.why})")


def check_workers(workers: int | None) -> None:
    """``--workers``: at least one."""
    if workers is not None and workers < 1:
        raise AILCError(f"--workers: must be >= 1, got {workers}")


def with_trials(scenario: Scenario, trials: int | None) -> Scenario:
    """The scenario with ``--trials`` applied (if given)."""
    if trials is None:
        return scenario
    check_trials(trials)
    return scenario.with_overrides({"trials": trials})


def out_arg(value: str | None, default: str) -> Path:
    """The output folder: ``--out`` if given (not empty), else ``default``."""
    if value is not None and not value.strip():
        raise AILCError("--out: must not be empty")
    return Path(value if value is not None else default)


def load(path: Path) -> Scenario:
    """The scenario file ``path``; a run folder's own ``scenario.yaml`` is read with the
    original's folder, as ``--resume`` reads it."""
    base = None
    if path.name == "scenario.yaml":
        try:
            marker = read_marker(path.parent) or {}
        except AILCError:
            marker = {}
        if marker.get("kind") == "run" and isinstance(marker.get("base_dir"), str):
            base = Path(marker["base_dir"])
    return load_scenario(path, base)


def into_folder(out: Path, kind: str, work: Callable[[Path], object], again: str, *,
                scenario: Scenario | None = None, marker: dict | None = None,
                then: Callable[[object], object] | None = None):
    """:func:`ailc.flying.staging.into_new_folder` for a command: ``work(staging)`` into a fresh
    staging folder of ``out``, put in place as a whole, then ``then(work's result)`` there. On an
    interrupt before the folder is in place, ``out`` stays as it was and the exit status is
    returned (an int), the command to run ``again`` said. Returns then's result (else work's)."""
    return into_new_folder(out, kind, work, scenario=scenario, marker=marker, then=then,
                           on_interrupt=lambda err: interrupted(
                               err, f"interrupted; nothing in {out} was changed. Run again: {again}"))


def summary_status(summary, document: Path, args) -> int:
    """The exit status of a command that wrote ``document`` from ``summary`` (a dict with
    ``headline``, ``exit_code`` and ``missed_bar``, as compare.json and baselines.json hold; an int:
    the status of an interrupt, passed on), its headline said unless ``--quiet``."""
    if isinstance(summary, int):
        return summary
    if not args.quiet:
        print(f"{document}: {summary['headline']}")
    return strict(args, summary["exit_code"], summary["missed_bar"])
