"""The scenario's disturbances (:mod:`ailc.plants.disturbances`) between the controller and any plant.

:class:`Disturbed` wraps a plant. Before each trial it draws the trial's realisations (from
(seed, trial) alone) and hands the plant what enters inside it (the vertical gust, the
initial-state offset, the seed of the simulator's own turbulence). Its kernel puts the
actuator model on the way in and the sensor model on the way out, once for every plant:
compiled around a compiled plant step (or around the compiled halves of a
:class:`~ailc.plants.base.SplitStep`), plain Python around a Python one; around the reduced
model's step and JSBSim's native one a cached specialisation, with a cached trial loop for the
AILC controller (no compilation in a new process; :mod:`ailc.kernels.disturbed`). Per sample n:

1. actuator: u is delayed by ``d_u`` samples (zero before the trial), passed through the
   first-order lag y <- a y + (1 - a) u (a = exp(-dt/tau), the ZOH-exact pole; the value at
   the end of the sample is applied, so that tau = 0 is the identity), then scaled by the gain;
2. the plant steps with the applied u and writes the true state;
3. sensor: the controller's state at sample n + 1 is the true state of sample n + 1 - d_x
   (the reset state before that), plus bias, plus noise, rounded to the quantum.

Telemetry gains ``gust`` (m/s, + up) when a gust is on, ``u_applied`` (rad) with an
actuator model, ``gamma_true``, ``alpha_true``, ``q_true`` (rad, rad, rad/s) with a sensor
model, each aligned with the trace row of the same sample.
"""

from __future__ import annotations

import dataclasses
from typing import Any, NamedTuple

import numpy as np

from ailc.kernels.sensing import sense
from ailc.kernels.types import Kernel
from ailc.plants.base import Plant
from ailc.plants.disturbances import Disturbances, vertical_gust
from ailc.plants.facts import PlantFacts
from ailc.plants.wrappers import PlantWrapper

__all__ = ["Disturbed", "DisturbedHandle", "DisturbedParams", "wrap"]


class DisturbedHandle(NamedTuple):
    """What the disturbed step advances: the inner plant's handle, the ring of delayed u (rad),
    the lag's output (1,) (rad), the ring of delayed true states (rows gamma, alpha, q) and the
    true state after the last sample (3,) (rad, rad, rad/s)."""

    inner: Any
    ring_u: np.ndarray
    lag: np.ndarray
    ring_x: np.ndarray
    truex: np.ndarray


class DisturbedParams(NamedTuple):
    """The disturbed step's constants: the inner plant's params; the gust (m/s, + up) per sample
    and its telemetry column (-1: none); the actuator's delay (samples), lag pole, gain and
    the telemetry column of the applied u (-1: no actuator model); the sensor's noise table
    (N + 1, 3), bias (3,), quantum (3,), delay (samples) and the first column of the true
    state's telemetry (-1: no sensor model)."""

    inner: Any
    gust: np.ndarray
    c_gust: int
    d_u: int
    a_lag: float
    gain: float
    c_u: int
    noise: np.ndarray
    bias: np.ndarray
    quantum: np.ndarray
    d_x: int
    c_x: int


class Disturbed(PlantWrapper):
    """``inner`` with the disturbances ``dist``, for trials of ``n_samples`` samples."""

    def __init__(self, inner: Plant, dist: Disturbances, n_samples: int):
        super().__init__(inner)
        self.dist, self.n_samples = dist, int(n_samples)
        labels, units = list(inner.telemetry_labels), list(inner.telemetry_units)
        cols = list(inner.trial_columns)
        self._c_gust = self._c_u = self._c_x = -1
        if dist.gust or dist.cosine_gust:
            self._c_gust = len(labels)
            labels.append("gust")
            units.append("m/s")
            cols.append("rms_gust")
        if dist.actuator:
            self._c_u = len(labels)
            labels.append("u_applied")
            units.append("rad")
        if dist.sensor:
            self._c_x = len(labels)
            labels += ["gamma_true", "alpha_true", "q_true"]
            units += ["rad", "rad", "rad/s"]
            cols.append("rms_z1_sensed")  # filled by the campaign loop, which knows y_r
        if dist.initial_error:
            cols += ["init_dgamma", "init_dalpha", "init_dq"]
            if dist.initial_error.max_abs[3]:
                cols.append("init_dVT")
        self.telemetry_labels, self.telemetry_units = tuple(labels), tuple(units)
        self.trial_columns = tuple(cols)
        if dist.turbulence or dist.wind:
            inner.set_atmosphere(dist.turbulence, dist.wind)
        self._gust = np.zeros(0)
        self._offset = np.zeros(4)
        self._noise = np.zeros((self.n_samples + 1, 3))
        s, a = dist.sensor, dist.actuator
        self._ring_u = np.zeros((a.delay_samples if a else 0) + 1)
        self._lag = np.zeros(1)
        self._ring_x = np.zeros(((s.delay_samples if s else 0) + 1, 3))
        self._truex = np.zeros(3)
        self._x0_true = np.zeros(3)

    def begin_trial(self, k: int) -> None:
        """Draw trial k's gust, initial offset and sensor noise; hand the plant its part."""
        self.inner.begin_trial(k)
        d = self.dist
        if self._c_gust >= 0:
            gust = vertical_gust(d, self.inner.airspeed(), self.dt, self.n_samples, k)
            assert gust is not None  # (a gust is on: _c_gust >= 0)
            self._gust = gust
            self.inner.set_gust(self._gust)
        if d.initial_error:
            self._offset = d.initial_error.draw(k)
            self.inner.set_initial_error(self._offset)
        if d.sensor:
            self._noise = d.sensor.noise_table(self.n_samples, k)

    def reset(self) -> np.ndarray:
        x0 = np.asarray(self.inner.reset(), dtype=float)
        self._x0_true = x0.copy()
        self._truex[:] = x0
        self._ring_x[:] = x0
        self._ring_u[:] = 0.0
        self._lag[:] = 0.0
        if not self.dist.sensor:
            return x0
        s = self.dist.sensor
        return np.array(
            [sense(float(x0[c]), s.bias[c], float(self._noise[0, c]), s.quantum[c]) for c in range(3)]
        )

    def kernel(self) -> Kernel:
        # deferred (numba): building the plant (ailc validate) compiles and imports none
        from ailc.kernels import fastpaths  # noqa: F401  (declares the cached disturbed steps and loops)
        from ailc.kernels.disturbed import disturbed_step

        if self._c_gust < 0 and self._c_u < 0 and self._c_x < 0:  # all inside the plant
            return self.inner.kernel()
        step, handle, params = self.inner.kernel()
        d = self.dist
        s, a = d.sensor, d.actuator
        gust = self._gust if self._c_gust >= 0 else np.zeros(0)
        zero = (0.0, 0.0, 0.0)
        par = DisturbedParams(
            params,
            gust,
            self._c_gust,
            a.delay_samples if a else 0,
            a.lag_pole(self.dt) if a else 0.0,
            a.gain if a else 1.0,
            self._c_u,
            self._noise,
            np.asarray(s.bias if s else zero, dtype=float),
            np.asarray(s.quantum if s else zero, dtype=float),
            s.delay_samples if s else 0,
            self._c_x,
        )
        state = DisturbedHandle(handle, self._ring_u, self._lag, self._ring_x, self._truex)
        return Kernel(disturbed_step(step), state, par)

    def initial_condition(self):
        ic = self.inner.initial_condition()
        return self._x0_true.copy() if ic is None else ic

    def true_state(self, telem: np.ndarray) -> np.ndarray | None:
        if self._c_x < 0:
            return super().true_state(telem)
        return telem[:, self._c_x : self._c_x + 3]

    def trial_metrics(self, telem: np.ndarray) -> dict:
        out = super().trial_metrics(telem)
        if self._c_gust >= 0:
            w = telem[:, self._c_gust]
            out["rms_gust"] = float(np.sqrt(np.mean(w * w))) if len(w) else float("nan")
        if self.dist.initial_error:
            names = ("init_dgamma", "init_dalpha", "init_dq", "init_dVT")
            out.update({c: float(v) for c, v in zip(names, self._offset) if c in self.trial_columns})
        return out

    def facts(self, *, linearise: bool = False) -> PlantFacts:
        f = self.inner.facts(linearise=linearise)
        return dataclasses.replace(
            f, disturbances=tuple(self.dist.rows()), varied=self.dist.varies() or f.varied
        )


def wrap(plant: Plant, dist: Disturbances, n_samples: int) -> Plant:
    """``plant`` with ``dist`` (the plant itself when nothing is on)."""
    return Disturbed(plant, dist, n_samples) if dist.any() else plant
