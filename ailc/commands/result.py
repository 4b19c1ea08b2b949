"""What every command returns, and how it writes its folder.

A command is a function (``ailc.run``, ``ailc.sweep``, ...: one package per command in
:mod:`ailc.commands`) that takes typed inputs and returns a :class:`CommandResult`: an immutable
object with the numbers, the verdicts and, once written, the folder that holds them, in the
spirit of SciPy's ``OptimizeResult`` and python-control's ``TimeResponseData``:

- :attr:`~CommandResult.exit_code`: the status the command line exits with (0; 1 when a campaign
  diverged), and :attr:`~CommandResult.missed` what ``--strict`` judges (a learning bar or a pass
  criterion missed: exit 4 under ``--strict``);
- :meth:`~CommandResult.summary`: the dict the folder's JSON summary holds;
- :meth:`~CommandResult.to_pandas` and :meth:`~CommandResult.plot` (matplotlib figures, no pyplot
  state) where they fit;
- :meth:`~CommandResult.save`: the folder written as the command writes it (through
  :func:`write_folder`: a fresh staging folder put in place as a whole, so that a previous result
  is never destroyed or mixed), returning the result with :attr:`~CommandResult.folder` set;
- a short ``repr``: the kind, the headline and the folder.

A function writes nothing unless it is given ``out`` (a folder) or asked to ``save``; with
``progress=True`` it says on stderr what it is doing, as the command line does. Bad input
raises :class:`ailc.core.errors.AILCError` with the command's one-line message; an interrupt
(Ctrl-C, SIGTERM under the command line) is a ``KeyboardInterrupt`` whose ``message`` says what
was kept and how to go on (:func:`interrupt_message`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, ClassVar, TypeVar

from ailc.core.errors import AILCError
from ailc.flying.staging import into_new_folder
from ailc.scenario.file import Scenario

__all__ = ["CommandResult", "write_folder", "write_page", "into_folder", "interrupt_message", "MISSED_BAR"]

#: the exit status of ``--strict`` when every campaign completed but one missed its learning bar (or a
#: sweep case its pass criteria); without ``--strict`` such a command exits 0
MISSED_BAR = 4

R = TypeVar("R", bound="CommandResult")


@dataclass(frozen=True, repr=False, kw_only=True)
class CommandResult:
    """The common part of every command's result (module docstring). ``folder`` is where it is
    written (None: in memory only)."""

    #: the command (``run``, ``sweep``, ...): the kind of folder it writes
    kind: ClassVar[str] = ""
    #: the folder's main document, relative to it (``report.md``, ``sweep.md``)
    document: ClassVar[str] = ""
    #: the folder's JSON summary, relative to it (``summary.json``, ``sweep.json``)
    summary_file: ClassVar[str] = ""

    folder: Path | None = None

    # --- what the command line reads ----------------------------------------------------------
    @property
    def exit_code(self) -> int:
        """The command's exit status: 0, or 1 when a campaign diverged (a result, not an error)."""
        return 0

    @property
    def missed(self) -> bool:
        """Whether a learning bar or a pass criterion was missed (``--strict`` exits 4 then)."""
        return False

    def strict_exit_code(self, strict: bool) -> int:
        """:attr:`exit_code`, or :data:`MISSED_BAR` when ``strict``, it is 0 and :attr:`missed`."""
        return MISSED_BAR if strict and self.exit_code == 0 and self.missed else self.exit_code

    @property
    def headline(self) -> str:
        """One line: what came out (the command line prints it after the document's path)."""
        return ""

    # --- what a notebook reads ----------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The dict the folder's JSON summary (:attr:`summary_file`) holds."""
        raise NotImplementedError

    def to_pandas(self):
        """The result's rows as a DataFrame (needs pandas)."""
        raise AILCError(f"a {self.kind} result has no table (to_pandas)")

    def plot(self) -> list:
        """The document's figures as matplotlib figures (no pyplot state: they show in a
        notebook as they are)."""
        raise AILCError(f"a {self.kind} result has no figures (plot)")

    @property
    def paths(self) -> dict[str, Path]:
        """What the folder holds by role (``document``, ``summary``, ...); empty in memory."""
        if self.folder is None:
            return {}
        out = {"folder": self.folder}
        if self.document:
            out["document"] = self.folder / self.document
        if self.summary_file:
            out["summary"] = self.folder / self.summary_file
        return out

    # --- writing ------------------------------------------------------------------------------
    def save(self: R, folder: str | Path) -> R:
        """Write the folder the command writes into ``folder`` (new, empty, or a previous folder
        of this kind, replaced as a whole); the result with :attr:`folder` set."""
        folder = Path(folder)
        write_folder(folder, self.kind, lambda staging: self._write(staging, folder), marker=self._marker())
        return dataclasses.replace(self, folder=folder)

    def _write(self, staging: Path, folder: Path) -> None:
        """Write the folder's content into ``staging``: the new folder ``folder`` before it is put in
        place (what names the folder, a document's re-run commands or a case's file, names
        ``folder``)."""
        raise NotImplementedError

    def _marker(self) -> dict:
        """What the folder's marker (run.json) records besides the tool and the kind."""
        return {}

    def __repr__(self) -> str:
        where = f"; {self.folder}" if self.folder is not None else "; in memory"
        return f"{type(self).__name__}({self.headline}{where})"


def write_folder(
    out: Path,
    kind: str,
    work: Callable[[Path], object],
    *,
    scenario: Scenario | None = None,
    marker: dict | None = None,
    then: Callable[[object], object] | None = None,
    again: str = "",
):
    """The one way a command writes a folder of its own: ``work(staging)`` into a fresh staging
    folder of ``out`` (refused, nothing changed, when ``out`` is a file or a non-empty folder of
    anything else), put in place as a whole, then ``then(work's result)`` there holding its lock
    (:func:`ailc.flying.staging.into_new_folder`). The staging folder, once ``work`` has written its
    document, gets its report.html there (:func:`write_page`). On an interrupt before the folder is
    in place ``out`` stays as it was and the ``KeyboardInterrupt`` says so (and how to run ``again``)."""

    def finished(staging: Path):
        done = work(staging)
        write_page(staging, kind, out)
        return done

    try:
        return into_new_folder(Path(out), kind, finished, scenario=scenario, marker=marker, then=then)
    except KeyboardInterrupt as err:
        if not hasattr(err, "message"):
            interrupt_message(
                err, f"interrupted; nothing in {out} was changed" + (f". Run again: {again}" if again else "")
            )
        raise


def write_page(folder: Path, kind: str, shown: Path | None = None) -> None:
    """Write ``folder``'s report.html (:func:`ailc.reports.html.finish_page`) once its document
    (a ``*.md``) is there: a folder whose document comes later (a sweep's, a falsification's: after
    it is put in place) gets its page where that document is written, a run folder its own from
    :func:`ailc.reports.run.write_run_report`. ``shown``: the folder's name when ``folder`` is its
    staging folder."""
    if kind == "run" or not any(Path(folder).glob("*.md")):
        return
    # deferred (start-up: the page's toolkit, only once a folder is done)
    from ailc.reports.html import finish_page

    finish_page(folder, kind, shown)


def into_folder(
    folder: Path,
    kind: str,
    compute: Callable[[], R],
    *,
    scenario: Scenario | None = None,
    marker: dict | None = None,
    again: str = "",
) -> R:
    """A command's work, ``compute()``, done for the new folder ``folder`` of ``kind`` and its result
    written there (its ``_write``) through :func:`write_folder`: the folder checked (and, with a
    ``scenario``, what ``ailc run`` checks before its first trial) before the work and locked
    during it, put in place as a whole after it; the result, with its folder set."""

    def work(staging: Path) -> R:
        result = compute()
        result._write(staging, folder)
        return result

    done = write_folder(folder, kind, work, scenario=scenario, marker=marker, again=again)
    return dataclasses.replace(done, folder=folder)


def interrupt_message(err: KeyboardInterrupt, message: str) -> KeyboardInterrupt:
    """Attach ``message`` (what was kept, how to go on) to the interrupt ``err`` for whoever
    reports it (the command line says it and exits 130 or 143); returns ``err``."""
    err.message = message  # type: ignore[attr-defined]
    return err
