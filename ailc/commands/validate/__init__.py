"""``ailc validate``: check a scenario, an aircraft profile, a sweep, a falsification or a probability
file without flying.

    import ailc
    r = ailc.validate("paper_tuned")    # a ValidateResult; bad input raises AILCError
    r.file_kind, r.line, r.warnings     # "scenario", the OK line ailc validate prints, the advice
    r.scenario, r.facts                 # what was checked: the Scenario, the plant built
    ailc.validate("sweeps/..yaml").cases  # a sweep's case count

The kind of a file is told by where it is shipped, else by its content (:func:`kind_of`: the keys
each kind alone has, :data:`KINDS`, then what a ``keys:`` block holds), so that one more kind of
file is one more row there. Each kind's check is what the command that reads it checks before its
first trial:

- a scenario (:func:`check_scenario`): everything ``ailc run`` checks before its first trial,
  and the warnings on what is valid but will likely not work (:mod:`ailc.judging.advice`);
- an aircraft profile (:func:`check_profile`): its keys, then the plant built from it as a
  scenario builds it (the model, its properties, the elevator mapping against the model, the
  trim at the profile's flight condition);
- a sweep file (:func:`check_sweep`): its keys, its base scenario and every case's scenario, as
  ``ailc sweep`` checks them before it starts;
- a falsification file (:func:`check_falsification`) and a probability file
  (:func:`check_probability`): their keys, their base scenario and the scenarios at the box's
  corners and centre, at the inputs' mean, as ``ailc falsify`` and ``ailc probability`` check.

A bare name is a shipped scenario, sweep, falsification, probability file or aircraft profile
(``ailc list``). Nothing here imports a compiled kernel, but for a falsification file (its
package's): checking flies no trial (``ailc validate`` starts without numba).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ailc.batch.cases import SweepSpec, load_sweep
from ailc.batch.probability_file import load_probability
from ailc.commands.inputs import load_file
from ailc.commands.result import CommandResult
from ailc.core.catalog import display, find_scenario, is_name, shipped, suggest
from ailc.core.errors import AILCError
from ailc.core.fileio import read_yaml
from ailc.core.registry import profile_plant
from ailc.flying.assembly import preflight
from ailc.flying.store import check_output
from ailc.judging.advice import advice
from ailc.plants.facts import PlantFacts
from ailc.scenario.file import Scenario

__all__ = [
    "validate",
    "ValidateResult",
    "KINDS",
    "kind_of",
    "check_scenario",
    "check_profile",
    "check_sweep",
    "check_falsification",
    "check_probability",
    "PROBABILITY_ONLY",
    "find_file",
]


@dataclass(frozen=True, repr=False, kw_only=True)
class ValidateResult(CommandResult):
    """A file that passed its checks: its kind (``file_kind``: scenario, aircraft profile,
    sweep, falsification, probability), what ``ailc validate`` says of it (``line``:
    ``<source>: OK (...)``; the ``warnings``: a scenario's advice, valid but likely not to work)
    and what was checked: the :class:`Scenario` (a sweep's, a falsification's or a probability
    file's base), the plant's :class:`PlantFacts` (a scenario's or a
    profile's plant, built and trimmed), the :class:`SweepSpec` and its number of ``cases``."""

    kind = "validate"

    file_kind: str
    #: the file checked (None: a Scenario given in memory)
    file: Path | None
    #: what the lines name the file by (a scenario's source, else the path as given)
    source: str
    #: what follows the source in the OK line: ``OK (...)``
    ok: str
    warnings: tuple[str, ...] = ()
    scenario: Scenario | None = None
    facts: PlantFacts | None = None
    sweep: SweepSpec | None = None
    cases: int | None = None

    @property
    def line(self) -> str:
        """The line ``ailc validate`` prints on stdout."""
        return f"{self.source}: {self.ok}"

    @property
    def headline(self) -> str:
        return self.ok

    def save(self, folder: str | Path) -> ValidateResult:
        """``ailc validate`` writes nothing: refused."""
        raise AILCError("ailc validate writes nothing: a validate result has no folder to save")

    def __repr__(self) -> str:
        warned = f", {len(self.warnings)} warning(s)" if self.warnings else ""
        return f"ValidateResult({self.source}: {self.file_kind} OK{warned})"


# --- a scenario (issue 24 adds its warnings here) -------------------------------------------------


def check_scenario(file: Path | Scenario) -> ValidateResult:
    """Every check ``ailc run`` makes before its first trial, and the warnings (a scenario file,
    or a :class:`Scenario` as it is)."""
    s = file if isinstance(file, Scenario) else load_file(file)
    check_output(Path(s.output), "run")
    plant, _ = preflight(s)
    try:
        facts = plant.facts()
        warnings = advice(s, plant)
    finally:
        plant.close()
    built = f"{facts.label} built and trimmed" if facts.trim else f"{facts.label} built"
    return ValidateResult(
        file_kind="scenario",
        file=None if isinstance(file, Scenario) else Path(file),
        source=str(s.source),
        ok=f"OK ({s.plant_type} plant, {s.trials} trials of {s.T:g} s at dt = {s.dt:g} s, "
        f"{s.n_samples} samples each; output {s.output}; checked as run checks before its first trial: "
        f"{built}, controller {s.controller_type} resolved)",
        warnings=tuple(warnings),  # valid, but likely not to work: said, not refused (exit 0)
        scenario=s,
        facts=facts,
    )


# --- the other kinds ------------------------------------------------------------------------------


def check_profile(path: Path) -> ValidateResult:
    """The profile's keys, then the plant built from it as a scenario naming it builds it."""
    cls = profile_plant()
    cfg = {cls.profile_key: str(path.resolve())}
    cls.validate_config("plant", cfg)
    plant = cls.from_config(cfg, dt=cls.default_dt, run_dir=None, source=str(path))
    try:
        facts = plant.facts()
    finally:
        plant.close()
    return ValidateResult(
        file_kind="aircraft profile",
        file=path,
        source=str(path),
        ok=f"OK (aircraft profile: {facts.label} built and trimmed at its flight condition, the "
        "elevator mapping checked against the model; a scenario names it as "
        f"plant: {{type: {cls.kind}, {cls.profile_key}: {path}}})",
        facts=facts,
    )


def check_sweep(path: Path) -> ValidateResult:
    """The sweep's keys, its base scenario and every case's scenario (as ``ailc sweep`` checks)."""
    spec = load_sweep(path)
    cases = spec.cases()
    return ValidateResult(
        file_kind="sweep",
        file=path,
        source=str(path),
        ok=f"OK (sweep {spec.name}: {len(cases)} cases of {spec.base.trials} trials over "
        f"{', '.join(spec.keys)}; base scenario {display(Path(spec.base.source))}; every case's scenario "
        "checked)",
        scenario=spec.base,
        sweep=spec,
        cases=len(cases),
    )


def check_probability(path: Path) -> ValidateResult:
    """The probability file's keys, its base scenario and the scenario at the inputs' mean (as
    ``ailc probability`` checks)."""
    spec = load_probability(path)
    return ValidateResult(
        file_kind="probability",
        file=path,
        source=str(path),
        ok=f"OK (probability {spec.name}: {len(spec.inputs)} inputs ({', '.join(spec.keys)}), method "
        f"{spec.method}, budget {spec.budget} campaigns of {spec.base.trials} trials; base scenario "
        f"{display(Path(spec.base.source))})",
        scenario=spec.base,
    )


def check_falsification(path: Path) -> ValidateResult:
    """The falsification file's keys, its base scenario and the scenarios at the box's first
    corners and its centre (as ``ailc falsify`` checks before its first evaluation)."""
    # deferred (start-up: the falsify package's __init__ imports its search and the kernels; only a
    # falsification file pays for them)
    from ailc.commands.falsify.spec import load_falsification

    spec = load_falsification(path)
    return ValidateResult(
        file_kind="falsification",
        file=path,
        source=str(path),
        ok=f"OK (falsification {spec.name}: a box of {len(spec.boxes)} keys ({', '.join(spec.keys)}), "
        f"optimiser {spec.optimizer.method}, budget {spec.budget} campaigns of {spec.base.trials} trials; "
        f"base scenario {display(Path(spec.base.source))})",
        scenario=spec.base,
    )


#: (the kind, the top-level keys that kind alone has, its check, the ``ailc list`` folder of the
#: shipped ones), in the order they are tried (:func:`kind_of`); the last takes any other file
KINDS: tuple[tuple[str, tuple[str, ...], Callable[[Path], ValidateResult], str], ...] = (
    (
        "probability",
        ("correlation", "method", "seed", "batch", "level_samples", "target_cov", "form_calls"),
        check_probability,
        "probability",
    ),
    ("falsification", ("optimizer", "compare"), check_falsification, "falsify"),
    ("sweep", ("grid", "monte_carlo", "pass", "keep", "sensitivity"), check_sweep, "sweeps"),
    ("aircraft profile", ("model", "model_dir", "flight_condition"), check_profile, "aircraft"),
    ("scenario", (), check_scenario, "scenarios"),
)
#: a distribution only a probability file's ``keys:`` entry takes (a falsification's box is
#: ``uniform`` or ``choice``)
PROBABILITY_ONLY = ("normal", "lognormal", "truncated_normal")

_FOLDERS = tuple(folder for *_, folder in KINDS)


def _row(kind: str) -> tuple:
    return next(row for row in KINDS if row[0] == kind)


def kind_of(content: object, path: Path | None = None) -> tuple:
    """The row of :data:`KINDS` a file is of, by the first rule that decides:

    1. a shipped file (``path`` in a shipped folder: ``scenarios/falsify/``, ...) is of its folder's kind;
    2. a key of the top level that one kind alone has (a probability's ``method``, a
       falsification's ``optimizer``, a sweep's ``grid``, a profile's ``model``; :data:`KINDS`);
    3. a top-level ``keys:`` (what a falsification and a probability file require, and a sweep never
       has: its keys are under ``monte_carlo:``): a probability file when one entry is a
       distribution only it takes (:data:`PROBABILITY_ONLY`), else a falsification (every entry
       ``uniform`` or ``choice``: a box to search; a probability file of uniform inputs names
       one of its own keys, e.g. ``method``);
    4. a ``base:`` without ``keys:``: a sweep (its check says what it lacks);
    5. anything else: a scenario."""
    if path is not None and path.is_file():
        where = path.resolve()
        for row in KINDS[:-1]:
            if where in shipped(row[3]).values():
                return row
    top = content if isinstance(content, dict) else {}
    own = next((row for row in KINDS[:-1] if set(top) & set(row[1])), None)
    if own is not None:
        return own
    if "keys" in top:
        entries = top["keys"] if isinstance(top["keys"], dict) else {}
        named = {d for v in entries.values() if isinstance(v, dict) for d in v}
        return _row("probability" if named & set(PROBABILITY_ONLY) else "falsification")
    return _row("sweep") if "base" in top else KINDS[-1]


#: the folders a bare name is looked for in first (as before falsification and probability files
#: were told apart), then :data:`_LATER`'s: a name shipped as both a sweep and a falsification
#: (``paper_tuned_assumption3``) is the sweep, and the check says the other's path
_FIRST = ("sweeps", "aircraft", "scenarios")
_LATER = tuple(f for f in _FOLDERS if f not in _FIRST)


def _shipped_as(arg: str, folders: tuple[str, ...]) -> list[Path]:
    return [shipped(folder)[arg] for folder in folders if arg in shipped(folder)]


def find_file(arg: str) -> Path:
    """The file ``arg`` names: a path, or the name of one shipped file of any kind (module docstring:
    :data:`_FIRST`)."""
    if not is_name(arg) or Path(arg).exists():
        return find_scenario(arg) if is_name(arg) else _path(arg)
    found = _shipped_as(arg, _FIRST) or _shipped_as(arg, _LATER)
    if len(found) == 1:
        return found[0]
    if len(found) > 1:
        raise AILCError(
            f"{arg}: the name of more than one shipped file ({', '.join(map(str, found))}); "
            "give the path of the one you mean"
        )
    near = suggest(_FOLDERS, arg)
    raise AILCError(
        f"{arg}: no such file, and no shipped scenario, sweep, falsification, probability file or aircraft "
        "profile of that name (`ailc list` shows them)" + (f"; {near}" if near else "")
    )


def _also(arg: str, path: Path) -> tuple[str, ...]:
    """What a bare name shipped as more than one kind also names (a warning: its path)."""
    if not is_name(arg) or Path(arg).exists():
        return ()
    return tuple(
        f"{arg} is also the name of a shipped {KINDS[_FOLDERS.index(f)][0]} file ({display(p)}): "
        "give its path to check it"
        for f in _FOLDERS
        for p in _shipped_as(arg, (f,))
        if p != path
    )


def _path(arg: str) -> Path:
    path = Path(arg)
    if not path.exists() and (near := suggest(_FOLDERS, path.stem)):
        raise AILCError(f"{arg}: no such file; {near}")
    return path


def validate(file: str | Path | Scenario) -> ValidateResult:
    """Check ``file`` without flying: a scenario, aircraft profile, sweep, falsification or probability
    file (its kind told by :func:`kind_of`), the name of a shipped one (``ailc list``), or a
    :class:`Scenario` as it is.
    A file that fails its checks raises :class:`AILCError` with ``ailc validate``'s message."""
    if isinstance(file, Scenario):
        return check_scenario(file)
    if not isinstance(file, (str, Path)):
        raise AILCError(
            f"ailc validate: a file, the name of a shipped one or a Scenario, got {type(file).__name__}"
        )
    path = find_file(str(file))
    if not path.is_file():  # no content to tell the kind by: the last kind says what is wrong
        return KINDS[-1][2](path)
    _, _, check, _ = kind_of(read_yaml(path, ""), path)
    result = check(path)
    also = _also(str(file), path)
    return dataclasses.replace(result, warnings=result.warnings + also) if also else result
