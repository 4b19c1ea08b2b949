"""``ailc compare``: one scenario flown on JSBSim and on its reduced-model twin, side by side.

The *twin* is the paper's reduced model (eq. 2) with the parameters identified from the
scenario's JSBSim plant at its trim point (:func:`ailc.identify.identify_plant`), started
at the JSBSim plant's initial state x0 = (gamma_trim, 0, q_trim), without uncertainty terms
and sampled at the scenario's dt; reference, controller, trials and divergence bounds are
the scenario's own. The comparison, written into one folder ``DIR``:

1. open loop: the same elevator sequences (a fresh 3-2-1-1 multistep and the elevator
   JSBSim's first closed-loop trial applied) flown on both plants;
2. closed loop: both campaigns (``DIR/reduced/`` and ``DIR/jsbsim/``, complete run folders);
3. the paper's own section-4 model beside the identified one (short-period numbers computed
   from the 2x2 (alpha, q) subsystem);
4. a verdict per claim of the paper, on each plant.

Work runs in four jobs, two at a time in separate processes (``spawn``; one FDM per process
at any time): identification | JSBSim campaign, then twin campaign | open-loop flights.
Results do not depend on the scheduling. :func:`assemble` builds ``compare.json`` (every
number of the report) and ``compare.md`` from the saved folder alone (see
:mod:`ailc.compare_report`).

Units: rad, rad/s, s, m/s unless a name says otherwise; u is the nose-up elevator
deviation from trim (rad), x2 = alpha - alpha_trim (rad).
"""

from __future__ import annotations

import copy
import json
import math
import multiprocessing
import os
import sys
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numba as nb
import numpy as np
import yaml

from .campaign import assumption3_bounds, effective_controller, run_campaign
from .diagnosis import LEARNING_BAR, diagnose
from .errors import AILCError, ScenarioError
from .fileio import prepare_folder, read_npz, write_json, write_npz, write_text
from .finalize import finalize_run
from .progress import Progress
from .identify import fly_open_loop, identify_plant, multistep
from .reduced_model import ModelParams, ReducedPlant, _reduced_step
from .results import CampaignResult, finite_json
from .scenario import REDUCED_PARAMS, Scenario, build_plant, parse_scenario

__all__ = [
    "SIDES", "PAPER_PARAMS", "PAPER_X0", "PAPER_BOUNDS", "CLAIMS", "TWIN_SOURCE", "OPEN_LOOP", "RULES",
    "COMPARE_OUTPUTS", "MeteredReducedPlant", "check_compare_scenario", "identified_params", "twin_params",
    "twin_scenario", "prepare_output",
    "run_compare", "assemble", "build_summary", "projection_boxes", "model_properties",
    "open_loop_errors", "claim_verdicts", "applied_input",
]

#: the two sides, in the order the report shows them; also the run-folder names
SIDES = ("reduced", "jsbsim")
#: the paper's section-4 airframe (ModelParams' defaults are exactly these)
PAPER_PARAMS = {k: getattr(ModelParams(), k) for k in REDUCED_PARAMS}
#: the paper's initial state x(0) = [0 0 0] (gamma, alpha, q)
PAPER_X0 = (0.0, 0.0, 0.0)
#: the paper's Assumption-3 upper bounds (section 4: a1M = 0.74, a3M = 0.36)
PAPER_BOUNDS = {"a1_max": 0.74, "a3_max": 0.36}
#: which identification the twin uses: JSBSim's own tangent model at the trim point (exact
#: for small perturbations, independent of any excitation, trimmed at x0 by construction);
#: the least-squares fit is reported beside it and flown open loop as well
TWIN_SOURCE = "linearisation"
#: RK4 sub-steps per sample of the twin (identify.replay uses the same)
TWIN_SUBSTEPS = 2
#: the open-loop multistep: amplitude (rad, as in the identification) and a seed that the
#: identification does not use (it uses 1 and 2)
OPEN_LOOP = {"amplitude": 0.01, "seed": 3}
#: verdict thresholds (stated in the report)
RULES = {
    "error_yes": LEARNING_BAR["z1_ratio"],        # last max|z1| <= 5% of trial 1's: tends to zero
    "error_partly": 0.5,                         # <= 50%: learns only partly (diagnosis wording)
    "u_growth_tolerance": LEARNING_BAR["u_growth_tolerance"],   # max|u| end/start of a window
    "u_window": LEARNING_BAR["u_window"],        # trials in diagnose's u window (at most)
    "tail_fraction": 0.2,                        # "the last 20% of the trials"
    "estimates_growth_yes": 1.05,                # norm of all estimates, end/start of the tail
}
#: what a compare folder holds (cleared before a new comparison)
COMPARE_OUTPUTS = ("compare.md", "compare.json", "open_loop.npz", "identification.json", *SIDES)
_ESTIMATES = ("w1_norm", "w2_norm", "w3_norm", "S1", "S2", "S3", "P1", "P2")


# --- the twin -------------------------------------------------------------------------------

def check_compare_scenario(scenario: Scenario) -> None:
    """Refuse a scenario ``ailc compare`` cannot use (ScenarioError naming file and key)."""
    if scenario.plant_type != "jsbsim":
        raise ScenarioError("plant.type", "ailc compare needs a jsbsim scenario (it flies the JSBSim plant "
                            f"against a reduced twin identified from it), got {scenario.plant_type!r}",
                            scenario.source or "<scenario>")


def identified_params(identification: dict, source: str) -> dict:
    """Reduced-model params (:data:`ailc.scenario.REDUCED_PARAMS`) of one identification,
    ``linearisation`` or ``least_squares``, from :func:`ailc.identify.identify_plant`'s output."""
    return {k: float(identification[source]["params"][k]) for k in REDUCED_PARAMS}


def twin_params(identification: dict) -> tuple[str, dict]:
    """(source, params) of the twin: :data:`TWIN_SOURCE` if the plant has it, else least squares."""
    source = TWIN_SOURCE if TWIN_SOURCE in identification else "least_squares"
    return source, identified_params(identification, source)


def twin_scenario(scenario: Scenario, params: dict, x0, name_suffix: str = "reduced_twin",
                  plant_bounds: dict | None = None) -> Scenario:
    """The scenario with its plant replaced by the reduced model ``params`` started at ``x0``.

    No uncertainty terms; RK4 with :data:`TWIN_SUBSTEPS` sub-steps per sample at the
    scenario's dt; everything else (reference, controller, trials, divergence) unchanged.
    Assumption-3 bounds that the full plant supplies (``plant_bounds``, e.g. from its
    aircraft profile) are written into the twin's ``controller.bounds`` when the scenario
    gives none, so that both controllers derive the same projection from them. An identified
    parameter outside the schema (e.g. M_delta <= 0) is an AILCError.
    """
    data = copy.deepcopy(scenario.data)
    if not scenario.bounds and plant_bounds:
        data["controller"]["bounds"] = {k: float(v) for k, v in plant_bounds.items() if v is not None}
    data["name"] = f"{scenario.name}_{name_suffix}"
    data["description"] = (f"Reduced-model twin of {scenario.name}: the paper's model (eq. 2) with the parameters "
                           f"identified from its plant, no uncertainty terms, started at the plant's trim state.")
    data["plant"] = {"type": "reduced", "params": dict(params), "substeps": TWIN_SUBSTEPS,
                     "initial_state": [float(v) for v in x0]}
    data.pop("output", None)
    try:
        return _scenario(data, scenario.source)
    except ScenarioError as err:
        raise AILCError(f"{scenario.source}: the identified reduced twin is not a valid model "
                        f"({err.key}: {err.message})") from None


def _scenario(data: dict, source: str) -> Scenario:
    s = parse_scenario(data, source)
    s.source = source
    return s


@nb.njit(cache=True)
def _metered_step(handle, params, u, n, x, telem):
    """The reduced model's step, plus telem[n, 0] = 1.0 when u lies outside [lo, hi] (rad)."""
    inner, lo, hi = params
    status = _reduced_step(handle, inner, u, n, x, telem)
    telem[n, 0] = 1.0 if (u < lo or u > hi) else 0.0
    return status


@dataclass
class MeteredReducedPlant(ReducedPlant):
    """The reduced model, unchanged (u is applied unclipped), that counts the samples whose u
    lies outside ``u_range`` (rad): the elevator range of the JSBSim plant it stands beside.

    Telemetry column ``saturated`` (1.0 beyond the range) and per-trial ``sat_steps``, named
    as the JSBSim plant's, so both plants' trials.csv carry the same saturation column.
    """

    u_range: tuple = (-math.inf, math.inf)

    telemetry_labels = ("saturated",)
    telemetry_units = ("1",)
    trial_columns = ("sat_steps",)

    def kernel(self):
        step, handle, params = super().kernel()
        return _metered_step, handle, (params, float(self.u_range[0]), float(self.u_range[1]))

    def trial_metrics(self, telem: np.ndarray) -> dict:
        return {"sat_steps": int(np.count_nonzero(telem[:, 0]))}

    def describe(self) -> dict:
        return {**super().describe(), "sat_steps_counts": (
            f"samples with u outside [{self.u_range[0]:.4g}, {self.u_range[1]:.4g}] rad (the JSBSim elevator's "
            "range from trim); the reduced model applies u unclipped")}


# --- jobs (run in worker processes; arguments and results are plain data) --------------------

def _identify_job(data: dict, source: str) -> dict:
    """Both identifications of the scenario's plant, its initial state and description."""
    plant = build_plant(_scenario(data, source), None)
    try:
        x0 = plant.reset()
        try:
            ident = identify_plant(plant)
        except RuntimeError as err:
            raise AILCError(f"{source}: identification failed: {err}") from None
        return {"identification": ident, "x0": [float(v) for v in x0], "describe": plant.describe()}
    finally:
        plant.close()


def _campaign_job(side: str, data: dict, source: str, run_dir: str, u_range, quiet: bool) -> dict:
    """Run one side's campaign into ``run_dir`` and finish the run folder; return its status."""
    scenario, run_dir = _scenario(data, source), Path(run_dir)
    write_text(run_dir / "scenario.yaml", yaml.safe_dump(data, sort_keys=False))
    plant = None
    if scenario.plant_type == "reduced" and u_range is not None:
        cfg = {k: v for k, v in scenario.plant.items() if k != "type"}
        plant = MeteredReducedPlant.from_config(cfg, dt=scenario.dt, T=scenario.T)
        plant.u_range = tuple(u_range)
    try:
        result = run_campaign(scenario, run_dir, progress=Progress(quiet, every=2.0, label=side), plant=plant)
    finally:
        if plant is not None:
            plant.close()
    finalize_run(result, scenario, run_dir)
    return {"status": result.status, "message": result.message, "trials_run": result.trials_run}


def _open_loop_job(full: dict, twins: dict[str, dict], source: str, inputs: dict[str, np.ndarray]) -> dict:
    """Fly every input sequence open loop on the full plant and on each twin, from their x0.

    Returns arrays ``{input}_u`` (n,), ``{input}_x_{plant}`` (m+1, 3) and, for a plant with
    an airspeed telemetry, ``{input}_dV_jsbsim`` (m,), V_T - V_T trim (m/s).
    """
    out: dict[str, np.ndarray] = {}
    for name, data in {"jsbsim": full, **twins}.items():
        plant = build_plant(_scenario(data, source), None)
        try:
            for key, u in inputs.items():
                x, telem, n = fly_open_loop(plant, np.asarray(u, dtype=float))
                out[f"{key}_u"] = np.asarray(u, dtype=float)
                out[f"{key}_x_{name}"] = x
                if "VT" in plant.telemetry_labels:
                    vt = telem[:n, plant.telemetry_labels.index("VT")]
                    out[f"{key}_dV_{name}"] = vt - plant.describe()["VT_trim"]
        finally:
            plant.close()
    return out


_JOBS = {"identify": _identify_job, "campaign": _campaign_job, "open_loop": _open_loop_job}


def _run_job(name: str, *args):
    """Entry point of a worker: run job ``name``; errors cross the process boundary as AILCError."""
    try:
        return _JOBS[name](*args)
    except AILCError as err:          # ScenarioError does not unpickle; its text is what matters
        raise AILCError(str(err)) from None


class _Inline:
    """The executor interface, run in this process (one worker, or none wanted)."""

    def submit(self, fn, *args) -> Future:
        f: Future = Future()
        try:
            f.set_result(fn(*args))
        except Exception as err:
            f.set_exception(err)
        return f

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def _executor(workers: int | None):
    """Two spawned worker processes when the machine has 2+ cores (``workers`` overrides)."""
    n = min(2, os.cpu_count() or 1) if workers is None else workers
    if n < 2:
        return _Inline()
    return ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn"))


# --- the comparison ----------------------------------------------------------------------------

def prepare_output(out_dir: Path) -> bool:
    """Create ``out_dir`` or clear a previous comparison's outputs in it. Returns True if created."""
    return prepare_folder(out_dir, COMPARE_OUTPUTS, ("cmp_*.png",))


def applied_input(result: CampaignResult, trial: int = 1) -> np.ndarray:
    """The input (rad) the plant applied in ``trial``: the JSBSim telemetry ``elevator`` (after
    its limiter), or the controller's u for a plant without one."""
    tr = result.traces[trial]
    return np.array(tr["elevator"] if "elevator" in tr.telemetry_labels else tr["u"], dtype=float)


def _say(quiet: bool, msg: str) -> None:
    if not quiet:
        sys.stderr.write(f"compare: {msg}\n")
        sys.stderr.flush()


def run_compare(scenario: Scenario, out_dir: str | Path, *, workers: int | None = None, quiet: bool = False) -> dict:
    """Run the whole comparison of ``scenario`` into ``out_dir`` (see the module docstring).

    ``out_dir`` should be empty of compare outputs (:func:`prepare_output`). Returns the
    summary written to ``compare.json``; its ``status.exit_code`` is 0 when both campaigns
    completed, 1 when either diverged. Raises AILCError on bad input (e.g. a trim failure).
    """
    out = Path(out_dir)
    src = scenario.source or "<scenario>"
    with _executor(workers) as pool:
        _say(quiet, f"identifying {src}'s plant and flying its campaign ({scenario.trials} trials)")
        f_ident = pool.submit(_run_job, "identify", scenario.data, src)
        f_full = pool.submit(_run_job, "campaign", "jsbsim", scenario.data, src, str(out / "jsbsim"), None, quiet)
        ident = {"scenario_source": src, **f_ident.result()}
        write_json(out / "identification.json", finite_json(ident))
        twins = _twins(scenario, ident)
        p = twins["reduced"].plant["params"]
        _say(quiet, f"reduced twin from the {twin_params(ident['identification'])[0]}: "
             + ", ".join(f"{k} {p[k]:.4g}" for k in ("Lbar_a", "Lbar_0", "M_alpha", "M_q", "M_delta")))
        f_twin = pool.submit(_run_job, "campaign", "reduced", twins["reduced"].data, src, str(out / "reduced"),
                             _u_range(ident["describe"]), quiet)
        f_full.result()
        inputs = {"multistep": multistep(scenario.dt, scenario.T, OPEN_LOOP["amplitude"], seed=OPEN_LOOP["seed"]),
                  "trial1": applied_input(CampaignResult.load(out / "jsbsim"))}
        f_open = pool.submit(_run_job, "open_loop", scenario.data, {k: t.data for k, t in twins.items()}, src, inputs)
        write_npz(out / "open_loop.npz", {**f_open.result(), "dt": np.array(scenario.dt)})
        f_twin.result()
    _say(quiet, "writing the report")
    return assemble(out)


def _twins(scenario: Scenario, ident: dict) -> dict[str, Scenario]:
    """The twin (``reduced``) and, when it is not the twin already, the least-squares one."""
    identification, x0 = ident["identification"], ident["x0"]
    bounds = ident["describe"].get("bounds")
    source, params = twin_params(identification)
    twins = {"reduced": twin_scenario(scenario, params, x0, plant_bounds=bounds)}
    if "least_squares" in identification and source != "least_squares":
        twins["least_squares"] = twin_scenario(scenario, identified_params(identification, "least_squares"), x0,
                                               "ls_twin", plant_bounds=bounds)
    return twins


def _u_range(describe: dict) -> tuple[float, float] | None:
    """(u_min, u_max) rad of the plant's elevator, from trim; None if the plant has no limits."""
    el = describe.get("elevator") or {}
    if "u_min_rad" in el and "u_max_rad" in el:
        return float(el["u_min_rad"]), float(el["u_max_rad"])
    return None


# --- numbers ------------------------------------------------------------------------------------

def model_properties(params: dict, x0=(0.0, 0.0, 0.0)) -> dict:
    """What a reduced-model parameter set means for a control engineer (computed, not guessed).

    The (alpha, q) subsystem of eq. 2 at constant gamma is x_dot = A x + B u with
    A = [[-Lbar_a, 1], [M_alpha, M_q]], B = [0, M_delta]: its characteristic polynomial is
    s^2 + (Lbar_a - M_q) s + (-M_alpha - Lbar_a M_q). Returned (units in the names):
    eigenvalues, short-period natural frequency ``omega_n`` (rad/s) and damping ratio
    ``zeta`` (None when the roots are real and of opposite sign), ``sqrt_minus_M_alpha``
    (rad/s; None when M_alpha >= 0: statically unstable), unstable root and its time to
    double (s), damped period (s), flight-path lag 1/Lbar_a (s), steady alpha per rad of
    elevator M_delta/omega_n^2, and gamma_dot, q_dot at ``x0`` with u = 0 (rad/s, rad/s^2; 0
    when the model is trimmed there).
    """
    la, ma, mq, md = params["Lbar_a"], params["M_alpha"], params["M_q"], params["M_delta"]
    A = np.array([[-la, 1.0], [ma, mq]])
    eig = np.linalg.eigvals(A)
    eig = sorted(eig, key=lambda z: (z.real, z.imag))
    det, tr = float(np.linalg.det(A)), float(np.trace(A))
    stable = det > 0 and tr < 0
    wn = math.sqrt(det) if det > 0 else None
    zeta = -tr / (2 * wn) if wn else None
    unstable = max(z.real for z in eig)
    g, VT = params["g"], params["VT"]
    gx, ax, qx = x0
    out = {
        "statically_stable": ma < 0,
        "sqrt_minus_M_alpha_radps": math.sqrt(-ma) if ma < 0 else None,
        "eigenvalues": [[float(z.real), float(z.imag)] for z in eig],
        "stable": stable,
        "omega_n_radps": wn,
        "zeta": zeta,
        "damped_period_s": 2 * math.pi / (wn * math.sqrt(1 - zeta**2)) if zeta is not None and zeta < 1 else None,
        "unstable_root_per_s": float(unstable) if unstable > 0 else None,
        "time_to_double_s": math.log(2) / unstable if unstable > 0 else None,
        "path_lag_s": 1.0 / la,
        "alpha_per_elevator": md / det if det > 0 else None,
        "gamma_dot_at_x0_radps": la * ax - (g / VT) * math.cos(gx) + params["Lbar_0"],
        "q_dot_at_x0_radps2": ma * ax + mq * qx + params.get("M_0", 0.0),
        "P1_true": 1.0 / la,
        "P2_true": 1.0 / md,
    }
    return out


def open_loop_errors(x_full: np.ndarray, x_twin: np.ndarray) -> dict:
    """Per state (gamma, alpha, q): rms and max of (full - twin), rms of the full plant's
    deviation from its initial value (the signal), and rms error / rms signal. Over the
    samples both flew."""
    m = min(len(x_full), len(x_twin))
    err = x_full[:m] - x_twin[:m]
    out = {"samples": int(m)}
    for i, name in enumerate(("gamma", "alpha", "q")):
        rms = float(np.sqrt(np.mean(err[:, i] ** 2)))
        sig = float(np.sqrt(np.mean((x_full[:m, i] - x_full[0, i]) ** 2)))
        out[name] = {"rms": rms, "max": float(np.max(np.abs(err[:, i]))), "rms_signal": sig,
                     "relative": rms / sig if sig > 0 else None}
    return out


def _tail(values: np.ndarray) -> np.ndarray:
    """The last :data:`RULES` ``tail_fraction`` of ``values`` (at least 2 entries if there are)."""
    n = len(values)
    w = min(n, max(2, math.ceil(RULES["tail_fraction"] * n)))
    return values[n - w:]


def _growth(values: np.ndarray) -> float | None:
    """end/start of a series, None when undefined."""
    if len(values) < 2 or not values[0] > 0 or not np.all(np.isfinite(values)):
        return None
    return float(values[-1] / values[0])


def projection_boxes(scenario: Scenario, bounds: dict) -> dict:
    """The P boxes the controller flies with (``ailc.campaign.effective_controller``)."""
    cfg = effective_controller(scenario, bounds)
    return {"P1": cfg.P1_bounds, "P2": cfg.P2_bounds}


def _at_bounds(last: dict, scenario: Scenario, bounds: dict) -> list[str]:
    """Estimates that end the campaign on a projection bound (their boundedness is the
    projection's, not the adaptive law's)."""
    limits = {name: box for name, box in projection_boxes(scenario, bounds).items() if box}
    if scenario.controller.S_max:
        limits.update({f"S{i + 1}": (b,) for i, b in enumerate(scenario.controller.S_max)})
    return [f"{name} = {b:.4g}" for name, box in limits.items() for b in box
            if math.isclose(last[name], b, rel_tol=1e-9, abs_tol=1e-12)]


def claim_verdicts(result: CampaignResult, numbers: dict, scenario: Scenario, u_range=None,
                   bounds: dict | None = None) -> dict:
    """Verdict ("yes", "partly", "no", "n/a") and numbers for each claim, on one campaign.

    ``numbers`` are :func:`ailc.diagnosis.diagnose`'s. The rules (:data:`RULES`):

    - ``bounded`` (closed loop stays bounded): no trial diverged.
    - ``error_to_zero``: last max|z1| <= 5% of trial 1's -> yes, <= 50% -> partly, else no
      (no if a trial diverged).
    - ``estimates_bounded``: every estimate finite in every trial, and the Euclidean norm of
      (|w1|, |w2|, |w3|, S1..S3, P1, P2) grows by at most x1.05 over the last 20% of the
      trials -> yes; finite but still growing -> partly; not finite -> no.
    - ``u_settles``: max|u| over diagnose's window (last min(100, K) trials) grows by at most
      x1.01 -> yes; only over the last 20% -> partly (it settled late); else no.
    - ``u_in_range`` (not a claim of the paper; is u an elevator?): no sample beyond the
      elevator range -> yes; only in earlier trials -> partly; in the last trial -> no.
    """
    rows = result.rows
    complete = [r for r in rows if not r["diverged"]]
    diverged = next((r for r in rows if r["diverged"]), None)
    out = {}

    out["bounded"] = ({"verdict": "no", "diverged_trial": diverged["trial"], "stop_time_s": diverged["stop_time"],
                       "reason": diverged["reason"], "trials_run": len(rows)} if diverged else
                      {"verdict": "yes", "trials_run": len(rows)})

    z = {k: numbers.get(k) for k in ("first_max_abs_z1", "last_max_abs_z1", "z1_ratio", "first_rms_z1",
                                     "last_rms_z1", "rms_ratio", "last_complete_trial")}
    if len(complete) < 2:
        v = "n/a"
    elif diverged:
        v = "no"
    else:
        r = z["z1_ratio"]
        v = "yes" if r <= RULES["error_yes"] else "partly" if r <= RULES["error_partly"] else "no"
    z["tail_ratio"] = _growth(_tail(np.array([r["max_abs_z1"] for r in complete])))
    out["error_to_zero"] = {"verdict": v, **z}

    est = np.array([[r[k] for k in _ESTIMATES] for r in rows], dtype=float)
    finite = bool(np.all(np.isfinite(est))) if len(est) else False
    e = {"finite": finite, "norm_growth": None, "growth": {}, "at_projection_bound": []}
    if len(complete) >= 2 and finite:
        tail = _tail(np.array([[r[k] for k in _ESTIMATES] for r in complete], dtype=float))
        e["tail_trials"] = [int(complete[-len(tail)]["trial"]), int(complete[-1]["trial"])]
        e["norm_growth"] = _growth(np.linalg.norm(tail, axis=1))
        e["growth"] = {k: _growth(np.abs(tail[:, i])) for i, k in enumerate(_ESTIMATES)}
        e["at_projection_bound"] = _at_bounds(complete[-1], scenario, bounds or {})
    e["final"] = {k: float(rows[-1][k]) for k in _ESTIMATES} if rows else {}
    if not finite:
        v = "no" if rows else "n/a"
    elif e["norm_growth"] is None:
        v = "n/a"
    else:
        v = "yes" if e["norm_growth"] <= RULES["estimates_growth_yes"] else "partly"
    out["estimates_bounded"] = {"verdict": v, **e}

    umax = np.array([r["max_abs_u"] for r in complete], dtype=float)
    u = {"u_growth": numbers.get("u_growth"), "u_window": numbers.get("u_window"),
         "u_window_start": numbers.get("u_window_start"), "u_window_end": numbers.get("u_window_end"),
         "tail_growth": _growth(_tail(umax))}
    tol = RULES["u_growth_tolerance"]
    if u["u_growth"] is None or not math.isfinite(u["u_growth"]):
        v = "n/a"
    else:
        v = ("yes" if u["u_growth"] <= tol else
             "partly" if u["tail_growth"] is not None and u["tail_growth"] <= tol else "no")
    out["u_settles"] = {"verdict": v, **u}

    sat = [int(r["sat_steps"]) for r in rows] if rows and "sat_steps" in rows[0] else None
    s = {"u_range": list(u_range) if u_range else None, "max_abs_u": numbers.get("max_abs_u_overall"),
         "sat_steps_total": sum(sat) if sat is not None else None,
         "sat_steps_first": sat[0] if sat else None, "sat_steps_last": sat[-1] if sat else None,
         "trials_with_saturation": sum(1 for x in sat if x) if sat is not None else None,
         "samples_per_trial": int(rows[0]["samples"]) if rows else None}
    if sat is None or not rows:
        v = "n/a"
    else:
        v = "yes" if s["sat_steps_total"] == 0 else "no" if sat[-1] else "partly"
    out["u_in_range"] = {"verdict": v, **s}
    return out


#: the claims, in the report's order: key -> what is claimed (None: not the paper's claim)
CLAIMS = {
    "bounded": "all closed-loop signals stay bounded (no trial diverges)",
    "error_to_zero": "the tracking error tends to zero as k grows",
    "estimates_bounded": "the estimates stay bounded",
    "u_settles": "the control u_k settles",
    "u_in_range": "u stays within the elevator's range (a practical check, not a claim of the paper)",
}


def _side_numbers(result: CampaignResult, scenario: Scenario, params: dict, u_range, bounds: dict) -> dict:
    """Closed-loop numbers of one campaign: diagnosis, per-trial series, verdicts."""
    diag = diagnose(result, model_params=params, bounds=bounds)
    per_trial = {c: result.column(c).tolist() for c in ("trial", "max_abs_z1", "rms_z1", "max_abs_u", "norm_u",
                                                        "P1", "P2") if c in result.columns}
    for c in ("sat_steps", "max_abs_dV"):
        if c in result.columns:
            per_trial[c] = result.column(c).tolist()
    return {
        "status": result.status, "message": result.message,
        "trials_run": result.trials_run, "trials_planned": result.trials_planned,
        "diagnosis": diag["numbers"], "findings": diag["findings"],
        "learning_bar": {"met": bool(diag.get("bar_met")), "bar": diag.get("bar", "")},
        "per_trial": per_trial,
        "verdicts": claim_verdicts(result, diag["numbers"], scenario, u_range, bounds),
    }


def _plant_facts(desc: dict, x0) -> dict:
    keys = ("aircraft", "model", "description", "jsbsim_version", "VT_trim", "altitude_trim_ft", "gamma_trim",
            "alpha_trim", "theta_trim", "elevator_trim", "throttle_trim")
    facts = {k: desc[k] for k in keys if k in desc}
    facts["x0"] = [float(v) for v in x0]
    facts["u_range"] = list(_u_range(desc)) if _u_range(desc) else None
    facts["label"] = f"JSBSim {desc['model']}" if "model" in desc else f"{desc.get('plant', 'plant')} (stand-in)"
    return facts


def build_summary(scenario: Scenario, identification: dict, x0, results: dict[str, CampaignResult],
                  open_loop: dict[str, np.ndarray]) -> dict:
    """Every number of the comparison (what compare.json holds and compare.md shows).

    ``scenario``: the full plant's; ``identification``: identify_plant's output; ``x0``: the
    full plant's measured initial state; ``results``: the two campaigns by side;
    ``open_loop``: the arrays of open_loop.npz.
    """
    full = results["jsbsim"]
    facts = _plant_facts(full.plant, x0)
    source, params = twin_params(identification)
    bounds = assumption3_bounds(scenario, full.plant)
    exit_code = 0 if all(results[s].success for s in SIDES) else 1
    summary = {
        "scenario": {"name": scenario.name, "source": scenario.source, "T": scenario.T, "dt": scenario.dt,
                     "trials": scenario.trials, "samples_per_trial": scenario.n_samples,
                     "description": scenario.description.strip(),
                     "gains": {k: getattr(scenario.controller, k) for k in ("c1", "c2", "c3")}},
        "plants": {"jsbsim": facts, "reduced": {"label": "reduced twin", "source": source, "params": params,
                                                "initial_state": list(x0), "substeps": TWIN_SUBSTEPS,
                                                "uncertainty": "none"}},
        "status": {side: results[side].status for side in SIDES} | {"exit_code": exit_code},
        "identification": identification,
        "parameters": _parameters(identification, x0, bounds, bool(scenario.bounds)),
        "open_loop": _open_loop_summary(open_loop, facts["label"]),
        "closed_loop": {side: _side_numbers(results[side], scenario, params, facts["u_range"], bounds)
                        for side in SIDES},
        "claims": CLAIMS,
        "rules": RULES,
    }
    summary["agreement"] = _agreement(summary["closed_loop"])
    summary["headline"] = _headline(summary)
    return summary


def _parameters(identification: dict, x0, bounds: dict, bounds_from_scenario: bool) -> dict:
    """Section 3: the paper's, the twin's and the least-squares parameters and their meaning."""
    source, params = twin_params(identification)
    out = {
        "paper": {"params": PAPER_PARAMS, "initial_state": list(PAPER_X0),
                  "properties": model_properties(PAPER_PARAMS, PAPER_X0)},
        "twin": {"source": source, "params": params, "initial_state": list(x0),
                 "properties": model_properties(params, x0)},
    }
    if "least_squares" in identification:
        ls, fit = identified_params(identification, "least_squares"), identification["least_squares"]
        out["least_squares"] = {"params": ls, "properties": model_properties(ls, x0), "r2": fit["r2"],
                                "replay": fit["replay"], "excitation": fit["excitation"]}
    if "linearisation" in identification:
        lin = identification["linearisation"]["params"]
        out["linearisation"] = {"params": identified_params(identification, "linearisation"),
                                "Lbar_0_absolute_alpha": lin.get("Lbar_0_absolute_alpha")}
    out["assumption3"] = _assumption3(
        bounds, "scenario (controller.bounds)" if bounds_from_scenario else "plant (aircraft profile)", out)
    out["paper_bounds"] = dict(PAPER_BOUNDS)
    out["ratio_twin_to_paper"] = {k: params[k] / PAPER_PARAMS[k] if PAPER_PARAMS[k] else None for k in REDUCED_PARAMS}
    return out


def _open_loop_summary(open_loop: dict[str, np.ndarray], label: str) -> dict:
    """Section 1: per input, what was flown and the errors of each twin against the full plant."""
    out = {}
    for key, text in (("multistep", f"3-2-1-1 multistep, {OPEN_LOOP['amplitude']:g} rad, seed {OPEN_LOOP['seed']}"),
                      ("trial1", f"the elevator {label} applied in closed-loop trial 1")):
        if f"{key}_u" not in open_loop:
            continue
        u, x_full = open_loop[f"{key}_u"], open_loop[f"{key}_x_jsbsim"]
        entry = {"input": text, "samples": int(len(u)), "max_abs_u": float(np.max(np.abs(u))) if len(u) else 0.0,
                 "flown_jsbsim": int(len(x_full) - 1),
                 "errors": {name: open_loop_errors(x_full, open_loop[f"{key}_x_{name}"])
                            for name in ("reduced", "least_squares") if f"{key}_x_{name}" in open_loop}}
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
    return {"same_verdict": same, "different_verdict": [k for k in CLAIMS if k not in same],
            **{f"{key}_jsbsim_over_twin": ratio(key) for key in ("first_max_abs_z1", "last_max_abs_z1",
                                                                 "last_rms_z1", "max_abs_u_overall")}}


def _assumption3(bounds: dict, source: str, parameters: dict) -> dict:
    """a1 = Lbar_a and a3 = M_delta of each model against the scenario's bounds (Assumption 3)."""
    out = {"bounds": dict(bounds), "bounds_source": source, "checks": {}}
    for model in ("paper", "twin", "least_squares"):
        if model not in parameters:
            continue
        p = parameters[model]["params"]
        checks = {}
        for a, key in (("a1", "Lbar_a"), ("a3", "M_delta")):
            lo, hi = bounds.get(f"{a}_min"), bounds.get(f"{a}_max")
            inside = (lo is None or p[key] >= lo) and (hi is None or p[key] <= hi)
            checks[a] = None if lo is None and hi is None else bool(inside)
        out["checks"][model] = checks
    return out


def _headline(summary: dict) -> str:
    """One line: both campaigns' status and the three claims' verdicts (twin | full plant)."""
    v = {s: summary["closed_loop"][s]["verdicts"] for s in SIDES}
    claims = "; ".join(f"{name} {' | '.join(v[s][k]['verdict'] for s in SIDES)}" for k, name in
                       (("error_to_zero", "error -> 0"), ("estimates_bounded", "estimates bounded"),
                        ("u_settles", "u settles")))
    status = ("both campaigns completed" if summary["status"]["exit_code"] == 0 else
              ", ".join(f"{s} {summary['status'][s]}" for s in SIDES))
    return f"{status}; verdicts (reduced twin | {summary['plants']['jsbsim']['label']}): {claims}"


def assemble(out_dir: str | Path) -> dict:
    """Build compare.json, the figures and compare.md from a compare folder's saved results.

    Reads ``reduced/`` and ``jsbsim/`` (run folders), ``identification.json`` and
    ``open_loop.npz``; the scenario is ``jsbsim/scenario.yaml``. Returns the summary.
    """
    from .compare_report import render_compare, write_compare_figures

    out = Path(out_dir)
    ident = json.loads((out / "identification.json").read_text())
    scenario = _scenario(yaml.safe_load((out / "jsbsim" / "scenario.yaml").read_text()),
                         str(out / "jsbsim" / "scenario.yaml"))
    scenario.source = ident.get("scenario_source", scenario.source)
    results = {side: CampaignResult.load(out / side) for side in SIDES}
    open_loop = read_npz(out / "open_loop.npz")
    summary = build_summary(scenario, ident["identification"], ident["x0"], results, open_loop)
    summary["figures"] = write_compare_figures(out, summary, results, open_loop)
    summary = finite_json(summary)
    write_json(out / "compare.json", summary)
    write_text(out / "compare.md", render_compare(summary))
    return summary
