"""Speed and memory figures, measured in one run (the machine is shared: compare ratios).

    python benchmarks/bench.py [--quick]

Prints:
1. the reduced model's closed-loop cost per sample (controller + RK4 plant, compiled loop),
   against a bare JSBSim ``fdm.run()`` step on the 737 measured in the same run;
2. the wall time and peak memory (max RSS) of whole campaigns, each in a fresh process,
   including numba's start-up: the paper preset (it stops in trial 2), paper_tuned at 100 and
   400 trials (peak memory must not grow with the number of trials), and the paper's 10 kHz
   sample rate over 400 trials (25 million closed-loop samples);
3. a closed-loop JSBSim trial (bridge + controller, Python loop) against a bare ``fdm.run()``
   loop of the same number of steps on the same aircraft.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
TARGETS = {"campaign_s": 20.0, "reduced_vs_jsbsim_step": 4.0, "jsbsim_closed_loop_ratio": 1.3}


def best_of(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def reduced_step_seconds(repeat: int) -> tuple[float, int]:
    from ailc.campaign import build_controller
    from ailc.scenario import build_plant, load_scenario
    from ailc.trial import run_trial

    s = load_scenario(REPO / "scenarios" / "paper_tuned.yaml")
    plant = build_plant(s, None)
    ctl = build_controller(s, plant.facts())
    N = s.n_samples
    ref = np.ascontiguousarray(s.reference.sample(np.arange(N) * s.dt)[:, :2])
    trace, telem = np.zeros((N, len(ctl.trace_labels))), np.zeros((N, 0))

    def trial():
        ctl.load_state(start)
        ctl.begin_trial(1)
        done, code, _ = run_trial(plant, ctl, ref, s.max_abs_u, s.max_abs_x, trace, telem)
        assert done == N and code == 0, (done, code)

    start = ctl.state()
    trial()  # compile / load the cache
    return best_of(trial, repeat) / N, N


def jsbsim_plant(profile: str, dt: float = 1 / 120):
    from jsbsim_bridge.plant import JSBSimPlant
    return JSBSimPlant.from_config({"aircraft": str(REPO / "aircraft" / profile)}, dt=dt, run_dir=None,
                                   source="bench")


def bare_run_seconds(plant, n: int, repeat: int) -> list[float]:
    """Per-step cost (s) of a bare ``fdm.run()`` loop of ``n`` steps from the trimmed state, one
    entry per repeat. The re-trim before each loop is not timed, as in :func:`closed_loop_seconds`
    (timing it on one side only flattered the closed-loop ratio)."""
    fdm = plant.fdm
    times = []
    for _ in range(repeat):
        plant.reset()
        run = fdm.run
        t0 = time.perf_counter()
        for _ in range(n):
            run()
        times.append((time.perf_counter() - t0) / n)
    return times


def closed_loop_seconds(plant, scenario_file: Path, n: int, repeat: int) -> tuple[list[float], float]:
    """Per-step cost (s) of a closed-loop trial on ``plant`` (the trial loop, as run_trial flies
    it, without the re-trim), one entry per repeat, and the re-trim's own cost (s)."""
    from ailc.campaign import build_controller
    from ailc.scenario import load_scenario
    from ailc.trial import fly_trial

    s = load_scenario(scenario_file)
    ctl = build_controller(s, plant.facts())
    ctl.set_state_bounds(s.max_abs_x)
    ref = s.reference.with_offset(float(plant.reset()[0])).sample(np.arange(n) * s.dt)
    yr, yrd = ref[:, 0].tolist(), ref[:, 1].tolist()
    trace, telem = np.zeros((n, len(ctl.trace_labels))), np.zeros((n, len(plant.telemetry_labels)))
    start = ctl.state()
    times = []
    for _ in range(repeat + 1):       # the first flight warms the caches and is not counted
        ctl.load_state(start)
        ctl.begin_trial(1)
        x = plant.reset()
        p, c = plant.kernel(), ctl.kernel()
        t0 = time.perf_counter()
        done, code = fly_trial.py_func(*p, *c, x, yr, yrd, s.dt, s.max_abs_u, trace, telem)
        times.append((time.perf_counter() - t0) / n)
        assert done == n and code == 0, (done, code)
    return times[1:], best_of(plant.reset, repeat)


def campaign(scenario: Path, trials: int | None = None, edit: dict | None = None) -> tuple[float, float, int]:
    """Run ``ailc run`` in a fresh process; return (wall s, peak RSS MiB, exit status)."""
    with tempfile.TemporaryDirectory() as tmp:
        src = scenario
        if edit:
            data = yaml.safe_load(scenario.read_text())
            for path, value in edit.items():
                d = data
                *head, last = path.split(".")
                for k in head:
                    d = d[k]
                d[last] = value
            src = Path(tmp) / scenario.name
            src.write_text(yaml.safe_dump(data))
        cmd = [sys.executable, "-m", "ailc", "run", str(src), "--quiet", "--out", str(Path(tmp) / "run")]
        if trials:
            cmd += ["--trials", str(trials)]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=REPO)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        return wall, usage.ru_maxrss / 1024, os.waitstatus_to_exitcode(status)


def main() -> int:
    ap = argparse.ArgumentParser(description="AILC speed and memory benchmark")
    ap.add_argument("--quick", action="store_true", help="skip the 25-million-sample campaign")
    args = ap.parse_args()

    print("1. cost per closed-loop sample (best of 5)")
    red, n_red = reduced_step_seconds(5)
    p737 = jsbsim_plant("737.yaml")
    bare = min(bare_run_seconds(p737, 2400, 5))
    print(f"   reduced model, controller + RK4 (paper_tuned, {n_red} samples): {red * 1e6:8.3f} us")
    print(f"   bare JSBSim fdm.run(), 737 at 120 Hz:                           {bare * 1e6:8.3f} us")
    print(f"   ratio JSBSim / reduced closed loop: {bare / red:.1f}x "
          f"(target >= {TARGETS['reduced_vs_jsbsim_step']:g}x)")

    print("2. campaigns (fresh process each: wall time includes start-up and file output)")
    runs = [
        ("paper.yaml (as printed; stops in trial 2)", REPO / "scenarios" / "paper.yaml", None, None),
        ("paper_tuned.yaml, 100 trials", REPO / "scenarios" / "paper_tuned.yaml", 100, None),
        ("paper_tuned.yaml, 400 trials", REPO / "scenarios" / "paper_tuned.yaml", 400, None),
    ]
    if not args.quick:
        runs.append(("paper_tuned at the paper's 10 kHz, 400 trials", REPO / "scenarios" / "paper_tuned.yaml",
                     400, {"time.dt": 0.0001}))
    peaks = {}
    for label, path, trials, edit in runs:
        wall, rss, code = campaign(path, trials, edit)
        peaks[label] = rss
        print(f"   {label:48s} {wall:7.2f} s  peak RSS {rss:6.1f} MiB  exit {code}")
    a, b = peaks["paper_tuned.yaml, 100 trials"], peaks["paper_tuned.yaml, 400 trials"]
    print(f"   peak memory 400 vs 100 trials: {b / a:.3f}x (must not grow with K); "
          f"target campaign < {TARGETS['campaign_s']:g} s")

    print("3. JSBSim closed-loop trial vs bare fdm.run() loop, same aircraft, same steps, re-trim excluded "
          "from both (7 runs each, interleaved)")
    for profile, scen in (("737.yaml", "jsbsim_737.yaml"), ("A320.yaml", "jsbsim_A320.yaml")):
        f = REPO / "scenarios" / scen
        if not f.exists():
            print(f"   {scen}: not present, skipped")
            continue
        plant = p737 if profile == "737.yaml" else jsbsim_plant(profile)
        from ailc.scenario import load_scenario
        s = load_scenario(f)
        n = s.n_samples
        closed, bare_n, retrim = [], [], []
        for _ in range(7):             # interleaved, so that a load on the machine hits both sides alike
            c, r = closed_loop_seconds(plant, f, n, 1)
            closed += c
            retrim.append(r)
            bare_n += bare_run_seconds(plant, n, 1)
        lo, med = min(closed) / min(bare_n), statistics.median(closed) / statistics.median(bare_n)
        print(f"   {profile:10s} {n} steps: closed loop {min(closed) * 1e6:.2f} us/step (median "
              f"{statistics.median(closed) * 1e6:.2f}), bare {min(bare_n) * 1e6:.2f} us/step (median "
              f"{statistics.median(bare_n) * 1e6:.2f})")
        print(f"   {'':10s} ratio of minima {lo:.3f}, of medians {med:.3f} (target <= "
              f"{TARGETS['jsbsim_closed_loop_ratio']:g}); the re-trim before each trial costs "
              f"{min(retrim) * 1e3:.2f} ms more ({min(retrim) / (n * min(bare_n)):.3f} of the bare loop)")
        if plant is not p737:
            plant.close()
    p737.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
