"""Eq. 2 / 39: derivatives by hand, the kinematic identity, RK4 against solve_ivp."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ailc.kernels.reduced import derivatives, uncertainty
from ailc.plants.base import check_plant
from ailc.plants.reduced import ModelParams, ReducedPlant, uncertainty_table

PAPER = ModelParams()  # the paper's section-4 parameters are the defaults
PAPER_UNC = [[{"amp": 0.01, "sin": 2.0}], [{"amp": 0.1, "cos": 2.0}], [{"amp": 0.05, "sin": 1.0, "cos": 2.0}]]


def test_defaults_are_the_papers_parameters():
    assert (PAPER.Lbar_0, PAPER.Lbar_a, PAPER.M_alpha, PAPER.M_q, PAPER.M_delta, PAPER.VT, PAPER.g) == (
        -0.1,
        0.74,
        0.1,
        -0.02,
        1.36,
        200.0,
        9.8,
    )


def test_uncertainty_matches_section_4():
    t = 0.7
    d = uncertainty(uncertainty_table(PAPER_UNC), t)
    assert d == pytest.approx(
        (0.01 * math.sin(2 * t), 0.1 * math.cos(2 * t), 0.05 * math.sin(t) * math.cos(2 * t)), abs=1e-15
    )


def test_derivatives_by_hand():
    # x2 != x3 so that M_q applied to the wrong state (eq. 3's misprint) would show.
    x1, x2, x3, u = 0.1, 0.05, -0.2, 0.3
    p = ModelParams(
        Lbar_a=0.74, Lbar_0=-0.1, M_alpha=0.1, M_q=-0.02, M_delta=1.36, M_0=0.004, VT=200.0, g=9.8
    )
    d1, d2, d3 = 0.001, -0.002, 0.003
    g_v = 9.8 / 200.0
    expect = (
        0.74 * x2 - g_v * math.cos(x1) - 0.1 + d1,  # a1 x2 + f1 + Delta1
        x3 + g_v * math.cos(x1) + 0.1 - 0.74 * x2 + d2,  # x3 + f2 + Delta2
        1.36 * u + 0.1 * x2 - 0.02 * x3 + 0.004 + d3,  # a3 u + f3 + Delta3 (M_q x3)
    )
    assert derivatives(x1, x2, x3, u, p.packed(), d1, d2, d3) == pytest.approx(expect, abs=1e-15)


def test_gamma_dot_plus_alpha_dot_is_q():
    # Eq. 1: theta = gamma + alpha, theta_dot = q, whatever the state (no uncertainty).
    rng = np.random.default_rng(0)
    for x1, x2, x3, u in rng.uniform(-1, 1, (20, 4)):
        g_dot, a_dot, _ = derivatives(x1, x2, x3, u, PAPER.packed(), 0.0, 0.0, 0.0)
        assert g_dot + a_dot == pytest.approx(x3, abs=1e-14)


@pytest.mark.parametrize(
    "dt,substeps,tol",
    [(1e-3, 1, 1e-10), (1e-2, 4, 1e-9), (1e-2, 1, 1e-7)],
    ids=["1ms-1sub", "10ms-4sub", "10ms-1sub"],
)
def test_rk4_against_solve_ivp(dt, substeps, tol):
    """RK4 with held input vs an adaptive solver at rtol = atol = 1e-12, over 2 s."""
    plant = ReducedPlant(
        PAPER, dt=dt, uncertainty=PAPER_UNC, substeps=substeps, x0=(0.05, 0.02, 0.0), horizon=2.0
    )
    n = int(round(2.0 / dt))
    us = 0.2 * np.sin(np.arange(n) * dt * 3.0)
    x = plant.reset()
    step, handle, params = plant.kernel()
    ours = np.empty((n, 3))
    telem = np.zeros((n, 0))
    for i in range(n):
        assert step(handle, params, us[i], i, x, telem) == 0
        ours[i] = x
    table = uncertainty_table(PAPER_UNC)

    def rhs(t, y, u):
        return derivatives(y[0], y[1], y[2], u, PAPER.packed(), *uncertainty(table, t))

    ref = np.empty((n, 3))
    y = np.array([0.05, 0.02, 0.0])
    for i in range(n):
        sol = solve_ivp(
            rhs, (i * dt, (i + 1) * dt), y, args=(us[i],), rtol=1e-12, atol=1e-12, method="DOP853"
        )
        y = sol.y[:, -1]
        ref[i] = y
    assert np.max(np.abs(ours - ref)) < tol


def test_uncertainty_table_beyond_horizon_is_evaluated_directly():
    """The tabulated Delta_i are a speed-up only: a plant without a table gives the same states."""
    a = ReducedPlant(PAPER, dt=1e-3, uncertainty=PAPER_UNC, horizon=0.05)
    b = ReducedPlant(PAPER, dt=1e-3, uncertainty=PAPER_UNC, horizon=None)
    for plant in (a, b):
        plant.reset()
    xa, xb = np.empty(3), np.empty(3)
    ta = tb = np.zeros((200, 0))
    sa, ha, pa = a.kernel()
    sb, hb, pb = b.kernel()
    for n in range(200):  # past the 50-sample table
        sa(ha, pa, 0.1, n, xa, ta)
        sb(hb, pb, 0.1, n, xb, tb)
        np.testing.assert_allclose(xa, xb, rtol=0, atol=1e-15)


def test_reduced_plant_honours_the_contract():
    check_plant(ReducedPlant(PAPER, dt=1e-3, uncertainty=PAPER_UNC, horizon=1.0))


def test_nan_state_is_reported():
    plant = ReducedPlant(PAPER, dt=1e-3)
    plant.reset()
    x, status = plant.step(float("nan"))
    assert status == 1 and "NaN" in plant.status_message(status)
