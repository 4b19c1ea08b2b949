"""``ailc.validate``: the result says what ``ailc validate`` prints (the OK line, the warnings) and
what was checked (the Scenario and its plant, a sweep's cases); it writes nothing; a file that fails
its checks raises AILCError with the command's one-line message."""

import pytest
from conftest import REPO, write_yaml

import ailc
from ailc.cli import main
from ailc.cli.common import one_line
from ailc.core.errors import AILCError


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
        ("no_such_thing", "no_such_thing: no such file, and no shipped scenario, sweep or aircraft profile"),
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
