"""``ailc compare``'s machinery: one scenario flown on JSBSim and on its reduced-model twin.

The twin (:mod:`ailc.scenario.twin`) is the reduced model with the parameters identified from the
scenario's JSBSim plant at its trim point. The comparison (:func:`ailc.commands.compare.sides`):

1. open loop: the same elevator sequences (a fresh 3-2-1-1 multistep and the elevator
   JSBSim's first closed-loop trial applied) flown on both plants;
2. closed loop: both campaigns (written as complete run folders ``DIR/reduced/`` and
   ``DIR/jsbsim/``, each with its own diagnosis from the one verdict engine);
3. the paper's own section-4 model beside the identified one;
4. a verdict per claim of the paper, on each plant (the run folders' findings).

Work runs in four jobs, two at a time on the job runner (:mod:`ailc.batch.runner`; one FDM per
process at any time): identification | JSBSim campaign, then twin campaign | open-loop
flights. The jobs return what they computed (the identification, the campaigns, the open-loop
arrays) and write nothing; results do not depend on the scheduling. :func:`compare_summary`
holds every number of the report (``compare.json``), :func:`write_document` writes it with the
figures and ``compare.md`` (:mod:`ailc.commands.compare.report`), and :func:`assemble` does so
from a saved folder alone.

Units: rad, rad/s, s, m/s unless a name says otherwise; u is the nose-up elevator
deviation from trim (rad), x2 = alpha - alpha_trim (rad).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, TypedDict

import numpy as np
import yaml

from ailc.commands.compare.report import render_compare, write_compare_figures
from ailc.commands.identify.fit import Identification, fly_open_loop, identify_plant, multistep
from ailc.core.errors import AILCError, ScenarioError
from ailc.core.fileio import read_npz, write_json, write_text
from ailc.core.findings import THRESHOLDS
from ailc.core.progress import Progress
from ailc.core.registry import plant_class, plant_simulators
from ailc.core.version import provenance
from ailc.flying.assembly import build_plant
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult, finite_json
from ailc.judging.verdicts import diagnose, twin_quality, twin_verdict
from ailc.plants.facts import PARAM_NAMES, PlantFacts
from ailc.plants.wrappers import InputMeter
from ailc.scenario.file import Scenario, parse_scenario
from ailc.scenario.twin import (
    PAPER_BOUNDS,
    PAPER_PARAMS,
    PAPER_X0,
    TWIN_SUBSTEPS,
    model_properties,
    open_loop_errors,
    twin_scenario,
)

__all__ = [
    "SIDES",
    "CLAIMS",
    "OPEN_LOOP",
    "COMPARE_OUTPUTS",
    "check_compare_scenario",
    "identify_job",
    "campaign_job",
    "open_loop_job",
    "side_scenario",
    "twins",
    "open_loop_inputs",
    "identification_record",
    "compare_summary",
    "document_summary",
    "write_document",
    "assemble",
    "build_summary",
    "applied_input",
]

#: the two sides, in the order the report shows them; also the run-folder names
SIDES = ("reduced", "jsbsim")


class _OpenLoop(TypedDict):
    """:data:`OPEN_LOOP`'s keys."""

    amplitude: float
    seed: int


#: the open-loop multistep: amplitude (rad, as in the identification) and a seed that the
#: identification does not use (it uses 1 and 2)
OPEN_LOOP: _OpenLoop = {"amplitude": 0.01, "seed": 3}
#: what a compare folder holds (besides its marker run.json and the cmp_*.png figures)
COMPARE_OUTPUTS = ("compare.md", "compare.json", "open_loop.npz", "identification.json", *SIDES)
#: the claims, in the report's order: finding key -> what is claimed
CLAIMS = {
    "stability": "all closed-loop signals stay bounded (no trial diverges)",
    "error_to_zero": "the tracking error tends to zero as k grows",
    "estimates_bounded": "the estimates stay bounded",
    "u_settles": "the control u_k settles",
    "u_in_range": "u stays within the elevator's range (a practical check, not a claim of the paper)",
}


def check_compare_scenario(scenario: Scenario) -> None:
    """Refuse a scenario ``ailc compare`` cannot use (ScenarioError naming file and key)."""
    if not plant_class(scenario.plant_type).has_twin:
        raise ScenarioError(
            "plant.type",
            "ailc compare needs a jsbsim scenario (it flies the JSBSim plant "
            f"against a reduced twin identified from it), got {scenario.plant_type!r}",
            scenario.source or "<scenario>",
        )


def side_scenario(data: dict, source: str) -> Scenario:
    """A side's scenario as its job reads it: ``data`` parsed, named after the file ``source``."""
    s = parse_scenario(data, source)
    s.source = source
    return s


# --- jobs (run on the job runner; arguments plain data, results picklable dataclasses) ---------


def identify_job(data: dict, source: str) -> tuple[Identification, list[float], PlantFacts]:
    """Both identifications of the scenario's plant, its initial state and facts."""
    plant = build_plant(side_scenario(data, source), None)
    try:
        x0 = plant.reset()
        try:
            ident = identify_plant(plant)
        except RuntimeError as err:
            raise AILCError(f"{source}: identification failed: {err}") from None
        return ident, [float(v) for v in x0], plant.facts()
    finally:
        plant.close()


def campaign_job(side: str, data: dict, source: str, u_range, quiet: bool) -> CampaignResult:
    """One side's campaign, flown in memory (its run folder is written from it afterwards).

    ``u_range``: the elevator range the reduced twin's input is metered against (None: none)."""
    scenario = side_scenario(data, source)
    plant = None
    if u_range is not None:
        plant = InputMeter(build_plant(scenario, None), u_range)
    try:
        return run_campaign(scenario, progress=Progress(quiet, every=2.0, label=side), plant=plant)
    finally:
        if plant is not None:
            plant.close()


def open_loop_job(full: dict, twins: dict[str, dict], source: str, inputs: dict[str, np.ndarray]) -> dict:
    """Fly every input sequence open loop on the full plant and on each twin, from their x0.

    Returns arrays ``{input}_u`` (n,), ``{input}_x_{plant}`` (m+1, 3) and, for a plant with
    an airspeed telemetry, ``{input}_dV_jsbsim`` (m,), V_T - V_T trim (m/s).
    """
    out: dict[str, np.ndarray] = {}
    for name, data in {"jsbsim": full, **twins}.items():
        plant = build_plant(side_scenario(data, source), None)
        try:
            for key, u in inputs.items():
                x, telem, n = fly_open_loop(plant, np.asarray(u, dtype=float))
                out[f"{key}_u"] = np.asarray(u, dtype=float)
                out[f"{key}_x_{name}"] = x
                if "VT" in plant.telemetry_labels:
                    vt = telem[:n, plant.telemetry_labels.index("VT")]
                    out[f"{key}_dV_{name}"] = vt - plant.facts().trim["VT_trim"]
        finally:
            plant.close()
    return out


# --- the comparison ----------------------------------------------------------------------------


def applied_input(result: CampaignResult, trial: int = 1) -> np.ndarray:
    """The input (rad) the plant applied in ``trial``: the JSBSim telemetry ``elevator`` (after
    its limiter), or the controller's u for a plant without one."""
    tr = result.traces[trial]
    return np.array(tr["elevator"] if "elevator" in tr.telemetry_labels else tr["u"], dtype=float)


def open_loop_inputs(scenario: Scenario, full: CampaignResult) -> dict[str, np.ndarray]:
    """The open-loop input sequences (rad): the multistep of :data:`OPEN_LOOP` over one trial and
    the elevator the full plant applied in its closed-loop trial 1 (``full``: its campaign)."""
    return {
        "multistep": multistep(scenario.dt, scenario.T, OPEN_LOOP["amplitude"], seed=OPEN_LOOP["seed"]),
        "trial1": applied_input(full),
    }


def twins(scenario: Scenario, ident: Identification, x0, facts: PlantFacts) -> dict[str, Scenario]:
    """The twin (``reduced``) and, when it is not the twin already, the least-squares one."""
    source, params = ident.twin()
    twins = {"reduced": twin_scenario(scenario, params, x0, plant_bounds=facts.bounds)}
    if source != "least_squares":
        twins["least_squares"] = twin_scenario(
            scenario, ident.least_squares.params, x0, "ls_twin", plant_bounds=facts.bounds
        )
    return twins


# --- numbers ------------------------------------------------------------------------------------


def _side_numbers(result: CampaignResult, scenario: Scenario) -> dict:
    """Closed-loop numbers of one campaign: its diagnosis (the run folder's), per-trial series,
    the findings on the paper's claims."""
    diag = diagnose(result, scenario)
    per_trial = {
        c: result.column(c).tolist()
        for c in (
            "trial",
            "max_abs_z1",
            "rms_z1",
            "max_abs_u",
            "norm_u",
            "P1",
            "P2",
            "sat_steps",
            "max_abs_dV",
        )
        if c in result.columns
    }
    return {
        "status": result.status,
        "message": result.message,
        "trials_run": result.trials_run,
        "trials_planned": result.trials_planned,
        "diagnosis": diag.numbers,
        "findings": [f.to_json() for f in diag.findings],
        "learning_bar": {"met": diag.bar_met, "bar": diag.bar, "unmet": diag.bar_unmet},
        "per_trial": per_trial,
        "verdicts": {k: diag[k].to_json() for k in CLAIMS},
    }


def _plant_summary(facts: PlantFacts, x0) -> dict:
    """The JSBSim side's facts as the report shows them."""
    keys = ("aircraft", "model", "description", "jsbsim_version")
    return {
        **{k: facts.details[k] for k in keys if k in facts.details},
        **facts.trim,
        "x0": [float(v) for v in x0],
        "u_range": list(facts.u_range) if facts.u_range else None,
        "label": facts.label if plant_class(facts.kind).has_twin else f"{facts.kind} (stand-in)",
    }


def build_summary(
    scenarios: dict[str, Scenario],
    identification: Identification,
    x0,
    results: dict[str, CampaignResult],
    open_loop: dict[str, np.ndarray],
) -> dict:
    """Every number of the comparison (what compare.json holds and compare.md shows).

    ``scenarios`` and ``results``: the two sides' (by side); ``identification``: the full
    plant's; ``x0``: its measured initial state; ``open_loop``: the arrays of open_loop.npz.
    """
    scenario, full = scenarios["jsbsim"], results["jsbsim"]
    source, params = identification.twin()
    bounds = scenario.assumption3(full.facts)
    own_bounds = bool(getattr(scenario.controller, "bounds", None))
    exit_code = 0 if all(results[s].success for s in SIDES) else 1
    facts = _plant_summary(full.facts, x0)
    summary: dict[str, Any] = {  # (compare.json: JSON values of several kinds)
        "scenario": {
            "name": scenario.name,
            "source": scenario.source,
            "T": scenario.T,
            "dt": scenario.dt,
            "trials": scenario.trials,
            "samples_per_trial": scenario.n_samples,
            "description": scenario.description.strip(),
            "gains": {k: getattr(scenario.controller, k, None) for k in ("c1", "c2", "c3")},
        },
        "plants": {
            "jsbsim": facts,
            "reduced": {
                "label": "reduced twin",
                "source": source,
                "params": params.as_dict(),
                "initial_state": list(x0),
                "substeps": TWIN_SUBSTEPS,
                "uncertainty": "none",
            },
        },
        "status": {side: results[side].status for side in SIDES},
        "exit_code": exit_code,
        "identification": identification.to_json(),
        "parameters": _parameters(identification, x0, bounds, own_bounds),
        "open_loop": _open_loop_summary(open_loop, facts["label"]),
        "closed_loop": {side: _side_numbers(results[side], scenarios[side]) for side in SIDES},
        "claims": CLAIMS,
        "rules": dict(THRESHOLDS),
    }
    summary["agreement"] = _agreement(summary["closed_loop"])
    summary["missed_bar"] = any(not summary["closed_loop"][side]["learning_bar"]["met"] for side in SIDES)
    ol = summary["open_loop"]
    worst = max((e["errors"]["reduced"]["gamma"]["relative"] or 0.0) for e in ol.values()) if ol else None
    summary["twin"] = {
        "open_loop": {
            "worst_relative_gamma_error": worst,
            "words": twin_quality(worst),
            "rule": "<= 10% a good stand-in, > 30% not one, between a rough one",
        },
        "learning": twin_verdict(summary["agreement"]).to_json(),
    }
    summary["headline"] = _headline(summary)
    return summary


def _parameters(ident: Identification, x0, bounds, bounds_from_scenario: bool) -> dict:
    """Section 3: the paper's, the twin's and the least-squares parameters and their meaning."""
    source, params = ident.twin()
    ls = ident.least_squares
    out: dict[str, Any] = {  # (JSON values of several kinds)
        "paper": {
            "params": PAPER_PARAMS.as_dict(),
            "initial_state": list(PAPER_X0),
            "properties": model_properties(PAPER_PARAMS, PAPER_X0),
        },
        "twin": {
            "source": source,
            "params": params.as_dict(),
            "initial_state": list(x0),
            "properties": model_properties(params, x0),
        },
        "least_squares": {
            "params": ls.params.as_dict(),
            "properties": model_properties(ls.params, x0),
            "r2": ls.r2,
            "replay": ls.replay,
            "excitation": ls.excitation,
        },
    }
    if ident.linearisation is not None:
        out["linearisation"] = {
            "params": ident.linearisation.as_dict(),
            "Lbar_0_absolute_alpha": ident.lbar0_absolute_alpha(),
        }
    out["assumption3"] = {
        "bounds": bounds.as_dict(),
        "bounds_source": (
            "scenario (controller.bounds)" if bounds_from_scenario else "plant (aircraft profile)"
        ),
        "checks": {m: bounds.inside(out[m]["params"]) for m in ("paper", "twin", "least_squares")},
    }
    out["paper_bounds"] = PAPER_BOUNDS.as_dict()
    paper = PAPER_PARAMS.as_dict()
    out["ratio_twin_to_paper"] = {k: getattr(params, k) / paper[k] if paper[k] else None for k in PARAM_NAMES}
    return out


def _open_loop_summary(open_loop: dict[str, np.ndarray], label: str) -> dict:
    """Section 1: per input, what was flown and the errors of each twin against the full plant."""
    out = {}
    for key, text in (
        ("multistep", f"3-2-1-1 multistep, {OPEN_LOOP['amplitude']:g} rad, seed {OPEN_LOOP['seed']}"),
        ("trial1", f"the elevator {label} applied in closed-loop trial 1"),
    ):
        if f"{key}_u" not in open_loop:
            continue
        u, x_full = open_loop[f"{key}_u"], open_loop[f"{key}_x_jsbsim"]
        entry = {
            "input": text,
            "samples": int(len(u)),
            "max_abs_u": float(np.max(np.abs(u))) if len(u) else 0.0,
            "flown_jsbsim": int(len(x_full) - 1),
            "errors": {
                name: open_loop_errors(x_full, open_loop[f"{key}_x_{name}"])
                for name in ("reduced", "least_squares")
                if f"{key}_x_{name}" in open_loop
            },
        }
        dv = open_loop.get(f"{key}_dV_jsbsim")
        if dv is not None and len(dv):
            entry["max_abs_dV_jsbsim"] = float(np.max(np.abs(dv)))
        out[key] = entry
    return out


def _agreement(closed: dict) -> dict:
    """Do the two plants reach the same verdicts, and how far apart are their key numbers
    (JSBSim / twin)?"""
    v = {side: closed[side]["verdicts"] for side in SIDES}
    same = [k for k in CLAIMS if v["reduced"][k]["verdict"] == v["jsbsim"][k]["verdict"]]
    d = {side: closed[side]["diagnosis"] for side in SIDES}

    def ratio(key):
        a, b = d["jsbsim"].get(key), d["reduced"].get(key)
        return a / b if a is not None and b and math.isfinite(a) and math.isfinite(b) else None

    return {
        "same_verdict": same,
        "different_verdict": [k for k in CLAIMS if k not in same],
        **{
            f"{key}_jsbsim_over_twin": ratio(key)
            for key in ("first_max_abs_z1", "last_max_abs_z1", "last_rms_z1", "max_abs_u_overall")
        },
    }


def _headline(summary: dict) -> str:
    """One line: both campaigns' status and the three claims' verdicts (twin | full plant)."""
    v = {s: summary["closed_loop"][s]["verdicts"] for s in SIDES}
    claims = "; ".join(
        f"{name} {' | '.join(v[s][k]['verdict'] for s in SIDES)}"
        for k, name in (
            ("error_to_zero", "error -> 0"),
            ("estimates_bounded", "estimates bounded"),
            ("u_settles", "u settles"),
        )
    )
    status = (
        "both campaigns completed"
        if summary["exit_code"] == 0
        else ", ".join(f"{s} {summary['status'][s]}" for s in SIDES)
    )
    return f"{status}; verdicts (reduced twin | {summary['plants']['jsbsim']['label']}): {claims}"


def identification_record(source: str, ident: Identification, x0, facts: PlantFacts) -> dict:
    """What identification.json holds: the scenario's file, the full plant's identification, its
    measured initial state x0 (rad, rad, rad/s) and its facts."""
    return finite_json(
        {
            "scenario_source": source,
            "identification": ident.to_json(),
            "x0": [float(v) for v in x0],
            "facts": facts.to_json(),
        }
    )


def compare_summary(
    scenarios: dict[str, Scenario],
    identification: Identification,
    x0,
    results: dict[str, CampaignResult],
    open_loop: dict[str, np.ndarray],
) -> dict:
    """:func:`build_summary` with its provenance (undated): compare.json's content but for the
    figures' names (:func:`write_document` adds them)."""
    summary = build_summary(scenarios, identification, x0, results, open_loop)
    summary["provenance"] = provenance(plant_simulators(results[s].facts.kind for s in SIDES), dated=False)
    return summary


def document_summary(summary: dict, figures: dict[str, str]) -> dict:
    """compare.json's content: ``summary`` (:func:`compare_summary`) with the document's figures
    ({file name: caption}), as strict JSON (NaN and inf as None)."""
    return finite_json({**summary, "figures": figures})


def write_document(
    out_dir: Path, summary: dict, results: dict[str, CampaignResult], open_loop: dict[str, np.ndarray]
) -> dict:
    """Write the figures, compare.json and compare.md of :func:`compare_summary`'s ``summary``
    into ``out_dir``; return compare.json's content."""
    out = Path(out_dir)
    summary = document_summary(summary, write_compare_figures(out, summary, results, open_loop))
    write_json(out / "compare.json", summary)
    write_text(out / "compare.md", render_compare(summary))
    return summary


def _load_scenario(path: Path, source: str | None = None) -> Scenario:
    s = side_scenario(yaml.safe_load(path.read_text()), str(path))
    if source:
        s.source = source
    return s


def assemble(out_dir: str | Path) -> dict:
    """Build compare.json, the figures and compare.md from a compare folder's saved results.

    Reads ``reduced/`` and ``jsbsim/`` (run folders, each with its scenario.yaml),
    ``identification.json`` and ``open_loop.npz``. Returns the summary.
    """
    out = Path(out_dir)
    saved = json.loads((out / "identification.json").read_text())
    src = saved.get("scenario_source")
    scenarios = {side: _load_scenario(out / side / "scenario.yaml", src) for side in SIDES}
    results = {side: CampaignResult.load(out / side) for side in SIDES}
    open_loop = read_npz(out / "open_loop.npz")
    ident = Identification.from_json(saved["identification"])
    summary = compare_summary(scenarios, ident, saved["x0"], results, open_loop)
    return write_document(out, summary, results, open_loop)
