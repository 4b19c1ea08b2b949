"""The result of a campaign: per-trial summaries, kept traces, the final learned state; save and load.

A run folder holds ``trials.csv`` (one row per trial), ``traces/trial_NNNN.npz`` (each kept
trace once, written when its trial ends: ``data`` with columns ``trace_labels``,
``telemetry`` with columns ``telemetry_labels``; what a resume and a reader both read),
``summary.json`` (status, plant facts, diagnosis, timings, the kept trials and the labels)
and ``checkpoint.npz`` (its ``estimates``: the learned state after the last trial). Equal
campaigns give byte-identical CSV and NPZ files. A folder of an older version, with the kept
traces gathered in one ``traces.npz``, is read as well.

A trial row's columns are :data:`TRIAL_HEAD`, the controller's ``trial_columns``,
:data:`TRIAL_TAIL`, then the plant's ``trial_columns`` (:func:`trial_columns`).
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .fileio import read_npz, write_csv, write_json, write_npz
from .findings import complete_rows
from .plants.facts import PlantFacts

__all__ = ["TRIAL_HEAD", "TRIAL_TAIL", "trial_columns", "Trace", "CampaignResult", "trace_key", "read_rows",
           "finite_json", "trace_path", "write_trace", "read_trace", "TRACES"]

#: the first columns of trials.csv, every campaign's: trial k, max and rms of z1 (rad), max|u|
#: (rad) and the L2 norm of u over the trial (rad s^0.5)
TRIAL_HEAD = ["trial", "max_abs_z1", "rms_z1", "max_abs_u", "norm_u"]
#: after the controller's columns: samples flown, diverged (0/1), time of the last sample (s),
#: why it stopped, the largest difference of the initial state from trial 1's (Assumption 5)
TRIAL_TAIL = ["samples", "diverged", "stop_time", "reason", "reset_error"]
_INT_COLUMNS = {"trial", "samples", "diverged", "sat_steps", "thr_limited"}
_TEXT_COLUMNS = {"reason"}


def trial_columns(controller, plant) -> list[str]:
    """The columns of trials.csv for ``controller`` flying ``plant``."""
    return TRIAL_HEAD + list(controller.trial_columns) + TRIAL_TAIL + list(plant.trial_columns)


#: the folder of a run folder's kept traces, one file per trial
TRACES = "traces"
#: what a run folder of an older version held the kept traces in, all in one (read, not written)
_OLD_TRACES = "traces.npz"


def trace_key(k: int) -> str:
    return f"trial_{k:04d}"


def trace_path(run_dir: Path, k: int) -> Path:
    """Where run folder ``run_dir`` keeps trial k's trace."""
    return Path(run_dir) / TRACES / f"{trace_key(k)}.npz"


def write_trace(run_dir: Path, tr: "Trace") -> None:
    """Save a kept trace into its file (:func:`trace_path`), atomically."""
    write_npz(trace_path(run_dir, tr.trial), {
        "data": tr.data, "telemetry": tr.telemetry, "trace_labels": np.array(tr.labels, dtype="U32"),
        "telemetry_labels": np.array(tr.telemetry_labels, dtype="U32")})


def read_trace(run_dir: Path, k: int, labels: tuple[str, ...] | None = None) -> "Trace":
    """Trial k's kept trace from its file; ``labels`` name the data's columns when the file does not
    (a file of an older version). Raises what reading a damaged file raises."""
    a = read_npz(trace_path(run_dir, k))
    names = tuple(str(x) for x in a["trace_labels"]) if "trace_labels" in a else tuple(labels or ())
    return Trace(k, a["data"], names, a["telemetry"], tuple(str(x) for x in a["telemetry_labels"]))


@dataclass
class Trace:
    """Time traces of one trial: ``data`` (N, len(labels)), ``telemetry`` (N, n_tel)."""

    trial: int
    data: np.ndarray
    labels: tuple[str, ...]
    telemetry: np.ndarray
    telemetry_labels: tuple[str, ...] = ()

    def __post_init__(self):
        if self.data.ndim != 2 or self.data.shape[1] != len(self.labels):
            raise ValueError(f"trace data must be (N, {len(self.labels)}), got {self.data.shape}")
        if self.telemetry.shape[0] != self.data.shape[0]:
            raise ValueError("telemetry and trace data differ in length")

    def __getitem__(self, name: str) -> np.ndarray:
        if name in self.labels:
            return self.data[:, self.labels.index(name)]
        return self.telemetry[:, self.telemetry_labels.index(name)]


@dataclass
class CampaignResult:
    """Everything a campaign produced. ``rows`` holds one dict per trial (``columns`` order);
    ``state`` is the controller's learned state at the end (:meth:`Controller.state`)."""

    scenario_name: str
    facts: PlantFacts
    columns: list[str]
    rows: list[dict]
    traces: dict[int, Trace]
    state: np.ndarray
    trials_planned: int
    status: str = "completed"          # "completed" or "diverged"
    message: str = ""
    trace_labels: tuple[str, ...] = ()
    telemetry_labels: tuple[str, ...] = ()
    telemetry_units: tuple[str, ...] = ()
    controller_kind: str = "ailc"
    timing: dict = field(default_factory=dict)
    #: the run folder whose store holds the rows (trials.csv) and kept traces (traces/) already:
    #: the campaign was flown into it, or it was loaded from it; None for a campaign in memory
    folder: Path | None = None

    @property
    def success(self) -> bool:
        return self.status == "completed"

    def column(self, name: str) -> np.ndarray:
        return np.array([r[name] for r in self.rows], dtype=float)

    @property
    def trials_run(self) -> int:
        return len(self.rows)

    def complete_trials(self) -> list[int]:
        """The trials that ran to the end (not diverged)."""
        return [r["trial"] for r in complete_rows(self.rows)]

    def last_complete_trace(self) -> int | None:
        """The last complete trial whose trace is kept."""
        done = set(self.complete_trials())
        return max((k for k in self.traces if k in done), default=None)

    # --- persistence --------------------------------------------------------------------
    def save(self, run_dir: Path, extra_summary: dict | None = None) -> None:
        """Write summary.json into ``run_dir`` and, for a campaign its store did not keep there (one
        flown in memory, or in another folder), trials.csv and the kept traces too; the learned state
        is the checkpoint's (written by the store)."""
        run_dir = Path(run_dir)
        kept_there = self.folder is not None and Path(self.folder).resolve() == run_dir.resolve()
        if not kept_there:
            write_csv(run_dir / "trials.csv", self.columns, [[r[c] for c in self.columns] for r in self.rows])
        for tr in self.traces.values():      # (a folder of the older layout: its traces move to traces/)
            if not kept_there or not trace_path(run_dir, tr.trial).is_file():
                write_trace(run_dir, tr)
        (run_dir / _OLD_TRACES).unlink(missing_ok=True)      # the older layout's copy: stale now
        summary = {
            "scenario": self.scenario_name, "plant": self.facts.to_json(), "controller": self.controller_kind,
            "status": self.status, "message": self.message,
            "trials_planned": self.trials_planned, "trials_run": self.trials_run,
            "kept_traces": sorted(self.traces), "trace_labels": list(self.trace_labels),
            "telemetry_labels": list(self.telemetry_labels),
            "telemetry_units": list(self.telemetry_units), "timing": self.timing,
        }
        summary.update(extra_summary or {})
        write_json(run_dir / "summary.json", finite_json(summary))

    @classmethod
    def load(cls, run_dir: str | Path) -> "CampaignResult":
        """The result saved in run folder ``run_dir`` (also one of an older version)."""
        run_dir = Path(run_dir)
        columns, rows = read_rows(run_dir / "trials.csv")
        summary = json.loads((run_dir / "summary.json").read_text())
        tel_labels = tuple(summary.get("telemetry_labels", ()))
        if (run_dir / _OLD_TRACES).is_file():
            arrays = read_npz(run_dir / _OLD_TRACES)
            labels = tuple(str(s) for s in arrays["trace_labels"])
            tel_labels = tuple(str(s) for s in arrays["telemetry_labels"])
            traces = {k: Trace(k, arrays[trace_key(k)], labels, arrays[f"{trace_key(k)}_telemetry"],
                               tel_labels) for k in summary["kept_traces"]}
            state = arrays["estimates"]
        else:
            labels = tuple(summary.get("trace_labels", ()))
            traces = {k: read_trace(run_dir, k, labels) for k in summary["kept_traces"]}
            ck = run_dir / "checkpoint.npz"
            state = read_npz(ck)["estimates"] if ck.is_file() else np.zeros(0)
        return cls(summary["scenario"], PlantFacts.from_json(summary["plant"]), columns, rows, traces,
                   state, summary["trials_planned"], summary["status"], summary["message"],
                   labels, tel_labels, tuple(summary.get("telemetry_units", ())),
                   summary.get("controller", "ailc"), summary.get("timing", {}), run_dir)


def read_rows(path: Path, size: int | None = None) -> tuple[list[str], list[dict]]:
    """Read trials.csv back with exact floats (only its first ``size`` bytes, if given)."""
    with open(path, "rb") as fb:
        text = fb.read(-1 if size is None else size).decode()
    with io.StringIO(text, newline="") as f:
        reader = csv.reader(f)
        columns = next(reader)
        rows = []
        for rec in reader:
            row = {}
            for c, v in zip(columns, rec):
                row[c] = v if c in _TEXT_COLUMNS else int(v) if c in _INT_COLUMNS else float(v)
            rows.append(row)
    return columns, rows


def finite_json(obj):
    """Replace NaN/inf by None so summary.json is strict JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_json(v) for v in obj]
    if isinstance(obj, np.generic):
        return finite_json(obj.item())
    return obj
