"""The result of a campaign: per-trial summaries, kept traces, the final learned state; save and load.

A run folder holds ``trials.csv`` (one row per trial), ``traces.npz`` (the kept traces,
``trial_0001`` etc., columns named in ``trace_labels``/``telemetry_labels``) and
``summary.json`` (status, plant facts, diagnosis, timings). Equal campaigns give
byte-identical CSV and NPZ.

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
from .plants.facts import PlantFacts
from .verdicts import complete_rows

__all__ = ["TRIAL_HEAD", "TRIAL_TAIL", "trial_columns", "Trace", "CampaignResult", "trace_key", "read_rows",
           "finite_json"]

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


def trace_key(k: int) -> str:
    return f"trial_{k:04d}"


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

    def arrays(self) -> dict[str, np.ndarray]:
        key = trace_key(self.trial)
        return {key: self.data, f"{key}_telemetry": self.telemetry}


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
    def save_rows(self, run_dir: Path) -> None:
        write_csv(run_dir / "trials.csv", self.columns, [[r[c] for c in self.columns] for r in self.rows])

    def save(self, run_dir: Path, extra_summary: dict | None = None) -> None:
        """Write trials.csv, traces.npz and summary.json into ``run_dir``."""
        self.save_rows(run_dir)
        arrays = {"trace_labels": np.array(self.trace_labels),
                  "telemetry_labels": np.array(self.telemetry_labels, dtype="U32"), "estimates": self.state}
        for tr in self.traces.values():
            arrays.update(tr.arrays())
        write_npz(run_dir / "traces.npz", arrays)
        summary = {
            "scenario": self.scenario_name, "plant": self.facts.to_json(), "controller": self.controller_kind,
            "status": self.status, "message": self.message,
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
        labels = tuple(str(s) for s in arrays["trace_labels"])
        tel_labels = tuple(str(s) for s in arrays["telemetry_labels"])
        traces = {}
        for k in summary["kept_traces"]:
            key = trace_key(k)
            traces[k] = Trace(k, arrays[key], labels, arrays[f"{key}_telemetry"], tel_labels)
        return cls(summary["scenario"], PlantFacts.from_json(summary["plant"]), columns, rows, traces,
                   arrays["estimates"], summary["trials_planned"], summary["status"], summary["message"],
                   labels, tel_labels, tuple(summary.get("telemetry_units", ())),
                   summary.get("controller", "ailc"), summary.get("timing", {}))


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
