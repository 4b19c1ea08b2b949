"""The campaign loop: trials k = 1..K of length T, learning carried from trial to trial.

Per trial: the plant is reset to the identical initial state and the controller starts
with the estimates the previous trial ended with (Assumption 5); :func:`ailc.trial.run_trial`
flies it; a one-row summary is computed; the full trace is kept only for the first, the
last and the configured trials (memory does not grow with K). After every trial the run
folder's checkpoint is brought up to date: the trial's row is appended to ``trials.csv``,
then ``checkpoint.npz`` (estimates, trials done, the length of trials.csv they account
for) is replaced atomically; kept traces go to ``traces/``. A campaign killed at any moment
resumes from its last completed trial (a row past the checkpoint is cut off) and ends with
results identical to an uninterrupted run. The cost per trial does not grow with K. A trial that diverges stops the
campaign: everything up to it is kept and the result says which trial, when and why.
"""

from __future__ import annotations

import dataclasses
import time
import warnings
from pathlib import Path
from typing import Callable

import numpy as np

from .controller import AILC, TRACE_LABELS
from .errors import AILCError
from .fileio import csv_lines, read_npz, write_npz, write_text
from .results import TRIAL_COLUMNS, CampaignResult, Trace, read_rows, trace_key
from .scenario import Scenario, build_plant
from .trial import STOP_U, run_trial

__all__ = ["run_campaign", "summarize_trial", "assumption3_bounds", "effective_controller", "CHECKPOINT"]

CHECKPOINT = "checkpoint.npz"
_COL = {name: i for i, name in enumerate(TRACE_LABELS)}


def summarize_trial(k: int, trace: np.ndarray, dt: float, est: dict, delta: float, done: int,
                    reason: str, reset_error: float) -> dict:
    """One row of trials.csv from trial k's trace (first ``done`` samples).

    max_abs_z1, rms_z1 (rad); max_abs_u (rad); norm_u = sqrt(dt * sum u^2), the L2 norm of u
    over the trial (rad s^0.5); w*_norm the Euclidean norms of the weight vectors at the
    trial's end; S1..P2 the estimates at the trial's end; stop_time (s) is the time of the
    last sample flown (T - dt for a full trial).
    """
    tr = trace[:done]
    z1, u = tr[:, _COL["z1"]], tr[:, _COL["u"]]
    # A sample the controller refused (state beyond its bounds) has NaN z and u: skip it.
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        row = {
            "trial": k,
            "max_abs_z1": float(np.nanmax(np.abs(z1))),
            "rms_z1": float(np.sqrt(np.nanmean(z1 * z1))),
            "max_abs_u": float(np.nanmax(np.abs(u))),
            "norm_u": float(np.sqrt(dt * np.nansum(u * u))),
            "w1_norm": float(np.linalg.norm(est["w1"])),
            "w2_norm": float(np.linalg.norm(est["w2"])),
            "w3_norm": float(np.linalg.norm(est["w3"])),
            "S1": float(est["S"][0]), "S2": float(est["S"][1]), "S3": float(est["S"][2]),
            "P1": float(est["P"][0]), "P2": float(est["P"][1]),
            "delta_k": float(delta),
            "samples": int(done),
            "diverged": int(bool(reason)),
            "stop_time": float(tr[-1, _COL["t"]]),
            "reason": reason,
            "reset_error": float(reset_error),
        }
    return row


def _stop_reason(plant, code: int, trace: np.ndarray, done: int, max_abs_u: float, max_abs_x) -> str:
    if code == 0:
        return ""
    last = trace[done - 1]
    if code == STOP_U:
        for i, name in enumerate(("gamma", "alpha", "q")):
            v = last[_COL[f"x{i + 1}"]]
            if not abs(v) <= max_abs_x[i]:
                return f"|{name}| = {abs(v):.4g} left the divergence bound {max_abs_x[i]:g} (or is not finite) at t = {last[0]:.4f} s"
        return f"|u| = {abs(last[_COL['u']]):.4g} rad exceeds the divergence bound {max_abs_u:g} rad (or is not finite)"
    return plant.status_message(code)


def _load_checkpoint(run_dir: Path, scenario: Scenario, ctl: AILC):
    path = run_dir / CHECKPOINT
    if not path.exists():
        raise AILCError(f"{run_dir}: no checkpoint to resume from ({CHECKPOINT} missing)")
    ck = read_npz(path)
    if str(ck["digest"]) != scenario.resume_digest():
        raise AILCError(f"{run_dir}: the checkpoint was written by a different scenario; cannot resume")
    k_done = int(ck["k_done"])
    with open(run_dir / "trials.csv", "r+b") as f:       # drop what was appended after the checkpoint
        f.truncate(int(ck["csv_bytes"]))
    _, rows = read_rows(run_dir / "trials.csv")
    if len(rows) != k_done:
        raise AILCError(f"{run_dir}: trials.csv has {len(rows)} rows, the checkpoint {k_done} trials")
    ctl.set_estimates(ck["estimates"])
    traces = {}
    for f in sorted((run_dir / "traces").glob("trial_*.npz")):
        k = int(f.stem.split("_")[1])
        if k <= k_done:
            a = read_npz(f)
            traces[k] = Trace(k, a["data"], a["telemetry"], tuple(str(s) for s in a["telemetry_labels"]))
    return k_done, rows, traces, ck["x0_first"], bool(ck["stopped"])


def run_campaign(scenario: Scenario, run_dir: str | Path, *, resume: bool = False,
                 progress: Callable[[int, int, dict], None] | None = None, plant=None) -> CampaignResult:
    """Run (or resume) the scenario's campaign, checkpointing into ``run_dir``.

    ``progress(k, K, row)`` is called after each trial. Returns the :class:`CampaignResult`
    (also when a trial diverged: ``result.status == "diverged"``).
    """
    run_dir = Path(run_dir)
    t_start = time.perf_counter()
    own_plant = plant is None
    if own_plant:
        plant = build_plant(scenario, run_dir)
    try:
        ctl = AILC(effective_controller(scenario, assumption3_bounds(scenario, plant.describe())), scenario.dt)
        K, N = scenario.trials, scenario.n_samples
        t = np.arange(N) * scenario.dt
        keep = {1, K, *scenario.keep}
        # Two buffers, used in turn: when a trial diverges, the one before it is still there.
        buffers = [(np.zeros((N, len(TRACE_LABELS))), np.zeros((N, len(plant.telemetry_labels)))) for _ in range(2)]
        columns = TRIAL_COLUMNS + list(plant.trial_columns)

        rows, traces, x0_first, k_done, stopped = [], {}, None, 0, False
        if resume:
            k_done, rows, traces, x0_first, stopped = _load_checkpoint(run_dir, scenario, ctl)
        ref = None
        prev = None                      # (trial, samples) of the previous trial, in the other buffer
        status, message = "completed", ""
        if stopped:
            status, message = "diverged", _diverged_message(rows[-1])
        for k in range(k_done + 1, K + 1) if not stopped else ():
            trace, telem = buffers[k % 2]
            ctl.begin_trial(k)
            if ref is None:      # the same every trial: the plant restarts at the same state (Assumption 5)
                ref = _reference(scenario, plant, t)
            done, code, x0 = run_trial(plant, ctl, ref, scenario.max_abs_u, scenario.max_abs_x, trace, telem)
            ic = _initial_condition(plant, x0)
            if x0_first is None:
                x0_first = ic
            reason = _stop_reason(plant, code, trace, done, scenario.max_abs_u, scenario.max_abs_x)
            row = summarize_trial(k, trace, scenario.dt, ctl.split(), ctl.delta(k), done, reason,
                                  float(np.max(np.abs(ic - x0_first))))
            if code == STOP_U:          # the last sample's u was refused: the plant did not step
                telem[done - 1] = np.nan
            row.update(plant.trial_metrics(telem[:done - 1] if code == STOP_U else telem[:done]))
            rows.append(row)
            if k in keep or reason:
                traces[k] = Trace(k, trace[:done].copy(), telem[:done].copy(), plant.telemetry_labels)
                _save_trace(run_dir, traces[k])
            if reason and prev is not None and prev[0] not in traces:
                p_trace, p_telem = buffers[prev[0] % 2]
                traces[prev[0]] = Trace(prev[0], p_trace[:prev[1]].copy(), p_telem[:prev[1]].copy(), plant.telemetry_labels)
                _save_trace(run_dir, traces[prev[0]])
            _checkpoint(run_dir, scenario, columns, row, ctl.estimates(), k, x0_first, bool(reason))
            if progress:
                progress(k, K, row)
            if reason:
                status, message = "diverged", _diverged_message(row)
                break
            prev = (k, done)
        facts = plant.describe()
        if hasattr(plant, "linearise") and "linearised" not in facts:
            facts["linearised"] = plant.linearise()      # Assumption 3 is checked against these
        result = CampaignResult(
            scenario.name, facts, columns, rows, traces, ctl.estimates(), K, status, message,
            tuple(plant.telemetry_labels), tuple(plant.telemetry_units),
            {"wall_s": time.perf_counter() - t_start, "trials_this_run": len(rows) - k_done},
        )
        return result
    finally:
        if own_plant:
            plant.close()


def _diverged_message(row: dict) -> str:
    return f"trial {row['trial']} diverged at t = {row['stop_time']:.4f} s: {row['reason']}"


def _initial_condition(plant, x0: np.ndarray) -> np.ndarray:
    """The trial's full initial state (Assumption 5), as the plant reports it after its reset."""
    ic = plant.initial_condition()
    return x0.copy() if ic is None else np.asarray(ic, dtype=float)


def assumption3_bounds(scenario: Scenario, plant_facts: dict) -> dict:
    """The Assumption-3 bounds in force: the scenario's ``controller.bounds``, else the plant's
    (``describe()["bounds"]``, e.g. the aircraft profile's)."""
    return dict(scenario.bounds or {k: v for k, v in (plant_facts.get("bounds") or {}).items() if v is not None})


def effective_controller(scenario: Scenario, bounds: dict):
    """The controller settings flown: the scenario's, with the P boxes [1/a_iM, 1/a_im] from
    ``bounds`` when ``controller.projection.P_from_assumption3`` is set."""
    cfg = scenario.controller
    if not scenario.P_from_assumption3:
        return cfg
    b = bounds
    missing = [k for k in ("a1_min", "a1_max", "a3_min", "a3_max") if not b.get(k)]
    if missing:
        raise AILCError(f"{scenario.source}: controller.projection.P_from_assumption3: the bounds of Assumption 3 lack "
                        f"{', '.join(missing)} (give controller.bounds, or use a plant whose profile has them)")
    return dataclasses.replace(cfg, P1_bounds=(1 / b["a1_max"], 1 / b["a1_min"]), P2_bounds=(1 / b["a3_max"], 1 / b["a3_min"]))


def _reference(scenario: Scenario, plant, t: np.ndarray) -> np.ndarray:
    ref = scenario.reference
    if scenario.reference_offset_initial:
        ref = ref.with_offset(float(plant.reset()[0]))
    return np.ascontiguousarray(ref.sample(t)[:, :2])


def _save_trace(run_dir: Path, tr: Trace) -> None:
    write_npz(run_dir / "traces" / f"{trace_key(tr.trial)}.npz",
              {"data": tr.data, "telemetry": tr.telemetry, "telemetry_labels": np.array(tr.telemetry_labels, dtype="U32")})


def _checkpoint(run_dir: Path, scenario, columns, row, estimates, k, x0_first, stopped) -> None:
    """Append trial k's row to trials.csv, then record the checkpoint (atomically).

    The row goes first: if the process dies between the two, resume trusts the checkpoint
    and cuts trials.csv back to the length it records.
    """
    path = run_dir / "trials.csv"
    if k == 1:
        write_text(path, csv_lines([columns]))
    with open(path, "ab") as f:
        f.write(csv_lines([[row[c] for c in columns]]).encode())
        size = f.tell()
    write_npz(run_dir / CHECKPOINT, {"digest": np.array(scenario.resume_digest()), "k_done": np.array(k),
                                     "csv_bytes": np.array(size), "estimates": estimates, "x0_first": x0_first,
                                     "stopped": np.array(stopped)})
