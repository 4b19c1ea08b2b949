"""Finish a run folder: results, diagnosis, figures and report, from a CampaignResult."""

from __future__ import annotations

from pathlib import Path

from .campaign import assumption3_bounds
from .diagnosis import diagnose
from .plots import write_figures
from .report import render_report, write_report
from .results import CampaignResult
from .scenario import Scenario

__all__ = ["finalize_run"]


def finalize_run(result: CampaignResult, scenario: Scenario, run_dir: Path) -> dict:
    """Write traces.npz, trials.csv, summary.json (with the diagnosis), figures and report.md.

    Returns the diagnosis with a one-line ``headline``.
    """
    run_dir = Path(run_dir)
    params = result.plant.get("linearised") or result.plant.get("params")
    diag = diagnose(result, model_params=params, bounds=assumption3_bounds(scenario, result.plant))
    n = diag["numbers"]
    if result.success:
        headline = (f"{result.trials_run} trials, max|z1| {n.get('first_max_abs_z1', float('nan')):.3g} -> "
                    f"{n.get('last_max_abs_z1', float('nan')):.3g} rad; learning bar {'met' if diag['bar_met'] else 'not met'}")
    else:
        headline = f"stopped: {result.message}"
    diag["headline"] = headline
    result.save(run_dir, {"diagnosis": diag})
    figures = write_figures(result, run_dir)
    write_report(run_dir, render_report(result, scenario, diag, figures))
    return diag
