"""Issue 29: the JSON Schemas an editor reads and ``ailc validate`` agree on a table of variants of
the shipped files, checked by a real JSON Schema validator (jsonschema, draft 2020-12); where they
cannot (a rule JSON Schema cannot say), the variant names the documented exception
(:data:`ailc.commands.schema.json_schema.VALIDATE_ONLY`): the schema accepts it and validate refuses it.

"validate" here is what validate checks of the file itself (reading and validating it, its
profile, a sweep's base and cases), not the plant built from it (the FDM, the trim), which no
schema of a file can check."""

from __future__ import annotations

import copy

import jsonschema
import pytest
import yaml
from conftest import REPO

from ailc.batch.cases import load_sweep
from ailc.commands.schema import json_schema as js
from ailc.core.errors import AILCError
from ailc.core.registry import profile_plant
from ailc.scenario.file import load_scenario

_FOLDER = {
    "scenario": REPO / "scenarios",
    "profile": REPO / "aircraft",
    "sweep": REPO / "scenarios" / "sweeps",
}


def _set(data: dict, key: str, value) -> None:
    *path, last = key.split(".")
    for k in path:
        data = data.setdefault(k, {})
    if value is _DROP:
        data.pop(last)
    else:
        data[last] = value


_DROP = object()

#: (id, kind, shipped file, {dotted key: new value}, the VALIDATE_ONLY rule it breaks or None)
VARIANTS = [
    ("paper_tuned as shipped", "scenario", "paper_tuned", {}, None),
    ("jsbsim_737 as shipped", "scenario", "jsbsim_737", {}, None),
    ("aircraft: 737 unquoted", "scenario", "jsbsim_737", {"plant.aircraft": 737}, None),
    ("an unknown aircraft name", "scenario", "jsbsim_737", {"plant.aircraft": "747"}, None),
    (
        "an aircraft path that does not exist",
        "scenario",
        "jsbsim_737",
        {"plant.aircraft": "./747.yaml"},
        "files",
    ),
    ("continuous mode on JSBSim", "scenario", "jsbsim_737", {"time.mode": "continuous"}, None),
    ("continuous mode on the reduced model", "scenario", "paper_tuned", {"time.mode": "continuous"}, None),
    (
        "continuous mode with the LQR",
        "scenario",
        "paper_tuned",
        {
            "time.mode": "continuous",
            "controller": {
                "type": "lqr",
                "model": {
                    "Lbar_0": -0.1,
                    "Lbar_a": 0.74,
                    "M_alpha": 0.1,
                    "M_q": -0.02,
                    "M_delta": 1.36,
                    "VT": 200.0,
                    "g": 9.8,
                },
            },
        },
        None,
    ),
    (
        "continuous mode with a sensor model",
        "scenario",
        "paper_tuned",
        {"time.mode": "continuous", "disturbances": {"sensor": {"noise": [1e-4, 1e-4, 1e-4], "seed": 1}}},
        "continuous_details",
    ),
    ("dt > T", "scenario", "paper_tuned", {"time.dt": 10.0}, "dt_within_T"),
    ("2e6 samples a trial", "scenario", "paper_tuned", {"time.dt": 3e-6}, "samples"),
    ("trials 0", "scenario", "paper_tuned", {"trials": 0}, None),
    ("an unknown key", "scenario", "paper_tuned", {"controller.c4": 1.0}, None),
    ("a negative gain", "scenario", "paper_tuned", {"controller.c1": -3}, None),
    (
        "G1 of 3 entries for 9 nodes",
        "scenario",
        "paper_tuned",
        {"controller.G1": [1.0, 2.0, 3.0]},
        "node_lengths",
    ),
    (
        "w1 of 2 entries for 9 nodes",
        "scenario",
        "paper_tuned",
        {"controller.initial.w1": [1.0, 2.0]},
        "node_lengths",
    ),
    ("S_max of 2 entries", "scenario", "paper_tuned", {"controller.projection.S_max": [1.0, 1.0]}, None),
    (
        "sensor noise of 2 entries",
        "scenario",
        "paper_tuned",
        {"disturbances": {"sensor": {"noise": [1e-4, 1e-4], "seed": 1}}},
        None,
    ),
    (
        "a reversed network range",
        "scenario",
        "jsbsim_737",
        {"controller.rbf.gamma.range": [0.06, -0.06]},
        "ranges",
    ),
    (
        "a1_min > a1_max",
        "scenario",
        "jsbsim_737",
        {"controller.bounds": {"a1_min": 0.9, "a1_max": 0.4, "a3_min": 1.5, "a3_max": 3.4}},
        "bound_pairs",
    ),
    ("a duplicate key", "scenario", "paper_tuned", {"(duplicate)": "trials"}, "duplicate_keys"),
    ("737 as shipped", "profile", "737", {}, None),
    ("a profile without model", "profile", "737", {"model": _DROP}, None),
    ("a profile's unknown key", "profile", "737", {"wings": 2}, None),
    ("a negative airspeed", "profile", "737", {"flight_condition.VT_mps": -200.0}, None),
    ("a reversed alpha envelope", "profile", "737", {"envelope.alpha_min_rad": 0.3}, "bound_pairs"),
    ("a profile's a3_min > a3_max", "profile", "737", {"bounds.a3_min": 5.0}, "bound_pairs"),
    ("a profile's duplicate key", "profile", "737", {"(duplicate)": "model"}, "duplicate_keys"),
    ("paper_tuned_assumption3 as shipped", "sweep", "paper_tuned_assumption3", {}, None),
    ("a sweep without base", "sweep", "paper_tuned_assumption3", {"base": _DROP}, None),
    ("a sweep's unknown key", "sweep", "paper_tuned_assumption3", {"cases": 3}, None),
    ("a sweep's base that does not exist", "sweep", "paper_tuned_assumption3", {"base": "nope"}, "files"),
    (
        "a reversed uniform draw",
        "sweep",
        "jsbsim_737_dispersion",
        {"monte_carlo.keys": {"controller.c1": {"uniform": [2.5, 1.5]}}},
        "ranges",
    ),
    (
        "a grid value the scenario refuses",
        "sweep",
        "paper_tuned_assumption3",
        {"grid": {"controller.c1": [-1.0, 2.0]}},
        "case_values",
    ),
]


def _text(kind: str, name: str, changes: dict) -> str:
    path = _FOLDER[kind] / f"{name}.yaml"
    data = copy.deepcopy(yaml.safe_load(path.read_text()))
    dup = changes.get("(duplicate)")
    for key, value in changes.items():
        if key != "(duplicate)":
            _set(data, key, value)
    text = yaml.safe_dump(data, sort_keys=False)
    if dup:  # the key once more, at the end (YAML keeps the last; validate refuses it)
        text += yaml.safe_dump({dup: data[dup]}, sort_keys=False)
    return text


def _validate_accepts(kind: str, path) -> bool:
    try:
        if kind == "scenario":
            load_scenario(path)
        elif kind == "profile":
            cls = profile_plant()
            cls.validate_config("plant", {cls.profile_key: str(path)})
        else:
            load_sweep(path).cases()
    except AILCError:
        return False
    return True


@pytest.mark.parametrize("vid,kind,name,changes,only", VARIANTS, ids=[v[0] for v in VARIANTS])
def test_the_schema_and_validate_agree_but_where_documented(vid, kind, name, changes, only, tmp_path):
    text = _text(kind, name, changes)
    (tmp_path / "scenarios").mkdir()
    for base in ("paper_tuned", "jsbsim_737"):  # what the shipped sweeps name as their base
        (tmp_path / "scenarios" / f"{base}.yaml").write_bytes(
            (REPO / "scenarios" / f"{base}.yaml").read_bytes()
        )
    path = tmp_path / _FOLDER[kind].relative_to(REPO) / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    validator = jsonschema.Draft202012Validator(js.document(kind))
    schema_accepts = not list(validator.iter_errors(yaml.safe_load(text)))
    validate_accepts = _validate_accepts(kind, path)
    if only is None:
        assert schema_accepts == validate_accepts, (vid, schema_accepts, validate_accepts)
    else:
        assert only in js.VALIDATE_ONLY
        assert schema_accepts and not validate_accepts, (vid, schema_accepts, validate_accepts)


def test_every_documented_exception_is_in_the_table():
    assert sorted({v[4] for v in VARIANTS if v[4]}) == sorted(js.VALIDATE_ONLY)


def test_the_shipped_schemas_are_valid_json_schemas():
    for kind in js.KINDS:
        jsonschema.Draft202012Validator.check_schema(js.document(kind))


def test_the_shipped_files_name_their_schema_where_an_install_puts_it():
    """The package data mirrors the repository (shipped/aircraft, shipped/scenarios, shipped/schemas),
    so the first line of every shipped file, read from inside the package, names the packaged schema;
    pyproject.toml ships the schemas (a wheel install was checked by hand: README, issue 29)."""
    import tomllib

    from ailc.core.catalog import SHIPPED

    data = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["ailc"]
    assert "shipped/schemas/*.json" in data
    files = [
        p
        for folder in ("aircraft", "scenarios", "scenarios/sweeps")
        for p in (SHIPPED / folder).glob("*.yaml")
    ]
    assert len(files) >= 15
    for path in files:
        first = path.read_text().splitlines()[0]
        assert first.startswith(js.EDITOR_COMMENT), path
        named = path.parent / first[len(js.EDITOR_COMMENT) :]
        kind = named.name.split(".")[0]
        assert named.resolve() == js.installed(kind).resolve() and named.is_file(), path
