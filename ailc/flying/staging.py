"""How a command writes a folder of its own (a run folder, a comparison, a sweep's report, a
diff): in a fresh staging folder beside it, then put in place as a whole (:func:`into_new_folder`,
on :class:`ailc.flying.store.OutputFolder`), so that a previous result is never destroyed or
mixed; every command writes through it (:func:`ailc.commands.result.write_folder`). Light: it imports no
kernel and no report, so that every command starts without them.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

from ailc.flying.assembly import preflight
from ailc.flying.store import OutputFolder, write_marker
from ailc.scenario.file import Scenario

__all__ = ["into_new_folder"]


def into_new_folder(
    out: Path,
    kind: str,
    work: Callable[[Path], object],
    *,
    scenario: Scenario | None = None,
    marker: dict | None = None,
    then: Callable[[object], object] | None = None,
    on_interrupt: Callable[[KeyboardInterrupt], object] | None = None,
):
    """Run ``work(staging)`` into a fresh staging folder of ``out`` (kind ``kind``; with a
    ``scenario``, after the checks ``ailc run`` makes before its first trial, and the marker naming
    it; else the marker holds ``marker``), then put it in place of ``out`` as a whole and, holding
    its lock, run ``then(work's result)`` there (``ailc run`` flies its campaign into the folder).
    On an interrupt or a failure before the folder is in place, ``out`` stays as it was: the
    interrupt goes to ``on_interrupt`` (its result returned), or on. Returns then's result (else
    work's)."""
    folder = OutputFolder(out, kind)
    try:
        try:
            if scenario is not None:
                plant, _ = preflight(scenario)
                plant.close()
                marker = {"scenario_source": os.path.abspath(scenario.source or ".")}
            write_marker(folder.staging, kind, **(marker or {}))
            result = work(folder.staging)
            folder.install()
        except KeyboardInterrupt as err:
            folder.discard()
            if on_interrupt is None:
                raise
            return on_interrupt(err)
        except BaseException:
            folder.discard()
            raise
        return result if then is None else then(result)
    finally:
        folder.release()
