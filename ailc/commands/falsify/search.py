"""Running a falsification: the optimiser asks for batches of points of the unit cube, each
point a case (a whole campaign: :func:`ailc.batch.case.run_case`, the sweep's) on the one
runner, its robustness the campaign's (:mod:`ailc.scenario.requirements`); then, if asked, the same
budget on uniform random points.

The search: the box's corners first when the file asks (``optimizer.corners``: a stage of its own,
``cNNNN``, in the budget, reported apart from the search proper), then the optimiser
(:mod:`ailc.batch.optimise`: differential evolution by generations, or an Optuna sampler by
batches of a fixed size), each batch flown together on the runner (:class:`Evaluator`: a batch of
unit-cube points to their robustness, reusable by any command that flies a falsification file's
cases).

A falsification folder holds ``falsify_plan.json`` (what says it is one: the file as given
and the options), ``cases/eNNNN.yaml`` / ``rNNNN.yaml`` / ``cNNNN.yaml`` (each evaluation's
scenario: ``ailc run`` on it reproduces its row; e: the optimiser's, r: random sampling's, c:
the corner stage's) and
``cases/eNNNN.json`` (each finished evaluation's row and unit-cube point, written atomically
as it finishes). ``--resume`` runs the search again from the start with the same seed and
takes every evaluation already recorded instead of flying it (the optimiser is
deterministic given its seed and the values it was told, so it asks for the same points;
a recorded point that differs is refused): a killed search ends with the same bytes. A
search without a folder (``out`` None) keeps its evaluations in memory only (no case file is
written; a case's campaign is told its file as ``cases/eNNNN.yaml``); :func:`write_cases`
writes the same case files afterwards.

The budget counts the search's campaigns (the corner stage's and the optimiser's); the optimiser
is stopped within the generation or batch that reaches it. A case that raises is retried once,
then recorded with its message (robustness NaN, which the optimiser reads as +inf: no violation
shown).
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ailc.batch.case import ROW_COLUMNS, run_case, scenario_of
from ailc.batch.cases import PassCriteria
from ailc.batch.optimise import minimise_within, sample_within
from ailc.commands.falsify.spec import FalsifySpec
from ailc.core.errors import AILCError
from ailc.core.fileio import write_csv, write_json, write_text
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult, finite_json
from ailc.scenario.requirements import row_columns

__all__ = [
    "PLAN",
    "CASES",
    "Search",
    "Evaluator",
    "corner_points",
    "first_violation",
    "start_falsification",
    "run_search",
    "columns",
    "case_path",
    "case_text",
    "write_cases",
    "write_results",
    "falsify_json",
    "fly_campaign",
    "WORST",
]

PLAN = "falsify_plan.json"
CASES = "cases"
#: the worst case's scenario file, in the folder
WORST = "cases/worst.yaml"
#: a case passes when nothing diverged and every requirement holds
CRITERIA = PassCriteria(requirements=True, bar=False)
_KEPT = ["trials_run", "rms_ratio", "max_ratio", "max_abs_u", "diverged", "reason", "error"]


@dataclass
class Search:
    """Every evaluation's row (the optimiser's, then random sampling's, each in the order asked;
    the columns of :func:`columns` and ``x``, its unit-cube point), the runner's ``engine``, why the
    optimiser stopped and the search's ``timing`` (wall s, campaigns flown, per minute)."""

    spec: FalsifySpec
    rows: list[dict]
    engine: str
    stop: str = ""  # why the optimiser stopped
    timing: dict = field(default_factory=dict)

    def of(self, method: str) -> list[dict]:
        return [r for r in self.rows if r["method"] == method]

    @property
    def worst(self) -> dict | None:
        """The evaluation with the lowest robustness (the first such in order)."""
        done = [r for r in self.rows if _rob(r) < math.inf]
        return min(done, key=_rob) if done else None


def _rob(row: dict) -> float:
    r = row.get("robustness")
    return float(r) if isinstance(r, (int, float)) and math.isfinite(r) else math.inf


def columns(spec: FalsifySpec) -> list[str]:
    """The columns of falsify.csv."""
    return ["eval", "method", "batch", *spec.keys, *row_columns(spec.base.requirements), "pass", *_KEPT]


def start_falsification(spec: FalsifySpec, out: Path, text: str, options: dict) -> None:
    """Write the plan into the (new, staging) folder ``out``."""
    write_json(
        out / PLAN,
        {
            "tool": "ailc",
            "kind": "falsify",
            "source": spec.source,
            "text": text,
            "base_dir": str(Path(spec.source).resolve().parent),
            "options": options,
        },
    )


class Evaluator:
    """Evaluations as cases on the runner; recorded ones taken from the folder ``out`` (None: in
    memory, nothing recorded). :meth:`batch` flies a batch of unit-cube points together and
    returns their robustness; ``rows`` holds every evaluation's row in order."""

    def __init__(self, spec: FalsifySpec, out: Path | None, runner, progress):
        self.spec, self.out, self.runner, self.progress = spec, out, runner, progress
        self.rows: list[dict] = []
        self.base_dir = str(spec.base.base_dir) if spec.base.base_dir else None
        self.flown = 0

    def batch(self, method: str, prefix: str, points: np.ndarray, batch: int) -> list[float]:
        """The robustness at each point (rows of ``points``, unit cube), in order."""
        start = sum(1 for r in self.rows if r["method"] == method)
        ids = [f"{prefix}{start + i + 1:04d}" for i in range(len(points))]
        rows: dict[str, dict] = {}
        pending = {}
        for eid, x in zip(ids, points):
            got = self._recorded(eid, x)
            if got is not None:
                rows[eid] = got
            else:
                pending[self._submit(eid, x)] = (eid, x, 1)
        while pending:
            for fut in self.runner.as_completed(list(pending)):
                eid, x, attempt = pending.pop(fut)
                try:
                    case = fut.result()
                except KeyboardInterrupt:
                    raise
                except Exception as err:  # the case raised (or its worker was lost)
                    if attempt == 1:
                        pending[self._submit(eid, x)] = (eid, x, 2)
                        break
                    msg = (f"{type(err).__name__}: {err}".splitlines() or [""])[0][:300]
                    case = {c: "" for c in ROW_COLUMNS} | {"error": msg, "pass": 0}
                rows[eid] = self._record(eid, x, method, batch, case)
                self.flown += 1
                break  # as_completed was built on the old set: rebuild it with the retries
        for eid in ids:
            self.rows.append(rows[eid])
            if self.progress:
                self.progress(self)
        return [_rob(rows[eid]) for eid in ids]

    def _submit(self, eid: str, x):
        scenario = self.spec.base.with_overrides(self.spec.values(x))
        path = case_path(self.out, eid)
        if self.out is not None:
            write_text(path, yaml.safe_dump(scenario.data, sort_keys=False))
        return self.runner.submit(run_case, scenario.data, str(path), self.base_dir, CRITERIA, None)

    def _record(self, eid: str, x, method: str, batch: int, case: dict) -> dict:
        row = {
            "eval": eid,
            "method": method,
            "batch": batch,
            **self.spec.values(x),
            **{c: case.get(c, "") for c in [*row_columns(self.spec.base.requirements), "pass", *_KEPT]},
            "x": [float(v) for v in x],
        }
        if self.out is not None:
            write_json(self.out / CASES / f"{eid}.json", finite_json(row))
        return _restore(row)

    def _recorded(self, eid: str, x) -> dict | None:
        if self.out is None:
            return None
        p = self.out / CASES / f"{eid}.json"
        if not p.is_file():
            return None
        try:
            row = json.loads(p.read_text())
        except ValueError:
            p.unlink()  # written atomically, so only a foreign edit gets here: fly it again
            return None
        if row.get("x") != [float(v) for v in x]:
            raise AILCError(
                f"{p}: recorded at another point than the search asks for now (another version "
                "of scipy or of the file?); start the falsification again in a new folder"
            )
        return _restore(row)


def case_path(out: Path | None, eid: str) -> Path:
    """Evaluation ``eid``'s scenario file in folder ``out`` (None, in memory: relative to the
    folder it would be saved into; its campaign reads it only as its name)."""
    return (out if out is not None else Path()) / CASES / f"{eid}.yaml"


def case_text(spec: FalsifySpec, x) -> str:
    """The scenario file of the evaluation at unit-cube point ``x``, as ``cases/`` holds it."""
    return yaml.safe_dump(spec.base.with_overrides(spec.values(x)).data, sort_keys=False)


def write_cases(search: Search, out: Path) -> None:
    """Write every evaluation's ``cases/`` files (its scenario and its record) into ``out``, as a
    search into that folder records them."""
    for row in search.rows:
        eid = row["eval"]
        write_text(out / CASES / f"{eid}.yaml", case_text(search.spec, row["x"]))
        write_json(out / CASES / f"{eid}.json", finite_json(row))


def fly_campaign(raw: dict, source: str, base_dir: str | None) -> CampaignResult:
    """A job on the runner: the campaign of a case's scenario mapping (``source`` its file's name,
    relative paths read from ``base_dir``), in memory, as a run folder of it would hold it."""
    return run_campaign(scenario_of(raw, source, base_dir))


def _restore(row: dict) -> dict:
    """A row as JSON gives it back: None (JSON's NaN) to NaN."""
    return {k: (math.nan if v is None else v) for k, v in row.items()}


def _initial(spec: FalsifySpec, d: int, size: int, rng: np.random.Generator):
    """The initial population: scipy's name, or the corners first then a Latin hypercube."""
    import scipy.stats.qmc as qmc  # deferred (scipy): the search only

    if spec.optimizer.init != "corners":
        return spec.optimizer.init
    corners = [[(i >> j) & 1 for j in range(d)] for i in range(2**d)] if 2**d <= size - 1 else []
    rest = qmc.LatinHypercube(d, rng=rng).random(max(5, size) - len(corners))
    return np.vstack([np.array(corners, dtype=float).reshape(-1, d), rest])


def corner_points(d: int) -> np.ndarray:
    """The 2^d corners of the unit cube, corner i's coordinate j bit j of i (the first key fastest)."""
    return np.array([[(i >> j) & 1 for j in range(d)] for i in range(2**d)], dtype=float)


def _optimise(spec: FalsifySpec, ev: Evaluator, told: tuple = ()) -> str:
    """The optimiser over the unit cube within the budget (what the corner stage flew counted in
    it; ``told``, its (point, robustness) pairs, given to a sampler first); why it stopped."""
    d = len(spec.boxes)
    o = spec.optimizer
    if o.method != "differential_evolution":
        sample_within(
            lambda pts, gen: ev.batch("optimizer", "e", pts, gen),
            d,
            spec.budget,
            lambda: len(ev.rows),
            method=o.method,
            seed=o.seed,
            batch_size=o.batch,
            startup=o.startup,
            told=told,
        )
        return f"the budget of {spec.budget} campaigns is spent"
    init = _initial(spec, d, spec.optimizer.popsize * d, np.random.default_rng([spec.optimizer.seed, 2]))
    res = minimise_within(
        lambda pts, gen: ev.batch("optimizer", "e", pts, gen),
        d,
        spec.budget,
        lambda: len(ev.rows),
        init=init,
        seed=spec.optimizer.seed,
        popsize=spec.optimizer.popsize,
    )
    if res is None:
        return f"the budget of {spec.budget} campaigns is spent"
    return f"the population converged ({res.message}) after {len(ev.rows)} campaigns"


def run_search(spec: FalsifySpec, out: Path | None, runner, progress=None) -> Search:
    """The optimiser, then (``spec.compare == "random"``) random sampling; every evaluation's row,
    each recorded into the folder ``out`` as it finishes (None: kept in memory only)."""
    t0 = time.perf_counter()
    ev = Evaluator(spec, out, runner, progress)
    told: tuple = ()
    if spec.optimizer.corners:
        pts = corner_points(len(spec.boxes))
        told = tuple(zip(pts, ev.batch("corners", "c", pts, 0)))
    stop = _optimise(spec, ev, told)
    if spec.compare == "random":
        rng = np.random.default_rng([spec.optimizer.seed, 1])
        ev.batch("random", "r", rng.random((spec.budget, len(spec.boxes))), 0)
    wall = time.perf_counter() - t0
    return Search(
        spec,
        ev.rows,
        runner.engine,
        stop,
        {
            "wall_s": wall,
            "campaigns_this_run": ev.flown,
            "campaigns_per_minute": 60.0 * ev.flown / wall if ev.flown and wall > 0 else None,
        },
    )


class SearchProgress:
    """One line at most every ``every`` s: evaluations done, the lowest robustness so far."""

    def __init__(self, quiet: bool = False, every: float = 2.0):
        self.quiet, self.every, self.t0, self.last = quiet, every, time.perf_counter(), -math.inf

    def __call__(self, ev: Evaluator) -> None:
        now = time.perf_counter()
        if self.quiet or now - self.last < self.every:
            return
        self.last = now
        low = min((_rob(r) for r in ev.rows), default=math.inf)
        n_opt = sum(1 for r in ev.rows if r["method"] != "random")
        sys.stderr.write(
            f"falsify: optimiser {n_opt}/{ev.spec.budget}, random "
            f"{len(ev.rows) - n_opt}/{ev.spec.budget if ev.spec.compare == 'random' else 0}, "
            f"lowest robustness {low:.4g}, {now - self.t0:.0f} s\n"
        )
        sys.stderr.flush()


def falsify_json(result: Search) -> dict:
    """falsify.json's content (before NaN becomes null): the search, every row and the summary."""
    return {
        "tool": "ailc",
        "kind": "falsify",
        "name": result.spec.name,
        "source": result.spec.source,
        "base": result.spec.base.source,
        "trials": result.spec.base.trials,
        "budget": result.spec.budget,
        "optimizer": result.spec.optimizer.text(),
        "compare": result.spec.compare,
        "stop": result.stop,
        "keys": {b.key: b.text() for b in result.spec.boxes},
        "columns": columns(result.spec),
        "rows": result.rows,
        "summary": summary(result),
    }


def write_results(result: Search, out: Path) -> None:
    """falsify.csv and falsify.json (byte-identical for equal searches: no timings; those go to
    timing.json), cases/worst.yaml (a copy of the worst evaluation's, in ``out`` already)."""
    cols = columns(result.spec)
    write_csv(out / "falsify.csv", cols, [[r.get(c, "") for c in cols] for r in result.rows])
    write_json(out / "falsify.json", finite_json(falsify_json(result)))
    write_json(out / "timing.json", finite_json({"engine": result.engine, **result.timing}))
    w = result.worst
    if w is not None:
        (out / WORST).write_bytes((out / CASES / f"{w['eval']}.yaml").read_bytes())


def first_violation(rows: list[dict]) -> int | None:
    """The number of evaluations up to and including the first with robustness < 0 (None: none)."""
    return next((i + 1 for i, r in enumerate(rows) if _rob(r) < 0), None)


def summary(result: Search) -> dict:
    """The worst case, and per method: evaluations, the first violation, the lowest robustness."""
    w = result.worst
    out: dict[str, Any] = {
        "worst": None
        if w is None
        else {k: w[k] for k in ["eval", *result.spec.keys, "robustness", "violated"]}
    }
    for m in ("corners", "optimizer", "random"):
        rows = result.of(m)
        if rows:
            out[m] = {
                "evaluations": len(rows),
                "first_violation": first_violation(rows),
                "lowest_robustness": min((_rob(r) for r in rows), default=math.inf),
                "violations": sum(1 for r in rows if _rob(r) < 0),
            }
    if "corners" in out and "optimizer" in out:  # the search as flown: the corners, then the optimiser
        out["optimizer"]["first_violation_counting_corners"] = first_violation(
            result.of("corners") + result.of("optimizer")
        )
    return out
