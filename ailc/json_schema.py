"""``ailc schema``: the JSON Schemas (draft 2020-12) of scenario, sweep and profile files, for an editor.

Derived from the one schema definition (:mod:`ailc.schema`'s validators carry their JSON
Schema fragments; :func:`ailc.schema.json_schema` reads them), never written by hand: the
scenario's top level (:data:`ailc.scenario.SCHEMA`) with each registered plant's and
controller's own section (``config_schema``), the sweep file (:data:`ailc.sweep.spec.SCHEMA`)
and the files a plant reads (``Plant.file_schemas``: the JSBSim plant's aircraft profile).
The schemas in ``schemas/`` are this module's output (``ailc schema KIND --write``), kept equal
by a test; a YAML editor reads them through the first-line comment
``# yaml-language-server: $schema=<path>`` of every shipped file.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from . import scenario, schema
from .errors import AILCError
from .registry import PLANT_GROUP, names, plant_class
from .sweep import spec as sweep_spec

__all__ = ["KINDS", "document", "text", "file_name", "EDITOR_COMMENT"]

#: the file kinds ``ailc schema`` describes
KINDS = ("scenario", "profile", "sweep")
#: the first line a shipped YAML file carries, with its schema file's relative path
EDITOR_COMMENT = "# yaml-language-server: $schema="
_TITLES = {"scenario": "AILC scenario file", "profile": "AILC aircraft profile (JSBSim plant)",
           "sweep": "AILC sweep file"}


def file_name(kind: str) -> str:
    """The shipped schema file of ``kind`` (in ``schemas/``)."""
    return f"{kind}.schema.json"


def _rule(kind: str):
    if kind == "scenario":
        return scenario.SCHEMA
    if kind == "sweep":
        return sweep_spec.SCHEMA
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
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": file_name(kind),
            "title": _TITLES[kind], **body}


def text(kind: str) -> str:
    """:func:`document` as the shipped file holds it (2-space indents, a final newline)."""
    return json.dumps(document(kind), indent=2, ensure_ascii=False) + "\n"


def editor_line(yaml_file: Path, schemas_dir: Path, kind: str) -> str:
    """The first-line comment of ``yaml_file`` pointing at its schema (a path relative to it)."""
    rel = os.path.relpath(schemas_dir / file_name(kind), yaml_file.parent)
    return EDITOR_COMMENT + Path(rel).as_posix()
