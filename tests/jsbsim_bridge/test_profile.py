"""Profile keys for new aircraft: optional Assumption-3 bounds, a relative speed band, a
user's own model folder (model_dir), an elevator actuator (bias, clip, lag, hysteresis)
checked in its steady state, and the shipped c172x.

Run with ``python -m pytest -m jsbsim tests/jsbsim_bridge/test_profile.py`` (deselected by default).
"""

from __future__ import annotations

import pathlib
import shutil

import pytest
import yaml
from conftest import REPO

pytestmark = pytest.mark.jsbsim

jsbsim = pytest.importorskip("jsbsim")

from ailc.cli import main  # noqa: E402
from ailc.core.errors import AILCError, ScenarioError  # noqa: E402
from jsbsim_bridge import JSBSimPlant  # noqa: E402
from jsbsim_bridge.profile import load_profile  # noqa: E402

DT = 1 / 120


def _profile(tmp_path: pathlib.Path, edit, name: str = "737", file: str = "mine.yaml") -> pathlib.Path:
    data = yaml.safe_load((REPO / "aircraft" / f"{name}.yaml").read_text())
    edit(data)
    path = tmp_path / file
    path.write_text(yaml.safe_dump(data))
    return path


def _plant(path, overrides=None) -> JSBSimPlant:
    cfg = {"aircraft": str(path)}
    if overrides:
        cfg["overrides"] = overrides
    return JSBSimPlant.from_config(cfg, dt=DT, run_dir=None, source="scenarios/s.yaml")


# ----------------------------------------------------------------------------- bounds


def test_bounds_are_optional_until_a_controller_needs_them(tmp_path, capsys):
    path = _profile(tmp_path, lambda d: d.pop("bounds"))
    assert load_profile(str(path)).bounds is None
    plant = _plant(path)
    try:
        assert not plant.facts().bounds
    finally:
        plant.close()
    assert main(["identify", str(path), "--duration", "10"]) == 0
    assert "assumption3" not in capsys.readouterr().out
    assert (
        main(
            [
                "trim",
                str(path),
                "--speeds",
                "200",
                "--altitudes",
                "20000",
                "--out",
                str(tmp_path / "tm"),
                "--quiet",
            ]
        )
        == 0
    )
    scenario = yaml.safe_load((REPO / "scenarios" / "jsbsim_737.yaml").read_text())
    scenario["plant"]["aircraft"] = str(path)  # P_from_assumption3: true needs them
    scenario["output"] = str(tmp_path / "run")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(scenario))
    assert main(["validate", str(tmp_path / "s.yaml")]) == 2
    err = capsys.readouterr().err
    assert "P_from_assumption3: the bounds of Assumption 3 lack a1_min, a1_max, a3_min, a3_max" in err


# ----------------------------------------------------------------------------- speed band


def test_relative_speed_band_follows_the_condition(tmp_path):
    def edit(d):
        for k in ("speed_min_mps", "speed_max_mps"):
            d["envelope"].pop(k)
        d["envelope"]["speed_band_mps"] = [-40.0, 40.0]

    path = _profile(tmp_path, edit)
    p = load_profile(str(path), {"flight_condition": {"VT_mps": 150.0}})
    assert (p.envelope.speed_min_mps, p.envelope.speed_max_mps) == (110.0, 190.0)
    assert p.at_condition(230.0, 10000.0).envelope.speed_max_mps == 270.0
    plant = _plant(path, {"flight_condition": {"VT_mps": 160.0}})
    try:
        assert plant.trim.VT_mps == pytest.approx(160.0)
    finally:
        plant.close()


def test_absolute_band_outside_the_condition_names_both_keys():
    with pytest.raises(ScenarioError) as info:
        load_profile("737", {"flight_condition": {"VT_mps": 140.0}}, source="scenarios/s.yaml")
    err = info.value
    assert (err.source, err.key) == ("scenarios/s.yaml", "plant.overrides.flight_condition.VT_mps")
    assert "[envelope.speed_min_mps, envelope.speed_max_mps] = [150, 250] m/s" in err.message
    assert "envelope.speed_band_mps" in err.message


@pytest.mark.parametrize(
    "envelope, key, match",
    [
        (
            {"speed_band_mps": [-40, 40]},
            "envelope.speed_min_mps",
            r"either envelope.speed_band_mps .* not both",
        ),
        (
            {"speed_band_mps": [10, 40], "speed_min_mps": None, "speed_max_mps": None},
            "envelope.speed_band_mps",
            r"with low <= 0 <= high, got \[10, 40\]",
        ),
        ({"speed_min_mps": None}, "envelope.speed_min_mps", r"missing: give envelope.speed_min_mps"),
    ],
)
def test_speed_band_errors(tmp_path, envelope, key, match):
    path = _profile(tmp_path, lambda d: d["envelope"].update(envelope))
    with pytest.raises(ScenarioError, match=match) as info:
        load_profile(str(path))
    assert info.value.key == key


# ----------------------------------------------------------------------------- model_dir


def test_model_dir_relative_to_the_profile(tmp_path):
    src = pathlib.Path(jsbsim.get_default_root_dir()) / "aircraft" / "737"
    shutil.copytree(src, tmp_path / "models" / "737")
    path = _profile(tmp_path, lambda d: d.update(model_dir="models/737"))
    prof = load_profile(str(path))
    assert prof.model_dir == str(tmp_path / "models" / "737")
    assert prof.model_file() == tmp_path / "models" / "737" / "737.xml"
    plant = _plant(path)
    bundled = _plant(REPO / "aircraft" / "737.yaml")
    try:
        assert plant.trim.alpha_rad == bundled.trim.alpha_rad  # the same model, bit for bit
        private = plant._work / "aircraft" / "737" / "737.xml"
        assert 'port="5137"' not in private.read_text() and 'port="5137"' in (src / "737.xml").read_text()
    finally:
        plant.close()
        bundled.close()
    # a change in the user's folder is a change of what the plant flies (the resume digest)
    shutil.copytree(src, tmp_path / "edited" / "737")
    with open(tmp_path / "edited" / "737" / "737.xml", "a") as f:
        f.write("<!-- edited -->\n")
    edited = _profile(tmp_path, lambda d: d.update(model_dir="edited/737"), file="edited.yaml")
    assert (
        JSBSimPlant.provenance({"aircraft": str(path)})["model_files"]
        != JSBSimPlant.provenance({"aircraft": str(edited)})["model_files"]
    )


def test_model_dir_errors(tmp_path):
    path = _profile(tmp_path, lambda d: d.update(model_dir="nowhere"))
    match = r"no folder .*nowhere \(a JSBSim aircraft folder holding 737.xml"
    with pytest.raises(ScenarioError, match=match) as info:
        load_profile(str(path))
    assert info.value.key == "model_dir"
    (tmp_path / "empty").mkdir()
    path = _profile(tmp_path, lambda d: d.update(model_dir="empty"))
    with pytest.raises(ScenarioError, match=r"JSBSim has no aircraft '737' \(no .*empty/737.xml\)"):
        load_profile(str(path))


# ----------------------------------------------------------------------------- actuator, c172x


def test_c172x_profile_builds_trims_and_holds_level(tmp_path):
    plant = JSBSimPlant.from_config({"aircraft": "c172x"}, dt=DT, run_dir=None, source="s")
    try:
        el = plant.profile.elevator
        actuator = (el.bias_rad, el.clip_rad, el.lag_per_s, el.hysteresis_rad)
        assert actuator == (0.002, (-0.34, 0.34), 60.0, 0.05)
        assert plant.trim.VT_mps == pytest.approx(50.0)
        u_min, u_max = plant.u_range()
        assert u_max == pytest.approx(0.34 - el.sign * plant.trim.elevator_pos_rad)
        # u = 0 keeps the trimmed elevator (the bias is not added twice), and the wing leveler
        # keeps the aircraft from rolling off: gamma stays within 0.01 rad for 10 s
        import numpy as np

        from ailc.commands.identify.fit import fly_open_loop

        x, telem, n = fly_open_loop(plant, np.zeros(1200))
        assert n == 1200
        assert np.max(np.abs(telem[:, plant.telemetry_labels.index("elevator")])) <= 1e-12
        assert np.max(np.abs(x[:, 0])) < 0.01
    finally:
        plant.close()


@pytest.mark.parametrize(
    "change, match",
    [
        (
            {"bias_rad": 0.0},
            r"at elevator-cmd-norm \+ pitch-trim-cmd-norm = -0.5 the model gives "
            r"elevator-pos-rad -0.2423, the profile -0.2443",
        ),
        (
            {"hysteresis_rad": 0.0},
            r"= 0 held for 1 s the model gives elevator-pos-rad 0.027, "
            r".*tolerance 1e-06 rad",
        ),
        (
            {"clip_rad": None, "nose_up_limit_rad": 0.3, "nose_down_limit_rad": 0.3},
            r"= -1.5 the model gives "
            r"elevator-pos-rad -0.34,",
        ),
    ],
)
def test_actuator_keys_are_checked_against_the_model(tmp_path, change, match):
    path = _profile(tmp_path, lambda d: d["elevator"].update(change), name="c172x")
    with pytest.raises(ScenarioError, match=match) as info:
        _plant(path)
    assert info.value.source.endswith("mine.yaml")


def test_c172x_trim_failure_says_why():
    r = JSBSimPlant.trim_condition({"aircraft": "c172x"}, 20.0, 4000.0)
    assert not r.trimmed and "not trimmable" in r.reason
    with pytest.raises(AILCError):
        JSBSimPlant.from_config(
            {"aircraft": "c172x", "overrides": {"flight_condition": {"VT_mps": 20.0}}},
            dt=DT,
            run_dir=None,
            source="s",
        )
