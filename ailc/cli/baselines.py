"""``ailc baselines SCENARIO``: the scenario's own controller against the baselines, one report."""

from __future__ import annotations

from ailc.cli.baselines_sweep import main_sweep
from ailc.cli.common import add_strict, check_workers, into_folder, load, out_arg, summary_status, with_trials
from ailc.commands.baselines.baselines import baseline_scenarios, controller_list, plant_facts, run_baselines
from ailc.commands.baselines.tuning import tune_budget, with_tuning
from ailc.core.catalog import find_scenario
from ailc.core.errors import AILCError

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("scenario", help="scenario YAML file, or the name of a shipped one")
    p.add_argument("--out", help="output folder (default: runs/baselines_<scenario name>)")
    p.add_argument("--trials", type=int, help="number of trials (overrides the scenario)")
    p.add_argument(
        "--controllers", help="comma-separated baselines to fly beside the scenario's own (default: all)"
    )
    p.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    p.add_argument(
        "--sweep",
        metavar="SWEEP",
        help="fly every controller over the same cases of this sweep "
        "file (or shipped sweep's name) around the scenario: pass rates, wins and losses "
        "(default --out: runs/baselines_sweep_<sweep name>)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument(
        "--tune",
        metavar="BUDGET",
        help="also tune each controller's design knobs with the same "
        "optimiser and BUDGET campaigns per controller on the nominal case (tuning.md)",
    )
    p.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="with --sweep or --tune: run their campaigns on Dask (as ailc sweep --dask)",
    )
    add_strict(p)


def main(args) -> int:
    scenario = with_trials(load(find_scenario(args.scenario)), args.trials)
    check_workers(args.workers)
    budget = tune_budget(args.tune)
    kinds = controller_list(args.controllers, scenario.controller_type)
    if args.sweep is not None:
        if budget is not None:
            raise AILCError(
                "--tune and --sweep: one at a time (the sweep flies each controller's default design)"
            )
        return main_sweep(args, scenario, kinds)
    if args.dask is not None and budget is None:
        raise AILCError(
            "--dask: only with --sweep or --tune (the plain comparison flies one campaign per controller)"
        )
    facts = plant_facts(scenario)
    scenarios = baseline_scenarios(scenario, kinds, facts)
    out = out_arg(args.out, f"runs/baselines_{scenario.name}")
    summary = into_folder(
        out,
        "baselines",
        lambda d: with_tuning(
            run_baselines(scenarios, d, workers=args.workers, quiet=args.quiet),
            scenarios,
            facts,
            d,
            budget,
            workers=args.workers,
            dask=args.dask,
        ),
        f"ailc baselines {args.scenario}",
        scenario=scenario,
    )
    return summary_status(summary, out / "baselines.md", args)
