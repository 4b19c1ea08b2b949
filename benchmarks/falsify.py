"""Falsification against uniform random sampling: evaluations (campaigns) to the first
violation, medians over seeds, measured in one run.

    python benchmarks/falsify.py [NAME_OR_FILE] [--seeds 5] [--workers 2] [--budget N] [--trials N]

For each seed s = 1..N the falsification file (default: the shipped paper_tuned_assumption3)
runs with ``optimizer.seed: s`` and the same budget on uniform random samples (random's
stream is seeded by s too); it prints, per seed, the evaluation at which each method first
saw a negative robustness (none: more than the budget) and the lowest robustness, then the
medians and the ratio optimiser / random of the medians (the issue's target: <= 1/3 on the
reduced model). A method that found no violation in some seed counts as budget + 1 there (a
lower bound), and the median says so with '>'.

Also the cost of a falsification against a sweep (--cost, the issue's target: <= 1.1x): the
wall time of ``ailc falsify --compare random`` (the file's seed; optimiser and random, on
--workers, and the worst case flown again) against ``ailc sweep`` of a Monte Carlo of as many
campaigns drawn uniformly over the same box (the same kind of campaigns, not the same points),
each a process with its start-up and report, one run each.
"""

from __future__ import annotations

import argparse
import copy
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def one_seed(path: Path, raw: dict, seed: int, workers: int, budget, trials) -> dict:
    from ailc.batch.runner import make_runner
    from ailc.commands.falsify.search import first_violation, run_search
    from ailc.commands.falsify.spec import parse_falsification

    r = copy.deepcopy(raw)
    r.setdefault("optimizer", {})["seed"] = seed
    spec = parse_falsification(r, str(path), path.parent, budget=budget, trials=trials, compare="random")
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "cases").mkdir()
        t0 = time.perf_counter()
        with make_runner(workers, useful=max(2, spec.budget)) as runner:
            res = run_search(spec, Path(tmp), runner)
        wall = time.perf_counter() - t0
    out = {"seed": seed, "budget": spec.budget, "wall_s": wall}
    for m in ("optimizer", "random"):
        rows = res.of(m)
        rob = [
            r["robustness"]
            for r in rows
            if isinstance(r["robustness"], float) and r["robustness"] == r["robustness"]
        ]
        out[m] = {
            "first_violation": first_violation(rows),
            "lowest": min(rob) if rob else None,
            "violations": sum(1 for v in rob if v < 0),
            "evaluations": len(rows),
        }
    return out


def _median(vals: list, budget: int) -> str:
    got = [budget + 1 if v is None else v for v in vals]
    m = statistics.median(got)
    return (">" if m > budget else "") + f"{min(m, budget):g}"


def sweep_cost(path: Path, raw: dict, campaigns: int, workers: int, trials) -> float:
    """Wall time of ``ailc sweep`` over ``campaigns`` uniform draws from the file's box."""
    from ailc.commands.falsify.spec import parse_falsification

    spec = parse_falsification(raw, str(path), path.parent, trials=trials)
    keys = {b.key: {b.kind: list(b.args)} for b in spec.boxes}
    with tempfile.TemporaryDirectory() as tmp:
        sw = {
            "name": "cost",
            "base": str(Path(spec.base.source).resolve()),
            "trials": spec.base.trials,
            "monte_carlo": {"samples": campaigns, "seed": 1, "keys": keys},
        }
        f = Path(tmp) / "sweep.yaml"
        f.write_text(yaml.safe_dump(sw))
        t0 = time.perf_counter()
        subprocess.run(
            [
                sys.executable,
                "-m",
                "ailc",
                "sweep",
                str(f),
                "--out",
                str(Path(tmp) / "s"),
                "--workers",
                str(workers),
                "--quiet",
            ],
            check=True,
            cwd=REPO,
        )
        return time.perf_counter() - t0


def falsify_cost(path: Path, workers: int, budget, trials) -> float:
    """Wall time of ``ailc falsify`` (the file's seed, --compare random) as a process, as the sweep's."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [
            sys.executable,
            "-m",
            "ailc",
            "falsify",
            str(path),
            "--out",
            str(Path(tmp) / "f"),
            "--workers",
            str(workers),
            "--compare",
            "random",
            "--quiet",
        ]
        cmd += ["--budget", str(budget)] if budget else []
        cmd += ["--trials", str(trials)] if trials else []
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, cwd=REPO)
        return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", default="paper_tuned_assumption3")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--budget", type=int)
    ap.add_argument("--trials", type=int)
    ap.add_argument("--cost", action="store_true", help="also time a sweep of as many campaigns")
    ap.add_argument("--json", help="write the numbers here too")
    a = ap.parse_args()
    from ailc.core.catalog import find_falsification

    path = find_falsification(a.file)
    raw = yaml.safe_load(path.read_text())
    runs = []
    for s in range(1, a.seeds + 1):
        r = one_seed(path, raw, s, a.workers, a.budget, a.trials)
        runs.append(r)
        print(
            f"seed {s}: optimiser first violation at {r['optimizer']['first_violation']} "
            f"(lowest {r['optimizer']['lowest']:.4g}), random at {r['random']['first_violation']} "
            f"(lowest {r['random']['lowest']:.4g}); {r['wall_s']:.0f} s",
            flush=True,
        )
    budget = runs[0]["budget"]
    med = {m: _median([r[m]["first_violation"] for r in runs], budget) for m in ("optimizer", "random")}
    summary = {
        "file": str(path),
        "seeds": a.seeds,
        "budget": budget,
        "median_first_violation": med,
        "runs": runs,
    }
    try:
        summary["ratio_of_medians"] = float(med["optimizer"].lstrip(">")) / float(med["random"].lstrip(">"))
    except ZeroDivisionError:
        summary["ratio_of_medians"] = None
    print(
        f"median evaluations to the first violation: optimiser {med['optimizer']}, random {med['random']} "
        f"(ratio {summary['ratio_of_medians']:.3g}; '>' : a lower bound, no violation within the budget)"
    )
    if a.cost:
        # the campaigns ailc falsify flies: every evaluation, and the worst case flown again
        n = runs[0]["optimizer"]["evaluations"] + runs[0]["random"]["evaluations"] + 1
        sw = sweep_cost(path, raw, n, a.workers, a.trials)
        fa = falsify_cost(path, a.workers, a.budget, a.trials)
        summary["cost"] = {
            "campaigns": n,
            "falsify_s": fa,
            "search_in_process_s": runs[0]["wall_s"],
            "sweep_s": sw,
            "ratio": fa / sw,
        }
        print(
            f"cost: ailc falsify {fa:.1f} s (its search alone, in this process: {runs[0]['wall_s']:.1f} s; "
            f"plus the worst case flown again), ailc sweep of as many campaigns ({n}, the worst's "
            f"re-flight counted) {sw:.1f} s: "
            f"ratio {fa / sw:.2f} (both processes with start-up and report)"
        )
    if a.json:
        Path(a.json).write_text(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
