"""What a falsification and a probability estimate cost against a sweep of as many campaigns (issue
35's target: <= 1.05 x at 200 campaigns, start-up paid once).

    python benchmarks/falsify_cost.py [--campaigns 200] [--rounds 3] [--workers 2] [--method gp]

One process, one tiny reduced-model base (paper_tuned with 2 trials of 1 s), one box (M_delta and
Lbar_a uniform over +-40%): ``ailc.sweep`` of a Monte Carlo of N cases of that box,
``ailc.falsify`` with budget N (the default search, no random comparison) and ``ailc.probability``
with budget N (crude Monte Carlo, no stopping on the c.o.v.), each into a fresh folder as the
command line writes it. A warm-up of each (8 campaigns) first pays the start-up (imports, numba's
cache); then ``--rounds`` rounds, each command once per round in a rotating order (interleaved, so
a neighbour's load falls on all three alike); the median wall time of each and the ratios to the
sweep's.

Measured (2026-12-25, 2 workers on a shared 2-core machine, tpe the default, 3 rounds): sweep
9.36 s, falsify 14.17 s (1.51 x), probability 10.72 s (1.15 x). On campaigns this short (~0.09 s
of CPU each) the sampler's own CPU counts: Optuna's multivariate TPE spends ~3 s asking 200
points (about 15 ms a point, the cores shared with the two workers), gp ~9 s; the worst case's
re-flight into worst/ (a run folder with figures) and the report's figures ~1-2 s more.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

BOX = {"plant.params.M_delta": [0.816, 1.904], "plant.params.Lbar_a": [0.444, 1.036]}  # 1/s^2, 1/s
REQUIREMENTS = {
    "tracking": {"over": "trials", "at": "last", "formula": "always(rms_z1 <= 0.05)", "scale": 0.05}
}


def files(t: Path, n: int, method: str | None) -> dict[str, Path]:
    """The base and the three files (sweep, falsify, probability) of ``n`` campaigns in ``t``."""
    base = yaml.safe_load((REPO / "scenarios" / "paper_tuned.yaml").read_text())
    base["time"]["T"] = 1.0
    base["trials"] = 2
    base["name"] = "cost_base"
    (t / "base.yaml").write_text(yaml.safe_dump(base, sort_keys=False))
    uniform = {k: {"uniform": v} for k, v in BOX.items()}
    common = {"base": "base.yaml", "trials": 2, "requirements": REQUIREMENTS}
    fa = {"name": "cost", **common, "keys": uniform, "budget": n, "compare": "none"}
    if method:
        fa["optimizer"] = {"method": method}
    pr = {"name": "cost", **common, "keys": uniform, "method": "monte_carlo", "target_cov": 0.0}
    pr |= {"budget": n, "seed": 1}
    sw = {"name": "cost", "base": "base.yaml", "trials": 2, "monte_carlo": {"samples": n, "seed": 1}}
    sw["monte_carlo"]["keys"] = uniform
    out = {"sweep": sw, "falsify": fa, "probability": pr}
    for name, raw in out.items():
        (t / f"{name}.yaml").write_text(yaml.safe_dump(raw, sort_keys=False))
    return {name: t / f"{name}.yaml" for name in out}


def timed(name: str, path: Path, out: Path, workers: int) -> float:
    """Wall time (s) of command ``name`` on ``path`` into the new folder ``out``."""
    import ailc

    t0 = time.perf_counter()
    getattr(ailc, name)(str(path), out=str(out), workers=workers)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaigns", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--method", default=None, help="falsify's optimizer.method (default: the default)")
    a = ap.parse_args()
    names = ("sweep", "falsify", "probability")
    walls: dict[str, list[float]] = {n: [] for n in names}
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        (t / "warm").mkdir()
        warm = files(t / "warm", 8, a.method)
        for n in names:
            timed(n, warm[n], t / "warm" / f"{n}_out", a.workers)
        f = files(t, a.campaigns, a.method)
        for r in range(a.rounds):
            for n in names[r % 3 :] + names[: r % 3]:
                walls[n].append(timed(n, f[n], t / f"{n}_{r}", a.workers))
            print(f"round {r + 1}: " + ", ".join(f"{n} {walls[n][-1]:.2f} s" for n in names), flush=True)
    med = {n: statistics.median(v) for n, v in walls.items()}
    print(
        f"median of {a.rounds} rounds, {a.campaigns} campaigns on {a.workers} workers: sweep "
        f"{med['sweep']:.2f} s, falsify {med['falsify']:.2f} s ({med['falsify'] / med['sweep']:.3f} x), "
        f"probability {med['probability']:.2f} s ({med['probability'] / med['sweep']:.3f} x) "
        "(target <= 1.05 x)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
