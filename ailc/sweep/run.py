"""Running a sweep: every case one campaign, as a job on the one runner; a folder that a
killed sweep resumes from; the results assembled in case order whatever the engine.

A sweep folder holds ``sweep_plan.json`` (what says it is a sweep folder, and the sweep file
as given), ``cases/cNNNN.yaml`` (each case's resolved scenario: ``ailc run`` on it
reproduces the case's row), ``cases/cNNNN.json`` (each finished case's row, written
atomically when it finishes: what a resume keeps), and at the end ``sweep.csv``,
``sweep.json``, ``sweep.md`` with its figures, and ``runs/`` for the kept cases' run folders.

A case that diverges is a result (a row with its reason). A case that raises is retried
once, then recorded as failed with its message, and the sweep goes on.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import yaml

from ..errors import AILCError
from ..fileio import write_csv, write_json, write_text
from ..results import finite_json
from ..store import write_marker
from .case import ROW_COLUMNS, plant_key, run_case
from .spec import Case, SweepSpec, parse_sweep

__all__ = ["PLAN", "SweepResult", "check_free", "start_sweep", "load_plan", "run_sweep", "SweepProgress",
           "ratio_of", "worst_cases"]

PLAN = "sweep_plan.json"
CASES = "cases"


@dataclass
class SweepResult:
    """A finished (or partly finished) sweep: its spec, one row per case (case order)."""

    spec: SweepSpec
    columns: list[str]
    rows: list[dict]
    engine: str
    timing: dict = field(default_factory=dict)

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.rows if r["error"]]


def check_free(out: Path) -> None:
    """A new sweep goes into a folder that does not exist or is empty: a previous result is
    never overwritten or mixed with another."""
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        what = "a sweep folder: continue it with ailc sweep --resume " + str(out) \
            if (out / PLAN).is_file() else "not empty"
        raise AILCError(f"{out}: exists and is {what} (or choose another --out)")


def start_sweep(spec: SweepSpec, out: Path, text: str, trials: int | None,
                cases: list[Case] | None = None) -> list[Case]:
    """Create the sweep folder ``out`` (:func:`check_free`): the plan and every case's
    scenario file. Returns the cases."""
    check_free(out)
    cases = spec.cases() if cases is None else cases
    out.mkdir(parents=True, exist_ok=True)
    for c in cases:
        write_text(out / CASES / f"{c.id}.yaml", yaml.safe_dump(c.scenario.data, sort_keys=False))
    write_marker(out, "sweep", source=spec.source)
    write_json(out / PLAN, {"tool": "ailc", "kind": "sweep", "source": spec.source, "text": text,
                            "base_dir": str(Path(spec.source).resolve().parent), "trials": trials,
                            "cases": len(cases)})
    return cases


def load_plan(out: Path) -> tuple[SweepSpec, list[Case]]:
    """The spec and cases of sweep folder ``out`` (for ``--resume``)."""
    plan_path = out / PLAN
    if not plan_path.is_file():
        raise AILCError(f"{out}: not a sweep folder (no {PLAN})")
    try:
        plan = json.loads(plan_path.read_text())
        raw = yaml.safe_load(plan["text"])
    except (ValueError, KeyError, yaml.YAMLError) as err:
        raise AILCError(f"{plan_path}: damaged ({err}); start the sweep again in a new folder") from None
    spec = parse_sweep(raw, plan["source"], Path(plan["base_dir"]), plan.get("trials"))
    cases = spec.cases()
    if len(cases) != plan.get("cases"):
        raise AILCError(f"{out}: the plan holds {plan.get('cases')} cases, the sweep file now gives "
                        f"{len(cases)}; start it again in a new folder")
    return spec, cases


def _done_rows(out: Path, cases: list[Case]) -> dict[str, dict]:
    rows = {}
    for c in cases:
        p = out / CASES / f"{c.id}.json"
        if p.is_file():
            try:
                rows[c.id] = json.loads(p.read_text())
            except ValueError:
                p.unlink()          # written atomically, so only a foreign edit gets here: run it again
    return rows


class SweepProgress:
    """One line per finished case at most every ``every`` s: done of N, failures, elapsed, left."""

    def __init__(self, quiet: bool = False, every: float = 2.0):
        self.quiet, self.every, self.t0, self.last = quiet, every, time.perf_counter(), -math.inf

    def __call__(self, done: int, total: int, failed: int, new: int) -> None:
        now = time.perf_counter()
        if self.quiet or (done < total and now - self.last < self.every):
            return
        self.last = now
        el = now - self.t0
        left = el / new * (total - done) if new else math.nan
        eta = f", about {left:.0f} s left" if done < total and math.isfinite(left) else ""
        sys.stderr.write(f"sweep: {done}/{total} cases, {failed} failed, {el:.0f} s elapsed{eta}\n")
        sys.stderr.flush()


def run_sweep(spec: SweepSpec, cases: list[Case], out: Path, runner,
              progress: Callable[[int, int, int, int], None] | None = None) -> SweepResult:
    """Run the cases not yet done in ``out`` on ``runner``; return every case's row."""
    # Long: the submit / collect / retry loop shares its bookkeeping; split, it would cross
    # functions as a bag of arguments.
    t0 = time.perf_counter()
    rows = _done_rows(out, cases)
    todo = [c for c in cases if c.id not in rows]
    # the cases that build the same plant one after another, so that a worker reuses its plant
    # (each row is the same whatever the order: a reused plant flies as a fresh one; rows stay in case order)
    group: dict[str, int] = {}
    todo.sort(key=lambda c: group.setdefault(plant_key(c.scenario), len(group)))
    keep_all = spec.keep == "all"
    base_dir = str(spec.base.base_dir) if spec.base.base_dir else None

    def submit(c: Case):
        run_dir = str(out / "runs" / c.id) if keep_all else None
        return runner.submit(run_case, c.scenario.data, str(out / CASES / f"{c.id}.yaml"), base_dir,
                             spec.criteria, run_dir)

    pending = {submit(c): (c, 1) for c in todo}
    failed = sum(1 for r in rows.values() if r["error"])
    new = 0
    while pending:
        for fut in runner.as_completed(list(pending)):
            case, attempt = pending.pop(fut)
            try:
                row = fut.result()
            except KeyboardInterrupt:
                raise
            except Exception as err:            # the case raised (or its worker was lost)
                if attempt == 1:
                    pending[submit(case)] = (case, 2)
                    continue
                row = {c: "" for c in ROW_COLUMNS}
                message = (f"{type(err).__name__}: {err}".splitlines() or [""])[0][:300]
                row.update(diverged=0, bar_met=0, error=message, trials_run=0, **{"pass": 0})
                failed += 1
            row = {"case": case.id, **{k: case.values[k] for k in spec.keys}, **row}
            write_json(out / CASES / f"{case.id}.json", finite_json(row))
            rows[case.id] = row
            new += 1
            if progress:
                progress(len(rows), len(cases), failed, new)
            break           # as_completed was built on the old set: rebuild it with the retries
    columns = ["case", *spec.keys, *ROW_COLUMNS]
    ordered = [_restore(rows[c.id], columns) for c in cases]
    wall = time.perf_counter() - t0
    timing = {"wall_s": wall, "cases_this_run": new,
              "cases_per_minute": 60.0 * new / wall if new and wall > 0 else None}
    return SweepResult(spec, columns, ordered, runner.engine, timing)


def _restore(row: dict, columns: list[str]) -> dict:
    """A row as JSON gave it back: None (JSON's NaN) to NaN for the float columns."""
    return {c: (math.nan if row.get(c) is None else row.get(c, "")) for c in columns}


def write_results(result: SweepResult, out: Path) -> None:
    """sweep.csv (byte-identical for equal sweeps, whatever the engine) and sweep.json."""
    write_csv(out / "sweep.csv", result.columns, [[_cell(r[c]) for c in result.columns] for r in result.rows])
    s = result.spec
    write_json(out / "sweep.json", finite_json({
        "tool": "ailc", "kind": "sweep", "name": s.name, "source": s.source, "base": s.base.source,
        "trials": s.base.trials, "grid": s.grid, "monte_carlo": {
            "samples": s.samples, "seed": s.seed, "keys": {k: d.text() for k, d in s.draws.items()}},
        "pass": s.criteria.text(), "columns": result.columns, "rows": result.rows,
        "summary": summary(result), "engine": result.engine, "timing": result.timing}))


def _cell(v):
    return json.dumps(v) if isinstance(v, (list, dict)) else v


def summary(result: SweepResult) -> dict:
    """Counts and the pass rate with its exact one-sided 95% lower bound (Clopper-Pearson)."""
    import scipy.stats           # deferred (scipy): read a sweep folder without it

    n = len(result.rows)
    k = sum(int(r["pass"] or 0) for r in result.rows)
    low = scipy.stats.binomtest(k, n, alternative="greater").proportion_ci(0.95, method="exact").low \
        if n else math.nan
    return {"cases": n, "passed": k, "failed_to_pass": n - k, "errors": len(result.failed),
            "diverged": sum(int(r["diverged"] or 0) for r in result.rows),
            "pass_rate": k / n if n else math.nan, "pass_rate_lower_95": float(low)}


def ratio_of(row: dict) -> float:
    """The learning ratio of a case: last rms z1 / trial 1's (inf for a case that diverged or
    failed, so that it sorts worst)."""
    r = row["rms_ratio"]
    if row["error"] or row["diverged"] or not isinstance(r, (int, float)) or not math.isfinite(r):
        return math.inf
    return float(r)


def worst_cases(result: SweepResult, n: int) -> list[dict]:
    """The ``n`` worst cases: failed and diverged first, then by learning ratio (then case id)."""
    return sorted(result.rows, key=lambda r: (not r["error"], not r["diverged"], -ratio_of(r), r["case"]))[:n]


def keep_runs(result: SweepResult, cases: list[Case], out: Path, runner) -> list[str]:
    """Write full run folders ``out/runs/<case>`` for the cases the sweep keeps (``keep:
    {worst: N}``; ``all`` wrote them while running): each flown again, which gives the same
    numbers, since a case depends on its scenario alone."""
    spec = result.spec
    if not isinstance(spec.keep, int):
        return [c.id for c in cases] if spec.keep == "all" else []
    by_id = {c.id: c for c in cases}
    chosen = [r["case"] for r in worst_cases(result, spec.keep) if not r["error"]]
    base_dir = str(spec.base.base_dir) if spec.base.base_dir else None
    futures = [runner.submit(run_case, by_id[cid].scenario.data, str(out / CASES / f"{cid}.yaml"), base_dir,
                             spec.criteria, str(out / "runs" / cid)) for cid in chosen]
    for f in runner.as_completed(futures):
        f.result()
    return chosen
