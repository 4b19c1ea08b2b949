"""Bad scenarios: a one-line error naming the file and the key, exit status 2, nothing written."""

import pytest
from conftest import write_yaml

from ailc.cli import main


def _set(d, path, value):
    keys = path.split(".")
    for k in keys[:-1]:
        d = d[k]
    if value is _DELETE:
        del d[keys[-1]]
    else:
        d[keys[-1]] = value


_DELETE = object()

CASES = [
    ("controller.c1", -3, "controller.c1: must be > 0, got -3"),
    ("controller.c9", 1.0, "controller.c9: unknown key"),
    ("controller.delta_k.l", 1, "controller.delta_k.l: must be >= 2, got 1"),
    ("controller.delta_k.a", 0, "controller.delta_k.a: must be > 0, got 0"),
    ("controller.delta_k.floor", -0.1, "controller.delta_k.floor: must be >= 0"),
    ("controller.G1", [42, -0.1, 0.1, 2, 2, 0.1, 0.1, 0.1, 0.1], "controller.G1: must be positive definite"),
    ("controller.G1", [1, 2, 3], "controller.G1: must have 9 entries, got 3"),
    ("controller.G2", 0, "controller.G2: must be > 0, got 0"),
    ("controller.rbf", {"nodes": 9, "width": 0}, "controller.rbf.width: must be > 0, got 0"),
    ("controller.p_law_sign", "plus", "controller.p_law_sign: must be one of lyapunov, as_printed"),
    ("controller.initial", {"w1": [1, 2]}, "controller.initial.w1: must have 9 entries, got 2"),
    ("time.dt", "fast", "time.dt: must be a number, got 'fast'"),
    ("time", _DELETE, "time: is required"),
    ("trials", 0, "trials: must be >= 1, got 0"),
    ("plant.type", "wind-tunnel", "plant.type: unknown plant 'wind-tunnel'"),
    ("plant.params.M_delta", -1.36, "plant.params.M_delta: must be > 0"),
    ("reference.omega", True, "reference.omega: must be a number, got True"),
]


@pytest.mark.parametrize("path,value,message", CASES, ids=[f"{c[0]}={c[1]!r}"[:40] for c in CASES])
def test_bad_scenario_one_line_exit_2_nothing_written(small, chdir_tmp, capsys, path, value, message):
    _set(small, path, value)
    small["output"] = "out"
    f = write_yaml(chdir_tmp / "bad.yaml", small)
    for argv in (["run", str(f)], ["validate", str(f)]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1, err
        assert err.startswith(f"{f}: {message}"), err
        assert "Traceback" not in err
    assert not (chdir_tmp / "out").exists()


def test_not_yaml(chdir_tmp, capsys):
    f = chdir_tmp / "broken.yaml"
    f.write_text("name: [unclosed\n")
    assert main(["run", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{f}: not valid YAML") and err.count("\n") == 1


def test_missing_file(chdir_tmp, capsys):
    assert main(["run", "nope.yaml"]) == 2
    assert capsys.readouterr().err == "nope.yaml: no such scenario file\n"


def test_usage_error_is_one_line(capsys):
    with pytest.raises(SystemExit) as e:
        main(["run", "--trials", "many"])
    assert e.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_shipped_scenarios_validate(capsys):
    from conftest import REPO

    for f in sorted((REPO / "scenarios").glob("*.yaml")):
        from ailc.scenario.file import load_scenario

        s = load_scenario(f)
        assert s.trials >= 1, f
