"""report.html: its size and its write time (issue 34: a 1,000-case sweep's page under 10 MB,
written in under 2 s).

    python benchmarks/html_report.py [--cases 1000] [--run]

Builds a synthetic sweep folder of ``--cases`` cases (three Monte Carlo keys, every outcome: pass,
fail, diverged, error; a Sobol' summary; no run kept), as ``ailc sweep`` lays it out, and times
:func:`ailc.reports.html.write_html` on it: the first call in a fresh process (imports included)
and the median of five more. With ``--run`` it also flies ``paper_tuned`` (400 trials, three kept
traces of 6283 samples) into a run folder and times its page likewise.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

KEYS = ("plant.params.M_delta", "plant.params.Lbar_a", "plant.params.M_q")
COLUMNS = ["case", *KEYS, "trials_run", "rms_first", "rms_last", "rms_ratio", "max_first", "max_last"]
COLUMNS += ["max_ratio", "max_abs_u", "diverged", "reason", "bar_met", "pass", "error"]


def _row(i: int, rng) -> dict:
    md, la, mq = rng.uniform(1.0, 2.72), rng.uniform(0.5, 1.48), rng.uniform(-0.2, 0.0)
    ratio = float(0.05 / la * md**0.3 * rng.lognormal(0, 0.3))
    diverged = int(rng.random() < 0.03)
    error = "plant: trim failed" if rng.random() < 0.01 else ""
    first = float(rng.uniform(0.4, 0.5))
    return {
        "case": f"c{i:04d}",
        KEYS[0]: md,
        KEYS[1]: la,
        KEYS[2]: mq,
        "trials_run": 150 if not diverged else int(rng.integers(1, 150)),
        "rms_first": 0.8 * first,
        "rms_last": 0.8 * first * ratio,
        "rms_ratio": math.nan if error else ratio,
        "max_first": first,
        "max_last": first * ratio * 1.05,
        "max_ratio": ratio * 1.05,
        "max_abs_u": float(rng.uniform(300, 3000)),
        "diverged": diverged,
        "reason": "|u| passed 1e6" if diverged else "",
        "bar_met": int(ratio < 0.05),
        "pass": int(ratio <= 0.1 and not diverged and not error),
        "error": error,
    }


def synthetic_sweep(folder: Path, cases: int) -> Path:
    """A sweep folder of ``cases`` synthetic cases (module docstring)."""
    from ailc.flying.results import finite_json
    from ailc.flying.store import write_marker

    rng = np.random.default_rng(1)
    folder.mkdir(parents=True)
    write_marker(folder, "sweep", source="bench.yaml")
    rows = [_row(i + 1, rng) for i in range(cases)]
    passed = sum(r["pass"] for r in rows)
    summary = {
        "cases": cases,
        "passed": passed,
        "errors": sum(bool(r["error"]) for r in rows),
        "diverged": sum(r["diverged"] for r in rows),
        "failed_to_pass": cases - passed,
        "pass_rate": passed / cases,
        "pass_rate_lower_95": passed / cases - 0.02,
    }
    sweep = {
        "tool": "ailc",
        "kind": "sweep",
        "name": "bench",
        "source": "bench.yaml",
        "engine": "local pool (2 processes)",
        "grid": {},
        "monte_carlo": {"keys": {k: "uniform" for k in KEYS}, "samples": cases, "seed": 1},
        "pass": "nothing diverged, last rms z1 <= 0.1 x trial 1's",
        "columns": COLUMNS,
        "rows": rows,
        "summary": summary,
        "timing": {"wall_s": 600.0, "cases_this_run": cases},
        "trials": 150,
    }
    (folder / "sweep.json").write_text(json.dumps(finite_json(sweep), indent=2, sort_keys=True))
    indices = {k: {"first": 0.3, "first_conf95": 0.05, "total": 0.4, "total_conf95": 0.06} for k in KEYS}
    sobol = {"keys": list(KEYS), "outcomes": [{"outcome": "learning ratio", "keys": indices}]}
    (folder / "sobol.json").write_text(json.dumps(sobol))
    (folder / "sweep.md").write_text("# Sweep: bench\n")
    return folder


def timed(folder: Path) -> tuple[float, float, int]:
    """(first call's seconds, median of five more, the page's bytes)."""
    from ailc.reports.html import write_html

    t = time.perf_counter()
    path = write_html(folder)
    first = time.perf_counter() - t
    again = []
    for _ in range(5):
        t = time.perf_counter()
        write_html(folder)
        again.append(time.perf_counter() - t)
    return first, statistics.median(again), path.stat().st_size


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--run", action="store_true", help="also a 400-trial paper_tuned run folder")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = synthetic_sweep(Path(tmp) / "sweep", args.cases)
        first, warm, size = timed(folder)
        print(
            f"sweep of {args.cases} cases: report.html {size / 1e6:.2f} MB; written in {first:.2f} s "
            f"(first, imports included), {warm:.3f} s (median of 5 more)"
        )
        if args.run:
            import ailc

            run = ailc.run("paper_tuned", overrides={"traces.keep": [1, 200, 400]}, out=Path(tmp) / "run")
            first, warm, size = timed(run.folder)
            print(
                f"run of {run.campaign.trials_run} trials: report.html {size / 1e6:.2f} MB; written in "
                f"{first:.2f} s (first), {warm:.3f} s (median of 5 more)"
            )


if __name__ == "__main__":
    main()
