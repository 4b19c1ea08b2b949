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

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ailc.commands.result import CommandResult
from ailc.core.errors import AILCError
from ailc.flying.store import hold_folder, read_marker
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


def _page(folder: Path) -> tuple[str, Path]:
    """Write ``folder``'s page holding its lock; (its kind, the page)."""
    marker = read_marker(folder)
    if marker is None:
        raise AILCError(f"{folder}: not a folder of ailc (it has no run.json)")
    kind = str(marker.get("kind", ""))
    lock = hold_folder(folder, kind)
    try:
        try:
            return kind, write_html(folder, kind)
        except (KeyError, ValueError, IndexError, TypeError) as err:
            raise AILCError(
                f"{folder}: its files do not make a {kind} report ({type(err).__name__}: {err})"
            ) from None
    finally:
        lock.release()


def report(folder: str | Path, *, everything: bool = False) -> ReportResult:
    """Write report.html again in the existing ailc folder ``folder`` (module docstring);
    ``everything``: also in every run folder inside it."""
    if not str(folder).strip():
        raise AILCError("ailc report: give a FOLDER")
    folder = Path(folder)
    if not folder.is_dir():
        raise AILCError(f"{folder}: no such folder")
    kind, path = _page(folder)
    pages = [path]
    if everything:
        pages += [_page(folder / sub)[1] for sub in run_folders(folder)]
    return ReportResult(of=kind, path=path, size=path.stat().st_size, pages=tuple(pages), folder=folder)
