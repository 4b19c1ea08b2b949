"""Speed and memory figures, measured in one run (the machine is shared: compare ratios).

    python benchmarks/bench.py [--repeat N]

Prints:
1. the reduced model's closed-loop cost per sample (controller + RK4 plant, the cached compiled
   trial loop) against its floor: the best hand-written loop of the same arithmetic
   (benchmarks/floor.py, checked to end in the same state, estimates and trace bit for bit);
   the cost per RBF node per sample for 9 to 250 nodes; and a bare JSBSim ``fdm.run()``
   step on the 737 for scale;
2. (whole campaigns in fresh processes, start-up, checkpoints and figures: benchmarks/campaigns.py)
3. a closed-loop JSBSim trial (bridge + controller, the trial loop as campaigns fly it: compiled
   end to end, JSBSim through its C++ entry points) against a bare ``fdm.run()`` loop of the
   same number of steps on the same trimmed FDM (the issue's floor), and against the real
   floor, JSBSim alone: a compiled loop of the same bare ``FGFDMExec::Run()`` calls; the
   re-trim excluded from all and reported apart; and the Python I/O path the bridge falls back
   to (``jsbsim_bridge.kernel.NATIVE = False``) against the same floors.

Every per-step figure is printed with its floor and the ratio; each side is measured several
times, interleaved, as the CPU time of this thread (a shared machine's other processes preempt
it without counting, though they still share caches and clocks), and the minimum and the
median are given, of each side and of the ratios of the interleaved pairs.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))

import floor  # noqa: E402  (the floors: the best hand-written code of the same arithmetic)

REPO = Path(__file__).resolve().parents[1]
TARGETS = {"reduced_vs_floor": 1.3, "jsbsim_closed_loop_ratio": 1.2}
NODES = (9, 27, 63, 125, 250)


def best_of(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.thread_time()
        fn()
        best = min(best, time.thread_time() - t0)
    return best


def _paper_tuned(nodes: int | None = None):
    """paper_tuned's scenario, plant, controller and reference; ``nodes``: networks of that many
    nodes (gains 0.1 and initial weights 0 beyond the scenario's nine)."""
    from ailc.flying.assembly import build_controller, build_plant
    from ailc.scenario.file import load_scenario

    s = load_scenario(REPO / "scenarios" / "paper_tuned.yaml")
    if nodes is not None:
        raw = yaml.safe_load((REPO / "scenarios" / "paper_tuned.yaml").read_text())["controller"]
        edit = {"controller.rbf.nodes": nodes}
        for g in ("G1", "G4", "G6"):
            edit[f"controller.{g}"] = (raw[g] + [0.1] * nodes)[:nodes]
        for w in ("w1", "w2", "w3"):
            edit[f"controller.initial.{w}"] = (raw["initial"][w] + [0.0] * nodes)[:nodes]
        s = s.with_overrides(edit)
    plant = build_plant(s, None)
    ctl = build_controller(s, plant.facts())
    N = s.n_samples
    ref = np.ascontiguousarray(s.reference.sample(np.arange(N) * s.dt)[:, :2])
    return s, plant, ctl, ref


def reduced_trial(s, plant, ctl, ref, with_trace: bool = False):
    """A function flying one paper_tuned trial as the campaign does (reset, the cached compiled loop)
    from the same start each time; returns (final x, final estimates), and the trace after them
    when ``with_trace``."""
    from ailc.flying.trial import SampledTrial

    N = len(ref)
    trace, telem = np.zeros((N, len(ctl.trace_labels))), np.zeros((N, 0))
    start = ctl.state()

    def trial():
        ctl.load_state(start)
        ctl.begin_trial(1)
        done, code, _, _ = SampledTrial()(plant, ctl, ref, s.max_abs_u, s.max_abs_x, trace, telem)
        assert done == N and code == 0, (done, code)
        out = plant.kernel().handle.copy(), ctl.state()
        return (*out, trace) if with_trace else out

    return trial


def timed(fn) -> float:
    """The CPU time (s) of this thread in fn(): a neighbour's load on the shared machine preempts
    the process without counting (it still slows the caches and clocks both sides share)."""
    t0 = time.thread_time()
    fn()
    return time.thread_time() - t0


def interleaved(fns: dict, repeat: int) -> dict:
    """Each function's times over ``repeat`` rounds, one call of each per round (the first round
    warms the caches and is not counted)."""
    out = {k: [] for k in fns}
    for r in range(repeat + 1):
        for k, fn in fns.items():
            t = timed(fn)
            if r:
                out[k].append(t)
    return out


def stats(times: list[float], per: float) -> tuple[float, float]:
    return min(times) / per, statistics.median(times) / per


def ratios(a: list[float], b: list[float]) -> str:
    """The ratio a/b: of the minima, of the medians, and the min and median of the ratios of each
    interleaved pair."""
    pairs = [x / y for x, y in zip(a, b)]
    med = statistics.median(a) / statistics.median(b)
    return (
        f"ratio of minima {min(a) / min(b):.3f}, of medians {med:.3f}, "
        f"pairwise min {min(pairs):.3f} median {statistics.median(pairs):.3f}"
    )


def reduced_section(repeat: int) -> None:
    s, plant, ctl, ref = _paper_tuned()
    N = len(ref)
    trial, bare = reduced_trial(s, plant, ctl, ref, with_trace=True), floor.floor_trial(s, plant, ctl, ref)
    x_a, est_a, tr_a = (v.copy() for v in trial())
    x_b, est_b, tr_b = bare()
    same = np.array_equal(x_a, x_b) and np.array_equal(est_a, est_b) and np.array_equal(tr_a, tr_b)
    t = interleaved({"loop": trial, "floor": bare}, repeat)
    (lo, med), (flo, fmed) = stats(t["loop"], N), stats(t["floor"], N)
    print(
        f"   closed loop (paper_tuned, 9 nodes, {N} samples): {lo * 1e9:7.1f} ns/sample (median "
        f"{med * 1e9:.1f})"
    )
    print(
        f"   floor (benchmarks/floor.py), trace written:     {flo * 1e9:7.1f} ns/sample (median "
        f"{fmed * 1e9:.1f}); ends in the same state, estimates and trace bit for bit: "
        f"{'yes' if same else 'NO'}"
    )
    print(f"   {ratios(t['loop'], t['floor'])} (target <= {TARGETS['reduced_vs_floor']:g})")
    red = lo
    print(f"   cost per RBF node ({repeat} runs each; the slope between node counts, 3 networks):")
    per = {}
    for nodes in NODES:
        s, plant, ctl, ref = _paper_tuned(nodes)
        trial, bare = reduced_trial(s, plant, ctl, ref), floor.floor_trial(s, plant, ctl, ref)
        t = interleaved({"loop": trial, "floor": bare}, repeat)
        per[nodes] = (stats(t["loop"], N)[0], stats(t["floor"], N)[0])
    for nodes in NODES:
        lo, flo = per[nodes]
        slope = (
            ""
            if nodes == NODES[0]
            else (
                f"; per node {(lo - per[NODES[0]][0]) / (3 * (nodes - NODES[0])) * 1e9:5.2f} ns "
                f"(floor {(flo - per[NODES[0]][1]) / (3 * (nodes - NODES[0])) * 1e9:5.2f})"
            )
        )
        print(
            f"     {nodes:4d} nodes: {lo * 1e9:8.1f} ns/sample, floor {flo * 1e9:8.1f}, "
            f"ratio {lo / flo:.3f}"
            f"{slope}"
        )
    return red


def jsbsim_plant(profile: str, dt: float = 1 / 120):
    from jsbsim_bridge.plant import JSBSimPlant

    return JSBSimPlant.from_config(
        {"aircraft": str(REPO / "aircraft" / profile)}, dt=dt, run_dir=None, source="bench"
    )


def bare_run_seconds(plant, n: int, repeat: int, compiled: bool | str = False) -> list[float]:
    """Per-step cost (s) of a bare ``fdm.run()`` loop of ``n`` steps from the trimmed state (or,
    ``compiled``, of ``FGFDMExec::Run()`` called from compiled code; "io": that with the closed
    loop's property I/O through the same C++ entry points, :func:`_native_io_loop`), one entry per
    repeat. The
    re-trim before each loop is not timed, as in :func:`closed_loop_seconds` (timing it on one
    side only flattered the closed-loop ratio)."""
    from jsbsim_bridge import native

    fdm = plant.fdm
    times = []
    for _ in range(repeat):
        plant.reset()
        if compiled == "io":
            io, loop = plant.kernel().handle.io, _native_io_loop()
            times.append(timed(lambda: loop(io, n)) / n)
            continue
        if compiled:
            run_n, pointer = _native_run_loop(), native.fdm_pointer(fdm)
            times.append(timed(lambda: run_n(pointer, n)) / n)
            continue
        run = fdm.run
        t0 = time.thread_time()
        for _ in range(n):
            run()
        times.append((time.thread_time() - t0) / n)
    return times


@functools.lru_cache(maxsize=None)
def _native_io_loop():
    """A compiled loop of ``n`` steps of JSBSim's own work in a closed-loop step: the elevator and
    throttle properties set (to the values they hold), ``FGFDMExec::Run()``, the seven properties
    read, through the bridge's pointers (jsbsim_bridge.layout I_*): what is left when the
    controller and the bridge's arithmetic are taken away."""
    from jsbsim_bridge import native
    from jsbsim_bridge.layout import I_ELEVATOR, I_FDM, I_READ, I_THROTTLE

    @nb.njit
    def loop(io, n):
        acc = 0.0
        if n == 0:
            return acc
        el = native.get_double(io[I_ELEVATOR])
        thr = native.get_double(io[I_THROTTLE])
        for _ in range(n):
            native.set_double(io[I_ELEVATOR], el)
            for i in range(I_THROTTLE, io.shape[0]):
                native.set_double(io[i], thr)
            native.run(io[I_FDM])
            for r in range(I_READ, I_THROTTLE):
                acc += native.get_double(io[r])
        return acc

    loop(np.zeros(1, dtype=np.intp)[:0], 0)
    return loop


@functools.lru_cache(maxsize=None)
def _native_run_loop():
    """A compiled loop of ``n`` bare ``FGFDMExec::Run()`` calls (compiled here, not timed)."""
    from jsbsim_bridge import native

    @nb.njit
    def run_n(fdm, n):
        for _ in range(n):
            native.run(fdm)

    run_n(0, 0)
    return run_n


def closed_loop_seconds(
    plant, scenario_file: Path, n: int, repeat: int, native: bool = True
) -> tuple[list[float], float]:
    """Per-step cost (s) of a closed-loop trial on ``plant`` (the trial loop as a campaign flies it,
    :func:`ailc.flying.trial.fly`, after an untimed reset; ``native`` False: the Python I/O path), one
    entry per repeat, and the re-trim's own cost (s, best of ``repeat``)."""
    from ailc.flying.assembly import build_controller
    from ailc.flying.trial import fly
    from ailc.scenario.file import load_scenario
    from jsbsim_bridge import kernel

    s = load_scenario(scenario_file)
    ctl = build_controller(s, plant.facts())
    ctl.set_state_bounds(s.max_abs_x)
    ref = s.reference.with_offset(float(plant.reset()[0])).sample(np.arange(n) * s.dt)[:, :2]
    trace, telem = np.zeros((n, len(ctl.trace_labels))), np.zeros((n, len(plant.telemetry_labels)))
    start = ctl.state()
    times = []
    kernel.NATIVE = native
    try:
        for _ in range(repeat + 1):  # the first flight warms the caches and is not counted
            ctl.load_state(start)
            ctl.begin_trial(1)
            x = np.asarray(plant.reset(), dtype=float).copy()
            p, c = plant.kernel(), ctl.kernel()
            assert (p.step is kernel.step_native) == native
            t0 = time.thread_time()
            done, code = fly(p, c, x, ref, s.dt, s.max_abs_u, trace, telem)
            times.append((time.thread_time() - t0) / n)
            assert done == n and code == 0, (done, code)
    finally:
        kernel.NATIVE = True
    return times[1:], best_of(plant.reset, repeat)


def main() -> int:
    ap = argparse.ArgumentParser(description="AILC speed and memory benchmark")
    ap.add_argument("--repeat", type=int, default=7, help="runs of each side of a ratio (default 7)")
    ap.add_argument("--jsbsim", action="store_true", help="section 3 only")
    args = ap.parse_args()
    if args.jsbsim:
        jsbsim_section(args, jsbsim_plant("737.yaml"))
        return 0

    print(
        f"1. reduced model: cost per closed-loop sample against its floor ({args.repeat} runs each, "
        "interleaved)"
    )
    red = reduced_section(args.repeat)
    p737 = jsbsim_plant("737.yaml")
    bare = min(bare_run_seconds(p737, 2400, args.repeat))
    print(
        f"   for scale: a bare JSBSim fdm.run() on the 737 at 120 Hz costs {bare * 1e6:.3f} us, "
        f"{bare / red:.0f}x a reduced-model closed-loop sample (9 nodes)"
    )

    jsbsim_section(args, p737)
    return 0


def jsbsim_section(args, p737) -> None:
    from ailc.scenario.file import load_scenario

    print(
        "3. JSBSim closed-loop trial vs bare loops of the same steps on the same trimmed FDM, re-trim "
        f"excluded from all and reported apart ({args.repeat} runs each, interleaved)"
    )
    for profile, scen in (("737.yaml", "jsbsim_737.yaml"), ("A320.yaml", "jsbsim_A320.yaml")):
        f = REPO / "scenarios" / scen
        if not f.exists():
            print(f"   {scen}: not present, skipped")
            continue
        plant = p737 if profile == "737.yaml" else jsbsim_plant(profile)
        n = load_scenario(f).n_samples
        t: dict[str, list[float]] = {"closed": [], "python_io": [], "bare": [], "bare_native": [], "io": []}
        retrim = []
        for _ in range(args.repeat):  # interleaved, so that a load on the machine hits both sides alike
            c, r = closed_loop_seconds(plant, f, n, 1)
            t["closed"] += c
            retrim.append(r)
            t["python_io"] += closed_loop_seconds(plant, f, n, 1, native=False)[0]
            t["bare"] += bare_run_seconds(plant, n, 1)
            t["bare_native"] += bare_run_seconds(plant, n, 1, compiled=True)
            t["io"] += bare_run_seconds(plant, n, 1, compiled="io")

        def us(k):
            return f"{min(t[k]) * 1e6:.2f} us/step (median {statistics.median(t[k]) * 1e6:.2f})"

        print(
            f"   {profile:10s} {n} steps: closed loop {us('closed')}; floors: bare fdm.run() loop in "
            f"Python {us('bare')}, bare Run() loop compiled {us('bare_native')}"
        )
        print(
            f"   {'':10s} closed / bare fdm.run(): {ratios(t['closed'], t['bare'])} (target <= "
            f"{TARGETS['jsbsim_closed_loop_ratio']:g})"
        )
        print(
            f"   {'':10s} closed / bare Run() compiled (JSBSim alone): "
            f"{ratios(t['closed'], t['bare_native'])}"
        )
        print(
            f"   {'':10s} JSBSim's own work in a closed-loop step (Run() and the same property sets and "
            f"reads, compiled) {us('io')}: / bare Run() compiled {ratios(t['io'], t['bare_native'])}; "
            f"closed / it (the project's own: controller, bridge arithmetic, loop) "
            f"{ratios(t['closed'], t['io'])}"
        )
        print(
            f"   {'':10s} the Python I/O path (the fallback) {us('python_io')}: / bare fdm.run() "
            f"{ratios(t['python_io'], t['bare'])}"
        )
        print(
            f"   {'':10s} apart: the re-trim before each trial costs "
            f"{min(retrim) * 1e3:.2f} ms more ({min(retrim) / (n * min(t['bare'])):.3f} of the bare loop)"
        )
        if plant is not p737:
            plant.close()
    p737.close()


if __name__ == "__main__":
    sys.exit(main())
