"""``pid``: a classical flight-path autopilot, a PI on gamma with a pitch-rate damper (a baseline,
no learning).

    u_lin[n] = u_ff[n] - (K_p (gamma - y_r) + K_i xi + K_q (q - q_r))[n]               (rad)
    u[n] = clip(u_lin[n], u_lo, u_hi),   xi[n+1] = xi[n] + dt (gamma - y_r)[n]  unless held

(xi in rad s). ``feedforward: model`` (the default) is the command path of a two-degree-of-freedom
autopilot: the reference's states through the model, alpha_r = y_r_dot/Lbar_a and q_r = y_r_dot +
alpha_r_dot (:func:`ailc.kernels.lqr.reference_states`, as the ``lqr``'s), and the elevator
they need, u_ff = (q_r_dot - M_alpha alpha_r - M_q q_r)/M_delta (the short period inverted, as
:func:`ailc.judging.advice.demand` does; q_r_dot the backward difference over one sample, 0 at a trial's
first sample); ``none``: u_ff = q_r = 0. The command is limited to the elevator's travel from
trim (u_lo, u_hi: ``controller.basis.u_range``; none: unlimited) and the integrator is *held* while u_lin is
beyond the travel and the error would drive it further (conditional integration: the
anti-windup). Unsaturated, the law is the linear state feedback u = -K (gamma - y_r,
alpha - alpha_r, q - q_r, xi) with K = (K_p, 0, K_q, K_i): :meth:`PID.linear_feedback`, which
the margins check on the plant's linearised closed loop. The integrator restarts at 0 with
every trial; nothing is carried from trial to trial.

The gains come from the design model (:mod:`ailc.controllers.linear_design`: the reduced model
linearised, sampled with a zero-order hold at dt) by a loop-shaping rule, applied to every key
not given:

1. the pitch-rate damper K_q brings the short period of the (alpha, q) pair (at constant gamma)
   to the damping ratio ``damping`` (default :data:`DAMPING`): the larger root of
   (Lbar_a - M_q + M_delta K)^2 = 4 zeta^2 (-M_alpha - Lbar_a M_q + Lbar_a M_delta K); when the
   pair is damped at least that well without it, K_q = 0; when no gain brings it that low (the
   damped pair is overdamped at every stabilising gain, as on the paper's unstable airframe),
   the gain of its least damping, K = (Lbar_a - M_q)/M_delta - 2 (-M_alpha - Lbar_a M_q) /
   (Lbar_a M_delta);
2. the PI's zero sits a factor :data:`ZERO_RATIO` below the crossover, K_i = K_p w_c /
   ZERO_RATIO (its discrete integrator is the forward-Euler sum above);
3. the crossover w_c (``crossover``, rad/s) is the highest at which the gamma loop (the PI on
   the damped, sampled airframe, L(z) = (K_p + K_i dt/(z - 1)) P_gamma(z)) keeps the phase
   margin ``phase_margin`` (default :data:`PHASE_MARGIN` deg), found by ``scipy.optimize.brentq``
   on the margin over (0, Nyquist); K_p makes |L(e^{j w_c dt})| = 1.

The design's loops are then measured, not assumed (:class:`PIDDesign`): the gamma loop's phase
margin at the crossover, and the gain margins of the loop broken at the elevator (every loop
closed but that one) as the gains on u at which the sampled closed loop's spectral radius
(:func:`~ailc.controllers.linear_design.linear_radius`, the margins' own check) crosses 1. The
numbers are scipy's (``brentq``), not python-control's: its ``stability_margins`` (0.10.2) was
tried and on this loop finds no gain margin where the sampled loop goes unstable at 211 x
(its phase crosses -180 deg at the Nyquist frequency itself), and its 'poly' method returns
spurious crossings; the rule is two closed forms and one root, which needs no further
dependency.

Scenario keys (``controller.*``): ``model`` (required), ``basis`` (the travel), ``feedforward``
(model | none), ``crossover`` (rad/s), ``phase_margin`` (deg), ``damping``, ``K_q`` (rad s/rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ailc.controllers.base import COMMON_TRACE, Controller, LinearFeedback
from ailc.controllers.linear_design import Basis, basis_spec, linear_radius, model_spec, state_space, zoh
from ailc.controllers.lqr import model_baseline
from ailc.core import schema
from ailc.core.errors import ScenarioError
from ailc.kernels.lqr_layout import (
    M_AR_PREV,
    M_FIRST,
    M_QR_PREV,
    M_X1,
    M_X3,
    M_XI,
    N_MEM_PID,
    N_PID,
    P_DT,
    P_FF_A,
    P_FF_Q,
    P_FF_QD,
    P_HI,
    P_INV_LA,
    P_KI,
    P_KP,
    P_KQ,
    P_LO,
)
from ailc.kernels.types import Kernel
from ailc.plants.facts import ModelParams

__all__ = [
    "PIDConfig",
    "PIDDesign",
    "PID",
    "design_pid",
    "damper_gain",
    "TRACE_LABELS",
    "DAMPING",
    "PHASE_MARGIN",
    "ZERO_RATIO",
]

#: the trace columns: COMMON_TRACE, z1, u, u_lin, u_ff (rad), q_r (rad/s), xi (rad s)
TRACE_LABELS = (*COMMON_TRACE, "z1", "u", "u_lin", "u_ff", "q_r", "xi")
#: the short period's damping ratio the pitch-rate damper aims at
DAMPING = 0.7
#: the gamma loop's phase margin the crossover is chosen for, deg
PHASE_MARGIN = 60.0
#: the PI's zero lies this factor below the crossover
ZERO_RATIO = 5.0


@dataclass(frozen=True)
class PIDConfig:
    """``pid`` settings (None: by the module's rule)."""

    model: ModelParams
    basis: Basis | None = None
    feedforward: bool = True
    crossover: float | None = None  # rad/s
    phase_margin: float = PHASE_MARGIN  # deg
    damping: float = DAMPING
    K_q: float | None = None  # rad s/rad


@dataclass(frozen=True)
class PIDDesign:
    """The gains in force (K_p rad/rad, K_i 1/s, K_q rad s/rad), the crossover w_c (rad/s), how
    each was set (``rules``), and the loops' numbers: the gamma loop's phase margin at w_c (deg),
    the gain margins of the loop broken at the elevator (factors below and above 1; None: none),
    the short period's damping with the damper, the travel (rad)."""

    K_p: float
    K_i: float
    K_q: float
    crossover: float
    rules: dict
    phase_margin: float
    gain_margin_down: float | None
    gain_margin_up: float | None
    damped_zeta: float | None
    u_range: tuple[float, float]

    def to_json(self) -> dict:
        return {
            "K_p": self.K_p,
            "K_i": self.K_i,
            "K_q": self.K_q,
            "crossover_rad_s": self.crossover,
            "rules": dict(self.rules),
            "phase_margin_deg": self.phase_margin,
            "gain_margin_down": self.gain_margin_down,
            "gain_margin_up": self.gain_margin_up,
            "damped_zeta": self.damped_zeta,
            "u_range": list(self.u_range),
        }


def damper_gain(model: ModelParams, zeta: float) -> tuple[float, str]:
    """K_q (rad s/rad) of rule 1 (module docstring) and the case that set it."""
    a, mq, ma, md = model.Lbar_a, model.M_q, model.M_alpha, model.M_delta
    b = -ma - a * mq  # the pair's stiffness without the damper, 1/s^2
    if b > 0 and (a - mq) >= 2 * zeta * math.sqrt(b):
        return 0.0, f"0: the short period is damped at least {zeta:g} without it"
    # (a - mq + md K)^2 - 4 zeta^2 (b + a md K) = 0, a quadratic in K
    qa, qb, qc = md * md, 2 * (a - mq) * md - 4 * zeta**2 * a * md, (a - mq) ** 2 - 4 * zeta**2 * b
    disc = qb * qb - 4 * qa * qc
    if disc >= 0:
        k = (-qb + math.sqrt(disc)) / (2 * qa)
        if k > 0 and b + a * md * k > 0:
            return k, f"the short period's damping brought to {zeta:g}"
    k = (a - mq) / md - 2 * b / (a * md)
    return max(k, 0.0), (
        f"the least damping the pair reaches (it stays above {zeta:g} at every stabilising gain)"
    )


#: a sampled single-input plant (Ad, Bd, C)
_Sampled = tuple[np.ndarray, np.ndarray, np.ndarray]


def _damped(model: ModelParams, dt: float, k_q: float) -> _Sampled:
    """The sampled airframe with the damper closed: (Ad', Bd, C) from the elevator command."""
    A, B, C = state_space(model)
    Ad, Bd = zoh(A, B, dt)
    return Ad - Bd @ np.array([[0.0, 0.0, k_q]]), Bd, C


def _response(Ad, Bd, C, w: float, dt: float) -> complex:
    z = np.exp(1j * w * dt)
    return complex((C @ np.linalg.solve(z * np.eye(Ad.shape[0]) - Ad, Bd))[0, 0])


def _pi_shape(w: float, wc: float, dt: float) -> complex:
    """(K_p + K_i dt/(z - 1)) / K_p at frequency w with the zero of rule 2 (K_i = K_p wc/ZERO_RATIO)."""
    return 1.0 + (wc / ZERO_RATIO) * dt / (np.exp(1j * w * dt) - 1.0)


def _phase(wc: float, plant: _Sampled, dt: float) -> float:
    """The gamma loop's phase (deg, wrapped to (-180, 180]) at its crossover wc (K_p chosen so)."""
    return math.degrees(np.angle(_pi_shape(wc, wc, dt) * _response(*plant, wc, dt)))


def _crossover(plant: _Sampled, dt: float, target: float, path: str) -> float:
    """Rule 3: the highest w_c in (0, Nyquist) with a phase margin >= ``target`` deg (the phase
    unwrapped along a log grid from 1e-4 rad/s, then the crossing refined by brentq)."""
    import scipy.optimize  # deferred (scipy): reading a scenario needs none

    grid = np.logspace(-4, math.log10(0.95 * math.pi / dt), 600)
    raw = np.array([_phase(w, plant, dt) for w in grid])
    pm = 180.0 + np.degrees(np.unwrap(np.radians(raw)))
    ok = np.nonzero(pm >= target)[0]
    if not ok.size:
        raise ScenarioError(
            f"{path}.phase_margin",
            f"no crossover up to the Nyquist frequency keeps "
            f"{target:g} deg (at most {pm.max():.3g} deg, at "
            f"{grid[int(np.argmax(pm))]:.3g} rad/s)",
        )
    i = int(ok[-1])
    if i == len(grid) - 1:
        return float(grid[i])
    shift = pm[i] - 180.0 - raw[i]  # the whole turns the unwrapping added at grid[i]

    def margin(w):  # continuous within the cell [grid[i], grid[i + 1]]
        d = (_phase(w, plant, dt) - raw[i] + 180.0) % 360.0 - 180.0
        return 180.0 + raw[i] + d + shift - target

    return float(scipy.optimize.brentq(margin, grid[i], grid[i + 1], xtol=1e-12))


def phase_margin(wc: float, plant: _Sampled, dt: float) -> float:
    """The gamma loop's phase margin (deg) with its crossover at wc (K_p chosen so, the PI's zero at
    wc/ZERO_RATIO): 180 deg + its phase, unwrapped along a log grid from 1e-4 rad/s."""
    grid = np.logspace(-4, math.log10(wc), 400)
    return float(180.0 + np.degrees(np.unwrap(np.radians([_phase(w, plant, dt) for w in grid])))[-1])


def gain_margins(model: ModelParams, fb: LinearFeedback, dt: float) -> tuple[float | None, float | None]:
    """The gain margins of the loop broken at the elevator (factors below and above 1; None: none
    within 1e-3..1e3): where the spectral radius of the sampled closed loop with that gain on u
    (:func:`~ailc.controllers.linear_design.linear_radius`) crosses 1, refined by brentq in log g."""
    import scipy.optimize  # deferred (scipy)

    if not linear_radius(model, fb, dt, 0, 1.0) < 1.0:
        return None, None
    f = lambda lg: linear_radius(model, fb, dt, 0, 10.0**lg) - 1.0  # noqa: E731
    grid = np.linspace(-3.0, 3.0, 121)
    vals = np.array([f(x) for x in grid])
    i1 = int(np.searchsorted(grid, 0.0))
    up = next((i for i in range(i1, len(grid)) if vals[i] >= 0), None)
    down = next((i for i in range(i1 - 1, -1, -1) if vals[i] >= 0), None)
    g_up = None if up is None else 10.0 ** scipy.optimize.brentq(f, grid[up - 1], grid[up], xtol=1e-10)
    g_dn = None if down is None else 10.0 ** scipy.optimize.brentq(f, grid[down], grid[down + 1], xtol=1e-10)
    return g_dn, g_up


def design_pid(cfg: PIDConfig, dt: float, path: str = "controller") -> PIDDesign:
    """The gains of ``cfg`` at sample period ``dt`` (s), given or by the rule, and their margins."""
    rules = {}
    if cfg.K_q is None:
        k_q, rules["K_q"] = damper_gain(cfg.model, cfg.damping)
    else:
        k_q, rules["K_q"] = cfg.K_q, "given"
    plant = _damped(cfg.model, dt, k_q)
    nyquist = math.pi / dt
    if cfg.crossover is None:
        wc = _crossover(plant, dt, cfg.phase_margin, path)
        rules["crossover"] = f"the highest with a phase margin of {cfg.phase_margin:g} deg"
    elif cfg.crossover >= nyquist:
        raise ScenarioError(
            f"{path}.crossover",
            f"must be below the Nyquist frequency {nyquist:.4g} rad/s (dt = {dt:g} s), got {cfg.crossover:g}",
        )
    else:
        wc, rules["crossover"] = cfg.crossover, "given"
    k_p = 1.0 / abs(_pi_shape(wc, wc, dt) * _response(*plant, wc, dt))
    k_i = k_p * wc / ZERO_RATIO
    rules["K_p"] = "|L| = 1 at the crossover"
    rules["K_i"] = f"K_p w_c / {ZERO_RATIO:g}: the PI's zero a factor {ZERO_RATIO:g} below the crossover"
    down, up = gain_margins(cfg.model, LinearFeedback(np.array([k_p, 0.0, k_q, k_i]), True), dt)
    wn, zeta = ModelParams(
        **{**cfg.model.as_dict(), "M_q": cfg.model.M_q - cfg.model.M_delta * k_q}
    ).short_period()
    lo, hi = cfg.basis.u_range if cfg.basis is not None and cfg.basis.u_range else (-math.inf, math.inf)
    return PIDDesign(
        float(k_p),
        float(k_i),
        float(k_q),
        float(wc),
        rules,
        phase_margin(wc, plant, dt),
        down,
        up,
        zeta,
        (float(lo), float(hi)),
    )


class PID(Controller):
    """The classical autopilot (module docstring); ``design`` holds its gains and margins."""

    kind = "pid"
    trace_labels = TRACE_LABELS
    trial_columns = ()
    summary_columns = ()

    def __init__(self, config: PIDConfig, dt: float, path: str = "controller"):
        self.config, self.dt = config, float(dt)
        self.design = d = design_pid(config, self.dt, path)
        self.gains = np.zeros(N_PID)
        self.gains[[P_KP, P_KQ, P_KI, P_DT, P_LO, P_HI]] = d.K_p, d.K_q, d.K_i, self.dt, *d.u_range
        m = config.model
        if config.feedforward:
            self.gains[[P_INV_LA, P_FF_QD, P_FF_A, P_FF_Q]] = (
                1.0 / m.Lbar_a,
                1.0 / m.M_delta,
                -m.M_alpha / m.M_delta,
                -m.M_q / m.M_delta,
            )
        self.mem = np.zeros(N_MEM_PID)
        self.mem[M_X1 : M_X3 + 1] = np.inf

    @classmethod
    def config_schema(cls):
        spec = {
            "model": model_spec,
            "basis": basis_spec,
            "feedforward": schema.choice(("model", "none")),
            "crossover": schema.positive,
            "phase_margin": schema.bounded(gt=0, le=90),
            "damping": schema.positive,
            "K_q": schema.non_negative,
        }
        return schema.fields(spec, required=("model",))

    @classmethod
    def config_from(cls, validated: dict, T: float) -> PIDConfig:
        v = validated
        return PIDConfig(
            model=ModelParams.from_mapping(v["model"]),
            basis=Basis.from_mapping(v["basis"]) if v.get("basis") else None,
            feedforward=v.get("feedforward", "model") == "model",
            crossover=v.get("crossover"),
            phase_margin=v.get("phase_margin", PHASE_MARGIN),
            damping=v.get("damping", DAMPING),
            K_q=v.get("K_q"),
        )

    @classmethod
    def choices(cls, config: PIDConfig) -> list[tuple[str, str]]:
        c = config
        given = lambda v, unit: "by the rule" if v is None else f"{v:g} {unit}"  # noqa: E731
        travel = (
            f"[{c.basis.u_range[0]:.4g}, {c.basis.u_range[1]:.4g}] rad from trim (the basis)"
            if c.basis is not None and c.basis.u_range
            else "none (unlimited)"
        )
        return [
            ("design model (linearised reduced model at gamma = 0)", c.model.summary()),
            (
                "law",
                "u = u_ff - (K_p (gamma - y_r) + K_i xi + K_q (q - q_r)), clipped to the travel; "
                "xi held "
                "while clipped and the error would drive it further",
            ),
            (f"pitch-rate damper K_q (rule: short-period damping {c.damping:g})", given(c.K_q, "rad s/rad")),
            (
                f"crossover (rule: the highest with a {c.phase_margin:g} deg phase margin)",
                given(c.crossover, "rad/s"),
            ),
            (f"K_i (rule: the PI's zero {ZERO_RATIO:g} x below the crossover)", "by the rule"),
            ("elevator travel", travel),
            (
                "reference feed-forward",
                "u_ff = (q_r_dot - M_alpha alpha_r - M_q q_r)/M_delta, q_r = "
                "y_r_dot + alpha_r_dot, alpha_r = y_r_dot/Lbar_a"
                if c.feedforward
                else "none (q damped to 0)",
            ),
        ]

    @classmethod
    def baseline_section(cls, own_type: str, own_section: dict, model: ModelParams, basis: Basis) -> dict:
        """Its defaults, designed on the plant's reduced model, limited to the basis's travel."""
        return model_baseline(cls.kind, model, basis)

    def design_json(self) -> dict:
        b = self.config.basis
        return {**self.design.to_json(), "basis": b.as_dict() if b is not None else None}

    def linear_feedback(self) -> LinearFeedback:
        """The unsaturated law: K = (K_p, 0, K_q, K_i) on (gamma - y_r, alpha - alpha_r, q - q_r, xi)."""
        d = self.design
        return LinearFeedback(np.array([d.K_p, 0.0, d.K_q, d.K_i]), True)

    def kernel(self) -> Kernel:
        from ailc.kernels.pid import pid_step  # deferred (numba): when a trial flies

        return Kernel(pid_step, self.mem, self.gains)

    def set_state_bounds(self, max_abs_x) -> None:
        self.mem[M_X1 : M_X3 + 1] = max_abs_x

    def begin_trial(self, k: int) -> None:
        """Trial k: the integrator and the feed-forward's difference restart."""
        self.mem[M_XI] = self.mem[M_AR_PREV] = self.mem[M_QR_PREV] = 0.0
        self.mem[M_FIRST] = 1.0

    def state(self) -> np.ndarray:
        """Nothing is learned: an empty array."""
        return np.zeros(0)

    def load_state(self, state: np.ndarray) -> None:
        if np.asarray(state).size:
            raise ValueError(f"a pid controller has no learned state, got {np.asarray(state).shape}")

    def trial_metrics(self) -> dict:
        return {}
