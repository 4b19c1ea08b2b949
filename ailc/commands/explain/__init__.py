"""``ailc explain``: the cause of a run's failing trial, found by flying it again with one suspect
removed at a time (the machinery: :mod:`ailc.commands.explain.reflights`; the report:
:mod:`.report`), of a run folder or of a campaign in memory.

    import ailc
    r = ailc.run("paper", trials=3)         # trial 2 diverges
    e = ailc.explain(r)                     # in memory: an ExplainResult, nothing written
    e.finding.verdict, e.headline           # the cause finding and the line
    e.to_pandas()                           # every experiment's outcome
    ailc.explain("runs/paper", out=ailc.AUTO)  # ailc explain runs/paper (runs/explain_paper)

(The package's ``explain`` is the function; the machinery is the module
``ailc.commands.explain.reflights``, imported by that full name.)
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from ailc.batch.runner import make_runner
from ailc.commands.explain.reflights import Explanation
from ailc.commands.explain.reflights import explain as find_cause
from ailc.commands.explain.report import explain_json, headline, write_explain_report
from ailc.commands.inputs import Out, check_workers, named_folder, output_folder
from ailc.commands.result import CommandResult, into_folder
from ailc.core.errors import AILCError
from ailc.core.findings import Finding
from ailc.core.progress import showing
from ailc.core.version import host
from ailc.flying.results import CampaignResult, require_pandas
from ailc.flying.sameness import Sameness, sameness
from ailc.flying.store import hold_folder, load_run_scenario, read_marker, read_run_folder
from ailc.judging.verdicts import diagnose
from ailc.scenario.file import Scenario

__all__ = ["explain", "ExplainResult", "Flown"]

#: the re-flights worth a process each, at most (the suspects of one trial)
USEFUL_WORKERS = 12


class Flown(Protocol):
    """What :func:`explain` reads of a :class:`~ailc.commands.run.RunResult` (``ailc.run``'s, or
    ``ailc.open_run``'s): its scenario, its campaign and its folder (None: in memory)."""

    scenario: Scenario
    campaign: CampaignResult
    folder: Path | None


@dataclass(frozen=True, repr=False, kw_only=True)
class ExplainResult(CommandResult):
    """The cause of a run's failing trial: the :class:`~ailc.commands.explain.reflights.Explanation`
    (the trial, what failed, every experiment's outcome, the cause finding, the trials flown
    again) and the run's identity: ``run``, its folder as named (None: a campaign in memory), and
    ``scenario``, its scenario's name."""

    kind = "explain"
    document = "explain.md"
    summary_file = "explain.json"

    explanation: Explanation
    run: str | None
    scenario: str

    @property
    def finding(self) -> Finding:
        """The cause finding (verdict yes, undetermined or n/a; :data:`~.explain.CAUSE`)."""
        return self.explanation.finding

    @property
    def trial(self) -> int | None:
        """The trial explained (None: nothing failed)."""
        return self.explanation.k

    @property
    def headline(self) -> str:
        return headline(self.explanation)

    def summary(self) -> dict[str, Any]:
        """explain.json's content (read back from the folder when it was written there)."""
        if self.folder is not None and (self.folder / self.summary_file).is_file():
            return json.loads((self.folder / self.summary_file).read_text())
        return json.loads(json.dumps(explain_json(self.explanation, self.run, self.scenario)))

    def to_pandas(self):
        """Every experiment's outcome (the report's tables): what it removes, its rank, how it was
        flown (from the learned state or from the start: a deletion's name appears once each), how
        the trial came out, whether it saves it (None: not flown); indexed by experiment; needs
        pandas."""
        rows = [
            {
                "experiment": o.name,
                "removes": o.removes,
                "broad": o.broad,
                "flown": o.flown,
                "words": o.words,
                "saves": o.saves,
            }
            for o in self.explanation.outcomes
        ]
        columns = ["experiment", "removes", "broad", "flown", "words", "saves"]
        return require_pandas().DataFrame(rows, columns=columns).set_index("experiment")

    def _write(self, staging: Path, folder: Path) -> None:
        write_explain_report(self.explanation, staging, self.run, self.scenario)

    def _marker(self) -> dict:
        return {"run": str(Path(self.run).resolve())} if self.run is not None else {}


def _flown_on(folder: Path | None) -> Sameness:
    """How a re-flight compares with the campaign of the run folder ``folder`` (None: a campaign
    flown here in memory, bit for bit): as :func:`~ailc.flying.sameness.sameness` says for the
    hosts its run.json records (``host``, ``resumed_on``: what decides its last bits)."""
    if folder is None:
        return sameness(host())
    try:
        marker = read_marker(folder) or {}
    except AILCError:
        marker = {}
    found, resumed = marker.get("host"), marker.get("resumed_on")
    return sameness(
        found if isinstance(found, dict) else None, resumed_on=resumed if isinstance(resumed, list) else ()
    )


def _read(run_dir: Path) -> tuple[Scenario, CampaignResult]:
    """The scenario and the result of the finished run folder ``run_dir``, read holding its lock."""
    lock = hold_folder(run_dir, "run")
    try:
        read = read_run_folder(run_dir)  # (the one checked reader of a run folder)
        return load_run_scenario(run_dir), read.campaign
    finally:
        lock.release()


def _said(done: int, total: int) -> None:
    sys.stderr.write(f"explain: re-flight {done}/{total}\n")


def explain(
    run: str | Path | Flown,
    *,
    trial: int | None = None,
    workers: int | None = None,
    dask: str | None = None,
    out: Out = None,
    progress: bool = False,
) -> ExplainResult:
    """The cause of the failing trial of ``run`` (a finished run folder, or a
    :class:`~ailc.commands.run.RunResult`: its campaign, in memory, whether or not it has a
    folder): the diverged trial, else the last when the run missed its learning bar (``trial``:
    that trial instead), flown again from its learned start state once as it was and once with
    each suspect removed (a deletion from the scenario flown from the start too), every
    re-flight a job on ``workers`` local processes (default: the cores) or on Dask (``dask``).
    The re-flight as it was is compared with the recorded trial as
    :func:`ailc.flying.sameness.sameness` says for the host the run folder records (bit for bit
    on the same host and versions). In memory (``out`` None), or into the folder ``out``
    (:data:`ailc.AUTO`: ``runs/explain_<run folder name>``, ``runs/explain_<scenario name>`` for a
    campaign in memory) with explain.json and explain.md; the run folder is left as it was.
    ``progress``: say each re-flight on stderr."""
    check_workers(workers)
    if trial is not None and (isinstance(trial, bool) or not isinstance(trial, int) or trial < 1):
        raise AILCError(f"--trial: a trial number >= 1, got {trial}")
    where: str | None
    if isinstance(run, (str, os.PathLike)):
        run_dir = Path(run)
        scenario, campaign = _read(run_dir)
        where, again = str(run_dir), f"ailc explain {run}"
        flown_on = _flown_on(run_dir)
    elif hasattr(run, "campaign") and hasattr(run, "scenario"):
        scenario, campaign = run.scenario, run.campaign
        run_folder = getattr(run, "folder", None)
        where = None if run_folder is None else str(run_folder)
        again = "" if run_folder is None else f"ailc explain {run_folder}"
        flown_on = _flown_on(None if run_folder is None else Path(run_folder))
    else:
        raise AILCError(f"ailc explain: a run folder or a RunResult, got {type(run).__name__}")
    default = named_folder("explain", Path(where).resolve().name if where is not None else scenario.name)
    folder = output_folder(out, default)

    def work() -> ExplainResult:
        with make_runner(workers, useful=USEFUL_WORKERS, dask=dask) as runner:
            found = find_cause(
                scenario,
                campaign,
                diagnose(campaign, scenario),
                runner,
                k=trial,
                progress=_said if progress else None,
                how=flown_on,
            )
        return ExplainResult(explanation=found, run=where, scenario=scenario.name)

    with showing(progress):
        if folder is None:
            return work()
        marker = {"run": str(Path(where).resolve())} if where is not None else {}
        return into_folder(folder, "explain", work, marker=marker, again=again)
