"""Which of paper_tuned's changes are needed? Remove each one in turn and fly 400 trials.

Prints one row per variant: trials flown, where it stopped, max|z1| first -> last, and the
learning bar (docs/DESIGN.md, "Ablation"). About a minute on 2 cores.

    python benchmarks/ablation_paper_tuned.py [--trials N]
"""

from __future__ import annotations

import argparse
import copy
import sys
import tempfile
from pathlib import Path

import yaml

from ailc.campaign import run_campaign
from ailc.diagnosis import diagnose
from ailc.scenario import parse_scenario

REPO = Path(__file__).resolve().parents[1]


def variants(base: dict) -> dict[str, dict]:
    def edit(fn):
        d = copy.deepcopy(base)
        fn(d)
        return d

    c = "controller"
    return {
        "paper_tuned (all five changes)": base,
        "P-law sign as printed": edit(lambda d: d[c].update(p_law_sign="as_printed")),
        "no floor on Delta_k (1/k^2)": edit(lambda d: d[c]["delta_k"].update(floor=0.0)),
        "no S_hat bound": edit(lambda d: d[c].pop("projection")),
        "reference not faded in (sin t)": edit(lambda d: d["reference"].pop("ramp_tau")),
        "command filter tau = 10 ms": edit(lambda d: d[c]["derivative"].update(tau=0.01)),
        "sampled at 10 kHz": edit(lambda d: d["time"].update(dt=0.0001)),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=400)
    args = ap.parse_args()
    base = yaml.safe_load((REPO / "scenarios" / "paper_tuned.yaml").read_text())
    base["trials"] = args.trials
    print(f"{'variant':34s} {'trials':>7s} {'stopped':>8s} {'max|z1| first':>14s} {'last':>10s} {'ratio':>7s} "
          f"{'u growth':>9s}  bar")
    for name, data in variants(base).items():
        s = parse_scenario(data, name)
        with tempfile.TemporaryDirectory() as tmp:
            res = run_campaign(s, tmp)
        d = diagnose(res)["numbers"]
        last = res.rows[-1]
        stop = f"k={last['trial']}" if last["diverged"] else "-"
        print(f"{name:34s} {res.trials_run:7d} {stop:>8s} {d.get('first_max_abs_z1', float('nan')):14.4g} "
              f"{d.get('last_max_abs_z1', float('nan')):10.4g} {100 * d.get('z1_ratio', float('nan')):6.2f}% "
              f"{d.get('u_growth', float('nan')):9.3f}  {'met' if diagnose(res)['bar_met'] else 'not met'}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
