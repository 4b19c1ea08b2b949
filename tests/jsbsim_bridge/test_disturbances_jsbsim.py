"""Disturbances on the JSBSim plant: JSBSim's turbulence repeats bit for bit under ``repeat``,
the initial-state error moves the start and nothing after it, a gust and a wind reach the
airframe, a heavier airframe trims at a higher alpha.

Run with ``python -m pytest -m jsbsim tests/jsbsim_bridge/test_disturbances_jsbsim.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.jsbsim
pytest.importorskip("jsbsim")

from ailc.plants import disturbances as dist  # noqa: E402
from ailc.plants.disturbed import Disturbed  # noqa: E402
from jsbsim_bridge import JSBSimPlant  # noqa: E402
from jsbsim_bridge.profile import load_profile  # noqa: E402

DT = 1 / 120
N = 360


def _disturbed(block, profile=None):
    p = JSBSimPlant(profile or load_profile("737"), DT)
    return Disturbed(p, dist.from_config(dist.validate("d", block, "jsbsim", p.disturbance_inputs)), N)


def _fly(plant, k, u=0.0):
    plant.begin_trial(k)
    x = plant.reset().copy()
    x0 = x.copy()
    step, handle, params = plant.kernel()
    telem = np.zeros((N, len(plant.telemetry_labels)))
    xs = np.empty((N, 3))
    for n in range(N):
        assert step(handle, params, u, n, x, telem) == 0
        xs[n] = x
    return x0, xs, telem


TURB = {"model": "tustin", "severity": 4, "windspeed_20ft_mps": 7.7, "seed": 3}


def test_turbulence_repeat_is_bit_identical_and_vary_is_not():
    plain = JSBSimPlant(load_profile("737"), DT)
    calm = _fly(plain, 1)[1]
    plain.close()
    rep = _disturbed({"turbulence": {**TURB, "per_trial": "repeat"}})
    a, b = _fly(rep, 1)[1], _fly(rep, 2)[1]
    assert np.array_equal(a, b)
    assert np.max(np.abs(a - calm)) > 1e-4  # the turbulence is really there
    rep.close()
    var = _disturbed({"turbulence": {**TURB, "per_trial": "vary"}})
    c, d, c_again = _fly(var, 1)[1], _fly(var, 2)[1], _fly(var, 1)[1]
    assert not np.array_equal(c, d) and np.array_equal(c, c_again)
    var.close()


def test_initial_error_moves_the_start_only_and_the_next_trim_is_untouched():
    plain = JSBSimPlant(load_profile("737"), DT)
    ref = _fly(plain, 1)
    trim = plain.trim
    plain.close()
    p = _disturbed(
        {
            "initial_error": {
                "gamma_rad": 0.005,
                "alpha_rad": 0.01,
                "q_radps": 0.002,
                "VT_mps": 3.0,
                "seed": 2,
                "per_trial": "vary",
            }
        }
    )
    x0, _, _ = _fly(p, 1)
    offset = p._offset
    ic = p.initial_condition()
    assert ic[0] == pytest.approx(trim.VT_mps + offset[3], abs=1e-6)
    assert x0 == pytest.approx(offset[:3], abs=1e-9)  # measured: (gamma, alpha - alpha_trim, q)
    assert p.inner.trim == trim  # the trim itself is the same every trial
    p.set_initial_error(None)
    p.dist = dist.Disturbances()
    again = _fly(p.inner, 1)
    assert np.array_equal(again[1], ref[1])  # a later plain trial: bit-identical
    p.close()


def test_gust_and_wind_reach_the_airframe():
    plain = JSBSimPlant(load_profile("737"), DT)
    calm = _fly(plain, 1)
    plain.close()
    g = _disturbed({"cosine_gust": {"amplitude_mps": 5.0, "start_s": 0.5, "length_s": 1.0}})
    _, xs, tel = _fly(g, 1)
    assert tel[:, g.telemetry_labels.index("gust")].max() == pytest.approx(5.0, abs=1e-3)
    # an updraft raises alpha: the largest alpha change is positive and about w/V_T
    d_alpha = xs[:, 1] - calm[1][:, 1]
    assert d_alpha.max() > 0.5 * 5.0 / 200.0 and d_alpha.max() > -d_alpha.min()
    g.close()
    w = _disturbed({"wind": {"north_mps": 0.0, "down_mps": -2.0}})  # a steady updraft of 2 m/s
    _, xs, _ = _fly(w, 1)
    assert (xs[:, 1] - calm[1][:, 1]).max() > 0.5 * 2.0 / 200.0
    w.close()


def test_heavier_airframe_trims_at_higher_alpha():
    """Airframe dispersion by weight: the 737's fuel (propulsion/tank[i]/contents-lbs, set after
    every reset through the profile's properties) is its only mass item; more fuel, more alpha."""
    light = JSBSimPlant(load_profile("737", {"properties": {"propulsion/tank[0]/contents-lbs": 2000.0}}), DT)
    heavy = JSBSimPlant(load_profile("737", {"properties": {"propulsion/tank[0]/contents-lbs": 9000.0}}), DT)
    assert heavy.trim.alpha_rad > light.trim.alpha_rad + 1e-3
    light.close(), heavy.close()


def test_aero_scale_of_one_changes_nothing_and_more_lift_trims_at_lower_alpha():
    """Dispersion of the aerodynamics: a factor on a named coefficient function of the model."""
    base = JSBSimPlant(load_profile("737"), DT)
    same = JSBSimPlant(load_profile("737", {"aero_scale": {"CLalpha": 1.0, "Cmde": 1.0}}), DT)
    more = JSBSimPlant(load_profile("737", {"aero_scale": {"CLalpha": 1.2}}), DT)
    assert np.array_equal(_fly(base, 1)[1], _fly(same, 1)[1])
    assert more.trim.alpha_rad < base.trim.alpha_rad - 1e-3
    for p in (base, same, more):
        p.close()
    with pytest.raises(Exception) as err:
        JSBSimPlant(load_profile("737", {"aero_scale": {"CLbogus": 1.1}}), DT)
    assert "aero_scale.CLbogus" in str(err.value) and "no aerodynamic function" in str(err.value)
