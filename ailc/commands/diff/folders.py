"""``ailc diff A B``: two run folders (or two sweep folders) side by side.

For run folders: both folders' provenance (ailc, JSBSim, numba, numpy, Python, the date; "not
recorded" for a folder written before it was), the learning curves overlaid, the per-trial
numbers of the trials both flew (how many rows are identical, the largest relative difference of
each column, trial 1's and the last common trial's values) and the verdicts that changed (the
diagnosis' findings by key, and the learning bar). For sweep folders: the cases both hold, the
learning ratio of each against each, and the cases whose pass or divergence changed. Every
number from the folders' own files (``summary.json``, ``trials.csv``, ``sweep.json``); nothing
is flown. Units as in the folders: rad, rad/s, s.
"""

from __future__ import annotations

import math
from pathlib import Path

from ailc.core.errors import AILCError
from ailc.core.fileio import read_record
from ailc.flying.results import CampaignResult, finite_json
from ailc.flying.store import read_marker, read_run_folder

__all__ = ["folder_kind", "diff_folders", "KINDS", "RUN_COLUMNS"]

#: the folder kinds that can be compared (the ``kind`` of their run.json)
KINDS = ("run", "sweep")
#: the per-trial columns compared first (then every other numeric column both have)
RUN_COLUMNS = ("max_abs_z1", "rms_z1", "max_abs_u", "norm_u")


def folder_kind(folder: Path) -> str:
    """``run`` or ``sweep``: the kind a folder's marker says; an AILCError for anything else."""
    marker = read_marker(Path(folder))
    if not Path(folder).is_dir():
        raise AILCError(f"{folder}: no such folder")
    if marker is None or marker.get("kind") not in KINDS:
        raise AILCError(
            f"{folder}: not a run or sweep folder of ailc (its run.json says "
            f"{(marker or {}).get('kind', 'nothing')})"
        )
    return marker["kind"]


def _sweep_json(folder: Path) -> dict:
    """sweep.json of sweep folder ``folder``, checked: a mapping whose ``rows`` are mappings,
    each naming its ``case`` (a one-line AILCError naming the file otherwise)."""
    path = folder / "sweep.json"
    redo = "run the sweep again into a new folder"
    if not path.exists() and not path.is_symlink():
        raise AILCError(f"{path}: missing (the folder is not finished: run it to the end, or resume it)")
    sweep = read_record(path, "sweep result", {"rows": list}, redo, optional={"summary": dict})
    if not all(isinstance(r, dict) and isinstance(r.get("case"), str) for r in sweep["rows"]):
        raise AILCError(f"{path}: damaged (a row that is not a mapping naming its case); {redo}")
    return sweep


def _summary_of(folder: Path) -> dict | None:
    """The summary.json of a run folder a sweep kept, checked (None when it cannot be read)."""
    try:
        return read_run_folder(folder).summary
    except AILCError:
        return None


def _relative(a: float, b: float) -> float:
    """|b - a| / max(|a|, |b|) (0 when equal, NaN for a NaN)."""
    if a == b:
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.nan if (math.isnan(a) or math.isnan(b)) else math.inf
    return abs(b - a) / max(abs(a), abs(b))


def _verdicts(da: dict, db: dict) -> list[dict]:
    """The findings (by key) whose verdict differs, and the learning bar if it does."""
    fa = {f["key"]: f for f in da.get("findings", [])}
    fb = {f["key"]: f for f in db.get("findings", [])}

    def verdict(f, k):
        return f[k]["verdict"] if k in f else "absent"

    out = [
        {
            "key": k,
            "a": verdict(fa, k),
            "b": verdict(fb, k),
            "text_a": fa.get(k, {}).get("text", ""),
            "text_b": fb.get(k, {}).get("text", ""),
        }
        for k in sorted(set(fa) | set(fb))
        if verdict(fa, k) != verdict(fb, k)
    ]
    if da.get("bar_met") != db.get("bar_met"):
        out.append(
            {
                "key": "learning bar",
                "a": "met" if da.get("bar_met") else "not met",
                "b": "met" if db.get("bar_met") else "not met",
                "text_a": da.get("bar", ""),
                "text_b": db.get("bar", ""),
            }
        )
    return out


def _run_diff(a: Path, b: Path) -> tuple[dict, dict[str, CampaignResult]]:
    fa, fb = read_run_folder(a), read_run_folder(b)  # (the one checked reader of a run folder)
    sa, sb, ra, rb = fa.summary, fb.summary, fa.campaign, fb.campaign
    n = min(ra.trials_run, rb.trials_run)
    numeric = [c for c in ra.columns if c in rb.columns and c not in ("trial", "reason")]
    columns = [c for c in RUN_COLUMNS if c in numeric] + [c for c in numeric if c not in RUN_COLUMNS]
    identical = sum(1 for i in range(n) if all(_same(ra.rows[i][c], rb.rows[i][c]) for c in numeric))
    per_column = []
    for c in columns:
        rel = [_relative(float(ra.rows[i][c]), float(rb.rows[i][c])) for i in range(n)]
        worst = max(range(n), key=lambda i: -1.0 if math.isnan(rel[i]) else rel[i], default=None)
        first = (ra.rows[0], rb.rows[0]) if n else ({}, {})
        last = (ra.rows[n - 1], rb.rows[n - 1]) if n else ({}, {})
        per_column.append(
            {
                "column": c,
                "first_a": first[0].get(c),
                "first_b": first[1].get(c),
                "last_a": last[0].get(c),
                "last_b": last[1].get(c),
                "largest_relative": rel[worst] if worst is not None else None,
                "at_trial": worst + 1 if worst is not None and rel[worst] != 0 else None,
            }
        )
    summary = {
        "kind": "run",
        "a": str(a),
        "b": str(b),
        "names": {"a": ra.scenario_name, "b": rb.scenario_name},
        "provenance": {"a": sa.get("provenance"), "b": sb.get("provenance")},
        "status": {"a": ra.status, "b": rb.status},
        "trials": {"a": ra.trials_run, "b": rb.trials_run},
        "common_trials": n,
        "identical_rows": identical,
        "columns": per_column,
        "verdicts_changed": _verdicts(sa.get("diagnosis", {}), sb.get("diagnosis", {})),
        "headlines": {
            "a": sa.get("diagnosis", {}).get("headline", ""),
            "b": sb.get("diagnosis", {}).get("headline", ""),
        },
    }
    return summary, {"a": ra, "b": rb}


def _same(x, y) -> bool:
    return x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y))


def _sweep_diff(a: Path, b: Path) -> tuple[dict, dict]:
    sa, sb = _sweep_json(a), _sweep_json(b)
    rows_a, rows_b = {r["case"]: r for r in sa["rows"]}, {r["case"]: r for r in sb["rows"]}
    common = [c for c in rows_a if c in rows_b]
    cases = [
        {
            "case": c,
            "ratio_a": rows_a[c].get("rms_ratio"),
            "ratio_b": rows_b[c].get("rms_ratio"),
            "pass_a": rows_a[c].get("pass"),
            "pass_b": rows_b[c].get("pass"),
            "diverged_a": rows_a[c].get("diverged"),
            "diverged_b": rows_b[c].get("diverged"),
        }
        for c in common
    ]
    changed = [r for r in cases if r["pass_a"] != r["pass_b"] or r["diverged_a"] != r["diverged_b"]]
    summary = {
        "kind": "sweep",
        "a": str(a),
        "b": str(b),
        "names": {"a": sa.get("name"), "b": sb.get("name")},
        "provenance": {
            "a": sa.get("provenance") or _kept_provenance(a),
            "b": sb.get("provenance") or _kept_provenance(b),
        },
        "cases": {"a": len(rows_a), "b": len(rows_b)},
        "common_cases": len(common),
        "identical_rows": sum(1 for c in common if rows_a[c] == rows_b[c]),
        "passed": {"a": sa.get("summary", {}).get("passed"), "b": sb.get("summary", {}).get("passed")},
        "verdicts_changed": changed,
        "per_case": cases,
    }
    return summary, {}


def _kept_provenance(folder: Path) -> dict | None:
    """A sweep's provenance from the run folder of a case it kept (sweep.json of this version has none)."""
    for p in sorted((folder / "runs").glob("*/summary.json")):
        found = (_summary_of(p.parent) or {}).get("provenance")
        if isinstance(found, dict) and found:
            return found
    return None


def diff_folders(a: Path, b: Path) -> tuple[dict, dict[str, CampaignResult]]:
    """The comparison of folders ``a`` and ``b`` (both run folders or both sweep folders): its
    summary (diff.json's content) and, for run folders, both results."""
    ka, kb = folder_kind(a), folder_kind(b)
    if ka != kb:
        raise AILCError(f"{a} is a {ka} folder and {b} a {kb} folder: ailc diff compares two of a kind")
    summary, results = (_run_diff if ka == "run" else _sweep_diff)(Path(a), Path(b))
    return finite_json(summary), results
