"""``ailc compare``: a JSBSim scenario flown on JSBSim and on its reduced-model twin (the reduced
model with the parameters identified from the JSBSim plant at its trim point), side by side, in
memory or into a compare folder.

    import ailc
    c = ailc.compare("jsbsim_737", trials=3)     # in memory: a CompareResult, no file written
    c.headline, c.exit_code, c.missed            # both campaigns' status, the claims' verdicts
    c.jsbsim.diagnosis, c.reduced.to_pandas()    # each side a RunResult (campaign and diagnosis)
    c.summary()["agreement"], c.to_pandas()      # compare.json's numbers, the per-side table
    c.save("runs/cmp")                           # the folder ailc compare writes
    ailc.compare("jsbsim_737", out=ailc.AUTO)    # flown, then written into runs/compare_jsbsim_737

A compare folder holds ``run.json`` (what it is), ``identification.json``, ``open_loop.npz``,
the two run folders ``jsbsim/`` and ``reduced/`` (each as ``ailc run`` writes one), the
``cmp_*.png`` figures, ``compare.json`` (every number of the document) and ``compare.md``; a
comparison saved from memory gives the same files as one flown into the folder (the machinery:
:mod:`ailc.commands.compare.sides`, the document: :mod:`ailc.commands.compare.report`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ailc.batch.runner import make_runner
from ailc.commands.compare.report import compare_figures
from ailc.commands.compare.sides import (
    SIDES,
    campaign_job,
    check_compare_scenario,
    compare_summary,
    document_summary,
    identification_record,
    identify_job,
    open_loop_inputs,
    open_loop_job,
    side_scenario,
    twins,
    write_document,
)
from ailc.commands.identify.fit import Identification
from ailc.commands.inputs import Out, check_workers, load, named_folder, output_folder, with_trials
from ailc.commands.result import CommandResult, into_folder
from ailc.commands.run import RunResult
from ailc.core.fileio import write_json, write_npz
from ailc.core.progress import phase, showing
from ailc.flying.results import CampaignResult, require_pandas
from ailc.plants.facts import PlantFacts
from ailc.reports.run import judge_run
from ailc.scenario.file import Scenario

__all__ = ["compare", "CompareResult", "check_compare_scenario", "SIDES"]


@dataclass(frozen=True, repr=False, kw_only=True)
class CompareResult(CommandResult):
    """A comparison: the JSBSim ``scenario`` flown (trials applied), each side's campaign and
    diagnosis as a :class:`~ailc.commands.run.RunResult` (``jsbsim``, ``reduced``: the run folders
    it writes), the full plant's :class:`~ailc.commands.identify.fit.Identification`, its
    measured initial state ``x0`` (gamma rad, alpha - alpha_trim rad, q rad/s) and
    :class:`~ailc.plants.facts.PlantFacts` (``plant_facts``, as the identification read them), and
    ``open_loop``: the open-loop arrays of open_loop.npz (inputs u in rad, states x per plant,
    JSBSim's V_T change in m/s, ``dt`` in s)."""

    kind = "compare"
    document = "compare.md"
    summary_file = "compare.json"

    scenario: Scenario
    jsbsim: RunResult
    reduced: RunResult
    identification: Identification
    x0: tuple[float, ...]
    plant_facts: PlantFacts
    open_loop: dict[str, np.ndarray]

    # --- the two sides ----------------------------------------------------------------------
    @property
    def sides(self) -> dict[str, RunResult]:
        """Both sides by name, in the document's order (``reduced``, ``jsbsim``)."""
        return {"reduced": self.reduced, "jsbsim": self.jsbsim}

    @property
    def campaigns(self) -> dict[str, CampaignResult]:
        """Both sides' campaigns by name (:attr:`sides`' order)."""
        return {side: r.campaign for side, r in self.sides.items()}

    # --- what the command line reads --------------------------------------------------------
    @property
    def exit_code(self) -> int:
        """0 when both campaigns completed, 1 when either stopped on a diverged trial."""
        return int(self._numbers["exit_code"])

    @property
    def missed(self) -> bool:
        """Whether either side missed its learning bar (``--strict`` exits 4 then)."""
        return bool(self._numbers["missed_bar"])

    @property
    def headline(self) -> str:
        """Both campaigns' status and the claims' verdicts (reduced twin | JSBSim)."""
        return str(self._numbers["headline"])

    # --- what a notebook reads --------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """compare.json's content (read back from the folder when it was written there)."""
        if self.folder is not None and (self.folder / self.summary_file).is_file():
            return json.loads((self.folder / self.summary_file).read_text())
        figures = {f.name: f.caption for f in self._figures()}
        return json.loads(json.dumps(document_summary(self._numbers, figures)))

    def to_pandas(self):
        """One row per side (``reduced``, ``jsbsim``): the campaign's status and trials and its
        diagnosis' numbers (first/last max|z1| in rad, max|u| in rad, ...); needs pandas."""
        pd = require_pandas()
        closed = self._numbers["closed_loop"]
        rows = {}
        for side in SIDES:
            d = closed[side]
            row = {k: v for k, v in d.items() if not isinstance(v, (dict, list))}
            row.update({k: v for k, v in d["diagnosis"].items() if not isinstance(v, (dict, list))})
            rows[side] = row
        return pd.DataFrame(rows).T

    def plot(self) -> list:
        """The document's figures (open loop, its error, learning curves, trials, effort)."""
        return [f.draw() for f in self._figures()]

    @property
    def paths(self) -> dict[str, Path]:
        """The folder, its document and summary, and the two run folders; empty in memory."""
        out = super().paths
        if self.folder is not None:
            out.update({side: self.folder / side for side in SIDES})
        return out

    # --- writing ----------------------------------------------------------------------------
    def save(self, folder: str | Path) -> CompareResult:
        """Write the folder ``ailc compare`` writes into ``folder`` (new, empty, or a previous
        compare folder, replaced as a whole); the result with its folders set."""
        folder = Path(folder)  # (the folder super().save sets)
        return super().save(folder)._placed(folder)

    def _placed(self, folder: Path) -> CompareResult:
        """This result as written in ``folder`` (its run folders ``folder/<side>``)."""
        return replace(
            self,
            folder=folder,
            jsbsim=replace(self.jsbsim, folder=folder / "jsbsim"),
            reduced=replace(self.reduced, folder=folder / "reduced"),
        )

    def _write(self, staging: Path, folder: Path) -> None:
        phase("compare: writing the report")
        source = self.scenario.source or "<scenario>"
        write_json(
            staging / "identification.json",
            identification_record(source, self.identification, self.x0, self.plant_facts),
        )
        for side, result in self.sides.items():
            result._write(staging / side, folder / side)
        write_npz(staging / "open_loop.npz", self.open_loop)
        write_document(staging, self._numbers, self.campaigns, self.open_loop)

    def _marker(self) -> dict:
        return {"scenario_source": os.path.abspath(self.scenario.source or ".")}

    # --- the numbers --------------------------------------------------------------------------
    @cached_property
    def _numbers(self) -> dict[str, Any]:
        """compare.json's content but for the figures (:func:`compare_summary`), as computed."""
        scenarios = {side: r.scenario for side, r in self.sides.items()}
        return compare_summary(scenarios, self.identification, list(self.x0), self.campaigns, self.open_loop)

    def _figures(self) -> list:
        return compare_figures(self._numbers, self.campaigns, self.open_loop)


def compare(
    scenario: Scenario | str | Path,
    *,
    trials: int | None = None,
    overrides: dict[str, Any] | None = None,
    out: Out = None,
    workers: int | None = None,
    progress: bool = False,
) -> CompareResult:
    """Fly a JSBSim scenario (a :class:`Scenario`, a file, or a shipped scenario's name, with
    ``trials`` and dotted-key ``overrides``) on JSBSim and on its identified reduced twin and
    compare them: in memory (``out`` None), or into the compare folder ``out``
    (:data:`ailc.AUTO`: ``runs/compare_<scenario name>``; refused when it is a folder of something
    else, a previous compare folder replaced as a whole, nothing of it left on an interrupt).
    ``workers``: processes (default: the cores, at most 2; 1: all in this process).
    ``progress``: say what is being done on stderr."""
    with showing(progress):
        s = load(scenario, overrides=overrides)
        check_compare_scenario(s)
        s = with_trials(s, trials)
        check_workers(workers)
        folder = output_folder(out, named_folder("compare", s.name))
        if folder is None:
            return fly_compare(s, workers=workers, quiet=not progress)
        again = f"ailc compare {scenario if not isinstance(scenario, Scenario) else s.source or s.name}"
        return into(s, folder, workers=workers, quiet=not progress, again=again)


def into(
    scenario: Scenario, folder: Path, *, workers: int | None = None, quiet: bool = True, again: str = ""
) -> CompareResult:
    """The comparison of ``scenario`` into the compare folder ``folder``: everything that can fail
    before the flights checked (the plant built and trimmed) before the folder changes, the
    comparison flown (:func:`fly_compare`) and written into a staging folder, put in place as a
    whole; on an interrupt the folder stays as it was (the message names the command to run
    ``again``)."""

    flown = into_folder(
        folder,
        CompareResult.kind,
        lambda: fly_compare(scenario, workers=workers, quiet=quiet),
        scenario=scenario,
        again=again,
    )
    return flown._placed(folder)


def fly_compare(scenario: Scenario, *, workers: int | None = None, quiet: bool = True) -> CompareResult:
    """The comparison of ``scenario`` in memory (no check of its plant: the tests fly a reduced
    stand-in for JSBSim): four jobs, two at a time (the module docstring of
    :mod:`ailc.commands.compare.sides`). Raises AILCError on bad input (e.g. a trim failure)."""
    src = scenario.source or "<scenario>"
    say = phase if not quiet else (lambda text: None)
    with make_runner(workers, useful=2) as pool:
        say(f"compare: identifying {src}'s plant and flying its campaign ({scenario.trials} trials)")
        f_ident = pool.submit(identify_job, scenario.data, src)
        f_full = pool.submit(campaign_job, "jsbsim", scenario.data, src, None, quiet)
        ident, x0, facts = f_ident.result()
        twin = twins(scenario, ident, x0, facts)
        source, p = ident.twin()
        say(f"compare: reduced twin from the {source}: {p.summary()}")
        f_twin = pool.submit(campaign_job, "reduced", twin["reduced"].data, src, facts.u_range, quiet)
        full = f_full.result()
        inputs = open_loop_inputs(scenario, full)
        f_open = pool.submit(open_loop_job, scenario.data, {k: t.data for k, t in twin.items()}, src, inputs)
        open_loop = {**f_open.result(), "dt": np.array(scenario.dt)}
        reduced = f_twin.result()
    return CompareResult(
        scenario=scenario,
        jsbsim=_side(scenario.data, src, full),
        reduced=_side(twin["reduced"].data, src, reduced),
        identification=ident,
        x0=tuple(x0),
        plant_facts=facts,
        open_loop=open_loop,
    )


def _side(data: dict, source: str, campaign: CampaignResult) -> RunResult:
    """One side as the run folder it writes: the scenario its job flew (its file the normalised
    mapping ``data``), the campaign and its run report's diagnosis."""
    s = side_scenario(data, source)
    return RunResult(
        scenario=s,
        campaign=campaign,
        diagnosis=judge_run(campaign, s),
        text=yaml.safe_dump(data, sort_keys=False).encode(),
    )
