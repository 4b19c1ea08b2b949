"""Running a sweep: every case one campaign, as a job on the one runner; a folder that a
killed sweep resumes from; the results assembled in case order whatever the engine.

A sweep folder holds ``sweep_plan.json`` (what says it is a sweep folder, the sweep file as
given and the digest of what determines its rows: :func:`plan_digest`), ``cases/cNNNN.yaml``
(each case's resolved scenario: ``ailc run`` on it reproduces the case's row),
``cases/cNNNN.json`` (each finished case's row, written atomically when it finishes: what a
resume keeps), and at the end ``sweep.csv``, ``sweep.json``, ``sweep.md`` with its figures,
and ``runs/`` for the kept cases' run folders.
A sweep also runs in memory (``out`` None): the same rows, no file written, the kept cases flown
in memory (:func:`~ailc.batch.case.fly_case`); what a folder would hold is then written from them
(:func:`write_plan`, :func:`write_records`, :func:`write_results`), the same bytes.
The folder is created as a whole (:func:`new_sweep_folder`); a resume (:func:`load_plan`) checks
every file it reads back before using it (:func:`~ailc.core.fileio.read_record`) and refuses a folder
whose cases would now differ from those planned (an edited base scenario, profile or model file).

A case that diverges is a result (a row with its reason). A case that raises is retried
once, then recorded as failed with its message, and the sweep goes on.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import yaml

from ailc.batch.case import ROW_COLUMNS, ROW_KINDS, CaseFlight, fly_case, plant_key, run_case
from ailc.batch.cases import Case, SweepSpec, parse_sweep
from ailc.core import version
from ailc.core.errors import AILCError
from ailc.core.fileio import LOCK, Damaged, parse_yaml, read_record, write_csv, write_json, write_text
from ailc.flying.results import finite_json
from ailc.flying.store import OutputFolder, remove_leftovers, write_marker
from ailc.scenario.requirements import row_columns

__all__ = [
    "PLAN",
    "CASES",
    "SweepOutcome",
    "PassSummary",
    "check_free",
    "case_source",
    "plan_digest",
    "write_plan",
    "new_sweep_folder",
    "start_sweep",
    "load_plan",
    "planned_trials",
    "clean_sweep",
    "run_sweep",
    "write_records",
    "write_results",
    "sweep_json",
    "summary",
    "pass_summary",
    "ratio_of",
    "worst_cases",
    "kept_cases",
    "keep_runs",
    "keep_flights",
]

PLAN = "sweep_plan.json"
CASES = "cases"


@dataclass
class SweepOutcome:
    """A finished (or partly finished) sweep: its spec, one row per case (case order: the
    columns of sweep.csv, NaN for a number a case has none of), the engine and the timing (s);
    ``records``: each case's row as its case file ``cases/cNNNN.json`` holds it (case order);
    ``flights``: the cases flown in memory and kept (``keep: all`` in memory), by case id."""

    spec: SweepSpec
    columns: list[str]
    rows: list[dict]
    engine: str
    timing: dict = field(default_factory=dict)
    records: list[dict] = field(default_factory=list)
    flights: dict[str, CaseFlight] = field(default_factory=dict)

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.rows if r["error"]]


def case_source(out: Path | None, cid: str) -> str:
    """The file of case ``cid``'s scenario in the sweep folder ``out`` (in memory, ``out`` None:
    relative to a sweep folder), the source its campaign names."""
    return str((Path(CASES) if out is None else out / CASES) / f"{cid}.yaml")


def check_free(out: Path) -> None:
    """A new sweep goes into a folder that does not exist or is empty (a lock file aside): a
    previous result is never overwritten or mixed with another."""
    if out.exists() and (not out.is_dir() or any(p.name != LOCK for p in out.iterdir())):
        what = (
            "a sweep folder: continue it with ailc sweep --resume " + str(out)
            if (out / PLAN).is_file()
            else "not empty"
        )
        raise AILCError(f"{out}: exists and is {what} (or choose another --out)")


def plan_digest(spec: SweepSpec, cases: list[Case]) -> dict[str, str]:
    """What determines a sweep's rows, as digests: every case's scenario and its trials, what its
    plant reads besides it (the aircraft profile, the model files: each case's
    :meth:`~ailc.scenario.file.Scenario.resume_parts`), the ailc version, the pass criteria and what
    is kept; ``digest`` is one digest of them all."""
    parts = [c.scenario.resume_parts() for c in cases]
    out = {
        "scenarios": _sha([[c.id, p["scenario"], c.scenario.trials] for c, p in zip(cases, parts)]),
        "plant": _sha([p["plant"] for p in parts]),
        "version": version.__version__,
        "criteria": _sha([asdict(spec.criteria), spec.keep]),
    }
    return {**out, "digest": _sha(out)}


def _sha(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()


def write_plan(folder: Path, spec: SweepSpec, text: str, trials: int | None, cases: list[Case]) -> None:
    """The plan (with its digest: :func:`plan_digest`), the marker and every case's scenario file."""
    for c in cases:
        write_text(folder / CASES / f"{c.id}.yaml", yaml.safe_dump(c.scenario.data, sort_keys=False))
    write_marker(folder, "sweep", source=spec.source)
    write_json(
        folder / PLAN,
        {
            "tool": "ailc",
            "kind": "sweep",
            "source": spec.source,
            "text": text,
            "base_dir": str(Path(spec.source).resolve().parent),
            "trials": trials,
            "cases": len(cases),
            **plan_digest(spec, cases),
        },
    )


def new_sweep_folder(
    spec: SweepSpec, out: Path, text: str, trials: int | None, cases: list[Case]
) -> OutputFolder:
    """Create the sweep folder ``out`` (:func:`check_free`) as a whole: the plan and the case files
    written beside it and put in place at once (:class:`~ailc.flying.store.OutputFolder`: a folder that
    existed is never removed, a new one not left behind when this is interrupted). Returns the
    folder, its lock held (release it)."""
    check_free(out)
    folder = OutputFolder(out, "sweep")
    try:
        check_free(out)  # again, under the lock
        write_plan(folder.staging, spec, text, trials, cases)
        folder.install()
    except BaseException:
        folder.discard()
        raise
    return folder


def start_sweep(
    spec: SweepSpec, out: Path, text: str, trials: int | None, cases: list[Case] | None = None
) -> list[Case]:
    """Create the sweep folder ``out`` (:func:`new_sweep_folder`) and release it. Returns the cases."""
    cases = spec.cases() if cases is None else cases
    new_sweep_folder(spec, out, text, trials, cases).release()
    return cases


#: the keys of a sweep plan and their types (:func:`~ailc.core.fileio.read_record`)
_PLAN = {
    "tool": str,
    "kind": str,
    "source": str,
    "text": str,
    "base_dir": str,
    "trials": (int, None),
    "cases": int,
    "digest": str,
    "scenarios": str,
    "plant": str,
    "version": str,
    "criteria": str,
}
_AGAIN = "start the sweep again in a new folder"
_CHANGED = {
    "scenarios": "the base scenario (or a case's values)",
    "plant": "the files the plant reads (aircraft profile, model)",
    "version": "the ailc version",
    "criteria": "the pass criteria",
}


def load_plan(out: Path) -> tuple[SweepSpec, list[Case]]:
    """The spec and cases of sweep folder ``out`` (for ``--resume``), every piece checked before
    use: the plan's keys and types, its sweep file, and that the cases it gives now are those
    that were planned (the digest: :func:`plan_digest`); a one-line AILCError naming the file
    otherwise."""
    plan_path = out / PLAN
    if not os.path.lexists(plan_path):
        raise AILCError(f"{out}: not a sweep folder (no {PLAN})")
    plan = read_record(plan_path, "sweep plan", _PLAN, _AGAIN)
    for sub in (CASES, "runs"):
        p = out / sub
        if os.path.lexists(p) and not p.is_dir():
            raise Damaged(f"{p}: damaged (not a folder: the sweep keeps its cases' files in it); {_AGAIN}")
    if plan["kind"] != "sweep" or plan["cases"] < 1 or not (plan["trials"] is None or 1 <= plan["trials"]):
        raise Damaged(f"{plan_path}: damaged (kind, cases or trials out of range); {_AGAIN}")
    try:
        raw = parse_yaml(plan["text"], "the sweep file it holds")
        spec = parse_sweep(raw, plan["source"], Path(plan["base_dir"]), plan["trials"])
        cases = spec.cases()
    except AILCError as err:
        raise AILCError(f"{plan_path}: its sweep no longer reads ({err}); {_AGAIN}") from None
    spec.text = plan["text"]
    if len(cases) != plan["cases"]:
        raise AILCError(
            f"{out}: the plan holds {plan['cases']} cases, the sweep file now gives {len(cases)}; {_AGAIN}"
        )
    now = plan_digest(spec, cases)
    if now["digest"] != plan["digest"]:
        changed = [_CHANGED[k] for k in _CHANGED if now[k] != plan[k]] or ["what the cases are"]
        raise AILCError(
            f"{out}: {' and '.join(changed)} changed since the sweep started; the cases done "
            f"would not match the rest, so it cannot be resumed; {_AGAIN}"
        )
    return spec, cases


def planned_trials(out: Path) -> int | None:
    """The trials per case the plan of sweep folder ``out`` was given (``--trials``; None: the
    sweep's own), read after :func:`load_plan` checked the plan."""
    return read_record(out / PLAN, "sweep plan", _PLAN, _AGAIN)["trials"]


def clean_sweep(out: Path) -> None:
    """Remove what a killed sweep leaves: temporary files of cut-short atomic writes in the folder,
    ``cases/`` and the kept run folders (``runs/*``). Call it holding the folder's lock."""
    remove_leftovers(out)
    remove_leftovers(out / CASES)
    for run_dir in (out / "runs").iterdir() if (out / "runs").is_dir() else ():
        if run_dir.is_dir() and not run_dir.is_symlink():
            remove_leftovers(run_dir)


def _done_rows(out: Path, cases: list[Case], keys: list[str]) -> dict[str, dict]:
    """The rows of the cases done (``cases/cNNNN.json``), each checked before use: a case file
    that is not a row of this case is a one-line error naming it."""
    rows = {}
    for c in cases:
        p = out / CASES / f"{c.id}.json"
        if not os.path.lexists(p):
            continue
        redo = f"remove it to fly case {c.id} again (rm {p}), then resume"
        row = read_record(p, "case row", {"case": str, **ROW_KINDS}, redo)
        missing = [k for k in keys if k not in row]
        if row["case"] != c.id or missing:
            raise Damaged(
                f"{p}: damaged (not the row of case {c.id}"
                f"{': ' + missing[0] + ' missing' if missing else ''}); {redo}"
            )
        rows[c.id] = row
    return rows


def run_sweep(
    spec: SweepSpec,
    cases: list[Case],
    out: Path | None,
    runner,
    progress: Callable[[int, int, int, int], None] | None = None,
) -> SweepOutcome:
    """Run the cases not yet done in ``out`` on ``runner``, each case's row written to its case
    file as it finishes; return every case's row. ``out`` None: in memory (every case flown, no
    file read or written; ``keep: all``: each case's campaign kept, :attr:`SweepOutcome.flights`)."""
    # Long: the submit / collect / retry loop shares its bookkeeping; split, it would cross
    # functions as a bag of arguments.
    t0 = time.perf_counter()
    rows = _done_rows(out, cases, spec.keys) if out is not None else {}
    todo = [c for c in cases if c.id not in rows]
    # the cases that build the same plant one after another, so that a worker reuses its plant
    # (each row is the same whatever the order: a reused plant flies as a fresh one; rows stay in case order)
    group: dict[str, int] = {}
    todo.sort(key=lambda c: group.setdefault(plant_key(c.scenario), len(group)))
    keep_all = spec.keep == "all"
    base_dir = str(spec.base.base_dir) if spec.base.base_dir else None
    flights: dict[str, CaseFlight] = {}

    def submit(c: Case):
        source = case_source(out, c.id)
        if keep_all and out is None:
            return runner.submit(fly_case, c.scenario.data, source, base_dir, spec.criteria)
        run_dir = str(out / "runs" / c.id) if keep_all and out is not None else None
        return runner.submit(run_case, c.scenario.data, source, base_dir, spec.criteria, run_dir)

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
            except Exception as err:  # the case raised (or its worker was lost)
                if attempt == 1:
                    pending[submit(case)] = (case, 2)
                    continue
                row = {c: "" for c in ROW_COLUMNS}
                message = (f"{type(err).__name__}: {err}".splitlines() or [""])[0][:300]
                row.update(diverged=0, bar_met=0, error=message, trials_run=0, **{"pass": 0})
                failed += 1
            if isinstance(row, CaseFlight):
                flights[case.id], row = row, row.row
            row = {"case": case.id, **{k: case.values[k] for k in spec.keys}, **row}
            if out is not None:
                write_json(out / CASES / f"{case.id}.json", finite_json(row))
            rows[case.id] = row
            new += 1
            if progress:
                progress(len(rows), len(cases), failed, new)
            break  # as_completed was built on the old set: rebuild it with the retries
    columns = ["case", *spec.keys, *ROW_COLUMNS, *row_columns(spec.base.requirements)]
    ordered = [_restore(rows[c.id], columns) for c in cases]
    wall = time.perf_counter() - t0
    timing = {
        "wall_s": wall,
        "cases_this_run": new,
        "cases_per_minute": 60.0 * new / wall if new and wall > 0 else None,
    }
    records = [rows[c.id] for c in cases]
    return SweepOutcome(spec, columns, ordered, runner.engine, timing, records, flights)


def _restore(row: dict, columns: list[str]) -> dict:
    """A row as JSON gave it back: None (JSON's NaN) to NaN for the float columns."""
    return {c: (math.nan if row.get(c) is None else row.get(c, "")) for c in columns}


def write_records(out: Path, result: SweepOutcome) -> None:
    """Every case's record ``cases/cNNNN.json`` (the case's row, as a sweep flown into ``out``
    writes it when the case finishes)."""
    for record in result.records:
        write_json(out / CASES / f"{record['case']}.json", finite_json(record))


def write_results(result: SweepOutcome, out: Path) -> None:
    """sweep.csv (byte-identical for equal sweeps, whatever the engine) and sweep.json."""
    write_csv(out / "sweep.csv", result.columns, [[_cell(r[c]) for c in result.columns] for r in result.rows])
    write_json(out / "sweep.json", sweep_json(result))


def sweep_json(result: SweepOutcome) -> dict:
    """What sweep.json holds: the sweep's settings, its columns and rows (NaN as None), the pass
    summary (:func:`summary`), the engine and the timing."""
    s = result.spec
    return finite_json(
        {
            "tool": "ailc",
            "kind": "sweep",
            "name": s.name,
            "source": s.source,
            "base": s.base.source,
            "trials": s.base.trials,
            "grid": s.grid,
            "monte_carlo": {
                "samples": s.samples,
                "seed": s.seed,
                "keys": {k: d.text() for k, d in s.draws.items()},
            },
            "pass": s.criteria.text(),
            "columns": result.columns,
            "rows": result.rows,
            "summary": summary(result),
            "engine": result.engine,
            "timing": result.timing,
        }
    )


def _cell(v):
    return json.dumps(v) if isinstance(v, (list, dict)) else v


@dataclass(frozen=True)
class PassSummary:
    """A sweep's counts of cases and its pass rate with the exact one-sided 95% lower bound
    (Clopper-Pearson; NaN without cases): sweep.json's ``summary``."""

    cases: int
    passed: int
    failed_to_pass: int
    errors: int
    diverged: int
    pass_rate: float
    pass_rate_lower_95: float

    def to_json(self) -> dict:
        """The mapping sweep.json's ``summary`` holds (NaN kept: the writer makes it None)."""
        return asdict(self)


def pass_summary(result: SweepOutcome) -> PassSummary:
    """Counts and the pass rate with its exact one-sided 95% lower bound (Clopper-Pearson)."""
    import scipy.stats  # deferred (scipy): read a sweep folder without it

    n = len(result.rows)
    k = sum(int(r["pass"] or 0) for r in result.rows)
    low = (
        scipy.stats.binomtest(k, n, alternative="greater").proportion_ci(0.95, method="exact").low
        if n
        else math.nan
    )
    return PassSummary(
        cases=n,
        passed=k,
        failed_to_pass=n - k,
        errors=len(result.failed),
        diverged=sum(int(r["diverged"] or 0) for r in result.rows),
        pass_rate=k / n if n else math.nan,
        pass_rate_lower_95=float(low),
    )


def summary(result: SweepOutcome) -> dict:
    """:func:`pass_summary` as the mapping sweep.json holds."""
    return pass_summary(result).to_json()


def ratio_of(row: dict) -> float:
    """The learning ratio of a case: last rms z1 / trial 1's (inf for a case that diverged or
    failed, so that it sorts worst)."""
    r = row["rms_ratio"]
    if row["error"] or row["diverged"] or not isinstance(r, (int, float)) or not math.isfinite(r):
        return math.inf
    return float(r)


def worst_cases(result: SweepOutcome, n: int) -> list[dict]:
    """The ``n`` worst cases: failed and diverged first, then by learning ratio (then case id)."""
    return sorted(result.rows, key=lambda r: (not r["error"], not r["diverged"], -ratio_of(r), r["case"]))[:n]


def kept_cases(result: SweepOutcome) -> list[str]:
    """The cases whose run folders the sweep keeps, those that did not raise among: every case
    (``keep: all``, case order), the N worst (``keep: {worst: N}``, worst first), none."""
    keep = result.spec.keep
    chosen = result.rows if keep == "all" else worst_cases(result, keep) if isinstance(keep, int) else []
    return [r["case"] for r in chosen if not r["error"]]


def keep_runs(result: SweepOutcome, cases: list[Case], out: Path, runner) -> list[str]:
    """Write full run folders ``out/runs/<case>`` for the cases the sweep keeps (``keep:
    {worst: N}``; ``all`` wrote them while running): each flown again, which gives the same
    numbers, since a case depends on its scenario alone."""
    spec = result.spec
    if not isinstance(spec.keep, int):
        return kept_cases(result)
    by_id = {c.id: c for c in cases}
    chosen = kept_cases(result)
    base_dir = str(spec.base.base_dir) if spec.base.base_dir else None
    futures = [
        runner.submit(
            run_case,
            by_id[cid].scenario.data,
            case_source(out, cid),
            base_dir,
            spec.criteria,
            str(out / "runs" / cid),
        )
        for cid in chosen
    ]
    for f in runner.as_completed(futures):
        f.result()
    return chosen


def keep_flights(result: SweepOutcome, cases: list[Case], runner) -> dict[str, CaseFlight]:
    """:func:`keep_runs` in memory: the kept cases flown (``keep: all``: flown already), by case
    id in case order."""
    chosen = kept_cases(result)
    if not isinstance(result.spec.keep, int):
        return {cid: result.flights[cid] for cid in chosen if cid in result.flights}
    spec = result.spec
    by_id = {c.id: c for c in cases}
    base_dir = str(spec.base.base_dir) if spec.base.base_dir else None
    futures = {
        cid: runner.submit(
            fly_case, by_id[cid].scenario.data, case_source(None, cid), base_dir, spec.criteria
        )
        for cid in chosen
    }
    for f in runner.as_completed(list(futures.values())):
        f.result()
    return {c.id: futures[c.id].result() for c in cases if c.id in futures}
