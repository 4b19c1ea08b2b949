"""Least-squares identification recovers the reduced model's own parameters; ``ailc.identify``
in memory writes nothing, its ``out`` and ``save`` write the file ``ailc identify --out`` writes,
bad input is the command's one-line message (on the reduced model: cheap)."""

import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import write_yaml

import ailc
from ailc.cli import main
from ailc.commands.identify.fit import fit_reduced, fly_open_loop, multistep, replay, yaml_text
from ailc.core.errors import AILCError
from ailc.plants.reduced import ModelParams, ReducedPlant
from ailc.scenario.file import parse_scenario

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


# --- ailc.identify: the function and its result ---------------------------------------------------

#: a short excitation (s): the reduced model at dt = 1 ms, 10 000 samples a flight
SHORT = 10.0


def test_identify_in_memory_writes_nothing_and_is_what_the_command_prints(tiny, chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    r = ailc.identify(str(f), duration=SHORT)
    assert sorted(os.listdir(chdir_tmp)) == ["s.yaml"] and r.file is None and r.paths == {}
    assert r.text == yaml_text(r.identification, str(f)) and r.target == str(f)
    model = ModelParams.from_mapping(tiny["plant"]["params"])
    assert r.identification.twin() == ("linearisation", model)  # the reduced model's own parameters
    assert r.summary() == r.identification.to_json() == yaml.safe_load(yaml.safe_dump(r.summary()))
    assert r.exit_code == 0 and not r.missed and r.headline == f"{f}: linearisation: {model.summary()}"
    assert repr(r) == f"IdentifyResult({r.headline}; in memory)"
    table = r.to_pandas()
    assert list(table.index) == ["linearisation", "least_squares"]
    assert table.loc["linearisation", "M_delta"] == model.M_delta
    assert table.loc["least_squares", "Lbar_a"] == r.identification.least_squares.params.Lbar_a
    assert main(["identify", str(f), "--duration", str(SHORT)]) == 0
    assert capsys.readouterr().out == r.text  # the command prints the function's YAML


def test_identify_out_and_save_write_the_file_the_command_writes(tiny, chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    assert main(["identify", str(f), "--duration", str(SHORT), "--out", "cli.yaml"]) == 0
    printed = capsys.readouterr().out
    r = ailc.identify(f, duration=SHORT, out=chdir_tmp / "api.yaml")
    assert r.file == chdir_tmp / "api.yaml" and r.paths == {"file": r.file}
    saved = ailc.identify(str(f), duration=SHORT).save("saved.yaml")
    assert saved.file == Path("saved.yaml")
    cli = (chdir_tmp / "cli.yaml").read_text()
    assert cli == printed == r.text == (chdir_tmp / "api.yaml").read_text() == Path("saved.yaml").read_text()
    with pytest.raises(AILCError, match=r"^\.: is a folder; give a file name$"):
        saved.save(".")


def test_identify_takes_a_scenario(tiny, chdir_tmp):
    s = parse_scenario(tiny, "tiny.yaml")
    s.source = "tiny.yaml"
    r = ailc.identify(s, duration=SHORT)
    assert r.target == "tiny.yaml" and r.text.startswith("# ailc identify tiny.yaml\n")
    assert r.identification.linearisation == ModelParams.from_mapping(tiny["plant"]["params"])


@pytest.mark.parametrize(
    "options, message",
    [
        ({"duration": 5.0}, "--duration: must be a number of seconds >= 10"),
        ({"amplitude": 0.5}, "--amplitude: must be > 0 and <= 0.2 rad"),
        ({"duration": "long"}, "--duration: a number, got 'long'"),
        ({"out": ""}, "--out: must not be empty"),
        ({"out": "."}, ".: is a folder; give a file name"),
        ({"out": ailc.AUTO}, "out: ailc identify has no default file"),
    ],
    ids=["duration", "amplitude", "not-a-number", "out-empty", "out-folder", "out-auto"],
)
def test_identify_refuses_bad_input_before_the_work(tiny, chdir_tmp, monkeypatch, options, message):
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    monkeypatch.setattr("ailc.commands.identify.target_of", lambda *a, **k: pytest.fail("ran first"))
    with pytest.raises(AILCError) as err:
        ailc.identify(str(f), **options)
    assert str(err.value).startswith(message)
    assert sorted(os.listdir(chdir_tmp)) == ["s.yaml"]


def test_identify_an_unknown_target_is_the_commands_message(chdir_tmp):
    with pytest.raises(AILCError, match="^nope: no shipped aircraft profile of that name"):
        ailc.identify("nope")


def test_a_plant_that_states_no_airspeed_is_refused_in_one_line():
    """A plug-in plant with neither a trimmed V_T nor a reduced model: the fit's lift terms need
    V_T, so identification says so instead of dividing by None (a TypeError before)."""
    import dataclasses

    from ailc.commands.identify.fit import identify_plant

    class Anonymous(ReducedPlant):
        def facts(self, **kw):
            return dataclasses.replace(super().facts(**kw), model=None, trim={})

    plant = Anonymous(TRUE, dt=1 / 120, x0=(0.0, 0.0, 0.0), horizon=12.0)
    with pytest.raises(AILCError, match=r"states no trimmed airspeed \(VT_trim\) nor a reduced model"):
        identify_plant(plant, T=10.0)
