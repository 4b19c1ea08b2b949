"""Clearance-scale throughput (issues 26 and 33): every figure a ratio against the floor of its
arithmetic, measured in one run, interleaved (the machine is shared: compare ratios).

    python benchmarks/throughput.py [--repeat N] [--reduced | --jsbsim] [--trials-10khz K]

The one table of issue 33: ``python benchmarks/throughput.py`` (about 10 min on 2 idle cores with
the default 9 reps). Prints, each side measured ``--repeat`` times interleaved with its floor, as
the CPU time of this thread, min and median of each side and of the ratios of the interleaved
pairs, then a summary of the median ratios:
1. the reduced model (paper_tuned, 9 nodes): one trial flown as the campaign flies it (reset, the
   cached compiled loop, trace written) per sample, against the floor of benchmarks/floor.py (the
   best hand-written numba loop of the same arithmetic: scalars in registers, the weights in plain
   arrays, the Gaussians and the RK4 written out, the same 13 trace columns written), checked to
   end in the same state, estimates and trace bit for bit (target <= 1.3);
1b. paper_tuned at the paper's 10 kHz over 400 trials (25 million samples), the campaign all in
   (in memory: trials, summaries, kept traces) against the floor flying the same trials, checked
   to end with the same learned state bit for bit (target <= 1.5);
2. a JSBSim campaign all in, as a sweep case flies it warm (:func:`ailc.flying.campaign.run_campaign` on a
   built plant, in memory: the trials' resets, the controller, the summaries, the store, the
   linearisation for the facts): per trial against a bare ``fdm.run()`` loop in Python of the same
   steps on the same trimmed FDM (its resets not timed); once with the linearisation kept from an
   earlier campaign (the cache of :mod:`jsbsim_bridge.linearise`), once computed in the campaign
   (the cache emptied: a sweep worker's first campaign of a configuration); target <= 1.10. The
   gap is split into JSBSim's own reset and re-trim before each trial (timed on the floor's side,
   outside its loop) and the rest (the project's: controller, property I/O, summaries).
3. (``--sweep N``) a sweep of N cases of jsbsim_737 (one plant configuration, controller.c1 over a
   grid, the scenario's 50 trials) as ``ailc sweep`` processes on 1 and on 2 workers, wall time,
   against the same campaigns flown warm in this process and against bare ``fdm.run()`` of their
   steps; and the 1000 x 50 extrapolation on 2 workers from the measured sweep (and one of N / 2
   cases: the start-up once, each further case at the marginal cost between them), against the bare
   floor on 2 cores (targets: a worker >= 0.85 x warm; 1000 campaigns <= 1.25 x the bare floor).
   Run it on an idle machine: wall times count every process's start-up.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench  # noqa: E402  (the benchmarks' own helpers: timing, ratios, paper_tuned's set-up)
import floor  # noqa: E402  (the floors: the best hand-written code of the same arithmetic)

REPO = Path(__file__).resolve().parents[1]
TARGETS = {
    "reduced_vs_bare_floor": 1.3,
    "paper_10khz_vs_floor": 1.5,
    "jsbsim_campaign_vs_bare_run": 1.10,
    "sweep_worker_vs_warm": 0.85,
    "thousand_vs_bare_floor": 1.25,
}


# ---------------------------------------------------------------------------------------- 1. reduced


def reduced_section(repeat: int) -> dict:
    s, plant, ctl, ref = bench._paper_tuned()
    N = len(ref)
    loop, bare = (
        bench.reduced_trial(s, plant, ctl, ref, with_trace=True),
        floor.floor_trial(s, plant, ctl, ref),
    )
    x_a, est_a, tr_a = (v.copy() for v in loop())
    x_b, est_b, tr_b = bare()
    same = np.array_equal(x_a, x_b) and np.array_equal(est_a, est_b) and np.array_equal(tr_a, tr_b)
    t = bench.interleaved({"loop": loop, "floor": bare}, repeat)
    print(f"1. reduced model, paper_tuned (9 nodes, {N} samples), one trial, {repeat} runs each, interleaved")

    def ns(k):
        lo, med = bench.stats(t[k], N)
        return f"{lo * 1e9:7.1f} ns/sample (median {med * 1e9:.1f})"

    print(f"   the campaign's trial (reset, compiled loop, trace): {ns('loop')}")
    print(
        f"   floor (benchmarks/floor.py, trace written):         {ns('floor')}; ends in the same state, "
        f"estimates and trace bit for bit: {'yes' if same else 'NO'}"
    )
    print(
        f"   trial / floor: {bench.ratios(t['loop'], t['floor'])} (target <= "
        f"{TARGETS['reduced_vs_bare_floor']:g})"
    )
    return {"reduced trial / floor": _median_ratio(t["loop"], t["floor"])}


def _median_ratio(a: list[float], b: list[float]) -> float:
    return statistics.median(x / y for x, y in zip(a, b))


def campaign_10khz_section(repeat: int, trials: int) -> dict:
    """paper_tuned at the paper's 10 kHz over ``trials`` trials: the campaign all in (in memory)
    against the floor flying the same trials (1/Delta_k per trial, the estimates carried over, the
    plant reset), checked to end with the same learned state bit for bit."""
    from ailc.flying.campaign import run_campaign

    s, plant, ctl, _ = bench._paper_tuned()
    s = s.with_overrides({"time.dt": 0.0001, "trials": trials})
    from ailc.flying.assembly import build_controller, build_plant

    plant = build_plant(s, None)
    ctl = build_controller(s, plant.facts())
    N = s.n_samples
    ref = np.ascontiguousarray(s.reference.sample(np.arange(N) * s.dt)[:, :2])
    inputs, start = floor.FloorInputs(ctl, plant, 1), ctl.state()
    trace = np.zeros((N, 13))
    out = {}

    def campaign():
        r = run_campaign(s, plant=plant)
        assert r.status == "completed" and len(r.rows) == trials, r.message
        out["campaign"] = r.state

    def bare():
        est = start
        for k in range(1, trials + 1):
            inputs.c[6] = 1.0 / ctl.delta(k)
            x0 = np.asarray(plant.reset(), dtype=float)
            done, _, est = floor.fly_floor(inputs, est, x0, ref, s.max_abs_x, s.max_abs_u, trace)
            assert done == N, done
        out["floor"] = est

    t = bench.interleaved({"campaign": campaign, "floor": bare}, repeat)
    same = np.array_equal(out["campaign"], out["floor"])
    print(
        f"1b. paper_tuned at the paper's 10 kHz, {trials} trials x {N} samples, all in (in memory), "
        f"{repeat} runs each, interleaved"
    )
    for k, v in t.items():
        print(
            f"   {k:8s} {min(v):7.2f} s (median {statistics.median(v):.2f}), "
            f"{min(v) / (trials * N) * 1e9:.1f} ns/sample"
        )
    print(
        f"   campaign / floor: {bench.ratios(t['campaign'], t['floor'])} (target <= "
        f"{TARGETS['paper_10khz_vs_floor']:g}); the same learned state at the end bit for bit: "
        f"{'yes' if same else 'NO'}"
    )
    return {f"10 kHz x {trials} campaign / floor": _median_ratio(t["campaign"], t["floor"])}


# ---------------------------------------------------------------------------------------- 2. JSBSim


def jsbsim_section(repeat: int) -> dict:
    """Section 2 of the module docstring; returns the median ratios by name."""
    # Long: one block per aircraft, its sides interleaved and the gap split, printed as measured
    from ailc.flying.campaign import run_campaign
    from ailc.scenario.file import load_scenario
    from jsbsim_bridge import linearise

    os.environ[linearise.CACHE_ENV] = ""  # the linearisation kept in this process only
    ratios = {}
    print(
        f"2. JSBSim campaign all in (warm plant, in memory) vs bare fdm.run() of the same steps, per trial "
        f"({repeat} runs each, interleaved)"
    )
    for profile, scen in (("737.yaml", "jsbsim_737.yaml"), ("A320.yaml", "jsbsim_A320.yaml")):
        s = load_scenario(REPO / "scenarios" / scen)
        plant = bench.jsbsim_plant(profile, s.dt)
        K_, N = s.trials, s.n_samples
        fdm = plant.fdm

        def campaign():
            r = run_campaign(s, plant=plant)
            assert r.status == "completed" and len(r.rows) == K_, r.message

        def cold():
            linearise._MEMORY.clear()
            campaign()

        def bare():
            total = resets = 0.0
            run = fdm.run
            for _ in range(K_):
                resets += bench.timed(plant.reset)  # JSBSim's reset (not in the floor)
                total += bench.timed(lambda: [run() for _ in range(N)])
            return total, resets

        t: dict[str, list[float]] = {"warm": [], "cold": [], "bare": [], "retrim": []}
        campaign()  # warms caches, compiles, keeps the linearisation
        for r in range(repeat):
            t["warm"].append(bench.timed(campaign))
            t["cold"].append(bench.timed(cold))
            b, rs = bare()
            t["bare"].append(b)
            t["retrim"].append(rs)
        print(
            f"   {profile:10s} {K_} trials x {N} steps; per trial: "
            + ", ".join(
                f"{k} {min(v) / K_ * 1e3:.2f} ms (median {statistics.median(v) / K_ * 1e3:.2f})"
                for k, v in t.items()
            )
        )
        print(
            f"   {'':10s} campaign, linearisation kept / bare run(): {bench.ratios(t['warm'], t['bare'])} "
            f"(target <= {TARGETS['jsbsim_campaign_vs_bare_run']:g})"
        )
        print(
            f"   {'':10s} campaign, linearisation computed / bare run(): {bench.ratios(t['cold'], t['bare'])}"
        )
        gap = statistics.median(t["warm"]) - statistics.median(t["bare"])
        own = statistics.median(t["retrim"])
        share = f" ({own / gap:.0%})" if gap > 0 else " (the medians show no gap: noise)"
        print(
            f"   {'':10s} of the gap over bare run() ({gap / K_ * 1e3:.2f} ms per trial), JSBSim's own "
            f"reset before each trial (FGFDMExec's reset and the trim restored): {own / K_ * 1e3:.2f} ms"
            f"{share}; the rest (the controller, the I/O through properties, the summaries) "
            f"{(gap - own) / K_ * 1e3:.2f} ms, x{1 + (gap - own) / statistics.median(t['bare']):.3f} of bare"
        )
        print(f"   {'':10s} start: {plant.start_rule}")
        ratios[f"JSBSim {profile[:-5]} warm campaign / bare run()"] = _median_ratio(t["warm"], t["bare"])
        plant.close()
    return ratios


# ---------------------------------------------------------------------------------------- 3. sweep


def _warm_and_bare(cases) -> tuple[float, float]:
    """(s) the campaigns flown warm in this process, one after another; the median of 5 bare
    ``fdm.run()`` loops of one campaign's steps."""
    import time

    from ailc.flying.campaign import run_campaign

    s0 = cases[0].scenario
    plant = bench.jsbsim_plant("737.yaml", s0.dt)
    run_campaign(s0.with_overrides({"trials": 1}), plant=plant)  # compiled, linearised
    t0 = time.perf_counter()
    for c in cases:
        r = run_campaign(c.scenario, plant=plant)
        assert r.status == "completed", r.message
    warm = time.perf_counter() - t0
    run, bares = plant.fdm.run, []
    for _ in range(5):
        t_bare = 0.0
        for _ in range(s0.trials):
            plant.reset()
            t1 = time.perf_counter()
            for _ in range(s0.n_samples):
                run()
            t_bare += time.perf_counter() - t1
        bares.append(t_bare)
    plant.close()
    return warm, statistics.median(bares)


def sweep_section(n_cases: int) -> None:
    import subprocess
    import tempfile
    import time

    import yaml

    from ailc.batch.cases import load_sweep

    base = REPO / "scenarios" / "jsbsim_737.yaml"
    c1 = [round(1.6 + 0.8 * i / max(1, n_cases - 1), 6) for i in range(n_cases)]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        files = {}
        for name, values in (("all", c1), ("half", c1[: n_cases // 2])):
            files[name] = tmp / f"{name}.yaml"
            files[name].write_text(
                yaml.safe_dump(
                    {"name": f"throughput_{name}", "base": str(base), "grid": {"controller.c1": values}}
                )
            )
        cases = load_sweep(files["all"]).cases()
        warm, per_bare = _warm_and_bare(cases)
        walls = {}
        for key, (w, f) in {1: (1, files["all"]), 2: (2, files["all"]), "half": (2, files["half"])}.items():
            t1 = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "ailc",
                    "sweep",
                    str(f),
                    "--out",
                    str(tmp / f"w{key}"),
                    "--workers",
                    str(w),
                    "--quiet",
                ],
                check=True,
                cwd=tmp,
            )
            walls[key] = time.perf_counter() - t1
    n, trials = len(cases), cases[0].scenario.trials
    print(f"3. a sweep of {n} jsbsim_737 cases x {trials} trials (wall time)")
    print(
        f"   the same campaigns warm in one process: {warm:.1f} s ({warm / n:.2f} s per campaign); bare "
        f"fdm.run() of one campaign's steps {per_bare:.2f} s (median of 5)"
    )
    for w in (1, 2):
        t = walls[w]
        print(
            f"   ailc sweep --workers {w}: {t:.1f} s; per worker against warm: {warm / (t * w):.3f}"
            + (f" (target >= {TARGETS['sweep_worker_vs_warm']:g})" if w == 1 else "")
        )
    # 1000 campaigns: the measured sweep plus the marginal cost of a case on 2 workers (the slope
    # between the sweep of n // 2 cases and of n: the start-up is paid once, not per 40 cases)
    slope = (walls[2] - walls["half"]) / (n - n // 2)
    thousand = walls[2] + (1000 - n) * slope
    print(
        f"   ailc sweep --workers 2 of {n // 2} cases: {walls['half']:.1f} s; a case's marginal cost on 2 "
        f"workers {slope:.3f} s ({slope / per_bare * 2:.2f} x half a bare campaign)"
    )
    floor2 = 1000 * per_bare / 2
    print(
        f"   1000 x {trials}-trial campaigns on 2 workers, from the measured sweep: "
        f"{thousand / 60:.1f} min; bare run() of their steps on 2 cores {floor2 / 60:.1f} min: "
        f"x{thousand / floor2:.2f} (target <= {TARGETS['thousand_vs_bare_floor']:g})"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description="AILC clearance-scale throughput against the floors")
    ap.add_argument("--repeat", type=int, default=9, help="runs of each side of a ratio (default 9)")
    ap.add_argument(
        "--trials-10khz",
        type=int,
        default=400,
        help="trials of the 10 kHz campaign (default 400, the paper's)",
    )
    ap.add_argument("--reduced", action="store_true", help="sections 1 and 1b only")
    ap.add_argument("--jsbsim", action="store_true", help="section 2 only")
    ap.add_argument(
        "--sweep",
        type=int,
        metavar="N",
        help="section 3 only: a sweep of N cases (>= 40 for the issue's extrapolation)",
    )
    args = ap.parse_args()
    if args.sweep:
        sweep_section(args.sweep)
        return 0
    ratios = {}
    if not args.jsbsim:
        ratios.update(reduced_section(args.repeat))
        ratios.update(campaign_10khz_section(args.repeat, args.trials_10khz))
    if not args.reduced:
        ratios.update(jsbsim_section(args.repeat))
    print(f"\nSummary (median of the {args.repeat} interleaved pairs' ratios; targets: issue 33):")
    for name, r in ratios.items():
        print(f"   {name:48s} x{r:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
