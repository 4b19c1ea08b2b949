"""Is it the paper or the sampling? Fly each configuration sampled at 1 kHz, at 10 kHz and in
continuous time (``time.mode: continuous``, :mod:`ailc.flying.continuous`), and attribute each verdict.

    python benchmarks/continuous_table.py [--trials N] [--continuous-trials N] [--dt DT ...] [--json F]

Rows: the paper preset as printed, the same with the Lyapunov P-law sign, and each ablation of
paper_tuned as benchmarks/ablation.py defines it (its "sampled at 10 kHz" row is the 10 kHz
column here). Columns per mode: trials survived (trials that ended without crossing a
divergence bound), max|z1| of the last of them, and the largest |u| over them. The continuous
loop's trace is on a 1 ms grid (its largest |u| is the largest on that grid). ``--dt`` adds
sampled columns at further periods (to find the period below which a sampled row survives).
Two processes; the continuous campaigns dominate (about 0.5 s per trial of paper_tuned).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))

C = "controller"


def configurations() -> dict:
    """name -> (scenario file stem, overrides, drops) of every row."""
    from ablation import paper_variants

    from ailc.scenario.file import load_scenario

    base = load_scenario(REPO / "scenarios" / "paper_tuned.yaml")
    rows = {
        "paper (as printed)": ("paper", {}, ()),
        "paper, Lyapunov P sign": ("paper", {f"{C}.p_law_sign": "lyapunov"}, ()),
    }
    for name, s in paper_variants(base).items():
        if name == "sampled at 10 kHz":
            continue
        rows[name] = ("paper_tuned", _diff(base.raw, s.raw), _dropped(base.raw, s.raw))
    return rows


def _diff(a: dict, b: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in b.items():
        if isinstance(v, dict) and isinstance(a.get(k), dict):
            out.update(_diff(a[k], v, f"{prefix}{k}."))
        elif a.get(k) != v:
            out[f"{prefix}{k}"] = v
    return out


def _dropped(a: dict, b: dict, prefix: str = "") -> tuple:
    out = []
    for k, v in a.items():
        if k not in b:
            out.append(f"{prefix}{k}")
        elif isinstance(v, dict) and isinstance(b[k], dict):
            out += _dropped(v, b[k], f"{prefix}{k}.")
    return tuple(out)


def fly(job: tuple) -> dict:
    """One campaign: (row, column, stem, overrides, drops) -> its numbers."""
    row, column, stem, overrides, drops = job
    from ailc.flying.campaign import run_campaign
    from ailc.judging.verdicts import diagnose
    from ailc.scenario.file import load_scenario

    s = load_scenario(REPO / "scenarios" / f"{stem}.yaml").with_overrides(overrides, drop=drops)
    t0 = time.perf_counter()
    res = run_campaign(s)
    d = diagnose(res, s)
    ok = [r for r in res.rows if not r["diverged"]]
    last = res.rows[-1]
    return {
        "row": row,
        "column": column,
        "survived": len(ok),
        "planned": s.trials,
        "last_max_abs_z1": ok[-1]["max_abs_z1"] if ok else math.nan,
        "largest_u": max(r["max_abs_u"] for r in ok) if ok else math.nan,
        "stopped": f"trial {last['trial']} at t = {last['stop_time']:.4g} s: {last['reason']}"
        if last["diverged"]
        else "",
        "wall_s": time.perf_counter() - t0,
        "u_growth": d.numbers.get("u_growth", math.nan),
        "z1_ratio": d.numbers.get("z1_ratio", math.nan),
        "bar_met": bool(d.bar_met),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=400, help="trials of the sampled campaigns")
    ap.add_argument("--continuous-trials", type=int, default=400, help="trials of the continuous ones")
    ap.add_argument("--dt", type=float, nargs="*", default=[], help="further sampled periods, s")
    ap.add_argument("--rows", nargs="*", help="only these rows (names as printed)")
    ap.add_argument("--json", type=Path, help="write every number here")
    args = ap.parse_args()
    columns = {
        "1 kHz": {"time.dt": 1e-3},
        "10 kHz": {"time.dt": 1e-4},
        **{f"{1 / dt:g} Hz": {"time.dt": dt} for dt in args.dt},
        "continuous": {"time.dt": 1e-3, "time.mode": "continuous"},
    }
    if args.dt:
        columns = {k: v for k, v in columns.items() if k not in ("1 kHz", "10 kHz", "continuous")}
    jobs = []
    for row, (stem, ov, drops) in configurations().items():
        if args.rows and row not in args.rows:
            continue
        for col, extra in columns.items():
            trials = args.continuous_trials if col == "continuous" else args.trials
            jobs.append((row, col, stem, {**ov, **extra, "trials": trials}, drops))
    jobs.sort(key=lambda j: j[1] != "continuous")  # the long ones first
    with ProcessPoolExecutor(2) as pool:
        out = list(pool.map(fly, jobs))
    for r in out:
        print(
            f"{r['row']:34s} {r['column']:>10s} {r['survived']:4d}/{r['planned']:<4d} "
            f"{r['last_max_abs_z1']:10.4g} {r['largest_u']:10.4g} {r['wall_s']:8.1f} s "
            f"u growth {r['u_growth']:6.3f} bar {'met' if r['bar_met'] else 'not met':7s} "
            f"{r['stopped'][:90]}",
            flush=True,
        )
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
