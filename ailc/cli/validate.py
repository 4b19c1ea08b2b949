"""``ailc validate SCENARIO``: every check ``ailc run`` makes before its first trial, and the
warnings on what is valid but will likely not work (:mod:`ailc.advice`), without flying."""

from __future__ import annotations

import sys
from pathlib import Path

from ..advice import advice
from ..assembly import preflight
from ..catalog import find_scenario
from ..store import check_output
from .common import load, one_line

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("scenario", help="scenario YAML file, or the name of a shipped scenario")


def main(args) -> int:
    s = load(find_scenario(args.scenario))
    check_output(Path(s.output), "run")
    plant, _ = preflight(s)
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
        sys.stderr.write(f"{s.source}: warning: {one_line(w)}\n")
    return 0
