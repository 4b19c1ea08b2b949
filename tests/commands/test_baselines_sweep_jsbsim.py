"""``ailc baselines --sweep`` on JSBSim: every controller with its default design (drawn once from
the nominal 737) completes every trial of the first two cases of the shipped dispersion, the same
cases for each. Run with ``python -m pytest -m jsbsim tests/commands/test_baselines_sweep_jsbsim.py``."""

import csv
import json

import pytest
import yaml

pytestmark = pytest.mark.jsbsim
pytest.importorskip("jsbsim")

from conftest import REPO  # noqa: E402

from ailc.cli import main  # noqa: E402


def test_every_baseline_flies_the_dispersed_737(tmp_path):
    sweep = yaml.safe_load((REPO / "scenarios" / "sweeps" / "jsbsim_737_dispersion.yaml").read_text())
    sweep.update(base=str(REPO / "scenarios" / "jsbsim_737.yaml"))
    sweep["monte_carlo"]["samples"] = 2  # the first 2 of its 30 cases (the draws do not move)
    f = tmp_path / "d2.yaml"
    f.write_text(yaml.safe_dump(sweep))
    out = tmp_path / "b"
    assert (
        main(
            [
                "baselines",
                "jsbsim_737",
                "--sweep",
                str(f),
                "--trials",
                "2",
                "--out",
                str(out),
                "--workers",
                "2",
                "--quiet",
            ]
        )
        == 0
    )
    with open(out / "baselines_sweep.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    kinds = ["ailc", "ailc_no_learning", "pd_ilc", "lqr", "pid"]
    assert [r["controller"] for r in rows] == [k for k in kinds for _ in range(2)]
    assert all(r["trials_run"] == "2" and r["diverged"] == "0" and not r["error"] for r in rows), rows
    keys = list(sweep["monte_carlo"]["keys"])
    for cid in ("c0001", "c0002"):
        assert len({tuple(r[k] for k in keys) for r in rows if r["case"] == cid}) == 1
    s = json.loads((out / "baselines_sweep.json").read_text())
    assert s["scenario"]["plant"] == "jsbsim" and s["designs"]["lqr"]["type"] == "lqr"
    assert all(0 < float(r["max_abs_u"]) < 1.0 for r in rows)  # (u in rad: no runaway)
