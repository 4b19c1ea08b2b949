"""Causes found by experiment: ``ailc explain RUN [--trial K]``, and ``ailc run`` on a failing trial.

A failing trial k (it diverged, or the campaign missed the ratio parts of its learning bar there)
is flown again from the learned state it started with (handed over by the campaign, or trials
1..k-1 flown again: they are deterministic): once as it was, which must reproduce the recorded
trial (else nothing can be said: "undetermined"), then once with each suspect removed.

Narrow suspects, each one cause:

- the scenario's disturbances off (gusts, turbulence, wind, initial-state error);
- an ideal sensor and actuator (the scenario's sensor and actuator models off);
- the controller's own (:meth:`ailc.controllers.base.Controller.experiments`: for the AILC the robust
  gain 1/Delta_k held at trial k-1's, the adaptation frozen within the trial);
- the elevator limit widened: on the reduced model there is none, and on JSBSim the limits are
  the model's own (its flight control system clips the command), so the reduced twin answers it:
  the twin flown as it is (u unclipped) saves the trial and the twin within the aircraft's
  limits (u clipped to them) does not.

Broad changes, each lowering the demand or swapping a whole part of the loop: the reference
amplitude halved; the error gains c1-c3 halved; the design's numbers replaced by ``ailc init``'s
for this plant (the AILC); the reduced twin in place of the aircraft (a plant with the
``has_twin`` capability: the paper's model with the plant's linearisation at trim), when the
twin within the limits saves the trial too.

A removal *saves* the trial when the re-flight runs to its end (a diverged trial) or meets the
ratio parts of the learning bar (trial k against trial 1, both flown with the removal). The cause
named (:data:`CAUSE`) is the one narrow suspect whose removal saves the trial; when no narrow one
does, the one broad change that does; "undetermined" when none, or several of the same rank, do.
Every re-flight is a job on the one runner (:mod:`ailc.batch.runner`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ailc.batch.runner import InlineRunner
from ailc.commands.init.starter import controller_block, design
from ailc.core.errors import AILCError
from ailc.core.findings import Diagnosis, Experiment, Finding, LearningBar, rule
from ailc.core.registry import controller_class, plant_class
from ailc.flying.assembly import build_controller, build_plant
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult
from ailc.flying.store import Resumed
from ailc.judging.verdicts import diagnose
from ailc.plants.wrappers import InputMeter
from ailc.scenario.file import Scenario, parse_scenario
from ailc.scenario.twin import twin_scenario

__all__ = [
    "CAUSE",
    "Explanation",
    "Outcome",
    "Reflight",
    "cost",
    "experiments",
    "explain",
    "failing_trial",
    "start_state",
    "within",
]

TWIN = "the reduced twin in place of the aircraft"
#: the twin within the aircraft's elevator limits: the control that tells the limits from the rest
#: of what the twin removes
TWIN_CLIPPED = "the reduced twin within the aircraft's elevator limits"
LIMITS = "elevator limit widened"
#: the controller ``ailc init`` designs (the starter's design is flown in place of this kind's)
STARTER_KIND = "ailc"
#: the columns by which a re-flight reproduces the recorded trial
SAME_COLUMNS = ("samples", "diverged", "stop_time", "max_abs_z1", "rms_z1", "max_abs_u")


def _reference_halved(s: Scenario) -> Experiment:
    ref = s.raw.get("reference", {})
    name, removes = "reference amplitude halved", "half of what the reference asks"
    if hasattr(s.reference, "amplitude"):
        return Experiment(
            name, removes, {"reference.amplitude": float(s.reference.amplitude) / 2.0}, broad=True
        )
    if "terms" in ref:
        return Experiment(
            name,
            removes,
            {"reference.terms": [{**t, "amplitude": t["amplitude"] / 2.0} for t in ref["terms"]]},
            broad=True,
        )
    return Experiment(
        name, removes, broad=True, why_not=f"a {ref.get('shape')} reference has no amplitude to halve"
    )


def _disturbances(s: Scenario) -> list[Experiment]:
    d = s.disturbances
    world = [p for p in ("gust", "cosine_gust", "turbulence", "wind", "initial_error") if getattr(d, p)]
    parts = [p for p in ("sensor", "actuator") if getattr(d, p) is not None]
    off, ideal = "disturbances off", "ideal sensor and actuator"
    return [
        Experiment(
            off,
            "the scenario's " + ", ".join(p.replace("_", " ") for p in world),
            drop=tuple(f"disturbances.{p}" for p in world),
        )
        if world
        else Experiment(
            off, "the scenario's gusts, turbulence, wind and initial-state error", why_not="none is on"
        ),
        Experiment(
            ideal,
            "the scenario's " + " and ".join(parts) + " model",
            drop=tuple(f"disturbances.{p}" for p in parts),
        )
        if parts
        else Experiment(
            ideal,
            "the scenario's sensor and actuator models",
            why_not="none is on (a plant's own actuator, e.g. a JSBSim model's, stays)",
        ),
    ]


def experiments(s: Scenario, k: int) -> list[Experiment]:
    """The suspects of trial k of scenario ``s`` (module docstring), those that cannot be flown with
    their reason."""
    out = [*_disturbances(s), *controller_class(s.controller_type).experiments(s.controller, k)]
    twin_pair = plant_class(s.plant_type).has_twin
    out.append(
        Experiment(
            LIMITS,
            "the elevator's limits",
            why_not=(
                "the limits are the JSBSim model's own (its flight control system clips the command): the "
                "reduced twin answers it, flown unclipped and within the limits"
                if twin_pair
                else "the reduced model applies u unclipped"
            ),
        )
    )
    out.append(_reference_halved(s))
    design_name = "the design's numbers replaced by ailc init's"
    out.append(
        Experiment(
            design_name,
            "the design's gains, networks and initial estimates (ailc init's rules for this plant instead)",
            {"controller": "starter"},
            broad=True,
            from_start=True,
        )
        if s.controller_type == STARTER_KIND
        else Experiment(design_name, "", broad=True, why_not=f"ailc init designs the {STARTER_KIND}")
    )
    if twin_pair:
        out += [
            Experiment(
                TWIN,
                "what the aircraft has beyond its linearised reduced model (speed, phugoid, "
                "nonlinearity, its actuator, its elevator limits)",
                twin=True,
                broad=True,
            ),
            Experiment(
                TWIN_CLIPPED,
                "what the aircraft has beyond its linearised reduced model but its elevator limits",
                twin=True,
                clipped=True,
                broad=True,
            ),
        ]
    else:
        out.append(Experiment(TWIN, "", broad=True, why_not="the plant is a reduced model"))
    return out


def cost(e: Experiment | None, k: int, failed: str) -> int:
    """The trials flown again for experiment ``e`` (None: trial k as it was) on trial k that
    ``failed``: trial k, and trial 1 too for a missed learning bar; trials 1..k for one flown from
    the start."""
    if e is not None and e.from_start:
        return k
    return 1 if failed == "diverged" else 2


def within(suspects: list[Experiment], k: int, failed: str, budget: int | None) -> tuple[list, list]:
    """(the experiments to fly, those beyond ``budget`` trials flown again): trial k as it was first,
    then the narrow suspects, then the broad ones cheapest first, while they fit (None: all)."""
    flyable = [e for e in suspects if not e.why_not]
    order = [None] + sorted(flyable, key=lambda e: (e.broad, cost(e, k, failed) if e.broad else 0))
    if budget is None:
        return order, []
    todo: list[Experiment | None] = []
    left: list[Experiment | None] = []
    spent = 0
    for e in order:
        c = cost(e, k, failed)
        (todo if spent + c <= budget else left).append(e)
        spent += c if spent + c <= budget else 0
    return todo, left


def failing_trial(rows: list[dict], diagnosis: Diagnosis, bar: LearningBar | None) -> tuple[int | None, str]:
    """(k, what failed) of a campaign: its diverged trial, else its last trial when it misses a ratio
    part of its learning bar; (None, why there is nothing to explain)."""
    div = next((r for r in rows if r["diverged"]), None)
    if div is not None:
        return int(div["trial"]), "diverged"
    if bar is None or diagnosis.bar_met:
        return None, "no trial diverged and the learning bar is met"
    if not any(u.startswith(("last max|z1|", "last rms z1")) for u in diagnosis.bar_unmet):
        return None, (
            "no trial diverged and the bar is missed only by "
            + "; ".join(diagnosis.bar_unmet)
            + ": no trial fails"
        )
    return int(rows[-1]["trial"]), "missed the learning bar"


def _ratios(row: dict, first: dict) -> dict:
    return {"z1_ratio": row["max_abs_z1"] / first["max_abs_z1"], "rms_ratio": row["rms_z1"] / first["rms_z1"]}


def _meets(bar: LearningBar, numbers: dict) -> bool:
    return all(
        limit is None or numbers[key] <= limit
        for key, limit in (("z1_ratio", bar.z1_ratio), ("rms_ratio", bar.rms_ratio))
    )


def _asked(rows: list[dict], k: int, bar: LearningBar | None) -> tuple[int | None, str]:
    """(k, what failed) of an asked-for trial k; (None, why) when it did not fail."""
    row, first = rows[k - 1], rows[0]
    if row["diverged"]:
        return k, "diverged"
    if k == 1:
        return None, "trial 1 ran to its end (the learning bar compares the later trials with it)"
    if (
        bar is not None
        and first["max_abs_z1"] > 0
        and first["rms_z1"] > 0
        and not _meets(bar, _ratios(row, first))
    ):
        return k, "missed the learning bar"
    return None, f"trial {k} ran to its end and meets the ratios of the learning bar"


def start_state(s: Scenario, k: int) -> np.ndarray:
    """The learned state trial k of ``s`` starts with: trials 1..k-1 flown again (they are
    deterministic), or the initial estimates for k = 1."""
    out = {}
    plant = build_plant(s, None)
    try:
        out[0] = build_controller(s, plant.facts()).state()
        if k > 1:
            run_campaign(
                s.with_overrides({"trials": k - 1}),
                plant=plant,
                on_trial=lambda j, row, state: out.__setitem__(j, state.copy()),
            )
    finally:
        plant.close()
    return out[k - 1]


def _experiment_scenario(s: Scenario, e: Experiment) -> tuple[Scenario, tuple[float, float] | None]:
    """The scenario of experiment ``e``, and the u range to clip the twin's u to (None: none)."""
    overrides = dict(e.overrides)
    if overrides.get("controller") == "starter":
        overrides["controller"] = _starter_controller(s)
    t = s.with_overrides(overrides, drop=e.drop) if (overrides or e.drop) else s
    if not e.twin:
        return t, None
    plant = build_plant(t, None, disturbed=False)
    try:
        x0, facts, model = plant.reset(), plant.facts(), plant.linearise()
    finally:
        plant.close()
    return (
        twin_scenario(t, model, [float(v) for v in x0], plant_bounds=facts.bounds),
        facts.u_range if e.clipped else None,
    )


def _starter_controller(s: Scenario) -> dict:
    """``ailc init``'s controller block for the plant of ``s`` flying its reference."""
    plant = build_plant(s, None, disturbed=False)
    try:
        model = plant.facts(linearise=True).model
        if model is None:
            raise AILCError(f"the {s.plant_type} plant has no reduced model for ailc init's rules")
        ref = s.raw.get("reference", {})
        offset = (
            plant.nominal_gamma() if ref.get("offset", 0.0) == "initial" else float(ref.get("offset", 0.0))
        )
    finally:
        plant.close()
    return controller_block(design(model, ref, s.T, s.dt, offset))


def _fly_trial(s: Scenario, k: int, state: np.ndarray, clip: tuple[float, float] | None = None) -> dict:
    """Trial k of ``s`` from ``state`` (trials 1..k-1 counted as flown), its u clipped to ``clip``
    (rad; None: as the plant applies it): its row."""
    start = Resumed(k_done=k - 1, state=state.copy())
    s = s.with_overrides({"trials": k})
    if clip is None:
        return run_campaign(s, start=start).rows[-1]
    plant = InputMeter(build_plant(s, None), clip, clip=True)
    try:
        return run_campaign(s, start=start, plant=plant).rows[-1]
    finally:
        plant.close()


class StartStates:
    """A campaign's ``on_trial``: keeps the learned state its last two trials ended with, so that
    the state a failing trial started with is at hand (:meth:`of`) without flying again."""

    def __init__(self) -> None:
        self._after: dict[int, np.ndarray] = {}

    def __call__(self, k: int, row: dict, state: np.ndarray) -> None:
        self._after[k] = state.copy()
        self._after.pop(k - 2, None)

    def of(self, k: int) -> np.ndarray | None:
        """The state trial k started with, if kept (trial 1's: None, the initial estimates)."""
        return self._after.get(k - 1)


def explain_run(
    s: Scenario, result: CampaignResult, states: StartStates | None, budget: int, progress=None
) -> tuple[Finding, ...]:
    """``ailc run``'s search for the cause of its failing trial, if any, within ``budget`` trials
    flown again, inline: the cause finding, or none when no trial failed (``budget`` 0: none)."""
    if budget <= 0 or not result.rows:
        return ()
    diagnosis = diagnose(result, s)
    k, _ = failing_trial(result.rows, diagnosis, plant_class(result.facts.kind).companion.learning_bar)
    if k is None:
        return ()
    found = explain(
        s,
        result,
        diagnosis,
        InlineRunner(),
        state=states.of(k) if states else None,
        budget=budget,
        progress=progress,
    )
    return (found.finding,)


@dataclass(frozen=True)
class Reflight:
    """What one re-flight job returns: trial k's row, trial 1's (when asked), or why the
    experiment could not be flown (the scenario it makes refused)."""

    trial: dict | None = None
    first: dict | None = None
    error: str = ""


def flight_job(
    raw: dict,
    source: str,
    base_dir: str | None,
    k: int,
    state: np.ndarray,
    initial: np.ndarray,
    experiment: Experiment | None,
    with_first: bool,
) -> Reflight:
    """One re-flight, a job on the runner: trial k from ``state`` with ``experiment`` (None: as it
    was), and, with ``with_first``, trial 1 from ``initial`` too."""
    s = parse_scenario(raw, source, Path(base_dir) if base_dir else None)
    s.source = source
    try:
        t, clip = (s, None) if experiment is None else _experiment_scenario(s, experiment)
        if experiment is not None and experiment.from_start:
            if t.resume_digest() == s.resume_digest():
                return Reflight(error="the scenario is unchanged by it")
            rows = run_campaign(t.with_overrides({"trials": k})).rows
            return Reflight(rows[-1], rows[0])
        return Reflight(
            _fly_trial(t, k, state, clip), _fly_trial(t, 1, initial, clip) if with_first else None
        )
    except AILCError as err:
        return Reflight(error=str(err))


def _saves(out: Reflight, failed: str, bar: LearningBar | None) -> bool:
    """Whether a re-flight's outcome saves the trial (module docstring)."""
    row, first = out.trial, out.first
    assert row is not None  # (a re-flight without an error has its row: flight_job)
    if failed == "diverged":
        return not row["diverged"]  # (flown from the start: it may have diverged before trial k)
    if (
        row["diverged"]
        or first is None
        or first["diverged"]
        or first["max_abs_z1"] <= 0
        or first["rms_z1"] <= 0
    ):
        return False
    assert bar is not None  # (a trial missed the learning bar: there is one, failing_trial and _asked)
    return _meets(bar, _ratios(row, first))


def _same(a: dict, b: dict) -> bool:
    """The re-flight reproduces the recorded trial (NaN equal to NaN)."""
    return all(
        a[c] == b[c] or (isinstance(a[c], float) and math.isnan(a[c]) and math.isnan(b[c]))
        for c in SAME_COLUMNS
    )


@dataclass(frozen=True)
class Outcome:
    """One line of the evidence: the experiment's name, what it removes, whether it saves the
    trial (None: not flown), its rank, the row flown and the outcome in words."""

    name: str
    removes: str
    saves: bool | None
    broad: bool
    words: str
    row: dict | None = None

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "removes": self.removes,
            "saves": self.saves,
            "broad": self.broad,
            "words": self.words,
            "row": self.row,
        }


@rule(
    "cause",
    "n/a when no trial failed; undetermined when the trial was not flown again, or its re-flight "
    "as it was does not reproduce it; yes when every narrow suspect was flown and exactly one saves the "
    "trial (saved_by: its cause), or when none does, every broad change was flown and exactly one saves it "
    "(saved_by_broad); else undetermined (none, or several of the same rank, save it, or a suspect it "
    "needs was beyond the budget: unflown)",
)
def CAUSE(n: dict) -> str:
    if n["trial"] is None:
        return "n/a"
    if not n["flown"] or not n["reproduced"] or n["unflown_narrow"]:
        return "undetermined"
    narrow, broad = n["saved_by"], n["saved_by_broad"]
    if narrow:
        return "yes" if len(narrow) == 1 else "undetermined"
    return "yes" if len(broad) == 1 and not n["unflown_broad"] else "undetermined"


@dataclass
class Explanation:
    """The experiments on trial ``k`` (``failed``: "diverged" or "missed the learning bar"), their
    outcomes, the cause finding (:data:`CAUSE`) and the trials flown again."""

    k: int | None
    failed: str
    outcomes: list[Outcome] = field(default_factory=list)
    finding: Finding = field(kw_only=True)  # (every explanation is judged: explain)
    flights: int = 0

    def to_json(self) -> dict:
        return {
            "trial": self.k,
            "failed": self.failed,
            "outcomes": [o.to_json() for o in self.outcomes],
            "finding": self.finding.to_json(),
            "flights": self.flights,
        }


def _row_words(row: dict | None) -> str:
    if row is None:
        return "not flown"
    if row["diverged"]:
        return f"diverges at t = {row['stop_time']:.4g} s ({row['reason']})"
    return f"runs to its end (max|z1| {row['max_abs_z1']:.3g} rad, rms {row['rms_z1']:.3g} rad)"


def _saved(outcomes: list[Outcome]) -> tuple[list[str], list[str]]:
    """The narrow and the broad removals that save the trial; the twin pair read as the elevator
    limits when the twin saves it unclipped but not within the limits."""
    by = {o.name: o for o in outcomes}
    twin, clipped = by.get(TWIN), by.get(TWIN_CLIPPED)
    narrow = [o.name for o in outcomes if o.saves and not o.broad]
    broad = [o.name for o in outcomes if o.saves and o.broad and o.name not in (TWIN, TWIN_CLIPPED)]
    if twin is not None and twin.saves:
        if clipped is not None and clipped.saves is False:
            narrow.append(f"{LIMITS} (the reduced twin flies unclipped, not within the aircraft's limits)")
        else:
            broad.append(TWIN)
    return narrow, broad


def _finding(
    k: int | None,
    failed: str,
    outcomes: list[Outcome],
    *,
    flown: bool = True,
    reproduced: bool = True,
    not_flown: str = "",
    unflown: tuple[list, list] = ([], []),
) -> Finding:
    narrow, broad = _saved(outcomes) if flown and reproduced else ([], [])
    num = {
        "trial": k,
        "failed": failed,
        "flown": flown,
        "reproduced": reproduced,
        "saved_by": narrow,
        "saved_by_broad": broad,
        "unflown_narrow": list(unflown[0]),
        "unflown_broad": list(unflown[1]),
        "evidence": [o.to_json() | {"row": None} for o in outcomes],
    }

    removes = {o.name: o.removes for o in outcomes}

    def what(name: str) -> str:
        if name.startswith(LIMITS):
            return "the elevator's limits (" + name[len(LIMITS) + 2 : -1] + ")"
        return f"{removes.get(name) or name} (removed by: {name})"

    def words(v: str) -> str:
        if v == "n/a":
            return f"Nothing to explain: {failed}."
        head = f"Trial {k} {failed}"
        if not flown:
            return f"{head}; its cause is undetermined: {not_flown}."
        if not reproduced:
            return (
                f"{head}; flown again from its learned start state it did not come out the same "
                f"({outcomes[0].words}), so its cause is undetermined."
            )
        evidence = (
            "Flown again from its learned start state, with one suspect removed at a time: "
            + "; ".join(f"{o.name}: {o.words}" for o in outcomes[1:])
            + "."
        )
        if v == "yes":
            cause, rank = (
                (narrow[0], "the only narrow suspect")
                if narrow
                else (broad[0], "no narrow suspect's removal saves it, and this is the only broad change")
            )
            also = f" Of the broad changes, {', '.join(broad)} save it too." if narrow and broad else ""
            return f"{head}; its cause is {what(cause)}: {rank} whose removal saves it.{also} {evidence}"
        which = (
            f"{len(narrow)} narrow removals save it ({', '.join(narrow)})"
            if len(narrow) > 1
            else f"the narrow suspects {', '.join(unflown[0])} were beyond the budget"
            if unflown[0]
            else f"{len(broad)} broad changes save it ({', '.join(broad)})"
            if len(broad) > 1
            else f"no narrow removal saves it and the broad changes {', '.join(unflown[1])} were beyond the "
            "budget"
            if unflown[1]
            else "no removal saves it"
        )
        return f"{head}; its cause is undetermined: {which}. {evidence}"

    return CAUSE.judge(num, words)


def _pick(result: CampaignResult, diagnosis: Diagnosis, k: int | None) -> tuple[int | None, str]:
    bar = plant_class(result.facts.kind).companion.learning_bar
    if k is None:
        return failing_trial(result.rows, diagnosis, bar)
    if not 1 <= k <= len(result.rows):
        raise AILCError(f"--trial {k}: the run has trials 1..{len(result.rows)}")
    return _asked(result.rows, k, bar)


def explain(
    s: Scenario,
    result: CampaignResult,
    diagnosis: Diagnosis,
    runner,
    *,
    k: int | None = None,
    state: np.ndarray | None = None,
    budget: int | None = None,
    progress=None,
) -> Explanation:
    """The experiments on the failing trial of ``result`` (flown from ``s``; ``k`` to choose another
    trial), each a job on ``runner``. ``state``: the learned state trial k started with, when the
    caller has it (else trials 1..k-1 are flown again, and counted); ``budget``: at most this many
    trials flown again (None: no limit; :func:`within` chooses); ``progress(done, total)`` after
    each re-flight."""
    k, failed = _pick(result, diagnosis, k)
    if k is None:
        return Explanation(None, failed, finding=_finding(None, failed, []))
    suspects = experiments(s, k)
    reach = 0 if state is not None or k == 1 else k - 1  # trials 1..k-1 flown again to reach k's start
    left = None if budget is None else budget - reach
    if left is not None and left < cost(None, k, failed):
        why = (
            f"flying it again needs {reach + cost(None, k, failed)} trials, more than the budget of "
            f"{budget} (ailc run --explain-budget; ailc explain RUN has none)"
        )
        return Explanation(k, failed, finding=_finding(k, failed, [], flown=False, not_flown=why))
    todo, beyond = within(suspects, k, failed, left)
    initial = start_state(s, 1)
    state = start_state(s, k) if state is None else state
    args = (s.raw, s.source or "<scenario>", str(s.base_dir) if s.base_dir else None, k, state, initial)
    jobs = {runner.submit(flight_job, *args, e, failed != "diverged"): i for i, e in enumerate(todo)}
    done: dict[int, Reflight] = {}
    for f in runner.as_completed(list(jobs)):
        done[jobs[f]] = f.result()
        if progress:
            progress(len(done), len(jobs))
    flights = reach + sum(cost(e, k, failed) for e in todo)
    return _explanation(
        k,
        failed,
        result.rows[k - 1],
        suspects,
        todo,
        beyond,
        done,
        flights,
        plant_class(result.facts.kind).companion.learning_bar,
        budget,
    )


def _explanation(
    k: int,
    failed: str,
    recorded: dict,
    suspects: list[Experiment],
    todo: list,
    beyond: list,
    done: dict[int, Reflight],
    flights: int,
    bar: LearningBar | None,
    budget: int | None,
) -> Explanation:
    """The outcomes of the re-flights ``done`` (by index into ``todo``) and the cause finding."""
    again = done[0].trial
    reproduced = again is not None and _same(again, recorded)
    outcomes = [
        Outcome(
            "as it was",
            "",
            None,
            False,
            _row_words(again) + (" (as recorded)" if reproduced else " (not as recorded)"),
            again,
        )
    ]
    by_name = {e.name: done[i] for i, e in enumerate(todo) if e is not None}
    for e in suspects:
        if e in beyond:
            outcomes.append(
                Outcome(
                    e.name,
                    e.removes,
                    None,
                    e.broad,
                    f"not flown: beyond the budget of "
                    f"{budget} trials flown again (it needs {cost(e, k, failed)})",
                )
            )
        elif e.why_not:
            outcomes.append(Outcome(e.name, e.removes, None, e.broad, f"not flown: {e.why_not}"))
        elif (out := by_name[e.name]).error:  # (flyable and within the budget: in todo, flown)
            outcomes.append(Outcome(e.name, e.removes, None, e.broad, f"not flown: {out.error}"))
        else:
            saves = _saves(out, failed, bar)
            outcomes.append(
                Outcome(
                    e.name,
                    e.removes,
                    saves,
                    e.broad,
                    _row_words(out.trial) + (" - saves it" if saves else ""),
                    out.trial,
                )
            )
    unflown = ([e.name for e in beyond if not e.broad], [e.name for e in beyond if e.broad])
    return Explanation(
        k,
        failed,
        outcomes,
        finding=_finding(k, failed, outcomes, reproduced=reproduced, unflown=unflown),
        flights=flights,
    )
