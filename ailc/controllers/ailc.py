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
from ailc.controllers.rbf import diagonal_centres, even_spacing, set_geometry
from ailc.core.findings import Experiment
from ailc.kernels.ailc_layout import (
    MAX_DIMS,
    P_SIGN_AS_PRINTED,
    P_SIGN_LYAPUNOV,
    TRACE_LABELS,
    AILCParams,
    AILCState,
    new_records,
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
    records, as :mod:`ailc.flying.trial` does).
    """

    kind = "ailc"
    trace_labels = TRACE_LABELS
    trial_columns = (*ESTIMATE_COLUMNS, "delta_k")
    summary_columns = ("S3", "P1", "P2", "delta_k")
    continuous = True

    def __init__(self, config: AILCConfig, dt: float):
        self.config = cfg = config
        self.dt = float(dt)
        self.records: tuple[AILCState, AILCParams] = new_records(cfg.nodes)
        p, n = self.records[1].rec[0], cfg.nodes
        p["c1"], p["c2"], p["c3"] = cfg.c1, cfg.c2, cfg.c3
        p["dt"], p["tau"] = self.dt, cfg.tau
        p["filter_gain"] = -np.expm1(-self.dt / cfg.tau)  # 1 - exp(-dt/tau), exact ZOH discretisation
        p["p_sign"] = P_SIGN_LYAPUNOV if cfg.p_sign == "lyapunov" else P_SIGN_AS_PRINTED
        p["difference"] = int(cfg.derivative != "filter")
        for name in ("G2", "G5", "G7", "G3", "G8"):
            p[name] = getattr(cfg, name)
        for i, bounds in ((1, cfg.P1_bounds), (2, cfg.P2_bounds)):
            p[f"P{i}_lo"], p[f"P{i}_hi"] = bounds if bounds is not None else (-np.inf, np.inf)
        for i in range(3):
            p[f"S{i + 1}_hi"] = cfg.S_max[i] if cfg.S_max is not None else np.inf
            p[f"x{i + 1}_max"] = np.inf
        p["time_input"] = int(cfg.time_input)
        pa = self.records[1]
        pa.gain[0], pa.gain[1], pa.gain[2] = cfg.G1, cfg.G4, cfg.G6
        for i in range(3):
            names = list(cfg.NETWORK_INPUTS[i]) + (["time"] if cfg.time_input else [])
            d = len(names)
            assert d <= MAX_DIMS
            centres = diagonal_centres(n, [tuple(cfg.ranges[m]) for m in names])
            pa.centres[i, :, :d] = centres
            inv_w = [1.0 / cfg.widths[m] for m in names]
            set_geometry(pa.net[i], inv_w, even_spacing(centres, inv_w))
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

    # --- learned estimates -------------------------------------------------------------
    @property
    def n_estimates(self) -> int:
        return 3 * self.config.nodes + 5

    def estimates(self) -> np.ndarray:
        """Copy of the flat estimate vector [w1 (n), w2 (n), w3 (n), S1, S2, S3, P1, P2]."""
        st = self.records[0]
        s = st.rec[0]
        return np.concatenate([st.w.ravel(), [s["S1"], s["S2"], s["S3"], s["P1"], s["P2"]]])

    def set_estimates(self, values: np.ndarray) -> None:
        values = np.asarray(values, dtype=float)
        if values.shape != (self.n_estimates,):
            raise ValueError(f"estimate vector must have shape ({self.n_estimates},), got {values.shape}")
        st, n = self.records[0], self.config.nodes
        st.w[:] = values[: 3 * n].reshape(3, n)
        for name, v in zip(("S1", "S2", "S3", "P1", "P2"), values[3 * n :]):
            st.rec[0][name] = v

    def projected(self, est: np.ndarray) -> np.ndarray:
        """A copy of the estimate vector ``est`` with S and P clipped to the controller's bound and
        boxes (a continuous-time solver may overshoot one)."""
        est, e0, p = np.array(est, dtype=float), 3 * self.config.nodes, self.records[1].rec[0]
        for i in range(3):
            est[e0 + i] = min(est[e0 + i], p[f"S{i + 1}_hi"])
        est[e0 + 3] = min(max(est[e0 + 3], p["P1_lo"]), p["P1_hi"])
        est[e0 + 4] = min(max(est[e0 + 4], p["P2_lo"]), p["P2_hi"])
        return est

    def records_copy(self) -> tuple[AILCState, AILCParams]:
        """A copy of the kernel's records (the continuous loop's work space)."""
        st, pa = self.records
        return AILCState(*(a.copy() for a in st)), AILCParams(*(a.copy() for a in pa))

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
        s = self.records[0].rec[0]
        s["inv_delta"], s["first"] = 1.0 / self.delta(k), 1

    def set_state_bounds(self, max_abs_x) -> None:
        p = self.records[1].rec[0]
        bounds = (max_abs_x,) * 3 if np.ndim(max_abs_x) == 0 else max_abs_x
        p["x1_max"], p["x2_max"], p["x3_max"] = float(bounds[0]), float(bounds[1]), float(bounds[2])

    def kernel(self) -> Kernel:
        """(controller_step, state record, parameter record) for the trial loop."""
        from ailc.kernels.ailc import controller_step  # deferred (numba): when a trial flies

        return Kernel(controller_step, *self.records)

    def step(self, x, t: float, yr: float, yr_dot: float, trace_row: np.ndarray | None = None) -> float:
        """One sample: return u (rad) for measured x at time t (s) and update the estimates."""
        from ailc.kernels.ailc import controller_step  # deferred (numba)

        trace = np.zeros((1, len(TRACE_LABELS))) if trace_row is None else trace_row.reshape(1, -1)
        return controller_step(*self.records, np.asarray(x, dtype=float), t, yr, yr_dot, trace, 0)
