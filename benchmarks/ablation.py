"""Which of a tuned scenario's choices are needed? Remove each one in turn and fly it again.

    python benchmarks/ablation.py [paper_tuned | jsbsim_737 | jsbsim_A320] [--trials N]

Prints one row per variant: trials flown, where it stopped, max|z1| and rms z1 first -> last,
the growth of max|u| over the last trials, and the learning bar of the plant (docs/DESIGN.md,
"Ablation"). The no-floor variants run longer, to find the trial at which the growing robust
gain 1/Delta_k destabilises the sampled loop. About a minute per scenario on 2 cores.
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


def _edit(base: dict, fn) -> dict:
    d = copy.deepcopy(base)
    fn(d)
    return d


def paper_variants(base: dict) -> dict[str, dict]:
    c = "controller"
    return {
        "paper_tuned (all five changes)": base,
        "P-law sign as printed": _edit(base, lambda d: d[c].update(p_law_sign="as_printed")),
        "no floor on Delta_k (1/k^2)": _edit(base, lambda d: d[c]["delta_k"].update(floor=0.0)),
        "no S_hat bound": _edit(base, lambda d: d[c].pop("projection")),
        "reference not faded in (sin t)": _edit(base, lambda d: d["reference"].pop("ramp_tau")),
        "command filter tau = 10 ms": _edit(base, lambda d: d[c]["derivative"].update(tau=0.01)),
        "sampled at 10 kHz": _edit(base, lambda d: d["time"].update(dt=0.0001)),
    }


def jsbsim_variants(base: dict) -> dict[str, dict]:
    c = "controller"

    def state_only(d):   # the notes' exploratory networks: state inputs only, 9 nodes
        rbf = d[c]["rbf"]
        rbf.pop("time")
        rbf["nodes"] = 9
        for name in ("gamma", "alpha", "q"):
            rbf[name]["width"] = 0.04

    def no_floor(d, trials=200, dt=None):
        d[c]["delta_k"]["floor"] = 0.0
        d["trials"] = trials
        if dt:
            d["time"]["dt"] = dt

    return {
        "as shipped": base,
        "networks of the state only": _edit(base, state_only),
        "reference not faded in": _edit(base, lambda d: d["reference"].pop("ramp_tau")),
        "both (the notes' naive set-up)": _edit(base, lambda d: (state_only(d), d["reference"].pop("ramp_tau"))),
        "no P projection": _edit(base, lambda d: d[c]["projection"].pop("P_from_assumption3")),
        "no floor on Delta_k, 120 Hz": _edit(base, no_floor),
        "no floor on Delta_k, 480 Hz": _edit(base, lambda d: no_floor(d, dt=1 / 480)),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="paper_tuned", choices=("paper_tuned", "jsbsim_737", "jsbsim_A320"))
    ap.add_argument("--trials", type=int, help="trials per variant (default: the scenario's)")
    args = ap.parse_args()
    base = yaml.safe_load((REPO / "scenarios" / f"{args.scenario}.yaml").read_text())
    if args.trials:
        base["trials"] = args.trials
    variants = paper_variants if args.scenario == "paper_tuned" else jsbsim_variants
    print(f"{args.scenario}: {'variant':32s} {'trials':>6s} {'stopped':>8s} {'max|z1| first':>13s} {'last':>9s} {'ratio':>7s} "
          f"{'rms ratio':>9s} {'u growth':>8s}  bar")
    for name, data in variants(base).items():
        s = parse_scenario(data, name)
        with tempfile.TemporaryDirectory() as tmp:
            res = run_campaign(s, tmp)
        d = diagnose(res)["numbers"]
        last = res.rows[-1]
        stop = f"k={last['trial']}" if last["diverged"] else "-"
        nan = float("nan")
        print(f"{' ' * len(args.scenario)}  {name:32s} {res.trials_run:6d} {stop:>8s} {d.get('first_max_abs_z1', nan):13.4g} "
              f"{d.get('last_max_abs_z1', nan):9.4g} {100 * d.get('z1_ratio', nan):6.2f}% {100 * d.get('rms_ratio', nan):8.2f}% "
              f"{d.get('u_growth', nan):8.3f}  {'met' if diagnose(res)['bar_met'] else 'not met'}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
