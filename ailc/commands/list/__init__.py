"""``ailc list``: the shipped aircraft profiles, scenarios, sweeps, falsifications and probability
files, each with its description.

import ailc
r = ailc.shipped()                # a ShippedResult
r.scenarios["paper_tuned"].path   # a shipped scenario's file
print(r.text)                     # what ailc list prints
r.to_pandas()                     # one row per file: kind, name, description, path
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ailc.commands.result import CommandResult
from ailc.core.catalog import display
from ailc.core.catalog import shipped as shipped_files
from ailc.core.errors import AILCError
from ailc.core.fileio import read_yaml

__all__ = ["shipped", "ShippedResult", "ShippedFile", "KINDS", "WIDTH"]

#: the width of a listing line (characters); a description is cut to what is left of it
WIDTH = 110
#: (the folder of the shipped files, the title ``ailc list`` gives them), in the order listed
KINDS = (
    ("aircraft", "aircraft profiles (a scenario's plant.aircraft: NAME)"),
    ("scenarios", "scenarios (ailc run NAME)"),
    ("sweeps", "sweeps (ailc sweep NAME)"),
    ("falsify", "falsifications (ailc falsify NAME)"),
    ("probability", "probability files (ailc probability NAME)"),
)


@dataclass(frozen=True)
class ShippedFile:
    """One shipped file: its kind (``aircraft``, ``scenarios``, ``sweeps``, ``falsify``,
    ``probability``), the name a command
    takes it by, its description (on one line) and its path."""

    kind: str
    name: str
    description: str
    path: Path


@dataclass(frozen=True, repr=False, kw_only=True)
class ShippedResult(CommandResult):
    """The shipped files (``files``, in the order ``ailc list`` lists them: aircraft profiles,
    scenarios, sweeps, falsifications, probability files, each kind by name); ``text`` is what
    ``ailc list`` prints."""

    kind = "list"

    files: tuple[ShippedFile, ...]

    def of(self, kind: str) -> dict[str, ShippedFile]:
        """The shipped files of ``kind`` (``aircraft``, ``scenarios``, ``sweeps``, ``falsify``,
        ``probability``) by name."""
        if kind not in dict(KINDS):
            raise AILCError(f"no shipped files of kind {kind!r} (one of: {', '.join(k for k, _ in KINDS)})")
        return {f.name: f for f in self.files if f.kind == kind}

    @property
    def aircraft(self) -> dict[str, ShippedFile]:
        """The shipped aircraft profiles by name (a scenario's ``plant.aircraft: NAME``)."""
        return self.of("aircraft")

    @property
    def scenarios(self) -> dict[str, ShippedFile]:
        """The shipped scenarios by name (``ailc run NAME``)."""
        return self.of("scenarios")

    @property
    def sweeps(self) -> dict[str, ShippedFile]:
        """The shipped sweeps by name (``ailc sweep NAME``)."""
        return self.of("sweeps")

    @property
    def falsifications(self) -> dict[str, ShippedFile]:
        """The shipped falsification files by name (``ailc falsify NAME``)."""
        return self.of("falsify")

    @property
    def probabilities(self) -> dict[str, ShippedFile]:
        """The shipped probability files by name (``ailc probability NAME``)."""
        return self.of("probability")

    @property
    def text(self) -> str:
        """What ``ailc list`` prints: each kind's title, then a line per file (its name in one
        column for all kinds, its description cut to :data:`WIDTH` characters) and its folder."""
        width = max((len(f.name) for f in self.files), default=0)  # one column for all
        room = max(20, WIDTH - width - 3)
        lines = []
        for kind, title in KINDS:
            files = list(self.of(kind).values())
            lines.append(f"{title}:")
            for f in files:
                d = f.description
                lines.append(f"  {f.name:{width}s} {d if len(d) <= room else d[: room - 3] + '...'}")
            lines.append(f"  (in {display(files[-1].path.parent)})" if files else "  (none)")
        return "\n".join(lines) + "\n"

    @property
    def headline(self) -> str:
        n = {kind: len(self.of(kind)) for kind, _ in KINDS}
        return (
            f"{n['aircraft']} aircraft profiles, {n['scenarios']} scenarios, {n['sweeps']} sweeps, "
            f"{n['falsify']} falsifications, {n['probability']} probability files"
        )

    def to_pandas(self):
        """One row per shipped file: kind, name, description, path (needs pandas)."""
        import pandas as pd  # deferred (pandas is optional and slow to import)

        return pd.DataFrame(
            [(f.kind, f.name, f.description, str(f.path)) for f in self.files],
            columns=["kind", "name", "description", "path"],
        )

    def save(self, folder: str | Path) -> ShippedResult:
        """``ailc list`` writes nothing: refused."""
        raise AILCError("ailc list writes nothing: a list result has no folder to save")

    def __repr__(self) -> str:
        return f"ShippedResult({self.headline})"


def _description(path: Path) -> str:
    """A shipped file's ``description`` on one line ("" without one)."""
    return " ".join(str((read_yaml(path) or {}).get("description", "")).split())


def shipped() -> ShippedResult:
    """The shipped aircraft profiles, scenarios, sweeps, falsifications and probability files
    (``ailc list``), each with its description and path."""
    return ShippedResult(
        files=tuple(
            ShippedFile(kind, name, _description(path), path)
            for kind, _ in KINDS
            for name, path in shipped_files(kind).items()
        )
    )
