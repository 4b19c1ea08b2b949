"""Which of a tuned scenario's choices are needed? Remove each one in turn and fly it again.

    python benchmarks/ablation.py [paper_tuned | jsbsim_737 | jsbsim_A320] [--trials N]

Prints one row per variant: trials flown, where it stopped, max|z1| and rms z1 first -> last,
the growth of max|u| over the last trials, and the learning bar of the plant (docs/DESIGN.md,
"Ablation"). The no-floor variants run longer, to find the trial at which the growing robust
gain 1/Delta_k destabilises the sampled loop. About a minute per scenario on 2 cores.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ailc.flying.campaign import run_campaign
from ailc.judging.verdicts import diagnose
from ailc.scenario.file import Scenario, load_scenario

REPO = Path(__file__).resolve().parents[1]
C = "controller"


def paper_variants(base: Scenario) -> dict[str, Scenario]:
    return {
        "paper_tuned (all five changes)": base,
        "P-law sign as printed": base.with_overrides({f"{C}.p_law_sign": "as_printed"}),
        "no floor on Delta_k (1/k^2)": base.with_overrides({f"{C}.delta_k.floor": 0.0}),
        "no S_hat bound": base.with_overrides({}, drop=(f"{C}.projection",)),
        "reference not faded in (sin t)": base.with_overrides({}, drop=("reference.ramp_tau",)),
        "command filter tau = 10 ms": base.with_overrides({f"{C}.derivative.tau": 0.01}),
        "sampled at 10 kHz": base.with_overrides({"time.dt": 0.0001}),
    }


def jsbsim_variants(base: Scenario) -> dict[str, Scenario]:
    # the notes' exploratory networks: state inputs only, 9 nodes
    state_only = {f"{C}.rbf.nodes": 9, **{f"{C}.rbf.{name}.width": 0.04 for name in ("gamma", "alpha", "q")}}
    no_floor = {f"{C}.delta_k.floor": 0.0, "trials": 200}
    return {
        "as shipped": base,
        "networks of the state only": base.with_overrides(state_only, drop=(f"{C}.rbf.time",)),
        "reference not faded in": base.with_overrides({}, drop=("reference.ramp_tau",)),
        "both (the notes' naive set-up)": base.with_overrides(
            state_only, drop=(f"{C}.rbf.time", "reference.ramp_tau")
        ),
        "no P projection": base.with_overrides({}, drop=(f"{C}.projection.P_from_assumption3",)),
        "no floor on Delta_k, 120 Hz": base.with_overrides(no_floor),
        "no floor on Delta_k, 480 Hz": base.with_overrides({**no_floor, "time.dt": 1 / 480}),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "scenario", nargs="?", default="paper_tuned", choices=("paper_tuned", "jsbsim_737", "jsbsim_A320")
    )
    ap.add_argument("--trials", type=int, help="trials per variant (default: the scenario's)")
    args = ap.parse_args()
    base = load_scenario(REPO / "scenarios" / f"{args.scenario}.yaml")
    if args.trials:
        base = base.with_overrides({"trials": args.trials})
    variants = paper_variants if args.scenario == "paper_tuned" else jsbsim_variants
    print(
        f"{args.scenario}: {'variant':32s} {'trials':>6s} {'stopped':>8s} {'max|z1| first':>13s} "
        f"{'last':>9s} {'ratio':>7s} {'rms ratio':>9s} {'u growth':>8s}  bar"
    )
    for name, s in variants(base).items():
        res = run_campaign(s)
        diag = diagnose(res, s)
        d = diag.numbers
        last = res.rows[-1]
        stop = f"k={last['trial']}" if last["diverged"] else "-"
        nan = float("nan")
        print(
            f"{' ' * len(args.scenario)}  {name:32s} {res.trials_run:6d} {stop:>8s} "
            f"{d.get('first_max_abs_z1', nan):13.4g} {d.get('last_max_abs_z1', nan):9.4g} "
            f"{100 * d.get('z1_ratio', nan):6.2f}% {100 * d.get('rms_ratio', nan):8.2f}% "
            f"{d.get('u_growth', nan):8.3f}  {'met' if diag.bar_met else 'not met'}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
