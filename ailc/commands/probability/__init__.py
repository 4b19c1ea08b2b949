"""``ailc probability``: the probability that a scenario violates its requirements when its keys
follow stated distributions, by subset simulation, by importance sampling around FORM's design
point, or by crude Monte Carlo (:mod:`ailc.batch.reliability`, OpenTURNS); every evaluation of the
limit state g = robustness (failure: g < 0) a campaign, flown by falsify's evaluator
(:class:`ailc.commands.falsify.search.Evaluator`: one case flyer, with its retry and records) in
batches on the one runner (the local pool or Dask).

    import ailc
    p = ailc.probability("paper_tuned_pf", budget=400)   # in memory: nothing written
    p.p_f, p.cov, p.ci95, p.statement                    # the estimate and its sentence
    p.save("runs/p")                                      # the folder ailc probability writes
    ailc.probability("paper_tuned_pf", out="runs/p")      # each campaign recorded as it finishes
    ailc.probability(resume="runs/p")                     # ailc probability --resume runs/p

A probability folder holds ``probability_plan.json`` (the file and the options), ``cases/`` (each
campaign's scenario and record, ``pNNNN.yaml`` / ``pNNNN.json``, and ``worst.yaml``: the most probable
failure point, the failing case of the highest input density), ``probability.csv`` (every
campaign: its stage, inputs, robustness), ``probability.json``, ``timing.json``, the figure and
``probability.md``. A resume replays the estimate from its seed (OpenTURNS asks for the same
points in the same order) and takes every recorded campaign instead of flying it again (a
recorded point that differs is refused): a killed estimate ends with the same bytes.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np

from ailc.batch.probability_file import ProbabilitySpec, load_probability, parse_probability
from ailc.batch.reliability import Estimate, density, estimate, standard_point
from ailc.batch.runner import make_runner
from ailc.commands.falsify.search import CASES, Evaluator, Search, case_text, write_cases
from ailc.commands.falsify.spec import FalsifySpec, read_case_record, read_plan_record
from ailc.commands.inputs import Out, check_trials, check_workers, named_folder, output_folder, path_arg
from ailc.commands.probability.report import probability_figures, statement, write_probability_report
from ailc.commands.result import CommandResult, interrupt_message, write_folder, write_page
from ailc.core.catalog import find_probability
from ailc.core.errors import AILCError
from ailc.core.fileio import (
    parse_yaml,
    read_json,
    read_user_text,
    read_yaml,
    write_csv,
    write_json,
    write_text,
)
from ailc.core.progress import showing
from ailc.flying.results import finite_json, require_pandas
from ailc.flying.store import hold_folder, refuse_symlink

__all__ = ["probability", "ProbabilityResult", "PLAN"]

PLAN = "probability_plan.json"
#: the rows' method and id prefix in the evaluator's records
_METHOD, _PREFIX = "probability", "p"


def _g(row: dict) -> float:
    """A campaign's limit state: its robustness; a case that failed to run (no robustness) counts
    as a violation (-inf)."""
    v = row.get("robustness")
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else -math.inf


@dataclass(frozen=True, repr=False, kw_only=True)
class ProbabilityResult(CommandResult):
    """A failure probability: the :class:`~ailc.batch.probability_file.ProbabilitySpec`, the
    :class:`~ailc.batch.reliability.Estimate` (``p_f``, ``cov``, ``ci95``, ``campaigns``, the
    levels, FORM's beta and design point), every campaign's row (in the order asked), the
    runner's ``engine`` and ``timing``, and what the plan keeps (the file's ``text``, the
    ``options``)."""

    kind = "probability"
    document = "probability.md"
    summary_file = "probability.json"

    spec: ProbabilitySpec
    estimate: Estimate
    rows: tuple[dict, ...]
    engine: str = ""
    timing: dict = field(default_factory=dict)
    text: str = ""
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def p_f(self) -> float:
        return self.estimate.p_f

    @property
    def cov(self) -> float:
        return self.estimate.cov

    @property
    def ci95(self) -> tuple[float, float]:
        return self.estimate.ci95

    @property
    def campaigns(self) -> int:
        return self.estimate.campaigns

    @property
    def failing(self) -> tuple[dict, ...]:
        """The campaigns that violate a requirement (g < 0), in order."""
        return tuple(r for r in self.rows if _g(r) < 0)

    @property
    def worst(self) -> dict | None:
        """The most probable failure point among the campaigns: the failing one of the highest
        input density (the first such); None when none fails."""
        dist = self.spec.distribution()
        fails = self.failing
        return max(fails, key=lambda r: density(dist, r["x"])) if fails else None

    @property
    def statement(self) -> str:
        """The estimate in words: ``P(violation) = 1.2e-4 (95%: 6.1e-5 to 2.3e-4), ...``."""
        return statement(self.estimate)

    @property
    def headline(self) -> str:
        return self.statement

    def importance(self) -> list[tuple[str, float]]:
        """(key, share), most important first: each input's share alpha_i^2 of the squared distance
        of the most probable failure point (FORM's design point, else :attr:`worst`) from the
        origin of standard normal space (FORM's importance factors); empty when none fails."""
        u = self.estimate.design_point_u
        if u is None:
            w = self.worst
            u = None if w is None else standard_point(self.spec.distribution(), w["x"])
        if u is None or not any(u):
            return []
        n2 = sum(v * v for v in u)
        return sorted(((k, v * v / n2) for k, v in zip(self.spec.keys, u)), key=lambda kv: -kv[1])

    def summary(self) -> dict[str, Any]:
        """probability.json's content (read back from the folder when it was written there)."""
        if self.folder is not None and (self.folder / self.summary_file).is_file():
            return read_json(self.folder / self.summary_file, "probability result")
        return json.loads(json.dumps(finite_json(_summary(self)), allow_nan=True))

    def to_pandas(self):
        """Every campaign's row (probability.csv) as a DataFrame indexed by campaign; needs pandas."""
        cols, rows = _table(self)
        return require_pandas().DataFrame(rows, columns=cols).set_index("eval")

    def plot(self) -> list:
        """The report's figures: the samples over the two most important inputs."""
        return [f.draw() for f in probability_figures(self)]

    def _write(self, staging: Path, folder: Path) -> None:
        _start(self.spec, staging, self.text, self.options)
        search = Search(cast(FalsifySpec, self.spec), list(self.rows), self.engine)  # (module docstring)
        write_cases(search, staging)
        _write_results(self, staging, str(folder))

    def _marker(self) -> dict:
        return {"source": self.spec.source}


def _stage_of(est: Estimate, i: int) -> str:
    return next((s.name for s in est.stages if s.start <= i < s.stop), "")


def _table(result: ProbabilityResult) -> tuple[list[str], list[list]]:
    cols = ["eval", "stage", *result.spec.keys, "robustness", "violated", "error"]
    rows = [
        [r["eval"], _stage_of(result.estimate, i), *(r[k] for k in result.spec.keys)]
        + [r.get("robustness", ""), r.get("violated", ""), r.get("error", "")]
        for i, r in enumerate(result.rows)
    ]
    return cols, rows


def _summary(result: ProbabilityResult) -> dict:
    """probability.json's content (before NaN becomes null)."""
    e, spec = result.estimate, result.spec
    w = result.worst
    return {
        "tool": "ailc",
        "kind": "probability",
        "name": spec.name,
        "source": spec.source,
        "base": spec.base.source,
        "trials": spec.base.trials,
        "method": e.method,
        "p_f": e.p_f,
        "cov": e.cov,
        "cov_upper": e.cov_upper,
        "ci95": list(e.ci95),
        "campaigns": e.campaigns,
        "failures": e.failures,
        "statement": statement(e),
        "budget": spec.settings.budget,
        "seed": spec.settings.seed,
        "settings": vars(spec.settings),
        "inputs": {i.key: i.text() for i in spec.inputs},
        "correlation": None if spec.correlation is None else [list(r) for r in spec.correlation],
        "levels": [vars(lv) for lv in e.levels],
        "beta": e.beta,
        "form_p_f": e.form_p_f,
        "design_point": None if e.design_point is None else dict(zip(spec.keys, e.design_point)),
        "design_point_u": None if e.design_point_u is None else list(e.design_point_u),
        "importance": dict(result.importance()),
        "stages": [vars(s) for s in e.stages],
        "worst": None
        if w is None
        else {
            "eval": w["eval"],
            **{k: w[k] for k in spec.keys},
            "robustness": w["robustness"],
            "violated": w.get("violated", ""),
        },
        "failing": [r["eval"] for r in result.failing],
    }


#: the files an estimate writes into its folder besides cases/'s records (probability.md's figures aside)
_WRITTEN = (
    f"{CASES}/worst.yaml",
    "probability.csv",
    "probability.json",
    "timing.json",
    "probability.md",
    "report.html",
)


def _write_results(result: ProbabilityResult, out: Path, folder: str) -> None:
    """probability.csv, probability.json, timing.json, cases/worst.yaml, the report (byte-identical
    for equal estimates: the timings go to timing.json only)."""
    cols, rows = _table(result)
    write_csv(out / "probability.csv", cols, rows)
    write_json(out / "probability.json", finite_json(_summary(result)))
    write_json(out / "timing.json", finite_json({"engine": result.engine, **result.timing}))
    w = result.worst
    if w is not None:
        write_text(out / CASES / "worst.yaml", case_text(cast(FalsifySpec, result.spec), w["x"]))
    write_probability_report(result, out, folder)


def _start(spec: ProbabilitySpec, out: Path, text: str, options: dict) -> None:
    """Write the plan into the (new, staging) folder ``out``."""
    write_json(
        out / PLAN,
        {
            "tool": "ailc",
            "kind": "probability",
            "source": spec.source,
            "text": text,
            "base_dir": str(Path(spec.source).resolve().parent),
            "options": options,
        },
    )


#: what a damaged probability folder's error says to do
_AGAIN = "start the estimate again in a new folder"
#: the options a plan records (the command line's --trials, --budget), each None or a whole number >= 1
_PLAN_OPTIONS = {
    k: (lambda v: v is None or (isinstance(v, int) and not isinstance(v, bool) and v >= 1))
    for k in ("trials", "budget")
}


def _check_folder(out: Path) -> tuple[ProbabilitySpec, str, dict]:
    """Everything a resume reads, read and checked before anything is flown or changed (falsify's
    readers: :func:`~ailc.commands.falsify.spec.read_plan_record`,
    :func:`~ailc.commands.falsify.spec.read_case_record`): the plan (the file's text validated again
    as a probability file is), every campaign's record and scenario file; where the estimate writes
    (``cases/``, ``cases/worst.yaml``, the results) nothing is a symbolic link. (the spec, the
    file's text, the options)."""
    path = out / PLAN
    if not os.path.lexists(path):
        raise AILCError(f"{out}: not a probability folder (no {PLAN})")
    plan, options = read_plan_record(path, "probability", "probability plan", _PLAN_OPTIONS, _AGAIN)
    raw = parse_yaml(plan["text"], f"{path} (its text)")
    try:
        spec = parse_probability(raw, plan["source"], Path(plan["base_dir"]), **options)
    except AILCError as err:  # (the file it holds, or its base scenario, no longer valid)
        raise AILCError(f"{path}: the probability file it holds is not valid now: {err}; {_AGAIN}") from None
    refuse_symlink(out / CASES, "campaigns' records")
    for name in _WRITTEN:
        refuse_symlink(out / name, "results")
    if (out / CASES).is_dir():
        for p in sorted((out / CASES).glob(f"{_PREFIX}[0-9]*.json")):
            read_case_record(p, spec, methods=(_METHOD,), cube=False, again=_AGAIN)
            read_yaml(p.with_suffix(".yaml"), "campaign's scenario")
    return spec, plan["text"], options


class _Progress:
    """One line at most every ``every`` s on stderr: campaigns done, failures so far."""

    def __init__(self, quiet: bool, every: float = 2.0):
        self.quiet, self.every, self.t0, self.last = quiet, every, time.perf_counter(), -math.inf

    def __call__(self, ev) -> None:
        now = time.perf_counter()
        if self.quiet or now - self.last < self.every:
            return
        self.last = now
        fails = sum(1 for r in ev.rows if _g(r) < 0)
        import sys  # deferred (stderr): progress only

        sys.stderr.write(
            f"probability: {len(ev.rows)}/{ev.spec.budget} campaigns, {fails} violate, "
            f"{now - self.t0:.0f} s\n"
        )
        sys.stderr.flush()


def _fly(spec: ProbabilitySpec, out: Path | None, runner, progress: bool):
    """The estimate, every limit-state evaluation a campaign flown by falsify's evaluator (recorded
    into ``out`` as it finishes; None: in memory); (the estimate, the rows, the timing)."""
    t0 = time.perf_counter()
    ev = Evaluator(cast(FalsifySpec, spec), out, runner, _Progress(not progress))
    batches = [0]

    def g(x: np.ndarray) -> np.ndarray:
        batches[0] += 1
        ev.batch(_METHOD, _PREFIX, x, batches[0])
        return np.array([_g(r) for r in ev.rows[-len(x) :]])

    est = estimate(spec.method, spec.distribution(), g, spec.settings)
    wall = time.perf_counter() - t0
    timing = {
        "wall_s": wall,
        "campaigns_this_run": ev.flown,
        "campaigns_per_minute": 60.0 * ev.flown / wall if ev.flown and wall > 0 else None,
    }
    return est, tuple(ev.rows), timing


def _options(budget: int | None, trials: int | None) -> dict[str, Any]:
    if budget is not None and (isinstance(budget, bool) or not isinstance(budget, int) or budget < 1):
        raise AILCError(f"--budget: a number of campaigns >= 1, got {budget}")
    if trials is not None:
        check_trials(trials)
    return {"trials": trials, "budget": budget}


def probability(
    file: str | Path | None = None,
    *,
    budget: int | None = None,
    trials: int | None = None,
    workers: int | None = None,
    dask: str | None = None,
    out: Out = None,
    resume: str | Path | None = None,
    progress: bool = False,
) -> ProbabilityResult:
    """The probability that the scenario of a probability file (a path, or the name of a shipped
    one) violates its requirements under the file's distributions, by the file's method within
    ``budget`` campaigns (default: the file's, else 2000), ``trials`` per campaign (replacing the
    file's and its base scenario's), on ``workers`` local processes (default: the cores) or on Dask
    (``dask``: ``local[:N]`` or a scheduler's address). In memory (``out`` None: nothing written),
    or into the probability folder ``out`` (:data:`ailc.AUTO`: ``runs/probability_<name>``), each
    campaign recorded as it finishes; ``resume``: continue the folder ``resume``. ``progress``:
    say what is being done on stderr."""
    check_workers(workers)
    with showing(progress):
        if resume is not None:
            if any(v is not None for v in (file, out, trials, budget)):
                raise AILCError(
                    "ailc probability --resume DIR takes no file, --out, --trials or --budget: the folder "
                    "holds them"
                )
            return _resume(resume, workers, dask, progress)
        if file is None or not str(file):
            raise AILCError("ailc probability: give a probability FILE (or --resume DIR)")
        options = _options(budget, trials)
        path = find_probability(str(file))
        spec = load_probability(path, **options)
        text = read_user_text(path, "probability")
        folder = output_folder(out, named_folder("probability", spec.name))
        if folder is None:
            with make_runner(workers, useful=spec.settings.batch, dask=dask) as runner:
                est, rows, timing = _fly(spec, None, runner, progress)
                engine = runner.engine
            return ProbabilityResult(
                spec=spec, estimate=est, rows=rows, engine=engine, timing=timing, text=text, options=options
            )
        return write_folder(
            folder,
            "probability",
            lambda staging: _start(spec, staging, text, options),
            marker={"source": spec.source},
            then=lambda _: _into(spec, text, options, folder, workers, dask, progress),
            again=f"ailc probability {file}",
        )


def _resume(folder: str | Path, workers: int | None, dask: str | None, progress: bool) -> ProbabilityResult:
    out = path_arg("--resume", folder)
    lock = hold_folder(out, "probability")
    try:
        spec, text, options = _check_folder(out)
        return _into(spec, text, options, out, workers, dask, progress)
    finally:
        lock.release()


def _into(
    spec: ProbabilitySpec,
    text: str,
    options: dict,
    out: Path,
    workers: int | None,
    dask: str | None,
    progress: bool,
) -> ProbabilityResult:
    """The estimate into folder ``out`` (each campaign recorded as it finishes), then its results
    and report; an interrupt says what is saved."""
    try:
        with make_runner(workers, useful=spec.settings.batch, dask=dask) as runner:
            est, rows, timing = _fly(spec, out, runner, progress)
            engine = runner.engine
        result = ProbabilityResult(
            spec=spec,
            estimate=est,
            rows=rows,
            engine=engine,
            timing=timing,
            text=text,
            options=options,
            folder=out,
        )
        _write_results(result, out, str(out))
        write_page(out, "probability")  # (its document is written after the folder is in place)
    except KeyboardInterrupt as err:
        raise interrupt_message(
            err,
            f"interrupted; finished campaigns are saved. Continue with: ailc probability --resume {out}",
        )
    return result
