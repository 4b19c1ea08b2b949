"""``ailc schema``: JSON Schemas derived from the one schema toolkit, shipped in schemas/, equal to
the command's output, pointed at by every shipped YAML file, and accepting every shipped file.

The ``jsonschema`` package is not installed, so a small checker of the keywords the toolkit
emits (and only those: an unknown keyword fails the test) validates the shipped files.
"""

from __future__ import annotations

import math
import re

import pytest
from conftest import REPO, SMALL

import ailc
from ailc.cli import main
from ailc.commands.schema import json_schema as js
from ailc.core import schema
from ailc.core.errors import AILCError
from ailc.core.fileio import read_yaml
from ailc.scenario.file import parse_scenario

SCHEMAS = REPO / "schemas"
#: regenerate the shipped files with this (the test that compares them says so)
REGENERATE = "for k in scenario profile sweep probability; do ailc schema $k > schemas/$k.schema.json; done"
SHIPPED = {
    "scenario": sorted((REPO / "scenarios").glob("*.yaml")),
    "sweep": sorted((REPO / "scenarios" / "sweeps").glob("*.yaml")),
    "profile": sorted((REPO / "aircraft").glob("*.yaml")),
}
_ANNOTATIONS = {"$schema", "$id", "title", "description", "default"}


def _types(v) -> set[str]:
    if isinstance(v, bool):
        return {"boolean"}
    if v is None:
        return {"null"}
    if isinstance(v, int):
        return {"integer", "number"}
    if isinstance(v, float):
        return {"number", "integer"} if math.isfinite(v) and v.is_integer() else {"number"}
    if isinstance(v, str):
        return {"string"}
    if isinstance(v, list):
        return {"array"}
    if isinstance(v, dict):
        return {"object"}
    return set()


def errors(s: dict, v, path: str = "") -> list[str]:
    """Where ``v`` breaks schema ``s`` (the keywords ailc.core.schema emits; others fail the test)."""
    # Long: one branch per JSON Schema keyword the toolkit emits, kept together so that the list is seen whole
    out = []
    for kw, arg in s.items():
        if kw in _ANNOTATIONS or kw in ("then", "properties", "additionalProperties"):
            continue
        if kw == "type":
            allowed = {arg} if isinstance(arg, str) else set(arg)
            if not allowed & _types(v):
                out.append(f"{path}: {v!r} is not {arg}")
        elif kw == "enum":
            if v not in arg:
                out.append(f"{path}: {v!r} not in {arg}")
        elif kw == "const":
            if v != arg:
                out.append(f"{path}: {v!r} != {arg!r}")
        elif kw == "anyOf":
            if all(errors(sub, v, path) for sub in arg):
                out.append(f"{path}: {v!r} matches none of anyOf")
        elif kw == "oneOf":
            if sum(not errors(sub, v, path) for sub in arg) != 1:
                out.append(f"{path}: {v!r} matches not exactly one of oneOf")
        elif kw == "allOf":
            for sub in arg:
                out += errors(sub, v, path)
        elif kw == "if":
            if not errors(arg, v, path) and "then" in s:
                out += errors(s["then"], v, path)
        elif kw in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
            if "number" in _types(v):
                ok = {
                    "minimum": v >= arg,
                    "maximum": v <= arg,
                    "exclusiveMinimum": v > arg,
                    "exclusiveMaximum": v < arg,
                }[kw]
                if not ok:
                    out.append(f"{path}: {v!r} breaks {kw} {arg}")
        elif kw in ("minItems", "maxItems", "items"):
            if isinstance(v, list):
                if kw == "items":
                    for i, x in enumerate(v):
                        out += errors(arg, x, f"{path}[{i}]")
                elif (len(v) < arg) if kw == "minItems" else (len(v) > arg):
                    out.append(f"{path}: {len(v)} items breaks {kw} {arg}")
        elif kw in ("minLength", "pattern"):
            if isinstance(v, str) and not (len(v) >= arg if kw == "minLength" else re.search(arg, v)):
                out.append(f"{path}: {v!r} breaks {kw}")
        elif kw in ("required", "minProperties", "propertyNames"):
            if isinstance(v, dict):
                if kw == "required":
                    out += [f"{path}.{k}: required" for k in arg if k not in v]
                elif kw == "minProperties":
                    out += [f"{path}: fewer than {arg} keys"] if len(v) < arg else []
                else:
                    for k in v:
                        out += errors(arg, k, f"{path}.{k} (name)")
        else:
            raise AssertionError(f"the checker does not know keyword {kw!r}")
    if isinstance(v, dict):
        props, extra = s.get("properties", {}), s.get("additionalProperties", True)
        for k, x in v.items():
            if k in props:
                out += errors(props[k], x, f"{path}.{k}")
            elif extra is False:
                out.append(f"{path}.{k}: not allowed")
            elif isinstance(extra, dict):
                out += errors(extra, x, f"{path}.{k}")
    return out


@pytest.mark.parametrize("kind", js.KINDS)
def test_the_shipped_schema_is_the_commands_output(kind, capsys):
    assert main(["schema", kind]) == 0
    printed = capsys.readouterr().out
    assert printed == js.text(kind)
    shipped = (SCHEMAS / js.file_name(kind)).read_text()
    assert shipped == printed, f"schemas/{js.file_name(kind)} is stale; regenerate: {REGENERATE}"


@pytest.mark.parametrize(
    "kind, path", [(k, p) for k, ps in SHIPPED.items() for p in ps], ids=lambda x: getattr(x, "name", x)
)
def test_every_shipped_file_points_at_its_schema_and_meets_it(kind, path):
    first = path.read_text().splitlines()[0]
    assert first == js.editor_line(path, SCHEMAS, kind)
    assert (path.parent / first.split("=", 1)[1]).resolve() == (SCHEMAS / js.file_name(kind)).resolve()
    assert errors(js.document(kind), read_yaml(path)) == []


def test_the_schema_rejects_what_the_validator_rejects():
    doc = js.document("scenario")
    bad = {**SMALL, "trials": 0, "colour": "red"}
    found = errors(doc, bad)
    assert any("trials" in e for e in found) and any("colour" in e for e in found)
    assert any("G2" in e for e in errors(doc, {**SMALL, "controller": {**SMALL["controller"], "G2": -1}}))
    assert any("shape" in e for e in errors(doc, {**SMALL, "reference": {"shape": "square"}}))
    no_T = {**SMALL, "time": {"dt": 0.001}}
    assert any("T: required" in e for e in errors(doc, no_T))
    assert errors(doc, SMALL) == [] and parse_scenario(SMALL).name == "small"


def test_required_keys_and_documented_keys_follow_the_toolkit():
    doc = js.document("scenario")
    assert set(doc["required"]) == {"name", "plant", "reference", "time", "controller", "trials"}
    from ailc.scenario.file import SCHEMA

    assert set(doc["properties"]) == set(schema.json_schema(SCHEMA)["properties"])
    ctl = next(
        b["then"]
        for b in doc["properties"]["controller"]["allOf"]
        if b["if"]["properties"]["type"]["const"] == "ailc"
    )
    assert {"c1", "G1", "delta_k", "rbf", "projection"} <= set(ctl["properties"])
    assert "delta_k" in ctl["required"] and "rbf" not in ctl["required"]
    assert ctl["properties"]["rbf"]["properties"]["nodes"] == {
        "type": "integer",
        "minimum": 1,
        "maximum": schema.LIMITS["nodes"].most,
    }


def test_a_key_added_to_a_section_appears_in_the_schema():
    sec = schema.Section({"a": schema.positive, "b": schema.choice(("x", "y"))}, defaults={"b": "x"})
    grown = schema.Section({**sec.fields, "c": schema.bounded(ge=0, le=5)}, defaults=sec.defaults)
    before, after = schema.json_schema(sec), schema.json_schema(grown)
    assert "c" not in before["properties"]
    assert after["properties"]["c"] == {"type": "number", "minimum": 0, "maximum": 5}
    assert after["properties"]["b"] == {"enum": ["x", "y"], "default": "x"}
    assert after["required"] == ["a", "c"]
    assert schema.partial_json(grown).get("required") is None


def test_a_custom_validator_without_metadata_is_permissive_and_described():
    def odd(path, v):
        """An odd integer (checked by hand)."""
        return v

    assert schema.json_schema(odd) == {"description": "An odd integer (checked by hand)."}
    assert schema.json_schema(lambda p, v: v) == {}


def test_an_unknown_kind_is_one_line(capsys):
    assert main(["schema", "plane"]) != 0
    assert "plane" in capsys.readouterr().err


# --- ailc.schema: the library function ------------------------------------------------------------


@pytest.mark.parametrize("kind", [*js.KINDS, None])
def test_the_function_is_what_the_command_prints_and_writes_nothing(kind, chdir_tmp, capsys):
    r = ailc.schema(kind)
    assert main(["schema", *([kind] if kind else [])]) == 0
    assert capsys.readouterr().out == r.text == js.text(kind or "scenario")
    assert r.schema == js.document(kind or "scenario") and r.file_kind == (kind or "scenario")
    assert list(chdir_tmp.iterdir()) == [] and r.files == () and r.paths == {} and r.lines == ()
    assert r.kinds == ((kind,) if kind else js.KINDS) and set(r.schemas) == set(r.kinds)


@pytest.mark.parametrize("kind", ["sweep", None])
def test_write_gives_the_commands_files_and_lines(kind, tmp_path, capsys):
    picked = [kind] if kind else []
    assert main(["schema", *picked, "--write", str(tmp_path / "cli")]) == 0
    printed = capsys.readouterr().out
    r = ailc.schema(kind, write=tmp_path / "api")
    kinds = (kind,) if kind else js.KINDS
    assert r.kinds == kinds and list(r.paths) == list(kinds) and r.folder == tmp_path / "api"
    for k in kinds:
        assert (tmp_path / "api" / js.file_name(k)).read_text() == (
            tmp_path / "cli" / js.file_name(k)
        ).read_text()
    assert printed == "".join(line + "\n" for line in r.lines).replace(
        str(tmp_path / "api"), str(tmp_path / "cli")
    )
    assert r.editor_lines[0] == js.EDITOR_COMMENT + r.files[0].resolve().as_posix()
    again = ailc.schema(kind).save(tmp_path / "saved")
    assert [p.read_bytes() for p in again.files] == [p.read_bytes() for p in r.files]


def test_an_unknown_kind_is_refused_before_anything_is_written(tmp_path, capsys):
    with pytest.raises(
        AILCError, match=r"no schema for 'plane' \(one of: scenario, profile, sweep, probability\)"
    ) as err:
        ailc.schema("plane", write=tmp_path / "out")
    assert not (tmp_path / "out").exists()
    assert main(["schema", "plane", "--write", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err == f"{err.value}\n" and not (tmp_path / "out").exists()
    with pytest.raises(AILCError, match="--write: must not be empty"):
        ailc.schema("plane", write=" ")
