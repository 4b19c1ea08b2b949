"""The campaign loop: trials k = 1..K of length T, learning carried from trial to trial.

Per trial: the plant is reset to the identical initial state and the controller starts
with what the previous trial left it (Assumption 5); :func:`ailc.trial.run_trial` flies
it; the controller's ``end_trial`` sees the trace; a one-row summary is computed; the full
trace is kept only for the first, the last and the configured trials (memory does not grow
with K). After every trial the store (:mod:`ailc.store`: the run folder, or memory) records the
trial and checkpoints when one is due, and at the end (also when interrupted), so that a
campaign killed at any moment resumes identically. A trial that
diverges stops the campaign: everything up to it is kept and the result says which trial,
when and why.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import Callable

import numpy as np

from .continuous import ContinuousTrial
from .plants.base import STATE_LABELS
from .results import CampaignResult, Trace, trial_columns
from .scenario import Scenario, build_controller, build_plant   # (build_controller: also from here)
from .store import MemoryStore, RunStore
from .trial import STOP_U, run_trial

__all__ = ["run_campaign", "summarize_trial", "build_controller"]


def summarize_trial(k: int, trace: np.ndarray, labels: tuple[str, ...], dt: float, done: int, reason: str,
                    reset_error: float, truth: np.ndarray | None = None) -> dict:
    """The common part of trial k's row (:data:`ailc.results.TRIAL_HEAD` and ``TRIAL_TAIL``)
    from its trace (first ``done`` samples, columns ``labels``).

    max_abs_z1, rms_z1 (rad); max_abs_u (rad); norm_u = sqrt(dt * sum u^2), the L2 norm of u
    over the trial (rad s^0.5); stop_time (s) is the time of the last sample flown (T - dt for
    a full trial); reset_error the largest difference of the initial state from trial 1's.
    ``truth`` (done, 3): the true state where a sensor model showed the controller another;
    then z1 is the true gamma - y_r and ``rms_z1_sensed`` the rms of the z1 the controller saw.
    """
    tr = trace[:done]
    z1, u = tr[:, labels.index("z1")], tr[:, labels.index("u")]
    sensed = None
    if truth is not None:
        sensed, z1 = z1, truth[:done, 0] - tr[:, labels.index("yr")]
    # A sample the controller refused (state beyond its bounds) has NaN z and u: skip it.
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return {
            "trial": k,
            "max_abs_z1": float(np.nanmax(np.abs(z1))),
            "rms_z1": float(np.sqrt(np.nanmean(z1 * z1))),
            "max_abs_u": float(np.nanmax(np.abs(u))),
            "norm_u": float(np.sqrt(dt * np.nansum(u * u))),
            "samples": int(done),
            "diverged": int(bool(reason)),
            "stop_time": float(tr[-1, labels.index("t")]),
            "reason": reason,
            "reset_error": float(reset_error),
            **({} if sensed is None else {"rms_z1_sensed": float(np.sqrt(np.nanmean(sensed * sensed)))}),
        }


def _stop_reason(plant, code: int, last: np.ndarray, labels, max_abs_u: float, max_abs_x) -> str:
    """Why the trial stopped, from its ``last`` trace row (empty when it ran to the end); ``plant``
    (or a :class:`~ailc.continuous.ContinuousTrial`) explains its own positive codes."""
    if code == 0:
        return ""
    if code == STOP_U:
        for i, name in enumerate(STATE_LABELS):
            v = last[labels.index(f"x{i + 1}")]
            if not abs(v) <= max_abs_x[i]:
                return (f"|{name}| = {abs(v):.4g} left the divergence bound {max_abs_x[i]:g} "
                        f"(or is not finite) at t = {last[0]:.4f} s")
        return (f"|u| = {abs(last[labels.index('u')]):.4g} rad exceeds the divergence bound "
                f"{max_abs_u:g} rad (or is not finite)")
    return plant.status_message(code)


def run_campaign(scenario: Scenario, run_dir: str | Path | None = None, *, resume: bool = False,
                 progress: Callable[[int, int, dict], None] | None = None, plant=None,
                 store=None) -> CampaignResult:
    """Run (or resume) the scenario's campaign, checkpointing into ``run_dir`` (or ``store``;
    in memory when neither is given).

    ``progress(k, K, row)`` is called after each trial; ``plant`` flies instead of the
    scenario's own (the caller closes it). Returns the :class:`CampaignResult` (also when a
    trial diverged: ``result.status == "diverged"``).
    """
    t_start = time.perf_counter()
    if store is None:
        store = MemoryStore() if run_dir is None else RunStore(run_dir, scenario.resume_digest())
    own_plant = plant is None
    if own_plant:
        plant = build_plant(scenario, None if run_dir is None else Path(run_dir))
    try:
        return _fly(scenario, plant, store, resume, progress, t_start)
    finally:
        store.flush()           # the last trial's checkpoint, if not written yet (also on Ctrl-C)
        if own_plant:
            plant.close()


def _fly(scenario: Scenario, plant, store, resume: bool, progress, t_start: float) -> CampaignResult:
    # Long: one function for the loop and its bookkeeping: split, the state it shares would cross
    # function boundaries as a bag of arguments.
    ctl = build_controller(scenario, plant.facts())
    K, N, labels = scenario.trials, scenario.n_samples, ctl.trace_labels
    t = np.arange(N) * scenario.dt
    keep = {1, K, *scenario.keep}
    # Two buffers, used in turn: when a trial diverges, the one before it is still there.
    buffers = [(np.zeros((N, len(labels))), np.zeros((N, len(plant.telemetry_labels)))) for _ in range(2)]
    columns = trial_columns(ctl, plant)
    # time.mode: continuous flies each trial as one ODE (ailc.continuous); it explains its own stops
    fly = (ContinuousTrial(scenario.reference, scenario.reference_offset_initial, scenario.solver)
           if scenario.time_mode == "continuous" else None)

    saved = store.resume(labels) if resume else None
    k_done = saved.k_done if saved else 0
    rows, traces = (list(saved.rows), dict(saved.traces)) if saved else ([], {})
    x0_first, stopped = (saved.x0_first, saved.stopped) if saved else (None, False)
    if saved and saved.state is not None:        # (an empty store has nothing to restore)
        ctl.load_state(saved.state)
    ref, prev = None, None           # prev: (trial, samples) of the previous trial, in the other buffer
    status, message = ("diverged", _diverged_message(rows[-1])) if stopped else ("completed", "")
    for k in range(k_done + 1, K + 1) if not stopped else ():
        trace, telem = buffers[k % 2]
        ctl.begin_trial(k)
        plant.begin_trial(k)
        if ref is None:      # the same every trial: the plant restarts at the same state (Assumption 5)
            ref = _reference(scenario, plant, t)
        done, code, x0 = (fly or run_trial)(plant, ctl, ref, scenario.max_abs_u, scenario.max_abs_x, trace,
                                            telem)
        ic = _initial_condition(plant, x0)
        if x0_first is None:
            x0_first = ic
        reason = _stop_reason(fly or plant, code, trace[done - 1], labels, scenario.max_abs_u,
                              scenario.max_abs_x)
        ctl.end_trial(k, trace[:done])
        if code == STOP_U:          # the last sample's u was refused: the plant did not step
            telem[done - 1] = np.nan
        row = summarize_trial(k, trace, labels, scenario.dt, done, reason,
                              float(np.max(np.abs(ic - x0_first))), plant.true_state(telem[:done]))
        row.update(ctl.trial_metrics())
        row.update(plant.trial_metrics(telem[:done - 1] if code == STOP_U else telem[:done]))
        rows.append(row)
        if k in keep or reason:
            traces[k] = Trace(k, trace[:done].copy(), labels, telem[:done].copy(), plant.telemetry_labels)
            store.keep(traces[k])
        if reason and prev is not None and prev[0] not in traces:
            p_trace, p_telem = buffers[prev[0] % 2]
            traces[prev[0]] = Trace(prev[0], p_trace[:prev[1]].copy(), labels, p_telem[:prev[1]].copy(),
                                    plant.telemetry_labels)
            store.keep(traces[prev[0]])
        store.checkpoint(columns, row, ctl.state(), k, x0_first, bool(reason))
        if progress:
            progress(k, K, row)
        if reason:
            status, message = "diverged", _diverged_message(row)
            break
        prev = (k, done)
    return CampaignResult(
        scenario.name, plant.facts(linearise=True), columns, rows, traces, ctl.state(), K, status, message,
        tuple(labels), tuple(plant.telemetry_labels), tuple(plant.telemetry_units), ctl.kind,
        {"wall_s": time.perf_counter() - t_start, "trials_this_run": len(rows) - k_done},
    )


def _diverged_message(row: dict) -> str:
    return f"trial {row['trial']} diverged at t = {row['stop_time']:.4f} s: {row['reason']}"


def _initial_condition(plant, x0: np.ndarray) -> np.ndarray:
    """The trial's full initial state (Assumption 5), as the plant reports it after its reset."""
    ic = plant.initial_condition()
    return x0.copy() if ic is None else np.asarray(ic, dtype=float)


def _reference(scenario: Scenario, plant, t: np.ndarray) -> np.ndarray:
    ref = scenario.reference
    if scenario.reference_offset_initial:
        ref = ref.with_offset(float(plant.reset()[0]))
    return np.ascontiguousarray(ref.sample(t)[:, :2])
