"""The ``ailc`` command: ``run``, ``validate``, ``baselines``, ... (and ``python -m ailc``).

Exit status: 0 every trial ran; 1 the campaign stopped on a diverged trial (results up to
it saved and reported); 2 bad input or a usage error (one line on stderr, nothing written);
130 interrupted (resume with ``ailc run --resume DIR``).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

from .errors import AILCError
from .progress import Progress

__all__ = ["main"]

# Files and folders a run writes; a new run into an old folder replaces exactly these.
RUN_OUTPUTS = ("trials.csv", "traces.npz", "summary.json", "report.md", "scenario.yaml", "checkpoint.npz",
               "traces")


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _with_trials(scenario, trials: int | None):
    """The scenario with ``--trials`` applied (if given)."""
    if trials is None:
        return scenario
    if trials < 1:
        raise AILCError(f"--trials: must be >= 1, got {trials}")
    return scenario.with_overrides({"trials": trials})


def _guarded(folder: Path, created: bool, on_interrupt: str, work):
    """Run ``work()``. On bad input, remove ``folder`` if this command created it, and re-raise;
    on Ctrl-C, say ``on_interrupt`` and return None."""
    try:
        return work()
    except AILCError:
        if created:
            shutil.rmtree(folder, ignore_errors=True)
        raise
    except KeyboardInterrupt:
        sys.stderr.write(f"\ninterrupted; {on_interrupt}\n")
        return None


def cmd_run(args) -> int:
    from .campaign import run_campaign
    from .catalog import find_scenario
    from .fileio import prepare_folder, write_text
    from .report.run import finish_run
    from .scenario import load_scenario
    from .store import load_run_scenario, write_run_marker

    if args.resume:
        if args.scenario or args.out:
            raise AILCError("ailc run --resume DIR takes no scenario and no --out: the folder holds both")
        run_dir = Path(args.resume)
        scenario = load_run_scenario(run_dir)
    else:
        if not args.scenario:
            raise AILCError("ailc run: give a SCENARIO file or the name of a shipped one (or --resume DIR)")
        path = find_scenario(args.scenario)
        scenario = load_scenario(path)
        run_dir = Path(args.out or scenario.output)
    scenario = _with_trials(scenario, args.trials)

    created = False
    if not args.resume:
        created = prepare_folder(run_dir, RUN_OUTPUTS, ("fig*.png",))
        write_text(run_dir / "scenario.yaml", path.read_text())
        write_run_marker(run_dir, scenario)
    result = _guarded(run_dir, created,
                      f"completed trials are saved. Continue with: ailc run --resume {run_dir}",
                      lambda: run_campaign(scenario, run_dir, resume=bool(args.resume),
                                           progress=Progress(args.quiet)))
    if result is None:
        return 130
    diagnosis = finish_run(result, scenario, run_dir)
    if not args.quiet:
        print(f"{run_dir}/report.md: {diagnosis.headline}")
    return 0 if result.success else 1


def cmd_validate(args) -> int:
    from .catalog import find_scenario
    from .scenario import load_scenario

    s = load_scenario(find_scenario(args.scenario))
    print(f"{s.source}: OK ({s.plant_type} plant, {s.trials} trials of {s.T:g} s at dt = {s.dt:g} s, "
          f"{s.n_samples} samples each; output {s.output})")
    return 0


def _plant_for_identify(target: str):
    """A plant from an aircraft profile (a YAML with ``model:``, or a shipped profile's name)
    or a scenario (a file, or a shipped scenario's name)."""
    import yaml

    from .catalog import find_scenario, is_name, shipped
    from .registry import plant_class
    from .scenario import build_plant, load_scenario

    if is_name(target) and target in shipped("aircraft"):
        return plant_class("jsbsim").from_config({"aircraft": target}, dt=1 / 120, T=None, run_dir=None,
                                                 source=target)
    path = find_scenario(target) if is_name(target) else Path(target)
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise AILCError(f"{target}: no such file") from None
    except yaml.YAMLError as err:
        raise AILCError(f"{target}: not valid YAML: {err}") from None
    if isinstance(raw, dict) and "model" in raw and "plant" not in raw:
        cls = plant_class("jsbsim")
        return cls.from_config({"aircraft": str(path)}, dt=1 / 120, T=None, run_dir=None, source=str(path))
    return build_plant(load_scenario(path), None)


def _rounded(obj, digits: int = 6):
    """Floats to ``digits`` significant digits, for a readable YAML block."""
    if isinstance(obj, float):
        return float(f"{obj:.{digits}g}")
    if isinstance(obj, dict):
        return {k: _rounded(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_rounded(v, digits) for v in obj]
    return obj


def cmd_identify(args) -> int:
    import yaml

    from .fileio import write_text
    from .identify import identify_plant

    plant = _plant_for_identify(args.target)
    try:
        try:
            result = identify_plant(plant, T=args.duration, amplitude=args.amplitude).to_json()
        except RuntimeError as err:
            raise AILCError(f"{args.target}: {err}") from None
    finally:
        plant.close()
    header = (f"# ailc identify {args.target}\n"
              "# Reduced-model parameters (paper's convention: u = nose-up elevator, rad,\n"
              "# x2 = alpha; on JSBSim x2 and u are deviations from trim). Paste a `params` block into a\n"
              "# scenario's plant.params.\n")
    text = header + yaml.safe_dump(_rounded(result), sort_keys=False, default_flow_style=None, width=100)
    if args.out:
        write_text(args.out, text)
    print(text, end="")
    return 0


def cmd_list(args) -> int:
    """The shipped aircraft profiles and scenarios, each with its description."""
    import yaml

    from .catalog import display, shipped

    for kind, title in (("aircraft", "aircraft profiles (a scenario's plant.aircraft: NAME)"),
                        ("scenarios", "scenarios (ailc run NAME)"), ("sweeps", "sweeps (ailc sweep NAME)")):
        print(f"{title}:")
        for name, path in shipped(kind).items():
            text = " ".join(str((yaml.safe_load(path.read_text()) or {}).get("description", "")).split())
            print(f"  {name:24s} {text[:90] + ('...' if len(text) > 90 else '')}")
        print(f"  (in {display(path.parent)})" if shipped(kind) else "  (none)")
    return 0


def cmd_compare(args) -> int:
    from .compare import check_compare_scenario, prepare_output, run_compare
    from .catalog import find_scenario
    from .scenario import load_scenario

    scenario = load_scenario(find_scenario(args.scenario))
    check_compare_scenario(scenario)
    scenario = _with_trials(scenario, args.trials)
    out = Path(args.out or f"runs/compare_{scenario.name}")
    created = prepare_output(out)
    summary = _guarded(out, created,
                       f"nothing reported. Run the comparison again: ailc compare {args.scenario}",
                       lambda: run_compare(scenario, out, quiet=args.quiet))
    if summary is None:
        return 130
    if not args.quiet:
        print(f"{out}/compare.md: {summary['headline']}")
    return summary["status"]["exit_code"]


def cmd_baselines(args) -> int:
    from .baselines import baseline_scenarios, controller_list, plant_facts, prepare_output, run_baselines
    from .catalog import find_scenario
    from .scenario import load_scenario

    scenario = _with_trials(load_scenario(find_scenario(args.scenario)), args.trials)
    if args.workers is not None and args.workers < 1:
        raise AILCError(f"--workers: must be >= 1, got {args.workers}")
    kinds = controller_list(args.controllers, scenario.controller_type)
    scenarios = baseline_scenarios(scenario, kinds, plant_facts(scenario))
    out = Path(args.out or f"runs/baselines_{scenario.name}")
    created = prepare_output(out, kinds)
    summary = _guarded(out, created, f"nothing reported. Run again: ailc baselines {args.scenario}",
                       lambda: run_baselines(scenarios, out, workers=args.workers, quiet=args.quiet))
    if summary is None:
        return 130
    if not args.quiet:
        print(f"{out}/baselines.md: {summary['headline']}")
    return summary["exit_code"]


def cmd_sweep(args) -> int:
    from .catalog import find_sweep
    from .report.sweep import write_sweep_report
    from .runner import make_runner
    from .sweep import SweepProgress, keep_runs, load_plan, load_sweep, run_sweep, start_sweep, write_results
    from .sweep.run import check_free

    if args.workers is not None and args.workers < 1:
        raise AILCError(f"--workers: must be >= 1, got {args.workers}")
    if args.resume:
        if args.sweep or args.out or args.trials is not None:
            raise AILCError("ailc sweep --resume DIR takes no sweep file, --out or --trials: "
                            "the folder holds them")
        out = Path(args.resume)
        spec, cases = load_plan(out)
    else:
        if not args.sweep:
            raise AILCError("ailc sweep: give a SWEEP file (or --resume DIR)")
        if args.trials is not None and args.trials < 1:
            raise AILCError(f"--trials: must be >= 1, got {args.trials}")
        path = find_sweep(args.sweep)
        spec = load_sweep(path, args.trials)
        out = Path(args.out or f"runs/sweep_{spec.name}")
        check_free(out)
        cases = spec.cases()            # every case validated before anything is written
    try:        # outside the runner, so that leaving it on Ctrl-C cancels the cases not started
        with make_runner(args.workers, useful=len(cases), dask=args.dask) as runner:
            if not args.resume:
                start_sweep(spec, out, path.read_text(), args.trials, cases)
            result = run_sweep(spec, cases, out, runner, SweepProgress(args.quiet))
            write_results(result, out)
            keep_runs(result, cases, out, runner)
    except KeyboardInterrupt:
        if not (out / "sweep_plan.json").is_file():      # stopped while the folder was being made
            shutil.rmtree(out, ignore_errors=True)
            sys.stderr.write("\ninterrupted before the sweep started; nothing written\n")
        else:
            sys.stderr.write("\ninterrupted; finished cases are saved. Continue with: "
                             f"ailc sweep --resume {out}\n")
        return 130
    s = write_sweep_report(result, out, str(out))
    if not args.quiet:
        print(f"{out}/sweep.md: {s['passed']} of {s['cases']} cases pass ({s['errors']} errors, "
              f"{s['diverged']} diverged); pass rate >= {100 * s['pass_rate_lower_95']:.3g}% "
              "at 95% confidence")
    return 0


def cmd_margins(args) -> int:
    import tempfile

    from .baselines import baseline_scenarios, controller_list, plant_facts
    from .catalog import find_scenario
    from .margins import MarginSettings, NoMargins, default_trials, run_margins
    from .report.margins import write_margins_report
    from .runner import make_runner
    from .scenario import load_scenario

    scenario = load_scenario(find_scenario(args.scenario))
    if args.trials:
        try:
            trials = sorted({int(x) for x in args.trials.split(",") if x.strip()})
        except ValueError:
            raise AILCError(f"--trials: a comma-separated list of trial numbers, got {args.trials!r}"
                            ) from None
    else:
        trials = default_trials(scenario.trials)
    if args.error_ratio is not None and not args.error_ratio > 1.0:
        raise AILCError(f"--error-ratio: must be > 1, got {args.error_ratio}")
    settings = MarginSettings(**({"error_ratio": args.error_ratio} if args.error_ratio else {}))
    out = Path(args.out or f"runs/margins_{scenario.name}")
    marker = out / "margins.json"
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not marker.is_file())):
        raise AILCError(f"{out}: exists and is not a margins folder of this tool; choose another --out")
    scenarios = [scenario]
    if args.baselines:
        kinds = controller_list(None, scenario.controller_type)
        scenarios = list(baseline_scenarios(scenario, kinds, plant_facts(scenario)).values())
    results, skipped = [], []
    with make_runner(args.workers) as runner:
        for s in scenarios:
            def progress(done, total, kind=s.controller_type):
                if not args.quiet:
                    sys.stderr.write(f"margins ({kind}): {done}/{total} searches\n")
            try:
                results.append(run_margins(s, trials, runner, settings, progress))
            except NoMargins as err:
                if s is scenario:
                    raise
                skipped.append((s.controller_type, str(err)))
    # Everything is computed: write a fresh folder beside the old one, then swap (never half).
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    verdict = write_margins_report(results, staging, scenario.source, skipped)
    old = None
    if out.exists():
        old = out.parent / f"{staging.name}.old"
        os.rename(out, old)
    os.rename(staging, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    if not args.quiet:
        print(f"{out}/margins.md: {verdict[-1]}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    # Long: one sub-parser per command, each a few declarative lines; split, the command
    # line would be defined in several places.
    p = _Parser(prog="ailc", description="Adaptive iterative learning control (Zhang, Tian, Yan 2022): "
                "run learning campaigns on the paper's reduced model or on JSBSim.")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, required=True)
    r = sub.add_parser("run", help="run a scenario's campaign and write a run folder")
    r.add_argument("scenario", nargs="?",
                   help="scenario YAML file, or the name of a shipped scenario (ailc list)")
    r.add_argument("--out", help="run folder (default: the scenario's output key)")
    r.add_argument("--trials", type=int, help="number of trials (overrides the scenario)")
    r.add_argument("--resume", metavar="DIR", help="continue an interrupted campaign in run folder DIR")
    r.add_argument("--quiet", action="store_true", help="no progress output")
    r.set_defaults(func=cmd_run)
    v = sub.add_parser("validate", help="check a scenario without running it")
    v.add_argument("scenario", help="scenario YAML file, or the name of a shipped scenario")
    v.set_defaults(func=cmd_validate)
    ls = sub.add_parser("list", help="the shipped aircraft profiles and scenarios")
    ls.set_defaults(func=cmd_list)
    i = sub.add_parser("identify",
                       help="estimate the reduced model's parameters of an aircraft profile or scenario")
    i.add_argument("target", help="aircraft profile or scenario: a file, or the name of a shipped one")
    i.add_argument("--out", help="also write the YAML to this file")
    i.add_argument("--duration", type=float, default=40.0, help="excitation length, s (default 40)")
    i.add_argument("--amplitude", type=float, default=0.01, help="excitation amplitude, rad (default 0.01)")
    i.set_defaults(func=cmd_identify)
    c = sub.add_parser("compare",
                       help="fly a JSBSim scenario and its identified reduced-model twin; one report")
    c.add_argument("scenario", help="scenario YAML file (plant.type: jsbsim), or the name of a shipped one")
    c.add_argument("--out", help="output folder (default: runs/compare_<scenario name>)")
    c.add_argument("--trials", type=int, help="number of trials on both plants (overrides the scenario)")
    c.add_argument("--quiet", action="store_true", help="no progress output")
    c.set_defaults(func=cmd_compare)
    b = sub.add_parser("baselines", help="fly a scenario with its own controller and the baselines "
                       "(ailc_no_learning, pd_ilc, lqr); one report")
    b.add_argument("scenario", help="scenario YAML file, or the name of a shipped one")
    b.add_argument("--out", help="output folder (default: runs/baselines_<scenario name>)")
    b.add_argument("--trials", type=int, help="number of trials (overrides the scenario)")
    b.add_argument("--controllers", help="comma-separated baselines to fly beside the scenario's own "
                   "(default: all)")
    b.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    b.add_argument("--quiet", action="store_true", help="no progress output")
    b.set_defaults(func=cmd_baselines)
    w = sub.add_parser("sweep", help="a grid and/or Monte Carlo of whole campaigns; one report")
    w.add_argument("sweep", nargs="?", help="sweep YAML file, or the name of a shipped one (ailc list)")
    w.add_argument("--out", help="sweep folder (default: runs/sweep_<name>); must not exist or be empty")
    w.add_argument("--workers", type=int, help="local worker processes (default: the cores)")
    w.add_argument("--dask", metavar="ADDRESS", help="run on Dask: local[:N] (a LocalCluster on this "
                   "machine) or an existing scheduler's address (tcp://host:8786); needs the dask extra")
    w.add_argument("--trials", type=int, help="trials per case (overrides the sweep and its base scenario)")
    w.add_argument("--resume", metavar="DIR", help="continue an interrupted sweep in DIR")
    w.add_argument("--quiet", action="store_true", help="no progress output")
    w.set_defaults(func=cmd_sweep)
    m = sub.add_parser("margins", help="time-delay and gain margins of the learning loop, trial by trial")
    m.add_argument("scenario", help="scenario YAML file, or the name of a shipped one")
    m.add_argument("--out", help="output folder (default: runs/margins_<scenario name>)")
    m.add_argument("--trials", help="comma-separated trials (default: 1 and four spread up to the last)")
    m.add_argument("--error-ratio", type=float, help="a trial fails beyond this x the nominal max|z1| "
                   "(default 2)")
    m.add_argument("--baselines", action="store_true", help="also the baselines' margins, side by side")
    m.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    m.add_argument("--quiet", action="store_true", help="no progress output")
    m.set_defaults(func=cmd_margins)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except AILCError as err:
        sys.stderr.write(f"{err}\n")
        return 2
    except BrokenPipeError:          # e.g. `ailc list | head`: the reader left; say nothing more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
