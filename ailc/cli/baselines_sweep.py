"""``ailc baselines SCENARIO --sweep SWEEP``: every controller over the same cases of a sweep
(:mod:`ailc.commands.baselines.sweep`), on the one runner, into one folder put in place as a whole."""

from __future__ import annotations

from ailc.batch.cases import load_sweep
from ailc.batch.runner import make_runner
from ailc.cli.common import into_folder, out_arg, summary_status
from ailc.commands.baselines.sweep import baseline_sweep_spec, run_baseline_sweep
from ailc.core.catalog import find_sweep
from ailc.core.errors import AILCError
from ailc.core.progress import Count, phase
from ailc.scenario.file import Scenario

__all__ = ["main_sweep"]


def main_sweep(args, scenario: Scenario, kinds: list[str]) -> int:
    """The command with ``--sweep`` (its arguments ``args``, the scenario read, the controllers)."""
    if not args.sweep.strip():
        raise AILCError("--sweep: must not be empty")
    bs = baseline_sweep_spec(load_sweep(find_sweep(args.sweep), args.trials), scenario, kinds, args.trials)
    phase(f"baselines: {len(kinds)} controllers' default designs beside {scenario.name}")
    cases = bs.spec.cases()  # every case validated before anything is written
    out = out_arg(args.out, f"runs/baselines_sweep_{bs.sweep.name}")

    def work(folder):
        with make_runner(args.workers, useful=len(cases), dask=args.dask) as runner:
            phase(
                f"baselines: {len(cases) // len(kinds)} cases x {len(kinds)} controllers of "
                f"{bs.spec.base.trials} trials on {runner.engine}"
            )
            return run_baseline_sweep(
                bs,
                cases,
                folder,
                runner,
                Count("baselines", "cases", workers=runner.workers, quiet=args.quiet),
                folder_name=str(out),
            )

    again = f"ailc baselines {args.scenario} --sweep {args.sweep}"
    summary = into_folder(out, "baselines_sweep", work, again, scenario=scenario)
    return summary_status(summary, out / "baselines_sweep.md", args)
