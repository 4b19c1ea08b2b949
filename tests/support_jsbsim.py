"""What the JSBSim tests share: a plant of a shipped jet, an input sequence flown on it, a doublet."""

from __future__ import annotations

import numpy as np

from jsbsim_bridge import JSBSimPlant

#: JSBSim's default time step (s)
DT = 1 / 120


def make_plant(aircraft: str, overrides: dict | None = None, dt: float = DT) -> JSBSimPlant:
    cfg = {"aircraft": aircraft}
    if overrides is not None:
        cfg["overrides"] = overrides
    return JSBSimPlant.from_config(cfg, dt=dt, run_dir=None, source="scenarios/test.yaml")


def fly(plant: JSBSimPlant, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reset and fly the input sequence u; return (x0, states (N, 3), telemetry (N, 6))."""
    x0 = plant.reset()
    step, handle, params = plant.kernel()
    x = np.empty(3)
    xs = np.empty((len(u), 3))
    telem = np.zeros((len(u), len(plant.telemetry_labels)))
    for n, un in enumerate(u):
        status = step(handle, params, float(un), n, x, telem)
        assert status == 0, plant.status_message(status)
        xs[n] = x
    return x0, xs, telem


def doublet(n: int, amp: float, half_period_s: float = 1.0, dt: float = DT) -> np.ndarray:
    """+amp for half_period_s, -amp for half_period_s, then 0 (rad)."""
    t = np.arange(n) * dt
    return np.where(t < half_period_s, amp, np.where(t < 2 * half_period_s, -amp, 0.0))
