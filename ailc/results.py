"""The result of a campaign: per-trial summaries, kept traces, final estimates; save and load.

A run folder holds ``trials.csv`` (one row per trial), ``traces.npz`` (the kept traces,
``trial_0001`` etc., columns named in ``trace_labels``/``telemetry_labels``) and
``summary.json`` (status, diagnosis, timings). Equal campaigns give byte-identical CSV and NPZ.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .controller import TRACE_LABELS
from .fileio import read_npz, write_csv, write_json, write_npz

__all__ = ["TRIAL_COLUMNS", "Trace", "CampaignResult", "trace_key", "read_rows", "finite_json"]

#: columns of trials.csv every plant has (plants may add their own after these)
TRIAL_COLUMNS = [
    "trial", "max_abs_z1", "rms_z1", "max_abs_u", "norm_u",
    "w1_norm", "w2_norm", "w3_norm", "S1", "S2", "S3", "P1", "P2",
    "delta_k", "samples", "diverged", "stop_time", "reason", "reset_error",
]
_INT_COLUMNS = {"trial", "samples", "diverged", "sat_steps"}
_TEXT_COLUMNS = {"reason"}


def trace_key(k: int) -> str:
    return f"trial_{k:04d}"


@dataclass
class Trace:
    """Time traces of one trial: ``data`` (N, len(TRACE_LABELS)), ``telemetry`` (N, n_tel)."""

    trial: int
    data: np.ndarray
    telemetry: np.ndarray
    telemetry_labels: tuple[str, ...] = ()

    def __post_init__(self):
        if self.data.ndim != 2 or self.data.shape[1] != len(TRACE_LABELS):
            raise ValueError(f"trace data must be (N, {len(TRACE_LABELS)}), got {self.data.shape}")
        if self.telemetry.shape[0] != self.data.shape[0]:
            raise ValueError("telemetry and trace data differ in length")

    def __getitem__(self, name: str) -> np.ndarray:
        if name in TRACE_LABELS:
            return self.data[:, TRACE_LABELS.index(name)]
        return self.telemetry[:, self.telemetry_labels.index(name)]

    def arrays(self) -> dict[str, np.ndarray]:
        key = trace_key(self.trial)
        return {key: self.data, f"{key}_telemetry": self.telemetry}


@dataclass
class CampaignResult:
    """Everything a campaign produced. ``rows`` holds one dict per trial (``columns`` order)."""

    scenario_name: str
    plant: dict
    columns: list[str]
    rows: list[dict]
    traces: dict[int, Trace]
    estimates: np.ndarray
    trials_planned: int
    status: str = "completed"          # "completed" or "diverged"
    message: str = ""
    telemetry_labels: tuple[str, ...] = ()
    telemetry_units: tuple[str, ...] = ()
    timing: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status == "completed"

    def column(self, name: str) -> np.ndarray:
        return np.array([r[name] for r in self.rows], dtype=float)

    @property
    def trials_run(self) -> int:
        return len(self.rows)

    # --- persistence --------------------------------------------------------------------
    def save_rows(self, run_dir: Path) -> None:
        write_csv(run_dir / "trials.csv", self.columns, [[r[c] for c in self.columns] for r in self.rows])

    def save(self, run_dir: Path, extra_summary: dict | None = None) -> None:
        """Write trials.csv, traces.npz and summary.json into ``run_dir``."""
        self.save_rows(run_dir)
        arrays = {"trace_labels": np.array(TRACE_LABELS), "telemetry_labels": np.array(self.telemetry_labels, dtype="U32"),
                  "estimates": self.estimates}
        for tr in self.traces.values():
            arrays.update(tr.arrays())
        write_npz(run_dir / "traces.npz", arrays)
        summary = {
            "scenario": self.scenario_name, "plant": self.plant, "status": self.status, "message": self.message,
            "trials_planned": self.trials_planned, "trials_run": self.trials_run,
            "kept_traces": sorted(self.traces), "telemetry_labels": list(self.telemetry_labels),
            "telemetry_units": list(self.telemetry_units), "timing": self.timing,
        }
        summary.update(extra_summary or {})
        write_json(run_dir / "summary.json", finite_json(summary))

    @classmethod
    def load(cls, run_dir: str | Path) -> "CampaignResult":
        run_dir = Path(run_dir)
        columns, rows = read_rows(run_dir / "trials.csv")
        summary = json.loads((run_dir / "summary.json").read_text())
        arrays = read_npz(run_dir / "traces.npz")
        tel_labels = tuple(str(s) for s in arrays["telemetry_labels"])
        traces = {}
        for k in summary["kept_traces"]:
            key = trace_key(k)
            traces[k] = Trace(k, arrays[key], arrays[f"{key}_telemetry"], tel_labels)
        return cls(summary["scenario"], summary["plant"], columns, rows, traces, arrays["estimates"],
                   summary["trials_planned"], summary["status"], summary["message"], tel_labels,
                   tuple(summary.get("telemetry_units", ())), summary.get("timing", {}))


def read_rows(path: Path) -> tuple[list[str], list[dict]]:
    """Read trials.csv back with exact floats."""
    with open(path, newline="") as f:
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
