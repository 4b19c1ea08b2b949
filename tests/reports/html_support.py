"""Folders of every cheap kind, made once per test session for the report.html tests
(tests/reports/test_html*.py, each asks :func:`folders` in its own ``html_folders`` fixture): tiny
reduced-model campaigns (0.5 s trials, a few trials each)."""

from __future__ import annotations

import copy
import importlib.util
import json
import os
import shutil
from pathlib import Path
from unittest import mock

from conftest import REPO, SMALL, write_yaml


def _standin_compare(out: Path):
    """A comparison of the reduced-model stand-in for a JSBSim scenario (tests/commands/test_compare.py)."""
    spec = importlib.util.spec_from_file_location("_cmp", REPO / "tests" / "commands" / "test_compare.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.into(module.standin(trials=2), out, workers=1)


def _viewless(out: Path, png: Path) -> Path:
    """A folder of a kind without a view of its own (one a newer ailc might write): its marker, its
    JSON summary, its document and a figure."""
    from ailc.flying.store import write_marker

    out.mkdir()
    write_marker(out, "newer", source="p.yaml")
    summary = {
        "name": "p",
        "method": "subset simulation",
        "probability": 0.0123,
        "cov": 0.21,
        "levels": [{"level": 1, "threshold": 0.5, "p": 0.1}, {"level": 2, "threshold": 0.0, "p": 0.0123}],
    }
    (out / "newer.json").write_text(json.dumps(summary))
    (out / "newer.md").write_text("# Newer: p\n")
    shutil.copy(png, out / "newer_levels.png")
    return out


def _probability(root: Path, base: Path, method: str, out: Path) -> Path:
    """An estimate of 40 campaigns of 2 trials (tests/commands/test_probability.py's case): subset
    simulation's two levels of 20, or FORM's 10 campaigns and importance sampling's 30."""
    import ailc

    spec = {
        "name": f"p_{method}",
        "base": str(base),
        "trials": 2,
        "keys": {
            "plant.params.M_delta": {"normal": [1.5, 0.3]},
            "reference.amplitude": {"normal": [1.0, 0.2]},
        },
        "requirements": {"elevator": {"over": "trace", "formula": "always(abs(u) <= 3000)", "scale": 1000}},
        "method": method,
        "budget": 40,
        "level_samples": 20,
        "batch": 10,
        "seed": 3,
        "target_cov": 0.0,
    }
    return ailc.probability(write_yaml(root / f"p_{method}.yaml", spec), workers=1, out=out).folder


_MADE: dict[str, dict[str, Path]] = {}


def folders(tmp_path_factory) -> dict[str, Path]:
    """kind -> a folder of that kind (run, run2, diff, sweep, falsify, compare, baselines, probability:
    subset simulation, probability_form: FORM and importance sampling, newer: a kind without a view),
    made on the first call of the session."""
    if "made" not in _MADE:
        _MADE["made"] = _make(tmp_path_factory)
    return _MADE["made"]


def _make(tmp_path_factory) -> dict[str, Path]:
    import ailc

    root = tmp_path_factory.mktemp("html_folders")
    cwd = os.getcwd()
    os.chdir(root)
    try:
        raw = copy.deepcopy(SMALL)
        raw.update(trials=3, time={"T": 0.5, "dt": 0.001}, traces={"keep": [1, 3]})
        base = write_yaml(root / "base.yaml", raw)
        out = {"run": ailc.run(base, out=root / "run", explain_budget=0).folder}
        # (figures cost most of the time: the run's are kept, for the pages' fallbacks; the
        # others' run folders', the comparison's and the baselines' are not drawn)
        with mock.patch("ailc.reports.run.write_figures", lambda run_dir, figures: {}):
            out["run2"] = ailc.run(base, trials=2, out=root / "run2", explain_budget=0).folder
            out["diff"] = ailc.diff(out["run"], out["run2"], out=root / "diff").folder
            sweep = {
                "name": "t",
                "base": str(base),
                "trials": 2,
                "grid": {"controller.c1": [20, 23], "plant.params.M_delta": [0.5, 1.36]},
                "pass": {"rms_ratio": 0.2},
                "keep": {"worst": 1},
            }
            out["sweep"] = ailc.sweep(
                write_yaml(root / "sw.yaml", sweep), workers=1, out=root / "sweep"
            ).folder
            falsify = {
                "name": "f",
                "base": str(base),
                "trials": 2,
                "keys": {
                    "plant.params.M_delta": {"uniform": [0.5, 2.5]},
                    "reference.amplitude": {"uniform": [0.2, 2.0]},
                },
                "requirements": {
                    "learned": {"over": "trials", "at": "last", "formula": "always(max_abs_z1 <= 0.2)"}
                },
                "optimizer": {
                    "method": "differential_evolution",
                    "seed": 4,
                    "popsize": 2,
                    "init": "latinhypercube",
                },
                "budget": 4,
                "compare": "random",
            }
            out["falsify"] = ailc.falsify(
                write_yaml(root / "f.yaml", falsify), workers=1, out=root / "falsify"
            ).folder
            with mock.patch("ailc.commands.compare.report.write_figures", lambda folder, figures: {}):
                out["compare"] = _standin_compare(root / "compare").folder
            with mock.patch("ailc.commands.baselines.report.write_figures", lambda folder, figures: {}):
                out["baselines"] = ailc.baselines(
                    base, controllers=["lqr"], workers=1, out=root / "baselines"
                ).folder
            out["probability"] = _probability(root, base, "subset", root / "probability")
            out["probability_form"] = _probability(root, base, "form_is", root / "probability_form")
        out["newer"] = _viewless(root / "newer", out["run"] / "fig02_max_abs_z1.png")
    finally:
        os.chdir(cwd)
    return out
