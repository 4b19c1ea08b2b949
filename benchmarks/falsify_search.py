"""Which search finds a violation first: each optimiser method against uniform random sampling,
evaluations (campaigns) to the first violation per box and seed, the medians and the ratios.

    python benchmarks/falsify_search.py [FILE_OR_NAME ...] [--seeds 5] [--budget 80] [--workers 2]
        [--methods gp,tpe,cmaes,differential_evolution] [--set tpe.startup=4] [--mc 200] [--json OUT]

Default boxes: the shipped ``paper_tuned_learning_box`` and ``paper_tuned_elevator_box``
(scenarios/falsify/), built so that 1-5% of the box violates its requirements and no corner does.
Per box, first the premise: the 2^d corners and ``--mc`` uniform Monte Carlo cases (seed 0) are
flown, and the fraction that violates is printed with its Clopper-Pearson 95% interval. Then, for
seed s = 1..N, each method searches with ``optimizer.seed: s`` (its other settings the file's,
corners off: the search proper), and uniform random sampling draws from its own stream seeded
by s (the stream ``ailc falsify --compare random`` draws); each stops at its first violation
(what is measured: later evaluations would not change it). A method with no violation within
the budget counts as budget + 1 (a lower bound: the median then says '>'). The target (issue
35): the default method's median <= 1/3 of random's. With ``--seeds`` over 5, the medians of
seeds 1-5 (the measured ones) and of seeds 6-N (held out: nothing was chosen on them) apart.

Measured (2026-12-25, 80 evaluations, corners off; first violation per seed, '-' none in 80,
counted as 81; tpe the default):

    box                 method  seeds 1-5          median  seeds 6-10 (held out)  median
    learning (3.5%)     gp       9  9  9  9  1       9      17 17 13 13 13          13
                        tpe      1 10 23  6 13      10      16  5  9 18 16          16
                        random  23 77  4 41 77      41      34  - 39 60 41          41
    elevator (2.5%)     gp      29 25 25  9 34      25       4 18 27  3  5           5
                        tpe      8 62 13 77  1      13      26  6  - 16 23          23
                        random  26  9  9 22  -      22      48  7  - 18 66          48

Ratios to random's median (target <= 0.33), seeds 1-5 / 6-10: learning gp 0.22 / 0.32, tpe
0.24 / 0.39; elevator gp 1.14 / 0.10, tpe 0.59 / 0.48. Over all ten seeds: learning gp 11, tpe
11.5, random 41; elevator gp 21.5, tpe 19.5, random 24. The elevator box's violations sit in a
narrow band of reference frequency (a resonance near 1.1 rad/s) at a large amplitude; both models
find the large amplitude within a few batches, the band only by chance.

Every evaluation is a real campaign on the local pool (``--workers``); a sampler's batch and
differential evolution's generation fly together, so a method may fly up to a batch past its
first violation (not counted).
"""

from __future__ import annotations

import argparse
import copy
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

BOXES = ("paper_tuned_learning_box", "paper_tuned_elevator_box")
METHODS = ("gp", "tpe", "cmaes", "differential_evolution")


class _Found(Exception):
    """A violation was seen: the measurement of this search is done."""


def _spec(path: Path, raw: dict, method: str | None, seed: int, budget: int, settings: dict | None = None):
    from ailc.commands.falsify.spec import parse_falsification

    r = copy.deepcopy(raw)
    o = r.setdefault("optimizer", {})
    if method is not None and method != o.get("method"):  # another method: its own defaults
        o.clear()
        o["method"] = method
    o.update((settings or {}).get(method, {}))
    if o.get("method") == "differential_evolution":
        o.setdefault("init", "latinhypercube")
    o["seed"], o["corners"] = seed, False
    return parse_falsification(r, str(path), path.parent, budget=budget, compare="none")


_found: list[int | None] = [None]


def _recording_stop(ev) -> None:
    """A search's progress hook: notes the evaluation of the first violation (counting a corner
    stage) and stops the search there."""
    from ailc.commands.falsify.search import first_violation

    _found[0] = first_violation(ev.rows)
    if _found[0] is not None:
        raise _Found


def search_first_violation(spec, runner) -> int | None:
    """The evaluation at which ``spec``'s search first violates (None: not within the budget)."""
    from ailc.commands.falsify.search import run_search

    _found[0] = None
    try:
        run_search(spec, None, runner, _recording_stop)
    except _Found:
        pass
    return _found[0]


def random_first_violation(spec, runner, points: np.ndarray) -> int | None:
    """The evaluation at which uniform sampling of ``points`` (in order) first violates."""
    from ailc.commands.falsify.search import Evaluator, first_violation

    ev = Evaluator(spec, None, runner, None)
    for i in range(0, len(points), 8):  # in batches of 8, stopped at the first violation
        ev.batch("random", "r", points[i : i + 8], 0)
        n = first_violation(ev.rows)
        if n is not None:
            return n
    return None


def premise(path: Path, raw: dict, runner, n: int) -> dict:
    """The box's corners and ``n`` uniform cases: how many violate (the fraction, its 95% interval)."""
    import scipy.stats

    from ailc.commands.falsify.search import Evaluator, corner_points

    spec = _spec(path, raw, None, 0, max(n, 1))
    d = len(spec.boxes)
    ev = Evaluator(spec, None, runner, None)
    corner = ev.batch("corners", "c", corner_points(d), 0)
    mc = ev.batch("random", "r", np.random.default_rng([0, 1]).random((n, d)), 0)
    bad = sum(1 for v in mc if v < 0)
    ci = scipy.stats.binomtest(bad, n).proportion_ci(0.95, method="exact")
    return {
        "corners": len(corner),
        "corners_violating": sum(1 for v in corner if v < 0),
        "lowest_corner": min(corner),
        "mc": n,
        "mc_violating": bad,
        "fraction": bad / n,
        "ci95": [ci.low, ci.high],
    }


def _median(vals: list, budget: int) -> float:
    return float(statistics.median([budget + 1 if v is None else v for v in vals]))


def bench_box(name: str, a, runner) -> dict:
    from ailc.commands.falsify.spec import DEFAULT_METHOD
    from ailc.core.catalog import find_falsification

    path = find_falsification(name)
    raw = yaml.safe_load(path.read_text())
    t0 = time.perf_counter()
    pre = premise(path, raw, runner, a.mc) if a.mc > 0 else None
    if pre is None:
        print(f"{name}:", flush=True)
    else:
        print(
            f"{name}: corners {pre['corners']} flown, {pre['corners_violating']} violate (lowest "
            f"{pre['lowest_corner']:.4g}); uniform Monte Carlo {pre['mc_violating']}/{pre['mc']} violate = "
            f"{100 * pre['fraction']:.1f}% (95%: {100 * pre['ci95'][0]:.1f}-{100 * pre['ci95'][1]:.1f}%); "
            f"{time.perf_counter() - t0:.0f} s",
            flush=True,
        )
    methods = [m.strip() for m in a.methods.split(",") if m.strip()]
    first: dict[str, list] = {m: [] for m in [*methods, "random"]}
    for s in range(1, a.seeds + 1):
        line = []
        for m in methods:
            spec = _spec(path, raw, m, s, a.budget, a.settings)
            first[m].append(search_first_violation(spec, runner))
            line.append(f"{m} {first[m][-1] or '-'}")
        if a.random:
            spec = _spec(path, raw, None, s, a.budget)
            pts = np.random.default_rng([s, 1]).random((a.budget, len(spec.boxes)))
            first["random"].append(random_first_violation(spec, runner, pts))
            line.append(f"random {first['random'][-1] or '-'}")
        print(f"  seed {s}: first violation at " + ", ".join(line), flush=True)
    if not a.random:  # (only the methods: the ratios need random's)
        return {"box": name, "first_violation": first}
    groups = [("seeds 1-5", slice(0, 5))] + ([(f"seeds 6-{a.seeds}", slice(5, None))] if a.seeds > 5 else [])
    med: dict = {}
    ratio: dict = {}
    for label, part in groups:  # the measured seeds, then the held-out ones apart
        med[label] = {m: _median(v[part], a.budget) for m, v in first.items()}
        ratio[label] = {m: med[label][m] / med[label]["random"] for m in methods}
        for m in methods:
            flag = " (default)" if m == DEFAULT_METHOD else ""
            gt = ">" if med[label][m] > a.budget else ""
            print(
                f"  {label}: {m}{flag}: median {gt}{min(med[label][m], a.budget):g}, random's "
                f"{med[label]['random']:g}: ratio {ratio[label][m]:.2f} (target <= 0.33)"
            )
    return {"box": name, "premise": pre, "first_violation": first, "median": med, "ratio": ratio}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("boxes", nargs="*", default=list(BOXES))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--budget", type=int, default=80)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--mc", type=int, default=200, help="uniform cases of the premise (0: not flown)")
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="METHOD.KEY=VALUE",
        help="an optimizer setting for one method, e.g. tpe.startup=4 (repeatable)",
    )
    ap.add_argument("--no-random", dest="random", action="store_false", help="fly only the methods")
    ap.add_argument("--json", help="write the numbers here too")
    a = ap.parse_args()
    a.settings = {}
    for item in a.set:
        key, value = item.split("=", 1)
        method, name = key.split(".", 1)
        a.settings.setdefault(method, {})[name] = yaml.safe_load(value)
    from ailc.batch.runner import make_runner

    out = []
    with make_runner(a.workers) as runner:
        for name in a.boxes:
            out.append(bench_box(name, a, runner))
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
