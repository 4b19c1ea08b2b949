"""``ailc falsify``: an optimiser's search of an uncertainty box for a case whose campaign violates
the requirements (:mod:`ailc.scenario.requirements`), every evaluation a sweep case on the one
runner: the file (:mod:`.spec`), the search with resume (:mod:`.search`) and its report
(:mod:`.report`), in memory or into a falsification folder (resumable).

    import ailc
    f = ailc.falsify("paper_tuned_assumption3", budget=12, trials=20)  # in memory: nothing written
    f.worst, f.headline, f.to_pandas()     # the worst evaluation, the line, every evaluation's row
    f.worst_run.diagnosis                  # the worst case flown again (a RunResult)
    f.save("runs/f")                       # the folder ailc falsify writes
    ailc.falsify("paper_tuned_assumption3", out="runs/f")  # each evaluation recorded as it finishes
    ailc.falsify(resume="runs/f")          # ailc falsify --resume runs/f

A falsification folder holds ``falsify_plan.json`` (the file and the options), ``cases/`` (each
evaluation's scenario and record, ``worst.yaml``), ``falsify.csv``, ``falsify.json``,
``timing.json``, ``worst/`` (the worst case flown again: a run folder), the figures and
``falsify.md``; a search saved from memory gives the same files as one flown into the folder.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import yaml

from ailc.batch.case import run_case, scenario_of
from ailc.batch.runner import make_runner
from ailc.commands.falsify.report import falsify_figures, write_falsify_figures, write_falsify_report
from ailc.commands.falsify.search import (
    CASES,
    CRITERIA,
    PLAN,
    Search,
    SearchProgress,
    case_path,
    case_text,
    columns,
    falsify_json,
    first_violation,
    fly_campaign,
    run_search,
    start_falsification,
    write_cases,
    write_results,
)
from ailc.commands.falsify.spec import FalsifySpec, load_falsification, read_case_record, read_plan
from ailc.commands.inputs import Out, check_trials, check_workers, named_folder, output_folder, path_arg
from ailc.commands.result import CommandResult, interrupt_message, write_folder, write_page
from ailc.commands.run import RunResult, open_run
from ailc.core.catalog import find_falsification
from ailc.core.errors import AILCError
from ailc.core.fileio import read_json, read_user_text, read_yaml
from ailc.core.progress import showing
from ailc.flying.results import finite_json, require_pandas
from ailc.flying.store import hold_folder, refuse_symlink
from ailc.reports.run import judge_run

__all__ = ["falsify", "FalsifyResult", "Evaluation", "MethodSummary"]

#: the methods of a search, in the order they fly
METHODS = ("optimizer", "random")


def _robustness(row: dict) -> float:
    v = row.get("robustness")
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else math.nan


@dataclass(frozen=True)
class Evaluation:
    """One evaluation of the search: a campaign at a point of the box (a row of falsify.csv).

    ``id`` (``e0001``: the optimiser's, ``r0001``: random sampling's), ``method``, ``batch`` (the
    optimiser's generation; 0 for random sampling), ``point`` (its unit-cube coordinates, one per
    key), ``values`` (the keys' values there, in the keys' units), ``robustness`` (the smallest of
    the requirements', each divided by its scale; < 0: violated; NaN: none, the case failed to run),
    ``violated`` (the requirement it violates most, "" when none), ``passed`` (nothing diverged and
    every requirement holds) and ``row`` (every column of falsify.csv)."""

    id: str
    method: str
    batch: int
    point: tuple[float, ...]
    values: dict[str, Any]
    robustness: float
    violated: str
    passed: bool
    row: dict[str, Any]

    @classmethod
    def of(cls, spec: FalsifySpec, row: dict) -> Evaluation:
        """The evaluation of a search's row."""
        return cls(
            id=row["eval"],
            method=row["method"],
            batch=int(row["batch"]),
            point=tuple(float(v) for v in row["x"]),
            values={k: row[k] for k in spec.keys},
            robustness=_robustness(row),
            violated=str(row.get("violated") or ""),
            passed=bool(row.get("pass")),
            row={c: row.get(c, "") for c in columns(spec)},
        )


@dataclass(frozen=True)
class MethodSummary:
    """One method's evaluations (``optimizer`` or ``random``): how many, the number of evaluations up
    to and including the first violation (None: none), the lowest robustness (inf: none has one)
    and the violations found."""

    method: str
    evaluations: int
    first_violation: int | None
    lowest_robustness: float
    violations: int


@dataclass(frozen=True, repr=False, kw_only=True)
class FalsifyResult(CommandResult):
    """A falsification: the :class:`~ailc.commands.falsify.spec.FalsifySpec` searched, the
    :class:`~ailc.commands.falsify.search.Search` (every evaluation's row, why the optimiser
    stopped, the engine and the timing), the worst case flown again (``worst_run``, a
    :class:`~ailc.commands.run.RunResult`; None when no evaluation has a robustness), and what
    the folder's plan keeps: the file's ``text`` and the ``options`` given (trials, budget,
    compare)."""

    kind = "falsify"
    document = "falsify.md"
    summary_file = "falsify.json"

    spec: FalsifySpec
    search: Search
    worst_run: RunResult | None = None
    text: str = ""
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def evaluations(self) -> tuple[Evaluation, ...]:
        """Every evaluation: the optimiser's, then random sampling's, each in the order asked."""
        return tuple(Evaluation.of(self.spec, r) for r in self.search.rows)

    @property
    def worst(self) -> Evaluation | None:
        """The evaluation with the lowest robustness (the first such); None when none has one."""
        w = self.search.worst
        return None if w is None else Evaluation.of(self.spec, w)

    def method(self, name: str) -> MethodSummary | None:
        """The evaluations of method ``name`` (``optimizer``, ``random``) summed up; None when it
        flew none (``random`` without the comparison)."""
        rows = self.search.of(name)
        if not rows:
            return None
        rob = [_robustness(r) for r in rows]
        return MethodSummary(
            method=name,
            evaluations=len(rows),
            first_violation=first_violation(rows),
            lowest_robustness=min((v for v in rob if math.isfinite(v)), default=math.inf),
            violations=sum(1 for v in rob if v < 0),
        )

    @property
    def optimizer(self) -> MethodSummary | None:
        """The optimiser's evaluations summed up."""
        return self.method("optimizer")

    @property
    def random(self) -> MethodSummary | None:
        """Random sampling's (the comparison, when asked: ``compare="random"``), else None."""
        return self.method("random")

    @property
    def worst_requirements(self) -> dict[str, Any] | None:
        """The worst case's re-flight's requirements (its summary.json's ``requirements``: the
        robustness and each requirement's), None when it was not flown."""
        return None if self.worst_run is None else self.worst_run.summary().get("requirements")

    @property
    def headline(self) -> str:
        w = self.search.worst
        if w is None:
            return "no evaluation has a robustness"
        return f"worst robustness {w['robustness']:.6g} at {w['eval']}" + (
            f" (violates {w['violated']})" if w["violated"] else " (no violation found)"
        )

    def summary(self) -> dict[str, Any]:
        """falsify.json's content (read back from the folder when it was written there)."""
        if self.folder is not None and (self.folder / self.summary_file).is_file():
            return read_json(self.folder / self.summary_file, "falsification result")
        return json.loads(json.dumps(finite_json(falsify_json(self.search)), allow_nan=True))

    def to_pandas(self):
        """Every evaluation's row (falsify.csv) as a DataFrame indexed by evaluation; needs pandas."""
        cols = columns(self.spec)
        rows = [[r.get(c, "") for c in cols] for r in self.search.rows]
        return require_pandas().DataFrame(rows, columns=cols).set_index("eval")

    def plot(self) -> list:
        """The report's figures: robustness against evaluations, the failure boundary."""
        return [f.draw() for f in falsify_figures(self.search)]

    def _write(self, staging: Path, folder: Path) -> None:
        """The folder's files into ``staging``, named as the folder ``folder`` they become."""
        start_falsification(self.spec, staging, self.text, self.options)
        write_cases(self.search, staging)
        write_results(self.search, staging)
        requirements = None
        w = self.search.worst
        if self.worst_run is not None and w is not None:
            base_dir = str(self.spec.base.base_dir) if self.spec.base.base_dir else None
            raw = yaml.safe_load(case_text(self.spec, w["x"]))
            scenario = scenario_of(raw, str(case_path(folder, w["eval"])), base_dir)
            dataclasses.replace(self.worst_run, scenario=scenario, text=None)._write(
                staging / "worst", folder / "worst"
            )
            requirements = self.worst_requirements
        write_falsify_report(self.search, staging, str(folder), requirements)

    def _marker(self) -> dict:
        return {"source": self.spec.source}


def _options(budget: int | None, trials: int | None, compare: str | None) -> dict[str, Any]:
    """The command's options, checked: what the plan keeps."""
    if budget is not None and (isinstance(budget, bool) or not isinstance(budget, int) or budget < 1):
        raise AILCError(f"--budget: a number of campaigns >= 1, got {budget}")
    if trials is not None:
        check_trials(trials)
    if compare is not None and compare not in ("random", "none"):
        raise AILCError(f"--compare: random or none, got {compare!r}")
    return {"trials": trials, "budget": budget, "compare": compare}


def falsify(
    file: str | Path | None = None,
    *,
    budget: int | None = None,
    compare: str | None = None,
    trials: int | None = None,
    workers: int | None = None,
    dask: str | None = None,
    out: Out = None,
    resume: str | Path | None = None,
    progress: bool = False,
) -> FalsifyResult:
    """Search the uncertainty box of a falsification file (a path, or the name of a shipped one) for
    a case that violates its requirements: ``budget`` campaigns for the optimiser (default: the
    file's, else 60), ``compare="random"`` the same budget on uniform random samples too (default:
    the file's), ``trials`` per campaign (replacing the file's and its base scenario's), on
    ``workers`` local processes (default: the cores) or on Dask (``dask``: ``local[:N]`` or a
    scheduler's address); then the worst case flown again. In memory (``out`` None: nothing
    written), or into the falsification folder ``out`` (:data:`ailc.AUTO`:
    ``runs/falsify_<name>``), each evaluation recorded as it finishes; ``resume``: continue the
    folder ``resume``. ``progress``: say what is being done on stderr."""
    check_workers(workers)
    with showing(progress):
        if resume is not None:
            if any(v is not None for v in (file, out, trials, budget, compare)):
                raise AILCError(
                    "ailc falsify --resume DIR takes no file, --out, --trials, --budget or "
                    "--compare: the folder holds them"
                )
            return _resume(resume, workers, dask, progress)
        if file is None or not str(file):
            raise AILCError("ailc falsify: give a falsification FILE (or --resume DIR)")
        options = _options(budget, trials, compare)
        path = find_falsification(str(file))
        spec = load_falsification(path, **options)
        text = read_user_text(path, "falsification")
        folder = output_folder(out, named_folder("falsify", spec.name))
        if folder is None:
            return _in_memory(spec, text, options, workers, dask, progress)
        return write_folder(
            folder,
            "falsify",
            lambda staging: start_falsification(spec, staging, text, options),
            marker={"source": spec.source},
            then=lambda _: _search(spec, text, options, folder, workers, dask, progress),
            again=f"ailc falsify {file}",
        )


def _resume(folder: str | Path, workers: int | None, dask: str | None, progress: bool) -> FalsifyResult:
    """``ailc falsify --resume DIR``: the folder locked, its plan read, the search run again taking
    every recorded evaluation."""
    out = path_arg("--resume", folder)
    lock = hold_folder(out, "falsify")
    try:
        plan = _check_folder(out)
        return _search(plan.spec, plan.text, plan.options, out, workers, dask, progress)
    finally:
        lock.release()


def _check_folder(out: Path):
    """Everything a resume reads, read and checked before anything is flown or changed: the
    plan, every evaluation's record (:func:`~ailc.commands.falsify.spec.read_case_record`) and
    its scenario file; the folders the search writes into its own, not symbolic links."""
    if not (out / PLAN).exists() and not (out / PLAN).is_symlink():
        raise AILCError(f"{out}: not a falsification folder (no {PLAN})")
    plan = read_plan(out / PLAN)
    for name, what in ((CASES, "evaluations' records"), ("worst", "worst case's run folder")):
        refuse_symlink(out / name, what)
    if (out / CASES).is_dir():
        for p in sorted((out / CASES).glob("[er][0-9]*.json")):
            read_case_record(p, plan.spec)
            read_yaml(p.with_suffix(".yaml"), "evaluation's scenario")
    return plan


def _search(
    spec: FalsifySpec,
    text: str,
    options: dict,
    out: Path,
    workers: int | None,
    dask: str | None,
    progress: bool,
) -> FalsifyResult:
    """The search into folder ``out`` (each evaluation recorded as it finishes), its results, the
    worst case flown again into ``out/worst`` and the report; an interrupt says what is saved."""
    try:
        with make_runner(workers, useful=max(2, spec.budget), dask=dask) as runner:
            search = run_search(spec, out, runner, SearchProgress(not progress))
            write_results(search, out)
            flying = _fly_worst_into(search, out, runner)
            figures = write_falsify_figures(search, out)  # drawn while the worst case flies
            worst = flying()
        write_falsify_report(
            search, out, str(out), None if worst is None else worst.summary().get("requirements"), figures
        )
        write_page(out, "falsify")
    except KeyboardInterrupt as err:
        raise interrupt_message(
            err, f"interrupted; finished evaluations are saved. Continue with: ailc falsify --resume {out}"
        )
    return FalsifyResult(spec=spec, search=search, worst_run=worst, text=text, options=options, folder=out)


def _fly_worst_into(search: Search, out: Path, runner) -> Callable[[], RunResult | None]:
    """Start flying the worst case again into ``out/worst`` (a full run folder,
    :mod:`ailc.reports.runfolder`) on the runner; returns the wait for it: that run folder read
    back (None: no worst case)."""
    w = search.worst
    if w is None:
        return lambda: None
    run_dir = out / "worst"
    base_dir = str(search.spec.base.base_dir) if search.spec.base.base_dir else None
    scenario_file = out / CASES / f"{w['eval']}.yaml"
    data = read_yaml(scenario_file, "evaluation's scenario")  # read and checked before the old
    scenario_of(data, str(scenario_file), base_dir)  # worst/ is removed: a damaged one keeps it
    refuse_symlink(run_dir, "worst case's run folder")
    shutil.rmtree(run_dir, ignore_errors=True)  # (a resumed search's earlier attempt)
    job = runner.submit(run_case, data, str(scenario_file), base_dir, CRITERIA, str(run_dir))
    return lambda: (job.result(), open_run(run_dir))[1]


def _in_memory(
    spec: FalsifySpec, text: str, options: dict, workers: int | None, dask: str | None, progress: bool
) -> FalsifyResult:
    """The search with its evaluations kept in memory, the worst case flown again in memory."""
    with make_runner(workers, useful=max(2, spec.budget), dask=dask) as runner:
        search = run_search(spec, None, runner, SearchProgress(not progress))
        worst = None
        w = search.worst
        if w is not None:
            base_dir = str(spec.base.base_dir) if spec.base.base_dir else None
            source = str(case_path(None, w["eval"]))
            raw = yaml.safe_load(case_text(spec, w["x"]))
            campaign = runner.submit(fly_campaign, raw, source, base_dir).result()
            scenario = scenario_of(raw, source, base_dir)
            worst = RunResult(scenario=scenario, campaign=campaign, diagnosis=judge_run(campaign, scenario))
    return FalsifyResult(spec=spec, search=search, worst_run=worst, text=text, options=options)
