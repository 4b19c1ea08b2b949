"""``pd_ilc``: a classical PD-type iterative learning controller (Arimoto) on a stabilising
feedback law (a baseline).

    u_k[n] = u_fb[n] + u_ff,k[n]                                                     (rad)
    u_ff,k+1 = Q(u_ff,k + L_p e_k[n + lead] + L_d e_dot_k[n + lead]),  e = y_r - gamma  (rad)

u_fb is the LQR state feedback of :mod:`ailc.controllers.lqr` *without* its integrator (the
learned feed-forward takes the integrator's place; with one, the closed loop's gain from
u_ff to gamma would be 0 at DC, and |1 - L P| = 1 there). e_dot is ``numpy.gradient`` of e
(central differences, s^-1); beyond the trial's end e is held at its last value. Q is a
zero-phase low-pass: ``scipy.signal.filtfilt`` of a 2nd-order Butterworth
(``scipy.signal.butter``) of cutoff ``q_cutoff`` (Hz), so |Q| is the Butterworth's squared.

Monotonic convergence (Bristow, Tharayil, Alleyne 2006): on the discretised closed loop
P(z) = C (zI - A_cl)^-1 B_d (u_ff -> gamma), the trial-to-trial map of the feed-forward is
Q(1 - L P); it contracts in l2 when

    rho = max over w in (0, pi/dt] of |Q(e^{jw dt})| |1 - L(e^{jw dt}) P(e^{jw dt})| < 1,

with L(z) = (L_p + L_d (z - 1/z)/(2 dt)) z^lead. :class:`ILCDesign` evaluates rho on a
log-spaced grid of 4000 frequencies from 1e-3 rad/s to Nyquist; P is evaluated directly
(``scipy.linalg.solve`` per frequency; the transfer-function route of
``scipy.signal.dfreqresp`` is badly conditioned at kHz rates).

Default gains from the model (the rule, applied to every key not given):

- lead = the closed loop's low-frequency group delay in samples, round(-arg P(e^{jw dt}) /
  (w dt)) at w = 1e-3 rad/s (it aligns the phase of L P at low frequencies);
- L_p = 0.5 / P(1) (half the inverse DC gain: |1 - L P| = 0.5 at DC), L_d = 0;
- q_cutoff = the highest cutoff of a log grid (0.01 Hz to 0.45/dt) for which rho <= 0.9.

Scenario keys (``controller.*``): ``model`` (required), ``basis``, ``weights`` {gamma, alpha,
q, u}, ``feedforward`` (model | none) of the feedback (as ``lqr``: each weight not given by
Bryson's rule on the basis), ``learning_gain_p`` (rad/rad),
``learning_gain_d`` (rad s/rad), ``lead`` (samples), ``q_cutoff`` (Hz).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ailc.controllers.base import COMMON_TRACE, Controller, LinearFeedback
from ailc.controllers.linear_design import Basis, Design, Weights, design_lqr
from ailc.controllers.lqr import (
    common_config,
    common_spec,
    design_choices,
    design_weights_json,
    feedback_gains,
    model_baseline,
)
from ailc.core import schema
from ailc.core.errors import ScenarioError
from ailc.core.findings import rule
from ailc.core.progress import phase
from ailc.kernels.lqr_layout import M_FIRST, M_X1, M_X3, N_MEM, PDILCParams
from ailc.kernels.types import Kernel
from ailc.plants.facts import ModelParams

__all__ = ["PDILCConfig", "PDILC", "ILCDesign", "design_ilc", "TRACE_LABELS", "RHO_TARGET"]

#: the trace columns: COMMON_TRACE, z1, u, u_fb, u_ff (rad), alpha_r (rad), q_r (rad/s)
TRACE_LABELS = (*COMMON_TRACE, "z1", "u", "u_fb", "u_ff", "alpha_r", "q_r")
#: the contraction the default Q cutoff is chosen for (rho <= RHO_TARGET)
RHO_TARGET = 0.9
#: the Q filter's Butterworth order (filtfilt doubles it)
Q_ORDER = 2


@dataclass(frozen=True)
class PDILCConfig:
    """``pd_ilc`` settings (None: from the model by the module's rule); T: trial length, s."""

    model: ModelParams
    T: float
    weights: Weights = field(default_factory=Weights)
    feedforward: bool = True
    basis: Basis | None = None
    weight_rules: dict = field(default_factory=dict, compare=False)
    learning_gain_p: float | None = None
    learning_gain_d: float | None = None
    lead: int | None = None
    q_cutoff: float | None = None


@dataclass(frozen=True)
class ILCDesign:
    """The learning law in force and its convergence check (units as the keys')."""

    feedback: Design
    dc_gain: float  # P(1), rad of gamma per rad of u_ff
    group_delay: float  # s, at 1e-3 rad/s
    lead: int
    learning_gain_p: float
    learning_gain_d: float
    q_cutoff: float  # Hz
    b: np.ndarray
    a: np.ndarray
    rho: float  # max |Q (1 - L P)| over the grid
    rho_frequency: float  # rad/s where it is reached
    band: float  # rad/s: the lowest frequency with |1 - L P| >= 1 (Nyquist if none)
    defaults: tuple  # the keys set by the rule

    @property
    def holds(self) -> bool:
        return self.rho < 1.0

    def to_json(self) -> dict:
        return {
            "feedback": self.feedback.to_json(),
            "dc_gain": self.dc_gain,
            "group_delay_s": self.group_delay,
            "lead_samples": self.lead,
            "learning_gain_p": self.learning_gain_p,
            "learning_gain_d": self.learning_gain_d,
            "q_cutoff_hz": self.q_cutoff,
            "rho": self.rho,
            "rho_at_rad_s": self.rho_frequency,
            "band_rad_s": self.band,
            "condition_holds": self.holds,
            "from_rule": list(self.defaults),
        }


def closed_loop_response(fb: Design, theta: np.ndarray) -> np.ndarray:
    """P(e^{j theta}) (theta: rad per sample) of the closed loop u_ff -> gamma."""
    import scipy.linalg  # deferred (scipy, here and below): ailc schema and list need none

    eye = np.eye(fb.A_cl.shape[0])
    return np.array(
        [(fb.C @ scipy.linalg.solve(np.exp(1j * th) * eye - fb.A_cl, fb.Bd))[0, 0] for th in theta]
    )


def _rho(theta, one_minus_lp, cutoff, dt):
    import scipy.signal  # deferred (scipy)

    b, a = scipy.signal.butter(Q_ORDER, cutoff, fs=1.0 / dt)
    _, h = scipy.signal.freqz(b, a, worN=theta)
    r = np.abs(h) ** 2 * np.abs(one_minus_lp)
    i = int(np.argmax(r))
    return float(r[i]), i, b, a


def design_ilc(cfg: PDILCConfig, dt: float, path: str = "controller") -> ILCDesign:
    """The feedback, the learning gains (given or by the rule) and the convergence check."""
    import scipy.linalg  # deferred (scipy)

    phase("designing the PD-type ILC on the reduced model (its Q filter by the convergence rule)")
    fb = design_lqr(cfg.model, dt, cfg.weights, integral=False, path=path)
    n_samples = int(round(cfg.T / dt))
    theta = np.logspace(np.log10(1e-3 * dt), np.log10(np.pi), 4000)
    p = closed_loop_response(fb, theta)
    dc = float((fb.C @ scipy.linalg.solve(np.eye(3) - fb.A_cl, fb.Bd))[0, 0])
    tau = float(-np.angle(p[0] / dc) / (theta[0] / dt))
    defaults: list[str] = []
    lead = cfg.lead
    if lead is None:
        lead, defaults = int(min(max(round(tau / dt), 0), n_samples - 1)), defaults + ["lead"]
    elif lead >= n_samples:
        raise ScenarioError(f"{path}.lead", f"must be < the samples per trial ({n_samples}), got {lead}")
    lp = cfg.learning_gain_p
    if lp is None:
        lp, defaults = 0.5 / dc, defaults + ["learning_gain_p"]
    ld = cfg.learning_gain_d
    if ld is None:
        ld, defaults = 0.0, defaults + ["learning_gain_d"]
    L = (lp + ld * 1j * np.sin(theta) / dt) * np.exp(1j * theta * lead)
    one = 1.0 - L * p
    above = np.nonzero(np.abs(one) >= 1.0)[0]
    band = float(theta[above[0]] / dt) if above.size else float(np.pi / dt)
    nyquist = 0.5 / dt
    if cfg.q_cutoff is None:
        grid = np.logspace(-2, np.log10(0.45 / dt), 200)
        fits = [fc for fc in grid if _rho(theta, one, fc, dt)[0] <= RHO_TARGET]
        cutoff, defaults = (fits[-1] if fits else grid[0]), defaults + ["q_cutoff"]
    elif cfg.q_cutoff >= nyquist:
        raise ScenarioError(
            f"{path}.q_cutoff",
            f"must be below the Nyquist frequency {nyquist:g} Hz (dt = {dt:g} s), got {cfg.q_cutoff:g}",
        )
    else:
        cutoff = cfg.q_cutoff
    rho, i, b, a = _rho(theta, one, cutoff, dt)
    return ILCDesign(
        fb,
        dc,
        tau,
        int(lead),
        float(lp),
        float(ld),
        float(cutoff),
        b,
        a,
        rho,
        float(theta[i] / dt),
        band,
        tuple(defaults),
    )


@rule(
    "ilc_condition",
    "yes when the ILC's monotonic-convergence condition max |Q (1 - L P)| < 1 holds on "
    "the "
    "design model, else no",
)
def _ilc_condition(n: dict) -> str:
    return "yes" if n["ilc_rho"] < 1.0 else "no"


class PDILC(Controller):
    """The PD-type ILC (module docstring); ``ilc`` holds its design, ``u_ff`` the feed-forward."""

    kind = "pd_ilc"
    trace_labels = TRACE_LABELS
    trial_columns = ("uff_rms", "uff_change", "ilc_rho")
    summary_columns = ("uff_rms", "uff_change")

    def __init__(self, config: PDILCConfig, dt: float, path: str = "controller"):
        self.config, self.dt = config, float(dt)
        self.ilc = design_ilc(config, self.dt, path)
        self.gains = feedback_gains(self.ilc.feedback, config.model, config.feedforward, self.dt)
        self.n_samples = int(round(config.T / self.dt))
        self.u_ff = np.zeros(self.n_samples)
        self.mem = np.zeros(N_MEM)
        self.mem[M_X1 : M_X3 + 1] = np.inf
        self.k, self._change = 0, 0.0

    @classmethod
    def config_schema(cls):
        spec = {
            **common_spec(False),
            "learning_gain_p": schema.number,
            "learning_gain_d": schema.number,
            "lead": schema.whole(ge=0),
            "q_cutoff": schema.positive,
        }
        return schema.fields(spec, required=("model",))

    @classmethod
    def config_from(cls, validated: dict, T: float) -> PDILCConfig:
        v = validated
        return PDILCConfig(
            **common_config(v, False),
            T=float(T),
            learning_gain_p=v.get("learning_gain_p"),
            learning_gain_d=v.get("learning_gain_d"),
            lead=v.get("lead"),
            q_cutoff=v.get("q_cutoff"),
        )

    @classmethod
    def choices(cls, config: PDILCConfig) -> list[tuple[str, str]]:
        c = config
        given = lambda v, unit: "by the rule" if v is None else f"{v:g} {unit}"  # noqa: E731
        return [
            *design_choices(c.model, c.weights, c.weight_rules, c.feedforward, False),
            ("ILC law", "u_ff,k+1 = Q(u_ff,k + L_p e_k(t + lead) + L_d e_k_dot(t + lead)), e = y_r - gamma"),
            ("L_p (rule: 0.5 / closed-loop DC gain)", given(c.learning_gain_p, "rad/rad")),
            ("L_d (rule: 0)", given(c.learning_gain_d, "rad s/rad")),
            ("lead (rule: the closed loop's group delay)", given(c.lead, "samples")),
            (
                f"Q filter (filtfilt of a Butterworth of order {Q_ORDER}; rule: highest cutoff with "
                f"rho <= {RHO_TARGET})",
                given(c.q_cutoff, "Hz"),
            ),
        ]

    @classmethod
    def baseline_section(cls, own_type: str, own_section: dict, model: ModelParams, basis: Basis) -> dict:
        """Its defaults, designed on the plant's reduced model from the basis."""
        return model_baseline(cls.kind, model, basis)

    def design_json(self) -> dict:
        c = self.config
        return {**self.ilc.to_json(), **design_weights_json(c.weights, c.weight_rules, c.basis, False)}

    def linear_feedback(self) -> LinearFeedback:
        """The feedback part (the ILC's feed-forward enters as an input, not a loop gain)."""
        return LinearFeedback(self.ilc.feedback.K[0].copy(), self.ilc.feedback.integral)

    @classmethod
    def findings(cls, rows, config, model, bounds) -> list:
        rho = float(rows[0]["ilc_rho"])
        return [
            _ilc_condition.judge(
                {"ilc_rho": rho},
                lambda v: (
                    f"PD-ILC monotonic-convergence condition on the design model: max |Q (1 - L P)| = "
                    f"{rho:.3g} ({'< 1, holds' if v == 'yes' else '>= 1, violated'})."
                ),
            )
        ]

    def kernel(self) -> Kernel:
        from ailc.kernels.pd_ilc import pd_ilc_step  # deferred (numba): when a trial flies

        return Kernel(pd_ilc_step, self.mem, PDILCParams(self.gains, self.u_ff))

    def set_state_bounds(self, max_abs_x) -> None:
        self.mem[M_X1 : M_X3 + 1] = max_abs_x

    def begin_trial(self, k: int) -> None:
        """Trial k: flies u_ff,k (learned after trial k - 1); the feedback's memory restarts."""
        self.k = k
        self.mem[:M_FIRST] = 0.0
        self.mem[M_FIRST] = 1.0

    def end_trial(self, k: int, trace: np.ndarray) -> None:
        """The learning update from trial k's error (only after a complete, finite trial)."""
        import scipy.signal  # deferred (scipy)

        z1 = trace[:, self.trace_labels.index("z1")]
        if len(z1) != self.n_samples or not np.all(np.isfinite(z1)):
            self._change = 0.0
            return
        d = self.ilc
        e = -z1
        de = np.gradient(e, self.dt)
        ahead = lambda s: np.concatenate([s[d.lead :], np.full(d.lead, s[-1])])  # noqa: E731
        new = scipy.signal.filtfilt(
            d.b, d.a, self.u_ff + d.learning_gain_p * ahead(e) + d.learning_gain_d * ahead(de)
        )
        self._change = float(np.sqrt(np.mean((new - self.u_ff) ** 2)))
        self.u_ff[:] = new

    def state(self) -> np.ndarray:
        """The feed-forward u_ff (rad) the next trial flies, (N,)."""
        return self.u_ff.copy()

    def load_state(self, state: np.ndarray) -> None:
        state = np.asarray(state, dtype=float)
        if state.shape != self.u_ff.shape:
            raise ValueError(f"pd_ilc state must have shape {self.u_ff.shape}, got {state.shape}")
        self.u_ff[:] = state

    def trial_metrics(self) -> dict:
        """uff_rms: rms of the next trial's u_ff (rad); uff_change: rms of the last update (rad);
        ilc_rho: the convergence condition's max |Q (1 - L P)|."""
        return {
            "uff_rms": float(np.sqrt(np.mean(self.u_ff**2))),
            "uff_change": self._change,
            "ilc_rho": self.ilc.rho,
        }
