"""``ailc baselines``: the scenario's own controller against the baselines, on the same plant.

Each controller flies the scenario's campaign (the one campaign loop,
:func:`ailc.flying.campaign.run_campaign`) as one job on the job runner (:mod:`ailc.batch.runner`),
which returns its :class:`~ailc.flying.results.CampaignResult` (:func:`fly_baselines`); written,
each is a complete run folder ``DIR/<controller>/`` (resumable with ``ailc run --resume``).
The baselines' scenarios (:func:`ailc.batch.designs.baseline_scenarios`) are the scenario with its
controller section *replaced*:

- ``ailc_no_learning``: the AILC's own section with ``type: ailc_no_learning`` (the same
  keys; needs an AILC scenario);
- ``pd_ilc``, ``lqr``, ``pid``: ``{type, model, basis}`` with their defaults, ``model`` the
  plant's reduced model (a reduced plant's own parameters; JSBSim's linearisation at its
  trim), from ``plant.facts(linearise=True)``, ``basis`` the facts their default designs are
  drawn from (:mod:`ailc.batch.designs`).

:func:`baselines_summary` gives every number (``baselines.json``) from the campaigns, and
:func:`write_baselines` writes the folder: the run folders, ``baselines_plan.json``,
``baselines.json`` and ``baselines.md`` with its figures (:mod:`ailc.commands.baselines.report`).
Units: rad, rad/s, s, m/s.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ailc.batch.runner import make_runner
from ailc.controllers.base import Controller
from ailc.core.fileio import write_json, write_text
from ailc.core.findings import Diagnosis
from ailc.core.progress import Progress
from ailc.core.registry import controller_class, plant_simulators
from ailc.core.version import provenance
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult, finite_json
from ailc.judging.verdicts import diagnose
from ailc.plants.facts import Assumption3
from ailc.reports.run import write_run_report
from ailc.reports.runfolder import prepare, write_campaign
from ailc.scenario.file import Scenario, parse_scenario

__all__ = [
    "OUTPUTS",
    "PLAN",
    "fly_baselines",
    "baselines_summary",
    "write_baselines",
    "build_summary",
    "trials_to_fraction",
    "beats_from",
]

#: the folder's plan: the controllers in order and the scenario's file
PLAN = "baselines_plan.json"
#: what the folder holds besides the run folders (cleared before a new comparison)
OUTPUTS = ("baselines.md", "baselines.json", PLAN)
#: "trials to reach": this fraction of trial 1's rms z1
FRACTION = 0.1


def _campaign_job(kind: str, raw: dict, source: str, base_dir: str | None, quiet: bool) -> CampaignResult:
    """Fly one controller's campaign (in memory, in a worker): its result."""
    scenario = parse_scenario(raw, source, Path(base_dir) if base_dir else None)
    scenario.source = source
    return run_campaign(scenario, progress=Progress(quiet, every=2.0, label=kind))


def fly_baselines(
    scenarios: dict[str, Scenario], *, workers: int | None = None, quiet: bool = False
) -> dict[str, CampaignResult]:
    """Fly every controller's campaign (one job each, on ``workers`` processes), in memory."""
    with make_runner(workers, useful=len(scenarios)) as pool:
        futures = {
            k: pool.submit(
                _campaign_job,
                k,
                s.raw,
                s.source or "<scenario>",
                str(s.base_dir) if s.base_dir else None,
                quiet,
            )
            for k, s in scenarios.items()
        }
        return {k: f.result() for k, f in futures.items()}


# --- numbers -------------------------------------------------------------------------------------


def trials_to_fraction(values: np.ndarray, fraction: float = FRACTION) -> int | None:
    """The first trial (1-based) whose value is <= ``fraction`` of trial 1's, or None."""
    hit = np.nonzero(np.asarray(values) <= fraction * values[0])[0]
    return int(hit[0]) + 1 if hit.size else None


def beats_from(own: np.ndarray, other: np.ndarray) -> int | None:
    """The first trial from which ``own`` stays below ``other`` in every later common trial
    (both per-trial series, trial 1 first), or None if it is not below at the last one."""
    n = min(len(own), len(other))
    if n == 0 or not own[n - 1] < other[n - 1]:
        return None
    below = np.asarray(own[:n]) < np.asarray(other[:n])
    k = n - 1
    while k > 0 and below[k - 1]:
        k -= 1
    return k + 1


def _finite(x) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def controller_numbers(result: CampaignResult) -> dict:
    """One controller's numbers: status, per-trial series, the table's entries."""
    cols = [
        c
        for c in ("trial", "rms_z1", "max_abs_z1", "max_abs_u", "norm_u", "sat_steps", "max_abs_dV")
        if c in result.columns
    ]
    per = {c: result.column(c).tolist() for c in cols}
    done = [r for r in result.rows if not r["diverged"]]
    rms = np.array([r["rms_z1"] for r in done])
    mx = np.array([r["max_abs_z1"] for r in done])
    out = {
        "status": result.status,
        "message": result.message,
        "trials_run": result.trials_run,
        "trials_planned": result.trials_planned,
        "complete_trials": len(done),
        "per_trial": per,
    }
    if len(done):
        out.update(
            {
                "first_rms_z1": float(rms[0]),
                "last_rms_z1": float(rms[-1]),
                "rms_ratio": float(rms[-1] / rms[0]),
                "first_max_abs_z1": float(mx[0]),
                "last_max_abs_z1": float(mx[-1]),
                "max_ratio": float(mx[-1] / mx[0]),
                "trials_to_10pct_rms": trials_to_fraction(rms),
                "trials_to_10pct_max": trials_to_fraction(mx),
                "max_abs_u": float(max(r["max_abs_u"] for r in done)),
                "last_max_abs_u": float(done[-1]["max_abs_u"]),
                "last_norm_u": float(done[-1]["norm_u"]),
            }
        )
    if "sat_steps" in result.columns:
        out["sat_steps_total"] = int(sum(int(r["sat_steps"]) for r in result.rows))
    if "max_abs_dV" in result.columns:
        out["max_abs_dV"] = _finite(max(float(r["max_abs_dV"]) for r in result.rows))
    return out


def _design(scenario: Scenario) -> dict:
    """The design of a model-based baseline (gains, poles, the ILC condition), else {}."""
    cls = controller_class(scenario.controller_type)
    if cls.design_json is Controller.design_json:  # (no design to build and show)
        return {}
    ctl = cls.build(scenario.controller, scenario.dt, Assumption3(), scenario.source or "<scenario>")
    return ctl.design_json()


def _compare(own: str, other: str, a: np.ndarray, b: np.ndarray, what: str) -> tuple[dict, str]:
    """One criterion (per-trial series ``a`` of ``own``, ``b`` of ``other``): who is lower at
    the last trial, by what factor, from which trial on; a clause."""
    la, lb = float(a[-1]), float(b[-1])
    k = beats_from(a, b)
    if la < lb:
        since = f", below {other}'s from trial {k} on" if k is not None else ""
        clause = f"{own} has the smaller {what} ({la:.3g} against {lb:.3g} rad, {lb / la:.3g}x{since})"
    elif la == lb:
        clause = f"{own} and {other} have the same {what} ({la:.3g} rad)"
    else:
        clause = f"{other} has the smaller {what} ({lb:.3g} against {la:.3g} rad, {la / lb:.3g}x)"
    return {"beats": la < lb, "from_trial": k, "ratio_other_over_own": lb / la if la > 0 else None}, clause


def verdict(own: str, other: str, a: dict, b: dict) -> dict:
    """Does ``own`` (numbers ``a``) beat ``other`` (``b``) at the last trial, on rms z1 and on
    max|z1|: from which trial, by how much; in a sentence."""
    if "last_rms_z1" not in a or "last_rms_z1" not in b:
        return {"beats": None, "text": f"{own} vs {other}: no complete trial to compare."}
    series = lambda n, c: np.array(n["per_trial"][c][: n["complete_trials"]], dtype=float)  # noqa: E731
    rms, rms_text = _compare(own, other, series(a, "rms_z1"), series(b, "rms_z1"), "rms z1")
    mx, mx_text = _compare(own, other, series(a, "max_abs_z1"), series(b, "max_abs_z1"), "max|z1|")
    both = rms["beats"] and mx["beats"]
    neither = not rms["beats"] and not mx["beats"]
    head = (
        f"{own} beats {other}"
        if both
        else f"{other} matches or beats {own}"
        if neither
        else f"{own} and {other} split"
    )
    text = (
        f"{head}: at the last trial {rms_text}; {mx_text}; max|u| over the trials {own} "
        f"{a['max_abs_u']:.3g} rad, {other} {b['max_abs_u']:.3g} rad."
    )
    return {
        "beats": bool(both),
        "beats_rms": bool(rms["beats"]),
        "beats_max": bool(mx["beats"]),
        "from_trial": rms["from_trial"],
        "from_trial_max": mx["from_trial"],
        "last_rms_ratio_other_over_own": rms["ratio_other_over_own"],
        "last_max_ratio_other_over_own": mx["ratio_other_over_own"],
        "text": text,
    }


def _outcome(v: dict) -> str:
    if v["beats"] is None:
        return "n/a"
    return "beaten" if v["beats"] else "split" if v["beats_rms"] or v["beats_max"] else "not beaten"


def build_summary(scenarios: dict[str, Scenario], results: dict[str, CampaignResult]) -> dict:
    """Every number of the comparison (baselines.json); the first controller is the scenario's own."""
    kinds = list(scenarios)
    own, s = kinds[0], scenarios[kinds[0]]
    numbers = {k: controller_numbers(results[k]) for k in kinds}
    model = results[own].facts.model
    verdicts = {k: verdict(own, k, numbers[own], numbers[k]) for k in kinds[1:]}
    summary: dict[str, Any] = {  # (baselines.json: JSON values of several kinds)
        "scenario": {
            "name": s.name,
            "source": s.source,
            "T": s.T,
            "dt": s.dt,
            "trials": s.trials,
            "plant": results[own].facts.label,
            "description": s.description.strip(),
        },
        "own": own,
        "controllers": kinds,
        "numbers": numbers,
        "designs": {k: d for k in kinds if (d := _design(scenarios[k]))},
        "design_model": (model.as_dict() if model else None),
        "verdicts": verdicts,
        "rules": {
            "trials_to": f"first trial with rms (max) z1 <= {FRACTION:g} x trial 1's",
            "beats": "own last-trial rms z1 and max|z1| both below the baseline's; 'from trial' = "
            "first trial from which own stays below the baseline's at the same trial",
        },
    }
    summary["exit_code"] = 0 if all(results[k].success for k in kinds) else 1
    summary["missed_bar"] = not diagnose(results[own], s).bar_met  # (the scenario's own controller's)
    summary["headline"] = "; ".join(
        f"{k}: {_outcome(v)}"
        + (f" (x{v['last_rms_ratio_other_over_own']:.3g})" if v.get("last_rms_ratio_other_over_own") else "")
        for k, v in verdicts.items()
    )
    return summary


def baselines_summary(scenarios: dict[str, Scenario], results: dict[str, CampaignResult]) -> dict:
    """baselines.json's content: :func:`build_summary` with the provenance and the figures' names
    and captions, every non-finite number as null."""
    # deferred (start-up): matplotlib, when the report is written
    from ailc.commands.baselines.report import baselines_figures

    summary = build_summary(scenarios, results)
    own = results[next(iter(scenarios))]
    summary["provenance"] = provenance(plant_simulators([own.facts.kind]), dated=False)
    summary["figures"] = {f.name: f.caption for f in baselines_figures(summary, results)}
    return finite_json(summary)


def write_baselines(
    out_dir: str | Path,
    scenarios: dict[str, Scenario],
    results: dict[str, CampaignResult],
    diagnoses: dict[str, Diagnosis],
    summary: dict,
) -> None:
    """Write the comparison into the folder ``out_dir``: one run folder per controller (as
    ``ailc run`` writes it: its scenario, trials.csv, traces, checkpoint, summary.json with the
    diagnosis ``diagnoses[kind]``, figures, report.md), the plan, baselines.json (``summary``:
    :func:`baselines_summary`'s), the figures and baselines.md."""
    # deferred (start-up): matplotlib, when the report is written
    from ailc.commands.baselines.report import render_baselines, write_baselines_figures

    out = Path(out_dir)
    kinds = list(scenarios)
    write_json(out / PLAN, {"controllers": kinds, "scenario_source": scenarios[kinds[0]].source})
    for k, s in scenarios.items():
        prepare(out / k, s, yaml.safe_dump(s.raw, sort_keys=False))
        write_campaign(out / k, s, results[k])
        write_run_report(out / k, results[k], s, diagnoses[k])
    write_baselines_figures(out, summary, results)
    write_json(out / "baselines.json", summary)
    write_text(out / "baselines.md", render_baselines(summary))
