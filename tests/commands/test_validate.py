"""``ailc.validate``: the result says what ``ailc validate`` prints (the OK line, the warnings) and
what was checked (the Scenario and its plant, a sweep's cases); it writes nothing; a file that fails
its checks raises AILCError with the command's one-line message."""

import shutil

import pytest
from conftest import REPO, write_yaml

import ailc
from ailc.cli import main
from ailc.cli.common import one_line
from ailc.commands.validate import kind_of
from ailc.core.catalog import shipped
from ailc.core.errors import AILCError
from ailc.core.fileio import read_yaml


def _cli(capsys, *args) -> tuple[int, str, str]:
    rc = main(["validate", *map(str, args)])
    out, err = capsys.readouterr()
    return rc, out, err


def test_a_scenario_is_the_commands_lines_and_what_was_checked(tiny, chdir_tmp, capsys):
    tiny["controller"]["bounds"] = {"a1_min": 0.1, "a1_max": 0.2, "a3_min": 0.1, "a3_max": 0.2}
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    r = ailc.validate(f)
    assert sorted(p.name for p in chdir_tmp.iterdir()) == ["s.yaml"]  # nothing written
    rc, out, err = _cli(capsys, f)
    assert rc == r.exit_code == 0 and out == r.line + "\n" and r.line.startswith(f"{f}: OK (reduced plant")
    assert r.warnings and err == "".join(f"{f}: warning: {one_line(w)}\n" for w in r.warnings)
    assert r.file_kind == "scenario" and r.file == f and r.headline == r.ok
    assert r.scenario.name == "small" and r.scenario.n_samples == 500 and r.facts.label == "reduced model"
    assert r.cases is None and r.sweep is None and "warning(s)" in repr(r)
    # a Scenario as it is: the same check
    assert ailc.validate(ailc.load(f)).ok == r.ok
    with pytest.raises(AILCError, match="writes nothing"):
        r.save(chdir_tmp / "x")


def test_a_sweep_says_its_cases(tiny, tmp_path, capsys):
    base = write_yaml(tmp_path / "base.yaml", tiny)
    raw = {"name": "t", "base": str(base), "grid": {"controller.c1": [20, 23, 25]}}
    f = write_yaml(tmp_path / "sweep.yaml", raw)
    r = ailc.validate(f)
    rc, out, err = _cli(capsys, f)
    assert (rc, out, err) == (0, r.line + "\n", "")
    assert r.file_kind == "sweep" and r.cases == 3 and r.sweep.name == "t" and r.scenario.name == "small"
    assert "3 cases of 6 trials over controller.c1" in r.line and r.warnings == ()


@pytest.mark.parametrize(
    "arg, expect",
    [
        (
            "no_such_thing",
            "no_such_thing: no such file, and no shipped scenario, sweep, falsification, probability file or "
            "aircraft profile",
        ),
        ("paper_tunde", "did you mean"),
    ],
)
def test_a_refusal_is_the_commands_message(arg, expect, capsys):
    with pytest.raises(AILCError) as err:
        ailc.validate(arg)
    assert expect in str(err.value)
    rc, out, cli_err = _cli(capsys, arg)
    assert rc == 2 and out == "" and cli_err == f"{err.value}\n"


def test_a_bad_scenario_is_the_commands_message(tiny, tmp_path, capsys):
    tiny["trials"] = 0
    f = write_yaml(tmp_path / "s.yaml", tiny)
    with pytest.raises(AILCError, match="trials") as err:
        ailc.validate(f)
    assert _cli(capsys, f) == (2, "", f"{err.value}\n")


def test_requirements_a_campaign_never_evaluates_are_warned_of(tiny, chdir_tmp, capsys):
    """Valid, but never evaluated with the scenario's 6 trials: said (exit 0), not refused."""
    tiny["requirements"] = {
        "late": {"over": "trials", "formula": "always(rms_z1 <= 1)", "at": 1000},
        "seventh": {"over": "trials", "formula": "always(max_abs_z1 <= 1)", "at": 7},
        "listed": {"over": "trace", "formula": "always(abs(u) <= 10)", "trials": [8, 9]},
        "fine": {"over": "trials", "formula": "always(rms_z1 <= 1)", "at": 6},
    }
    f = write_yaml(chdir_tmp / "s.yaml", tiny)
    r = ailc.validate(f)
    said = [w for w in r.warnings if w.startswith("requirements.")]
    assert [w.split(":")[0] for w in said] == [
        "requirements.late.at",
        "requirements.seventh.at",
        "requirements.listed.trials",
    ]
    assert "trial 1000 is after the campaign's last (6 trials)" in said[0] and "never evaluated" in said[2]
    rc, out, err = _cli(capsys, f)
    assert rc == 0 and all(f"{f}: warning: {w}" in err for w in said)
    tiny["trials"] = 1000
    assert not [
        w for w in ailc.validate(write_yaml(chdir_tmp / "t.yaml", tiny)).warnings if "requirements." in w
    ]


@pytest.mark.jsbsim
def test_a_profile_is_built_and_trimmed(capsys):
    pytest.importorskip("jsbsim")
    f = REPO / "aircraft" / "737.yaml"
    r = ailc.validate(f)
    assert _cli(capsys, f) == (0, r.line + "\n", "")
    assert r.file_kind == "aircraft profile" and r.facts.trim and r.scenario is None


# --- every kind told apart: by where it is shipped, and by its content alone ------------------------

#: a shipped folder and the kind ailc validate checks its files as
SHIPPED_KINDS = {
    "scenarios": "scenario",
    "sweeps": "sweep",
    "falsify": "falsification",
    "probability": "probability",
    "aircraft": "aircraft profile",
}


def _shipped_files():
    return [(folder, p) for folder in SHIPPED_KINDS for p in shipped(folder).values()]


@pytest.mark.parametrize("folder, path", _shipped_files(), ids=lambda v: getattr(v, "stem", v))
def test_every_shipped_file_is_told_its_kind_by_its_folder_and_by_its_content(folder, path, tmp_path):
    """The folder decides (rule 1); so does the content alone, for a copy outside the shipped
    folders (rules 2-5): a falsification's ``keys:`` (boxes) is never read as a sweep's."""
    want = SHIPPED_KINDS[folder]
    assert kind_of(read_yaml(path), path)[0] == want
    assert kind_of(read_yaml(path))[0] == want
    copy = tmp_path / path.name
    shutil.copy(path, copy)
    assert kind_of(read_yaml(copy), copy)[0] == want


def _reduced(path) -> bool:
    """A file whose checks build no JSBSim plant (its own or its base scenario's)."""
    raw = read_yaml(path)
    return "jsbsim" not in str(raw.get("plant", raw.get("base", ""))) and "model" not in raw


@pytest.mark.parametrize(
    "folder, path",
    [(f, p) for f, p in _shipped_files() if f != "aircraft" and _reduced(p)],
    ids=lambda v: getattr(v, "stem", v),
)
def test_every_shipped_reduced_model_file_validates_as_its_kind(folder, path, capsys):
    r = ailc.validate(path)
    assert r.file_kind == SHIPPED_KINDS[folder] and r.file == path
    assert r.line.startswith(f"{path}: OK ({'' if folder == 'scenarios' else r.file_kind + ' '}")
    assert _cli(capsys, path)[:2] == (0, r.line + "\n")


@pytest.mark.jsbsim
@pytest.mark.parametrize(
    "folder, path",
    [(f, p) for f, p in _shipped_files() if f != "aircraft" and not _reduced(p)],
    ids=lambda v: getattr(v, "stem", v),
)
def test_every_shipped_jsbsim_file_validates_as_its_kind(folder, path):
    pytest.importorskip("jsbsim")
    assert ailc.validate(path).file_kind == SHIPPED_KINDS[folder]


def _required_only(tiny, tmp_path) -> dict[str, dict]:
    """A file of each kind with its required keys only (the base's requirements its own)."""
    tiny["requirements"] = {"elevator": {"over": "trace", "formula": "always(abs(u) <= 3000)"}}
    base = str(write_yaml(tmp_path / "base.yaml", tiny))
    return {
        "sweep": {"name": "s", "base": base, "grid": {"controller.c1": [20, 23]}},
        "falsification": {"name": "f", "base": base, "keys": {"plant.params.M_delta": {"uniform": [1, 2]}}},
        "probability": {"name": "p", "base": base, "keys": {"plant.params.M_delta": {"normal": [1.5, 0.1]}}},
        "scenario": tiny,
    }


def test_a_file_of_each_kind_with_its_required_keys_only_validates_as_its_kind(tiny, tmp_path):
    for kind, raw in _required_only(tiny, tmp_path).items():
        f = write_yaml(tmp_path / f"{kind}.yaml", raw)
        assert kind_of(raw)[0] == kind
        r = ailc.validate(f)
        assert r.file_kind == kind and r.scenario is not None, kind
    # a probability file of uniform inputs says so by one of its own keys (method, seed, ...)
    raw = _required_only(tiny, tmp_path)["falsification"]
    assert kind_of(raw)[0] == "falsification" and kind_of(raw | {"method": "subset"})[0] == "probability"
    assert kind_of(raw | {"seed": 1})[0] == "probability"
    # a falsification file that names an optimiser or a comparison, whatever its keys hold
    assert kind_of({"name": "f", "base": "b", "keys": {}, "compare": "random"})[0] == "falsification"
    # a sweep's monte_carlo keys are not a top-level keys: block
    mc = {
        "name": "s",
        "base": "b",
        "monte_carlo": {"samples": 4, "seed": 1, "keys": {"x": {"normal": [1, 1]}}},
    }
    assert kind_of(mc)[0] == "sweep" and kind_of({"name": "s", "base": "b"})[0] == "sweep"


def test_a_file_of_one_kind_with_a_key_of_another_is_refused_by_the_schema_of_the_kind_it_names(
    tiny, tmp_path
):
    """A falsification with a sweep's grid: read as the sweep it claims to be, refused for keys: (the
    rule never guesses past a key one kind alone has)."""
    raw = _required_only(tiny, tmp_path)["falsification"] | {"grid": {"controller.c1": [20]}}
    with pytest.raises(AILCError, match=r"keys: unknown key \(expected one of: name, description, base"):
        ailc.validate(write_yaml(tmp_path / "f.yaml", raw))
    raw = _required_only(tiny, tmp_path)["falsification"] | {"method": "subset"}  # uniform inputs: fine
    assert ailc.validate(write_yaml(tmp_path / "p.yaml", raw)).file_kind == "probability"


def test_a_bare_name_shipped_as_a_sweep_and_a_falsification_is_the_sweep_and_says_the_other(capsys):
    assert "paper_tuned_assumption3" in shipped("sweeps") and "paper_tuned_assumption3" in shipped("falsify")
    r = ailc.validate("paper_tuned_assumption3")
    assert r.file_kind == "sweep"
    other = shipped("falsify")["paper_tuned_assumption3"]
    assert any("also the name of a shipped falsification file" in w and other.name in w for w in r.warnings)
    assert ailc.validate("paper_tuned_learning").file_kind == "probability"  # shipped as one kind only
    assert ailc.validate(other).file_kind == "falsification"
