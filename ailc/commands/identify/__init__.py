"""``ailc identify``: the reduced model's parameters of an aircraft profile or a scenario's plant
(the plant's own linearisation at trim, where it has one, and a least-squares fit of a flown
3-2-1-1 multistep), as the YAML block a scenario's ``plant.params`` takes.

    import ailc
    i = ailc.identify("737")                      # in memory: an IdentifyResult, no file written
    i.identification.twin()                       # ("linearisation", ModelParams(...))
    i.summary()["least_squares"]["r2"], i.text    # the numbers, the YAML ailc identify prints
    i.save("737_params.yaml")                     # the file ailc identify --out writes

The machinery (the excitation, the fit, the replay): :mod:`ailc.commands.identify.fit`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ailc.commands.identify.fit import (
    Identification,
    check_excitation,
    identify_plant,
    yaml_text,
)
from ailc.commands.inputs import Out, _Auto, path_arg, target_of
from ailc.commands.result import CommandResult
from ailc.core.errors import AILCError
from ailc.core.fileio import check_can_write, write_text
from ailc.core.progress import showing
from ailc.flying.results import require_pandas
from ailc.plants.facts import PARAM_NAMES
from ailc.scenario.file import Scenario

__all__ = ["identify", "IdentifyResult", "Identification"]


@dataclass(frozen=True, repr=False, kw_only=True)
class IdentifyResult(CommandResult):
    """An identification: the ``target`` as given (an aircraft profile or a scenario: a file or a
    shipped name), its :class:`~ailc.commands.identify.fit.Identification` (parameters in the
    plant's coordinates: 1/s, 1/s^2, rad/s^2, m/s, m/s^2) and ``text``, the YAML ``ailc identify``
    prints; ``file`` is where it was written (None: in memory). No folder: ``save`` writes a file."""

    kind = "identify"

    target: str
    identification: Identification
    text: str
    file: Path | None = None

    @property
    def headline(self) -> str:
        """The twin's parameters in one line: where they come from and their values."""
        source, params = self.identification.twin()
        return f"{self.target}: {source}: {params.summary()}"

    def summary(self) -> dict[str, Any]:
        """The identified parameters as ``ailc identify`` prints them (unrounded): the trim
        condition, the linearisation's and the least-squares fit's parameters (with R^2, the
        excitation and the replay's error), Assumption 3's checks."""
        return self.identification.to_json()

    def to_pandas(self):
        """One row per identification (``linearisation`` where the plant has one, and
        ``least_squares``), one column per parameter; needs pandas."""
        ident = self.identification
        rows = {"least_squares": ident.least_squares.params}
        if ident.linearisation is not None:
            rows = {"linearisation": ident.linearisation, **rows}
        return (
            require_pandas()
            .DataFrame({name: {k: getattr(p, k) for k in PARAM_NAMES} for name, p in rows.items()})
            .T
        )

    @property
    def paths(self) -> dict[str, Path]:
        """The file written (``file``); empty in memory."""
        return {} if self.file is None else {"file": self.file}

    def save(self, path: str | Path) -> IdentifyResult:
        """Write the YAML (:attr:`text`) to the file ``path``, as ``ailc identify --out`` does;
        the result with :attr:`file` set."""
        path = _out_file(path)
        write_text(path, self.text)
        return dataclasses.replace(self, file=path)

    def __repr__(self) -> str:
        where = f"; {self.file}" if self.file is not None else "; in memory"
        return f"IdentifyResult({self.headline}{where})"


def identify(
    target: Scenario | str | Path,
    *,
    duration: float = 40.0,
    amplitude: float = 0.01,
    out: Out = None,
    progress: bool = False,
) -> IdentifyResult:
    """Identify the reduced model of ``target`` (an aircraft profile or a scenario: a file, the name
    of a shipped one, or a :class:`Scenario`) at its initial (trimmed) state, from an excitation
    of ``duration`` s and ``amplitude`` rad: in memory (``out`` None), or also written to the file
    ``out`` (checked before the work). ``progress``: say what is being done (loading, trimming) on
    stderr."""
    for option, value in (("--duration", duration), ("--amplitude", amplitude)):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise AILCError(f"{option}: a number, got {value!r}")
    with showing(progress):
        check_excitation(float(duration), float(amplitude))  # every argument before the work
        path = None if out is None else _out_file(out)
        t = target_of(target)
        name = t.source if isinstance(target, Scenario) else str(target)
        plant = t.build()
        try:
            try:
                ident = identify_plant(plant, T=float(duration), amplitude=float(amplitude))
            except RuntimeError as err:
                raise AILCError(f"{name}: {err}") from None
        finally:
            plant.close()
        result = IdentifyResult(target=name, identification=ident, text=yaml_text(ident, name))
        return result if path is None else result.save(path)


def _out_file(out: str | Path | _Auto) -> Path:
    """``--out``: a file that can be written (checked, nothing written)."""
    if isinstance(out, _Auto):  # AUTO, the one instance
        raise AILCError("out: ailc identify has no default file; give a file name")
    path = path_arg("--out", out)
    check_can_write(path)
    return path
