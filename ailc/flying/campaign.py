"""The campaign loop: trials k = 1..K of length T, learning carried from trial to trial.

Per trial: the plant is reset to the identical initial state and the controller starts
with what the previous trial left it (Assumption 5); the scenario's trial flier flies it
(:class:`ailc.flying.trial.SampledTrial`, or :class:`ailc.flying.continuous.ContinuousTrial` for
``time.mode: continuous``: :class:`ailc.kernels.types.TrialFlier`); the controller's
``end_trial`` sees the trace; a one-row summary is computed; the full trace is kept only for
the first, the last and the configured trials (memory does not grow with K). After every
trial the store (:class:`ailc.flying.store.Store`: the run folder, or memory) records the trial and
checkpoints when one is due, and at the end (also when interrupted), so that a campaign killed
at any moment resumes identically. A trial that diverges stops the campaign: everything up to
it is kept and the result says which trial, when and why.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import Callable

import numpy as np

from ailc.core.interrupt import check as check_interrupt
from ailc.flying.assembly import build_controller, build_plant
from ailc.flying.continuous import ContinuousTrial
from ailc.flying.results import CampaignResult, Trace, trial_columns
from ailc.flying.store import MemoryStore, Resumed, RunStore, Store
from ailc.flying.trial import SampledTrial
from ailc.kernels.types import STOP_U, TrialFlier
from ailc.scenario.file import Scenario
from ailc.scenario.requirements import TraceMonitor

__all__ = ["run_campaign", "summarize_trial", "flier"]


def summarize_trial(
    k: int,
    trace: np.ndarray,
    labels: tuple[str, ...],
    dt: float,
    done: int,
    reason: str,
    reset_error: float,
    truth: np.ndarray | None = None,
) -> dict:
    """The common part of trial k's row (:data:`ailc.flying.results.TRIAL_HEAD` and ``TRIAL_TAIL``)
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
    # A sample the controller refused (state beyond its bounds) has NaN z and u: skipped (the nan- forms).
    with np.errstate(all="ignore"):
        return {
            "trial": k,
            "max_abs_z1": _nan_max_abs(z1),
            "rms_z1": float(np.sqrt(_nan_mean_square(z1))),
            "max_abs_u": _nan_max_abs(u),
            "norm_u": float(np.sqrt(dt * _nan_mean_square(u, total=True))),
            "samples": int(done),
            "diverged": int(bool(reason)),
            "stop_time": float(tr[-1, labels.index("t")]),
            "reason": reason,
            "reset_error": float(reset_error),
            **({} if sensed is None else {"rms_z1_sensed": float(np.sqrt(_nan_mean_square(sensed)))}),
        }


def _nan_max_abs(v: np.ndarray) -> float:
    """np.nanmax(np.abs(v)), bit for bit (a maximum is exact): the plain maximum where v has no NaN
    (np.nanmax and its warning context cost ~10x more; a NaN shows in the plain maximum)."""
    m = np.abs(v).max()
    if m == m:
        return float(m)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return float(np.nanmax(np.abs(v)))


def _nan_mean_square(v: np.ndarray, total: bool = False) -> float:
    """np.nanmean(v * v) (``total``: np.nansum(v * v)), bit for bit: where v * v has no NaN they sum the
    same array by the same pairwise sum and divide by the same count, so the plain sum is used (a NaN
    shows in it: the squares have no -inf to cancel an inf)."""
    sq = v * v
    s = sq.sum()
    if s == s and len(sq):
        return float(s) if total else float(s / len(sq))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return float(np.nansum(sq)) if total else float(np.nanmean(sq))


def flier(scenario: Scenario) -> TrialFlier:
    """The scenario's trial flier: sampled, or the continuous closed loop (``time.mode``)."""
    if scenario.time_mode == "continuous":
        return ContinuousTrial(scenario.reference, scenario.reference_offset_initial, scenario.solver)
    return SampledTrial()


#: ``on_trial(k, row, state)``: after trial k, its row and the learned state it ended with
OnTrial = Callable[[int, dict, np.ndarray], None]


def run_campaign(
    scenario: Scenario,
    run_dir: str | Path | None = None,
    *,
    resume: bool = False,
    progress: Callable[[int, int, dict], None] | None = None,
    plant=None,
    store: Store | None = None,
    start: Resumed | None = None,
    on_trial: OnTrial | None = None,
) -> CampaignResult:
    """Run (or resume) the scenario's campaign, checkpointing into ``run_dir`` (or ``store``;
    in memory when neither is given).

    ``resume`` continues what the store holds; ``start`` starts from a learned state instead
    (trials 1..start.k_done counted as flown elsewhere, their rows not kept: the margins fly one
    trial k from trial k's learned state). ``progress(k, K, row)`` is called after each trial,
    ``on_trial(k, row, state)`` too; ``plant`` flies instead of the scenario's own (the caller
    closes it). Returns the :class:`CampaignResult` (also when a trial diverged:
    ``result.status == "diverged"``).
    """
    t_start = time.perf_counter()
    if store is None:
        store = MemoryStore() if run_dir is None else RunStore(run_dir, scenario.resume_digest())
    own_plant = plant is None
    if own_plant:
        plant = build_plant(scenario, None if run_dir is None else Path(run_dir))
    try:
        return _Loop(scenario, plant, store, resume, start, progress, on_trial).fly(t_start)
    finally:
        store.flush()  # the last trial's checkpoint, if not written yet (also on Ctrl-C)
        if own_plant:
            plant.close()


class _Loop:
    """One campaign's loop and its bookkeeping (:func:`run_campaign`)."""

    def __init__(
        self,
        scenario: Scenario,
        plant,
        store: Store,
        resume: bool,
        start: Resumed | None,
        progress,
        on_trial: OnTrial | None,
    ):
        self.s, self.plant, self.store = scenario, plant, store
        self.progress, self.on_trial = progress, on_trial
        self.ctl = build_controller(scenario, plant.facts())
        self.labels = self.ctl.trace_labels
        N = scenario.n_samples
        # the trace requirements' robustness, a column each (none without requirements)
        self.monitor = TraceMonitor(
            scenario.requirements, self.labels, plant.telemetry_labels, scenario.dt, N
        )
        self.columns = trial_columns(self.ctl, plant) + self.monitor.columns
        self.fly_trial = flier(scenario)
        # Two (trace, telemetry) buffers used in turn: when a trial diverges, the one before it is there.
        self.buffers = [
            (np.zeros((N, len(self.labels))), np.zeros((N, len(plant.telemetry_labels)))) for _ in range(2)
        ]
        saved = store.resume(self.labels) if resume else start
        self.k_done = saved.k_done if saved else 0
        self.rows = list(saved.rows) if saved else []
        self.traces = dict(saved.traces) if saved else {}
        self.x0_first = saved.x0_first if saved else None
        self.stopped = saved.stopped if saved else False
        if saved and saved.state is not None:  # (an empty store has nothing to restore)
            self.ctl.load_state(saved.state)

    def fly(self, t_start: float) -> CampaignResult:
        s, K = self.s, self.s.trials
        keep = {1, K, *s.keep}
        t = np.arange(s.n_samples) * s.dt
        ref, prev = None, None  # prev: (trial, samples) of the previous trial, in the other buffer
        status, message = (
            ("diverged", _diverged_message(self.rows[-1])) if self.stopped else ("completed", "")
        )
        for k in range(self.k_done + 1, K + 1) if not self.stopped else ():
            check_interrupt()  # a safe point: a signal is raised between trials
            self.ctl.begin_trial(k)
            self.plant.begin_trial(k)
            if ref is None:  # the same every trial: the plant restarts at the same state (Assumption 5)
                ref = _reference(s, self.plant, t)
            row, done = self._trial(k, ref, keep, prev)
            if self.progress:
                self.progress(k, K, row)
            if row["reason"]:
                status, message = "diverged", _diverged_message(row)
                break
            prev = (k, done)
        return CampaignResult(
            s.name,
            self.plant.facts(linearise=True),
            self.columns,
            self.rows,
            self.traces,
            self.ctl.state(),
            K,
            status,
            message,
            tuple(self.labels),
            tuple(self.plant.telemetry_labels),
            tuple(self.plant.telemetry_units),
            self.ctl.kind,
            {"wall_s": time.perf_counter() - t_start, "trials_this_run": len(self.rows) - self.k_done},
            self.store.folder,
            self.x0_first,
        )

    def _trial(self, k: int, ref: np.ndarray, keep: set[int], prev) -> tuple[dict, int]:
        """Fly trial k; record its row (and traces) with the store; return (row, samples flown)."""
        s, plant, ctl = self.s, self.plant, self.ctl
        trace, telem = self.buffers[k % 2]
        flight = self.fly_trial(plant, ctl, ref, s.max_abs_u, s.max_abs_x, trace, telem)
        done = flight.samples
        ic = _initial_condition(plant, flight.x0)
        if self.x0_first is None:
            self.x0_first = ic
        ctl.end_trial(k, trace[:done])
        if flight.code == STOP_U:  # the last sample's u was refused: the plant did not step
            telem[done - 1] = np.nan
        truth = plant.true_state(telem[:done])
        row = summarize_trial(
            k, trace, self.labels, s.dt, done, flight.reason, float(np.max(np.abs(ic - self.x0_first))), truth
        )
        row.update(ctl.trial_metrics())
        row.update(plant.trial_metrics(telem[: done - 1] if flight.code == STOP_U else telem[:done]))
        row.update(self.monitor(trace[:done], telem[:done], truth))
        self.rows.append(row)
        if k in keep or flight.reason:
            self._keep(
                Trace(k, trace[:done].copy(), self.labels, telem[:done].copy(), plant.telemetry_labels)
            )
        if flight.reason and prev is not None and prev[0] not in self.traces:
            p_trace, p_telem = self.buffers[prev[0] % 2]
            self._keep(
                Trace(
                    prev[0],
                    p_trace[: prev[1]].copy(),
                    self.labels,
                    p_telem[: prev[1]].copy(),
                    plant.telemetry_labels,
                )
            )
        state = ctl.state()
        self.store.checkpoint(self.columns, row, state, k, self.x0_first, bool(flight.reason))
        if self.on_trial:
            self.on_trial(k, row, state)
        return row, done

    def _keep(self, tr: Trace) -> None:
        self.traces[tr.trial] = tr
        self.store.keep(tr)


def _diverged_message(row: dict) -> str:
    return f"trial {row['trial']} diverged at t = {row['stop_time']:.4f} s: {row['reason']}"


def _initial_condition(plant, x0: np.ndarray) -> np.ndarray:
    """The trial's full initial state (Assumption 5), as the plant reports it after its reset."""
    ic = plant.initial_condition()
    return x0.copy() if ic is None else np.asarray(ic, dtype=float)


def _reference(scenario: Scenario, plant, t: np.ndarray) -> np.ndarray:
    ref = scenario.reference
    if scenario.reference_offset_initial:
        ref = ref.with_offset(plant.nominal_gamma())
    return np.ascontiguousarray(ref.sample(t)[:, :2])
