"""ailc init: the starting scenario's rules reproduce jsbsim_737.yaml from the 737's model; what it
writes validates without warnings and learns (reduced model in CI, the 737 behind the marker);
it refuses to overwrite. And the diagnosis of a stopped trial names the reference when the
reference asks more than the plant can deliver (the rule ailc validate warns with)."""

from __future__ import annotations

import pytest
import yaml
from conftest import REPO, write_yaml
from support import warnings_of as _warnings

import ailc
from ailc.cli import main
from ailc.commands.init.starter import controller_block, design, reference_arg
from ailc.core.errors import AILCError
from ailc.flying.campaign import run_campaign
from ailc.judging.advice import reference_limits
from ailc.judging.verdicts import diagnose
from ailc.plants.facts import ModelParams
from ailc.scenario.file import load_scenario

# the 737's linearisation at 200 m/s, 20,000 ft (ailc identify 737), as a reduced plant
P737 = {
    "Lbar_a": 0.641063,
    "Lbar_0": 0.0490332,
    "M_alpha": -2.63519,
    "M_q": -1.03031,
    "M_delta": 2.43632,
    "VT": 200.0,
    "g": 9.80665,
}
TARGET = {
    "name": "reduced_737",
    "plant": {"type": "reduced", "params": P737},
    "reference": {"amplitude": 0.01, "period": 10.0},
    "time": {"T": 20.0, "dt": 1 / 120},
    "controller": {
        "c1": 1,
        "c2": 1,
        "c3": 1,
        "G1": 1,
        "G2": 1,
        "G3": 1,
        "G4": 1,
        "G5": 1,
        "G6": 1,
        "G7": 1,
        "G8": 1,
        "delta_k": {"a": 1, "l": 2},
    },
    "trials": 1,
}


def _init(tmp_path, capsys, *extra) -> tuple:
    target = write_yaml(tmp_path / "target.yaml", TARGET)
    out = tmp_path / "start.yaml"
    assert main(["init", str(target), "--out", str(out), *extra]) == 0
    _, err = capsys.readouterr()
    return out, err


def test_the_rules_reproduce_jsbsim_737_from_the_737s_model(tmp_path, capsys):
    out, err = _init(tmp_path, capsys)
    assert err == ""
    mine, shipped = load_scenario(out), load_scenario(REPO / "scenarios" / "jsbsim_737.yaml")
    assert mine.data["reference"] == shipped.data["reference"]
    assert (mine.T, mine.dt) == (shipped.T, shipped.dt)
    a, b = dict(mine.data["controller"]), dict(shipped.data["controller"])
    assert a.pop("bounds") == {"a1_min": 0.385, "a1_max": 0.897, "a3_min": 1.46, "a3_max": 3.41}
    assert a == b  # gains, networks, filter, Delta_k, projection
    assert (mine.max_abs_u, mine.max_abs_x) == (shipped.max_abs_u, shipped.max_abs_x)
    # the controller block ailc explain flies in place of a failing design is the one written
    d = design(ModelParams(**P737), reference_arg(None, tmp_path), None, 1 / 120, 0.0)
    assert yaml.safe_load(out.read_text())["controller"] == controller_block(d)


def test_every_value_carries_its_rule_and_the_file_validates_silently(tmp_path, capsys):
    out, _ = _init(tmp_path, capsys, "--reference", "{amplitude: 0.03, period: 30}")
    text = out.read_text()
    assert text.startswith("# yaml-language-server: $schema=")
    for key in ("c1", "c2", "c3", "gamma", "alpha", "q", "time", "derivative", "bounds", "divergence"):
        line = next(x for x in text.splitlines() if x.strip().startswith(f"{key}:"))
        assert "   # " in line, line
    s = load_scenario(out)
    assert s.T == 30.0 and s.controller.ranges["time"] == (0.0, 30.0)  # the time network covers [0, T]
    assert main(["validate", str(out)]) == 0
    assert capsys.readouterr().err == ""


def test_init_refuses_to_overwrite_without_force(tmp_path, capsys):
    out, _ = _init(tmp_path, capsys)
    before = out.read_text()
    assert main(["init", str(tmp_path / "target.yaml"), "--out", str(out)]) == 2
    assert "exists; give --force" in capsys.readouterr().err
    assert out.read_text() == before
    assert main(["init", str(tmp_path / "target.yaml"), "--out", str(out), "--force", "--T", "10"]) == 0
    assert load_scenario(out).T == 10.0


def test_a_bad_reference_argument_is_one_line_and_writes_nothing(tmp_path, capsys):
    target = write_yaml(tmp_path / "target.yaml", TARGET)
    out = tmp_path / "start.yaml"
    assert main(["init", str(target), "--out", str(out), "--reference", "{amplitude: 0.03, perod: 30}"]) == 2
    assert "--reference: reference.perod: unknown key" in capsys.readouterr().err
    assert not out.exists()


def test_init_output_learns_on_the_reduced_model(tmp_path, capsys):
    out, _ = _init(tmp_path, capsys)
    s = load_scenario(out).with_overrides({"trials": 5})
    rows = run_campaign(s).rows
    assert len(rows) == 5 and not any(r["diverged"] for r in rows)
    assert rows[-1]["rms_z1"] < 0.2 * rows[0]["rms_z1"]


def test_a_reference_beyond_the_plant_is_named_in_the_diagnosis(tmp_path, capsys):
    out, err = _init(tmp_path, capsys, "--reference", "{amplitude: 0.26, period: 2}")  # 15 deg at 2 s
    assert "warning: reference: flying it through the identified short period" in err
    s = load_scenario(out).with_overrides({"trials": 2})
    result = run_campaign(s)
    assert result.status == "diverged"
    found = diagnose(result, s)["reference"]
    assert found.verdict == "no" and "the reference asks more than the plant can deliver" in found.text
    assert "needs u from" in found.text and found.numbers["reference_beyond_plant"] is True
    assert "not the design" not in found.text and "cause" not in found.text  # (a cause needs a re-flight)


def test_a_stop_the_reference_does_not_cause_is_not_blamed_on_it(tmp_path, capsys):
    out, _ = _init(tmp_path, capsys)
    s = load_scenario(out).with_overrides({"trials": 1, "controller.c3": 500.0})  # unstable at 120 Hz
    result = run_campaign(s)
    assert result.status == "diverged"
    assert reference_limits(s, result.facts, result.facts.model) == []
    found = diagnose(result, s)["reference"]
    assert found.verdict == "yes" and "within what the plant can deliver" in found.text
    assert "cause" not in found.text  # (a cause needs a re-flight)


def test_no_reference_finding_when_nothing_stopped(tmp_path, capsys):
    out, _ = _init(tmp_path, capsys)
    s = load_scenario(out).with_overrides({"trials": 2})
    assert "reference" not in [f.key for f in diagnose(run_campaign(s), s).findings]


@pytest.mark.jsbsim
def test_init_on_the_737_validates_silently_and_learns(tmp_path, capsys):
    pytest.importorskip("jsbsim")
    out = tmp_path / "init_737.yaml"
    assert main(["init", "737", "--out", str(out)]) == 0
    assert capsys.readouterr().err == ""
    raw = yaml.safe_load(out.read_text())
    assert raw["plant"] == {"type": "jsbsim", "aircraft": "737"}
    s = load_scenario(out)
    assert _warnings(s) == []
    rows = run_campaign(s.with_overrides({"trials": 4})).rows
    assert rows[-1]["rms_z1"] < 0.5 * rows[0]["rms_z1"]


@pytest.mark.jsbsim
def test_jsbsim_envelope_exit_names_the_reference(tmp_path):
    pytest.importorskip("jsbsim")
    s = load_scenario(REPO / "scenarios" / "jsbsim_737.yaml").with_overrides(
        {"reference.amplitude": 0.26, "reference.period": 10.0, "trials": 1}
    )  # 15 deg at 10 s
    result = run_campaign(s)
    assert result.status == "diverged"
    found = diagnose(result, s)["reference"]
    assert found.verdict == "no" and "more than the envelope leaves" in found.text


def test_the_envelope_alpha_survives_a_saved_result():
    from ailc.plants.facts import PlantFacts

    facts = PlantFacts(
        kind="jsbsim", label="JSBSim 737", dt=1 / 120, u_range=(-0.3, 0.3), alpha_range=(-0.18, 0.17)
    )
    assert PlantFacts.from_json(facts.to_json()) == facts


@pytest.mark.jsbsim
def test_init_names_a_profile_file_relative_to_the_scenario(tmp_path, capsys):
    pytest.importorskip("jsbsim")
    (tmp_path / "prof").mkdir()
    profile = tmp_path / "prof" / "my737.yaml"
    profile.write_text((REPO / "aircraft" / "737.yaml").read_text())
    out = tmp_path / "s" / "start.yaml"
    assert main(["init", str(profile), "--out", str(out)]) == 0
    assert yaml.safe_load(out.read_text())["plant"] == {"type": "jsbsim", "aircraft": "../prof/my737.yaml"}
    assert load_scenario(out).plant["aircraft"] == str(profile)


# --- ailc.init: the library function --------------------------------------------------------------


def test_in_memory_writes_nothing_and_is_the_commands_default_file(tmp_path, monkeypatch, capsys):
    target = write_yaml(tmp_path / "target.yaml", TARGET)
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")
    r = ailc.init(target)
    assert list((tmp_path / "work").iterdir()) == [] and r.path is None and r.paths == {}
    assert main(["init", str(target)]) == 0
    out, err = capsys.readouterr()
    written = tmp_path / "work" / "init_target.yaml"
    assert written.read_text() == r.text and err == "" and r.warnings == ()
    assert out == (
        "init_target.yaml: a starting scenario (each value's rule beside it); "
        "fly it with ailc run init_target.yaml\n"
    )
    assert r.scenario.name == "init_target" and r.scenario.controller_type == "ailc" and r.exit_code == 0
    assert r.design.values["c1"] == 2.0 and r.model.M_delta == P737["M_delta"] and "in memory" in repr(r)
    # out=AUTO is that file; an existing one is refused unless force, and left as it was
    with pytest.raises(AILCError, match="init_target.yaml: exists; give --force to replace it"):
        ailc.init(target, out=ailc.AUTO)
    assert ailc.init(target, out=ailc.AUTO, force=True).path == written.relative_to(tmp_path / "work")
    # saved elsewhere: what the command writes there (the editor line relative to that file)
    saved = r.save(tmp_path / "deep" / "s.yaml")
    assert main(["init", str(target), "--out", str(tmp_path / "cli.yaml")]) == 0
    assert saved.path.read_text() == saved.text and saved.scenario.source == str(tmp_path / "deep" / "s.yaml")
    assert saved.text == (tmp_path / "cli.yaml").read_text()  # (the schema's path: absolute outside the repo)
    with pytest.raises(AILCError, match="exists; give --force"):
        r.save(saved.path)


def test_a_reference_mapping_is_its_yaml_text_and_a_scenario_its_file(tmp_path, monkeypatch):
    target = write_yaml(tmp_path / "target.yaml", TARGET)
    monkeypatch.chdir(tmp_path)
    as_text = ailc.init(str(target), reference="{amplitude: 0.03, period: 30}", T=30.0)
    as_map = ailc.init(ailc.load(target), reference={"amplitude": 0.03, "period": 30}, T=30.0)
    assert as_map.text == as_text.text and as_map.scenario.T == 30.0
    with pytest.raises(AILCError, match="--T: must be a number of seconds > 0, got -1"):
        ailc.init(target, T=-1.0)
    with pytest.raises(AILCError, match="--reference: reference.perod: unknown key"):
        ailc.init(target, reference={"amplitude": 0.03, "perod": 30})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["target.yaml"]


@pytest.mark.jsbsim
def test_a_saved_starter_names_its_profile_relative_to_where_it_is_saved(tmp_path, capsys):
    pytest.importorskip("jsbsim")
    (tmp_path / "prof").mkdir()
    profile = tmp_path / "prof" / "my737.yaml"
    profile.write_text((REPO / "aircraft" / "737.yaml").read_text())
    assert main(["init", str(profile), "--out", str(tmp_path / "s" / "start.yaml")]) == 0
    saved = ailc.init(profile).save(tmp_path / "t" / "start.yaml")
    assert saved.text == (tmp_path / "s" / "start.yaml").read_text()
    assert yaml.safe_load(saved.text)["plant"] == {"type": "jsbsim", "aircraft": "../prof/my737.yaml"}
    assert saved.scenario.plant["aircraft"] == str(profile)
