"""The Python API for notebooks and scripts: the same campaigns, results and reports as the
command line (README.md, "From Python", has a worked example that a test runs).

    import ailc
    s = ailc.load("paper_tuned", trials=20, overrides={"controller.c1": 25})
    r = ailc.run(s, progress=True)          # a CampaignResult, in memory (out=DIR: a run folder)
    r.to_pandas()                           # the per-trial rows (pandas, optional)
    r.trace(20)["gamma"], r.trace(20).time  # a kept trace by the names of what it holds (rad, s)
    r.plot()                                # the run report's figures; they show in a notebook
    ailc.diagnose(r, s)                     # the verdicts the run report states

The commands that write a folder of their own are here too, each returning the folder read
back (:class:`Report`): :func:`compare`, :func:`baselines`, :func:`sweep`, :func:`margins`; they
run the command itself (its module in :mod:`ailc.cli`, with the arguments given here), so the
folder is the one ``ailc compare ...`` writes, and :func:`open_run` reads a run folder back.
Errors are :class:`ailc.core.errors.AILCError` with the one-line text the command line prints; a
campaign that diverged is a result (``exit_code`` 1), not an error. ``progress=True`` says what is
being done and how long is left, as the command line does (:mod:`ailc.core.progress`); by default
nothing is said.
"""

from __future__ import annotations

import importlib
import json
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ailc import cli
from ailc.batch.cases import load_sweep
from ailc.commands.baselines.report import baselines_figures
from ailc.commands.compare.report import compare_figures
from ailc.core.catalog import find_scenario, find_sweep
from ailc.core.errors import AILCError
from ailc.core.fileio import read_npz
from ailc.core.findings import Diagnosis
from ailc.core.progress import Progress, showing
from ailc.flying.campaign import run_campaign
from ailc.flying.results import CampaignResult, require_pandas
from ailc.judging.verdicts import diagnose as _diagnose
from ailc.reports.run import run_figures
from ailc.reports.runfolder import fly_into, prepare
from ailc.scenario.file import Scenario, load_scenario

__all__ = ["load", "run", "open_run", "diagnose", "figures", "compare", "baselines", "sweep", "margins",
           "Report"]


def load(scenario: str | Path, *, trials: int | None = None, overrides: dict[str, Any] | None = None
         ) -> Scenario:
    """A scenario from a file or a shipped name, with ``trials`` and dotted-key ``overrides``
    (``{"plant.params.M_delta": 2.0}``) applied and validated."""
    s = load_scenario(find_scenario(str(scenario)))
    changes = dict(overrides or {})
    if trials is not None:
        changes["trials"] = trials
    return s.with_overrides(changes) if changes else s


def _scenario(scenario, trials, overrides) -> Scenario:
    s = scenario if isinstance(scenario, Scenario) else load(scenario)
    changes = {**(overrides or {}), **({"trials": trials} if trials is not None else {})}
    return s.with_overrides(changes) if changes else s


def run(scenario: Scenario | str | Path, *, trials: int | None = None,
        overrides: dict[str, Any] | None = None, out: str | Path | None = None,
        progress: bool = False) -> CampaignResult:
    """Fly the scenario's campaign (a :class:`Scenario`, a file or a shipped name); in memory,
    or into the run folder ``out`` with its report. Returns the :class:`CampaignResult`."""
    s = _scenario(scenario, trials, overrides)
    with showing(progress):
        callback = Progress() if progress else None
        if out is None:
            return run_campaign(s, progress=callback)
        prepare(Path(out), s)
        return fly_into(s, Path(out), progress=callback)[0]


def open_run(folder: str | Path) -> CampaignResult:
    """The result a run folder holds (``ailc run``'s, or one of compare's, baselines', a sweep's)."""
    folder = Path(folder)
    if not (folder / "trials.csv").is_file() or not (folder / "summary.json").is_file():
        raise AILCError(f"{folder}: not a finished run folder (no trials.csv and summary.json)")
    return CampaignResult.load(folder)


def diagnose(result: CampaignResult, scenario: Scenario) -> Diagnosis:
    """The verdicts on a campaign, as its run report states them."""
    return _diagnose(result, scenario)


def figures(result: CampaignResult) -> list:
    """The run report's figures (:class:`ailc.reports.figures.Figure`: ``name``, ``caption``,
    ``draw()`` -> a matplotlib figure); :meth:`CampaignResult.plot` draws them."""
    return run_figures(result)


# --- the commands that write a folder -------------------------------------------------------------

@dataclass(repr=False)
class Report:
    """A command's folder read back: ``kind`` (compare, baselines, sweep, margins), ``folder``,
    ``summary`` (the JSON it wrote: compare.json, ...), ``exit_code`` (the command's: 0, or 1 when
    a campaign diverged), the Markdown ``report`` and its run folders (:meth:`runs`)."""

    kind: str
    folder: Path
    summary: dict
    exit_code: int

    @property
    def report(self) -> Path:
        """The folder's Markdown document."""
        return self.folder / f"{self.kind}.md"

    @property
    def headline(self) -> str:
        return _headline(self.kind, self.summary)

    def runs(self) -> dict[str, CampaignResult]:
        """The run folders it holds, by name (compare: jsbsim, reduced; baselines: each controller;
        a sweep: the cases it kept)."""
        found = sorted(p.parent for p in self.folder.glob("**/summary.json")
                       if (p.parent / "trials.csv").is_file())
        return {str(p.relative_to(self.folder)): CampaignResult.load(p) for p in found}

    def to_pandas(self):
        """The per-case rows of a sweep, the per-trial margins, or the per-controller numbers of
        baselines as a DataFrame; needs pandas."""
        pd = require_pandas()
        if self.kind == "sweep":
            return pd.DataFrame(self.summary["rows"]).set_index("case")
        if self.kind == "margins":
            return pd.DataFrame([{"controller": r["controller"], **{k: t[k] for k in (
                "trial", "delay_margin_s", "gain_down_db", "gain_up_db")}}
                for r in self.summary["results"] for t in r["trials"]])
        numbers = self.summary.get("numbers") or self.summary.get("closed_loop") or {}
        return pd.DataFrame({k: {n: v for n, v in d.items() if not isinstance(v, (dict, list))}
                             for k, d in numbers.items()}).T

    def plot(self, *, pyplot: bool = False) -> list:
        """The document's figures drawn again (compare, baselines), as matplotlib figures that
        show in a notebook (``pyplot``: also handed to pyplot); a sweep's and margins' figures are
        the PNGs in :attr:`folder`."""
        runs = {Path(k).name: v for k, v in self.runs().items()}
        if self.kind == "compare":
            found = compare_figures(self.summary, runs, read_npz(self.folder / "open_loop.npz"))
        elif self.kind == "baselines":
            found = baselines_figures(self.summary, runs)
        else:
            raise AILCError(f"a {self.kind} folder's figures are its PNG files: {self.folder}")
        drawn = [f.draw() for f in found]
        if pyplot:
            import matplotlib.pyplot as plt  # deferred (matplotlib): pyplot only when asked for
            drawn = [plt.figure(f) for f in drawn]
        return drawn

    def __repr__(self) -> str:
        return f"Report({self.kind} {self.folder}: {self.headline})"


def _headline(kind: str, s: dict) -> str:
    if kind == "sweep":
        n = s.get("summary", {})
        return f"{n.get('passed')} of {n.get('cases')} cases pass"
    if kind == "margins":
        return "; ".join(f"{r['controller']}: {len(r['trials'])} trials measured"
                         for r in s.get("results", []))
    return str(s.get("headline", ""))


_SUMMARY = {"compare": "compare.json", "baselines": "baselines.json", "sweep": "sweep.json",
            "margins": "margins.json"}


def _command(kind: str, target, out: Path, options: dict, progress: bool) -> Report:
    """Run ``ailc KIND TARGET --out OUT --option value ...`` (its module's ``main``, so errors are
    raised, not printed) and read its folder back. A :class:`Scenario` object is written to a file
    for the command first (its normalised mapping: it reads the same from any folder)."""
    with tempfile.TemporaryDirectory(prefix="ailc-api-") as tmp:
        if isinstance(target, Scenario):
            path = Path(tmp) / f"{target.name}.yaml"
            path.write_text(yaml.safe_dump(target.data, sort_keys=False))
            target = path
        argv = [kind, str(target), "--out", str(out)]
        for key, value in options.items():
            if value is True:
                argv.append(f"--{key}")
            elif value is not None and value is not False:
                listed = isinstance(value, (list, tuple))
                argv += [f"--{key}", ",".join(map(str, value)) if listed else str(value)]
        try:
            args = cli.build_parser(kind).parse_args(argv + ([] if progress else ["--quiet"]))
        except SystemExit:
            raise AILCError(f"ailc.{kind}: arguments the command refuses: {' '.join(argv[2:])}") from None
        with showing(progress):
            code = importlib.import_module(f"{cli.__name__}.{cli.COMMANDS[kind][0]}").main(args)
    if code in (130, 143):
        raise KeyboardInterrupt
    return Report(kind, out, json.loads((out / _SUMMARY[kind]).read_text()), code)


def _out(out, kind: str, name: str) -> Path:
    return Path(out) if out is not None else Path(f"runs/{kind}_{name}")


def _target(scenario, trials, overrides) -> tuple:
    """(what the command is given, the scenario's name): a file or shipped name as given, when
    nothing is changed (its reports then name it); else the changed :class:`Scenario`."""
    s = _scenario(scenario, trials, overrides)
    unchanged = not isinstance(scenario, Scenario) and trials is None and not overrides
    return (str(scenario) if unchanged else s), s.name


def compare(scenario: Scenario | str | Path, *, trials: int | None = None, overrides: dict | None = None,
            out: str | Path | None = None, progress: bool = False) -> Report:
    """``ailc compare``: a JSBSim scenario on JSBSim and on its reduced twin, into ``out``
    (default ``runs/compare_<name>``, as the command)."""
    target, name = _target(scenario, trials, overrides)
    return _command("compare", target, _out(out, "compare", name), {}, progress)


def baselines(scenario: Scenario | str | Path, *, trials: int | None = None, overrides: dict | None = None,
              controllers: list[str] | None = None, workers: int | None = None, out: str | Path | None = None,
              progress: bool = False) -> Report:
    """``ailc baselines``: the scenario's own controller against the baselines (``controllers``:
    which; default all), into ``out`` (default ``runs/baselines_<name>``)."""
    target, name = _target(scenario, trials, overrides)
    return _command("baselines", target, _out(out, "baselines", name),
                    {"controllers": controllers, "workers": workers}, progress)


def sweep(sweep_file: str | Path, *, trials: int | None = None, workers: int | None = None,
          dask: str | None = None, out: str | Path | None = None, progress: bool = False) -> Report:
    """``ailc sweep``: a sweep file (or a shipped sweep's name) into ``out`` (default
    ``runs/sweep_<name>``); ``summary["rows"]`` (and :meth:`Report.to_pandas`) holds every case."""
    name = load_sweep(find_sweep(str(sweep_file))).name
    return _command("sweep", sweep_file, _out(out, "sweep", name),
                    {"trials": trials, "workers": workers, "dask": dask}, progress)


def margins(scenario: Scenario | str | Path, *, at: list[int] | None = None, trials: int | None = None,
            overrides: dict | None = None, with_baselines: bool = False, workers: int | None = None,
            out: str | Path | None = None, progress: bool = False) -> Report:
    """``ailc margins``: the time-delay and gain margins at trials ``at`` (default: the command's
    spread), also the baselines' (``with_baselines``), into ``out`` (default
    ``runs/margins_<name>``)."""
    target, name = _target(scenario, trials, overrides)
    return _command("margins", target, _out(out, "margins", name),
                    {"at": at, "baselines": with_baselines, "workers": workers}, progress)
