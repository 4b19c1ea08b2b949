"""The one run-folder writer: how ``ailc run``, ``ailc compare``, ``ailc baselines``, a kept
sweep case and the API write a whole run folder, resumable with ``ailc run --resume DIR``.

:func:`prepare` writes what says the folder is a run folder (its ``scenario.yaml`` and
``run.json``); :func:`fly_into` flies the campaign into it through its store (rows to
``trials.csv``, kept traces to ``traces/``, the checkpoint: :class:`ailc.flying.store.RunStore`, the
only writer of those) and finishes it (``summary.json`` with the diagnosis, the figures,
``report.md``: :func:`ailc.reports.run.finish_run`, which renders only).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import yaml

from ailc.core.fileio import write_bytes, write_text
from ailc.core.findings import Diagnosis
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult
from ailc.flying.store import RunStore, write_run_marker
from ailc.reports.run import finish_run
from ailc.scenario.file import Scenario

__all__ = ["prepare", "fly", "fly_into", "store_of", "write_campaign"]


def prepare(run_dir: Path, scenario: Scenario, text: str | bytes | None = None) -> None:
    """Make ``run_dir`` (and its parents) a run folder of ``scenario``: its scenario file (``text``
    as given, else the normalised mapping, which reads the same from any folder) and the run
    marker."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    if isinstance(text, bytes):
        write_bytes(run_dir / "scenario.yaml", text)
    else:
        write_text(
            run_dir / "scenario.yaml",
            text if text is not None else yaml.safe_dump(scenario.data, sort_keys=False),
        )
    write_run_marker(run_dir, scenario)


def store_of(scenario: Scenario, run_dir: Path) -> RunStore:
    """The store of ``scenario``'s campaign in ``run_dir`` (its resume digest and parts)."""
    return RunStore(run_dir, scenario.resume_digest(), scenario.resume_parts())


def fly(
    scenario: Scenario,
    run_dir: Path,
    *,
    plant=None,
    progress: Callable | None = None,
    store: RunStore | None = None,
    resume: bool = False,
    on_trial: Callable | None = None,
) -> CampaignResult:
    """Fly ``scenario``'s campaign into the run folder ``run_dir`` (:func:`prepare` first), through
    its store. ``plant`` flies instead of the scenario's own (the caller closes it); ``store`` is
    the folder's (default :func:`store_of`), ``resume`` continues what it holds; ``on_trial`` as
    :func:`ailc.flying.campaign.run_campaign`'s."""
    run_dir = Path(run_dir)
    return run_campaign(
        scenario,
        run_dir,
        resume=resume,
        progress=progress,
        plant=plant,
        on_trial=on_trial,
        store=store if store is not None else store_of(scenario, run_dir),
    )


def fly_into(scenario: Scenario, run_dir: Path, **kw) -> tuple[CampaignResult, Diagnosis]:
    """:func:`fly` (its keywords), then finish the folder (:func:`ailc.reports.run.finish_run`)."""
    result = fly(scenario, run_dir, **kw)
    return result, finish_run(result, scenario, run_dir)


def write_campaign(run_dir: Path, scenario: Scenario, result: CampaignResult) -> None:
    """Write a campaign flown elsewhere (in memory, or in another folder) into the run folder
    ``run_dir`` through its store, as flying it there would have: trials.csv, the kept traces and
    the checkpoint (the learned state after the last trial), byte for byte the files a campaign
    flown into ``run_dir`` leaves (the store writes them the same way; only the last checkpoint
    is kept, and it depends on the last trial alone)."""
    store = store_of(scenario, Path(run_dir))
    for k in sorted(result.traces):
        store.keep(result.traces[k])
    x0_first = result.x0_first if result.x0_first is not None else np.zeros(0)
    last = len(result.rows)
    for k, row in enumerate(result.rows, 1):
        store.checkpoint(result.columns, row, result.state, k, x0_first, k == last and not result.success)
    store.flush()
