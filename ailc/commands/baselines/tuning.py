"""``ailc baselines --tune BUDGET``: equal tuning effort. Each controller's few design knobs are
tuned with the same optimiser, budget and objective on the scenario's nominal case, and the
tuned design is shown beside the default one.

The knobs (:func:`knobs_of`; each a factor on the default's value, never an absolute guess):

- ``ailc``: c1, c2, c3 (1/s) and an adaptation scale s multiplying every adaptation gain
  G1..G8 (Eqs. 16, 19, 22-26's Gamma's and gains; s = 1: the scenario's);
- ``ailc_no_learning``: c1, c2, c3 (it adapts nothing);
- ``lqr``: Bryson's tolerances on gamma (rad; the integral's tolerance, gamma's x the
  reference's time scale, follows it), alpha (rad) and q (rad/s): weight = 1/x^2; the weight
  on u (the elevator's travel) stays;
- ``pd_ilc``: the learning gain L_p (rad/rad) and the Q filter's cutoff (Hz, at most the
  default rule's grid top 0.45/dt); L_d stays 0 (a factor on 0 is 0) and the feedback its
  default;
- ``pid``: the crossover w_c (rad/s; K_p, K_i follow it by the loop-shaping rule).

The box: every knob within [default / BOX, default x BOX] (BOX = 4), searched on a log scale:
unit-cube coordinate x in [0, 1] gives value = default x BOX^(2x - 1), so x = 0.5 is the
default. The optimiser: ``scipy.optimize.differential_evolution`` (seed :data:`SEED`,
vectorised, deferred updating, no polish), as ``ailc falsify`` drives it, with a population of
max(5, 3 x knobs) whose first member is the default (so the default is evaluation 1 and the
tuned design is never worse on the objective) and the rest a Latin hypercube; the budget
counts campaigns per controller and stops the optimiser within the generation that reaches
it.

The objective (:func:`energy`): the last trial's rms z1 (rad) of the nominal campaign; a
candidate is *infeasible* when its design fails to build, its campaign raises, diverges or
stops before its last trial, or its elevator leaves the travel (the plant's u range from trim:
a sample counted in ``sat_steps``, or max|u| beyond the travel's shorter side where the plant
gives a range but counts none); an infeasible candidate's energy is PENALTY (1e6) x (1 + the
fraction of trials not completed), above any feasible one's. The tuned design is the feasible
evaluation of least energy (the first such); with none feasible, the default stays.

Every evaluation is a campaign (:func:`ailc.batch.case.run_case`) on the one runner, in memory
(:func:`run_tuning` returns a :class:`Tuning`); :func:`write_tuning` writes each evaluation's
scenario into ``tuning/<controller>/eNNNN.yaml`` (``ailc run`` on it reproduces its row), the
tuned one into ``tuning/<controller>/tuned.yaml``, ``tuning.json`` (every number; no timings:
equal inputs give equal bytes) and ``tuning.md`` the report
(:mod:`ailc.commands.baselines.tuning_report`). Units: rad, rad/s, s, Hz.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ailc.batch.case import run_case
from ailc.batch.cases import PassCriteria
from ailc.batch.optimise import minimise_within
from ailc.batch.runner import make_runner
from ailc.core.cmdargs import number
from ailc.core.errors import AILCError
from ailc.core.fileio import write_json, write_text
from ailc.core.progress import phase
from ailc.core.registry import controller_class
from ailc.flying.results import finite_json
from ailc.plants.facts import PlantFacts
from ailc.scenario.file import Scenario

__all__ = [
    "Knob",
    "Evaluation",
    "ControllerTuning",
    "knobs_of",
    "section_with",
    "energy",
    "Tuning",
    "tune",
    "run_tuning",
    "tuning_summary",
    "write_tuning",
    "tune_budget",
    "tuned_headline",
    "SEED",
    "BOX",
    "PENALTY",
    "OUTPUTS",
]

#: the optimiser's seed
SEED = 0
#: the box: each knob within [default / BOX, default x BOX]
BOX = 4.0
#: an infeasible candidate's energy is at least this (any feasible last-trial rms z1 is far below)
PENALTY = 1e6
#: the population: max(5, POP_PER_KNOB x knobs)
POP_PER_KNOB = 3
#: the folder of the evaluations' scenarios
TUNING = "tuning"
#: what the folder holds of the tuning
OUTPUTS = ("tuning.md", "tuning.json", TUNING)
_CRITERIA = PassCriteria(requirements=False, bar=False)
_ADAPTATION = ("G1", "G2", "G3", "G4", "G5", "G6", "G7", "G8")


@dataclass(frozen=True)
class Knob:
    """One design knob: its name, unit, the default's value and what it sets."""

    name: str
    unit: str
    default: float
    sets: str
    most: float = math.inf  # a cap on the value (the design's own limit)

    def value(self, x: float) -> float:
        """The value at unit-cube coordinate x (module docstring; capped at ``most``)."""
        return min(self.default * BOX ** (2.0 * float(x) - 1.0), self.most)


@dataclass
class Evaluation:
    """One candidate: its id, unit-cube point, knob values, the campaign's numbers (rad) and
    the verdict on it."""

    eval: str
    generation: int
    x: list
    values: dict
    rms_last: float = math.nan
    max_abs_u: float = math.nan
    trials_run: int = 0
    sat_steps_total: int | None = None
    feasible: bool = False
    why: str = ""  # why it is infeasible ("" when feasible)
    energy: float = math.inf


@dataclass
class ControllerTuning:
    """One controller's tuning: its knobs, every evaluation in order, why the optimiser stopped,
    and the scenario of each evaluation that flew (its id -> the YAML text of ``eNNNN.yaml``)."""

    kind: str
    knobs: list
    evaluations: list = field(default_factory=list)
    stop: str = ""
    scenarios: dict[str, str] = field(default_factory=dict)

    @property
    def default(self) -> Evaluation:
        return self.evaluations[0]

    @property
    def best(self) -> Evaluation:
        """The feasible evaluation of least energy (the first such); the default when none is."""
        ok = [e for e in self.evaluations if e.feasible]
        return min(ok, key=lambda e: e.energy) if ok else self.default


def _factor_knobs(section: dict, names: tuple, unit: str, sets: str) -> list[Knob]:
    return [Knob(n, unit, float(section[n]), sets) for n in names]


def knobs_of(scenario: Scenario, facts: PlantFacts) -> list[Knob]:
    """The knobs of the scenario's controller with its default values (module docstring)."""
    kind, raw = scenario.controller_type, scenario.raw["controller"]
    ctl = controller_class(kind).build(
        scenario.controller, scenario.dt, scenario.assumption3(facts), scenario.source or "<scenario>"
    )
    if kind in ("ailc", "ailc_no_learning"):
        out = _factor_knobs(raw, ("c1", "c2", "c3"), "1/s", "the error feedback gain")
        if kind == "ailc":
            out.append(Knob("adaptation", "", 1.0, "a factor on every adaptation gain G1..G8"))
        return out
    if kind == "lqr":
        w = ctl.config.weights
        return [
            Knob(f"{k}_tolerance", unit, 1.0 / math.sqrt(getattr(w, k)), f"LQR weight on {k} = 1/x^2")
            for k, unit in (("gamma", "rad"), ("alpha", "rad"), ("q", "rad/s"))
            if getattr(w, k) > 0
        ]
    if kind == "pd_ilc":
        d = ctl.ilc
        return [
            Knob("learning_gain_p", "rad/rad", float(d.learning_gain_p), "the ILC's P learning gain L_p"),
            Knob("q_cutoff", "Hz", float(d.q_cutoff), "the Q filter's cutoff", most=0.45 / scenario.dt),
        ]
    if kind == "pid":
        return [Knob("crossover", "rad/s", float(ctl.design.crossover), "the gamma loop's crossover w_c")]
    raise AILCError(f"--tune: no knobs known for controller {kind!r}")


def section_with(scenario: Scenario, facts: PlantFacts, knobs: list[Knob], values: dict) -> dict:
    """The scenario's ``controller`` section with the knobs at ``values``."""
    kind = scenario.controller_type
    sec = dict(scenario.raw["controller"])
    if kind in ("ailc", "ailc_no_learning"):
        sec.update({k: values[k] for k in ("c1", "c2", "c3")})
        s = values.get("adaptation", 1.0)
        for g in _ADAPTATION:
            v = sec[g]
            sec[g] = [float(e) * s for e in v] if isinstance(v, list) else float(v) * s
        return sec
    if kind == "lqr":
        ctl = controller_class(kind).build(
            scenario.controller, scenario.dt, scenario.assumption3(facts), scenario.source or "<scenario>"
        )
        w = ctl.config.weights
        given = {k: float(getattr(w, k)) for k in ("gamma", "alpha", "q", "integral", "u")}
        by = {k.name.removesuffix("_tolerance"): (k.default, values[k.name]) for k in knobs}
        for k, (x0, x) in by.items():
            given[k] = 1.0 / x**2
            if k == "gamma":  # the integral's tolerance is gamma's x the time scale
                given["integral"] *= (x0 / x) ** 2
        sec["weights"] = given
        return sec
    sec.update({k: float(v) for k, v in values.items()})
    return sec


def energy(ev: Evaluation, trials: int) -> float:
    """The objective of one candidate (module docstring)."""
    if ev.feasible:
        return float(ev.rms_last)
    return PENALTY * (1.0 + (1.0 - min(ev.trials_run, trials) / trials))


def _judge(ev: Evaluation, row: dict, trials: int, travel: tuple | None) -> None:
    """Fill the evaluation's numbers and verdict from its campaign's row."""
    num = lambda v: float(v) if isinstance(v, (int, float)) else math.nan  # noqa: E731
    ev.rms_last, ev.max_abs_u = num(row.get("rms_last")), num(row.get("max_abs_u"))
    ev.trials_run = int(row.get("trials_run") or 0)
    sat = row.get("sat_steps_total")
    ev.sat_steps_total = int(sat) if isinstance(sat, (int, float)) else None
    if row.get("error"):
        ev.why = f"the campaign raised: {row['error']}"
    elif row.get("diverged"):
        ev.why = f"diverged ({row.get('reason') or 'no reason given'})"
    elif ev.trials_run < trials:
        ev.why = f"stopped after {ev.trials_run} of {trials} trials"
    elif not math.isfinite(ev.rms_last):
        ev.why = "no finite last-trial rms z1"
    elif ev.sat_steps_total:
        ev.why = f"the elevator left its travel in {ev.sat_steps_total} samples"
    elif travel is not None and ev.sat_steps_total is None and ev.max_abs_u > min(-travel[0], travel[1]):
        ev.why = f"max|u| {ev.max_abs_u:.4g} rad beyond the travel {min(-travel[0], travel[1]):.4g} rad"
    ev.feasible = not ev.why
    ev.energy = energy(ev, trials)


class _Tuner:
    """One controller's evaluations as campaigns on the runner."""

    def __init__(self, scenario: Scenario, facts: PlantFacts, budget: int, runner):
        self.scenario, self.facts, self.budget, self.runner = scenario, facts, budget, runner
        self.kind = scenario.controller_type
        self.result = ControllerTuning(self.kind, knobs_of(scenario, facts))
        self.base_dir = str(scenario.base_dir) if scenario.base_dir else None
        self.travel = tuple(facts.u_range) if facts.u_range else None

    def batch(self, points: np.ndarray, generation: int) -> list[float]:
        evs, pending = [], {}
        start = len(self.result.evaluations)
        for i, x in enumerate(points):
            knobs = self.result.knobs
            values = {k.name: k.value(v) for k, v in zip(knobs, x)}
            ev = Evaluation(f"e{start + i + 1:04d}", generation, [float(v) for v in x], values)
            evs.append(ev)
            try:
                s = self.scenario.with_overrides(
                    {"controller": section_with(self.scenario, self.facts, knobs, values)}
                )
                controller_class(s.controller_type).build(
                    s.controller, s.dt, s.assumption3(self.facts), s.source or "<scenario>"
                )
            except AILCError as err:
                ev.why = f"the design fails: {' '.join(str(err).split())[:300]}"
                ev.energy = energy(ev, self.scenario.trials)
                continue
            self.result.scenarios[ev.eval] = yaml.safe_dump(s.data, sort_keys=False)
            source = f"{TUNING}/{self.kind}/{ev.eval}.yaml"  # (the file it is kept in, in the folder)
            pending[ev.eval] = self.runner.submit(run_case, s.data, source, self.base_dir, _CRITERIA, None)
        for ev in evs:
            if ev.eval in pending:
                try:
                    row = pending[ev.eval].result()
                except KeyboardInterrupt:
                    raise
                except Exception as err:  # the campaign raised (or its worker was lost)
                    row = {"error": (f"{type(err).__name__}: {err}".splitlines() or [""])[0][:300]}
                _judge(ev, row, self.scenario.trials, self.travel)
        self.result.evaluations.extend(evs)
        return [e.energy for e in evs]


def _population(d: int, rng: np.random.Generator) -> np.ndarray:
    """The initial population: the default (the cube's centre) first, then a Latin hypercube."""
    import scipy.stats.qmc as qmc  # deferred (scipy): the tuning only

    size = max(5, POP_PER_KNOB * d)
    return np.vstack([np.full((1, d), 0.5), qmc.LatinHypercube(d, rng=rng).random(size - 1)])


def tune(scenario: Scenario, facts: PlantFacts, budget: int, runner, seed: int = SEED) -> ControllerTuning:
    """Tune one controller's knobs within ``budget`` campaigns (module docstring), in memory."""
    tuner = _Tuner(scenario, facts, budget, runner)
    d = len(tuner.result.knobs)
    init = _population(d, np.random.default_rng([seed, 2]))
    res = minimise_within(
        tuner.batch, d, budget, lambda: len(tuner.result.evaluations), init=init, seed=seed, popsize=len(init)
    )
    tuner.result.stop = (
        f"the budget of {budget} campaigns is spent"
        if res is None
        else f"the population converged ({res.message})"
    )
    return tuner.result


def _json(t: ControllerTuning) -> dict:
    best, default = t.best, t.default
    return {
        "kind": t.kind,
        "knobs": [asdict(k) for k in t.knobs],
        "stop": t.stop,
        "evaluations": [asdict(e) for e in t.evaluations],
        "feasible": sum(1 for e in t.evaluations if e.feasible),
        "default": asdict(default),
        "tuned": asdict(best),
        "improved": best is not default,
    }


@dataclass(frozen=True)
class Tuning:
    """Every controller's tuning (``results``, the scenario's own first) and ``summary``: every
    number, what ``tuning.json`` holds."""

    results: dict[str, ControllerTuning]
    summary: dict[str, Any]


def run_tuning(
    scenarios: dict[str, Scenario],
    facts: PlantFacts,
    budget: int,
    *,
    workers: int | None = None,
    dask: str | None = None,
    seed: int = SEED,
) -> Tuning:
    """Tune every controller (one after another; each generation's campaigns in parallel on the
    one runner), in memory."""
    results = {}
    with make_runner(workers, useful=max(5, POP_PER_KNOB * 4), dask=dask) as runner:
        for k, s in scenarios.items():
            phase(f"tuning {k}: {budget} campaigns")
            results[k] = tune(s, facts, budget, runner, seed)
    return Tuning(results, tuning_summary(scenarios, facts, budget, seed, results))


def tuning_summary(
    scenarios: dict[str, Scenario],
    facts: PlantFacts,
    budget: int,
    seed: int,
    results: dict[str, ControllerTuning],
) -> dict[str, Any]:
    """tuning.json's content."""
    kinds = list(scenarios)
    own = scenarios[kinds[0]]
    return finite_json(
        {
            "scenario": {
                "name": own.name,
                "source": own.source,
                "T": own.T,
                "dt": own.dt,
                "trials": own.trials,
                "plant": facts.label,
            },
            "own": kinds[0],
            "controllers": kinds,
            "budget": budget,
            "seed": seed,
            "box": BOX,
            "population": {k: max(5, POP_PER_KNOB * len(r.knobs)) for k, r in results.items()},
            "travel": list(facts.u_range) if facts.u_range else None,
            "optimizer": (
                "scipy.optimize.differential_evolution (vectorised, deferred updating, no polish), "
                f"seed {seed}, population max(5, {POP_PER_KNOB} x knobs), the default first"
            ),
            "objective": (
                "the last trial's rms z1 (rad) of the nominal campaign; infeasible (energy >= "
                f"{PENALTY:g}): the design fails, the campaign raises, diverges or stops early, or the "
                "elevator leaves its travel"
            ),
            "tuning": {k: _json(r) for k, r in results.items()},
        }
    )


def write_tuning(out_dir: str | Path, tuning: Tuning) -> None:
    """Write ``tuning`` into the folder ``out_dir``: each evaluation's scenario
    (``tuning/<controller>/eNNNN.yaml``), the tuned one (``tuned.yaml``), tuning.json and
    tuning.md."""
    out = Path(out_dir)
    for kind, t in tuning.results.items():
        for name, text in t.scenarios.items():
            write_text(out / TUNING / kind / f"{name}.yaml", text)
        tuned = t.scenarios.get(t.best.eval)
        if tuned is not None:
            write_text(out / TUNING / kind / "tuned.yaml", tuned)
    # deferred (start-up): the report when it is written
    from ailc.commands.baselines.tuning_report import render_tuning

    write_json(out / "tuning.json", tuning.summary)
    write_text(out / "tuning.md", render_tuning(tuning.summary))


#: the largest budget (campaigns per controller) ``--tune`` accepts
MOST_BUDGET = 10_000


def tune_budget(text: str | None) -> int | None:
    """``--tune BUDGET``: a whole number of campaigns in [1, MOST_BUDGET] (None: no tuning)."""
    if text is None:
        return None
    return int(
        number(
            text,
            "--tune",
            lo=1,
            hi=MOST_BUDGET,
            integer=True,
            how=f"a whole number of campaigns per controller in [1, {MOST_BUDGET}]",
        )
    )


def tuned_headline(headline: str, summary: dict[str, Any]) -> str:
    """The baselines' ``headline`` extended by the tuning's (``summary``: tuning.json's content):
    default -> tuned last-trial rms z1 per controller."""
    parts = []
    for k in summary["controllers"]:
        d, b = summary["tuning"][k]["default"], summary["tuning"][k]["tuned"]
        parts.append(f"{k} {_short(d)} -> {_short(b)}")
    return f"{headline}; tuned (rms z1, rad): {', '.join(parts)}"


def _short(e: dict) -> str:
    v = e.get("rms_last")
    return f"{v:.3g}" if e.get("feasible") and isinstance(v, (int, float)) else "infeasible"
