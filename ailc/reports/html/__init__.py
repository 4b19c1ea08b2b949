"""report.html: one self-contained, interactive page beside every folder's Markdown document.

The page is built from the folder's files alone (its marker ``run.json`` names the kind; the
JSON summary, ``trials.csv``, ``traces/*.npz``, ``sweep.csv``, ``falsify.csv``, the PNGs), so
that the page a command writes when it finishes a folder and the one ``ailc report FOLDER``
writes again are the same code and the same bytes, and its numbers are report.md's (the same
files, the same formatter: :func:`ailc.core.units.fmt`).

**Adding a kind's view**: a function ``view(folder: Path) -> Page`` (:mod:`.page`: sections of
text, tables and plotly figures) in a module of this package, named in :data:`VIEWS` under the
folder kind (the ``kind`` of its marker). A kind without a view gets :func:`.generic.generic_view`:
its JSON summary as tables and its PNG figures.

Where it is written: :func:`write_html`, called once per folder where the folder is finished:
a run folder by :func:`ailc.reports.run.write_run_report`, every other kind by
:func:`ailc.commands.result.write_folder` (in the staging folder, before it is put in place) or,
for a folder whose document is written after it was put in place (a sweep, a falsification),
where that document is written.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from typing import Callable

from ailc.core.fileio import write_text
from ailc.reports.html.folder import folder_kind
from ailc.reports.html.page import Page, render

__all__ = ["HTML_NAME", "VIEWS", "view_of", "render_folder", "write_html", "finish_page"]

#: the page's file name, in every folder
HTML_NAME = "report.html"

#: folder kind -> "module:function" of its view in this package (imported when a page is built)
VIEWS: dict[str, str] = {
    "run": "run:run_view",
    "sweep": "sweep:sweep_view",
    "falsify": "falsify:falsify_view",
    "compare": "compare:compare_view",
    "baselines": "compare:baselines_view",
    "probability": "probability:probability_view",
}


def view_of(kind: str) -> Callable[[Path], Page]:
    """The view of folders of ``kind`` (:data:`VIEWS`; the generic one for a kind without)."""
    name = VIEWS.get(kind, "generic:generic_view")
    module, func = name.split(":")
    return getattr(importlib.import_module(f"{__name__}.{module}"), func)


def render_folder(folder: str | Path, kind: str | None = None) -> str:
    """The report.html text of ``folder`` (of ``kind``; default: its marker's)."""
    folder = Path(folder)
    return render(view_of(kind if kind is not None else folder_kind(folder))(folder))


def write_html(folder: str | Path, kind: str | None = None) -> Path:
    """Write ``folder``'s report.html (atomically) and return its path."""
    path = Path(folder) / HTML_NAME
    write_text(path, render_folder(folder, kind))
    return path


def finish_page(folder: str | Path, kind: str, shown: str | Path | None = None) -> Path | None:
    """:func:`write_html` where a command finishes a folder: a page that cannot be built (a view's
    slip on files it did not expect) costs the folder nothing, the results stay, and one line on
    stderr says so and how to write it later (``shown``: the folder's name for that line, when
    ``folder`` is its staging folder); the page's path, or None."""
    try:
        return write_html(folder, kind)
    except Exception as err:  # (never an interrupt)
        where = shown if shown is not None else folder
        sys.stderr.write(
            f"ailc: {where}/{HTML_NAME} not written ({type(err).__name__}: {err}); "
            f"write it with: ailc report {where}\n"
        )
        return None
