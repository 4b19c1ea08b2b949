"""``ailc init``: a starting scenario for an aircraft, from its identified reduced model, each
value's rule beside it (:mod:`ailc.commands.init.starter`), in memory or written to a file.

    import ailc
    r = ailc.init("737")                          # in memory: an InitResult, no file written
    r.text, r.scenario, r.warnings                # the YAML (rules as comments), its Scenario
    r.save("init_737.yaml")                       # the file ailc init 737 writes
    ailc.init("737", out=ailc.AUTO)               # ailc init 737: init_737.yaml here
    ailc.init("737", out="s.yaml", reference={"amplitude": 0.03, "period": 30}, T=30.0)

The design flies its first trial before it is kept (c1-c3 halved up to
:data:`~ailc.commands.init.starter.BACK_OFFS` times while that trial fails); what is valid but
will likely not work is a warning (:mod:`ailc.judging.advice`), not a refusal.
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ailc.commands.init.starter import (
    Design,
    reference_arg,
    render,
    starter_design,
    starter_name,
    trial_length,
)
from ailc.commands.inputs import Out, Target, _Auto, path_arg, target_of
from ailc.commands.result import CommandResult
from ailc.core.errors import AILCError
from ailc.core.fileio import check_can_write, write_text
from ailc.plants.facts import ModelParams
from ailc.scenario.file import Scenario

__all__ = ["init", "InitResult"]


@dataclass(frozen=True, repr=False, kw_only=True)
class InitResult(CommandResult):
    """A starting scenario: its YAML ``text`` (each value's rule beside it as a comment), the
    :class:`Scenario` it defines, the ``warnings`` ``ailc validate`` gives on it, and the file
    ``path`` it is written to (None: in memory; the text and the scenario's ``source`` are then
    those of the command line's default file, ``init_<name>.yaml`` in the working folder)."""

    kind = "init"

    text: str
    scenario: Scenario
    warnings: tuple[str, ...] = ()
    path: Path | None = None
    #: what was given: the scenario's ``plant`` section, the sample period (s), the source
    target: Target
    #: the reduced model the rules read (Lbar_a 1/s, M_alpha 1/s^2, ...) and where it came from
    model: ModelParams
    model_source: str
    #: the values written and their rules (c1-c3 as written: after any halving)
    design: Design
    #: what the text says wrote it (``ailc init TARGET``)
    command: str

    @property
    def headline(self) -> str:
        """What the command line says after the file's path."""
        if self.path is None:
            return f"a starting scenario for {self.target.source} (each value's rule beside it)"
        return f"a starting scenario (each value's rule beside it); fly it with ailc run {self.path}"

    @property
    def paths(self) -> dict[str, Path]:
        """``{"scenario": path}`` once written; empty in memory."""
        return {} if self.path is None else {"scenario": self.path}

    def save(self, path: str | Path, force: bool = False) -> InitResult:
        """Write the scenario file ``path`` (refused if it exists, unless ``force``); its editor
        line and an aircraft profile's path are relative to it. The result with ``path`` set."""
        path = Path(path)
        _check_writable(path, force)
        text, scenario = render(
            self.scenario.name, self.target, path, self.model, self.model_source, self.design, self.command
        )
        write_text(path, text)
        scenario.source = str(path)
        return dataclasses.replace(self, text=text, scenario=scenario, path=path)

    def __repr__(self) -> str:
        where = f"; {self.path}" if self.path is not None else "; in memory"
        warned = f", {len(self.warnings)} warning(s)" if self.warnings else ""
        return f"InitResult({self.scenario.name!r} for {self.target.source}{warned}{where})"


def _check_writable(path: Path, force: bool) -> None:
    if not str(path).strip():
        raise AILCError("--out: must not be empty")
    if path.exists() and not force:
        raise AILCError(f"{path}: exists; give --force to replace it")
    check_can_write(path)


def _target(target: Scenario | str | Path) -> Target:
    """What ``init`` was given (:func:`ailc.commands.inputs.target_of`)."""
    return target_of(target, "ailc init")


def init(
    target: Scenario | str | Path,
    *,
    out: Out = None,
    reference: dict[str, Any] | str | None = None,
    T: float | None = None,
    force: bool = False,
) -> InitResult:
    """The starting scenario for ``target`` (an aircraft profile: a shipped name or a file; or a
    scenario: a file, a shipped name or a :class:`Scenario`, whose plant it takes) flying
    ``reference`` (a mapping of the reference's keys, or it as YAML text; default 3 deg over a
    20 s period from the trim) for trials of ``T`` s (default: the reference's period).

    ``out``: None, nothing written (the text in memory); :data:`ailc.AUTO`, the command line's
    default file ``init_<name>.yaml`` in the working folder; a path, that file. A file that
    exists is refused unless ``force``; nothing is written unless the scenario validates."""
    if T is not None and (isinstance(T, bool) or not isinstance(T, (int, float))):
        raise AILCError(f"--T: must be a number of seconds > 0, got {T!r}")
    if T is not None and not (math.isfinite(T) and T > 0):
        raise AILCError(f"--T: must be a number of seconds > 0, got {T:g}")
    found = _target(target)
    name = starter_name(found)
    path = Path(f"{name}.yaml") if out is None or isinstance(out, _Auto) else path_arg("--out", out)
    if out is not None:
        _check_writable(path, force)
    ref = reference_arg(reference, Path(os.path.abspath(path.parent)))
    trial_length(ref, T, found.dt)  # (the sample limit before the plant is built)
    command = f"ailc init {target if not isinstance(target, Scenario) else found.source}"
    plant = found.build()
    try:
        made = starter_design(found, ref, T, plant, name=name, path=path, command=command)
    finally:
        plant.close()
    text, scenario, warnings = made.text, made.scenario, list(made.warnings)
    if out is not None:
        write_text(path, text)
    scenario.source = str(path)  # (after its first trial: as the file names it)
    return InitResult(
        text=text,
        scenario=scenario,
        warnings=tuple(warnings),
        path=path if out is not None else None,
        target=found,
        model=made.model,
        model_source=made.model_source,
        design=made.design,
        command=command,
    )
