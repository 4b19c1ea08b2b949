"""The JSBSim plant's trial start and linearisation: trimmed once, every trial started from that
trim restored, bit for bit, flying as the re-trim it replaces does; the linearisation on a fresh
plant of the same configuration (never the plant's own FDM), kept by its digest.

Run with ``python -m pytest -m jsbsim tests/jsbsim_bridge/test_start.py`` (deselected by default).
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
import yaml

pytestmark = pytest.mark.jsbsim

jsbsim = pytest.importorskip("jsbsim")

from support_jsbsim import doublet, fly, make_plant  # noqa: E402

import jsbsim_bridge.plant as plant_module  # noqa: E402
from jsbsim_bridge import linearise  # noqa: E402

#: 20 s at 120 Hz, a 0.01 rad doublet of 1 s half-periods: the autothrottle and the phugoid act
U = doublet(2400, 0.01, half_period_s=1.0)


def _same(a, b) -> bool:
    return all(np.array_equal(p, q) for p, q in zip(a, b))


@pytest.mark.parametrize("aircraft", ("737", "A320", "f16", "global5000"))
def test_restored_start_repeats_bit_for_bit_and_flies_as_the_retrim(aircraft, monkeypatch):
    with make_plant(aircraft) as plant:
        assert plant.start_rule.startswith("trimmed once")
        a = fly(plant, U)
        fly(plant, -U)  # a different trial in between leaves no trace
        assert _same(a, fly(plant, U))
        assert np.array_equal(a[0], [plant.trim.gamma_rad, 0.0, plant.trim.q_radps])
    monkeypatch.setattr(plant_module, "START_TOL", -1.0)  # the re-trim before every trial
    with make_plant(aircraft) as old:
        assert old.start_rule.startswith("re-trimmed before every trial")
        b = fly(old, U)
        assert _same(b, fly(old, U))
    # what differs is the initial condition's last bits: measured <= 1.3e-13 over 20 s
    assert np.max(np.abs(a[1] - b[1])) < 1e-12  # gamma, alpha - alpha_trim, q
    assert np.max(np.abs(a[2] - b[2]) / np.maximum(1.0, np.abs(b[2]))) < 1e-12  # telemetry
    assert not _same(a, b)  # (a test that can fail)


def test_a_start_the_restore_cannot_reproduce_keeps_the_retrim():
    # the c172x's propeller reaches its steady state only asymptotically: 3e-8 apart within 1 s
    with make_plant("c172x") as plant:
        assert plant.start_rule.startswith("re-trimmed before every trial (the trim restored flies")
        assert f"more than {plant_module.START_TOL:g}" in plant.start_rule
        u = doublet(600, 0.01)
        assert _same(fly(plant, u), fly(plant, u))
        assert plant.start_rule in dict(plant.facts().rows)["plant"]


def test_a_perturbed_start_returns_to_the_trim_bit_for_bit():
    with make_plant("737") as plant:
        u = doublet(600, 0.03)
        a = fly(plant, u)
        plant.set_initial_error(np.array([0.01, 0.005, 0.002, 1.0]))
        p = fly(plant, u)
        assert _same(p, fly(plant, u)) and not _same(p, a)
        assert p[0][0] == pytest.approx(plant.trim.gamma_rad + 0.01, abs=1e-9)
        plant.set_initial_error(None)
        assert _same(a, fly(plant, u))
    with make_plant("737") as fresh:
        assert _same(a, fly(fresh, u))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty linearisation cache: the folder tmp_path, nothing in memory."""
    monkeypatch.setenv(linearise.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(linearise, "_MEMORY", {})
    return tmp_path / "linearisation"


def _counting(monkeypatch) -> list:
    calls = []
    real = plant_module.reduced_model

    def counted(*args):
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(plant_module, "reduced_model", counted)
    return calls


def test_linearisation_is_kept_by_its_digest(cache, monkeypatch):
    calls = _counting(monkeypatch)
    u = doublet(600, 0.03)
    with make_plant("737") as plant:
        a = fly(plant, u)
        model = plant.linearise()
        assert len(calls) == 1 and len(list(cache.glob("*.json"))) == 1
        assert _same(a, fly(plant, u))  # the FDM restarts as it was
        assert plant.linearise() is model and len(calls) == 1
        # JSBSim's linearisation of the 737 at 200 m/s, 20,000 ft (the shared notes' table)
        assert (model.Lbar_a, model.M_alpha, model.M_q, model.M_delta) == pytest.approx(
            (0.641, -2.64, -1.03, 2.44), abs=0.01
        )
    monkeypatch.setattr(linearise, "_MEMORY", {})
    with make_plant("737") as other:  # another process: from the folder
        assert other.linearise() == model and len(calls) == 1
    monkeypatch.setattr(linearise, "_MEMORY", {})
    monkeypatch.setenv(linearise.CACHE_ENV, "")  # in memory only: computed again, the same floats
    with make_plant("737") as again:
        assert again.linearise() == model and len(calls) == 2
        assert _same(a, fly(again, u))


def test_linearisation_key_follows_what_determines_it(cache, monkeypatch):
    with (
        make_plant("737") as a,
        make_plant("737", {"aero_scale": {"CLalpha": 1.1}}) as b,
        make_plant("737", dt=1 / 240) as c,
    ):
        keys = {a._linearisation_key(), b._linearisation_key(), c._linearisation_key()}
        assert len(keys) == 3
    with make_plant("737") as again:
        assert again._linearisation_key() in keys


def test_a_damaged_cache_entry_is_computed_again(cache, monkeypatch):
    calls = _counting(monkeypatch)
    with make_plant("737") as plant:
        model = plant.linearise()
        entry = next(cache.glob("*.json"))
        entry.write_text('{"Lbar_a": "nan"')
        monkeypatch.setattr(linearise, "_MEMORY", {})
        assert plant.linearise() == model and len(calls) == 2


def test_a_sweep_gives_the_same_bytes_on_a_cold_and_a_warm_cache(cache, tmp_path, chdir_tmp):
    """A sweep case's plant flies the AILC, then the PD-ILC's design linearises it (the cache empty
    the first time): the PD-ILC's row is the same on a cold cache as on a warm one. (With the
    linearisation on the plant's own FDM this dispersed 737 differed in the 12th digit.)"""
    from ailc.cli import main

    values = {
        "plant.overrides.flight_condition.VT_mps": 197.72259775345907,
        "plant.overrides.flight_condition.altitude_ft": 18884.39311630114,
        "plant.overrides.aero_scale.CLalpha": 1.0888069853276545,
        "plant.overrides.aero_scale.Cmalpha": 1.0186666242897897,
        "plant.overrides.aero_scale.Cmde": 1.038639065148966,
        "disturbances.gust.sigma_mps": 0.37785428502277596,
        "disturbances.gust.seed": 5,
        "reference.amplitude": 0.06128038432642048,
        "controller.c1": 1.595356455036997,
    }
    sweep = tmp_path / "one.yaml"
    base = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "jsbsim_737.yaml"
    sweep.write_text(
        yaml.safe_dump({"name": "one", "base": str(base), "grid": {k: [v] for k, v in values.items()}})
    )
    rows = []
    for out in ("cold", "warm"):
        assert (
            main(
                [
                    "baselines",
                    "jsbsim_737",
                    "--sweep",
                    str(sweep),
                    "--controllers",
                    "pd_ilc",
                    "--trials",
                    "2",
                    "--workers",
                    "1",
                    "--out",
                    out,
                    "--quiet",
                ]
            )
            == 0
        )
        rows.append((chdir_tmp / out / "baselines_sweep.csv").read_bytes())
    assert len(list(cache.glob("*.json"))) >= 1 and rows[0] == rows[1]
