"""What a page reads from its folder: the JSON summary, the PNG figures, the run folders inside it;
and the blocks every kind's page shares (the provenance line, the static figures, the links)."""

from __future__ import annotations

from pathlib import Path

from ailc.core import fileio
from ailc.flying.store import read_marker
from ailc.reports.html.page import Image, Link, Section, Text

__all__ = [
    "folder_kind",
    "read_json",
    "summary_name",
    "pngs",
    "run_folders",
    "made_line",
    "figures_section",
    "links_section",
]


def folder_kind(folder: Path) -> str:
    """The kind the folder's marker names ("" without a marker)."""
    marker = read_marker(Path(folder))
    return str(marker.get("kind", "")) if marker else ""


def read_json(path: Path) -> dict:
    """A JSON file of the folder ({} when it is missing); a one-line AILCError when it is damaged."""
    if not path.is_file():
        return {}
    data = fileio.read_json(path, "JSON file", "the report cannot read it", most=fileio.MAX_RESULT_BYTES)
    return data if isinstance(data, dict) else {"value": data}


def summary_name(folder: Path, kind: str) -> str:
    """The folder's JSON summary: ``<kind>.json``, else ``summary.json``, else the first JSON file
    that is neither the marker nor a plan ("" when there is none)."""
    for name in (f"{kind}.json", "summary.json"):
        if kind and (folder / name).is_file():
            return name
    others = sorted(
        p.name for p in folder.glob("*.json") if p.name != "run.json" and not p.name.endswith("_plan.json")
    )
    return others[0] if others else ""


def pngs(folder: Path) -> list[str]:
    """The PNG figures at the folder's top, by name."""
    return sorted(p.name for p in folder.glob("*.png"))


def run_folders(folder: Path) -> list[str]:
    """The run folders inside ``folder`` (one or two levels down: ``worst``, ``runs/c0003``), as
    relative paths, in order: each holds a report.md."""
    found = [p.parent for p in folder.glob("*/report.md")] + [p.parent for p in folder.glob("*/*/report.md")]
    return sorted(p.relative_to(folder).as_posix() for p in found)


def made_line(provenance: dict | None) -> list[Text]:
    """The versions the folder was made with (as its summary records them; not the date, nor any
    wall time: a page depends on a folder's results only, so equal results give equal pages)."""
    if not provenance:
        return []
    parts = [f"{k} {v}" for k, v in provenance.items() if k != "date"]
    return [Text(f"Made with {', '.join(parts)}; report.md says when.")]


def figures_section(names: list[str], captions: dict[str, str] | None = None) -> Section | None:
    """The folder's PNG figures (as report.md shows them), folded; None without any."""
    if not names:
        return None
    captions = captions or {}
    return Section(
        "Figures of report.md (static)",
        tuple(Image(n, captions.get(n, n)) for n in names),
        folded=True,
    )


def links_section(folder: Path, document: str = "") -> Section:
    """Links to the folder's own document and to the pages of the run folders inside it."""
    blocks: list = []
    if document and (folder / document).is_file():
        blocks.append(Link(f"{document} (the Markdown document)", document))
    blocks += [Link(f"{r}/ (its report)", f"{r}/report.html") for r in run_folders(folder)]
    return Section("Files", tuple(blocks))
