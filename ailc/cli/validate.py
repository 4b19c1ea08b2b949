"""``ailc validate FILE``: check a scenario, an aircraft profile or a sweep file without flying.

The kind of a file is told by its content (:data:`KINDS`: the first kind with one of its keys at
the top level; a scenario otherwise), so that one more kind of file is one more row there. Each
kind's check is what the command that reads it checks before its first trial:

- a scenario (:func:`check_scenario`): everything ``ailc run`` checks before its first trial,
  and the warnings on what is valid but will likely not work (:mod:`ailc.judging.advice`);
- an aircraft profile (:func:`check_profile`): its keys, then the plant built from it as a
  scenario builds it (the model, its properties, the elevator mapping against the model, the
  trim at the profile's flight condition);
- a sweep file (:func:`check_sweep`): its keys, its base scenario and every case's scenario, as
  ``ailc sweep`` checks them before it starts.

A bare name is a shipped scenario, sweep or aircraft profile (``ailc list``).
"""

from __future__ import annotations

import sys
from pathlib import Path

from ailc.batch.cases import load_sweep
from ailc.cli.common import load, one_line
from ailc.core.catalog import display, find_scenario, is_name, shipped, suggest
from ailc.core.errors import AILCError
from ailc.core.fileio import read_yaml
from ailc.core.registry import profile_plant
from ailc.flying.assembly import preflight
from ailc.flying.store import check_output
from ailc.judging.advice import advice

__all__ = ["add_arguments", "main", "KINDS", "kind_of", "check_scenario", "check_profile", "check_sweep"]


def add_arguments(p, name: str) -> None:
    p.add_argument(
        "scenario",
        metavar="FILE",
        help="a scenario, aircraft profile or sweep YAML file, or the name of a shipped one",
    )


# --- a scenario (issue 24 adds its warnings here) -------------------------------------------------


def check_scenario(path: Path) -> int:
    """Every check ``ailc run`` makes before its first trial, and the warnings (exit 0)."""
    s = load(path)
    check_output(Path(s.output), "run")
    plant, _ = preflight(s)
    try:
        facts = plant.facts()
        warnings = advice(s, plant)
    finally:
        plant.close()
    built = f"{facts.label} built and trimmed" if facts.trim else f"{facts.label} built"
    print(
        f"{s.source}: OK ({s.plant_type} plant, {s.trials} trials of {s.T:g} s at dt = {s.dt:g} s, "
        f"{s.n_samples} samples each; output {s.output}; checked as run checks before its first trial: "
        f"{built}, controller {s.controller_type} resolved)"
    )
    for w in warnings:  # valid, but likely not to work: said, not refused (exit 0)
        sys.stderr.write(f"{s.source}: warning: {one_line(w)}\n")
    return 0


# --- the other kinds ------------------------------------------------------------------------------


def check_profile(path: Path) -> int:
    """The profile's keys, then the plant built from it as a scenario naming it builds it."""
    cls = profile_plant()
    cfg = {cls.profile_key: str(path.resolve())}
    cls.validate_config("plant", cfg)
    plant = cls.from_config(cfg, dt=cls.default_dt, run_dir=None, source=str(path))
    try:
        facts = plant.facts()
    finally:
        plant.close()
    print(
        f"{path}: OK (aircraft profile: {facts.label} built and trimmed at its flight condition, the "
        "elevator mapping checked against the model; a scenario names it as "
        f"plant: {{type: {cls.kind}, {cls.profile_key}: {path}}})"
    )
    return 0


def check_sweep(path: Path) -> int:
    """The sweep's keys, its base scenario and every case's scenario (as ``ailc sweep`` checks)."""
    spec = load_sweep(path)
    cases = spec.cases()
    print(
        f"{path}: OK (sweep {spec.name}: {len(cases)} cases of {spec.base.trials} trials over "
        f"{', '.join(spec.keys)}; base scenario {display(spec.base.source)}; every case's scenario "
        "checked)"
    )
    return 0


#: (the kind, the top-level keys that say a file is of it, its check, the ``ailc list`` folder of
#: the shipped ones), in the order they are tried; the last, with no keys, takes any other file
KINDS = (
    ("sweep", ("base",), check_sweep, "sweeps"),
    ("aircraft profile", ("model", "model_dir", "flight_condition"), check_profile, "aircraft"),
    ("scenario", (), check_scenario, "scenarios"),
)


_FOLDERS = tuple(folder for *_, folder in KINDS)


def kind_of(content) -> tuple:
    """The row of :data:`KINDS` a file's ``content`` (its YAML) is of."""
    keys = set(content) if isinstance(content, dict) else set()
    return next(row for row in KINDS if not row[1] or keys & set(row[1]))


def _find(arg: str) -> Path:
    """The file ``arg`` names: a path, or the name of one shipped file of any kind."""
    if not is_name(arg) or Path(arg).exists():
        return find_scenario(arg) if is_name(arg) else _path(arg)
    found = [shipped(folder)[arg] for folder in _FOLDERS if arg in shipped(folder)]
    if len(found) == 1:
        return found[0]
    if len(found) > 1:
        raise AILCError(
            f"{arg}: the name of more than one shipped file ({', '.join(map(str, found))}); "
            "give the path of the one you mean"
        )
    near = suggest(_FOLDERS, arg)
    raise AILCError(
        f"{arg}: no such file, and no shipped scenario, sweep or aircraft profile of that name "
        f"(`ailc list` shows them)" + (f"; {near}" if near else "")
    )


def _path(arg: str) -> Path:
    path = Path(arg)
    if not path.exists() and (near := suggest(_FOLDERS, path.stem)):
        raise AILCError(f"{arg}: no such file; {near}")
    return path


def main(args) -> int:
    path = _find(args.scenario)
    if not path.is_file():  # no content to tell the kind by: the last kind says what is wrong
        return KINDS[-1][2](path)
    _, _, check, _ = kind_of(read_yaml(path, ""))
    return check(path)
