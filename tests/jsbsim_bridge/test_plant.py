"""The JSBSim plant: trim, Assumption 5 resets, autothrottle, elevator mapping, sockets, profiles.

Run with ``python -m pytest -m jsbsim tests/jsbsim_bridge/test_plant.py`` (deselected by default).
"""

from __future__ import annotations

import math
import os
import pathlib
import re
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml
from conftest import REPO

pytestmark = pytest.mark.jsbsim

jsbsim = pytest.importorskip("jsbsim")

from ailc.core.errors import AILCError, ScenarioError  # noqa: E402
from ailc.plants.base import check_plant  # noqa: E402
from jsbsim_bridge import JSBSimPlant  # noqa: E402
from jsbsim_bridge.envelope import STATUS_ALPHA_LOW  # noqa: E402
from jsbsim_bridge.fdm import STRIPPED_ELEMENTS  # noqa: E402

AIRCRAFT = ("737", "A320", "f16", "global5000")
#: trimmed alpha (deg) at 200 m/s, 20,000 ft, level (shared notes; measured 1.867, 1.640, 2.316, 3.867)
ALPHA_TRIM_DEG = {"737": 1.88, "A320": 1.65, "f16": 2.33, "global5000": 3.88}
from support_jsbsim import DT, doublet, fly, make_plant  # noqa: E402


@pytest.fixture(scope="module")
def b737():
    with make_plant("737") as plant:
        yield plant


# ----------------------------------------------------------------------------- trim


@pytest.mark.parametrize("aircraft", AIRCRAFT)
def test_trim_each_profile_and_contract(aircraft):
    with make_plant(aircraft) as plant:
        f = plant.facts()
        assert f.details["model"] == aircraft
        shipped_file = (REPO / "aircraft" / f"{aircraft}.yaml").resolve()
        assert pathlib.Path(f.source).resolve() == shipped_file and f.details["aircraft"] == f.source
        assert f.kind == "jsbsim" and f.label == f"JSBSim {aircraft}" and f.dt == DT
        d = f.trim
        for key in (
            "VT_trim",
            "altitude_trim_m",
            "altitude_trim_ft",
            "gamma_trim",
            "alpha_trim",
            "theta_trim",
            "elevator_trim",
            "throttle_trim",
        ):
            assert math.isfinite(d[key]), key
        assert d["VT_trim"] == pytest.approx(200.0, abs=1e-6)
        assert d["altitude_trim_ft"] == pytest.approx(20000.0, abs=1e-3)
        assert abs(d["gamma_trim"]) < 1e-6
        assert math.degrees(d["alpha_trim"]) == pytest.approx(ALPHA_TRIM_DEG[aircraft], abs=0.05)
        assert 0.0 < d["throttle_trim"] < 1.0
        assert f.u_range[0] < 0.0 < f.u_range[1]
        assert tuple(f.u_range) == (f.details["elevator"]["u_min_rad"], f.details["elevator"]["u_max_rad"])
        assert set(f.bounds.as_dict()) == {"a1_min", "a1_max", "a3_min", "a3_max"}
        check_plant(plant)


def test_failed_trim_is_an_error_naming_aircraft_and_condition():
    over = {"flight_condition": {"VT_mps": 300.0}, "envelope": {"speed_max_mps": 350.0}}
    with pytest.raises(AILCError, match=r"could not trim the 737 at VT 300 m/s, 20000 ft"):
        make_plant("737", over)


# ----------------------------------------------------------------------------- Assumption 5


def test_reset_gives_bit_identical_trials(b737):
    u = doublet(600, 0.03)
    a = fly(b737, u)
    fly(b737, -2 * u)  # a different trial in between must leave no trace
    b = fly(b737, u)
    for p, q in zip(a, b):
        assert np.array_equal(p, q)
    assert np.array_equal(a[0], [b737.trim.gamma_rad, 0.0, b737.trim.q_radps])


def test_reset_bit_identical_on_f16_with_rate_limit():
    with make_plant("f16") as plant:
        u = doublet(240, 0.05, half_period_s=0.5)
        a, b = fly(plant, u), fly(plant, u)
        for p, q in zip(a, b):
            assert np.array_equal(p, q)


# ----------------------------------------------------------------------------- autothrottle


@pytest.mark.parametrize("aircraft", ("737", "A320"))
def test_autothrottle_holds_airspeed_under_doublet(aircraft):
    with make_plant(aircraft) as plant:
        _, xs, telem = fly(plant, doublet(1200, 0.03))
        vt = telem[:, 0]
        assert np.max(np.abs(vt - plant.trim.VT_mps)) < 1.0
        assert np.ptp(telem[:, 3]) > 0.01  # the throttle did work
        assert np.max(np.abs(xs[:, 0])) > math.radians(0.3)  # the doublet moved gamma


def test_autothrottle_is_what_holds_the_speed(b737):
    """A 2 s pitch-up (a climb): the PI holds VT some 10x better than a fixed throttle."""
    u = np.r_[np.full(240, 0.01), np.zeros(960)]
    _, _, held = fly(b737, u)
    with make_plant("737", {"autothrottle": {"kp": 0.0, "ki": 0.0}}) as fixed_throttle:
        _, _, free = fly(fixed_throttle, u)
    dv_held = np.max(np.abs(held[:, 0] - b737.trim.VT_mps))
    dv_free = np.max(np.abs(free[:, 0] - b737.trim.VT_mps))
    assert dv_held < 0.2 and dv_free > 4 * dv_held


# ----------------------------------------------------------------------------- elevator


@pytest.mark.parametrize("aircraft", AIRCRAFT)
def test_positive_u_pitches_nose_up(aircraft):
    with make_plant(aircraft) as plant:
        _, xs, telem = fly(plant, np.full(60, 0.02))  # 0.5 s of +0.02 rad
        assert xs[-1, 2] > 0.005  # q rises
        assert telem[-1, 2] > plant.trim.theta_rad + 0.001  # theta rises
        assert xs[-1, 1] > 0.0  # alpha rises


@pytest.mark.parametrize("aircraft", AIRCRAFT)
def test_applied_deflection_equals_limited_u(aircraft):
    """The read-back elevator (telemetry) is u after the bridge's limiter: the limits are the real ones."""
    with make_plant(aircraft) as plant:
        lim = plant.facts().details["elevator"]
        u = doublet(240, 0.02, half_period_s=0.25)
        _, _, telem = fly(plant, u)
        unsat = telem[:, 5] == 0.0
        assert np.max(np.abs(telem[unsat, 4] - u[unsat])) < 1e-12
        assert lim["u_min_rad"] < telem[:, 4].min() and telem[:, 4].max() < lim["u_max_rad"]


@pytest.mark.parametrize("aircraft,u", [("737", 1.0), ("737", -1.0), ("A320", -1.0), ("f16", -1.0)])
def test_large_u_is_clipped_at_the_profile_limit_and_flagged(aircraft, u):
    with make_plant(aircraft) as plant:
        el = plant.facts().details["elevator"]
        _, _, telem = fly(plant, np.r_[np.full(30, u), np.zeros(30)])
        limit = el["u_max_rad"] if u > 0 else el["u_min_rad"]
        held = telem[20:30]  # after any rate limit has settled
        assert np.allclose(held[:, 4], limit, atol=1e-12)
        assert np.all(telem[:30, 5] == 1.0)
        surface_up = -(plant.facts().trim["elevator_trim"]) + held[0, 4]  # absolute nose-up deflection
        absolute = el["nose_up_limit_rad"] if u > 0 else -el["nose_down_limit_rad"]
        assert surface_up == pytest.approx(absolute, abs=1e-12)


def test_f16_rate_limit_is_applied_and_flagged():
    with make_plant("f16") as plant:
        rate = plant.facts().details["elevator"]["rate_limit_radps"]
        _, _, telem = fly(plant, np.full(6, 0.1))
        assert telem[0, 4] == pytest.approx(rate * DT, rel=1e-9)
        assert np.all(np.diff(telem[:4, 4]) == pytest.approx(rate * DT, rel=1e-9))
        assert telem[0, 5] == 1.0 and telem[-1, 5] == 0.0


def test_envelope_exit_status_and_message():
    with make_plant("f16") as plant:
        plant.reset()
        step, handle, params = plant.kernel()
        x, telem = np.empty(3), np.zeros((600, 6))
        for n in range(600):
            status = step(handle, params, -0.2, n, x, telem)
            if status:
                break
        assert status == STATUS_ALPHA_LOW
        assert re.fullmatch(
            r"alpha -0\.2\d\d rad below the envelope's -0\.200 rad", plant.status_message(status)
        )


# ----------------------------------------------------------------------------- sockets and files


def _inet_socket_inodes() -> set[int]:
    """Inodes of this process's open IPv4/IPv6 sockets (TCP, UDP, raw)."""
    table = set()
    for name in ("tcp", "tcp6", "udp", "udp6", "raw", "raw6"):
        path = pathlib.Path("/proc/net") / name
        if path.exists():
            for line in path.read_text().splitlines()[1:]:
                table.add(int(line.split()[9]))
    mine = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        m = re.fullmatch(r"socket:\[(\d+)\]", target)
        if m:
            mine.add(int(m.group(1)))
    return mine & table


@pytest.mark.skipif(not pathlib.Path("/proc/self/fd").is_dir(), reason="needs Linux /proc")
def test_737_opens_no_network_socket(tmp_path):
    stock = pathlib.Path(jsbsim.get_default_root_dir()) / "aircraft" / "737" / "737.xml"
    assert '<input port="5137"' in stock.read_text()  # the hazard exists in the stock model
    before = _inet_socket_inodes()
    with JSBSimPlant.from_config({"aircraft": "737"}, dt=DT, run_dir=tmp_path, source="s.yaml") as plant:
        fly(plant, doublet(240, 0.02))
        fly(plant, doublet(240, 0.02))
        assert _inet_socket_inodes() - before == set()
        private = ET.parse(plant._work / "aircraft" / "737" / "737.xml").getroot()
        assert not [child.tag for child in private if child.tag in STRIPPED_ELEMENTS]
    assert list(tmp_path.iterdir()) == []  # nothing written to the run folder


def test_global5000_writes_no_csv(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    package = pathlib.Path(jsbsim.get_default_root_dir())
    before = set(package.rglob("*.csv"))
    with make_plant("global5000") as plant:
        fly(plant, np.zeros(120))
    assert set(package.rglob("*.csv")) == before
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- profiles


def _profile_copy(tmp_path: pathlib.Path, edit) -> str:
    data = yaml.safe_load((REPO / "aircraft" / "737.yaml").read_text())
    edit(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def _expect(cfg: dict, source: str, key: str, match: str, build: bool = False):
    with pytest.raises(ScenarioError) as info:
        if build:
            JSBSimPlant.from_config(cfg, dt=DT, run_dir=None, source="scenarios/s.yaml")
        else:
            JSBSimPlant.validate_config("plant", cfg)
    err = info.value
    if err.source is None:  # a scenario error: parse_scenario names the scenario's file
        err = err.with_source("scenarios/s.yaml")
    assert (err.source, err.key) == (source, key), str(err)
    assert re.search(match, err.message), str(err)
    return err


def test_profile_unknown_model(tmp_path):
    path = _profile_copy(tmp_path, lambda d: d.update(model="no-such-jet"))
    _expect({"aircraft": path}, path, "model", r"JSBSim has no aircraft 'no-such-jet'")


def test_profile_unknown_key(tmp_path):
    path = _profile_copy(tmp_path, lambda d: d["autothrottle"].update(kd=0.1))
    _expect({"aircraft": path}, path, "autothrottle.kd", r"unknown key")


def test_profile_bad_value_message(tmp_path):
    path = _profile_copy(tmp_path, lambda d: d["autothrottle"].update(kp=-1))
    err = _expect({"aircraft": path}, path, "autothrottle.kp", r"must be >= 0, got -1")
    assert str(err) == f"{path}: autothrottle.kp: must be >= 0, got -1"


def test_profile_missing_key(tmp_path):
    path = _profile_copy(tmp_path, lambda d: d["envelope"].pop("min_agl_m"))
    _expect({"aircraft": path}, path, "envelope.min_agl_m", r"missing")


def test_missing_profile_and_bad_plant_keys():
    _expect(
        {"aircraft": "aircraft/x.yaml"},
        "scenarios/s.yaml",
        "plant.aircraft",
        r"no such aircraft profile: .*aircraft/x.yaml",
    )
    _expect(
        {"aircraft": "x"},
        "scenarios/s.yaml",
        "plant.aircraft",
        r"no shipped aircraft profile 'x' \(shipped: 737",
    )
    _expect({"aircraft": "737", "seed": 1}, "scenarios/s.yaml", "plant.seed", r"unknown key")
    _expect({}, "scenarios/s.yaml", "plant.aircraft", r"missing")


def test_override_errors_name_the_scenario():
    base = {"aircraft": "737"}
    _expect(
        {**base, "overrides": {"envelope": {"alpha_max": 0.3}}},
        "scenarios/s.yaml",
        "plant.overrides.envelope.alpha_max",
        r"unknown key",
    )
    _expect(
        {**base, "overrides": {"model": "nope"}},
        "scenarios/s.yaml",
        "plant.overrides.model",
        r"no aircraft 'nope'",
    )
    _expect(
        {**base, "overrides": {"envelope": {"alpha_max_rad": -0.2}}},
        "scenarios/s.yaml",
        "plant.overrides.envelope.alpha_max_rad",
        r"must be > envelope.alpha_min_rad",
    )


def test_elevator_limit_beyond_the_mapping_is_rejected():
    _expect(
        {"aircraft": "737", "overrides": {"elevator": {"nose_up_limit_rad": 0.4}}},
        "scenarios/s.yaml",
        "plant.overrides.elevator.nose_up_limit_rad",
        r"beyond what the elevator mapping reaches",
    )


def test_wrong_elevator_mapping_is_caught_against_the_model(tmp_path):
    def edit(d):
        d["model"] = "A320"  # 737 mapping on the A320

    path = _profile_copy(tmp_path, edit)
    _expect({"aircraft": path}, path, "elevator", r"does not match JSBSim model 'A320'", build=True)


def test_unknown_property_is_rejected(tmp_path):
    path = _profile_copy(tmp_path, lambda d: d.update(properties={"fcs/no-such-switch": 1}))
    _expect({"aircraft": path}, path, "properties.fcs/no-such-switch", r"has no such property", build=True)


def test_profile_by_shipped_name_or_by_path_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    JSBSimPlant.validate_config("plant", {"aircraft": "f16"})
    shutil.copy(REPO / "aircraft" / "f16.yaml", tmp_path / "mine.yaml")
    JSBSimPlant.validate_config("plant", {"aircraft": "mine.yaml"})
