"""Where a campaign keeps its rows, kept traces and checkpoint: a run folder, or memory.

:class:`RunStore` is the run folder's contract. After every trial the trial's row is
appended to ``trials.csv``, then ``checkpoint.npz`` (learned state, trials done, the length
of trials.csv they account for, trial 1's initial state, whether the campaign stopped) is
replaced atomically; kept traces go to ``traces/``. A campaign killed at any moment resumes
from its last completed trial (a row past the checkpoint is cut off) and ends identical to
an uninterrupted run; a checkpoint costs the same at trial 400 as at trial 1.
:class:`MemoryStore` keeps the same in memory (for sweeps of many campaigns in one process).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import AILCError
from .fileio import csv_lines, read_npz, write_json, write_npz, write_text
from .results import Trace, read_rows, trace_key

__all__ = ["Resumed", "RunStore", "MemoryStore", "CHECKPOINT", "RUN_MARKER", "write_run_marker",
           "load_run_scenario"]

CHECKPOINT = "checkpoint.npz"
#: what says a folder is a run folder of this tool, and where its scenario came from
RUN_MARKER = "run.json"


def write_run_marker(run_dir: Path, scenario) -> None:
    """Mark ``run_dir`` as a run folder: the tool, the scenario's file and the folder its
    relative paths are read from (its copy ``scenario.yaml`` is read with that folder)."""
    write_json(Path(run_dir) / RUN_MARKER, {
        "tool": "ailc", "kind": "run", "scenario_source": os.path.abspath(scenario.source),
        "base_dir": str(scenario.base_dir) if scenario.base_dir else None})


def load_run_scenario(run_dir: Path):
    """The scenario of run folder ``run_dir`` (its ``scenario.yaml``, with the original's folder)."""
    from .scenario import load_scenario

    run_dir = Path(run_dir)
    if not (run_dir / "scenario.yaml").is_file():
        raise AILCError(f"{run_dir}: not a run folder (no scenario.yaml)")
    marker = run_dir / RUN_MARKER
    base = json.loads(marker.read_text()).get("base_dir") if marker.is_file() else None
    return load_scenario(run_dir / "scenario.yaml", Path(base) if base else None)


@dataclass
class Resumed:
    """What a store holds of a campaign: trials done, their rows and kept traces, the learned
    state after them, trial 1's initial state and whether the campaign had stopped."""

    k_done: int = 0
    rows: list[dict] = field(default_factory=list)
    traces: dict[int, Trace] = field(default_factory=dict)
    state: np.ndarray | None = None
    x0_first: np.ndarray | None = None
    stopped: bool = False


class RunStore:
    """The run folder ``run_dir`` as a campaign's store; ``digest`` identifies the scenario."""

    def __init__(self, run_dir: str | Path, digest: str):
        self.run_dir, self.digest = Path(run_dir), digest

    def resume(self, labels: tuple[str, ...]) -> Resumed:
        """Read the checkpoint back (cutting trials.csv to what it accounts for)."""
        run_dir = self.run_dir
        path = run_dir / CHECKPOINT
        if not path.exists():
            raise AILCError(f"{run_dir}: no checkpoint to resume from ({CHECKPOINT} missing)")
        ck = read_npz(path)
        if str(ck["digest"]) != self.digest:
            raise AILCError(f"{run_dir}: the checkpoint was written by a different scenario; cannot resume")
        k_done = int(ck["k_done"])
        with open(run_dir / "trials.csv", "r+b") as f:       # drop what was appended after the checkpoint
            f.truncate(int(ck["csv_bytes"]))
        _, rows = read_rows(run_dir / "trials.csv")
        if len(rows) != k_done:
            raise AILCError(f"{run_dir}: trials.csv has {len(rows)} rows, the checkpoint {k_done} trials")
        traces = {}
        for f in sorted((run_dir / "traces").glob("trial_*.npz")):
            k = int(f.stem.split("_")[1])
            if k <= k_done:
                a = read_npz(f)
                traces[k] = Trace(k, a["data"], labels, a["telemetry"],
                                  tuple(str(s) for s in a["telemetry_labels"]))
        return Resumed(k_done, rows, traces, ck["estimates"], ck["x0_first"], bool(ck["stopped"]))

    def keep(self, tr: Trace) -> None:
        """Save a kept trace (traces/trial_NNNN.npz)."""
        write_npz(self.run_dir / "traces" / f"{trace_key(tr.trial)}.npz",
                  {"data": tr.data, "telemetry": tr.telemetry,
                   "telemetry_labels": np.array(tr.telemetry_labels, dtype="U32")})

    def checkpoint(self, columns: list[str], row: dict, state: np.ndarray, k: int, x0_first,
                   stopped: bool) -> None:
        """Append trial k's row to trials.csv, then record the checkpoint (atomically).

        The row goes first: if the process dies between the two, resume trusts the checkpoint
        and cuts trials.csv back to the length it records.
        """
        path = self.run_dir / "trials.csv"
        if k == 1:
            write_text(path, csv_lines([columns]))
        with open(path, "ab") as f:
            f.write(csv_lines([[row[c] for c in columns]]).encode())
            size = f.tell()
        write_npz(self.run_dir / CHECKPOINT, {"digest": np.array(self.digest), "k_done": np.array(k),
                                              "csv_bytes": np.array(size), "estimates": state,
                                              "x0_first": x0_first, "stopped": np.array(stopped)})


class MemoryStore:
    """A campaign's store in memory: the same contract as :class:`RunStore`, no files."""

    def __init__(self):
        self.saved = Resumed()

    def resume(self, labels: tuple[str, ...]) -> Resumed:
        return self.saved

    def keep(self, tr: Trace) -> None:
        self.saved.traces[tr.trial] = tr

    def checkpoint(self, columns, row, state, k, x0_first, stopped) -> None:
        s = self.saved
        s.rows.append(row)
        s.k_done, s.state, s.x0_first, s.stopped = k, state.copy(), x0_first, stopped
