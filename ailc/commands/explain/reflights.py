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

Each narrow suspect that is a deletion from the scenario (the disturbances, the sensor and
actuator models) is also flown as the user would delete it: from the start, trials 1..k with it
deleted from the scenario (a learned state does not carry over to it). The outcomes say which
experiment was flown ("from trial k's learned start state" or "from the start").

A removal *saves* the trial (:func:`judge_removal`, the one rule) when, removed, the failing trial
no longer fails in the quantities its verdict reads: a diverged trial runs to its end; a trial
that missed the learning bar meets its ratio parts in absolute terms: its max|z1| and rms z1 at
most the bar's ratios times those of the *recorded* campaign's trial 1 (not the experiment's own
trial 1: a removal that makes trial 1 worse does not save trial k). The comparison is stated with
each outcome. The cause named (:data:`CAUSE`) is the one narrow suspect whose removal (either
experiment) saves the trial; when no narrow one does, the one broad change that does;
"undetermined" when none, or several of the same rank, do. The re-flight as it was reproduces the
recorded trial by :mod:`ailc.flying.sameness` (bit for bit on the host and versions that flew it,
else at its stated tolerance). Every re-flight is a job on the one runner
(:mod:`ailc.batch.runner`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ailc.batch.runner import InlineRunner
from ailc.commands.init.starter import controller_block, starter_design
from ailc.commands.inputs import Target
from ailc.core.errors import AILCError
from ailc.core.findings import Diagnosis, Experiment, Finding, LearningBar, rule
from ailc.core.registry import controller_class, plant_class
from ailc.core.version import host
from ailc.flying.assembly import build_controller, build_plant
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult
from ailc.flying.sameness import REL_TOL, Sameness, compare_rows, sameness
from ailc.flying.store import Resumed
from ailc.judging.verdicts import diagnose
from ailc.plants.wrappers import InputMeter
from ailc.scenario.file import Scenario, parse_scenario
from ailc.scenario.twin import twin_scenario

__all__ = [
    "CAUSE",
    "FROM_START",
    "FROM_STATE",
    "Explanation",
    "Outcome",
    "Reflight",
    "cost",
    "experiments",
    "explain",
    "failing_trial",
    "judge_removal",
    "Judged",
    "start_state",
    "starter_controller",
    "within",
]

TWIN = "the reduced twin in place of the aircraft"
#: the twin within the aircraft's elevator limits: the control that tells the limits from the rest
#: of what the twin removes
TWIN_CLIPPED = "the reduced twin within the aircraft's elevator limits"
LIMITS = "elevator limit widened"
#: the controller ``ailc init`` designs (the starter's design is flown in place of this kind's)
STARTER_KIND = "ailc"
#: the words of the two kinds of experiment (an Outcome's ``flown``)
FROM_STATE, FROM_START = "from the learned state", "from the start"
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
    world = _disturbances(s)
    # the deletions a user would make: the same keys dropped from the scenario, flown from trial 1
    deleted = [dataclasses.replace(e, from_start=True) for e in world if e.drop and not e.why_not]
    out = [*world, *deleted, *controller_class(s.controller_type).experiments(s.controller, k)]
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
    ``failed`` (either way: the saves-it rule reads the recorded trial 1, :func:`judge_removal`):
    trial k; trials 1..k for one flown from the start."""
    return k if e is not None and e.from_start else 1


def within(suspects: list[Experiment], k: int, failed: str, budget: int | None) -> tuple[list, list]:
    """(the experiments to fly, those beyond ``budget`` trials flown again): trial k as it was first,
    then the narrow suspects, then the broad ones, each rank cheapest first (a deletion flown from
    the start after those from the learned state), while they fit (None: all)."""
    flyable = [e for e in suspects if not e.why_not]
    order = [None] + sorted(flyable, key=lambda e: (e.broad, cost(e, k, failed)))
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


def _asked(rows: list[dict], k: int, bar: LearningBar | None) -> tuple[int | None, str]:
    """(k, what failed) of an asked-for trial k; (None, why) when it did not fail."""
    row, first = rows[k - 1], rows[0]
    if row["diverged"]:
        return k, "diverged"
    if k == 1:
        return None, "trial 1 ran to its end (the learning bar compares the later trials with it)"
    missed = "missed the learning bar"
    if (
        bar is not None
        and first["max_abs_z1"] > 0
        and first["rms_z1"] > 0
        and not judge_removal(missed, k, (row,), row, first, bar).saves
    ):
        return k, missed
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
        overrides["controller"] = starter_controller(s)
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


def starter_controller(s: Scenario) -> dict:
    """The ``controller`` block ``ailc init`` writes for the plant of ``s`` (as an aircraft profile
    is: undisturbed) flying its reference in trials of its T: the one design,
    :func:`ailc.commands.init.starter.starter_design`, c1-c3 halved as init halves them."""
    target = Target(dict(s.plant), s.dt, s.source or s.name)
    plant = target.build()
    try:
        made = starter_design(target, s.raw.get("reference", {}), s.T, plant)
    finally:
        plant.close()
    return controller_block(made.design)


def _canonical(x):
    """``x`` with every number a float (a YAML ``2`` and a design's ``2.0`` are one value)."""
    if isinstance(x, dict):
        return {k: _canonical(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_canonical(v) for v in x]
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        return float(x)
    return x


def unchanged(s: Scenario, t: Scenario) -> bool:
    """Whether scenario ``t`` flies as ``s`` does: the same normalised scenario (numbers compared as
    floats; the number of trials and the output folder aside)."""
    keep = [k for k in set(s.data) | set(t.data) if k not in ("trials", "output")]
    return all(_canonical(s.data.get(k)) == _canonical(t.data.get(k)) for k in keep)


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
    """What one re-flight job returns: the rows flown (from the learned state: trial k's; from the
    start: trials 1.. up to k, or to the one that diverged), or why the experiment could not be
    flown (the scenario it makes refused, or unchanged by it)."""

    rows: tuple[dict, ...] = ()
    error: str = ""

    @property
    def trial(self) -> dict | None:
        """The last row flown (trial k's, unless a flight from the start diverged before it)."""
        return self.rows[-1] if self.rows else None


def flight_job(
    raw: dict,
    source: str,
    base_dir: str | None,
    k: int,
    state: np.ndarray,
    experiment: Experiment | None,
) -> Reflight:
    """One re-flight, a job on the runner: trial k from ``state`` with ``experiment`` (None: as it
    was), or, for an experiment flown from the start, trials 1..k with it."""
    s = parse_scenario(raw, source, Path(base_dir) if base_dir else None)
    s.source = source
    try:
        t, clip = (s, None) if experiment is None else _experiment_scenario(s, experiment)
        if experiment is not None and experiment.from_start:
            if unchanged(s, t):
                return Reflight(error="unchanged by it (the scenario already flies it)")
            return Reflight(tuple(run_campaign(t.with_overrides({"trials": k})).rows))
        return Reflight((_fly_trial(t, k, state, clip),))
    except AILCError as err:
        return Reflight(error=str(err))


@dataclass(frozen=True)
class Judged:
    """Whether a removal saves the failing trial (:func:`judge_removal`), and the comparison that
    says so, in words."""

    saves: bool
    words: str


def _z(row: dict) -> str:
    return f"max|z1| {row['max_abs_z1']:.3g} rad, rms {row['rms_z1']:.3g} rad"


def judge_removal(
    failed: str, k: int, rows: tuple[dict, ...], recorded: dict, first: dict, bar: LearningBar | None
) -> Judged:
    """The one rule of a cause: whether the trial ``k`` that ``failed`` ("diverged", "missed the
    learning bar"), flown with a removal (``rows``: the rows flown, the last trial k's unless a
    flight from the start diverged before it), meets what its verdict reads. Diverged: trial k runs
    to its end. Missed the bar: trial k runs to its end and its max|z1| and rms z1 are at most the
    bar's ratios times ``first``'s, the *recorded* campaign's trial 1 (absolute: an experiment that
    makes its own trial 1 worse does not pass by it). ``recorded``: trial k as the campaign flew it,
    stated beside (rad)."""
    row = rows[-1]
    where = f"in trial {row['trial']} " if row["trial"] != k else ""
    if row["diverged"]:
        was = (
            f"at t = {recorded['stop_time']:.4g} s without"
            if recorded["diverged"]
            else f"it ran to its end without: {_z(recorded)}"
        )
        why = f"diverges {where}at t = {row['stop_time']:.4g} s ({row['reason']}; {was})"
        return Judged(False, why + ": not a cause")
    if failed == "diverged":
        return Judged(
            True,
            f"trial {k} runs to its end ({_z(row)}) where it diverged at t = "
            f"{recorded['stop_time']:.4g} s without: saves it",
        )
    assert bar is not None  # (a trial missed the learning bar: there is one, failing_trial and _asked)
    parts = [
        (name, key, ratio)
        for name, key, ratio in (("max|z1|", "max_abs_z1", bar.z1_ratio), ("rms", "rms_z1", bar.rms_ratio))
        if ratio is not None
    ]
    meets = all(row[key] <= ratio * first[key] for _, key, ratio in parts)
    said = "; ".join(
        f"{name} {row[key]:.3g} vs {recorded[key]:.3g} without (the bar: <= {ratio:g} x trial 1's "
        f"{first[key]:.3g} = {ratio * first[key]:.3g})"
        for name, key, ratio in parts
    )
    return Judged(meets, f"trial {k} {said}: {'saves it' if meets else 'not a cause'}")


@dataclass(frozen=True)
class Outcome:
    """One line of the evidence: the experiment's name, what it removes, whether it saves the
    trial (None: not flown), its rank, the outcome in words, the row flown, and how it was flown
    (``flown``: :data:`FROM_STATE`, from trial k's learned start state, or :data:`FROM_START`,
    trials 1..k with the change)."""

    name: str
    removes: str
    saves: bool | None
    broad: bool
    words: str
    row: dict | None = None
    flown: str = FROM_STATE

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "removes": self.removes,
            "saves": self.saves,
            "broad": self.broad,
            "flown": self.flown,
            "words": self.words,
            "row": self.row,
        }


@rule(
    "cause",
    "n/a when no trial failed; undetermined when the trial was not flown again, or its re-flight "
    "as it was does not reproduce it (bit for bit on the host and versions that flew it, else at rel. "
    f"{REL_TOL:g}: compared); a removal saves the trial when, removed, the trial no longer fails in what its "
    "verdict reads (it runs to its end; for a missed learning bar, its max|z1| and rms z1 at most the "
    "bar's ratios times the recorded trial 1's), flown from the learned start state or, for a deletion "
    "from the scenario, from the start; yes when every narrow suspect was flown and exactly one saves the "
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


def _row_words(row: dict | None, k: int | None = None) -> str:
    """A row flown in words (``k``: the trial asked for; a flight from the start that diverged
    before it says in which trial)."""
    if row is None:
        return "not flown"
    where = f"in trial {row['trial']} " if k is not None and row["trial"] != k else ""
    if row["diverged"]:
        return f"diverges {where}at t = {row['stop_time']:.4g} s ({row['reason']})"
    return f"runs to its end ({_z(row)})"


def _saved(outcomes: list[Outcome]) -> tuple[list[str], list[str]]:
    """The narrow and the broad removals that save the trial; the twin pair read as the elevator
    limits when the twin saves it unclipped but not within the limits."""
    by = {o.name: o for o in outcomes}
    twin, clipped = by.get(TWIN), by.get(TWIN_CLIPPED)
    narrow = list(dict.fromkeys(o.name for o in outcomes if o.saves and not o.broad))
    broad = list(
        dict.fromkeys(o.name for o in outcomes if o.saves and o.broad and o.name not in (TWIN, TWIN_CLIPPED))
    )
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
    compared: str = "",
    exact: bool = True,
) -> Finding:
    narrow, broad = _saved(outcomes) if flown and reproduced else ([], [])
    unflown = (
        list(dict.fromkeys(n for n in unflown[0] if n not in narrow)),
        list(dict.fromkeys(unflown[1])),
    )
    num = {
        "trial": k,
        "failed": failed,
        "flown": flown,
        "reproduced": reproduced,
        "compared": compared,
        "saved_by": narrow,
        "saved_by_broad": broad,
        # (a suspect saved by one of its experiments needs no other: not unflown)
        "unflown_narrow": unflown[0],
        "unflown_broad": unflown[1],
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
        evidence = _evidence(k, outcomes[1:])
        if not exact:  # (reproduced, but not bit for bit: say how it was compared)
            evidence = f"Flown again as it was, trial {k} came out as recorded ({compared}). " + evidence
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


def _evidence(k: int | None, outcomes: list[Outcome]) -> str:
    """The experiments' outcomes in words, those flown from trial k's learned start state first,
    then those flown from the start (trials 1..k with the change)."""
    out = []
    for flown, head in (
        (FROM_STATE, f"Flown again from trial {k}'s learned start state, one suspect removed at a time: "),
        (FROM_START, f"Flown from the start (trials 1..{k} with the change, as a user would make it): "),
    ):
        lines = [f"{o.name}: {o.words}" for o in outcomes if o.flown == flown]
        if lines:
            out.append(head + "; ".join(lines) + ".")
    return " ".join(out)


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
    how: Sameness | None = None,
) -> Explanation:
    """The experiments on the failing trial of ``result`` (flown from ``s``; ``k`` to choose another
    trial), each a job on ``runner``. ``state``: the learned state trial k started with, when the
    caller has it (else trials 1..k-1 are flown again, and counted); ``budget``: at most this many
    trials flown again (None: no limit; :func:`within` chooses); ``progress(done, total)`` after
    each re-flight; ``how``: how the re-flight as it was is compared with the recorded trial
    (:func:`ailc.flying.sameness.sameness` of the host that flew it; default: this one, bit for
    bit)."""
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
    state = start_state(s, k) if state is None else state
    args = (s.raw, s.source or "<scenario>", str(s.base_dir) if s.base_dir else None, k, state)
    jobs = {runner.submit(flight_job, *args, e): i for i, e in enumerate(todo)}
    done: dict[int, Reflight] = {}
    for f in runner.as_completed(list(jobs)):
        done[jobs[f]] = f.result()
        if progress:
            progress(len(done), len(jobs))
    flights = reach + sum(cost(e, k, failed) for e in todo)
    judged = _Judging(
        k, failed, result.rows[k - 1], result.rows[0], plant_class(result.facts.kind).companion.learning_bar
    )
    return _explanation(judged, suspects, todo, beyond, done, flights, budget, how or sameness(host()))


@dataclass(frozen=True)
class _Judging:
    """What the outcomes are judged against: the trial ``k`` that ``failed``, its recorded row, the
    recorded trial 1's and the learning bar."""

    k: int
    failed: str
    recorded: dict
    first: dict
    bar: LearningBar | None


def _outcome(j: _Judging, e: Experiment, out: Reflight | None, budget: int | None) -> Outcome:
    """Experiment ``e``'s line: not flown (beyond the budget: ``out`` None; why not; its error), or
    its rows judged by :func:`judge_removal`."""
    flown = FROM_START if e.from_start else FROM_STATE
    if e.why_not:
        return Outcome(e.name, e.removes, None, e.broad, f"not flown: {e.why_not}", flown=flown)
    if out is None:
        why = (
            f"not flown: beyond the budget of {budget} trials flown again (it needs {cost(e, j.k, j.failed)})"
        )
        return Outcome(e.name, e.removes, None, e.broad, why, flown=flown)
    if out.error:
        return Outcome(e.name, e.removes, None, e.broad, f"not flown: {out.error}", flown=flown)
    verdict = judge_removal(j.failed, j.k, out.rows, j.recorded, j.first, j.bar)
    return Outcome(e.name, e.removes, verdict.saves, e.broad, verdict.words, out.trial, flown)


def _explanation(
    j: _Judging,
    suspects: list[Experiment],
    todo: list,
    beyond: list,
    done: dict[int, Reflight],
    flights: int,
    budget: int | None,
    how: Sameness,
) -> Explanation:
    """The outcomes of the re-flights ``done`` (by index into ``todo``) and the cause finding; the
    re-flight as it was compared with the recorded trial by ``how``."""
    again = done[0].trial
    compared = compare_rows(again, j.recorded, SAME_COLUMNS, how) if again is not None else None
    reproduced = compared is not None and compared.same
    said = "" if compared is None else f"; {compared.words}" if not how.exact or not reproduced else ""
    outcomes = [
        Outcome(
            "as it was",
            "",
            None,
            False,
            _row_words(again) + (" (as recorded" if reproduced else " (not as recorded") + said + ")",
            again,
        )
    ]
    flown = {id(e): done[i] for i, e in enumerate(todo) if e is not None}
    unflown: tuple[list, list] = ([], [])
    for e in suspects:
        outcomes.append(_outcome(j, e, flown.get(id(e)), budget))
        if any(e is b for b in beyond):
            unflown[1 if e.broad else 0].append(e.name)
    words = "not flown again" if compared is None else compared.words
    return Explanation(
        j.k,
        j.failed,
        outcomes,
        finding=_finding(
            j.k, j.failed, outcomes, reproduced=reproduced, unflown=unflown, compared=words, exact=how.exact
        ),
        flights=flights,
    )
