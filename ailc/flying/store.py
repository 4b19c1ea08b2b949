"""Where a campaign keeps its rows, kept traces and checkpoint: a run folder, or memory.

:class:`RunStore` is the run folder's contract. After every trial the trial's row is
appended to ``trials.csv``; ``checkpoint.npz`` (learned state, trials done, the length of
trials.csv they account for, the kept traces, trial 1's initial state, whether the campaign
stopped, the digest of what determines the result) is replaced atomically after trial 1, after
a diverged trial, when :data:`CHECKPOINT_EVERY_S` have passed since the last one (or 20 times
what the last one cost, whichever is longer: a checkpoint takes at most 5% of the time), and
when the campaign ends or is interrupted (:meth:`RunStore.flush`); a kept trace goes to
``traces/`` when its trial ends (the folder's one copy of it, which the result's readers read
too). A campaign killed at any moment (SIGKILL: no flush) resumes from its last
checkpoint (rows and traces past it are cut off and flown again) and ends identical to an
uninterrupted run; a checkpoint costs the same at trial 400 as at trial 1.
:meth:`RunStore.inspect` checks a folder completely before :meth:`RunStore.resume` changes
anything in it.
:class:`MemoryStore` keeps the same in memory (for sweeps of many campaigns in one process).
Both implement :class:`Store`, the contract the campaign loop (:func:`ailc.flying.campaign.run_campaign`)
writes through.

``run.json`` (:data:`RUN_MARKER`) says a folder is a folder of this tool and of which kind
(``run``, ``compare``, ``baselines``); a run folder's also records the number of trials
planned. :class:`OutputFolder` is how a command writes a whole new folder of its kind: it
refuses a folder of anything else, holds the folder's lock for the command's life
(:class:`~ailc.core.fileio.FolderLock`) and replaces a previous result as a whole.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO, Protocol

import numpy as np

from ailc.core.errors import AILCError
from ailc.core.fileio import (
    LOCK,
    MAX_YAML_BYTES,
    Damaged,
    FolderLock,
    csv_lines,
    exchange_folders,
    os_message,
    read_capped,
    read_npz,
    read_record,
    write_json,
    write_npz,
    write_text,
)
from ailc.core.version import host
from ailc.flying.results import (
    TRIAL_HEAD,
    CampaignResult,
    Trace,
    read_rows,
    read_trace,
    trace_path,
    write_trace,
)
from ailc.scenario.file import load_scenario

__all__ = [
    "Store",
    "Resumed",
    "RunStore",
    "MemoryStore",
    "CHECKPOINT",
    "CHECKPOINT_EVERY_S",
    "RUN_MARKER",
    "write_run_marker",
    "read_marker",
    "write_marker",
    "load_run_scenario",
    "check_output",
    "OutputFolder",
    "hold_folder",
    "remove_leftovers",
    "RunFolder",
    "read_run_folder",
    "refuse_symlink",
]

CHECKPOINT = "checkpoint.npz"
#: the least time between two checkpoints (s): what a SIGKILL can cost, besides the trial in flight
CHECKPOINT_EVERY_S = 1.0
#: what says a folder is a folder of this tool (and of which kind), and where its scenario came from
RUN_MARKER = "run.json"
_TRACE_FILE = re.compile(r"trial_(\d{4,})\.npz")


def write_marker(folder: Path, kind: str, **fields) -> None:
    """Mark ``folder`` as a folder of this tool of ``kind`` ("run", "compare", "baselines",
    "margins", "sweep"), and the host it is made on (:func:`~ailc.core.version.host`: what decides
    its results' last bits; :mod:`ailc.flying.sameness` reads it)."""
    write_json(Path(folder) / RUN_MARKER, {"tool": "ailc", "kind": kind, "host": host(), **fields})


def write_run_marker(run_dir: Path, scenario, trials: int | None = None) -> None:
    """Mark ``run_dir`` as a run folder: the tool, the scenario's file, the folder its relative
    paths are read from (its copy ``scenario.yaml`` is read with that folder) and the number
    of trials planned (``trials``, else the scenario's)."""
    source = os.path.abspath(scenario.source) if scenario.source else None
    write_marker(
        run_dir,
        "run",
        scenario_source=source,
        base_dir=str(scenario.base_dir) if scenario.base_dir else None,
        trials=int(scenario.trials if trials is None else trials),
    )


def read_marker(folder: Path) -> dict | None:
    """The marker of ``folder`` (None when it has none), checked (:func:`~ailc.core.fileio.read_record`:
    a mapping naming the tool and the folder's kind); a one-line AILCError when it is damaged."""
    path = Path(folder) / RUN_MARKER
    if not os.path.lexists(path):
        return None
    marker = read_record(
        path,
        "folder marker",
        {"tool": str, "kind": str},
        "it says what the folder is, and without it ailc leaves the folder alone",
    )
    if marker["tool"] != "ailc":
        raise AILCError(f"{path}: not written by ailc; ailc leaves the folder alone")
    return marker


def load_run_scenario(run_dir: Path):
    """The scenario of run folder ``run_dir`` (its ``scenario.yaml``, with the original's folder)."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise AILCError(f"{run_dir}: not a run folder (no such folder)")
    marker = read_marker(run_dir)
    if marker is None or marker.get("kind") != "run":
        what = f"an ailc {marker.get('kind')} folder" if marker else f"no {RUN_MARKER}"
        raise AILCError(f"{run_dir}: not a run folder ({what})")
    if not (run_dir / "scenario.yaml").is_file():
        what = "not a regular file" if os.path.lexists(run_dir / "scenario.yaml") else "missing"
        raise AILCError(
            f"{run_dir / 'scenario.yaml'}: {what}; the run folder cannot be resumed without "
            "its scenario (run the scenario again into a new folder)"
        )
    base = marker.get("base_dir")
    return load_scenario(run_dir / "scenario.yaml", Path(base) if isinstance(base, str) else None)


#: summary.json's keys a finished run folder's reader needs (key -> type), and those it may hold
_SUMMARY = {
    "scenario": str,
    "plant": dict,
    "status": str,
    "message": str,
    "trials_planned": int,
    "trials_run": int,
    "kept_traces": list,
}
_SUMMARY_OPTIONAL = {
    "trace_labels": list,
    "telemetry_labels": list,
    "telemetry_units": list,
    "controller": str,
    "timing": dict,
    "diagnosis": dict,
}


@dataclass(frozen=True)
class RunFolder:
    """A finished run folder read back and checked (:func:`read_run_folder`): its ``marker``
    (run.json), ``summary`` (summary.json's mapping, its keys checked), the ``campaign`` its
    files hold and the bytes of its ``scenario.yaml`` (``text``)."""

    folder: Path
    marker: dict
    summary: dict
    campaign: CampaignResult
    text: bytes


def read_run_folder(folder: str | Path) -> RunFolder:
    """The finished run folder ``folder`` read back, everything checked before it is used: the
    one reader of a run folder's results (``ailc.open_run``, explain, diff). run.json of kind
    ``run``; summary.json a mapping with its keys and types (a status of ``completed`` or
    ``diverged``, kept traces among the trials run); trials.csv rows 1..trials_run of one
    length whose cells parse (:func:`~ailc.flying.results.read_rows`); every kept trace a
    regular NPZ file of the summary's labels; each file regular (no FIFO, no device) and
    size-capped. A one-line AILCError naming the file at fault otherwise; nothing is changed."""
    folder = Path(folder)
    if not folder.is_dir():
        raise AILCError(f"{folder}: not a run folder (no such folder)")
    marker = read_marker(folder)
    if marker is None or marker.get("kind") != "run":
        what = f"an ailc {marker.get('kind')} folder" if marker else f"no {RUN_MARKER}"
        raise AILCError(f"{folder}: not a run folder ({what})")
    redo = (
        f"not what ailc wrote: run its scenario again into a new folder (ailc run {folder / 'scenario.yaml'})"
    )
    for name in ("trials.csv", "summary.json"):
        if not os.path.lexists(folder / name):
            raise AILCError(
                f"{folder}: the campaign has not finished (no {name}); finish it first: "
                f"ailc run --resume {folder}"
            )
    summary = read_record(folder / "summary.json", "run summary", _SUMMARY, redo, optional=_SUMMARY_OPTIONAL)
    _check_summary(folder / "summary.json", summary, redo)
    try:
        _, rows = read_rows(folder / "trials.csv")
    except Damaged as err:
        raise Damaged(f"{err}; {redo}") from None
    n = summary["trials_run"]
    if [r.get("trial") for r in rows] != list(range(1, n + 1)) or any(c not in rows[0] for c in TRIAL_HEAD):
        raise Damaged(
            f"{folder / 'trials.csv'}: damaged (not the rows of trials 1..{n} that summary.json "
            f"says were run, with the columns {', '.join(TRIAL_HEAD)}); {redo}"
        )
    labels = tuple(summary.get("trace_labels", ()))
    for k in summary["kept_traces"]:  # (read here to name the file at fault; the load reads them again)
        try:
            tr = read_trace(folder, k, labels)
        except Damaged as err:
            raise Damaged(f"{err}; {redo}") from None
        except (KeyError, ValueError, TypeError) as err:
            raise Damaged(f"{trace_path(folder, k)}: damaged ({type(err).__name__}); {redo}") from None
        if labels and tr.labels != labels:
            raise Damaged(f"{trace_path(folder, k)}: damaged (its labels are not summary.json's); {redo}")
    if os.path.lexists(folder / CHECKPOINT):
        try:
            read_npz(folder / CHECKPOINT, "checkpoint")
        except Damaged as err:
            raise Damaged(f"{err}; {redo}") from None
    try:
        campaign = CampaignResult.load(folder)
    except AILCError as err:
        raise Damaged(f"{err}; {redo}") from None
    except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as err:
        raise Damaged(f"{folder}: cannot be read back ({type(err).__name__}: {err}); {redo}") from None
    text = read_capped(folder / "scenario.yaml", "scenario", MAX_YAML_BYTES)
    return RunFolder(folder, marker, summary, campaign, text)


def _check_summary(path: Path, summary: dict, redo: str) -> None:
    """What read_record's types do not say: the values' ranges and the lists' items."""
    n, kept = summary["trials_run"], summary["kept_traces"]
    problem = None
    if summary["status"] not in ("completed", "diverged"):
        problem = f"status {summary['status'][:40]!r}"
    elif not 1 <= n or summary["trials_planned"] < n:
        problem = "trials_run not in 1..trials_planned"
    elif any(isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= n for k in kept):
        problem = f"kept_traces not trials 1..{n}"
    elif any(
        not all(isinstance(x, str) for x in summary.get(key, ()))
        for key in ("trace_labels", "telemetry_labels", "telemetry_units")
    ):
        problem = "labels that are not strings"
    elif "diagnosis" in summary and not _findings_ok(summary["diagnosis"]):
        problem = "a diagnosis whose findings are not mappings with a key and a verdict"
    if problem is not None:
        raise Damaged(f"{path}: damaged ({problem}); {redo}")


def _findings_ok(diagnosis: dict) -> bool:
    findings = diagnosis.get("findings", [])
    return isinstance(findings, list) and all(
        isinstance(f, dict) and isinstance(f.get("key"), str) and isinstance(f.get("verdict"), str)
        for f in findings
    )


def refuse_symlink(path: Path, what: str) -> None:
    """A one-line AILCError when ``path``, where the tool keeps its own ``what``, is a symbolic
    link: the tool never removes, replaces or writes through what a link points to."""
    if os.path.islink(path):
        raise AILCError(
            f"{path}: a symbolic link where ailc keeps its {what}; ailc does not remove or write "
            "through it (remove the link, or start again in a new folder)"
        )


def hold_folder(folder: Path, kind: str) -> FolderLock:
    """Lock the existing ailc folder ``folder`` of ``kind`` (AILCError if it is not one, or is held)."""
    marker = read_marker(folder)
    if marker is None or marker.get("kind") != kind:
        raise AILCError(f"{folder}: not a {kind} folder of ailc")
    return FolderLock(folder)


def remove_leftovers(folder: Path) -> None:
    """Remove what a killed atomic write leaves (hidden ``.*.tmp`` files) in ``folder`` and ``traces/``."""
    for d in (folder, folder / "traces"):
        if d.is_dir():
            for p in d.glob(".*.tmp"):
                p.unlink(missing_ok=True)


def check_output(out: str | Path, kind: str) -> Path:
    """Check that a command of ``kind`` may write folder ``out``, changing nothing: no file in its
    path, and when it exists, a folder that is empty or an ailc folder of ``kind``. Returns its
    real path (one-line AILCError otherwise)."""
    out = Path(out)
    if not str(out).strip():
        raise AILCError("the output folder must not be empty")
    real = Path(os.path.realpath(out))
    if not real.exists():
        p = real.parent
        while not p.exists() and p != p.parent:
            p = p.parent
        if not p.is_dir():
            raise AILCError(f"{out}: {p} is a file, not a folder")
        return real
    if not real.is_dir():
        raise AILCError(f"{out}: exists and is not a folder")
    try:
        entries = [e for e in os.listdir(real) if e != LOCK]
    except OSError as err:
        raise AILCError(f"{out}: cannot read it: {os_message(err)}") from None
    if entries:
        marker = read_marker(real)
        if marker is None:
            raise AILCError(
                f"{out}: not empty and not an ailc folder (no {RUN_MARKER}); nothing in it was "
                "changed: choose another output folder, or empty it"
            )
        if marker.get("kind") != kind:
            raise AILCError(
                f"{out}: an ailc {marker.get('kind')} folder, not a {kind} folder; choose "
                "another output folder"
            )
    return real


class OutputFolder:
    """A command's new output folder ``out`` of ``kind``, written in a fresh hidden sibling
    (:attr:`staging`) and then put in place as a whole (:meth:`install`).

    Construction refuses (one-line AILCError, nothing changed) a path under a file, an
    existing non-folder, and a non-empty folder that is not an ailc folder of ``kind``. It
    takes ``out``'s lock at once, creating ``out`` first when it does not exist (``mkdir``
    either creates it or finds it made by another command, whose lock then refuses this one:
    of two commands started together into a new folder exactly one proceeds), checks ``out``
    again under the lock, locks the staging folder and removes stale siblings of killed
    commands. :meth:`install` swaps the staging folder with ``out`` (the old content is then
    removed); :meth:`discard` removes the staging folder and leaves ``out`` as it was (a folder
    this command created is removed again). A command killed before :meth:`install` may leave
    the new ``out`` empty but for its lock file, which the next command takes.
    """

    def __init__(self, out: str | Path, kind: str):
        self.out, self.kind = Path(out), kind
        self.lock: FolderLock | None = None
        self._made: list[Path] = []
        #: whether this command created ``out`` (and removes it again on :meth:`discard`)
        self._created = False
        self.real = real = check_output(self.out, kind)
        if not real.exists():
            self._make_parents(real.parent)
            self._create(real)
        try:
            self.lock = FolderLock(real)
        except AILCError:
            self._created = False  # (held by another command: it is that command's now)
            raise
        try:
            check_output(self.out, kind)  # again, under the lock: what is there now counts
        except AILCError:
            self.discard_out()
            raise
        self._remove_stale_siblings()
        try:
            self.staging = Path(tempfile.mkdtemp(dir=real.parent, prefix=f".{real.name}.new-"))
        except OSError as err:
            self.discard_out()
            raise AILCError(f"{self.out}: cannot write in {real.parent}: {os_message(err)}") from None
        self.staging_lock: FolderLock | None = FolderLock(self.staging)

    def _create(self, real: Path) -> None:
        """Make ``out`` (another command may have just made it: then it is that command's)."""
        try:
            real.mkdir()
            self._created = True
        except FileExistsError:
            pass
        except OSError as err:
            self._remove_parents()
            raise AILCError(f"{self.out}: cannot write in {real.parent}: {os_message(err)}") from None

    def _make_parents(self, parent: Path) -> None:
        missing = []
        p = parent
        while not p.exists():
            missing.append(p)
            p = p.parent
        for d in reversed(missing):
            try:
                d.mkdir()
            except OSError as err:
                self._remove_parents()
                raise AILCError(f"{self.out}: cannot create {d}: {os_message(err)}") from None
            self._made.append(d)

    def _remove_parents(self) -> None:
        for d in reversed(self._made):
            try:
                d.rmdir()
            except OSError:
                break
        self._made = []

    def _remove_stale_siblings(self) -> None:
        """Remove the staging folders of killed commands into the same ``out`` (not held by anyone)."""
        for p in self.real.parent.glob(f".{self.real.name}.new-*"):
            if p.is_symlink():
                continue  # (never ours: a command's staging folder is a folder)
            try:
                lock = FolderLock(p)
            except AILCError:
                continue  # in use, or not ours to remove
            lock.release()
            shutil.rmtree(p, ignore_errors=True)

    def install(self) -> None:
        """Put the staging folder in place of ``out`` (swapped as a whole), then remove the old one."""
        if self.real.exists():
            exchange_folders(self.staging, self.real)
            if self.lock is not None:
                self.lock.release(remove=False)
            shutil.rmtree(self.staging, ignore_errors=True)
        else:
            try:
                os.rename(self.staging, self.real)
            except OSError:
                raise AILCError(
                    f"{self.out}: appeared while this command prepared it (another ailc "
                    "command?); nothing in it was changed"
                ) from None
        assert self.staging_lock is not None  # (installed once, not after a discard)
        self.staging_lock.folder = self.real
        self.lock, self.staging_lock, self._made, self._created = self.staging_lock, None, [], False

    def discard(self) -> None:
        """Remove the staging folder (and ``out`` and the parents, if this command made them);
        ``out`` stays as it was."""
        if self.staging_lock is not None:
            self.staging_lock.release()
            shutil.rmtree(self.staging, ignore_errors=True)
            self.staging_lock = None
        self.discard_out()

    def discard_out(self) -> None:
        """Release ``out`` and, if this command created it, remove it (empty) and the parents made."""
        self.release()
        if self._created:
            try:
                self.real.rmdir()  # (never more: only an empty folder of this command's goes)
            except OSError:
                pass
            self._created = False
        self._remove_parents()

    def release(self) -> None:
        """Release the lock on ``out`` (removing its lock file)."""
        if self.lock is not None:
            self.lock.release()
            self.lock = None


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
    #: the length of trials.csv the checkpoint accounts for (bytes)
    csv_bytes: int = 0


class Store(Protocol):
    """Where a campaign keeps its rows, kept traces and checkpoint (:class:`RunStore`,
    :class:`MemoryStore`). ``folder`` is the run folder that holds them (None: memory)."""

    @property
    def folder(self) -> Path | None: ...

    def resume(self, labels: tuple[str, ...]) -> Resumed:
        """What the store holds of the campaign (an empty :class:`Resumed`: nothing)."""

    def keep(self, tr: Trace) -> None:
        """Keep a trace (the first, the last, the scenario's kept trials, a diverged one)."""

    def checkpoint(
        self, columns: list[str], row: dict, state: np.ndarray, k: int, x0_first, stopped: bool
    ) -> None:
        """Record trial k's row and the learned state after it (``state``: the controller's copy)."""

    def flush(self) -> None:
        """Write what is pending (the campaign loop calls this when it ends, also on an interrupt)."""


class RunStore:
    """The run folder ``run_dir`` as a campaign's store; ``digest`` identifies what determines
    the result (:meth:`ailc.scenario.file.Scenario.resume_digest`), ``parts`` its parts by name."""

    def __init__(self, run_dir: str | Path, digest: str, parts: dict[str, str] | None = None):
        self.run_dir, self.digest, self.parts = Path(run_dir), digest, dict(parts or {})
        self.folder = self.run_dir
        self._kept: set[int] = set()
        self._saved: Resumed | None = None
        #: the checkpoint of the last trial when it is not written yet (what :meth:`flush` writes)
        self._pending: tuple | None = None
        self._last_write, self._write_cost = -float("inf"), 0.0
        self._rows: BinaryIO | None = None  # trials.csv, open for appending

    def _redo(self) -> str:
        d = self.run_dir
        return f"run the scenario again into the folder: ailc run {d / 'scenario.yaml'} --out {d}"

    def inspect(
        self, labels: tuple[str, ...], columns: list[str] | None = None, state_size: int | None = None
    ) -> Resumed:
        """Read and check everything a resume needs, changing nothing (AILCError naming the file
        at fault and what to do). ``columns`` and ``state_size``, when given, are checked too."""
        d = self.run_dir
        path, csv_path = d / CHECKPOINT, d / "trials.csv"
        for name, what in (
            ("trials.csv", "trials table"),
            ("traces", "kept traces"),
            (CHECKPOINT, "checkpoint"),
        ):
            refuse_symlink(d / name, what)  # (a resume cuts, appends and removes what is there)
        if not os.path.lexists(path):
            self._saved = self._nothing_saved(csv_path)
            return self._saved
        ck = self._read_checkpoint(path)
        if str(ck["digest"]) != self.digest:
            raise AILCError(
                f"{d}: {self._what_changed(ck)} changed since {CHECKPOINT} was written; the "
                f"trials done would not match the rest, so it cannot be resumed; {self._redo()}"
            )
        k_done, size = int(ck["k_done"]), int(ck["csv_bytes"])
        rows = self._read_rows(csv_path, size, k_done, columns)
        if state_size is not None and ck["estimates"].shape != (state_size,):
            raise AILCError(
                f"{path}: holds {ck['estimates'].size} learned values, the controller has "
                f"{state_size}; {self._redo()}"
            )
        kept = [int(k) for k in ck["kept"]] if "kept" in ck else self._kept_on_disk(k_done)
        traces = {k: self._read_trace(k, labels) for k in kept}
        self._saved = Resumed(
            k_done, rows, traces, ck["estimates"], ck["x0_first"], bool(ck["stopped"]), size
        )
        return self._saved

    def _nothing_saved(self, csv_path: Path) -> Resumed:
        """No checkpoint: killed before the first one (at most trial 1's row written), or damaged."""
        d = self.run_dir
        lines = read_capped(csv_path, "trials table", 1 << 30).count(b"\n") if csv_path.is_file() else 0
        if lines > 2 or (d / "summary.json").exists():
            raise AILCError(
                f"{d / CHECKPOINT}: missing, yet the folder holds finished trials; it cannot be "
                f"resumed; {self._redo()}"
            )
        return Resumed()

    def _read_checkpoint(self, path: Path) -> dict:
        try:
            ck = read_npz(path, "checkpoint")
        except Damaged as err:  # a truncated, bit-flipped, garbage or empty file, a folder, a FIFO
            raise Damaged(f"{err}; {self._redo()}") from None
        need = {
            "digest": "U",
            "k_done": "iu",
            "csv_bytes": "iu",
            "estimates": "f",
            "x0_first": "f",
            "stopped": "b",
        }
        for key, kinds in need.items():
            a = ck.get(key)
            if a is None or a.dtype.kind not in kinds or (key not in ("estimates", "x0_first") and a.ndim):
                raise AILCError(f"{path}: damaged ({key} missing or of the wrong type); {self._redo()}")
        if int(ck["k_done"]) < 1 or int(ck["csv_bytes"]) < 1:
            raise AILCError(f"{path}: damaged (k_done or csv_bytes < 1); {self._redo()}")
        return ck

    def _what_changed(self, ck: dict) -> str:
        try:
            old = json.loads(str(ck["parts"])) if "parts" in ck else {}
        except ValueError:
            old = {}
        changed = [k for k in self.parts if k in old and old[k] != self.parts[k]]
        names = {
            "scenario": "the scenario",
            "plant": "the files the plant reads (aircraft profile, model)",
            "version": "the ailc version",
        }
        return (
            " and ".join(names.get(k, k) for k in changed)
            if changed
            else "the scenario, the files its plant reads or the ailc version"
        )

    def _read_rows(self, csv_path: Path, size: int, k_done: int, columns) -> list[dict]:
        if not csv_path.is_file():
            raise AILCError(
                f"{csv_path}: {'missing' if not csv_path.exists() else 'not a file'}, but "
                f"{CHECKPOINT} says {k_done} trials are done; {self._redo()}"
            )
        if csv_path.stat().st_size < size:
            raise AILCError(
                f"{csv_path}: shorter ({csv_path.stat().st_size} bytes) than {CHECKPOINT} says "
                f"({size} bytes for {k_done} trials); {self._redo()}"
            )
        try:
            cols, rows = read_rows(csv_path, size)
        except Damaged as err:
            raise Damaged(f"{err}; {self._redo()}") from None
        if columns is not None and cols != list(columns):
            raise AILCError(f"{csv_path}: its columns are not this scenario's; {self._redo()}")
        if [r.get("trial") for r in rows] != list(range(1, k_done + 1)) or any(
            len(r) != len(cols) for r in rows
        ):
            raise AILCError(
                f"{csv_path}: holds {len(rows)} rows that are not trials 1..{k_done} as "
                f"{CHECKPOINT} says; {self._redo()}"
            )
        return rows

    def _kept_on_disk(self, k_done: int) -> list[int]:
        """Kept traces of a checkpoint that does not list them (an older one): those on disk."""
        found = []
        for f in (self.run_dir / "traces").glob("trial_*.npz"):
            m = _TRACE_FILE.fullmatch(f.name)
            if m and int(m.group(1)) <= k_done:
                found.append(int(m.group(1)))
        return sorted(found)

    def _read_trace(self, k: int, labels) -> Trace:
        f = trace_path(self.run_dir, k)
        if not f.is_file():
            raise AILCError(
                f"{f}: missing ({CHECKPOINT} lists trial {k}'s trace); without it the results "
                f"would lack that trial: {self._redo()}"
            )
        try:
            tr = read_trace(self.run_dir, k, tuple(labels))
            return Trace(k, tr.data, tuple(labels), tr.telemetry, tr.telemetry_labels)
        except Damaged as err:
            raise Damaged(f"{err}; {self._redo()}") from None
        except (KeyError, ValueError, TypeError) as err:
            raise Damaged(f"{f}: damaged ({type(err).__name__}); {self._redo()}") from None

    def resume(self, labels: tuple[str, ...]) -> Resumed:
        """The checkpoint back (:meth:`inspect`), then the folder repaired: trials.csv cut to what
        the checkpoint accounts for, traces it does not list and temporary files removed."""
        saved = self._saved if self._saved is not None else self.inspect(labels)
        d = self.run_dir
        if saved.k_done:
            with open(d / "trials.csv", "r+b") as f:  # drop what was appended after the checkpoint
                f.truncate(saved.csv_bytes)
        else:
            (d / "trials.csv").unlink(missing_ok=True)
        for p in (d / "traces").glob("*.npz") if (d / "traces").is_dir() else ():
            m = _TRACE_FILE.fullmatch(p.name)
            if m and int(m.group(1)) not in saved.traces:
                p.unlink()
        remove_leftovers(d)
        self._kept = set(saved.traces)
        marker = read_marker(d) or {}
        here = host()
        if marker.get("host") != here and here not in marker.get("resumed_on", []):
            # (the trials to come are flown here: the folder's bits come from more than one host)
            write_json(d / RUN_MARKER, {**marker, "resumed_on": [*marker.get("resumed_on", []), here]})
        return saved

    def replan(self, trials: int, keep: set[int]) -> None:
        """Record ``trials`` as the plan (in run.json) and drop the kept traces of completed trials
        the new plan does not keep (the old last trial's, when extending)."""
        marker = read_marker(self.run_dir) or {}
        write_json(self.run_dir / RUN_MARKER, {**marker, "trials": int(trials)})
        if self._saved is not None and not self._saved.stopped:
            for k in [k for k in self._saved.traces if k not in keep]:
                del self._saved.traces[k]

    def keep(self, tr: Trace) -> None:
        """Save a kept trace (traces/trial_NNNN.npz: the run folder's one copy of it)."""
        write_trace(self.run_dir, tr)
        self._kept.add(tr.trial)

    def checkpoint(
        self, columns: list[str], row: dict, state: np.ndarray, k: int, x0_first, stopped: bool
    ) -> None:
        """Append trial k's row to trials.csv; record the checkpoint (atomically) when it is due
        (module docstring), else keep it for :meth:`flush`. ``state`` is the controller's copy.

        The row goes first: if the process dies before the checkpoint, resume trusts the last
        checkpoint and cuts trials.csv back to the length it records.
        """
        if k == 1:
            self._close_rows()
            write_text(self.run_dir / "trials.csv", csv_lines([columns]))
        if self._rows is None:  # kept open between checkpoints: a row is one write
            self._rows = open(self.run_dir / "trials.csv", "ab")
        self._rows.write(csv_lines([[row[c] for c in columns]]).encode())
        self._rows.flush()  # in the file at once (a reader sees the trial; a kill keeps it)
        self._pending = (k, self._rows.tell(), state, x0_first, stopped)
        wait = max(CHECKPOINT_EVERY_S, 20.0 * self._write_cost)
        if k == 1 or stopped or time.monotonic() - self._last_write >= wait:
            self.flush()

    def flush(self) -> None:
        """Write the checkpoint of the last trial if it is not written yet (the campaign loop
        calls this when it ends, also on an interrupt or an error)."""
        self._close_rows()
        if self._pending is None:
            return
        k, size, state, x0_first, stopped = self._pending
        t0 = time.monotonic()
        write_npz(
            self.run_dir / CHECKPOINT,
            {
                "digest": np.array(self.digest),
                "parts": np.array(json.dumps(self.parts, sort_keys=True)),
                "k_done": np.array(k),
                "csv_bytes": np.array(size),
                "estimates": state,
                "x0_first": x0_first,
                "stopped": np.array(stopped),
                "kept": np.array(sorted(t for t in self._kept if t <= k), dtype=np.int64),
            },
        )
        self._pending = None
        self._last_write = time.monotonic()
        self._write_cost = self._last_write - t0

    def _close_rows(self) -> None:
        if self._rows is not None:
            self._rows.close()
            self._rows = None


class MemoryStore:
    """A campaign's store in memory: the same contract as :class:`RunStore`, no files."""

    folder = None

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

    def flush(self) -> None:
        """Nothing to write: every checkpoint is in memory at once."""
