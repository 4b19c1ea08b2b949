"""``ailc compare SCENARIO``: a JSBSim scenario and its identified reduced-model twin, one report."""

from __future__ import annotations

from ailc.cli.common import add_strict, into_folder, load, out_arg, summary_status, with_trials
from ailc.commands.compare.compare import check_compare_scenario, run_compare
from ailc.core.catalog import find_scenario

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("scenario", help="scenario YAML file (plant.type: jsbsim), or the name of a shipped one")
    p.add_argument("--out", help="output folder (default: runs/compare_<scenario name>)")
    p.add_argument("--trials", type=int, help="number of trials on both plants (overrides the scenario)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    add_strict(p)


def main(args) -> int:
    scenario = load(find_scenario(args.scenario))
    check_compare_scenario(scenario)
    scenario = with_trials(scenario, args.trials)
    out = out_arg(args.out, f"runs/compare_{scenario.name}")
    summary = into_folder(
        out,
        "compare",
        lambda d: run_compare(scenario, d, quiet=args.quiet),
        f"ailc compare {args.scenario}",
        scenario=scenario,
    )
    return summary_status(summary, out / "compare.md", args)
