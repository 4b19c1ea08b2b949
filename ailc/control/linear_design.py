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
:func:`ailc.control.lqr_kernel.reference_states`) regulates x - x_r with the model's
quasi-steady reference states alpha_r = y_r_dot / Lbar_a (from gamma_dot = Lbar_a alpha) and
q_r = y_r_dot + alpha_r_dot (from gamma_dot + alpha_dot = q), alpha_r_dot by the backward
difference over one sample (0 at a trial's first sample).

The default weights follow Bryson's rule: 1/(largest acceptable value)^2 with 1 mrad of
tracking error, 1 mrad s of its integral and 1 rad of input; alpha and q are not weighted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import schema
from ..errors import ScenarioError
from ..plants.facts import PARAM_NAMES, ModelParams

__all__ = ["Weights", "Design", "design_lqr", "state_space", "zoh", "model_spec", "weights_spec",
           "DESIGN_PARAMS"]

#: the model parameters the linear design uses (the others are accepted and ignored)
DESIGN_PARAMS = ("Lbar_a", "M_alpha", "M_q", "M_delta")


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
        return {"K": self.K.tolist(), "integral": self.integral,
                "closed_loop_max_abs_eigenvalue": float(np.max(np.abs(self.eigenvalues))),
                "closed_loop_decay_rates_1_s": sorted(float(v) for v in
                                                      -np.log(np.abs(self.eigenvalues)) / self.dt),
                "stable": self.stable}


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
    (bit for bit, tests/test_baselines.py) without importing scipy.signal (~1 s here)."""
    import scipy.linalg          # deferred (scipy)

    n, m = A.shape[0], B.shape[1]
    ms = scipy.linalg.expm(dt * np.vstack((np.hstack((A, B)), np.zeros((m, n + m)))))[:n, :]
    return ms[:, :n], ms[:, n:]


def design_lqr(model: ModelParams, dt: float, weights: Weights, integral: bool, path: str = "controller"
               ) -> Design:
    """The discrete LQR design on ``model`` sampled at ``dt`` (s); ScenarioError naming
    ``path.weights`` when the Riccati equation has no stabilising solution."""
    import scipy.linalg          # deferred (scipy): reading a scenario, ailc schema and list need none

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
        raise ScenarioError(f"{path}.weights", f"the Riccati equation has no stabilising solution for the "
                            f"model {model.summary()} at dt = {dt:g} s ({err})") from None
    K = np.linalg.solve(R + Ba.T @ X @ Ba, Ba.T @ X @ Aa)
    A_cl = Aa - Ba @ K
    return Design(K=K, Ad=Ad, Bd=Bd, C=C, A_cl=A_cl, eigenvalues=np.linalg.eigvals(A_cl), X=X,
                  integral=integral, dt=float(dt))


# --- the scenario's keys ---------------------------------------------------------------------------

def model_spec(path, v) -> dict:
    """``controller.model``: the design model's parameters (names of :class:`ModelParams`;
    Lbar_a and M_delta > 0 required, M_alpha and M_q required, the others accepted). The
    validated mapping (the scenario's data); :meth:`ModelParams.from_mapping` makes it typed."""
    return _MODEL(path, v)


_MODEL = schema.fields({k: (schema.positive if k in ("Lbar_a", "M_delta", "VT", "g") else schema.number)
                        for k in PARAM_NAMES}, required=DESIGN_PARAMS)
model_spec.json_schema = _MODEL.json


def weights_spec(integral: bool):
    """Validator of ``controller.weights`` (``integral`` only with integral action); the
    validated mapping, ``Weights(**mapping)`` makes it typed."""
    names = ("gamma", "alpha", "q", "integral", "u") if integral else ("gamma", "alpha", "q", "u")
    return schema.fields({k: (schema.positive if k in ("gamma", "integral", "u") else schema.non_negative)
                          for k in names})
