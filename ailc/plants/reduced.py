"""The paper's reduced longitudinal model in strict-feedback form (eq. 2, with f_i of eq. 39).

States x = (x1, x2, x3) = (gamma, alpha, q) in rad, rad, rad/s; input u = delta, the nose-up
pitch-control deflection in rad::

    x1_dot = a1*x2 + W1,   W1 = f1 + Delta1,  f1 = -(g/VT) cos x1 + Lbar_0
    x2_dot = x3    + W2,   W2 = f2 + Delta2,  f2 =  (g/VT) cos x1 - Lbar_0 - Lbar_a x2
    x3_dot = a3*u  + W3,   W3 = f3 + Delta3,  f3 =  M_alpha x2 + M_q x3 + M_0

with a1 = Lbar_a (1/s) and a3 = M_delta (1/s^2). Eq. 3 prints ``M_q x2`` in f3; eq. 39 prints
``M_q x3``, which is the physics (pitch damping), and is what is implemented. ``M_0`` is a
constant moment (1/s^2), zero in the paper, used when parameters are identified from JSBSim.

Each Delta_i(t) is a sum of terms ``amp * sin(ws t) * cos(wc t)`` where either factor may be
absent; the paper's are Delta1 = 0.01 sin 2t, Delta2 = 0.1 cos 2t, Delta3 = 0.05 sin t cos 2t.

Within a sample the input is held and the model is integrated with classical RK4 on
``substeps`` equal sub-steps (tests bound the error against scipy's solve_ivp). The compiled
functions (eq. 2, the Delta_i, RK4, the plant's kernel step) are :mod:`ailc.kernels.reduced`,
imported by :meth:`ReducedPlant.kernel`: building the plant (``ailc validate``) imports no numba.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ailc.core import schema
from ailc.core.findings import THRESHOLDS, LearningBar
from ailc.kernels.types import Kernel
from ailc.plants.base import Plant
from ailc.plants.companion import PlantCompanion
from ailc.plants.facts import PARAM_NAMES, ModelParams, PlantFacts

__all__ = ["ModelParams", "ReducedPlant", "uncertainty_table", "REDUCED_BAR", "REDUCED_COMPANION"]

#: the learning bar of a campaign on the reduced model
REDUCED_BAR = LearningBar(
    "last max|z1| <= 5% of the first, max|u| not growing over the last 100 trials, nothing diverged, "
    "every planned trial run",
    z1_ratio=THRESHOLDS["error_to_zero"],
    u_growth=THRESHOLDS["u_growth"],
    all_planned=True,
)
#: what the reduced model adds to judging: its learning bar
REDUCED_COMPANION = PlantCompanion(learning_bar=REDUCED_BAR)


class ReducedParams(NamedTuple):
    """The constants of the reduced model's kernel step: the packed parameters p
    (:meth:`ModelParams.packed`), the Delta_i table (:func:`uncertainty_table`), the Delta_i at
    every RK4 stage time (:func:`~ailc.kernels.reduced.uncertainty_samples`), dt (s), RK4
    sub-steps per sample, and the gust as w_g/V_T (rad) per sample (empty: none)."""

    p: np.ndarray
    unc: np.ndarray
    dtab: np.ndarray | None
    dt: float
    substeps: int
    gust: np.ndarray


def uncertainty_table(terms: list[list[dict]]) -> np.ndarray:
    """Pack the three Delta_i term lists into an array (3, n_terms, 3) of (amp, ws, wc).

    A missing factor is NaN (``sin`` or ``cos`` absent means the factor is 1). Padding
    terms have amp 0.
    """
    n = max([1] + [len(t) for t in terms])
    table = np.zeros((3, n, 3))
    table[:, :, 1:] = np.nan
    for i, channel in enumerate(terms):
        for j, term in enumerate(channel):
            table[i, j, 0] = term.get("amp", 0.0)
            table[i, j, 1] = term.get("sin", np.nan)
            table[i, j, 2] = term.get("cos", np.nan)
    return table


@schema.with_json(
    {
        "type": "array",
        "items": {
            "type": "object",
            "required": ["amp"],
            "properties": {"amp": {"type": "number"}, "sin": {"type": "number"}, "cos": {"type": "number"}},
            "additionalProperties": False,
        },
    }
)
def _uncertainty_terms(path, v):
    if not isinstance(v, list):
        schema.fail(path, f"must be a list of terms like {{amp: 0.01, sin: 2.0}}, got {schema.show(v)}")
    return [
        schema.mapping(
            f"{path}[{i}]",
            t,
            {"amp": schema.number, "sin": schema.number, "cos": schema.number},
            required=("amp",),
        )
        for i, t in enumerate(v)
    ]


_PARAMS_SPEC = {
    "Lbar_a": schema.positive,
    "Lbar_0": schema.number,
    "M_alpha": schema.number,
    "M_q": schema.number,
    "M_delta": schema.positive,
    "M_0": schema.number,
    "VT": schema.positive,
    "g": schema.positive,
}
_CONFIG_SPEC = {
    "params": schema.fields(
        _PARAMS_SPEC,
        required=tuple(k for k in PARAM_NAMES if k != "M_0"),
        doc="the reduced model's parameters (eq. 2), 1/s, 1/s^2, m/s, m/s^2",
    ),
    "uncertainty": schema.fields({k: _uncertainty_terms for k in ("Delta1", "Delta2", "Delta3")}),
    "substeps": schema.whole(ge=1),
    "initial_state": schema.numbers(length=3),
}
#: the scenario's ``plant`` section (without ``type``)
_CONFIG = schema.fields(_CONFIG_SPEC, required=("params",))


@dataclass
class ReducedPlant(Plant):
    """The reduced model (eq. 2) as a sampled plant.

    Parameters
    ----------
    params : ModelParams
    dt : float
        Sample period, s.
    uncertainty : list of three term lists (see :func:`uncertainty_table`); empty = none.
    substeps : int
        RK4 sub-steps per sample.
    x0 : initial state (gamma, alpha, q), rad, rad, rad/s; the same every trial (Assumption 5).
    horizon : float or None
        Trial length T, s: Delta_i(t) is tabulated once for [0, T] (a speed-up only; beyond
        it they are evaluated directly).
    """

    params: ModelParams = field(default_factory=ModelParams)
    dt: float = 1e-3
    uncertainty: list = field(default_factory=lambda: [[], [], []])
    substeps: int = 1
    x0: tuple = (0.0, 0.0, 0.0)
    horizon: float | None = None

    kind = "reduced"
    jit = True
    disturbance_inputs = frozenset({"gust", "initial_error"})
    companion = REDUCED_COMPANION
    continuous = True

    def __post_init__(self):
        if self.dt <= 0 or self.substeps < 1:
            raise ValueError(f"dt must be > 0 and substeps >= 1, got dt={self.dt}, substeps={self.substeps}")
        self._state = np.array(self.x0, dtype=float)
        unc = uncertainty_table(self.uncertainty)
        self._n_samples = 0 if self.horizon is None else int(np.ceil(self.horizon / self.dt - 1e-9))
        # the Delta_i table (index 2) is sampled at the first kernel(): building a plant calls no
        # compiled code and imports no numba (its import alone is ~0.3 s), so ailc validate stays cheap
        self._kernel_params = ReducedParams(
            self.params.packed(), unc, None, float(self.dt), int(self.substeps), np.zeros(0)
        )
        self._offset = np.zeros(3)

    @classmethod
    def config_schema(cls):
        return _CONFIG

    @classmethod
    def validate_config(cls, path: str, cfg, *, base_dir=None) -> dict:
        """The scenario's ``plant`` mapping: ``params`` (required), ``uncertainty``, ``substeps``,
        ``initial_state``; defaults filled in (M_0 = 0, no uncertainty, 1 sub-step, x0 = 0)."""
        out = _CONFIG(path, cfg)
        out["params"].setdefault("M_0", 0.0)
        unc = out.get("uncertainty", {})
        out["uncertainty"] = {k: unc.get(k, []) for k in ("Delta1", "Delta2", "Delta3")}
        out.setdefault("substeps", 1)
        out.setdefault("initial_state", [0.0, 0.0, 0.0])
        return out

    @classmethod
    def from_config(
        cls,
        cfg: dict,
        *,
        dt: float,
        T: float | None = None,
        run_dir=None,
        source: str = "<scenario>",
        base_dir=None,
    ) -> "ReducedPlant":
        """Build from a validated scenario ``plant`` mapping (:meth:`validate_config`)."""
        return cls(
            params=ModelParams(**cfg["params"]),
            dt=dt,
            uncertainty=[cfg["uncertainty"][k] for k in ("Delta1", "Delta2", "Delta3")],
            substeps=cfg["substeps"],
            x0=tuple(cfg["initial_state"]),
            horizon=T,
        )

    def reset(self) -> np.ndarray:
        self._state[:] = self.x0
        self._state += self._offset
        return self._state.copy()

    def nominal_gamma(self) -> float:
        """x0's gamma (rad), without the initial-state error."""
        return float(self.x0[0])

    def airspeed(self) -> float:
        return self.params.VT

    def set_gust(self, w_up_mps: np.ndarray | None) -> None:
        """Vertical gust (m/s, + up) per sample of the coming trials, entering as alpha + w_g/V_T."""
        ga = np.zeros(0) if w_up_mps is None else np.ascontiguousarray(w_up_mps, dtype=float) / self.params.VT
        self._kernel_params = self._kernel_params._replace(gust=ga)

    def set_initial_error(self, dx: np.ndarray | None) -> None:
        """Offset (gamma, alpha, q[, V_T]) added to x0 at the next resets (V_T must be 0 here)."""
        if dx is not None and len(dx) > 3 and dx[3] != 0.0:
            raise ValueError("the reduced model has no airspeed state")
        self._offset = np.zeros(3) if dx is None else np.array(dx[:3], dtype=float)

    def kernel(self) -> Kernel:
        # deferred (numba): building the plant (ailc validate) compiles and imports none
        from ailc.kernels import fastpaths  # noqa: F401  (declares the cached loops of this step)
        from ailc.kernels.reduced import reduced_step, uncertainty_samples

        p = self._kernel_params
        if p.dtab is None:
            self._kernel_params = p = p._replace(
                dtab=uncertainty_samples(p.unc, self.dt, self.substeps, self._n_samples)
            )
        return Kernel(reduced_step, self._state, p)

    def status_message(self, code: int) -> str:
        return (
            "the reduced model's state became NaN or infinite" if code == 1 else super().status_message(code)
        )

    def linearise(self) -> ModelParams:
        """The model's own parameters (it is its own small-perturbation model in these terms)."""
        return self.params

    def facts(self, *, linearise: bool = False) -> PlantFacts:
        p = self.params
        row = (
            "plant",
            f"reduced model (eq. 2, f_i of eq. 39), RK4 with {self.substeps} sub-step(s) "
            "per sample; " + ", ".join(f"{k} = {v:g}" for k, v in p.as_dict().items()),
        )
        return PlantFacts(
            kind=self.kind,
            label="reduced model",
            dt=self.dt,
            x0=tuple(float(v) for v in self.x0),
            model=p,
            rows=(row,),
            details={"substeps": self.substeps},
        )
