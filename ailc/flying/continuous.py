"""The reduced model and the AILC as one continuous-time system (``time.mode: continuous``).

The paper's design and proof are continuous-time; the tool flies it sampled (zero-order hold,
forward-Euler estimates, a discretised command filter: :mod:`ailc.kernels.ailc`). This
module is the reference the sampled loop is measured against: the whole closed loop of one
trial as one ODE, integrated by :func:`scipy.integrate.solve_ivp` (Radau by default, tight
stated tolerances), with state

    y = (x1, x2, x3,  w1_hat, w2_hat, w3_hat, S1_hat, S2_hat, S3_hat, P1_hat, P2_hat,  a1_f, a2_f)

(rad, rad, rad/s; the estimates as in the paper; the command filters' states in rad, rad/s):

- plant: eq. 2 with f_i of eq. 39 and the Delta_i(t) (:func:`ailc.kernels.reduced.derivatives`,
  :func:`~ailc.kernels.reduced.uncertainty`), driven by u(t) itself (no hold);
- laws (21)-(23) and the adaptive laws (24)-(26) (:mod:`ailc.kernels.laws`, the same functions the
  sampled kernel calls; the networks through the kernel's own ``_network``);
- alpha_i_dot: the command filter tau a_f_dot = alpha_i - a_f as two ODE states, the estimate
  (alpha_i - a_f)/tau; a_f(0) = alpha_i(0), so the estimate is 0 at t = 0, as in the sampled
  mode (whose filter is this one discretised exactly for the held sample);
- projections: S_hat_i's law never lowers it (G z^2/Delta_k >= 0), so its state integrates the
  law as printed and every use reads min(S_hat_i, S_max), which is the projection exactly and
  keeps the right-hand side continuous (a rate switched off at the bound makes a solver chatter
  there at tiny steps); a P box zeroes the rate that would leave it;
- the right-hand side is compiled (:mod:`ailc.kernels.continuous`, imported when a trial flies);
- a budget of right-hand-side evaluations (:data:`MAX_EVALS_PER_SAMPLE`) turns a solver stuck
  at tiny steps into an integrator failure instead of a hang.

Only ``derivative.method: filter`` has a continuous-time form here (the backward difference's
limit is the exact derivative, which needs the derivatives of the networks: not built).

Outputs are the sampled mode's: trace row n at t = n dt (the same columns), the estimates at
t = N dt carried to the next trial (Assumption 5), so the campaign loop, the stores, resume and
the reports are unchanged. Divergence: the sampled rules (|u| <= max_abs_u, |x_i| <= max_abs_x
and finite) are watched by a terminal solver event, so a trial stops at the crossing itself
(its last trace row is at the crossing time, off the grid); a failed integration (step size
collapse) stops the trial with the solver's own message. Cost: a reference, not a fast path
(README, "Continuous time").
"""

from __future__ import annotations

import time
from typing import Protocol, cast

import numpy as np

from ailc.controllers.ailc import AILC
from ailc.kernels.types import STATE_LABELS, STOP_BOUND, STOP_SOLVER, Flight
from ailc.plants.reduced import ReducedPlant, uncertainty_table
from ailc.scenario.reference import Reference
from ailc.scenario.timemode import SolverSettings

__all__ = ["ContinuousTrial", "MAX_EVALS_PER_SAMPLE"]

#: right-hand-side evaluations per grid sample after which a trial counts as an integrator failure
#: (a trial of the shipped scenarios takes < 5 per sample; a collapsed step size takes millions)
MAX_EVALS_PER_SAMPLE = 200


class _Event(Protocol):
    """A solve_ivp event: a function of (t, y) with the attributes the solver reads."""

    terminal: bool
    direction: int

    def __call__(self, t: float, y: np.ndarray) -> float: ...


def _reduced(plant) -> ReducedPlant:
    """The reduced model inside ``plant`` (a wrapper only passes the initial error on, by reset)."""
    inner = plant.unwrapped
    if not isinstance(inner, ReducedPlant):
        raise TypeError(f"time.mode: continuous flies the reduced model, got a {inner.kind} plant")
    return inner


class ContinuousTrial:
    """One trial of the continuous closed loop: the trial flier of ``time.mode: continuous``
    (:class:`ailc.kernels.types.TrialFlier`, as :class:`ailc.flying.trial.SampledTrial` is).

    Parameters
    ----------
    reference : the scenario's reference y_r(t) (rad), evaluated wherever the solver asks
    offset_initial : add the initial gamma to it (``reference.offset: initial``), as the
        campaign loop does for the sampled grid
    settings : solve_ivp's method and tolerances

    ``stats`` holds one dict per trial flown: solver steps, right-hand-side evaluations,
    wall time (s).
    """

    def __init__(self, reference: Reference, offset_initial: bool, settings: SolverSettings):
        self.reference, self.offset_initial, self.settings = reference, offset_initial, settings
        self.stats: list[dict] = []

    def __call__(
        self,
        plant,
        controller: AILC,
        ref: np.ndarray,
        max_abs_u: float,
        max_abs_x,
        trace: np.ndarray,
        telem: np.ndarray,
    ) -> Flight:
        """Reset ``plant`` and fly one trial (``controller`` prepared by begin_trial). ``ref`` (N, 2):
        y_r, y_r_dot on the grid (the trace's yr column). Returns the :class:`Flight` (rows written,
        stop code STOP_BOUND or STOP_SOLVER, measured initial state, why it stopped); the
        controller ends with the estimates at the trial's end."""
        t_wall = time.perf_counter()
        reduced = _reduced(plant)
        if not isinstance(controller, AILC):
            raise TypeError(f"time.mode: continuous flies the AILC, got {controller.kind}")
        reference = (
            self.reference.with_offset(plant.nominal_gamma()) if self.offset_initial else self.reference
        )
        x0 = np.asarray(plant.reset(), dtype=float)
        N, dt, n_est = ref.shape[0], float(reduced.dt), controller.n_estimates
        loop = _ClosedLoop(
            reference,
            *controller.records_copy(),
            reduced.params.packed(),
            uncertainty_table(reduced.uncertainty),
            max_abs_u,
            np.asarray(max_abs_x, dtype=float),
            MAX_EVALS_PER_SAMPLE * N,
        )
        y0 = np.concatenate([x0, controller.estimates(), [0.0, 0.0]])
        y0[3 + n_est] = loop.signals(0.0, y0)[9]  # a_f(0) = alpha(0): the estimates are 0 at t = 0
        y0[4 + n_est] = loop.signals(0.0, y0)[10]  # (alpha2 needs alpha1_dot(0) = 0 first)
        sol, code, t_stop, y_stop = self._solve(loop, y0, N, dt)
        n_ok = N if code == 0 else min(int(np.count_nonzero(sol.t < t_stop)) if sol else 0, N)
        if n_ok:
            loop.rows(sol.t[:n_ok], sol.y[:, :n_ok], ref[:n_ok], trace)
        # The sampled rules on the grid too (a crossing and its return inside one solver step).
        tr = trace[:n_ok]
        bad = ~((np.abs(tr[:, 8]) <= max_abs_u) & np.all(np.abs(tr[:, 1:4]) <= loop.max_x, axis=1))
        if bad.any():
            n_ok, code = int(np.argmax(bad)), STOP_BOUND
            t_stop, y_stop = float(sol.t[n_ok]), sol.y[:, n_ok]
        reason = ""
        if code:
            trace[n_ok] = loop.signals(t_stop, y_stop)
            reason = (
                self._bound_text(trace[n_ok], max_abs_u, loop.max_x)
                if code == STOP_BOUND
                else f"the integrator failed near t = {t_stop:.6g} s ({self.settings.text()}): "
                + (
                    f"more than {loop.budget} right-hand-side evaluations (the step size collapsed)"
                    if loop.calls[0] > loop.budget
                    else sol.message
                )
            )
        controller.set_estimates(controller.projected(y_stop[3 : 3 + n_est]))
        self.stats.append(
            {
                "steps": int(sol.t.size) if sol else 0,
                "nfev": int(sol.nfev) if sol else 0,
                "njev": int(sol.njev) if sol else 0,
                "wall_s": time.perf_counter() - t_wall,
            }
        )
        return Flight(n_ok + 1 if code else N, code, x0, reason)

    def _solve(self, loop: "_ClosedLoop", y0: np.ndarray, N: int, dt: float):
        """solve_ivp over [0, N dt] from y0, outputs on the grid, stopped by the margin event:
        (solution or None, code, t_stop, y_stop)."""
        from scipy.integrate import solve_ivp  # deferred (scipy): reading a scenario needs none

        st, grid = self.settings, np.arange(N + 1) * dt
        sol, code, t_stop, y_stop = None, STOP_BOUND, 0.0, y0
        if loop.margin(0.0, y0) > 0.0:
            sol = solve_ivp(
                loop.fun,
                (0.0, N * dt),
                y0,
                method=st.method,
                rtol=st.rtol,
                atol=st.atol,
                t_eval=grid,
                events=loop.margin,
                vectorized=st.method != "LSODA",
            )
            if sol.status == 0:
                code, t_stop, y_stop = 0, N * dt, sol.y[:, -1]
            elif sol.status == 1:
                code = STOP_SOLVER if loop.calls[0] > loop.budget else STOP_BOUND
                t_stop, y_stop = float(sol.t_events[0][0]), sol.y_events[0][0]
            else:
                code, t_stop, y_stop = STOP_SOLVER, loop.calls[1], sol.y[:, -1]
        return sol, code, t_stop, y_stop

    @staticmethod
    def _bound_text(row: np.ndarray, max_abs_u: float, max_x: np.ndarray) -> str:
        """The stop reason at the crossing (the sampled mode's wording, with where it was found)."""
        how = "continuous time: the crossing, located by the solver"
        margins = [max_abs_u - abs(row[8])] + [max_x[i] - abs(row[1 + i]) for i in range(3)]
        finite = [m if np.isfinite(m) else -np.inf for m in margins]
        i = int(np.argmin(finite))
        if i == 0:
            return (
                f"|u| = {abs(row[8]):.4g} rad reached the divergence bound {max_abs_u:g} rad "
                f"(or is not finite; {how})"
            )
        return (
            f"|{STATE_LABELS[i - 1]}| = {abs(row[i]):.4g} reached the divergence bound {max_x[i - 1]:g} "
            f"(or is not finite) at t = {row[0]:.4f} s ({how})"
        )


class _ClosedLoop:
    """One trial's closed loop as solve_ivp sees it (:mod:`ailc.kernels.continuous`): the right-hand
    side (:meth:`fun`), the trace row at a time (:meth:`signals`), the terminal event that watches
    the divergence bounds and the budget of evaluations (:attr:`margin`), and the grid's trace
    rows (:meth:`rows`). ``st``, ``pa`` a copy of the controller's records; ``p``, ``unc`` the reduced
    model's packed parameters and Delta table; ``budget`` the evaluations allowed."""

    def __init__(self, reference, st, pa, p, unc, max_abs_u: float, max_x: np.ndarray, budget: int):
        from ailc.kernels import continuous as continuous_kernel  # deferred (numba): when a trial flies

        self.kernel, self.reference = continuous_kernel, reference
        self.st, self.pa, self.p, self.unc = st, pa, p, unc
        self.max_abs_u, self.max_x, self.budget = max_abs_u, max_x, budget
        self.cache: dict[float, tuple[float, float]] = {}
        self.no_sig = np.empty((0, continuous_kernel.N_SIG))
        self.sig1 = np.empty((1, continuous_kernel.N_SIG))
        # evaluations, the latest time asked for, the time the budget ran out at
        self.calls = [0, 0.0, np.inf]

        def margin(t, y) -> float:
            if t >= self.calls[2]:  # a solver stuck at tiny steps: stop it there
                return -1.0
            s = self.signals(t, y)
            m = min(self.max_abs_u - abs(s[8]), *(self.max_x - np.abs(s[1:4])))
            return m if np.isfinite(m) else -1.0

        event = cast(_Event, margin)  # (the same function, given the attributes solve_ivp reads)
        event.terminal, event.direction = True, -1
        self.margin = event

    def yref(self, t: float) -> tuple[float, float]:
        if t not in self.cache:
            if len(self.cache) > 64:
                self.cache.clear()
            r = self.reference.sample(np.array([t]))[0]
            self.cache[t] = (float(r[0]), float(r[1]))
        return self.cache[t]

    def fun(self, t, y):
        calls = self.calls
        calls[0], calls[1] = calls[0] + 1, max(calls[1], t)
        if calls[0] > self.budget and calls[2] == np.inf:
            calls[2] = t
        y2 = y.reshape(y.shape[0], -1)
        dy = np.empty_like(y2)
        self.kernel.closed_loop(t, y2, *self.yref(t), self.st, self.pa, self.p, self.unc, dy, self.no_sig)
        return dy.reshape(y.shape)

    def signals(self, t, y) -> np.ndarray:
        self.kernel.closed_loop(
            t,
            y.reshape(-1, 1),
            *self.yref(t),
            self.st,
            self.pa,
            self.p,
            self.unc,
            np.empty((y.shape[0], 1)),
            self.sig1,
        )
        return self.sig1[0].copy()

    def rows(self, ts: np.ndarray, Y: np.ndarray, ref: np.ndarray, trace: np.ndarray) -> None:
        """Trace rows 0..len(ts)-1 from the solution Y at the grid times ts (``ref``: y_r, y_r_dot there)."""
        self.kernel._rows(
            ts,
            Y,
            np.ascontiguousarray(ref[:, 0]),
            np.ascontiguousarray(ref[:, 1]),
            self.st,
            self.pa,
            self.p,
            self.unc,
            trace,
        )
