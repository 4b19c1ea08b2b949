"""Sweep throughput, measured in one run (the machine is shared: compare ratios).

    python benchmarks/sweep.py [--jsbsim] [--no-dask]

For one set of cases (a 3 x 4 grid of paper_tuned at 100 trials; with --jsbsim, a 2 x 2
grid of jsbsim_737 at 25 trials) it times, on the same cases:

1. the floor: the campaigns one after another in this warm process, no files written;
2. ``ailc sweep`` with 1 and with 2 workers (process start-up, per-case scenario files and
   rows, sweep.csv/json/md and its figures; no per-case figures);
3. the same cases as separate ``ailc run`` processes, one after another (what a user would
   do by hand: each process imports, compiles and writes a full run folder with figures);
4. ``ailc sweep --dask local:2`` against ``--workers 2`` (Dask's overhead).

It prints campaigns per minute and the ratios, and the extrapolation to 1000 campaigns.
The work is not identical between 2 and 3 on purpose: 3 is the alternative a sweep replaces,
and its extra writes (figures, reports) are part of what it costs; 1 is the floor both are
measured against.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
AILC = [sys.executable, "-m", "ailc"]


def sweep_file(folder: Path, jsbsim: bool) -> Path:
    if jsbsim:
        raw = {
            "name": "bench",
            "base": str(REPO / "scenarios" / "jsbsim_737.yaml"),
            "trials": 25,
            "grid": {"controller.c1": [1.8, 2.2], "reference.amplitude": [0.04, 0.05]},
        }
    else:
        raw = {
            "name": "bench",
            "base": str(REPO / "scenarios" / "paper_tuned.yaml"),
            "trials": 100,
            "grid": {"plant.params.M_delta": [1.2, 1.36, 1.5], "controller.c1": [20.0, 22.0, 24.0, 26.0]},
        }
    path = folder / "bench_sweep.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def timed(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def floor(path: Path) -> tuple[float, int]:
    from ailc.batch.cases import load_sweep
    from ailc.flying.campaign import run_campaign

    cases = load_sweep(path).cases()
    run_campaign(cases[0].scenario.with_overrides({"trials": 1}))  # compile outside the timing
    t0 = time.perf_counter()
    for c in cases:
        run_campaign(c.scenario)
    return time.perf_counter() - t0, len(cases)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jsbsim", action="store_true", help="JSBSim cases instead of the reduced model")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask measurement")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        path = sweep_file(tmp, args.jsbsim)
        t_floor, n = floor(path)
        t1 = timed([*AILC, "sweep", str(path), "--out", str(tmp / "w1"), "--workers", "1", "--quiet"])
        t2 = timed([*AILC, "sweep", str(path), "--out", str(tmp / "w2"), "--workers", "2", "--quiet"])
        cases = sorted((tmp / "w1" / "cases").glob("*.yaml"))
        t_runs = sum(
            timed([*AILC, "run", str(c), "--out", str(tmp / "runs" / c.stem), "--quiet"]) for c in cases
        )
        td = None
        if not args.no_dask:
            try:
                import distributed  # noqa: F401

                td = timed(
                    [*AILC, "sweep", str(path), "--out", str(tmp / "dask"), "--dask", "local:2", "--quiet"]
                )
            except ImportError:
                print("(Dask not installed: pip install -e '.[dask]')")

    def line(label, t, extra=""):
        print(f"  {label:42s} {t:7.2f} s  {60.0 * n / t:7.1f} campaigns/min  {extra}")

    print(f"{n} cases of {'jsbsim_737 x 25 trials' if args.jsbsim else 'paper_tuned x 100 trials'}:")
    line("floor (one warm process, no writes)", t_floor)
    line("ailc sweep --workers 1", t1, f"x{t1 / t_floor:.2f} of the floor")
    line("ailc sweep --workers 2", t2, f"x{t2 / t_floor:.2f} of the floor")
    line(f"{n} separate ailc run processes", t_runs, f"x{t_runs / t_floor:.2f} of the floor")
    print(
        f"  sweep with 1 worker against separate runs: x{t_runs / t1:.2f} faster; "
        f"2 workers: x{t_runs / t2:.2f}"
    )
    if td is not None:
        line(
            "ailc sweep --dask local:2", td, f"Dask overhead against --workers 2: {100 * (td / t2 - 1):+.0f}%"
        )
    per_case, start = t_floor / n, t1 - t_floor
    print(
        f"  per case {per_case:.2f} s of compute; start-up and writes of a sweep {start:.1f} s "
        "(1 worker). "
        f"1000 such campaigns: about {1000 * per_case / 60:.1f} min on one worker, "
        f"{1000 * per_case / 60 / 2:.1f} min on 2, {1000 * per_case / 60 / 32:.2f} min on 32 workers "
        "(a Dask cluster), plus start-up"
    )


if __name__ == "__main__":
    main()
