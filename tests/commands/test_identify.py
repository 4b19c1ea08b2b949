"""Least-squares identification recovers the reduced model's own parameters."""

import numpy as np
import pytest

from ailc.commands.identify.identify import fit_reduced, fly_open_loop, multistep, replay
from ailc.plants.reduced import ModelParams, ReducedPlant

# A stable airframe like the linearised 737 (deviation coordinates, no uncertainty).
TRUE = ModelParams(
    Lbar_a=0.641, Lbar_0=0.049, M_alpha=-2.64, M_q=-1.03, M_delta=2.44, M_0=0.003, VT=200.0, g=9.8
)


def test_multistep_is_deterministic_and_bounded():
    a, b = multistep(0.01, 40.0, 0.02, seed=3), multistep(0.01, 40.0, 0.02, seed=3)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a)) == 0.02 and np.count_nonzero(a) > 0.3 * len(a)
    assert not np.array_equal(a, multistep(0.01, 40.0, 0.02, seed=4))


def test_fit_recovers_the_parameters_and_replays():
    dt = 1 / 120
    plant = ReducedPlant(TRUE, dt=dt, x0=(0.0, 0.0, 0.0), horizon=40.0, substeps=4)
    u = multistep(dt, 40.0, 0.01, seed=1)
    x, _, n = fly_open_loop(plant, u)
    assert n == len(u)
    fit = fit_reduced(x, u, dt, VT=200.0, g=9.8)
    for k in ("Lbar_a", "Lbar_0", "M_alpha", "M_q", "M_delta", "M_0"):
        assert fit.params[k] == pytest.approx(getattr(TRUE, k), rel=2e-3, abs=2e-5), k
    assert fit.r2["gamma_eq"] > 0.9999 and fit.r2["q_eq"] > 0.9999
    u2 = multistep(dt, 40.0, 0.01, seed=2)
    x2, _, _ = fly_open_loop(plant, u2)
    err = replay(fit.params, x2, u2, dt)
    assert err["rms_gamma"] < 1e-3 * err["rms_signal_gamma"]


def test_wrong_sign_of_the_input_is_seen():
    dt = 1 / 120
    plant = ReducedPlant(TRUE, dt=dt, horizon=20.0, substeps=4)
    u = multistep(dt, 20.0, 0.01, seed=1)
    x, _, _ = fly_open_loop(plant, -u)
    assert fit_reduced(x, u, dt, VT=200.0, g=9.8).params["M_delta"] == pytest.approx(-2.44, rel=1e-2)
