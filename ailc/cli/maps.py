"""``ailc trim PROFILE`` and ``ailc envelope PROFILE``: an aircraft profile trimmed (and
linearised) over a grid of true airspeed x altitude, one job per point, one folder."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ailc.batch.runner import make_runner
from ailc.cli.common import check_workers, into_folder, out_arg
from ailc.commands.inputs import resolve_target
from ailc.commands.trim.maps import grid_from_options, grid_options, run_grid
from ailc.commands.trim.report import trim_table_text, write_envelope_map, write_trim_map
from ailc.core.errors import AILCError
from ailc.core.progress import phase
from ailc.core.registry import plant_class

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument(
        "profile", help="aircraft profile: a shipped name (ailc list), a profile file, or a JSBSim scenario"
    )
    p.add_argument(
        "--speeds",
        help="true airspeeds, m/s: a list 150,200,250 or a range start:stop:step "
        "(stop included; default: 7 around the profile's)",
    )
    p.add_argument(
        "--altitudes",
        help="altitudes, ft: a list or a range as --speeds (default: 5 from 0 to twice the profile's)",
    )
    p.add_argument("--out", help=f"output folder (default: runs/{name}_<profile name>)")
    p.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def _map_target(target: str) -> tuple[str, dict]:
    """(plant type, ``plant`` mapping) that ``ailc trim`` and ``ailc envelope`` map: of a shipped
    profile's name, a profile file, or a scenario (file or shipped name) whose plant class trims
    (:attr:`Plant.trims`)."""
    t = resolve_target(target)
    kind = t.plant["type"]
    if not plant_class(kind).trims:
        raise AILCError(
            f"{target}: a {kind} scenario; ailc trim and ailc envelope map a JSBSim "
            "aircraft profile (a shipped name, a profile file, or a JSBSim scenario)"
        )
    return kind, {k: v for k, v in t.plant.items() if k != "type"}


def _progress(kind: str, quiet: bool):
    """``progress(done, total)`` on stderr, at most once a second (and the last point)."""
    t0, last = time.perf_counter(), [-1.0]

    def progress(done: int, total: int) -> None:
        now = time.perf_counter()
        if not quiet and (done == total or now - last[0] >= 1.0):
            last[0] = now
            sys.stderr.write(f"{kind}: {done}/{total} points ({now - t0:.1f} s)\n")

    return progress


def main(args) -> int:
    kind = args.command
    check_workers(args.workers)
    options = grid_options(args.speeds, args.altitudes)  # every argument before the work
    plant_type, cfg = _map_target(args.profile)
    target = plant_class(plant_type).map_target(cfg)
    grid = grid_from_options(options, target)
    name = Path(str(cfg["aircraft"])).stem
    out = out_arg(args.out, f"runs/{kind}_{name}")

    def work(staging: Path) -> tuple[str, str]:
        with make_runner(args.workers, useful=len(grid.points)) as runner:
            phase(f"{kind}: {len(grid.points)} points on {runner.engine} (JSBSim trims each)")
            results = run_grid(
                plant_type,
                cfg,
                None,
                grid,
                runner,
                linearise=kind == "envelope",
                progress=_progress(kind, args.quiet),
            )
            engine = runner.engine
        if kind == "trim":
            return (write_trim_map(staging, target, grid, results, engine), trim_table_text(grid, results))
        return (
            write_envelope_map(staging, target, grid, results, engine)[0],
            trim_table_text(grid, results, "omega_n_radps", "short-period omega_n, rad/s"),
        )

    done = into_folder(out, kind, work, f"ailc {kind} {args.profile}", marker={"profile": target.label})
    if isinstance(done, int):
        return done
    headline, table = done
    print(table)
    print(f"{out}/report.md: {headline}")
    return 0
