"""Bad scenarios: a one-line error naming the file and the key, exit status 2, nothing written."""

import pytest
from conftest import write_yaml

from ailc.cli import main
from ailc.core.errors import AILCError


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


# --- a name is one folder name (issue 36: name "/../../../X" wrote three levels up) -------------

NAMES = [
    ("/../../../X", "holds a path separator"),
    ("../escape", "holds a path separator"),
    ("..", "starts with a dot"),
    (".hidden", "starts with a dot"),
    ("a\\b", "holds a path separator"),
    ("tab\there", "control characters"),
    ("", "must not be empty"),
    ("x" * 201, "longer than 200"),
    (" padded", "blank at an end"),
]


@pytest.mark.parametrize("name, words", NAMES, ids=[repr(n)[:20] for n, _ in NAMES])
def test_a_name_that_is_not_one_folder_name_is_refused_and_nothing_is_written(
    small, chdir_tmp, capsys, name, words
):
    (chdir_tmp / "deep" / "er").mkdir(parents=True)
    small["name"] = name
    f = write_yaml(chdir_tmp / "deep" / "er" / "bad.yaml", small)
    before = sorted(p.relative_to(chdir_tmp.parent) for p in chdir_tmp.parent.rglob("*"))
    for argv in (["validate", str(f)], ["run", str(f), "--quiet"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith(f"{f}: name: ") and words in err, err
    assert sorted(p.relative_to(chdir_tmp.parent) for p in chdir_tmp.parent.rglob("*")) == before


def test_every_default_output_folder_is_named_in_one_place():
    """No command builds runs/... itself: inputs.named_folder does (and checks the name)."""
    import re
    from pathlib import Path

    import ailc.commands

    root = Path(ailc.commands.__file__).parent
    built = [
        f"{p.relative_to(root)}:{i}"
        for p in root.rglob("*.py")
        if p.name != "inputs.py"
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if re.search(r"""f["']runs/|["']runs/["']\s*[+/]|Path\(["']runs["']\)""", line.split("#")[0])
        and not line.strip().startswith(("``", '"', "'"))
    ]
    assert built == []


def test_named_folder_refuses_a_name_from_a_file_the_scenario_rule_does_not_see():
    from ailc.commands.inputs import named_folder

    assert named_folder("sweep", "s1") == "runs/sweep_s1" and named_folder("", "p") == "runs/p"
    assert named_folder("diff", ".a_.b") == "runs/diff_.a_.b"  # (prefixed: stays in runs/)
    for command, name in (("sweep", "../../x"), ("falsify", "a/b"), ("", ".."), ("", "x\x00")):
        with pytest.raises(AILCError) as e:
            named_folder(command, name)
        assert "\n" not in str(e.value) and "give --out" in str(e.value)


# --- a Scenario is read-only: every command sees the validated one (issue 36) --------------------


def test_a_scenarios_data_and_attributes_are_read_only_and_with_overrides_is_the_way(small, tmp_path):
    import copy
    import json
    import pickle

    import yaml

    import ailc

    s = ailc.load(write_yaml(tmp_path / "s.yaml", small))
    changes = [
        lambda: s.data.__setitem__("trials", 3),
        lambda: s.data["controller"].update(c1=3),
        lambda: s.data["controller"]["G1"].__setitem__(0, 1.0),
        lambda: s.data["controller"]["G1"].append(1.0),
        lambda: s.raw["time"].pop("T"),
        lambda: s.raw["controller"].setdefault("c9", 1),
        lambda: s.plant["params"].__setitem__("M_delta", 9.0),
        lambda: s.keep.append(5),
        lambda: setattr(s, "trials", 3),
        lambda: setattr(s, "data", {}),
        lambda: setattr(s, "dt", 0.01),
    ]
    for change in changes:
        with pytest.raises(AILCError, match="read-only") as e:
            change()
        assert isinstance(e.value, TypeError) and "\n" not in str(e.value)
    assert s.trials == s.data["trials"] == 8 and s.data["controller"]["c1"] == 23
    s.source = "renamed.yaml"  # what it is named by may change
    t = s.with_overrides({"trials": 3, "controller.c1": 25})
    assert (t.trials, t.data["trials"], t.data["controller"]["c1"], s.data["controller"]["c1"]) == (
        3,
        3,
        25,
        23,
    )
    mine = copy.deepcopy(s.data)  # one's own copy: plain and changeable
    mine["controller"]["c1"] = 1
    assert type(mine) is dict and type(mine["controller"]["G1"]) is list and s.data["controller"]["c1"] == 23
    back = pickle.loads(pickle.dumps(s))  # a job sent to a worker
    assert back.data == s.data and back.resume_digest() == s.resume_digest()
    with pytest.raises(AILCError):
        back.data["trials"] = 1
    assert yaml.safe_load(yaml.safe_dump(s.data, sort_keys=False)) == mine | {
        "controller": s.data["controller"]
    }
    assert json.loads(json.dumps(s.data)) == s.data
