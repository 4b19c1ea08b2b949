"""Reference trajectories y_r(t) for the flight-path angle, sampled for a trial.

A sine ``yr = offset + A sin(omega t + phase)`` (the paper's is A = 1 rad, omega = 1 rad/s),
optionally faded in by ``r(t) = (1 - exp(-t/ramp_tau))^2`` so that yr_dot(0) = 0 and the
reference is compatible with a trimmed initial state (Assumption 5: x1(0) = yr(0)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SineReference"]


@dataclass(frozen=True)
class SineReference:
    """yr(t) = offset + ramp(t) * amplitude * sin(omega t + phase); rad, rad/s, s."""

    amplitude: float = 1.0
    omega: float = 1.0
    phase: float = 0.0
    offset: float = 0.0
    ramp_tau: float = 0.0

    def with_offset(self, offset: float) -> "SineReference":
        return SineReference(self.amplitude, self.omega, self.phase, offset, self.ramp_tau)

    def sample(self, t: np.ndarray) -> np.ndarray:
        """(len(t), 3) array of yr, yr_dot, yr_ddot at times t (s)."""
        t = np.asarray(t, dtype=float)
        A, w = self.amplitude, self.omega
        s, c = np.sin(w * t + self.phase), np.cos(w * t + self.phase)
        y, yd, ydd = A * s, A * w * c, -A * w * w * s
        if self.ramp_tau > 0:
            e = np.exp(-t / self.ramp_tau)
            r = (1 - e) ** 2
            rd = 2 * (1 - e) * e / self.ramp_tau
            rdd = (2 * e * e - 2 * (1 - e) * e) / self.ramp_tau**2
            y, yd, ydd = r * y, rd * y + r * yd, rdd * y + 2 * rd * yd + r * ydd
        return np.column_stack([self.offset + y, yd, ydd])
