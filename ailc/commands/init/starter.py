"""``ailc init``: a starting scenario for a new aircraft, from its identified reduced model.

Every value the scenario gets is written with its rule beside it (a YAML comment). The rules
are those that reproduce ``scenarios/jsbsim_737.yaml`` (docs/DESIGN.md, "What made it learn")
from the 737's linearisation (Lbar_a = 0.641 1/s, M_alpha = -2.635 1/s^2, M_q = -1.03 1/s,
M_delta = 2.436 1/s^2: short period 1.82 rad/s) and a 3 deg, 20 s sine:

- c1 = 3 Lbar_a (the rate at which alpha turns into gamma, three times over), to one significant
  figure; c2 = 2 c1 (the alpha loop twice as fast), c3 = c1 / 2 (the q loop leans on the
  airframe's own pitch damping);
- the command filters' tau = 1 / (10 omega_sp), rounded down to one significant figure, >= 4 dt;
- trial T = the reference's period (one cycle); the time network has 21 centres over [0, T]
  (T/20 apart, that wide): learning holds a feed-forward in time (DESIGN.md);
- network ranges: gamma = the reference's offset +- 1.1 x its peak deviation (rounded up to
  0.01 rad); alpha about the middle of alpha_r, the alpha the reference needs through the model
  (:func:`ailc.judging.advice.demand`: y_r_dot / Lbar_a from trim), +- 2 x its half-width; q likewise
  about q_r = y_r_dot + alpha_r_dot, +- 2.5 x (both to the nearest 0.01, >= 0.01); the
  state widths 1 rad (>= 10 x every range: nearly functions of time along the trajectory);
- Assumption 3: a1 = Lbar_a and a3 = M_delta within -40% / +40% of the identified values;
- the adaptation gains, initial estimates, Delta_k and its floor, S_max: the 737's, which are
  per unit of the normalised networks, not of the airframe.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ailc.commands.identify.fit import identify_plant
from ailc.commands.inputs import Target, resolve_target
from ailc.commands.schema.json_schema import editor_comment
from ailc.core.catalog import is_name
from ailc.core.errors import AILCError, ScenarioError
from ailc.core.findings import THRESHOLDS
from ailc.core.registry import plant_class
from ailc.core.schema import LIMITS
from ailc.flying.campaign import run_campaign
from ailc.judging.advice import advice, demand
from ailc.judging.verdicts import check_u_smooth
from ailc.plants.facts import ModelParams
from ailc.scenario import reference as ref_mod
from ailc.scenario.file import Scenario, parse_scenario

__all__ = [
    "controller_block",
    "Target",
    "resolve_target",
    "Design",
    "design",
    "scenario_text",
    "reference_arg",
    "identified_model",
    "starter_name",
    "first_trial_trouble",
    "backed_off",
    "render",
    "Started",
    "starter_design",
    "BACK_OFFS",
    "MARGIN",
    "DEFAULT_REFERENCE",
]

#: Assumption 3's margin around the identified Lbar_a and M_delta (a fraction: -40% .. +40%)
MARGIN = 0.4
#: the reference when none is given: the 737's (3 deg over a 20 s period, offset to the trim)
DEFAULT_REFERENCE = {"amplitude": 0.05236, "period": 20.0, "offset": "initial"}
#: the adaptation gains: the 737's (per unit of the normalised networks, not of the airframe)
GAINS = {"G1": 0.5, "G2": 1.0, "G3": 5.0, "G4": 0.5, "G5": 1.0, "G6": 0.5, "G7": 1.0, "G8": 0.5}


def _profile_key(plant: dict) -> str | None:
    """The key of a ``plant`` section that names an aircraft profile (None: its plant reads none)."""
    return plant_class(plant["type"]).profile_key


def _sig(x: float, how=round) -> float:
    """``x`` to one significant figure (``how``: round, math.floor or math.ceil)."""
    if x == 0 or not math.isfinite(x):
        return x
    e = 10.0 ** math.floor(math.log10(abs(x)))
    return float(f"{how(x / e) * e:.6g}")


def _step(x: float, step: float, how=round) -> float:
    return float(f"{max(how(x / step), 1) * step:.6g}")


@dataclass
class Design:
    """The values ``ailc init`` writes, each with its rule (``rules[key]``)."""

    values: dict
    rules: dict


def design(model: ModelParams, reference: dict, T: float | None, dt: float, offset: float) -> Design:
    """The starting design for ``model`` flying ``reference`` (a validated ``reference`` mapping)
    from gamma = ``offset`` (rad) at sample period ``dt`` (s); ``T`` None: from the reference."""
    # Long: one rule per value, each written beside it; split, the rules would be read in pieces

    v: dict[str, Any] = {}  # (the values: numbers, pairs, lists, the reference and the bounds' mapping)
    r: dict[str, str] = {}
    ref, _ = ref_mod.from_config(reference)
    T, r["T"] = trial_length(reference, T, dt)
    v["T"] = T
    if reference.get("shape", "sine") in ("sine", "sines") and "ramp_tau" not in reference:
        reference = {**reference, "ramp_tau": float(f"{T / 10:.4g}")}
        ref, _ = ref_mod.from_config(reference)
        r["ramp_tau"] = "T / 10: the sine faded in, so the trimmed aircraft starts at rest"
    v["reference"] = reference
    t = np.arange(int(round(T / dt))) * dt
    y = ref.with_offset(offset).sample(t)
    dev = float(np.max(np.abs(y[:, 0] - offset)))
    need = demand(y, dt, model)
    w, z = model.short_period()
    if w is None:  # no short-period oscillation: the rate of the (alpha, q) pair's damping instead
        w, z = max(model.Lbar_a - model.M_q, 1.0), 0.5
    v["omega_sp"], v["zeta_sp"] = w, z
    v["c1"] = _sig(3 * model.Lbar_a)
    r["c1"] = f"3 Lbar_a = {3 * model.Lbar_a:.3g}, to one significant figure"
    v["c2"], r["c2"] = v["c1"] * 2, "2 c1: the alpha loop twice as fast as the gamma loop"
    v["c3"], r["c3"] = v["c1"] / 2, "c1 / 2: the q loop leans on the airframe's own pitch damping"
    v["tau"] = max(_sig(1.0 / (10 * w), math.floor), float(f"{4 * dt:.3g}"))
    r["tau"] = f"1 / (10 omega_sp) (omega_sp = {w:.3g} rad/s), rounded down, >= 4 dt"
    v["spacing"] = T / 20
    r["time"] = f"21 centres over [0, T], T/20 = {T / 20:.3g} s apart and as wide"
    half = math.ceil(1.1 * dev / 0.01 - 1e-9) * 0.01 if dev > 0 else 0.01
    v["gamma"] = (float(f"{offset - half:.4g}"), float(f"{offset + half:.4g}"))
    r["gamma"] = f"offset +- 1.1 x the peak deviation {dev:.4g} rad, up to 0.01"
    v["alpha"] = _around(need.alpha, 2.0)
    r["alpha"] = (
        f"alpha_r = (y_r_dot - Lbar_0 + (g/VT) cos y_r) / Lbar_a spans [{need.alpha[0]:.3g}, "
        f"{need.alpha[1]:.3g}] rad: its middle +- 2 x its half-width, to 0.01"
    )
    v["q"] = _around(need.q, 2.5)
    r["q"] = (
        f"q_r = y_r_dot + alpha_r_dot spans [{need.q[0]:.3g}, {need.q[1]:.3g}] rad/s: its middle "
        "+- 2.5 x its half-width, to 0.01"
    )
    reach = max(half, (v["alpha"][1] - v["alpha"][0]) / 2, (v["q"][1] - v["q"][0]) / 2)
    v["width"] = max(1.0, _sig(10 * reach, math.ceil))
    r["width"] = "1 rad, >= 10 x every state range: the networks nearly functions of time"
    lo, hi = 1 - MARGIN, 1 + MARGIN
    v["bounds"] = {
        "a1_min": _3(lo * model.Lbar_a),
        "a1_max": _3(hi * model.Lbar_a),
        "a3_min": _3(lo * model.M_delta),
        "a3_max": _3(hi * model.M_delta),
    }
    r["bounds"] = (
        f"identified Lbar_a = {model.Lbar_a:.4g}, M_delta = {model.M_delta:.4g}, "
        f"-{MARGIN:.0%} / +{MARGIN:.0%}"
    )
    v["max_abs_state"] = [max(0.5, _sig(5 * (abs(offset) + half), math.ceil)), 0.3, 1.0]
    r["max_abs_state"] = (
        "the 737's [0.5, 0.3, 1.0] (gamma: 5 x the reference's reach where larger); "
        "without an envelope, the alpha and u a reference may ask (ailc validate)"
    )
    v["max_abs_u"] = 1.0
    r["max_abs_u"] = "1 rad: beyond any elevator's travel"
    return Design(v, r)


def controller_block(d: Design) -> dict:
    """The ``controller`` mapping of the starting scenario of design ``d``: what
    :func:`scenario_text` writes, without its comments (:mod:`ailc.explain` flies it in place of
    a failing scenario's controller)."""
    v = d.values
    return {
        "c1": v["c1"],
        "c2": v["c2"],
        "c3": v["c3"],
        **GAINS,
        "rbf": {
            "nodes": 21,
            **{x: {"range": list(v[x]), "width": v["width"]} for x in ("gamma", "alpha", "q")},
            "time": {"range": [0.0, float(f"{v['T']:.6g}")], "width": float(f"{v['spacing']:.4g}")},
        },
        "initial": {
            "w1": 0.0,
            "w2": 0.0,
            "w3": 0.0,
            "S1": 0.01,
            "S2": 0.01,
            "S3": 0.01,
            "P1": 0.01,
            "P2": 0.01,
        },
        "delta_k": {"a": 1.0, "l": 2, "floor": 0.2},
        "p_law_sign": "lyapunov",
        "derivative": {"method": "filter", "tau": v["tau"]},
        "bounds": dict(v["bounds"]),
        "projection": {"P_from_assumption3": True, "S_max": [1.0, 1.0, 1.0]},
    }


def trial_length(reference: dict, T: float | None, dt: float) -> tuple[float, str]:
    """The trial length T (s) and its rule: ``T`` (``--T``) if given, else the reference's period
    (a sine's; 20 s for the other shapes); its samples at ``dt`` (s) at least one and within
    :data:`ailc.core.schema.LIMITS`, checked before any is allocated (AILCError naming the option)."""
    periodic = reference.get("shape", "sine") in ("sine", "sines")
    if T is not None:
        rule, where = "as given (--T)", "--T"
    elif periodic:
        T = float(
            max(
                t.get("period", 2 * math.pi / t.get("omega", 1.0))
                for t in reference.get("terms", [reference])
            )
        )
        rule, where = "the reference's period (one cycle)", "--reference (its period sets T)"
    else:
        T, rule, where = 20.0, "20 s (the 737's; give --T for the shape's own length)", "--T"
    lim = LIMITS["samples"]
    if not T >= dt:
        raise AILCError(
            f"{where}: T = {T:.4g} s is shorter than the sample period dt = {dt:.4g} s: a trial "
            "needs at least one sample"
        )
    if not T / dt <= lim.most:
        raise AILCError(
            f"{where}: T = {T:.4g} s at dt = {dt:.4g} s gives {T / dt:.4g} {lim.what}; at most "
            f"{lim.most:g} ({lim.why})"
        )
    return T, rule


def _around(span: tuple[float, float], factor: float) -> tuple[float, float]:
    """A network range about the middle of ``span``, ``factor`` x its half-width (each to 0.01)."""
    mid, half = (span[0] + span[1]) / 2, (span[1] - span[0]) / 2
    c, h = round(mid / 0.01) * 0.01, _step(factor * half, 0.01)
    return float(f"{c - h:.4g}"), float(f"{c + h:.4g}")


def _3(x: float) -> float:
    return float(f"{x:.3g}")


def _flow(d) -> str:
    return yaml.safe_dump(d, default_flow_style=True, sort_keys=False, width=1000).strip()


def scenario_text(
    name: str,
    target: Target,
    plant_cfg: dict,
    model: ModelParams,
    source: str,
    d: Design,
    dt: float,
    command: str,
) -> str:
    """The starting scenario's YAML, every value with its rule beside it."""
    v, r = d.values, d.rules
    ref = dict(v["reference"])
    t_w = float(f"{v['spacing']:.4g}")
    lines = [
        "# yaml-language-server: $schema={schema}",
        f"# Written by `{command}`: a starting scenario from the identified reduced model",
        f"# ({source}: Lbar_a {model.Lbar_a:.4g}, M_alpha {model.M_alpha:.4g}, M_q {model.M_q:.4g}, "
        f"M_delta {model.M_delta:.4g};",
        f"# short period {v['omega_sp']:.3g} rad/s, damping {v['zeta_sp']:.2f}). Each value's rule is "
        "beside it (ailc/starter.py).",
        f"name: {name}",
        f"description: Starting scenario for {target.source} from `ailc init` (edit freely).",
        "plant: " + _flow(plant_cfg),
        f"reference: {_flow(ref)}   # " + r.get("ramp_tau", "as given"),
        f"time: {{T: {v['T']:.6g}, dt: {dt!r}}}   # T: {r['T']}; dt: the plant's",
        "controller:",
        f"  c1: {v['c1']:g}   # {r['c1']}",
        f"  c2: {v['c2']:g}   # {r['c2']}",
        f"  c3: {v['c3']:g}   # {r['c3']}",
        "  # adaptation gains: the 737's (per unit of the normalised networks, not of the airframe)",
        *(f"  {k}: {g}" for k, g in GAINS.items()),
        "  rbf:",
        "    nodes: 21   # the time network's centres (below)",
        f"    gamma: {{range: [{v['gamma'][0]:g}, {v['gamma'][1]:g}], width: {v['width']:g}}}"
        f"   # {r['gamma']}",
        f"    alpha: {{range: [{v['alpha'][0]:g}, {v['alpha'][1]:g}], width: {v['width']:g}}}"
        f"   # {r['alpha']}",
        f"    q: {{range: [{v['q'][0]:g}, {v['q'][1]:g}], width: {v['width']:g}}}   # {r['q']}; "
        f"width: {r['width']}",
        f"    time: {{range: [0.0, {v['T']:.6g}], width: {t_w:g}}}   # {r['time']}",
        "  initial: {w1: 0.0, w2: 0.0, w3: 0.0, S1: 0.01, S2: 0.01, S3: 0.01, P1: 0.01, P2: 0.01}"
        "   # zero weights; P lifted into Assumption 3's box by the projection",
        "  delta_k: {a: 1.0, l: 2, floor: 0.2}   # the floor keeps 1/Delta_k <= 5 "
        "(without it the 737 is unstable by trial 15)",
        "  p_law_sign: lyapunov",
        f"  derivative: {{method: filter, tau: {v['tau']:g}}}   # {r['tau']}",
        "  bounds: " + _flow(v["bounds"]) + f"   # {r['bounds']}",
        "  projection: {P_from_assumption3: true, S_max: [1.0, 1.0, 1.0]}   # P1, P2 in [1/a_iM, 1/a_im]",
        "trials: 50",
        "traces: {keep: [5, 10]}",
        f"divergence: {{max_abs_u: {v['max_abs_u']!r}, max_abs_state: {_flow(v['max_abs_state'])}}}"
        f"   # u: {r['max_abs_u']}; state: {r['max_abs_state']}",
        f"output: runs/{name}",
    ]
    return "\n".join(lines) + "\n"


def plant_for(target: Target, out: Path) -> dict:
    """The starting scenario's ``plant`` section: the target's (a profile's path relative to
    ``out``'s folder)."""
    cfg = dict(target.scenario.raw["plant"]) if target.scenario is not None else dict(target.plant)
    key = _profile_key(target.plant)
    if key is not None:
        if target.scenario is not None:
            cfg[key] = target.scenario.plant[key]
        if not is_name(str(cfg[key])):
            cfg[key] = Path(os.path.relpath(cfg[key], os.path.abspath(out.parent))).as_posix()
    return cfg


def identified_model(plant) -> tuple[ModelParams, str]:
    """The plant's own small-perturbation model, else the least-squares fit (ailc.identify)."""
    lin = plant.linearise()
    if lin is not None:
        return lin, "the plant's linearisation at trim"
    return identify_plant(plant).least_squares.params, "a least-squares fit of a flown multistep"


def reference_arg(text: str | dict | None, base_dir: Path) -> dict:
    """``--reference``: a mapping of reference keys, or it as YAML text (e.g. ``{amplitude: 0.03,
    period: 30}``); None: :data:`DEFAULT_REFERENCE`. ``offset`` defaults to ``initial``; a table's
    file is relative to ``base_dir``."""

    if text is None:
        return dict(DEFAULT_REFERENCE)
    if isinstance(text, dict):
        raw = dict(text)
    else:
        if not isinstance(text, str):
            text = repr(text)
        try:
            raw = yaml.safe_load(text)
        except yaml.YAMLError as err:
            raise AILCError(f"--reference: not YAML ({type(err).__name__}): {text[:60]!r}") from None
        if not isinstance(raw, dict):
            raise AILCError(
                f"--reference: must be a mapping like {{amplitude: 0.03, period: 30}}, got {text[:60]!r}"
            )
    raw.setdefault("offset", "initial")
    try:
        ref_mod.validate("reference", raw, base_dir)
    except ScenarioError as err:
        raise ScenarioError(err.key, err.message, "--reference") from None
    return raw


def starter_name(target: Target) -> str:
    """The starting scenario's name (and its default file's stem): ``init_`` and the target's."""
    stem = Path(target.source).stem if not target.source.isidentifier() else target.source
    return "init_" + "".join(c if c.isalnum() or c in "_-" else "_" for c in stem)


#: how many times ``ailc init`` halves c1-c3 when the starter's trial 1 fails (the rule of the back-off)
BACK_OFFS = 3


def first_trial_trouble(s, plant) -> str | None:
    """Why the scenario's first trial is no starting point, flown on ``plant`` (None: it is one): it
    diverged, saturated the actuator on more than :data:`ailc.core.findings.THRESHOLDS` ``saturated`` of
    its samples, or u chatters (:func:`ailc.judging.verdicts.check_u_smooth`)."""
    result = run_campaign(s.with_overrides({"trials": 1}), plant=plant)
    row = result.rows[0]
    if row["diverged"]:
        return f"diverged at t = {row['stop_time']:.3g} s ({row['reason']})"
    sat, n = int(row.get("sat_steps", 0)), int(row["samples"])
    if sat > THRESHOLDS["saturated"] * n:
        return f"saturated the elevator on {sat} of {n} samples"
    smooth = check_u_smooth(result)
    return None if smooth.verdict != "no" else smooth.text


def backed_off(d: Design, halvings: int, tried: list) -> Design:
    """``d`` with c1-c3 halved ``halvings`` times, the rule saying why (``tried``: each attempt's trouble)."""
    if not halvings:
        return d
    v, r = dict(d.values), dict(d.rules)
    for key in ("c1", "c2", "c3"):
        v[key] = d.values[key] / 2**halvings
    r["c1"] = d.rules["c1"] + f"; halved {halvings} time(s): trial 1 with the first design {tried[0]}"
    return Design(v, r)


def render(
    name: str, target: Target, path: Path, model: ModelParams, how: str, d: Design, command: str
) -> tuple[str, Scenario]:
    """(the file's text, its scenario) for design ``d`` written at ``path`` (its editor line and a
    profile's path are relative to it); ``how``: where ``model`` came from, ``command``: what the
    text says wrote it."""
    text = scenario_text(name, target, plant_for(target, path), model, how, d, target.dt, command)
    first = editor_comment(Path(os.path.abspath(path)), "scenario")  # the installed schema
    text = text.replace("# yaml-language-server: $schema={schema}", first, 1).lstrip("\n")
    data = yaml.safe_load(text)
    key = _profile_key(target.plant)
    if key is not None:  # (its folder may not exist yet: the profile read as is)
        data["plant"][key] = target.plant[key]
    return text, parse_scenario(data, str(path), Path(os.path.abspath(path.parent)))


@dataclass(frozen=True)
class Started:
    """What :func:`starter_design` settles on: the design kept (c1-c3 as written: after any
    halving), its file's text and scenario, the warnings ``ailc validate`` gives on it, and the
    reduced model the rules read and where it came from."""

    design: Design
    text: str
    scenario: Scenario
    warnings: tuple[str, ...]
    model: ModelParams
    model_source: str


def starter_design(
    target: Target,
    reference: dict,
    T: float | None,
    plant,
    *,
    name: str | None = None,
    path: Path | None = None,
    command: str = "",
) -> Started:
    """``ailc init``'s design for ``target`` flying ``reference`` (validated: :func:`reference_arg`)
    in trials of ``T`` s (None: the reference's period), its trial 1 flown on ``plant`` (the
    target's, built: ``target.build()``; the caller closes it): :func:`design` from the plant's
    identified model, then c1-c3 halved while that trial fails (:func:`backed_off`, at most
    :data:`BACK_OFFS` times). The one design ``ailc init`` writes and ``ailc explain`` flies;
    ``name``, ``path`` and ``command`` only name the file (defaults: :func:`starter_name`'s)."""
    name = starter_name(target) if name is None else name
    path = Path(f"{name}.yaml") if path is None else path
    command = command or f"ailc init {target.source}"
    model, how = identified_model(plant)
    initial = reference.get("offset", 0.0) == "initial"
    offset = plant.nominal_gamma() if initial else float(reference.get("offset", 0.0))
    first = design(model, reference, T, target.dt, offset)
    tried: list[str | None] = []
    for halvings in range(BACK_OFFS + 1):
        kept = backed_off(first, halvings, tried)
        text, s = render(name, target, path, model, how, kept, command)
        why = first_trial_trouble(s, plant)
        tried.append(why)
        if why is None:
            break
    warnings = advice(s, plant)
    if why is not None:
        warnings.append(
            f"the starter's trial 1 still fails after halving c1-c3 {BACK_OFFS} times "
            f"({why}): written as it is; fly it with care, or give a gentler reference"
        )
    elif len(tried) > 1:
        warnings.append(
            f"c1-c3 halved {len(tried) - 1} time(s): trial 1 of the starter's first design "
            f"{tried[0]}; with them halved it flies (the file says so beside c1)"
        )
    return Started(kept, text, s, tuple(warnings), model, how)
