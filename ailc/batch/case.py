"""One sweep case as a job: its campaign (the one campaign loop), then its row.

:func:`run_case` is what a worker (a local process or a Dask worker) runs: plain data in
(the case's scenario mapping), a plain dict out. A worker keeps its last plant (one per
thread, never shared) and reuses it when the next case builds the same plant (the same
:func:`plant_key`): a JSBSim trial starts from the plant's one trim restored (or re-trimmed),
so the result is the same as with a fresh plant (tested) and the FDM's load and trim are
saved; the driver submits the cases grouped by that key. No figures are drawn unless the case
keeps a run folder. :func:`fly_case` is the same job that also returns the campaign and the run
report's diagnosis (:class:`CaseFlight`, picklable): a kept case flown in memory.

:func:`case_row` turns a campaign into the sweep's row (units: rad, rad/s, m/s); the same
function reads a run folder, so that ``ailc run`` on a case's scenario file reproduces it.
"""

from __future__ import annotations

import json
import math
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ailc.batch.cases import PassCriteria
from ailc.core.findings import Diagnosis, complete_rows
from ailc.flying.assembly import build_plant
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult
from ailc.judging.verdicts import diagnose
from ailc.reports.run import judge_run
from ailc.reports.runfolder import fly_into, prepare
from ailc.scenario.file import Scenario, parse_scenario
from ailc.scenario.requirements import requirement_row

__all__ = [
    "ROW_COLUMNS",
    "ROW_KINDS",
    "CaseFlight",
    "run_case",
    "fly_case",
    "case_row",
    "scenario_of",
    "plant_key",
]

#: the measured columns of sweep.csv, after the case id and its values
ROW_COLUMNS = [
    "trials_run",
    "rms_first",
    "rms_last",
    "rms_ratio",
    "max_first",
    "max_last",
    "max_ratio",
    "max_abs_u",
    "sat_steps_last",
    "sat_steps_total",
    "max_abs_dV",
    "reset_error",
    "inv_delta_last",
    "diverged",
    "reason",
    "bar_met",
    "pass",
    "error",
]

#: the types of a row's columns as its case file holds them (JSON: NaN is null; a failed case's
#: measured columns are "")
_NUM = (float, str, None)
ROW_KINDS = {
    c: int
    if c in ("trials_run", "diverged", "bar_met", "pass")
    else str
    if c in ("reason", "error")
    else _NUM
    for c in ROW_COLUMNS
}

_LOCAL = threading.local()


def scenario_of(raw: dict, source: str, base_dir: str | None) -> Scenario:
    """The case's scenario from its mapping (relative paths read from ``base_dir``)."""
    s = parse_scenario(raw, source, Path(base_dir) if base_dir else None)
    s.source = source
    return s


def plant_key(scenario: Scenario) -> str:
    """What the plant a case builds depends on: its plant and disturbances blocks, dt and T."""
    return json.dumps(
        [scenario.data["plant"], scenario.data.get("disturbances"), scenario.dt, scenario.T], sort_keys=True
    )


def _plant_for(scenario: Scenario):
    """This thread's plant for ``scenario``: the last one if it is built the same, else a new one."""
    key = plant_key(scenario)
    cached = getattr(_LOCAL, "plant", None)
    if cached is not None and cached[0] == key:
        return cached[1]
    if cached is not None:
        cached[1].close()
        _LOCAL.plant = None
    plant = build_plant(scenario, None)
    _LOCAL.plant = (key, plant)
    return plant


def run_case(
    raw: dict, source: str, base_dir: str | None, criteria: PassCriteria, run_dir: str | None = None
) -> dict:
    """Fly one case's campaign and return its row; with ``run_dir``, also write a full run
    folder there (figures, report), as ``ailc run`` would."""
    scenario = scenario_of(raw, source, base_dir)
    result, diag = _flown(scenario, run_dir, diagnose)
    return case_row(result, diag, criteria, requirement_row(scenario.requirements, result))


def _flown(
    scenario: Scenario, run_dir: str | None, judge: Callable[[CampaignResult, Scenario], Diagnosis]
) -> tuple[CampaignResult, Diagnosis]:
    """The case's campaign and diagnosis: into the run folder ``run_dir`` (judged as ``ailc run``
    judges), or in memory on this thread's plant, judged by ``judge(result, scenario)``."""
    if run_dir is not None:
        prepare(Path(run_dir), scenario)
        return fly_into(scenario, Path(run_dir))
    result = run_campaign(scenario, plant=_plant_for(scenario))
    return result, judge(result, scenario)


@dataclass(frozen=True)
class CaseFlight:
    """A case flown and kept: its row (:func:`case_row`), its campaign and the run report's
    diagnosis (:func:`ailc.reports.run.judge_run`), what a run folder of the case holds."""

    row: dict
    campaign: CampaignResult
    diagnosis: Diagnosis


def fly_case(raw: dict, source: str, base_dir: str | None, criteria: PassCriteria) -> CaseFlight:
    """:func:`run_case` in memory keeping the campaign (on this thread's plant, as
    :func:`run_case` flies a case): the row, the campaign and its diagnosis, from which
    :func:`ailc.reports.runfolder.write_campaign` and :func:`ailc.reports.run.write_run_report`
    write the run folder ``run_case`` with a ``run_dir`` writes."""
    scenario = scenario_of(raw, source, base_dir)
    result, diag = _flown(scenario, None, judge_run)
    row = case_row(result, diag, criteria, requirement_row(scenario.requirements, result))
    return CaseFlight(row, result, diag)


def _f(v) -> float:
    return float(v) if v is not None and v == v else math.nan


def case_row(
    result: CampaignResult, diag: Diagnosis, criteria: PassCriteria, extra: dict | None = None
) -> dict:
    """The row of :data:`ROW_COLUMNS` for a campaign and its diagnosis.

    first/last: trial 1 and the last complete trial (rms and max |z1|, rad); max_abs_u over
    the campaign (rad); saturated samples in the last trial and in all; max |V_T - trim|
    (m/s) and the largest reset error over the campaign; 1/Delta_k of the last trial (the
    AILC's robust gain); pass: the criteria (module :mod:`ailc.batch.cases`); ``extra``: the
    requirements' columns (:func:`ailc.scenario.requirements.requirement_row`), after these.
    """
    rows = result.rows
    done = complete_rows(rows)
    first, last = (done[0], done[-1]) if done else (None, None)
    div = next((r for r in rows if r["diverged"]), None)

    def col(name, pick=max, default=math.nan):
        vals = [_f(r[name]) for r in rows if name in r]
        vals = [v for v in vals if math.isfinite(v)]
        return float(pick(vals)) if vals else default

    row = {
        "trials_run": len(rows),
        "rms_first": _f(first and first["rms_z1"]),
        "rms_last": _f(last and last["rms_z1"]),
        "max_first": _f(first and first["max_abs_z1"]),
        "max_last": _f(last and last["max_abs_z1"]),
        "max_abs_u": col("max_abs_u"),
        "sat_steps_last": int(last["sat_steps"]) if last and "sat_steps" in last else "",
        "sat_steps_total": (
            int(sum(int(r["sat_steps"]) for r in rows)) if rows and "sat_steps" in rows[0] else ""
        ),
        "max_abs_dV": col("max_abs_dV"),
        "reset_error": col("reset_error", default=0.0),
        "inv_delta_last": 1.0 / _f(last["delta_k"]) if last and "delta_k" in last else math.nan,
        "diverged": int(div is not None),
        "reason": div["reason"] if div else "",
        "bar_met": int(diag.bar_met),
        "error": "",
    }
    row["rms_ratio"] = row["rms_last"] / row["rms_first"] if row["rms_first"] > 0 else math.nan
    row["max_ratio"] = row["max_last"] / row["max_first"] if row["max_first"] > 0 else math.nan
    row.update(extra or {})
    row["pass"] = int(_passes(row, criteria))
    return {c: row[c] for c in [*ROW_COLUMNS, *(extra or {})]}


def _passes(row: dict, c: PassCriteria) -> bool:
    if row["diverged"] or not row["trials_run"]:
        return False
    if c.requirements and not row.get("robustness", math.nan) >= 0:  # (ailc.scenario.requirements)
        return False
    if c.bar:
        return bool(row["bar_met"])

    def within(value, limit):
        return limit is None or (value != "" and np.isfinite(value) and value <= limit)

    return (
        within(row["rms_ratio"], c.rms_ratio)
        and within(row["max_ratio"], c.max_ratio)
        and within(row["sat_steps_last"], c.max_sat_steps)
        and within(row["max_abs_dV"], c.max_abs_dV)
    )
