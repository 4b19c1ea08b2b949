"""What ships with the tool, and how a file names another one.

The aircraft profiles and scenarios of the repository's ``aircraft/`` and ``scenarios/``
folders are package data (``ailc/shipped/``: links in a checkout, copies in a wheel), so
they can be named from anywhere: ``plant.aircraft: "737"`` in a scenario, ``ailc run
paper_tuned`` on the command line. The rule for a name or path given in a file
(:func:`resolve`):

- an absolute path is taken as given;
- a relative path (it has a folder part or a ``.yaml``/``.yml`` ending) is read from the
  folder of the file that names it (the current folder when it comes from no file);
- a bare name (``737``, ``paper_tuned``) is a shipped profile or scenario.

Output folders are the exception: they are relative to the current folder, like ``--out``.
"""

from __future__ import annotations

import difflib
import os
from pathlib import Path

from ailc.core.errors import AILCError, ScenarioError

__all__ = [
    "SHIPPED",
    "shipped",
    "is_name",
    "resolve",
    "find_scenario",
    "find_sweep",
    "find_falsification",
    "find_probability",
    "suggest",
    "name_or_path_json",
    "display",
]

#: the folder holding the shipped ``aircraft/`` and ``scenarios/`` (with ``scenarios/sweeps/``)
SHIPPED = Path(__file__).resolve().parents[1] / "shipped"
_WHAT = {
    "aircraft": "aircraft profile",
    "scenarios": "scenario",
    "sweeps": "sweep",
    "falsify": "falsification",
    "probability": "probability",
}
_FOLDER = {
    "aircraft": "aircraft",
    "scenarios": "scenarios",
    "sweeps": "scenarios/sweeps",
    "falsify": "scenarios/falsify",
    "probability": "scenarios/probability",
}


def shipped(kind: str) -> dict[str, Path]:
    """The shipped files of ``kind`` ("aircraft", "scenarios", "sweeps", "falsify" or "probability"):
    {name: path},
    sorted by name."""
    folder = SHIPPED / _FOLDER[kind]
    return {p.stem: p.resolve() for p in sorted(folder.glob("*.yaml"))} if folder.is_dir() else {}


def is_name(value: str) -> bool:
    """True for a bare name (no folder part, no .yaml/.yml ending)."""
    return not (os.sep in value or "/" in value or value.endswith((".yaml", ".yml")))


def resolve(kind: str, value, base_dir: Path | None, key: str, source: str | None) -> Path:
    """The file that ``value`` (found at ``key`` of file ``source``, whose folder is
    ``base_dir``) names, by the module's rule; a ScenarioError naming the path tried if none."""
    if isinstance(value, int) and not isinstance(value, bool):
        value = str(value)  # YAML reads 737 as a number
    what = _WHAT[kind]
    if not isinstance(value, str) or not value:
        raise ScenarioError(key, f"must be the name or path of an {what}, got {value!r}", source)
    if is_name(value):
        names = shipped(kind)
        if value in names:
            return names[value]
        raise ScenarioError(
            key,
            f"no shipped {what} {value!r} (shipped: {', '.join(names) or 'none'}; "
            "a file of your own is named by its path, e.g. ./mine.yaml)",
            source,
        )
    path = Path(value)
    tried = path if path.is_absolute() else (base_dir or Path.cwd()) / path
    if tried.is_file():
        return tried
    if tried.is_dir():
        raise ScenarioError(key, f"{tried}: is a folder, not a file (the {what} must be one)", source)
    if tried.exists():
        raise ScenarioError(
            key, f"{tried}: not a regular file (a device, FIFO or socket; the {what} must be a file)", source
        )
    hint = ""
    if not path.is_absolute() and (Path.cwd() / path).is_file() and base_dir is not None:
        hint = (
            f"; {value} exists in the current folder, but paths in a file are read from that file's "
            f"folder ({base_dir})"
        )
    if Path(value).stem in shipped(kind):
        hint += f"; the shipped {what} is named {Path(value).stem!r}"
    raise ScenarioError(key, f"no such {what}: {tried}{hint}", source)


def name_or_path_json(kind: str) -> dict:
    """The JSON Schema of a value that names a ``kind`` file by :func:`resolve`'s rule: a shipped
    name (a string, or the integer YAML reads for a name of digits: ``aircraft: 737``) or a path (a
    folder part or a .yaml/.yml ending; whether its file exists only ``ailc validate`` can tell)."""
    names = list(shipped(kind))
    return {
        "anyOf": [
            {"enum": names + [int(n) for n in names if n.isdigit()]},
            {"type": "string", "pattern": r"[/\\]|\.ya?ml$"},
        ]
    }


def find_scenario(arg: str) -> Path:
    """The scenario file the command line names: a path, or the name of a shipped scenario.

    A bare name that is also a file in the current folder is refused as ambiguous.
    """
    return _find("scenarios", arg)


def find_sweep(arg: str) -> Path:
    """The sweep file the command line names: a path, or the name of a shipped sweep."""
    return _find("sweeps", arg)


def find_falsification(arg: str) -> Path:
    """The falsification file the command line names: a path, or the name of a shipped one."""
    return _find("falsify", arg)


def find_probability(arg: str) -> Path:
    """The probability file the command line names: a path, or the name of a shipped one."""
    return _find("probability", arg)


def _find(kind: str, arg: str) -> Path:
    what = _WHAT[kind]
    path = Path(arg)
    if not is_name(arg) or path.is_file() or path.is_dir():
        if path.is_file() and is_name(arg) and arg in shipped(kind):
            raise AILCError(
                f"{arg}: both a file here and a shipped {what}; say ./{arg} for yours, or run "
                "from another folder for the shipped one"
            )
        if not path.exists() and (near := suggest(kind, path.stem)):
            raise AILCError(f"{arg}: no such {what} file; {near}")
        return path
    names = shipped(kind)
    if arg in names:
        if Path(f"{arg}.yaml").is_file():
            raise AILCError(
                f"{arg}: both the shipped {what} and ./{arg}.yaml here; say ./{arg}.yaml for "
                f"yours or {names[arg]} for the shipped one"
            )
        return names[arg]
    near = suggest(kind, arg)
    raise AILCError(
        f"{arg}: no such {what} file, and no shipped {what} of that name (shipped: "
        f"{', '.join(names)}; `ailc list` shows them)" + (f"; {near}" if near else "")
    )


def suggest(kinds: str | tuple[str, ...], name: str) -> str:
    """What to say for a file of ``kinds`` ("aircraft", "scenarios", "sweeps", or a tuple of them)
    named ``name`` that is not there: the shipped one of that name ("paper_tuned" for
    ``paper_tuned.yaml``), else the closest shipped names (difflib's ratio >= 0.6); "" if none."""
    kinds = (kinds,) if isinstance(kinds, str) else kinds
    names = {n: kind for kind in kinds for n in shipped(kind)}
    if name in names:
        return f"did you mean the shipped {_WHAT[names[name]]} {name!r} (named without a folder or .yaml)?"
    near = difflib.get_close_matches(name, list(names), n=3)
    return f"did you mean {' or '.join(repr(n) for n in near)}?" if near else ""


def display(path: Path) -> str:
    """A file as messages and reports name it: relative to the current folder when inside it."""
    path = Path(os.path.abspath(path))
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)
