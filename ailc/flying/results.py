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

Reading: ``r.trace(k)`` is trial k's kept :class:`Trace`, whose columns are read by the names of
what they hold (:data:`NAMES`: ``tr["gamma"]`` is the stored ``x1``; the files keep their labels)
with their units (``tr.unit("q")`` is "rad/s"), and ``tr.time``; ``r.to_pandas()`` and
``tr.to_pandas()`` give DataFrames (pandas is optional); ``r.plot()`` the run report's figures
(drawn by the report toolkit, which registers its drawing here: :func:`register_figures`).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ailc.core.errors import AILCError
from ailc.core.fileio import (
    MAX_RESULT_BYTES,
    Damaged,
    read_capped,
    read_json,
    read_npz,
    write_csv,
    write_json,
    write_npz,
)
from ailc.core.findings import complete_rows
from ailc.plants.facts import PlantFacts


class NotKept(AILCError, KeyError):
    """A trace or a column that a result does not hold: the project's one-line error (the message
    names what it holds), and a KeyError for code that looks items up."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


__all__ = [
    "TRIAL_HEAD",
    "TRIAL_TAIL",
    "trial_columns",
    "Trace",
    "CampaignResult",
    "NotKept",
    "trace_key",
    "read_rows",
    "finite_json",
    "trace_path",
    "write_trace",
    "read_trace",
    "TRACES",
    "NAMES",
    "TRACE_UNITS",
    "register_figures",
    "require_pandas",
]

#: the first columns of trials.csv, every campaign's: trial k, max and rms of z1 (rad), max|u|
#: (rad) and the L2 norm of u over the trial (rad s^0.5)
TRIAL_HEAD = ["trial", "max_abs_z1", "rms_z1", "max_abs_u", "norm_u"]
#: after the controller's columns: samples flown, diverged (0/1), time of the last sample (s),
#: why it stopped, the largest difference of the initial state from trial 1's (Assumption 5)
TRIAL_TAIL = ["samples", "diverged", "stop_time", "reason", "reset_error"]
_INT_COLUMNS = {"trial", "samples", "diverged", "sat_steps", "thr_limited"}
_TEXT_COLUMNS = {"reason"}


#: the names a trace column is read by (:meth:`Trace.__getitem__`) -> the label the files keep
NAMES = {"time": "t", "gamma": "x1", "alpha": "x2", "q": "x3"}
#: the units of the trace columns the shipped controllers write (rad, rad/s, s); on JSBSim x2
#: (alpha) is the deviation from the trimmed alpha, u from the trimmed elevator
TRACE_UNITS = {
    "t": "s",
    "x1": "rad",
    "x2": "rad",
    "x3": "rad/s",
    "yr": "rad",
    "z1": "rad",
    "z2": "rad",
    "z3": "rad/s",
    "u": "rad",
    "alpha1": "rad",
    "alpha2": "rad/s",
    "alpha1_dot": "rad/s",
    "alpha2_dot": "rad/s^2",
    "alpha_r": "rad",
    "q_r": "rad/s",
    "xi": "rad s",
    "u_fb": "rad",
    "u_ff": "rad",
}
_LABEL_NAMES = {label: name for name, label in NAMES.items() if name != "time"}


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
    write_npz(
        trace_path(run_dir, tr.trial),
        {
            "data": tr.data,
            "telemetry": tr.telemetry,
            "trace_labels": np.array(tr.labels, dtype="U32"),
            "telemetry_labels": np.array(tr.telemetry_labels, dtype="U32"),
        },
    )


def read_trace(run_dir: Path, k: int, labels: tuple[str, ...] | None = None) -> "Trace":
    """Trial k's kept trace from its file; ``labels`` name the data's columns when the file does not
    (a file of an older version). Raises what reading a damaged file raises."""
    a = read_npz(trace_path(run_dir, k))
    names = tuple(str(x) for x in a["trace_labels"]) if "trace_labels" in a else tuple(labels or ())
    return Trace(k, a["data"], names, a["telemetry"], tuple(str(x) for x in a["telemetry_labels"]))


@dataclass(repr=False)
class Trace:
    """Time traces of one trial: ``data`` (N, len(labels)), ``telemetry`` (N, n_tel), the
    telemetry's units ``telemetry_units`` (when known). A column is read by its label or by the
    name of what it holds (:data:`NAMES`: ``tr["gamma"]``, ``tr["alpha"]``, ``tr["q"]``)."""

    trial: int
    data: np.ndarray
    labels: tuple[str, ...]
    telemetry: np.ndarray
    telemetry_labels: tuple[str, ...] = ()
    telemetry_units: tuple[str, ...] = ()

    def __post_init__(self):
        if self.data.ndim != 2 or self.data.shape[1] != len(self.labels):
            raise ValueError(f"trace data must be (N, {len(self.labels)}), got {self.data.shape}")
        if self.telemetry.shape[0] != self.data.shape[0]:
            raise ValueError("telemetry and trace data differ in length")

    def _label(self, name: str) -> str:
        label = NAMES.get(name, name)
        if label not in self.labels and label not in self.telemetry_labels:
            raise NotKept(
                f"trial {self.trial}'s trace has no column {name!r} (it has: {', '.join(self.names)})"
            )
        return label

    def __getitem__(self, name: str) -> np.ndarray:
        """The column ``name`` (a label, or a name of :data:`NAMES`), in its :meth:`unit`."""
        label = self._label(name)
        if label in self.labels:
            return self.data[:, self.labels.index(label)]
        return self.telemetry[:, self.telemetry_labels.index(label)]

    @property
    def time(self) -> np.ndarray:
        """t (s) of each sample."""
        return self["t"]

    @property
    def names(self) -> tuple[str, ...]:
        """The columns by name: the state's as :data:`NAMES` calls them, the others by label."""
        return tuple(_LABEL_NAMES.get(c, c) for c in (*self.labels, *self.telemetry_labels))

    def unit(self, name: str) -> str:
        """The unit of column ``name`` ("" when not known)."""
        label = self._label(name)
        if label in self.labels:
            return TRACE_UNITS.get(label, "")
        i = self.telemetry_labels.index(label)
        return self.telemetry_units[i] if i < len(self.telemetry_units) else ""

    def to_pandas(self):
        """A DataFrame of every column by :attr:`names`, indexed by time (s); needs pandas."""
        pd = require_pandas()
        frame = pd.DataFrame(np.hstack([self.data, self.telemetry]), columns=list(self.names))
        return frame.set_index("t")

    def __repr__(self) -> str:
        n = len(self.data)
        t = self.data[:, self.labels.index("t")] if n and "t" in self.labels else None
        span = f", t = {t[0]:g}..{t[-1]:g} s" if t is not None else ""
        return f"Trace(trial {self.trial}: {n} samples{span}; {', '.join(self.names)})"


def require_pandas():
    """The pandas module; an AILCError saying how to install it when it is not (it is optional)."""
    try:
        import pandas  # deferred (pandas): an optional dependency, only for a DataFrame
    except ImportError:
        raise AILCError("to_pandas needs pandas, an optional dependency: pip install pandas") from None
    return pandas


#: the function that draws a result's figures (the run report's), registered by the report toolkit
_FIGURES: list[Callable] = []


def register_figures(draw: Callable) -> None:
    """Draw :meth:`CampaignResult.plot`'s figures with ``draw(result)`` (a list of
    :class:`ailc.reports.figures.Figure`): :mod:`ailc.reports.run` registers its ``run_figures``."""
    _FIGURES[:] = [draw]


@dataclass(repr=False)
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
    status: str = "completed"  # "completed" or "diverged"
    message: str = ""
    trace_labels: tuple[str, ...] = ()
    telemetry_labels: tuple[str, ...] = ()
    telemetry_units: tuple[str, ...] = ()
    controller_kind: str = "ailc"
    timing: dict = field(default_factory=dict)
    #: the run folder whose store holds the rows (trials.csv) and kept traces (traces/) already:
    #: the campaign was flown into it, or it was loaded from it; None for a campaign in memory
    folder: Path | None = None
    #: trial 1's initial state (Assumption 5's reference: every trial's reset error is measured from
    #: it); what a run folder's checkpoint records beside the learned state
    x0_first: np.ndarray | None = None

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

    # --- reading ------------------------------------------------------------------------
    def trace(self, k: int) -> Trace:
        """Trial k's kept trace, with the telemetry's units (:class:`NotKept` naming the kept ones)."""
        kept = ", ".join(map(str, sorted(self.traces))) or "none"
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
            raise NotKept(f"trace: a trial number (kept: {kept}), got {k!r}")
        if k not in self.traces:
            raise NotKept(
                f"trial {k}'s trace is not kept (kept: {kept}; the scenario's traces.keep keeps more)"
            )
        return dataclasses.replace(self.traces[k], telemetry_units=tuple(self.telemetry_units))

    def to_pandas(self):
        """The per-trial rows (trials.csv) as a DataFrame indexed by trial; needs pandas."""
        return require_pandas().DataFrame(self.rows, columns=self.columns).set_index("trial")

    def plot(self, *, pyplot: bool = False) -> list:
        """The run report's figures as matplotlib figures (they show in a notebook as they are);
        ``pyplot``: also handed to pyplot (``plt.show()`` then shows them)."""
        if not _FIGURES:
            raise AILCError(
                "CampaignResult.plot draws with the report toolkit: import ailc.reports.run first "
                "(ailc.run and ailc.open_run do)"
            )
        figures = [f.draw() for f in _FIGURES[0](self)]
        if pyplot:
            import matplotlib.pyplot as plt  # deferred (matplotlib): pyplot only when asked for

            figures = [plt.figure(f) for f in figures]
        return figures

    def __repr__(self) -> str:
        last = self.rows[-1] if self.rows else None
        err = f"; max|z1| {self.rows[0]['max_abs_z1']:.4g} -> {last['max_abs_z1']:.4g} rad" if last else ""
        where = f"; folder {self.folder}" if self.folder is not None else ""
        kept = ", ".join(map(str, sorted(self.traces))) or "none"
        return (
            f"CampaignResult({self.scenario_name!r}: {self.trials_run} of {self.trials_planned} trials, "
            f"{self.status}{err}; traces kept: {kept}{where})"
        )

    # --- persistence --------------------------------------------------------------------
    def save(self, run_dir: Path, extra_summary: dict | None = None) -> None:
        """Write summary.json into ``run_dir`` and, for a campaign its store did not keep there (one
        flown in memory, or in another folder), trials.csv and the kept traces too; the learned state
        is the checkpoint's (written by the store)."""
        run_dir = Path(run_dir)
        kept_there = self.folder is not None and Path(self.folder).resolve() == run_dir.resolve()
        if not kept_there:
            write_csv(run_dir / "trials.csv", self.columns, [[r[c] for c in self.columns] for r in self.rows])
        for tr in self.traces.values():  # (a folder of the older layout: its traces move to traces/)
            if not kept_there or not trace_path(run_dir, tr.trial).is_file():
                write_trace(run_dir, tr)
        (run_dir / _OLD_TRACES).unlink(missing_ok=True)  # the older layout's copy: stale now
        write_json(run_dir / "summary.json", self.summary(extra_summary))

    def summary(self, extra: dict | None = None) -> dict:
        """What summary.json holds of the campaign (strict JSON: NaN and inf as None), with the
        ``extra`` entries (the diagnosis, the requirements, the provenance) after it."""
        summary = {
            "scenario": self.scenario_name,
            "plant": self.facts.to_json(),
            "controller": self.controller_kind,
            "status": self.status,
            "message": self.message,
            "trials_planned": self.trials_planned,
            "trials_run": self.trials_run,
            "kept_traces": sorted(self.traces),
            "trace_labels": list(self.trace_labels),
            "telemetry_labels": list(self.telemetry_labels),
            "telemetry_units": list(self.telemetry_units),
            "timing": self.timing,
        }
        summary.update(extra or {})
        return finite_json(summary)

    @classmethod
    def load(cls, run_dir: str | Path) -> "CampaignResult":
        """The result saved in run folder ``run_dir`` (also one of an older version)."""
        run_dir = Path(run_dir)
        columns, rows = read_rows(run_dir / "trials.csv")
        summary = read_json(run_dir / "summary.json", "run summary")
        tel_labels = tuple(summary.get("telemetry_labels", ()))
        if (run_dir / _OLD_TRACES).is_file():
            arrays = read_npz(run_dir / _OLD_TRACES)
            labels = tuple(str(s) for s in arrays["trace_labels"])
            tel_labels = tuple(str(s) for s in arrays["telemetry_labels"])
            traces = {
                k: Trace(k, arrays[trace_key(k)], labels, arrays[f"{trace_key(k)}_telemetry"], tel_labels)
                for k in summary["kept_traces"]
            }
            state, x0_first = arrays["estimates"], None
        else:
            labels = tuple(summary.get("trace_labels", ()))
            traces = {k: read_trace(run_dir, k, labels) for k in summary["kept_traces"]}
            ck = run_dir / "checkpoint.npz"
            saved = read_npz(ck) if ck.is_file() else {}
            state = saved.get("estimates", np.zeros(0))
            x0_first = saved.get("x0_first")
        return cls(
            summary["scenario"],
            PlantFacts.from_json(summary["plant"]),
            columns,
            rows,
            traces,
            state,
            summary["trials_planned"],
            summary["status"],
            summary["message"],
            labels,
            tel_labels,
            tuple(summary.get("telemetry_units", ())),
            summary.get("controller", "ailc"),
            summary.get("timing", {}),
            run_dir,
            x0_first,
        )


def read_rows(path: Path, size: int | None = None) -> tuple[list[str], list[dict]]:
    """Read trials.csv back with exact floats (only its first ``size`` bytes, if given): a
    regular file (:func:`~ailc.core.fileio.read_capped`), a header, rows of its length whose
    cells parse as their column's type; :class:`~ailc.core.fileio.Damaged` (one line) otherwise."""
    data = read_capped(path, "trials table", MAX_RESULT_BYTES)
    try:
        text = (data if size is None else data[:size]).decode()
        with io.StringIO(text, newline="") as f:
            reader = csv.reader(f)
            columns = next(reader)
            rows: list[dict] = []
            for rec in reader:
                if len(rec) != len(columns):
                    raise ValueError(f"row {len(rows) + 1} has {len(rec)} cells, the header {len(columns)}")
                row = {}
                for c, v in zip(columns, rec):
                    row[c] = v if c in _TEXT_COLUMNS else int(v) if c in _INT_COLUMNS else float(v)
                rows.append(row)
    except (ValueError, StopIteration, csv.Error) as err:
        why = " ".join(str(err).split())[:80] or "no header"
        raise Damaged(f"{path}: damaged ({type(err).__name__}: {why})") from None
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
