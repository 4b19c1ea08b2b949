"""Start-up and whole-campaign figures, measured in one run (the machine is shared: compare ratios).

    python benchmarks/campaigns.py [--quick] [--repeat N]

Prints, each with min and median of ``--repeat`` runs where it is repeated:
1. whole campaigns, each in a fresh process (wall time with start-up and file output, peak RSS):
   the paper preset (stops in trial 2), paper_tuned at 100 and 400 trials (target <= 3 s; peak
   memory must not grow with the number of trials) and at the paper's 10 kHz over 400 trials
   (25 million samples; target <= 10 s; skipped with --quick); first, while this process is
   small (a child's peak RSS counts what it shares with its parent before exec);
2. ``ailc validate scenarios/paper_tuned.yaml`` in a fresh process (target <= 0.3 s), beside a
   bare ``python -c "import numpy, yaml"`` (what no command goes below; validate imports no
   numba, whose import alone is ~0.3 s: checked here) and ``import numpy, numba`` (the floor of
   a command that flies a trial);
3. ``ailc run paper_tuned --trials 1`` in a fresh process with a warm numba cache (target <= 1.5 s),
   and what its figures cost in that process;
4. the share of the trial compute the run folder's store takes: the same campaign
   (paper_tuned, 200 trials) in one process, interleaved, in memory and into a run folder with
   checkpoints by time, off (trial 1 and the end only) and after every trial (the policy before
   issue 12); the checkpoints' share is by time against off (target <= 5%);
5. the run figures of a trial 100 times longer (628,300 samples against 6,283): thinned (as the
   report draws them) and not (target: less than 5x the short trial's).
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
SCENARIO = REPO / "scenarios" / "paper_tuned.yaml"
#: a fresh ``ailc`` process that reports on stderr what its figures took (s)
PROBE = """import sys, time
from ailc.cli import main
import ailc.reports.run as R
write = R.write_figures
def timed(d, f):
    t0 = time.perf_counter()
    out = write(d, f)
    sys.stderr.write(f"FIGURES {time.perf_counter() - t0}\\n")
    return out
R.write_figures = timed
"""
TARGETS = {
    "validate_s": 0.3,
    "run1_s": 1.5,
    "store_share": 0.05,
    "long_figures": 5.0,
    "campaign_s": 3.0,
    "campaign_10khz_s": 10.0,
}


def fresh(args: list[str], cwd: Path = REPO) -> tuple[float, float, int]:
    """Run ``python args`` in a fresh process; (wall s, peak RSS MiB, exit status)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, *args], cwd=cwd, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    return time.perf_counter() - t0, usage.ru_maxrss / 1024, os.waitstatus_to_exitcode(status)


def stats(xs: list[float]) -> str:
    return f"min {min(xs):6.3f} s, median {statistics.median(xs):6.3f} s"


def edited(scenario: Path, tmp: Path, edit: dict | None) -> Path:
    """``scenario`` with dotted keys set (a copy in ``tmp``), or itself."""
    if not edit:
        return scenario
    data = yaml.safe_load(scenario.read_text())
    for path, value in edit.items():
        d = data
        *head, last = path.split(".")
        for k in head:
            d = d[k]
        d[last] = value
    out = tmp / scenario.name
    out.write_text(yaml.safe_dump(data))
    return out


def startup(repeat: int) -> None:
    print("2. ailc validate in a fresh process")
    bare, jit, val = [], [], []
    for _ in range(repeat):  # interleaved: a load on the machine hits them alike
        bare.append(fresh(["-c", "import numpy, yaml"])[0])
        jit.append(fresh(["-c", "import numpy, numba"])[0])
        wall, _, code = fresh(["-m", "ailc", "validate", str(SCENARIO)])
        assert code == 0, code
        val.append(wall)
    lean = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys\nfrom ailc.cli import main\n"
            f"main(['validate', {str(SCENARIO)!r}])\nprint('numba' in sys.modules)",
        ],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()[-1]
    print(f"   import numpy, yaml (the floor):   {stats(bare)}")
    print(f"   import numpy, numba:              {stats(jit)}")
    print(
        f"   ailc validate paper_tuned:        {stats(val)}   (target <= {TARGETS['validate_s']:g} s; "
        f"imports numba: {lean})"
    )

    print("3. ailc run paper_tuned --trials 1, fresh process, warm numba cache")
    with tempfile.TemporaryDirectory() as tmp:
        cmd = ["-m", "ailc", "run", str(SCENARIO), "--trials", "1", "--quiet", "--out", str(Path(tmp) / "r")]
        assert fresh(cmd)[2] == 0  # warms the cache
        runs = [fresh(cmd)[0] for _ in range(repeat)]
        probe = PROBE + f"sys.exit(main({cmd[2:]!r}))\n"
        figs = []
        for _ in range(repeat):
            out = subprocess.run([sys.executable, "-c", probe], cwd=REPO, capture_output=True, text=True)
            figs += [float(line.split()[1]) for line in out.stderr.splitlines() if line.startswith("FIGURES")]
    print(f"   ailc run --trials 1:              {stats(runs)}   (target <= {TARGETS['run1_s']:g} s)")
    print(f"   of which its 8 figures:           {stats(figs)}")


def store_share(trials: int, repeat: int) -> None:
    import ailc.flying.store
    from ailc.flying.campaign import run_campaign
    from ailc.scenario.file import load_scenario

    print(f"4. the store's share of the trial compute (paper_tuned, {trials} trials, in one process)")
    s = load_scenario(SCENARIO).with_overrides({"trials": trials})
    run_campaign(s.with_overrides({"trials": 2}))  # compile / load the cache
    every = ailc.flying.store.CHECKPOINT_EVERY_S
    policies = {"off": float("inf"), "by time": every, "every trial": 0.0}
    mem, disk = [], {k: [] for k in policies}
    for _ in range(repeat):  # interleaved
        t0 = time.perf_counter()
        run_campaign(s)
        mem.append(time.perf_counter() - t0)
        for name, policy in policies.items():
            ailc.flying.store.CHECKPOINT_EVERY_S = policy
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                run_campaign(s, Path(tmp) / "r")
                disk[name].append(time.perf_counter() - t0)
        ailc.flying.store.CHECKPOINT_EVERY_S = every

    def share(xs, base):
        return (
            f"{100 * (min(xs) - min(base)) / min(mem):5.1f}% (of minima), "
            f"{100 * (statistics.median(xs) - statistics.median(base)) / statistics.median(mem):5.1f}% "
            "(of medians)"
        )

    print(f"   in memory (no store): {stats(mem)}")
    print(
        f"   the run folder's store (rows, 2 kept traces, checkpoints by time), against memory: "
        f"{share(disk['by time'], mem)}"
    )
    print(
        f"   its checkpoints by time ({every:g} s), against checkpoints off (trial 1 and the end only): "
        f"{share(disk['by time'], disk['off'])}  (target <= {100 * TARGETS['store_share']:g}%)"
    )
    print(
        f"   a checkpoint after every trial (the policy before), against off: "
        f"{share(disk['every trial'], disk['off'])}"
    )


def long_figures(repeat: int) -> None:
    import ailc.reports.figures as F
    from ailc.flying.campaign import run_campaign
    from ailc.reports.run import run_figures
    from ailc.scenario.file import load_scenario

    print("5. run figures of a trial 100x longer (fig08/fig09: reference, output, z1, u over the trial)")
    s = load_scenario(SCENARIO).with_overrides({"trials": 1})
    r = run_campaign(s)
    short, thinned = r.traces[1], F.envelope
    n = short.data.shape[0]
    long_data = np.tile(short.data, (100, 1))  # the trial flown 100 times over, one after another
    long_data[:, 0] = np.arange(len(long_data)) * s.dt
    cases = {}
    for label, data in (("short", short.data), ("long", long_data)):
        r.traces[1] = type(short)(1, data, short.labels, np.zeros((len(data), 0)), ())
        figs = [f for f in run_figures(r) if f.name.startswith(("fig08", "fig09"))]
        for thin in (True, False):
            F.envelope = thinned if thin else (lambda x, y, buckets=0: (x, y))
            times = []
            for _ in range(repeat):
                with tempfile.TemporaryDirectory() as tmp:
                    t0 = time.perf_counter()
                    F.write_figures(Path(tmp), figs)
                    times.append(time.perf_counter() - t0)
            cases[label, thin] = times
    F.envelope = thinned
    for thin in (True, False):
        a, b = cases["short", thin], cases["long", thin]
        lo, med = min(b) / min(a), statistics.median(b) / statistics.median(a)
        print(
            f"   {'thinned' if thin else 'full data':9s}: {n} samples {stats(a)}; {100 * n} samples "
            f"{stats(b)}; long/short x{lo:.2f} (of minima), x{med:.2f} (of medians)"
        )
    print(f"   target: long/short < {TARGETS['long_figures']:g} (thinned)")


def campaigns(quick: bool, repeat: int) -> None:
    print("1. campaigns, each in a fresh process (wall time with start-up and file output; peak RSS)")
    runs = [
        ("paper.yaml (as printed; stops in trial 2)", REPO / "scenarios" / "paper.yaml", None, None),
        ("paper_tuned.yaml, 100 trials", SCENARIO, 100, None),
        ("paper_tuned.yaml, 400 trials", SCENARIO, 400, None),
    ]
    if not quick:
        runs.append(("paper_tuned at the paper's 10 kHz, 400 trials", SCENARIO, 400, {"time.dt": 0.0001}))
    peaks = {}
    for label, path, trials, edit in runs:
        walls = []
        for _ in range(repeat if "10 kHz" not in label else max(1, repeat // 2)):
            with tempfile.TemporaryDirectory() as tmp:
                src = edited(path, Path(tmp), edit)
                cmd = ["-m", "ailc", "run", str(src), "--quiet", "--out", str(Path(tmp) / "run")]
                wall, rss, code = fresh(cmd + (["--trials", str(trials)] if trials else []))
                walls.append(wall)
                peaks[label] = rss
        print(f"   {label:48s} {stats(walls)}  peak RSS {rss:6.1f} MiB  exit {code}")
    a, b = peaks["paper_tuned.yaml, 100 trials"], peaks["paper_tuned.yaml, 400 trials"]
    print(
        f"   peak memory 400 vs 100 trials: {b / a:.3f}x (must not grow with K); targets: paper_tuned 400 "
        f"<= {TARGETS['campaign_s']:g} s, 10 kHz <= {TARGETS['campaign_10khz_s']:g} s"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description="start-up and whole-campaign benchmark")
    ap.add_argument("--quick", action="store_true", help="skip the 25-million-sample campaign")
    ap.add_argument("--repeat", type=int, default=5, help="runs of each measurement (default 5)")
    args = ap.parse_args()
    campaigns(args.quick, max(1, args.repeat // 2))
    startup(args.repeat)
    store_share(200, max(2, args.repeat // 2))
    long_figures(max(2, args.repeat // 2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
