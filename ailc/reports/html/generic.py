"""The page of a folder kind without a view of its own (:data:`ailc.reports.html.VIEWS`): its
JSON summary as tables (the top-level numbers and words in one table, each list of records in
its own), its PNG figures, links to its document and to the run folders inside it."""

from __future__ import annotations

from pathlib import Path

from ailc.reports.html.folder import folder_kind, links_section, made_line, pngs, read_json, summary_name
from ailc.reports.html.page import Image, Page, Section, Table

__all__ = ["generic_view", "summary_sections", "MOST_ROWS", "VOLATILE"]

#: what a page leaves out of a summary: when and how fast it was made (so that equal results give
#: equal pages; the JSON file and report.md hold them)
VOLATILE = ("provenance", "timing")
#: the most rows of one list a page shows (the JSON file holds them all)
MOST_ROWS = 500


def _scalar(v) -> bool:
    return v is None or isinstance(v, (str, int, float, bool))


def _flat(d: dict, prefix: str = "", depth: int = 0) -> list[tuple[str, object]]:
    """(dotted key, value) of the scalars of ``d``, its nested mappings to depth 3 and its lists of
    scalars (joined); lists of records are left to :func:`_record_lists`."""
    out: list[tuple[str, object]] = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if _scalar(v):
            out.append((key, v))
        elif isinstance(v, dict) and depth < 3:
            out += _flat(v, f"{key}.", depth + 1)
        elif isinstance(v, list) and all(_scalar(x) for x in v):
            out.append((key, ", ".join("-" if x is None else str(x) for x in v)))
    return out


def _record_lists(d: dict, prefix: str = "", depth: int = 0) -> list[tuple[str, list[dict]]]:
    out: list[tuple[str, list[dict]]] = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            out.append((key, v))
        elif isinstance(v, dict) and depth < 3:
            out += _record_lists(v, f"{key}.", depth + 1)
    return out


def _records_table(name: str, records: list[dict]) -> Table:
    header: list[str] = []
    for r in records:
        header += [k for k, v in r.items() if k not in header and _scalar(v)]
    shown = records[:MOST_ROWS]
    more = f" (the first {MOST_ROWS} of {len(records)})" if len(records) > MOST_ROWS else ""
    return Table(
        tuple(header),
        tuple(tuple(r.get(h) for h in header) for r in shown),
        caption=f"{name}{more}",
        sortable=True,
    )


def summary_sections(summary: dict, title: str) -> list[Section]:
    """A JSON summary as tables: one of its numbers and words, one per list of records."""
    flat = [(k, v) for k, v in _flat(summary) if not k.startswith(VOLATILE)]
    blocks: list = [Table(("key", "value"), tuple(flat), caption=title)] if flat else []
    blocks += [_records_table(n, recs) for n, recs in _record_lists(summary) if not n.startswith(VOLATILE)]
    return [Section("Summary", tuple(blocks))] if blocks else []


def generic_view(folder: Path) -> Page:
    """The page of a folder of any kind (module docstring)."""
    kind = folder_kind(folder) or "folder"
    name = summary_name(folder, kind)
    summary = read_json(folder / name) if name else {}
    what = summary.get("name") or summary.get("scenario") or ""
    sections = summary_sections(summary, f"{name}: every number and word")
    figs = pngs(folder)
    if figs:
        sections.append(Section("Figures", tuple(Image(n, n) for n in figs)))
    document = next((p.name for p in sorted(folder.glob("*.md"))), "")
    sections.append(links_section(folder, document))
    lines = [f"{kind} folder; numbers from {name}" if name else f"{kind} folder"]
    return Page(
        f"ailc {kind}: {what}" if what else f"ailc {kind}",
        tuple(lines),
        tuple(sections) + (Section("Provenance", tuple(made_line(summary.get("provenance")))),),
    )
