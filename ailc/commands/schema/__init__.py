"""``ailc schema``: the JSON Schema (draft 2020-12) of a scenario, profile or sweep file, for an
editor (:mod:`ailc.commands.schema.json_schema`), in memory or written into a folder.

    import ailc
    r = ailc.schema("sweep")          # in memory: a SchemaResult
    r.schema["properties"], r.text    # the schema (a dict), what ailc schema sweep prints
    ailc.schema(None, write="schemas")  # ailc schema --write schemas: every kind's file
    r.save("my_schemas").editor_lines  # the first line a YAML file names its schema by
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ailc.commands.inputs import path_arg
from ailc.commands.result import CommandResult
from ailc.commands.schema.json_schema import EDITOR_COMMENT, KINDS, document, write

__all__ = ["schema", "SchemaResult"]


@dataclass(frozen=True, repr=False, kw_only=True)
class SchemaResult(CommandResult):
    """The JSON Schema documents of ``kinds`` (``schemas``: kind -> the document, a dict), the
    one of ``file_kind`` first (``schema``, ``text``: what ``ailc schema KIND`` prints), and,
    once written, the ``files`` (one ``KIND.schema.json`` per kind, in ``folder``)."""

    kind = "schema"

    #: the kind asked for (scenario when none was: what ``ailc schema`` prints)
    file_kind: str
    #: the kinds covered: the one asked for, or every kind (:data:`KINDS`) when none was
    kinds: tuple[str, ...]
    schemas: dict[str, dict[str, Any]]
    #: the schema files written (in the order of ``kinds``); empty in memory
    files: tuple[Path, ...] = ()

    @property
    def schema(self) -> dict[str, Any]:
        """The JSON Schema document of :attr:`file_kind`."""
        return self.schemas[self.file_kind]

    @property
    def text(self) -> str:
        """:attr:`schema` as ``ailc schema KIND`` prints it and the shipped file holds it
        (2-space indents, a final newline)."""
        return json.dumps(self.schema, indent=2, ensure_ascii=False) + "\n"

    @property
    def editor_lines(self) -> tuple[str, ...]:
        """For each file written, the first line a YAML file of its kind names it by (an
        absolute path); empty in memory."""
        return tuple(EDITOR_COMMENT + path.resolve().as_posix() for path in self.files)

    @property
    def lines(self) -> tuple[str, ...]:
        """What ``ailc schema [KIND] --write DIR`` prints: one line per file written."""
        return tuple(
            f"{path}: the {kind} file's schema; a YAML file names it in its first line as {line}"
            for kind, path, line in zip(self.kinds, self.files, self.editor_lines)
        )

    @property
    def headline(self) -> str:
        if len(self.kinds) == 1:
            return f"the JSON Schema of a {self.kinds[0]} file"
        return f"the JSON Schemas of {', '.join(self.kinds[:-1])} and {self.kinds[-1]} files"

    @property
    def paths(self) -> dict[str, Path]:
        """The files written by kind (``{"scenario": DIR/scenario.schema.json, ...}``); empty in
        memory."""
        return dict(zip(self.kinds, self.files)) if self.files else {}

    def save(self, folder: str | Path) -> SchemaResult:
        """Write the schema of every kind of :attr:`kinds` into ``folder`` (made if need be; a file
        there of the same name replaced) as ``KIND.schema.json``: the result with the files."""
        folder = path_arg("--write", folder)
        return dataclasses.replace(self, files=tuple(write(folder, self.kinds)), folder=folder)

    def __repr__(self) -> str:
        where = f"; {self.folder}" if self.folder is not None else "; in memory"
        return f"SchemaResult({', '.join(self.kinds)}{where})"


def schema(kind: str | None = "scenario", *, write: str | Path | None = None) -> SchemaResult:
    """The JSON Schema of a ``kind`` file (``scenario``, ``profile`` or ``sweep``; None: every
    kind's, the scenario's first: :attr:`SchemaResult.schema`); ``write``: a folder to write
    them into as ``KIND.schema.json`` (made if need be). An unknown kind is refused before
    anything is written."""
    if write is not None:
        path_arg("--write", write)
    kinds = (kind,) if kind else KINDS
    schemas = {k: document(k) for k in kinds}  # an unknown kind refused here
    result = SchemaResult(file_kind=kind or "scenario", kinds=kinds, schemas=schemas)
    return result if write is None else result.save(write)
