"""``ailc report FOLDER``: write a folder's report.html again, from its files.

    import ailc
    r = ailc.report("runs/sweep_paper_tuned_assumption3")   # a ReportResult
    r.path, r.size                                          # the page and its size in bytes

Every folder a command writes holds its report.html already (:mod:`ailc.reports.html`, written when
the folder is finished); this writes it again for an existing folder (one of an older version, a
folder whose page was deleted, or after the page's views changed), by the very code the command
used, so that the page is the same, byte for byte, when the folder is. ``everything=True``
(``--all``) writes the pages of the run folders inside it too (a sweep's kept cases, a
falsification's worst case, a comparison's two sides, the baselines' campaigns). The folder is
locked while its page is written; nothing else in it changes.
"""

from __future__ import annotations

import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ailc.commands.inputs import path_arg
from ailc.commands.result import CommandResult
from ailc.core.errors import AILCError
from ailc.core.fileio import os_message
from ailc.flying.store import hold_folder, read_marker, read_run_folder, refuse_symlink
from ailc.reports.html import HTML_NAME, write_html
from ailc.reports.html.folder import run_folders

__all__ = ["report", "ReportResult"]


@dataclass(frozen=True, repr=False, kw_only=True)
class ReportResult(CommandResult):
    """The page written: ``path`` (the folder's report.html), ``size`` (bytes), the folder's kind
    (``of``: ``run``, ``sweep``, ...) and ``pages``: every page written, the folder's first (with
    ``everything``, those of the run folders inside it after it)."""

    kind = "report"
    document = HTML_NAME

    of: str
    path: Path
    size: int
    pages: tuple[Path, ...] = ()

    @property
    def headline(self) -> str:
        more = f" and {len(self.pages) - 1} run folders' pages" if len(self.pages) > 1 else ""
        return f"the {self.of} folder's page, {self.size / 1e6:.2f} MB{more}"

    def summary(self) -> dict[str, Any]:
        return {
            "kind": self.of,
            "path": str(self.path),
            "size": self.size,
            "pages": [str(p) for p in self.pages],
        }

    def save(self, folder):
        raise AILCError("ailc report writes into the folder it is given: there is nothing to save elsewhere")


def _regular_files(folder: Path) -> None:
    """Every entry of ``folder`` and of its folders one level down a regular file or a folder (not
    a FIFO, a device or a dangling link, which a page's reading would block on or fail at): a
    one-line AILCError otherwise."""
    for d in (folder, *(p for p in folder.iterdir() if p.is_dir() and not p.is_symlink())):
        for p in d.iterdir():
            try:
                mode = p.stat().st_mode
            except OSError as err:
                raise AILCError(
                    f"{p}: cannot be read ({os_message(err)}); ailc report leaves the folder alone"
                ) from None
            if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
                raise AILCError(
                    f"{p}: not a regular file (a device, FIFO or socket); ailc report leaves the folder alone"
                )


def _check(folder: Path) -> str:
    """``folder`` checked before its page is written: an ailc folder (its marker read and checked),
    its page not a symbolic link (never written through, nor replaced), its files regular ones;
    its kind."""
    if folder.is_symlink() or not folder.is_dir():
        raise AILCError(
            f"{folder}: a symbolic link where ailc keeps a run folder; ailc report does not write through it"
            if folder.is_symlink()
            else f"{folder}: no such folder"
        )
    marker = read_marker(folder)
    if marker is None:
        raise AILCError(f"{folder}: not a folder of ailc (it has no run.json)")
    refuse_symlink(folder / HTML_NAME, "page")
    _regular_files(folder)
    if marker["kind"] == "run":  # (a run folder: its results checked by the one reader of run folders)
        read_run_folder(folder)
    return str(marker["kind"])


def _page(folder: Path, kind: str) -> Path:
    """Write ``folder``'s page (of ``kind``, :func:`_check`-ed) holding its lock: rendered whole, then
    written to a temporary file and renamed (:func:`ailc.reports.html.write_html`), so that a folder
    whose files do not make a page keeps its page as it was."""
    lock = hold_folder(folder, kind)
    try:
        try:
            return write_html(folder, kind)
        except (KeyError, ValueError, IndexError, TypeError, AttributeError, ArithmeticError) as err:
            raise AILCError(
                f"{folder}: its files do not make a {kind} report ({type(err).__name__}: "
                f"{' '.join(str(err).split())[:200]})"
            ) from None
        except RecursionError:
            raise AILCError(f"{folder}: its files do not make a {kind} report (nested too deeply)") from None
        except OSError as err:
            raise AILCError(f"{folder}: its page cannot be written: {os_message(err)}") from None
    finally:
        lock.release()


def report(folder: str | Path, *, everything: bool = False) -> ReportResult:
    """Write report.html again in the existing ailc folder ``folder`` (module docstring);
    ``everything``: also in every run folder inside it. Every folder is checked (:func:`_check`)
    before any page is written."""
    folder = path_arg("ailc report: FOLDER", folder)
    if not isinstance(everything, bool):
        raise AILCError(f"ailc report: everything: True or False, got {everything!r}")
    kind = _check(folder)
    subs = []
    if everything:
        subs = [(folder / sub, _check(folder / sub)) for sub in run_folders(folder)]
    path = _page(folder, kind)
    pages = [path, *(_page(sub, k) for sub, k in subs)]
    return ReportResult(of=kind, path=path, size=path.stat().st_size, pages=tuple(pages), folder=folder)
