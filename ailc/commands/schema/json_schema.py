"""``ailc schema``: the JSON Schemas (draft 2020-12) of scenario, sweep and profile files, for an editor.

Derived from the one schema definition (:mod:`ailc.core.schema`'s validators carry their JSON
Schema fragments; :func:`ailc.core.schema.json_schema` reads them), never written by hand: the
scenario's top level (:data:`ailc.scenario.file.SCHEMA`) with each registered plant's and
controller's own section (``config_schema``), the sweep file (:data:`ailc.batch.cases.SCHEMA`), the
probability file (:data:`ailc.batch.probability_file.SCHEMA`)
and the files a plant reads (``Plant.file_schemas``: the JSBSim plant's aircraft profile).
The schemas in ``schemas/`` are this module's output (``ailc schema --write schemas``), kept
equal by a test, and package data (``ailc/shipped/schemas/``, :data:`SCHEMAS`: a link in a
checkout, copies in a wheel), so that they are there after any install. A YAML editor (one with
the YAML language server) reads them through the first-line comment
``# yaml-language-server: $schema=<path>`` of a file:

- every shipped YAML file names its schema by a path relative to itself
  (``../schemas/scenario.schema.json``), which works in the repository and after an install
  alike: the package data mirrors the repository's folders (``shipped/aircraft``,
  ``shipped/scenarios``, ``shipped/scenarios/sweeps``, ``shipped/schemas``);
- a file the tool writes (``ailc init``) names the installed schema (:func:`editor_comment`):
  by a relative path inside the repository, by its absolute path elsewhere;
- ``ailc schema --write DIR`` writes the schemas into DIR, for files of your own to name.

What a JSON Schema cannot say is checked by ``ailc validate`` only (:data:`VALIDATE_ONLY`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from ailc.batch import cases as sweep_spec
from ailc.batch import probability_file
from ailc.core import schema
from ailc.core.catalog import SHIPPED
from ailc.core.errors import AILCError
from ailc.core.fileio import write_text
from ailc.core.registry import CONTROLLER_GROUP, PLANT_GROUP, controller_class, names, plant_class
from ailc.scenario import file as scenario

__all__ = [
    "KINDS",
    "SCHEMAS",
    "VALIDATE_ONLY",
    "document",
    "text",
    "file_name",
    "installed",
    "write",
    "editor_line",
    "editor_comment",
    "EDITOR_COMMENT",
]

#: the file kinds ``ailc schema`` describes
KINDS = ("scenario", "profile", "sweep", "probability")
#: the first line a shipped YAML file carries, with its schema file's relative path
EDITOR_COMMENT = "# yaml-language-server: $schema="
#: the folder of the shipped schemas (package data; in a checkout, the repository's ``schemas/``)
SCHEMAS = (SHIPPED / "schemas").resolve()
#: what ``ailc validate`` refuses and a JSON Schema cannot say (a relation between two values, a
#: property of the YAML text, what a file names), so that an editor accepts it: {id: (where, the
#: rule)}. Everything else the two agree on (tests/commands/test_schema_agreement.py, a table of variants).
VALIDATE_ONLY = {
    "dt_within_T": ("time.dt", "at most time.T"),
    "samples": ("time", "time.T / time.dt gives at most 1e6 samples per trial"),
    "duplicate_keys": (
        "every mapping",
        "no key twice (in the YAML text; JSON Schema sees the mapping YAML made of it, the last value kept)",
    ),
    "node_lengths": (
        "controller.G1, G4, G6, initial.w1, w2, w3",
        "a list has one entry per node of its network (controller.rbf.nodes)",
    ),
    "ranges": (
        "a range [lo, hi] (controller.rbf.*.range, projection.P1, P2, a sweep's uniform draw)",
        "lo < hi",
    ),
    "bound_pairs": (
        "controller.bounds; a profile's bounds and envelope",
        "each minimum at most its maximum (a1_min <= a1_max, alpha_min_rad < alpha_max_rad, ...)",
    ),
    "files": (
        "plant.aircraft, a sweep's base",
        "a path names a file that exists and reads as its kind (a "
        "shipped aircraft's name the schema checks; a sweep's base it does not)",
    ),
    "continuous_details": (
        "time.mode: continuous",
        "the controller's configuration allows it (the AILC's "
        "derivative.method: filter) and no per-sample disturbance (gust, sensor, "
        "actuator) is on",
    ),
    "case_values": (
        "a sweep's grid and Monte Carlo values",
        "every case's scenario is valid (the values are checked against the keys they set)",
    ),
}
_TITLES = {
    "scenario": "AILC scenario file",
    "profile": "AILC aircraft profile (JSBSim plant)",
    "sweep": "AILC sweep file",
    "probability": "AILC probability file",
}


def file_name(kind: str) -> str:
    """The shipped schema file of ``kind`` (in ``schemas/``)."""
    return f"{kind}.schema.json"


def _rule(kind: str):
    if kind == "scenario":
        return scenario.SCHEMA
    if kind == "sweep":
        return sweep_spec.SCHEMA
    if kind == "probability":
        return probability_file.SCHEMA
    for name in names(PLANT_GROUP):
        found = plant_class(name).file_schemas().get(kind)
        if found is not None:
            return found
    raise AILCError(f"no schema for {kind!r} (one of: {', '.join(KINDS)})")


def document(kind: str) -> dict:
    """The JSON Schema document of a ``kind`` file (scenario, profile, sweep)."""
    if kind not in KINDS:
        raise AILCError(f"no schema for {kind!r} (one of: {', '.join(KINDS)})")
    body = schema.json_schema(_rule(kind))
    if kind == "scenario":
        body = {**body, "allOf": [*body.get("allOf", []), *_sampled_only()]}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": file_name(kind),
        "title": _TITLES[kind],
        **body,
    }


def _sampled_only() -> list[dict]:
    """``time.mode: continuous`` refused with a plant or a controller whose class lacks the
    ``continuous`` capability (:mod:`ailc.scenario.timemode`'s rule), one ``if``/``then`` per such class."""
    out = []
    for section, group in (("plant", PLANT_GROUP), ("controller", CONTROLLER_GROUP)):
        load = plant_class if group == PLANT_GROUP else controller_class
        for name in names(group):
            if not getattr(load(name), "continuous", False):
                sampled = {"properties": {"mode": {"not": {"const": "continuous"}}}}
                out.append(
                    {
                        "if": {
                            "required": [section],
                            "properties": {
                                section: {"required": ["type"], "properties": {"type": {"const": name}}}
                            },
                        },
                        "then": {"properties": {"time": sampled}},
                    }
                )
    return out


def text(kind: str) -> str:
    """:func:`document` as the shipped file holds it (2-space indents, a final newline)."""
    return json.dumps(document(kind), indent=2, ensure_ascii=False) + "\n"


def installed(kind: str) -> Path:
    """The shipped schema file of ``kind`` (package data)."""
    return SCHEMAS / file_name(kind)


def write(folder: Path, kinds=KINDS) -> list[Path]:
    """Write the schemas of ``kinds`` into ``folder`` (made if need be); the files written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for kind in kinds:
        write_text(folder / file_name(kind), text(kind))
        out.append(folder / file_name(kind))
    return out


def editor_line(yaml_file: Path, schemas_dir: Path, kind: str) -> str:
    """The first-line comment of ``yaml_file`` pointing at its schema (a path relative to it)."""
    rel = os.path.relpath(schemas_dir / file_name(kind), yaml_file.parent)
    return EDITOR_COMMENT + Path(rel).as_posix()


def editor_comment(yaml_file: Path, kind: str) -> str:
    """The first-line comment of a ``kind`` file the tool writes at ``yaml_file`` (an absolute
    path), naming the installed schema: relative to the file inside the repository that holds the
    schemas (a checkout), else its absolute path; "" if the schema is not installed."""
    if not installed(kind).is_file():
        return ""
    if Path(yaml_file).is_relative_to(SCHEMAS.parent):
        return editor_line(Path(yaml_file), SCHEMAS, kind)
    return EDITOR_COMMENT + installed(kind).as_posix()
