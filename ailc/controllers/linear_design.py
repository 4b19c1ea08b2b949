"""The linear design model the baselines are built on, and its LQR state feedback.

The reduced model (eq. 2, :mod:`ailc.plants.reduced`) linearised at gamma = 0 with the
constant terms dropped (an integrator or a learned feed-forward takes them up), in states
x = (gamma, alpha, q) (rad, rad, rad/s) and input u (rad, nose-up)::

    gamma_dot = Lbar_a alpha
    alpha_dot = -Lbar_a alpha + q
    q_dot     = M_alpha alpha + M_q q + M_delta u

(the g/VT sin(gamma) term vanishes at gamma = 0). It is discretised for the held sample
(zero-order hold: :func:`zoh`, as ``scipy.signal.cont2discrete`` computes it) and the LQR
gain is the stabilising solution of the discrete Riccati equation
(``scipy.linalg.solve_discrete_are``), optionally with the integral of the tracking error
gamma - y_r (rad s) as a fourth state, advanced by forward Euler, xi[n+1] = xi[n] + dt
(gamma[n] - y_r[n]).

The reference feed-forward (``feedforward: model``; compiled in
:func:`ailc.kernels.lqr.reference_states`) regulates x - x_r with the model's
quasi-steady reference states alpha_r = y_r_dot / Lbar_a (from gamma_dot = Lbar_a alpha) and
q_r = y_r_dot + alpha_r_dot (from gamma_dot + alpha_dot = q), alpha_r_dot by the backward
difference over one sample (0 at a trial's first sample).

The default weights follow Bryson's rule, each 1/(largest acceptable value)^2, with the values
drawn from the plant's and the reference's facts (:class:`Basis`, ``controller.basis``, which
``ailc baselines`` writes from the plant; :func:`design_weights`, each rule stated beside its
value in the report):

- u: u_max = the elevator's travel from trim on its shorter side (the plant's u range); a plant
  without one: :data:`U_ASK_FACTOR` x the half-span of the u_r the reference asks;
- gamma - y_r: :data:`GAMMA_TOLERANCE` x the reference's peak deviation from its offset;
- its integral: that tolerance x the reference's time scale (peak deviation / peak rate:
  1/omega for a sine);
- alpha - alpha_r and q - q_r: the half-spans of alpha_r and q_r the reference asks through the
  model (:func:`ailc.judging.advice.demand`).

Without a basis (a section written by hand) the weights default to 1 mrad, 1 mrad s and 1 rad
with alpha and q unweighted (too stiff for a real airframe: give the basis or the weights).
A weight given in ``controller.weights`` replaces its rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ailc.controllers.base import LinearFeedback
from ailc.core import schema
from ailc.core.errors import ScenarioError
from ailc.plants.facts import PARAM_NAMES, ModelParams

__all__ = [
    "Weights",
    "Design",
    "design_lqr",
    "state_space",
    "zoh",
    "model_spec",
    "weights_spec",
    "DESIGN_PARAMS",
    "linear_radius",
    "Basis",
    "basis_spec",
    "design_weights",
    "GAMMA_TOLERANCE",
    "U_ASK_FACTOR",
]

#: the model parameters the linear design uses (the others are accepted and ignored)
DESIGN_PARAMS = ("Lbar_a", "M_alpha", "M_q", "M_delta")
#: Bryson's largest acceptable tracking error, as a fraction of the reference's peak deviation
GAMMA_TOLERANCE = 0.1
#: u_max on a plant without an elevator travel, as a multiple of the half-span of the u_r asked
U_ASK_FACTOR = 10.0


@dataclass(frozen=True)
class Weights:
    """LQR weights: on gamma - y_r (1/rad^2), alpha - alpha_r (1/rad^2), q - q_r (s^2/rad^2),
    the integral of gamma - y_r (1/(rad s)^2; unused without integral action) and u (1/rad^2)."""

    gamma: float = 1e6
    alpha: float = 0.0
    q: float = 0.0
    integral: float = 1e6
    u: float = 1.0


@dataclass(frozen=True)
class Basis:
    """The facts a default design is drawn from (``controller.basis``): ``gamma`` (rad) the
    reference's peak deviation from its offset; ``time`` (s) its time scale, peak deviation /
    peak |y_r_dot|; ``alpha`` (rad) and ``q`` (rad/s) the half-spans of the alpha_r and q_r it
    asks through the model, ``u_ask`` (rad) that of u_r (:func:`ailc.judging.advice.demand`);
    ``u_range`` (rad) the elevator's travel from trim, (nose-down < 0, nose-up > 0), None when
    the plant has none."""

    gamma: float
    time: float
    alpha: float
    q: float
    u_ask: float
    u_range: tuple[float, float] | None = None

    @classmethod
    def from_mapping(cls, d: dict) -> "Basis":
        r = d.get("u_range")
        gamma, time, alpha, q, u_ask = (float(d[k]) for k in ("gamma", "time", "alpha", "q", "u_ask"))
        return cls(gamma, time, alpha, q, u_ask, (float(r[0]), float(r[1])) if r is not None else None)

    def as_dict(self) -> dict:
        out: dict[str, float | list[float]] = {
            k: float(getattr(self, k)) for k in ("gamma", "time", "alpha", "q", "u_ask")
        }
        if self.u_range is not None:
            out["u_range"] = [float(self.u_range[0]), float(self.u_range[1])]
        return out

    def u_max(self) -> tuple[float, str]:
        """Bryson's largest acceptable |u| (rad) and its rule in words."""
        if self.u_range is not None:
            return min(-self.u_range[0], self.u_range[1]), (
                f"the elevator's travel from trim on its shorter side, min({-self.u_range[0]:.4g}, "
                f"{self.u_range[1]:.4g}) rad"
            )
        return U_ASK_FACTOR * self.u_ask, (
            f"no elevator travel: {U_ASK_FACTOR:g} x the half-span of the u_r "
            f"the reference asks ({self.u_ask:.4g} rad)"
        )


def design_weights(given: dict, basis: Basis | None, integral: bool) -> tuple[Weights, dict[str, str]]:
    """The LQR weights in force (module docstring): those ``given`` (``controller.weights``), the
    others by Bryson's rule on ``basis``; and for each weight, how it was set, in words."""
    if basis is None:
        rules = {
            k: "given"
            if k in given
            else "no basis: Bryson's rule at 1 mrad, 1 mrad s, 1 rad; alpha, q unweighted"
            for k in _WEIGHT_NAMES
        }
        return Weights(**given), rules
    tol = GAMMA_TOLERANCE * basis.gamma
    u_max, u_rule = basis.u_max()
    scale = {
        "gamma": (tol, f"{GAMMA_TOLERANCE:g} x the reference's peak deviation {basis.gamma:.4g} rad"),
        "integral": (
            tol * basis.time,
            f"the gamma tolerance {tol:.4g} rad x the reference's time scale {basis.time:.4g} s",
        ),
        "alpha": (basis.alpha, "the half-span of the alpha_r the reference asks"),
        "q": (basis.q, "the half-span of the q_r the reference asks"),
        "u": (u_max, u_rule),
    }
    values, rules = {}, {}
    for k in _WEIGHT_NAMES:
        if k == "integral" and not integral:
            continue
        if k in given:
            values[k], rules[k] = given[k], "given"
        else:
            x, why = scale[k]
            values[k], rules[k] = 1.0 / x**2, f"Bryson: 1/x^2, x = {x:.4g} = {why}"
    return Weights(**values), rules


_WEIGHT_NAMES = ("gamma", "alpha", "q", "integral", "u")


@dataclass(frozen=True)
class Design:
    """An LQR design: gain K (u = -K e, e = (gamma - y_r, alpha - alpha_r, q - q_r[, xi])),
    the discretised model (Ad, Bd, C) without the integrator, the augmented closed-loop
    matrix and its eigenvalues (|lambda| < 1: stable), the Riccati solution X, dt (s)."""

    K: np.ndarray
    Ad: np.ndarray
    Bd: np.ndarray
    C: np.ndarray
    A_cl: np.ndarray
    eigenvalues: np.ndarray
    X: np.ndarray
    integral: bool
    dt: float

    @property
    def stable(self) -> bool:
        return bool(np.max(np.abs(self.eigenvalues)) < 1.0)

    def to_json(self) -> dict:
        return {
            "K": self.K.tolist(),
            "integral": self.integral,
            "closed_loop_max_abs_eigenvalue": float(np.max(np.abs(self.eigenvalues))),
            "closed_loop_decay_rates_1_s": sorted(
                float(v) for v in -np.log(np.abs(self.eigenvalues)) / self.dt
            ),
            "stable": self.stable,
        }


def state_space(model: ModelParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of the continuous linear model (module docstring); C picks gamma."""
    la, ma, mq, md = model.Lbar_a, model.M_alpha, model.M_q, model.M_delta
    A = np.array([[0.0, la, 0.0], [0.0, -la, 1.0], [0.0, ma, mq]])
    B = np.array([[0.0], [0.0], [md]])
    C = np.array([[1.0, 0.0, 0.0]])
    return A, B, C


def zoh(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ad, Bd) of x_dot = A x + B u with u held over ``dt`` (s): the exponential of the block
    matrix [[A, B], [0, 0]] dt, the very operations of ``scipy.signal.cont2discrete(method="zoh")``
    (bit for bit, tests/controllers/test_baseline_controllers.py) without importing scipy.signal
    (~1 s here)."""
    import scipy.linalg  # deferred (scipy)

    n, m = A.shape[0], B.shape[1]
    ms = scipy.linalg.expm(dt * np.vstack((np.hstack((A, B)), np.zeros((m, n + m)))))[:n, :]
    return ms[:, :n], ms[:, n:]


def design_lqr(
    model: ModelParams, dt: float, weights: Weights, integral: bool, path: str = "controller"
) -> Design:
    """The discrete LQR design on ``model`` sampled at ``dt`` (s); ScenarioError naming
    ``path.weights`` when the Riccati equation has no stabilising solution."""
    import scipy.linalg  # deferred (scipy): reading a scenario, ailc schema and list need none

    A, B, C = state_space(model)
    Ad, Bd = zoh(A, B, dt)
    if integral:
        Aa = np.block([[Ad, np.zeros((3, 1))], [dt * C, np.ones((1, 1))]])
        Ba = np.vstack([Bd, np.zeros((1, 1))])
        Q = np.diag([weights.gamma, weights.alpha, weights.q, weights.integral])
    else:
        Aa, Ba = Ad, Bd
        Q = np.diag([weights.gamma, weights.alpha, weights.q])
    R = np.array([[weights.u]])
    try:
        X = scipy.linalg.solve_discrete_are(Aa, Ba, Q, R)
    except (np.linalg.LinAlgError, ValueError) as err:
        raise ScenarioError(
            f"{path}.weights",
            f"the Riccati equation has no stabilising solution for the "
            f"model {model.summary()} at dt = {dt:g} s ({err})",
        ) from None
    K = np.linalg.solve(R + Ba.T @ X @ Ba, Ba.T @ X @ Aa)
    A_cl = Aa - Ba @ K
    return Design(
        K=K,
        Ad=Ad,
        Bd=Bd,
        C=C,
        A_cl=A_cl,
        eigenvalues=np.linalg.eigvals(A_cl),
        X=X,
        integral=integral,
        dt=float(dt),
    )


def linear_radius(model, fb: LinearFeedback, dt: float, delay: int, gain: float, lag: float = 0.0) -> float:
    """The spectral radius of the sampled closed loop of the linear law ``fb`` on ``model``'s
    linearisation (:func:`ailc.controllers.linear_design.state_space`, held over ``dt`` s) with the
    actuator of :mod:`ailc.kernels.disturbed`: the command delayed ``delay`` samples, a
    first-order lag of discrete pole ``lag`` (0: none), then the ``gain``. State (x, xi, the lag's
    output, the d past commands); < 1: stable."""
    Ad, Bd = zoh(*state_space(model)[:2], dt)
    C = state_space(model)[2]
    ni = 1 if fb.integral else 0
    n_z, i_l = 3 + ni, 3 + ni  # (x, xi) and the lag's index
    N = n_z + 1 + delay
    u = np.zeros(N)
    u[:n_z] = -np.asarray(fb.K, dtype=float)[:n_z]  # u[n] = -K (x, xi)
    src = u if delay == 0 else np.eye(N)[N - 1]  # the command the actuator takes: u[n - d]
    l_now = lag * np.eye(N)[i_l] + (1.0 - lag) * src  # l[n] = a l[n-1] + (1 - a) u[n - d]
    M = np.zeros((N, N))
    M[:3, :3] = Ad
    M[:3] += gain * np.outer(Bd[:, 0], l_now)  # x[n+1] = Ad x + Bd g l[n]
    if ni:
        M[3, :3] += dt * C[0]  # xi[n+1] = xi + dt (gamma - y_r)
        M[3, 3] = 1.0
    M[i_l] = l_now
    if delay:
        M[i_l + 1] = u  # the newest command into the register
        for j in range(2, delay + 1):
            M[i_l + j, i_l + j - 1] = 1.0
    return float(np.max(np.abs(np.linalg.eigvals(M))))


# --- the scenario's keys ---------------------------------------------------------------------------


_MODEL = schema.fields(
    {k: (schema.positive if k in ("Lbar_a", "M_delta", "VT", "g") else schema.number) for k in PARAM_NAMES},
    required=DESIGN_PARAMS,
)


@schema.with_json(_MODEL.json)
def model_spec(path, v) -> dict:
    """``controller.model``: the design model's parameters (names of :class:`ModelParams`;
    Lbar_a and M_delta > 0 required, M_alpha and M_q required, the others accepted). The
    validated mapping (the scenario's data); :meth:`ModelParams.from_mapping` makes it typed."""
    return _MODEL(path, v)


@schema.with_json(
    {
        "type": "array",
        "items": {"type": "number"},
        "minItems": 2,
        "maxItems": 2,
        "description": "[nose-down < 0, nose-up > 0] rad from trim",
    }
)
def _basis_range(path, v) -> tuple[float, float]:
    lo, hi = schema.interval(path, v)
    if not lo < 0.0 < hi:
        schema.fail(path, f"must be [nose-down < 0, nose-up > 0] rad from trim, got {schema.show(v)}")
    return lo, hi


#: validator of ``controller.basis`` (:class:`Basis`; ``Basis.from_mapping`` makes it typed)
basis_spec = schema.fields(
    {
        "gamma": schema.positive,
        "time": schema.positive,
        "alpha": schema.positive,
        "q": schema.positive,
        "u_ask": schema.positive,
        "u_range": _basis_range,
    },
    required=("gamma", "time", "alpha", "q", "u_ask"),
    doc="the facts the default design is drawn from (ailc baselines writes it)",
)


def weights_spec(integral: bool):
    """Validator of ``controller.weights`` (``integral`` only with integral action); the
    validated mapping, ``Weights(**mapping)`` makes it typed."""
    names = ("gamma", "alpha", "q", "integral", "u") if integral else ("gamma", "alpha", "q", "u")
    return schema.fields(
        {k: (schema.positive if k in ("gamma", "integral", "u") else schema.non_negative) for k in names}
    )
