"""Clearance-scale throughput (issue 26): whole campaigns against the floors of their arithmetic,
measured in one run (the machine is shared: compare ratios).

    python benchmarks/throughput.py [--repeat N] [--reduced | --jsbsim]

Prints, each side measured ``--repeat`` times interleaved with its floor, as the CPU time of this
thread, min and median of each side and of the ratios of the interleaved pairs:
1. the reduced model (paper_tuned, 9 nodes): one trial flown as the campaign flies it (reset, the
   cached compiled loop, trace written) per sample, against a hand-written loop of the same
   arithmetic without the project's data layout (:func:`bare_floor`: weights, gains, centres and
   the networks' spacing in arrays and scalars of their own, the RK4 on scalars with g/V_T divided
   once and the Delta table read without a bounds check, the same 13 trace columns written),
   checked to end in the same state, estimates and trace bit for bit; and bench.py's floor (the
   project's ``mem``/``lay`` layout, :func:`bench._floor`) beside it (target <= 1.3 of the bare);
2. a JSBSim campaign all in, as a sweep case flies it warm (:func:`ailc.flying.campaign.run_campaign` on a
   built plant, in memory: the trials' resets, the controller, the summaries, the store, the
   linearisation for the facts): per trial against a bare ``fdm.run()`` loop in Python of the same
   steps on the same trimmed FDM (its resets not timed); once with the linearisation kept from an
   earlier campaign (the cache of :mod:`jsbsim_bridge.linearise`), once computed in the campaign
   (the cache emptied: a sweep worker's first campaign of a configuration); target <= 1.15, stretch
   1.10.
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
import math
import os
import statistics
import sys
from pathlib import Path

import numba as nb
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench  # noqa: E402  (the benchmarks' own helpers: timing, ratios, paper_tuned's set-up)

from ailc.controllers.rbf import even_spacing  # noqa: E402
from ailc.kernels import ailc_layout as K  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
TARGETS = {
    "reduced_vs_bare_floor": 1.3,
    "jsbsim_campaign_vs_bare_run": 1.15,
    "sweep_worker_vs_warm": 0.85,
    "thousand_vs_bare_floor": 1.25,
}


# ---------------------------------------------------------------------------------------- 1. reduced


@nb.njit(cache=True, inline="always")
def _basis(z0, z1, dims, c, iw, q, big_d, d, xi):
    """xi(z) into ``xi`` by the nearest-node recurrence of :func:`ailc.kernels.rbf.rbf_layer`, the
    same operations in the same order, on arrays of its own: centres c (nodes, dims), 1/b ``iw``,
    the spacing (q, D, d) of :func:`ailc.controllers.rbf.even_spacing`."""
    nodes = xi.shape[0]
    num = 0.0
    num += (z0 - c[0, 0]) * iw[0] * d[0]
    if dims > 1:
        num += (z1 - c[0, 1]) * iw[1] * d[1]
    jf = num / big_d
    if not jf > 0.5:
        top = 0
    elif jf >= nodes - 0.5:
        top = nodes - 1
    else:
        top = int(jf + 0.5)
    e = (z0 - c[top, 0]) * iw[0]
    s = 0.0
    ed = 0.0
    s += e * e
    ed += e * d[0]
    if dims > 1:
        e = (z1 - c[top, 1]) * iw[1]
        s += e * e
        ed += e * d[1]
    peak = math.exp(-0.5 * s)
    xi[top] = peak
    v, r = peak, math.exp(ed - 0.5 * big_d)
    for j in range(top + 1, nodes):
        v *= r
        xi[j] = v
        r *= q
    v, r = peak, math.exp(-ed - 0.5 * big_d)
    for j in range(top - 1, -1, -1):
        v *= r
        xi[j] = v
        r *= q


@nb.njit(cache=True, inline="always")
def _f(x1, x2, x3, u, gv, la, l0, ma, mq, md, m0, d1, d2, d3):
    """eq. 2 with f_i of eq. 39, as :func:`ailc.kernels.reduced.derivatives` (g/V_T given)."""
    c = math.cos(x1)
    f1 = -gv * c + l0
    f2 = gv * c - l0 - la * x2
    f3 = ma * x2 + mq * x3 + m0
    return la * x2 + f1 + d1, x3 + f2 + d2, md * u + f3 + d3


@nb.njit(cache=True)
def bare_floor(
    x,
    w,
    g,
    cn0,
    cn1,
    cn2,
    iw0,
    iw1,
    iw2,
    sp0,
    sp1,
    sp2,
    xi,
    scal,
    p,
    dtab,
    yr,
    yr_dot,
    max_x,
    max_abs_u,
    trace,
):
    """paper_tuned's trial (the AILC with the command filter, the Lyapunov P sign, the S bound, no P
    box; the reduced model by RK4, one sub-step, tabulated Delta_i, no gust) as one loop on local
    scalars: x (3,) the state, w (3, nodes) the weights, g (3, nodes) their gains, centres cn_i, 1/b
    iw_i, spacing blocks sp_i (q, D, d..), xi (3, nodes) scratch; ``scal`` = (c1, c2, c3, tau,
    filter gain, 1/Delta, P sign, S1..S3 bounds, dt, S1, S2, S3, P1, P2, G2, G5, G7, G3, G8); p the
    packed model parameters. Writes the trace's 13 columns; advances x, w and scal's estimates;
    returns the samples flown."""
    # Long: the floor is the whole trial written as one loop on purpose (no calls, no data layout)
    c1, c2, c3, tau, fgain, inv_d, sign = scal[0], scal[1], scal[2], scal[3], scal[4], scal[5], scal[6]
    s1_hi, s2_hi, s3_hi, dt = scal[7], scal[8], scal[9], scal[10]
    S1, S2, S3, P1, P2 = scal[11], scal[12], scal[13], scal[14], scal[15]
    G2, G5, G7, G3, G8 = scal[16], scal[17], scal[18], scal[19], scal[20]
    la, l0, ma, mq, md, m0 = p[0], p[1], p[2], p[3], p[4], p[5]
    gv = p[7] / p[6]
    nodes = w.shape[1]
    a1f = a2f = 0.0
    x1, x2, x3 = x[0], x[1], x[2]
    h = dt
    n_samples = yr.shape[0]
    for n in range(n_samples):
        t = n * dt
        if not (abs(x1) <= max_x[0] and abs(x2) <= max_x[1] and abs(x3) <= max_x[2]):
            return n
        _basis(x1, 0.0, 1, cn0, iw0, sp0[0], sp0[1], sp0[2:], xi[0])
        _basis(x1, x2, 2, cn1, iw1, sp1[0], sp1[1], sp1[2:], xi[1])
        _basis(x2, x3, 2, cn2, iw2, sp2[0], sp2[1], sp2[2:], xi[2])
        o0 = o1 = o2 = 0.0
        for j in range(nodes):
            o0 += w[0, j] * xi[0, j]
        for j in range(nodes):
            o1 += w[1, j] * xi[1, j]
        for j in range(nodes):
            o2 += w[2, j] * xi[2, j]
        z1 = x1 - yr[n]
        alpha1 = -o0 - inv_d * z1 * S1 - c1 * z1 + P1 * yr_dot[n]
        a1d = 0.0 if n == 0 else (alpha1 - a1f) / tau
        a1f = alpha1 if n == 0 else a1f + fgain * (alpha1 - a1f)
        z2 = x2 - alpha1
        alpha2 = -o1 - inv_d * z2 * S2 - c2 * z2 + a1d - z1
        a2d = 0.0 if n == 0 else (alpha2 - a2f) / tau
        a2f = alpha2 if n == 0 else a2f + fgain * (alpha2 - a2f)
        z3 = x3 - alpha2
        u = -o2 - inv_d * z3 * S3 - c3 * z3 + P2 * a2d - z2
        for j in range(nodes):
            w[0, j] += dt * (g[0, j] * xi[0, j] * z1)
        for j in range(nodes):
            w[1, j] += dt * (g[1, j] * xi[1, j] * z2)
        for j in range(nodes):
            w[2, j] += dt * (g[2, j] * xi[2, j] * z3)
        S1 = min(S1 + dt * (G2 * z1 * z1 * inv_d), s1_hi)
        S2 = min(S2 + dt * (G5 * z2 * z2 * inv_d), s2_hi)
        S3 = min(S3 + dt * (G7 * z3 * z3 * inv_d), s3_hi)
        P1 += dt * (sign * G3 * yr_dot[n] * z1)
        P2 += dt * (sign * G8 * a2d * z3)
        row = trace[n]
        row[0], row[1], row[2], row[3], row[4] = t, x1, x2, x3, yr[n]
        row[5], row[6], row[7], row[8] = z1, z2, z3, u
        row[9], row[10], row[11], row[12] = alpha1, alpha2, a1d, a2d
        if not abs(u) <= max_abs_u:
            scal[11], scal[12], scal[13], scal[14], scal[15] = S1, S2, S3, P1, P2
            return n + 1
        r = 2 * n
        ta0, ta1, ta2 = dtab[r, 0], dtab[r, 1], dtab[r, 2]
        tb0, tb1, tb2 = dtab[r + 1, 0], dtab[r + 1, 1], dtab[r + 1, 2]
        tc0, tc1, tc2 = dtab[r + 2, 0], dtab[r + 2, 1], dtab[r + 2, 2]
        k11, k12, k13 = _f(x1, x2, x3, u, gv, la, l0, ma, mq, md, m0, ta0, ta1, ta2)
        k21, k22, k23 = _f(
            x1 + 0.5 * h * k11,
            x2 + 0.5 * h * k12,
            x3 + 0.5 * h * k13,
            u,
            gv,
            la,
            l0,
            ma,
            mq,
            md,
            m0,
            tb0,
            tb1,
            tb2,
        )
        k31, k32, k33 = _f(
            x1 + 0.5 * h * k21,
            x2 + 0.5 * h * k22,
            x3 + 0.5 * h * k23,
            u,
            gv,
            la,
            l0,
            ma,
            mq,
            md,
            m0,
            tb0,
            tb1,
            tb2,
        )
        k41, k42, k43 = _f(
            x1 + h * k31, x2 + h * k32, x3 + h * k33, u, gv, la, l0, ma, mq, md, m0, tc0, tc1, tc2
        )
        x1 += h / 6.0 * (k11 + 2.0 * k21 + 2.0 * k31 + k41)
        x2 += h / 6.0 * (k12 + 2.0 * k22 + 2.0 * k32 + k42)
        x3 += h / 6.0 * (k13 + 2.0 * k23 + 2.0 * k33 + k43)
    x[0], x[1], x[2] = x1, x2, x3
    scal[11], scal[12], scal[13], scal[14], scal[15] = S1, S2, S3, P1, P2
    return n_samples


def bare_trial(s, plant, ctl, ref):
    """A function flying :func:`bare_floor` from the campaign's start (its arrays taken apart from the
    controller's once, not timed); returns (final x, final estimates in the controller's order,
    trace)."""
    p, unc, dtab, dt, substeps, _ = plant.kernel().params
    cfg = ctl.config
    assert (
        substeps == 1
        and cfg.derivative == "filter"
        and cfg.P1_bounds is None
        and not len(plant.kernel().params.gust)
    )
    assert len(dtab) >= 2 * len(ref) + 1
    start = ctl.state()
    ctl.begin_trial(1)
    mem, lay = ctl.mem, ctl.lay
    nodes, g0 = int(lay[K.L_NODES]), int(lay[K.L_GAIN])
    assert lay[K.L_TIME] == 0 and mem[K.S_DT] == dt and len(ctl.trace_labels) == 13
    nets = []
    for i, dims in enumerate((1, 2, 2)):
        assert lay[K.L_D1 + i] == dims and lay[K.L_EV1 + i] >= 0
        c = mem[lay[K.L_C1 + i] : lay[K.L_C1 + i] + nodes * dims].reshape(nodes, dims).copy()
        iw = mem[lay[K.L_IW1 + i] : lay[K.L_IW1 + i] + dims].copy()
        sp = mem[lay[K.L_EV1 + i] : lay[K.L_EV1 + i] + 2 + dims].copy()
        assert np.array_equal(sp, even_spacing(c, iw))
        nets.append((c, iw, sp))
    gains = mem[g0 : g0 + 3 * nodes].reshape(3, nodes).copy()
    iS, gs = 3 * nodes, g0 + 3 * nodes
    head = np.array(
        [
            mem[K.S_C1],
            mem[K.S_C2],
            mem[K.S_C3],
            mem[K.S_TAU],
            mem[K.S_FILTER_GAIN],
            mem[K.S_INV_DELTA],
            mem[K.S_P_SIGN],
            mem[K.S_S1_HI],
            mem[K.S_S2_HI],
            mem[K.S_S3_HI],
            mem[K.S_DT],
        ]
    )
    tail = mem[gs : gs + 5].copy()
    yr, yrd = np.ascontiguousarray(ref[:, 0]), np.ascontiguousarray(ref[:, 1])
    max_x = np.asarray(s.max_abs_x, dtype=float)
    trace = np.zeros((len(ref), len(ctl.trace_labels)))
    xi = np.zeros((3, nodes))
    (c0, iw0, sp0), (c1, iw1, sp1), (c2, iw2, sp2) = nets

    def trial():
        w = start[: 3 * nodes].reshape(3, nodes).copy()
        scal = np.concatenate([head, start[iS : iS + 5], tail])
        x = np.asarray(plant.reset(), dtype=float).copy()
        done = bare_floor(
            x,
            w,
            gains,
            c0,
            c1,
            c2,
            iw0,
            iw1,
            iw2,
            sp0,
            sp1,
            sp2,
            xi,
            scal,
            p,
            dtab,
            yr,
            yrd,
            max_x,
            float(s.max_abs_u),
            trace,
        )
        assert done == len(yr), done
        est = start.copy()
        est[: 3 * nodes], est[iS : iS + 5] = w.ravel(), scal[11:16]
        return x, est, trace

    return trial


def reduced_section(repeat: int) -> None:
    s, plant, ctl, ref = bench._paper_tuned()
    N = len(ref)
    loop = bench.reduced_trial(s, plant, ctl, ref, with_trace=True)

    bare, layout = bare_trial(s, plant, ctl, ref), bench.floor_trial(s, plant, ctl, ref)
    x_a, est_a, tr_a = (v.copy() for v in loop())
    x_b, est_b, tr_b = bare()
    x_c, est_c = layout()
    same = np.array_equal(x_a, x_b) and np.array_equal(est_a, est_b) and np.array_equal(tr_a, tr_b)
    same_layout = np.array_equal(x_a, x_c) and np.array_equal(est_a, est_c)
    t = bench.interleaved({"loop": loop, "bare": bare, "layout": layout}, repeat)
    print(f"1. reduced model, paper_tuned (9 nodes, {N} samples), one trial, {repeat} runs each, interleaved")

    def ns(k):
        lo, med = bench.stats(t[k], N)
        return f"{lo * 1e9:7.1f} ns/sample (median {med * 1e9:.1f})"

    print(f"   the campaign's trial (reset, compiled loop, trace): {ns('loop')}")
    print(
        f"   bare floor, no project layout (trace written):      {ns('bare')}; ends in the same state, "
        f"estimates and trace bit for bit: {'yes' if same else 'NO'}"
    )
    print(
        f"   bench.py's floor (the project's mem/lay, no trace):  {ns('layout')}; same state: "
        f"{'yes' if same_layout else 'NO'}"
    )
    print(
        f"   trial / bare floor: {bench.ratios(t['loop'], t['bare'])} (target <= "
        f"{TARGETS['reduced_vs_bare_floor']:g})"
    )
    print(f"   bench.py's floor / bare floor: {bench.ratios(t['layout'], t['bare'])}")


# ---------------------------------------------------------------------------------------- 2. JSBSim


def jsbsim_section(repeat: int) -> None:
    from ailc.flying.campaign import run_campaign
    from ailc.scenario.file import load_scenario
    from jsbsim_bridge import linearise

    os.environ[linearise.CACHE_ENV] = ""  # the linearisation kept in this process only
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
            total = 0.0
            run = fdm.run
            for _ in range(K_):
                plant.reset()
                total += bench.timed(lambda: [run() for _ in range(N)])
            return total

        t = {"warm": [], "cold": [], "bare": []}
        campaign()  # warms caches, compiles, keeps the linearisation
        for r in range(repeat):
            t["warm"].append(bench.timed(campaign))
            t["cold"].append(bench.timed(cold))
            t["bare"].append(bare())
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
        print(f"   {'':10s} start: {plant.start_rule}")
        plant.close()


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
    ap.add_argument("--repeat", type=int, default=7, help="runs of each side of a ratio (default 7)")
    ap.add_argument("--reduced", action="store_true", help="section 1 only")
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
    if not args.jsbsim:
        reduced_section(args.repeat)
    if not args.reduced:
        jsbsim_section(args.repeat)
    return 0


if __name__ == "__main__":
    sys.exit(main())
