"""Writing a whole run folder from a scenario: the one way a job (a baseline, a kept sweep
case) produces what ``ailc run`` does, resumable with ``ailc run --resume DIR``."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import yaml

from .campaign import run_campaign
from .fileio import write_text
from .report.run import finish_run
from .results import CampaignResult
from .scenario import Scenario
from .store import write_run_marker
from .verdicts import Diagnosis

__all__ = ["fly_into"]


def fly_into(scenario: Scenario, run_dir: Path, progress: Callable | None = None,
             text: str | None = None) -> tuple[CampaignResult, Diagnosis]:
    """Fly ``scenario``'s campaign into ``run_dir`` (created) and finish the folder: its
    scenario (``text``, else the normalised mapping, which reads the same from any folder),
    the run marker, checkpoints, trials, traces, figures and report."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    write_text(run_dir / "scenario.yaml", text if text is not None else yaml.safe_dump(scenario.data,
                                                                                        sort_keys=False))
    write_run_marker(run_dir, scenario)
    result = run_campaign(scenario, run_dir, progress=progress)
    return result, finish_run(result, scenario, run_dir)
