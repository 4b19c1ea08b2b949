"""``ailc diff A B``: two run folders (or two sweep folders) side by side, in memory or into a folder.

    import ailc
    d = ailc.diff("runs/a", "runs/b")     # in memory: a DiffResult, nothing written
    d.headline, d.verdicts_changed        # "20 of 20 trials identical; 0 verdicts changed"
    d.to_pandas(), d.plot()               # the per-column (runs) or per-case (sweeps) numbers, the figure
    d.save("runs/diff_a_b")               # the folder ailc diff writes (diff.json, diff.md, the figure)

Every number comes from the folders' own files (:mod:`ailc.commands.diff.folders`); nothing is flown.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ailc.commands.diff.folders import diff_folders
from ailc.commands.diff.report import diff_figures, write_diff
from ailc.commands.inputs import Out, named_folder, output_folder, path_arg
from ailc.commands.result import CommandResult, into_folder
from ailc.core.errors import AILCError
from ailc.core.version import provenance
from ailc.flying.results import CampaignResult, require_pandas

__all__ = ["diff", "DiffResult"]


@dataclass(frozen=True, repr=False, kw_only=True)
class DiffResult(CommandResult):
    """The comparison of folders ``a`` and ``b`` (both run folders or both sweep folders):
    ``data``, what diff.json holds (the provenance of each, the numbers, the verdicts that
    changed; units as in the folders: rad, rad/s, s), and for run folders both campaigns
    (``campaigns``: ``a``, ``b``), which the figure draws."""

    kind = "diff"
    document = "diff.md"
    summary_file = "diff.json"

    a: Path
    b: Path
    data: dict[str, Any]
    campaigns: dict[str, CampaignResult] = field(default_factory=dict)

    @property
    def compared(self) -> str:
        """The kind of the folders compared: ``run`` or ``sweep``."""
        return self.data["kind"]

    @property
    def common(self) -> int:
        """The trials (run folders) or cases (sweep folders) both hold."""
        return self.data["common_trials" if self.compared == "run" else "common_cases"]

    @property
    def identical(self) -> int:
        """How many of the :attr:`common` rows are identical in every column."""
        return self.data["identical_rows"]

    @property
    def verdicts_changed(self) -> list[dict]:
        """The verdicts that differ: findings by key and the learning bar (runs), the cases whose
        pass or divergence changed (sweeps)."""
        return self.data["verdicts_changed"]

    @property
    def headline(self) -> str:
        changed = len(self.verdicts_changed)
        return (
            f"{self.identical} of {self.common} {'trials' if self.compared == 'run' else 'cases'} identical; "
            f"{changed} verdict{'s' if changed != 1 else ''} changed"
        )

    def summary(self) -> dict[str, Any]:
        """diff.json's content."""
        return self.data

    def to_pandas(self):
        """Run folders: each column's values at trial 1 and the last common trial in A and B, its
        largest relative difference and where, indexed by column; sweep folders: each common
        case's learning ratio, pass and divergence in A and B, indexed by case. Needs pandas."""
        pd = require_pandas()
        if self.compared == "run":
            return pd.DataFrame(self.data["columns"]).set_index("column")
        return pd.DataFrame(self.data["per_case"]).set_index("case")

    def plot(self) -> list:
        """The document's figure: the learning curves overlaid (runs), the learning ratio of each
        case against each (sweeps)."""
        return [f.draw() for f in diff_figures(self.data, self.campaigns)]

    def _write(self, staging: Path, folder: Path) -> None:
        write_diff(staging, self.data, self.campaigns)

    def _marker(self) -> dict:
        return {"a": str(self.a), "b": str(self.b)}


def _folder(x: str | Path | CommandResult, side: str) -> Path:
    """A folder to compare: a path, or a run or sweep result that has one."""
    if isinstance(x, CommandResult):
        if x.folder is None:
            raise AILCError(f"ailc diff: {side} is a {x.kind} result in memory: save it to a folder first")
        return Path(x.folder)
    return path_arg(f"ailc diff: {side}", x)


def diff(a: str | Path | CommandResult, b: str | Path | CommandResult, *, out: Out = None) -> DiffResult:
    """Compare the run folders (or sweep folders) ``a`` and ``b`` (paths, or results that have a
    folder: :class:`~ailc.commands.run.RunResult`, :class:`~ailc.commands.sweep.SweepResult`), both
    read and checked before anything is written: in memory (``out`` None), or into the folder
    ``out`` (:data:`ailc.AUTO`: ``runs/diff_<A's name>_<B's name>``)."""
    a, b = _folder(a, "A"), _folder(b, "B")
    data, campaigns = diff_folders(a, b)
    folder = output_folder(out, named_folder("diff", f"{a.resolve().name}_{b.resolve().name}"))
    result = DiffResult(a=a, b=b, data={**data, "made": provenance()}, campaigns=campaigns)
    if folder is None:
        return result
    return into_folder(
        folder, result.kind, lambda: result, marker=result._marker(), again=f"ailc diff {a} {b}"
    )
