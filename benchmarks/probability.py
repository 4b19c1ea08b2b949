"""Failure probability against a reference computed another way, and the cost of a probability and a
falsification against a sweep of as many campaigns.

    python benchmarks/probability.py [NAME_OR_FILE] [--seeds 5] [--workers 2] [--method M]
        [--level-samples N] [--no-cost] [--no-reference]

The case (default: the shipped scenarios/probability/paper_tuned_learning.yaml): two normal inputs,
P(violation) near 1e-4. For seeds s = 1..N the file runs with ``seed: s`` (its method, or
--method); it prints each estimate, its 95% interval, c.o.v. and campaigns, and whether the
reference lies inside the interval. Targets (issue 35): c.o.v. <= 0.3 within 4,000 campaigns, the
reference inside the interval in at least 4 of 5 seeds.

The reference: a Gauss-Hermite quadrature over the first input of the failure boundary found by
bisection along the second. With u1, u2 the inputs' standard normal scores (independent inputs),
P = E_u1[P(g < 0 | u1)]; the failure set is {u2 < b(u1)} (checked: g < 0 at b - 0.5, b - 1 and b -
2 below each boundary point and g > 0 at the mean), so P(g < 0 | u1) = Phi(b(u1)). b at each of
the 9 nodes u1_j of the probabilists' Gauss-Hermite rule (numpy's hermegauss; weights w_j / sqrt(2
pi)) is the root of g(u1_j, u2) = 0 in u2 in [-8, 0], found by 30 bisection steps (to 8 / 2^30 of
a standard deviation), the 9 nodes' campaigns of a step flown together: P_ref = sum_j w_j
Phi(b_j). The rule is exact for a boundary that is a polynomial of degree <= 17 in u1; the
quadrature error is printed as the change from 7 to 9 nodes.

The cost (``--no-cost`` skips it): the wall time of ``ailc probability`` at a budget of 200
campaigns (crude Monte Carlo with target_cov 0, so it flies exactly 200) and of ``ailc falsify``
at 200 (the same keys as a box of +-4 sd, no random comparison, the worst case flown again)
against ``ailc sweep`` of a Monte Carlo of 200 campaigns of the same distributions, each a process
with its start-up and report, on --workers; the ratios (target <= 1.05).
"""

from __future__ import annotations

import argparse
import copy
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def _phi(x: float) -> float:
    return 0.5 * math.erfc(-x / math.sqrt(2.0))


def reference(spec, workers: int, nodes: int = 9, steps: int = 30) -> tuple[float, list[float], int]:
    """(P_ref, the boundary b_j at each node, campaigns flown): the module docstring's quadrature."""
    from ailc.batch.case import run_case
    from ailc.batch.runner import make_runner
    from ailc.commands.falsify.search import CRITERIA

    (m1, s1), (m2, s2) = (i.marginal.args for i in spec.inputs)
    base_dir = str(spec.base.base_dir) if spec.base.base_dir else None
    flown = [0]

    def g(points: list[tuple[float, float]], runner) -> list[float]:
        futs = [
            runner.submit(
                run_case,
                spec.base.with_overrides(spec.values((m1 + s1 * a, m2 + s2 * b))).data,
                "ref.yaml",
                base_dir,
                CRITERIA,
                None,
            )
            for a, b in points
        ]
        flown[0] += len(points)
        return [float(f.result()["robustness"]) for f in futs]

    u1, w = np.polynomial.hermite_e.hermegauss(nodes)
    w = w / math.sqrt(2 * math.pi)
    with make_runner(workers) as runner:
        assert g([(0.0, 0.0)], runner)[0] > 0, "the mean must not fail"
        lo, hi = np.full(nodes, -8.0), np.zeros(nodes)
        assert all(v < 0 for v in g([(a, -8.0) for a in u1], runner)), "no failure at -8 sd"
        for _ in range(steps):
            mid = 0.5 * (lo + hi)
            vals = g(list(zip(u1, mid)), runner)
            for j, v in enumerate(vals):
                if v < 0:
                    lo[j] = mid[j]
                else:
                    hi[j] = mid[j]
        b = 0.5 * (lo + hi)
        for d in (0.5, 1.0, 2.0):  # the failure set is below the boundary (a half-line per node)
            assert all(v < 0 for v in g(list(zip(u1, b - d)), runner)), f"g >= 0 at {d} sd below"
    p = float(sum(wj * _phi(bj) for wj, bj in zip(w, b)))
    return p, [float(v) for v in b], flown[0]


def _process(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "ailc", *cmd, "--quiet"], check=True, cwd=REPO)
    return time.perf_counter() - t0


def costs(path: Path, raw: dict, spec, workers: int, n: int = 200) -> dict:
    """Wall times (s) of probability, falsify and sweep at ``n`` campaigns (module docstring)."""
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        base = str(Path(spec.base.source).resolve())
        common = {"base": base, "trials": spec.base.trials, "requirements": raw["requirements"]}
        pr = copy.deepcopy(raw) | common | {"method": "monte_carlo", "target_cov": 0.0, "budget": n}
        (t / "p.yaml").write_text(yaml.safe_dump(pr, sort_keys=False))
        box = {
            i.key: {
                "uniform": [
                    i.marginal.args[0] - 4 * i.marginal.args[1],
                    i.marginal.args[0] + 4 * i.marginal.args[1],
                ]
            }
            for i in spec.inputs
        }
        fa = {"name": "cost", **common, "keys": box, "budget": n, "compare": "none"}
        (t / "f.yaml").write_text(yaml.safe_dump(fa))
        keys = {i.key: {i.marginal.kind: list(i.marginal.args)} for i in spec.inputs}
        sw = {
            "name": "cost",
            "base": base,
            "trials": spec.base.trials,
            "monte_carlo": {"samples": n, "seed": 1, "keys": keys},
        }
        (t / "s.yaml").write_text(yaml.safe_dump(sw))
        w = ["--workers", str(workers)]
        return {
            "sweep_s": _process(["sweep", str(t / "s.yaml"), "--out", str(t / "so"), *w]),
            "probability_s": _process(["probability", str(t / "p.yaml"), "--out", str(t / "po"), *w]),
            "falsify_s": _process(["falsify", str(t / "f.yaml"), "--out", str(t / "fo"), *w]),
        }


def seeds(a, path: Path, raw: dict, p_ref: float) -> None:
    """The estimate for each seed 1..a.seeds, against the reference (NaN: none)."""
    import ailc

    inside = 0
    ok_cov = True
    for seed in range(1, a.seeds + 1):
        r = copy.deepcopy(raw) | {"seed": seed, "base": str((path.parent / raw["base"]).resolve())}
        if a.method:
            r["method"] = a.method
        if a.level_samples:
            r["level_samples"] = a.level_samples
        with tempfile.TemporaryDirectory() as tmp:
            f = Path(tmp) / "p.yaml"
            f.write_text(yaml.safe_dump(r, sort_keys=False))
            t0 = time.perf_counter()
            p = ailc.probability(f, workers=a.workers)
            wall = time.perf_counter() - t0
        hit = p.ci95[0] <= p_ref <= p.ci95[1]
        inside += hit
        ok_cov &= p.cov <= 0.3 and p.campaigns <= 4000
        versus = (
            ""
            if a.no_reference
            else f"; reference {'inside' if hit else 'OUTSIDE'}; p_f / P_ref = {p.p_f / p_ref:.3f}"
        )
        print(f"seed {seed}: {p.statement}{versus}; {wall:.0f} s")
    print(
        (
            ""
            if a.no_reference
            else f"reference inside the 95% interval in {inside} of {a.seeds} seeds (target >= 4 of 5); "
        )
        + f"c.o.v. <= 0.3 within 4,000 campaigns: {'yes' if ok_cov else 'NO'}"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", default="paper_tuned_learning")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--method", choices=("subset", "form_is", "monte_carlo"))
    ap.add_argument("--level-samples", type=int, help="subset simulation's campaigns per level")
    ap.add_argument("--no-cost", action="store_true")
    ap.add_argument(
        "--no-reference",
        action="store_true",
        help="only the estimates (a file whose boundary is not a half-line)",
    )
    a = ap.parse_args()

    from ailc.batch.probability_file import load_probability
    from ailc.core.catalog import find_probability

    path = find_probability(a.file)
    raw = yaml.safe_load(path.read_text())
    spec = load_probability(path)
    p_ref = math.nan
    if not a.no_reference:
        t0 = time.perf_counter()
        p_ref, b, n_ref = reference(spec, a.workers)
        p7, _, _ = reference(spec, a.workers, nodes=7)
        print(
            f"reference (Gauss-Hermite 9 nodes x bisection along {spec.keys[1]}): P = {p_ref:.4e} "
            f"({n_ref} campaigns, {time.perf_counter() - t0:.0f} s); 7 nodes: {p7:.4e} "
            f"(change {abs(p7 - p_ref) / p_ref:.1e}); boundary (sd) {min(b):.4f} .. {max(b):.4f}"
        )
    seeds(a, path, raw, p_ref)
    if not a.no_cost:
        c = costs(path, raw, spec, a.workers)
        print(
            f"cost at 200 campaigns on {a.workers} workers: sweep {c['sweep_s']:.1f} s, probability "
            f"{c['probability_s']:.1f} s ({c['probability_s'] / c['sweep_s']:.3f} x), falsify "
            f"{c['falsify_s']:.1f} s ({c['falsify_s'] / c['sweep_s']:.3f} x) (target <= 1.05 x)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
