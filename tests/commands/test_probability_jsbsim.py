"""ailc probability on JSBSim's 737: the shipped file validates, and a small crude Monte Carlo of
it (4 campaigns of 2 trials, the file's distributions) states what it flew: p_f = violations / 4
and its Clopper-Pearson interval; each campaign's scenario in cases/ flies under ailc run to its
recorded robustness."""

import json

import pytest
import yaml
from conftest import write_yaml

import ailc
from ailc.cli import main
from ailc.core.catalog import shipped

pytestmark = pytest.mark.jsbsim


def test_the_shipped_jsbsim_file_flies_and_its_cases_reproduce(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = shipped("probability")["jsbsim_737_elevator"]
    assert ailc.validate(path).file_kind == "probability"
    raw = yaml.safe_load(path.read_text()) | {"base": str((path.parent / "../jsbsim_737.yaml").resolve())}
    raw |= {"method": "monte_carlo", "budget": 4, "batch": 4, "target_cov": 0.0}
    f = write_yaml(tmp_path / "p.yaml", raw)
    assert main(["probability", str(f), "--out", "p", "--workers", "2", "--quiet"]) == 0
    res = json.loads((tmp_path / "p" / "probability.json").read_text())
    assert res["campaigns"] == 4 and res["p_f"] == pytest.approx(res["failures"] / 4)
    assert res["ci95"][0] <= res["p_f"] <= res["ci95"][1]
    row = json.loads((tmp_path / "p" / "cases" / "p0001.json").read_text())
    assert main(["run", "p/cases/p0001.yaml", "--out", "w", "--quiet"]) in (0, 1)
    again = json.loads((tmp_path / "w" / "summary.json").read_text())["requirements"]
    assert abs(again["robustness"] - row["robustness"]) <= 1e-12
