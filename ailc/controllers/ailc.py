"""The paper's AILC as a :class:`~ailc.controllers.base.Controller`: configuration, validation,
the controller object that holds the learned estimates, and what the report says of it.

The controller runs at the plant's sample period dt. At sample n, with measured state
x = (x1, x2, x3) and reference (yr, yr_dot), it computes z1, alpha1 (21), z2, alpha2 (22), z3
and u (23), then advances the estimates w_hat_i, S_hat_i, P_hat_i one step of forward Euler
along (24)-(26) (the compiled kernel, :mod:`ailc.kernels.ailc`). The learned
estimates are *not* reset between trials: trial k starts with the values trial k-1 ended
with (Assumption 5); only the derivative estimator's internal state restarts with each trial.

alpha1_dot and alpha2_dot (which the paper does not say how to obtain) come from one of two
estimators, chosen by ``derivative``:

``"filter"`` (default)
    a first-order command filter of time constant ``tau`` (s): alpha_f tracks alpha through
    tau*alpha_f_dot = alpha - alpha_f, discretised exactly for the held sample, and
    alpha_dot is estimated as (alpha - alpha_f)/tau. It starts at alpha_f = alpha (estimate 0).
``"difference"``
    the backward difference (alpha[n] - alpha[n-1]) / dt (0 at the first sample).
"""

from __future__ import annotations

import numpy as np

from ailc.controllers import ailc_config, ailc_findings
from ailc.controllers.ailc_config import AILCConfig
from ailc.controllers.base import Controller, FlightContext
from ailc.controllers.rbf import diagonal_centres, ev_size, even_spacing
from ailc.core.findings import Experiment
from ailc.kernels.ailc_layout import (
    DERIV_DIFFERENCE,
    DERIV_FILTER,
    L_C1,
    L_C2,
    L_C3,
    L_D1,
    L_D2,
    L_D3,
    L_EST,
    L_EV1,
    L_EV2,
    L_EV3,
    L_GAIN,
    L_IW1,
    L_IW2,
    L_IW3,
    L_NEST,
    L_NODES,
    L_TIME,
    L_XI1,
    L_XI2,
    L_XI3,
    L_Z1,
    L_Z2,
    L_Z3,
    N_LAY,
    N_SCALARS,
    P_SIGN_AS_PRINTED,
    P_SIGN_LYAPUNOV,
    S_C1,
    S_C2,
    S_C3,
    S_DERIV,
    S_DT,
    S_FILTER_GAIN,
    S_FIRST,
    S_INV_DELTA,
    S_P1_LO,
    S_P2_LO,
    S_P_SIGN,
    S_S1_HI,
    S_S3_HI,
    S_TAU,
    S_X1_MAX,
    S_X3_MAX,
    TRACE_LABELS,
)
from ailc.kernels.types import Kernel
from ailc.plants.facts import Assumption3, ModelParams

__all__ = ["AILCConfig", "AILC", "TRACE_LABELS", "ESTIMATE_COLUMNS", "FROZEN"]

#: the factor on every adaptation gain that freezes the estimates over a trial, for an experiment
#: (:meth:`AILC.experiments`; the schema wants the gains > 0)
FROZEN = 1e-9

#: the estimate columns of trials.csv: weight-vector norms and the S, P estimates at a trial's end
ESTIMATE_COLUMNS = ("w1_norm", "w2_norm", "w3_norm", "S1", "S2", "S3", "P1", "P2")


class AILC(Controller):
    """The adaptive iterative learning controller, holding its learned estimates.

    Parameters
    ----------
    config : AILCConfig (resolved: :meth:`AILCConfig.resolved`)
    dt : float
        Sample period, s.

    Use :meth:`begin_trial` before each trial k = 1, 2, ...; then :meth:`step` per sample (or
    the compiled :func:`~ailc.kernels.ailc.controller_step` on :meth:`kernel`'s
    arrays, as :mod:`ailc.flying.trial` does).
    """

    kind = "ailc"
    trace_labels = TRACE_LABELS
    trial_columns = (*ESTIMATE_COLUMNS, "delta_k")
    summary_columns = ("S3", "P1", "P2", "delta_k")
    continuous = True

    def __init__(self, config: AILCConfig, dt: float):
        self.config = cfg = config
        self.dt = float(dt)
        self.lay, size = _layout(cfg)
        self.mem = mem = np.zeros(size)
        mem[S_C1], mem[S_C2], mem[S_C3] = cfg.c1, cfg.c2, cfg.c3
        mem[S_DT], mem[S_TAU] = self.dt, cfg.tau
        mem[S_FILTER_GAIN] = -np.expm1(-self.dt / cfg.tau)  # 1 - exp(-dt/tau), exact ZOH discretisation
        mem[S_P_SIGN] = P_SIGN_LYAPUNOV if cfg.p_sign == "lyapunov" else P_SIGN_AS_PRINTED
        mem[S_DERIV] = DERIV_FILTER if cfg.derivative == "filter" else DERIV_DIFFERENCE
        for lo_slot, bounds in ((S_P1_LO, cfg.P1_bounds), (S_P2_LO, cfg.P2_bounds)):
            lo, hi = bounds if bounds is not None else (-np.inf, np.inf)
            mem[lo_slot], mem[lo_slot + 1] = lo, hi
        mem[S_S1_HI : S_S3_HI + 1] = cfg.S_max if cfg.S_max is not None else np.inf
        mem[S_X1_MAX : S_X3_MAX + 1] = np.inf
        n, n_est = cfg.nodes, self.n_estimates
        gain = self._view(L_GAIN, n_est)
        gain[:n], gain[n : 2 * n], gain[2 * n : 3 * n] = cfg.G1, cfg.G4, cfg.G6
        gain[3 * n : 3 * n + 5] = cfg.G2, cfg.G5, cfg.G7, cfg.G3, cfg.G8
        for i in range(3):
            names = list(cfg.NETWORK_INPUTS[i]) + (["time"] if cfg.time_input else [])
            centres = diagonal_centres(n, [tuple(cfg.ranges[m]) for m in names])
            self._view(L_C1 + i, centres.size)[:] = centres.ravel()
            inv_w = [1.0 / cfg.widths[m] for m in names]
            self._view(L_IW1 + i, len(names))[:] = inv_w
            ev = even_spacing(centres, inv_w)  # Gaussians by recurrence where the centres allow
            if ev is None:
                self.lay[L_EV1 + i] = -1
            else:
                self._view(L_EV1 + i, ev.size)[:] = ev
        self.set_estimates(np.concatenate([cfg.w1_0, cfg.w2_0, cfg.w3_0, cfg.S_0, cfg.P_0]))
        self.k = 0

    # --- from a scenario ---------------------------------------------------------------
    @classmethod
    def config_schema(cls):
        return ailc_config.section_schema()

    @classmethod
    def validate_config(cls, path: str, raw) -> dict:
        return ailc_config.validate(path, raw)

    @classmethod
    def config_from(cls, validated: dict, T: float) -> AILCConfig:
        return ailc_config.config_from(validated, T)

    @classmethod
    def build(cls, config: AILCConfig, dt: float, bounds: Assumption3, source: str = "<scenario>") -> "AILC":
        return cls(config.resolved(bounds, source), dt)

    @classmethod
    def continuous_refusal(cls, config: AILCConfig) -> str | None:
        if config.derivative != "filter":
            return (
                "controller.derivative.method: filter (the backward difference has no continuous-time "
                "form here)"
            )
        return None

    @classmethod
    def choices(cls, config: AILCConfig) -> list[tuple[str, str]]:
        return ailc_findings.choices(config)

    @classmethod
    def experiments(cls, config: AILCConfig, k: int) -> list[Experiment]:
        """The robust gain 1/Delta_k held at trial k-1's (the floor of Delta_k raised to Delta_{k-1},
        eq. 4, so that trial k flies with the gain trial k-1 had); the adaptation frozen within the
        trial (every adaptation gain scaled by :data:`FROZEN`: the estimates stay as the trial starts
        them; a broad change: it removes the learning law); the error gains c1-c3 halved (the
        back-off of ``ailc init``; broad too)."""
        name, removes = "1/Delta_k held at trial k-1's", f"the robust gain 1/Delta_k's growth into trial {k}"
        before = max(config.delta_a / (k - 1) ** config.delta_l, config.delta_floor) if k > 1 else None
        now = max(config.delta_a / k**config.delta_l, config.delta_floor)
        held = (
            Experiment(name, removes, why_not="trial 1 has no trial before it")
            if before is None
            else Experiment(name, removes, why_not=f"1/Delta_k was already {1 / now:.4g} in trial {k - 1}")
            if before == now
            else Experiment(name, removes, {"controller.delta_k.floor": before})
        )
        gains = ("G1", "G2", "G3", "G4", "G5", "G6", "G7", "G8")
        frozen = {f"controller.{g}": (np.asarray(getattr(config, g)) * FROZEN).tolist() for g in gains}
        halved = {f"controller.{c}": getattr(config, c) / 2.0 for c in ("c1", "c2", "c3")}
        return [
            held,
            Experiment(
                "adaptation frozen within the trial",
                "the estimates' adaptation over the trial "
                f"(eq. 24-26: every gain G_i x {FROZEN:g}, so the estimates stay as the trial "
                "starts them)",
                frozen,
                broad=True,
            ),
            Experiment(
                "c1-c3 halved", "half of the error feedback of laws 21-23 (c1, c2, c3)", halved, broad=True
            ),
        ]

    @classmethod
    def longer_trial(cls, section: dict, T: float) -> dict:
        """The time network's range and width, when derived from T, written out (T's values)."""
        rbf = section.get("rbf", {})
        if not isinstance(rbf, dict) or not isinstance(rbf.get("time"), dict):
            return section
        nodes, time = rbf.get("nodes", 9), dict(rbf["time"])
        time.setdefault("range", [0.0, float(T)])
        time.setdefault("width", float(T) / max(nodes - 1, 1))
        return {**section, "rbf": {**rbf, "time": time}}

    @classmethod
    def findings(cls, rows, config: AILCConfig, model: ModelParams | None, bounds: Assumption3) -> list:
        return ailc_findings.findings(rows, config, model, bounds)

    @classmethod
    def advice(cls, config: AILCConfig, context: FlightContext) -> list[str]:
        return ailc_findings.advice(config, context)

    def _view(self, key: int, size: int) -> np.ndarray:
        return self.mem[self.lay[key] : self.lay[key] + size]

    # --- learned estimates -------------------------------------------------------------
    @property
    def n_estimates(self) -> int:
        return int(self.lay[L_NEST])

    def estimates(self) -> np.ndarray:
        """Copy of the flat estimate vector [w1 (n), w2 (n), w3 (n), S1, S2, S3, P1, P2]."""
        return self._view(L_EST, self.n_estimates).copy()

    def set_estimates(self, values: np.ndarray) -> None:
        values = np.asarray(values, dtype=float)
        if values.shape != (self.n_estimates,):
            raise ValueError(f"estimate vector must have shape ({self.n_estimates},), got {values.shape}")
        self._view(L_EST, self.n_estimates)[:] = values

    state, load_state = estimates, set_estimates

    def split(self, est: np.ndarray | None = None) -> dict:
        """Name the parts of an estimate vector: w1, w2, w3 (n,), S (3,), P (2,)."""
        e = self.estimates() if est is None else est
        n = self.config.nodes
        return {
            "w1": e[:n],
            "w2": e[n : 2 * n],
            "w3": e[2 * n : 3 * n],
            "S": e[3 * n : 3 * n + 3],
            "P": e[3 * n + 3 : 3 * n + 5],
        }

    def trial_metrics(self) -> dict:
        """w*_norm: Euclidean norms of the weight vectors; S1..P2: the estimates; delta_k of the trial."""
        est = self.split()
        return {
            "w1_norm": float(np.linalg.norm(est["w1"])),
            "w2_norm": float(np.linalg.norm(est["w2"])),
            "w3_norm": float(np.linalg.norm(est["w3"])),
            "S1": float(est["S"][0]),
            "S2": float(est["S"][1]),
            "S3": float(est["S"][2]),
            "P1": float(est["P"][0]),
            "P2": float(est["P"][1]),
            "delta_k": float(self.delta(self.k)),
        }

    # --- trials -----------------------------------------------------------------------
    def delta(self, k: int) -> float:
        """Delta_k of eq. 4 for trial k (with the configured floor)."""
        from ailc.kernels import laws  # deferred (numba): when a trial flies, not at build

        c = self.config
        return float(laws.delta_k(k, c.delta_a, c.delta_l, c.delta_floor))

    def begin_trial(self, k: int) -> None:
        """Prepare trial k (1-based): set 1/Delta_k, restart the derivative estimator.

        The learned estimates are left as the previous trial ended them (Assumption 5).
        """
        if k < 1:
            raise ValueError(f"trial index k starts at 1, got {k}")
        self.k = k
        self.mem[S_INV_DELTA] = 1.0 / self.delta(k)
        self.mem[S_FIRST] = 1.0

    def set_state_bounds(self, max_abs_x) -> None:
        self.mem[S_X1_MAX : S_X3_MAX + 1] = max_abs_x

    def kernel(self) -> Kernel:
        """(controller_step, mem, lay) for the trial loop."""
        from ailc.kernels.ailc import controller_step  # deferred (numba): when a trial flies

        return Kernel(controller_step, self.mem, self.lay)

    def step(self, x, t: float, yr: float, yr_dot: float, trace_row: np.ndarray | None = None) -> float:
        """One sample: return u (rad) for measured x at time t (s) and update the estimates."""
        from ailc.kernels.ailc import controller_step  # deferred (numba)

        trace = np.zeros((1, len(TRACE_LABELS))) if trace_row is None else trace_row.reshape(1, -1)
        return controller_step(self.mem, self.lay, np.asarray(x, dtype=float), t, yr, yr_dot, trace, 0)


def _layout(cfg: AILCConfig) -> tuple[np.ndarray, int]:
    """The offset table ``lay`` for ``cfg`` and the size of ``mem``."""
    n = cfg.nodes
    dims = [len(names) + (1 if cfg.time_input else 0) for names in cfg.NETWORK_INPUTS]
    n_est = 3 * n + 5
    sizes = {
        L_EST: n_est,
        L_GAIN: n_est,
        L_C1: n * dims[0],
        L_IW1: dims[0],
        L_C2: n * dims[1],
        L_IW2: dims[1],
        L_C3: n * dims[2],
        L_IW3: dims[2],
        L_XI1: n,
        L_XI2: n,
        L_XI3: n,
        L_Z1: dims[0],
        L_Z2: dims[1],
        L_Z3: dims[2],
        L_EV1: ev_size(dims[0]),
        L_EV2: ev_size(dims[1]),
        L_EV3: ev_size(dims[2]),
    }
    lay = np.zeros(N_LAY, dtype=np.int64)
    off = N_SCALARS
    for key in sorted(sizes):
        lay[key] = off
        off += sizes[key]
    lay[L_NODES], lay[L_D1], lay[L_D2], lay[L_D3] = n, dims[0], dims[1], dims[2]
    lay[L_TIME], lay[L_NEST] = int(cfg.time_input), n_est
    return lay, off
