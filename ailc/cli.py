"""The ``ailc`` command: ``run``, ``validate``, ``baselines``, ... (and ``python -m ailc``).

Exit status: 0 every trial ran; 1 the campaign stopped on a diverged trial (results up to
it saved and reported), and nothing else; 2 bad input or a usage error (one line on stderr,
nothing changed); 3 the system refused a file operation (disk full, permissions: one line);
130 interrupted by Ctrl-C, 143 by SIGTERM (a run folder is then resumable with
``ailc run --resume DIR``).

A command that writes a folder (``run``, ``compare``, ``baselines``) checks everything that
can fail before its first trial (the scenario, the output folder, the plant built and
trimmed, the controller resolved: what ``validate`` checks) before it changes anything, holds
the folder's lock for its whole life and replaces a previous result as a whole
(:class:`ailc.store.OutputFolder`).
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


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {_one_line(message)}\n")


def _one_line(text: str, most: int = 600) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= most else text[:most] + "..."


def _say(text: str) -> None:
    sys.stderr.write(f"\n{_one_line(text)}\n")


def _check_trials(trials: int) -> None:
    from .schema import LIMITS

    lim = LIMITS["trials"]
    if trials < 1:
        raise AILCError(f"--trials: must be >= 1, got {trials}")
    if trials > lim.most:
        raise AILCError(f"--trials: must be <= {lim.most:g}, got {trials} ({lim.why})")


def _check_workers(workers: int | None) -> None:
    if workers is not None and workers < 1:
        raise AILCError(f"--workers: must be >= 1, got {workers}")


def _with_trials(scenario, trials: int | None):
    """The scenario with ``--trials`` applied (if given)."""
    if trials is None:
        return scenario
    _check_trials(trials)
    return scenario.with_overrides({"trials": trials})


def _out_arg(value: str | None, default: str) -> Path:
    """The output folder: ``--out`` if given (not empty), else ``default``."""
    if value is not None and not value.strip():
        raise AILCError("--out: must not be empty")
    return Path(value if value is not None else default)


def _preflight(scenario):
    """Every check ``ailc run`` makes before its first trial: the plant built (a JSBSim plant
    loaded, its properties set and trimmed), the controller resolved on it (e.g. P boxes from
    Assumption 3's bounds). Returns (plant, controller); the caller closes the plant."""
    from .scenario import build_controller, build_plant    # (not ailc.campaign: it imports the trial loop)

    plant = build_plant(scenario, None)
    try:
        return plant, build_controller(scenario, plant.facts())
    except BaseException:
        plant.close()
        raise


def _load(path: Path):
    """The scenario file ``path``; a run folder's own ``scenario.yaml`` is read with the
    original's folder, as ``--resume`` reads it."""
    from .scenario import load_scenario
    from .store import read_marker

    base = None
    if path.name == "scenario.yaml":
        try:
            marker = read_marker(path.parent) or {}
        except AILCError:
            marker = {}
        if marker.get("kind") == "run" and isinstance(marker.get("base_dir"), str):
            base = Path(marker["base_dir"])
    return load_scenario(path, base)


def _saved_trials(run_dir: Path) -> int:
    """Trials the run folder's checkpoint holds (0 without one)."""
    from .fileio import read_npz
    from .store import CHECKPOINT

    try:
        return int(read_npz(run_dir / CHECKPOINT)["k_done"])
    except Exception:
        return 0


def _fly(scenario, run_dir: Path, plant, store, resume: bool, quiet: bool) -> int:
    """The campaign into ``run_dir`` and its report; the exit status (130/143 when interrupted)."""
    from .store import remove_leftovers

    try:
        return _fly_and_report(scenario, run_dir, plant, store, resume, quiet)
    finally:
        remove_leftovers(run_dir)        # what a write cut short by a signal may leave


def _fly_and_report(scenario, run_dir: Path, plant, store, resume: bool, quiet: bool) -> int:
    from .campaign import run_campaign
    from .report.run import finish_run

    again = f"ailc run --resume {run_dir}"
    try:
        result = run_campaign(scenario, run_dir, resume=resume, progress=Progress(quiet), plant=plant,
                              store=store)
    except KeyboardInterrupt as err:
        k = _saved_trials(run_dir)
        _say(f"interrupted after trial {k} of {scenario.trials}; trials 1-{k} are saved. Continue with: "
             f"{again}" if k else
             f"interrupted before trial 1 ended; no trial is saved. Start it again with: {again}")
        return getattr(err, "exit_code", 130)
    try:
        diagnosis = finish_run(result, scenario, run_dir)
    except KeyboardInterrupt as err:
        _say(f"interrupted while writing the report; all {result.trials_run} trials are saved. Write it "
             f"with: {again}")
        return getattr(err, "exit_code", 130)
    if not quiet:
        print(f"{run_dir}/report.md: {diagnosis.headline}")
    return 0 if result.success else 1


def cmd_run(args) -> int:
    from .catalog import find_scenario
    from .fileio import write_bytes
    from .store import OutputFolder, RunStore, write_run_marker

    if args.resume is not None:
        return _resume(args)
    if not args.scenario:
        raise AILCError("ailc run: give a SCENARIO file or the name of a shipped one (or --resume DIR)")
    path = find_scenario(args.scenario)
    scenario = _with_trials(_load(path), args.trials)
    text = path.read_bytes()                     # (read before anything changes: it may be in the folder)
    run_dir = _out_arg(args.out, scenario.output)
    folder = OutputFolder(run_dir, "run")
    plant = None
    try:
        plant, _ = _preflight(scenario)
        write_bytes(folder.staging / "scenario.yaml", text)
        write_run_marker(folder.staging, scenario)
        folder.install()
    except KeyboardInterrupt as err:
        folder.discard()
        if plant is not None:
            plant.close()
        _say(f"interrupted before the first trial; nothing in {run_dir} was changed")
        return getattr(err, "exit_code", 130)
    except BaseException:
        folder.discard()
        if plant is not None:
            plant.close()
        raise
    try:
        store = RunStore(run_dir, scenario.resume_digest(), scenario.resume_parts())
        return _fly(scenario, run_dir, plant, store, False, args.quiet)
    finally:
        plant.close()
        folder.release()


def _resume_trials(asked: int | None, planned: int, k: int, stopped: bool) -> int:
    """The number of trials a resume runs to: the plan, or ``--trials`` (extending the plan, or
    shortening it to no fewer than the trials done)."""
    if asked is None or asked == planned:
        return planned
    if asked < k:
        raise AILCError(f"--trials {asked}: {k} trials are done already (planned {planned}); a run folder is "
                        f"never cut shorter: give more than {k}, or leave --trials out to continue to "
                        f"{planned}")
    if stopped:
        raise AILCError(f"--trials {asked}: the campaign stopped at the diverged trial {k}; it cannot be "
                        "continued (leave --trials out to rewrite its report)")
    if asked == k:
        raise AILCError(f"--trials {asked}: trials 1-{k} are done already, but trial {k} was not the last "
                        f"planned, so its trace was not kept: give more than {k}, or leave --trials out "
                        f"to continue to {planned}")
    return asked


def _resume(args) -> int:
    from .results import trial_columns
    from .store import RunStore, hold_folder, load_run_scenario, read_marker

    if args.scenario or args.out:
        raise AILCError("ailc run --resume DIR takes no scenario and no --out: the folder holds both")
    if not args.resume.strip():
        raise AILCError("--resume: must not be empty")
    if args.trials is not None:
        _check_trials(args.trials)
    run_dir = Path(args.resume)
    lock = hold_folder(run_dir, "run")
    try:
        scenario = load_run_scenario(run_dir)
        planned = (read_marker(run_dir) or {}).get("trials")
        planned = planned if isinstance(planned, int) and planned >= 1 else scenario.trials
        plant, ctl = _preflight(scenario)
        try:
            store = RunStore(run_dir, scenario.resume_digest(), scenario.resume_parts())
            saved = store.inspect(ctl.trace_labels, trial_columns(ctl, plant), ctl.state().size)
            K = _resume_trials(args.trials, planned, saved.k_done, saved.stopped)
            scenario = _with_trials(scenario, K)
            if K != planned:
                store.replan(K, {1, K, *scenario.keep})
            return _fly(scenario, run_dir, plant, store, True, args.quiet)
        finally:
            plant.close()
    except KeyboardInterrupt as err:
        _say(f"interrupted before the campaign went on; nothing in {run_dir} was changed")
        return getattr(err, "exit_code", 130)
    finally:
        lock.release()


def cmd_validate(args) -> int:
    from .catalog import find_scenario
    from .store import check_output

    s = _load(find_scenario(args.scenario))
    check_output(Path(s.output), "run")
    from .advice import advice

    plant, _ = _preflight(s)
    try:
        facts = plant.facts()
        warnings = advice(s, plant)
    finally:
        plant.close()
    built = (f"{facts.label} built and trimmed" if facts.trim else f"{facts.label} built")
    print(f"{s.source}: OK ({s.plant_type} plant, {s.trials} trials of {s.T:g} s at dt = {s.dt:g} s, "
          f"{s.n_samples} samples each; output {s.output}; checked as run checks before its first trial: "
          f"{built}, controller {s.controller_type} resolved)")
    for w in warnings:          # valid, but likely not to work: said, not refused (exit 0)
        sys.stderr.write(f"{s.source}: warning: {_one_line(w)}\n")
    return 0


def _plant_for_identify(target: str):
    """A plant from an aircraft profile (a YAML with ``model:``, or a shipped profile's name)
    or a scenario (a file, or a shipped scenario's name)."""
    from .starter import resolve_target

    return resolve_target(target).build()


def _rounded(obj, digits: int = 6):
    """Floats to ``digits`` significant digits, for a readable YAML block."""
    if isinstance(obj, float):
        return float(f"{obj:.{digits}g}")
    if isinstance(obj, dict):
        return {k: _rounded(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_rounded(v, digits) for v in obj]
    return obj


def _fit_quality(result: dict) -> str:
    """The least-squares fit's replay on a fresh excitation, in words (a YAML comment)."""
    from .verdicts import twin_quality

    rep = (result.get("least_squares") or {}).get("replay") or {}
    rms, sig = rep.get("rms_gamma"), rep.get("rms_signal_gamma")
    if rms is None or not sig:
        return ""
    return f"# The fitted model, replayed on a fresh excitation, is {twin_quality(rms / sig)}.\n"


def cmd_identify(args) -> int:
    import yaml

    from .fileio import check_can_write, write_text
    from .identify import check_excitation, identify_plant

    check_excitation(args.duration, args.amplitude)      # every argument before the work
    if args.out is not None:
        if not args.out.strip():
            raise AILCError("--out: must not be empty")
        check_can_write(Path(args.out))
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
    text += _fit_quality(result)
    if args.out:
        write_text(args.out, text)
    print(text, end="")
    return 0


def _map_config(target: str) -> dict:
    """The JSBSim ``plant`` mapping that ``ailc trim`` and ``ailc envelope`` map: of a shipped
    profile's name, a profile file, or a scenario (file or shipped name) that flies JSBSim."""
    from .starter import resolve_target

    t = resolve_target(target)
    if t.plant["type"] != "jsbsim":
        raise AILCError(f"{target}: a {t.plant['type']} scenario; ailc trim and ailc envelope map a JSBSim "
                        "aircraft profile (a shipped name, a profile file, or a JSBSim scenario)")
    return {k: v for k, v in t.plant.items() if k != "type"}


def _map_progress(kind: str, quiet: bool):
    """``progress(done, total)`` on stderr, at most once a second (and the last point)."""
    import time

    t0, last = time.perf_counter(), [-1.0]

    def progress(done: int, total: int) -> None:
        now = time.perf_counter()
        if not quiet and (done == total or now - last[0] >= 1.0):
            last[0] = now
            sys.stderr.write(f"{kind}: {done}/{total} points ({now - t0:.1f} s)\n")
    return progress


def _cmd_map(args, kind: str) -> int:
    """``ailc trim`` / ``ailc envelope``: the grid, one job per point, the folder of ``kind``."""
    from .registry import plant_class
    from .report.trimmap import trim_table_text, write_envelope_map, write_trim_map
    from .runner import make_runner
    from .trimmap import grid_from_options, grid_options, run_grid

    _check_workers(args.workers)
    options = grid_options(args.speeds, args.altitudes)       # every argument before the work
    cfg = _map_config(args.profile)
    target = plant_class("jsbsim").map_target(cfg)
    grid = grid_from_options(options, target)
    name = Path(str(cfg["aircraft"])).stem
    out = _out_arg(args.out, f"runs/{kind}_{name}")

    def work(staging: Path) -> tuple[str, str]:
        with make_runner(args.workers, useful=len(grid.points)) as runner:
            results = run_grid("jsbsim", cfg, None, grid, runner, linearise=kind == "envelope",
                               progress=_map_progress(kind, args.quiet))
            engine = runner.engine
        if kind == "trim":
            return (write_trim_map(staging, target, grid, results, engine), trim_table_text(grid, results))
        return (write_envelope_map(staging, target, grid, results, engine)[0],
                trim_table_text(grid, results, "omega_n_radps", "short-period omega_n, rad/s"))

    done = _into_folder(out, kind, None, work, f"ailc {kind} {args.profile}", {"profile": target.label})
    if isinstance(done, int):
        return done
    headline, table = done
    print(table)
    print(f"{out}/report.md: {headline}")
    return 0


def cmd_trim(args) -> int:
    return _cmd_map(args, "trim")


def cmd_envelope(args) -> int:
    return _cmd_map(args, "envelope")


def cmd_list(args) -> int:
    """The shipped aircraft profiles and scenarios, each with its description."""
    from .catalog import display, shipped
    from .fileio import read_yaml

    for kind, title in (("aircraft", "aircraft profiles (a scenario's plant.aircraft: NAME)"),
                        ("scenarios", "scenarios (ailc run NAME)"), ("sweeps", "sweeps (ailc sweep NAME)")):
        print(f"{title}:")
        for name, path in shipped(kind).items():
            text = " ".join(str((read_yaml(path) or {}).get("description", "")).split())
            print(f"  {name:24s} {text[:90] + ('...' if len(text) > 90 else '')}")
        print(f"  (in {display(path.parent)})" if shipped(kind) else "  (none)")
    return 0


def _into_folder(out: Path, kind: str, scenario, work, again: str, marker: dict | None = None):
    """Run ``work(folder)`` into a fresh staging folder of ``out`` (kind ``kind``) after the
    checks ``run`` makes (with a ``scenario``; None: none, and the marker holds ``marker``),
    then put it in place of ``out`` as a whole; on Ctrl-C or a failure, ``out`` stays as it
    was. Returns work's result, or the exit status when interrupted."""
    from .store import OutputFolder, write_marker

    folder = OutputFolder(out, kind)
    try:
        if scenario is not None:
            plant, _ = _preflight(scenario)
            plant.close()
            marker = {"scenario_source": os.path.abspath(scenario.source or ".")}
        write_marker(folder.staging, kind, **(marker or {}))
        result = work(folder.staging)
        folder.install()
        return result
    except KeyboardInterrupt as err:
        folder.discard()
        _say(f"interrupted; nothing in {out} was changed. Run again: {again}")
        return getattr(err, "exit_code", 130)
    except BaseException:
        folder.discard()
        raise
    finally:
        folder.release()


def cmd_compare(args) -> int:
    from .catalog import find_scenario
    from .compare import check_compare_scenario, run_compare

    scenario = _load(find_scenario(args.scenario))
    check_compare_scenario(scenario)
    scenario = _with_trials(scenario, args.trials)
    out = _out_arg(args.out, f"runs/compare_{scenario.name}")
    summary = _into_folder(out, "compare", scenario, lambda d: run_compare(scenario, d, quiet=args.quiet),
                           f"ailc compare {args.scenario}")
    if isinstance(summary, int):
        return summary
    if not args.quiet:
        print(f"{out}/compare.md: {summary['headline']}")
    return summary["status"]["exit_code"]


def cmd_baselines(args) -> int:
    from .baselines import baseline_scenarios, controller_list, plant_facts, run_baselines
    from .catalog import find_scenario

    scenario = _with_trials(_load(find_scenario(args.scenario)), args.trials)
    _check_workers(args.workers)
    kinds = controller_list(args.controllers, scenario.controller_type)
    scenarios = baseline_scenarios(scenario, kinds, plant_facts(scenario))
    out = _out_arg(args.out, f"runs/baselines_{scenario.name}")
    summary = _into_folder(out, "baselines", scenario,
                           lambda d: run_baselines(scenarios, d, workers=args.workers, quiet=args.quiet),
                           f"ailc baselines {args.scenario}")
    if isinstance(summary, int):
        return summary
    if not args.quiet:
        print(f"{out}/baselines.md: {summary['headline']}")
    return summary["exit_code"]


def cmd_sweep(args) -> int:
    from .catalog import find_sweep
    from .report.sweep import write_sweep_report
    from .runner import make_runner
    from .sweep import SweepProgress, keep_runs, load_plan, load_sweep, run_sweep, start_sweep, write_results
    from .store import hold_folder
    from .sweep.run import check_free

    _check_workers(args.workers)
    if args.resume:
        if args.sweep or args.out or args.trials is not None:
            raise AILCError("ailc sweep --resume DIR takes no sweep file, --out or --trials: "
                            "the folder holds them")
        out = Path(args.resume)
        spec, cases = load_plan(out)
    else:
        if not args.sweep:
            raise AILCError("ailc sweep: give a SWEEP file (or --resume DIR)")
        if args.trials is not None:
            _check_trials(args.trials)
        path = find_sweep(args.sweep)
        spec = load_sweep(path, args.trials)
        out = Path(args.out or f"runs/sweep_{spec.name}")
        check_free(out)
        cases = spec.cases()            # every case validated before anything is written
    lock = None
    try:        # outside the runner, so that leaving it on Ctrl-C cancels the cases not started
        with make_runner(args.workers, useful=len(cases), dask=args.dask) as runner:
            if not args.resume:
                start_sweep(spec, out, path.read_text(), args.trials, cases)
            lock = hold_folder(out, "sweep")        # one command per sweep folder at a time
            result = run_sweep(spec, cases, out, runner, SweepProgress(args.quiet))
            write_results(result, out)
            keep_runs(result, cases, out, runner)
        s = write_sweep_report(result, out, str(out))
    except KeyboardInterrupt:
        if not (out / "sweep_plan.json").is_file():      # stopped while the folder was being made
            shutil.rmtree(out, ignore_errors=True)
            sys.stderr.write("\ninterrupted before the sweep started; nothing written\n")
        else:
            sys.stderr.write("\ninterrupted; finished cases are saved. Continue with: "
                             f"ailc sweep --resume {out}\n")
        return 130
    finally:
        if lock is not None:
            lock.release()
    if not args.quiet:
        print(f"{out}/sweep.md: {s['passed']} of {s['cases']} cases pass ({s['errors']} errors, "
              f"{s['diverged']} diverged); pass rate >= {100 * s['pass_rate_lower_95']:.3g}% "
              "at 95% confidence")
    return 0


def cmd_margins(args) -> int:
    from .baselines import baseline_scenarios, controller_list, plant_facts
    from .catalog import find_scenario
    from .margins import MarginSettings, NoMargins, default_trials, run_margins
    from .report.margins import write_margins_report
    from .runner import make_runner

    scenario = _load(find_scenario(args.scenario))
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
    _check_workers(args.workers)
    out = _out_arg(args.out, f"runs/margins_{scenario.name}")
    scenarios = [scenario]
    if args.baselines:
        kinds = controller_list(None, scenario.controller_type)
        scenarios = list(baseline_scenarios(scenario, kinds, plant_facts(scenario)).values())

    def work(staging: Path) -> list[str]:
        results, skipped = [], []
        with make_runner(args.workers, dask=args.dask) as runner:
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
        return write_margins_report(results, staging, scenario.source, skipped)

    verdict = _into_folder(out, "margins", scenario, work, f"ailc margins {args.scenario}")
    if isinstance(verdict, int):
        return verdict
    if not args.quiet:
        print(f"{out}/margins.md: {verdict[-1]}")
    return 0


def cmd_init(args) -> int:
    from .starter import init

    w = init(args.target, args.out, reference=args.reference, T=args.T, force=args.force,
             command=f"ailc init {args.target}")
    for warning in w.warnings:
        sys.stderr.write(f"{w.path}: warning: {_one_line(warning)}\n")
    print(f"{w.path}: a starting scenario (each value's rule beside it); fly it with ailc run {w.path}")
    return 0


def cmd_schema(args) -> int:
    from .json_schema import text

    sys.stdout.write(text(args.kind))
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
    m.add_argument("--dask", metavar="ADDRESS", help="run the searches on Dask (as ailc sweep --dask)")
    m.add_argument("--quiet", action="store_true", help="no progress output")
    m.set_defaults(func=cmd_margins)
    for name, what in (("trim", "trim an aircraft profile over a grid of true airspeed x altitude: where it "
                                "trims, alpha, elevator, throttle, and why a point fails"),
                       ("envelope", "the reduced model's parameters (JSBSim's linearisation) over a grid "
                                    "of true airspeed x altitude, and the Assumption-3 box that covers it")):
        t = sub.add_parser(name, help=what)
        t.add_argument("profile", help="aircraft profile: a shipped name (ailc list), a profile file, or a "
                       "JSBSim scenario")
        t.add_argument("--speeds", help="true airspeeds, m/s: a list 150,200,250 or a range start:stop:step "
                       "(stop included; default: 7 around the profile's)")
        t.add_argument("--altitudes", help="altitudes, ft: a list or a range as --speeds (default: 5 from 0 "
                       "to twice the profile's)")
        t.add_argument("--out", help=f"output folder (default: runs/{name}_<profile name>)")
        t.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
        t.add_argument("--quiet", action="store_true", help="no progress output")
        t.set_defaults(func=cmd_trim if name == "trim" else cmd_envelope)
    js = sub.add_parser("schema", help="print the JSON Schema of a scenario, profile or sweep file "
                        "(for an editor; schemas/ holds them)")
    js.add_argument("kind", nargs="?", default="scenario", help="scenario (default), profile or sweep")
    js.set_defaults(func=cmd_schema)
    ini = sub.add_parser("init", help="write a starting scenario for an aircraft from its identified model")
    ini.add_argument("target", help="aircraft profile (a shipped name or a file) or a scenario (its plant)")
    ini.add_argument("--out", help="the scenario file to write (default: init_<name>.yaml here)")
    ini.add_argument("--reference", help="the reference's keys as YAML, e.g. '{amplitude: 0.03, period: 30}' "
                     "(default: 3 deg over a 20 s period)")
    ini.add_argument("--T", type=float, help="trial length, s (default: the reference's period)")
    ini.add_argument("--force", action="store_true", help="replace an existing file")
    ini.set_defaults(func=cmd_init)
    return p


def main(argv: list[str] | None = None) -> int:
    from .fileio import os_message
    from .interrupt import signals_as_exceptions

    args = build_parser().parse_args(argv)
    try:
        with signals_as_exceptions():
            return args.func(args)
    except AILCError as err:
        sys.stderr.write(f"{_one_line(err)}\n")
        return 2
    except KeyboardInterrupt as err:
        _say("interrupted")
        return getattr(err, "exit_code", 130)
    except BrokenPipeError:          # e.g. `ailc list | head`: the reader left; say nothing more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as err:           # disk full, permissions: not a diverged trial (1), not bad input (2)
        where = f"{err.filename}: " if err.filename else ""
        sys.stderr.write(f"{_one_line(where + os_message(err))} (a run folder stays resumable with "
                         "ailc run --resume DIR)\n")
        return 3
    except MemoryError:
        sys.stderr.write("out of memory (see the size limits in scenarios/README.md)\n")
        return 3


if __name__ == "__main__":
    sys.exit(main())
