"""``ailc baselines SCENARIO --sweep SWEEP``: every controller over the same cases of a sweep.

The sweep's cases are flown around ``SCENARIO`` (the sweep's ``base`` replaced by it; the
sweep's ``trials``, then ``--trials``, as in ``ailc sweep``), once per controller: the sweep with
``controller.type`` as its first grid axis (:func:`baseline_sweep_spec`), so that each
controller flies with its default design drawn from the nominal plant (:mod:`ailc.batch.controllers`)
and each case's dispersed values and seeds are the same for every controller (common random
numbers: a Monte Carlo draw depends on its sample and key alone, never on the grid point). The
cases run on the one sweep driver (:func:`ailc.batch.sweep.run_sweep`, any runner); the summary
gives per controller the pass rate with its one-sided 95% Clopper-Pearson bound
(:func:`ailc.batch.sweep.summary`) and per baseline the cases where the scenario's own controller
wins, loses or ties on the last trial's rms z1 (:func:`outcome`). Units: rad, m/s.
"""

from __future__ import annotations

import copy
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ailc.batch.case import ROW_COLUMNS
from ailc.batch.cases import Case, SweepSpec, parse_sweep
from ailc.batch.controllers import TYPE_KEY
from ailc.batch.sweep import CASES, SweepOutcome, run_sweep, summary, write_records
from ailc.core.errors import ScenarioError
from ailc.core.fileio import write_csv, write_json, write_text
from ailc.core.registry import plant_simulators
from ailc.core.version import provenance
from ailc.flying.results import finite_json
from ailc.scenario.file import Scenario

__all__ = [
    "OUTPUTS",
    "BaselineSweep",
    "baseline_sweep_spec",
    "outcome",
    "fly_baseline_sweep",
    "build_summary",
    "sweep_summary",
    "write_cases",
    "write_baseline_sweep",
]

#: what the folder holds besides ``cases/``
OUTPUTS = ("baselines_sweep.md", "baselines_sweep.json", "baselines_sweep.csv")


@dataclass
class BaselineSweep:
    """The sweep as given (``sweep``), the one flown (``spec``: ``controller.type`` its first
    grid axis) and the controllers, the scenario's own first."""

    sweep: SweepSpec
    spec: SweepSpec
    kinds: list[str]

    @property
    def keys(self) -> list[str]:
        """The sweep's own varied keys (without the controller's type)."""
        return self.sweep.keys


def baseline_sweep_spec(
    sweep: SweepSpec, scenario: Scenario, kinds: list[str], trials: int | None
) -> BaselineSweep:
    """The sweep ``sweep`` flown by every controller of ``kinds`` around ``scenario`` (module
    docstring); a ScenarioError naming the sweep file and key when it cannot be (it varies
    ``controller.type`` already, or is a Saltelli design, whose cases hold no grid)."""
    if TYPE_KEY in sweep.keys:
        where = f"grid.{TYPE_KEY}" if TYPE_KEY in sweep.grid else f"monte_carlo.keys.{TYPE_KEY}"
        raise ScenarioError(
            where,
            "ailc baselines --sweep varies the controller itself (--controllers picks them); remove this key",
            sweep.source,
        )
    if sweep.sensitivity:
        raise ScenarioError(
            "sensitivity",
            "a Saltelli design is not flown by ailc baselines --sweep (its "
            "cases are for Sobol' indices); remove the key to fly its Monte Carlo",
            sweep.source,
        )
    raw = copy.deepcopy(sweep.raw)
    raw["base"] = os.path.abspath(scenario.source or ".")
    raw["grid"] = {TYPE_KEY: list(kinds), **raw.get("grid", {})}
    source = sweep.source
    spec = parse_sweep(raw, source, Path(source).resolve().parent, trials)
    spec.text = yaml.safe_dump(raw, sort_keys=False)
    return BaselineSweep(sweep, spec, list(kinds))


def _lost(row: dict) -> bool:
    return bool(row["error"]) or bool(row["diverged"]) or not _finite(row["rms_last"])


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v)


def outcome(own: dict, other: dict) -> str:
    """ "win", "loss" or "tie" of the own controller's row ``own`` against a baseline's ``other``
    on one case: a campaign that diverged (or raised) loses to one that did not; two that did
    tie; else the smaller last-trial rms z1 wins (equal: a tie)."""
    a, b = _lost(own), _lost(other)
    if a or b:
        return "tie" if a and b else "loss" if a else "win"
    x, y = float(own["rms_last"]), float(other["rms_last"])
    return "win" if x < y else "loss" if x > y else "tie"


def _by_controller(bs: BaselineSweep, result: SweepOutcome) -> dict[str, list[dict]]:
    """Each controller's rows in the sweep's case order, each with its case id in the sweep as
    given (``case``) and in the flown one (``flown_case``)."""
    n = len(result.rows) // len(bs.kinds)
    out = {}
    for j, kind in enumerate(bs.kinds):
        rows = []
        for i, r in enumerate(result.rows[j * n : (j + 1) * n]):
            assert r[TYPE_KEY] == kind, (r["case"], kind)  # (the type is the first, slowest axis)
            rows.append({**r, "case": f"c{i + 1:04d}", "flown_case": r["case"]})
        out[kind] = rows
    return out


def build_summary(bs: BaselineSweep, cases: list[Case], result: SweepOutcome) -> tuple[dict, dict]:
    """Every number of the comparison (baselines_sweep.json): per controller its sweep summary
    (pass rate and bound), the section it flew, and per baseline the own controller's wins,
    losses and ties; and each controller's rows (:func:`_by_controller`)."""
    rows = _by_controller(bs, result)
    own = bs.kinds[0]
    per = {k: summary(SweepOutcome(bs.spec, result.columns, rows[k], result.engine)) for k in bs.kinds}
    compare = {}
    for k in bs.kinds[1:]:
        sides: dict[str, list[str]] = {"win": [], "loss": [], "tie": []}
        for a, b in zip(rows[own], rows[k]):
            sides[outcome(a, b)].append(a["case"])
        compare[k] = {"wins": sides["win"], "losses": sides["loss"], "ties": sides["tie"]}
    base, crit = bs.spec.base, bs.spec.criteria
    s: dict[str, Any] = {  # (baselines_sweep.json: JSON values of several kinds)
        "tool": "ailc",
        "kind": "baselines_sweep",
        "scenario": {
            "name": base.name,
            "source": base.source,
            "T": base.T,
            "dt": base.dt,
            "trials": base.trials,
            "plant": base.plant_type,
        },
        "sweep": {
            "name": bs.sweep.name,
            "source": bs.sweep.source,
            "base": bs.sweep.base.source,
            "description": bs.sweep.description.strip(),
            "grid": bs.sweep.grid,
            "monte_carlo": {
                "samples": bs.sweep.samples,
                "seed": bs.sweep.seed,
                "keys": {k: d.text() for k, d in bs.sweep.draws.items()},
            },
            "cases": len(rows[own]),
            "pass": bs.spec.criteria.text(),
            "pass_is_ratio": crit.bar or crit.rms_ratio is not None or crit.max_ratio is not None,
        },
        "own": own,
        "controllers": bs.kinds,
        "keys": bs.keys,
        "designs": {
            k: next(c.scenario.raw["controller"] for c in cases if c.values[TYPE_KEY] == k) for k in bs.kinds
        },
        "controllers_summary": per,
        "comparisons": compare,
        "rules": {
            "design": "each baseline's default design drawn once from the base scenario's plant "
            "(ailc baselines' rule), flown unchanged over every case",
            "controller_keys": "apply only to the controllers that take the scenario's own section "
            "(its own type, ailc_no_learning); the model-based baselines fly their default design "
            "(the value stays in their rows)",
            "win": f"{own}'s last-trial rms z1 below the baseline's; a campaign that diverged or "
            "raised loses to one that did not, two such tie",
        },
        "engine": result.engine,
        "timing": result.timing,
    }
    s["headline"] = (
        "; ".join(f"{k}: {per[k]['passed']}/{per[k]['cases']} pass" for k in bs.kinds)
        + "; "
        + "; ".join(
            f"{own} vs {k}: {len(c['wins'])} wins, {len(c['losses'])} losses" for k, c in compare.items()
        )
    )
    s["exit_code"] = 0
    s["missed_bar"] = per[own]["passed"] < per[own]["cases"]
    return s, rows


def _cell(v):
    return "" if v is None else v


def fly_baseline_sweep(
    bs: BaselineSweep, cases: list[Case], out: Path | None, runner, progress=None
) -> SweepOutcome:
    """Fly every case of every controller (:func:`~ailc.batch.sweep.run_sweep`) into ``out``: each
    case's scenario in ``cases/``, its row there when it finishes (``out`` None: in memory); every
    case's row."""
    if out is not None:
        for c in cases:
            write_text(out / CASES / f"{c.id}.yaml", yaml.safe_dump(c.scenario.data, sort_keys=False))
    return run_sweep(bs.spec, cases, out, runner, progress)


def sweep_summary(bs: BaselineSweep, cases: list[Case], result: SweepOutcome) -> tuple[dict, dict]:
    """baselines_sweep.json's content (:func:`build_summary` with the provenance and the figure's
    name and caption, every non-finite number as null) and each controller's rows."""
    # deferred (start-up): matplotlib, when the report is written
    from ailc.commands.baselines.sweep_report import baseline_sweep_figures

    s, rows = build_summary(bs, cases, result)
    s["provenance"] = provenance(plant_simulators([bs.spec.base.plant_type]), dated=False)
    s["figures"] = {f.name: f.caption for f in baseline_sweep_figures(s, rows)}
    return finite_json(s), rows


def write_cases(out: Path, cases: list[Case], result: SweepOutcome) -> None:
    """Each case's scenario and row into ``out/cases/`` as :func:`fly_baseline_sweep` leaves them
    (for a result written again elsewhere): a row as the sweep driver records it, the columns in
    its order, a case that raised without the requirements' columns."""
    for c in cases:
        write_text(out / CASES / f"{c.id}.yaml", yaml.safe_dump(c.scenario.data, sort_keys=False))
    write_records(out, result)


def write_baseline_sweep(
    out: Path, bs: BaselineSweep, result: SweepOutcome, s: dict, rows: dict, folder_name: str
) -> None:
    """Write the figure, baselines_sweep.csv, .json (``s``: :func:`sweep_summary`'s) and .md into
    ``out`` (``folder_name``: the folder the document's re-run commands name)."""
    # deferred (start-up): matplotlib, when the report is written
    from ailc.commands.baselines.sweep_report import render_baseline_sweep, write_baseline_sweep_figures

    write_baseline_sweep_figures(out, s, rows)
    extra = [c for c in result.columns if c not in ("case", TYPE_KEY, *bs.keys, *ROW_COLUMNS)]
    cols = ["case", "controller", *bs.keys, *ROW_COLUMNS, *extra, "flown_case"]
    table = [[r["case"], k, *(_cell(r[c]) for c in cols[2:])] for k in bs.kinds for r in rows[k]]
    write_csv(out / "baselines_sweep.csv", cols, table)
    write_json(out / "baselines_sweep.json", s)
    write_text(out / "baselines_sweep.md", render_baseline_sweep(s, rows, folder_name))
