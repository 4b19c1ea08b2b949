"""What a sensor model reads (:mod:`ailc.plants.disturbed`): one channel as plain Python, so that
the disturbed plant's reset and its compiled kernel (:mod:`ailc.kernels.disturbed`, which
compiles this very function) read the same number. Imports nothing of the project."""

from __future__ import annotations

import math

__all__ = ["sense"]


def sense(v: float, bias: float, noise: float, quantum: float) -> float:
    """One channel as the sensor reads it: v + bias + noise, rounded to ``quantum`` (0: none)."""
    v = v + bias + noise
    if quantum > 0.0:
        v = quantum * math.floor(v / quantum + 0.5)
    return v
