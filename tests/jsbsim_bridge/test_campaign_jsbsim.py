"""Campaigns on JSBSim (jsbsim marker): the 737 learns, trials are reproducible, the run folder is
complete."""

import pytest
from conftest import REPO, same_result_files

from ailc.cli import main
from ailc.flying.results import CampaignResult

pytestmark = pytest.mark.jsbsim


@pytest.fixture(scope="module")
def run_737(tmp_path_factory):
    out = tmp_path_factory.mktemp("jsbsim") / "run"
    assert (
        main(
            [
                "run",
                str(REPO / "scenarios" / "jsbsim_737.yaml"),
                "--trials",
                "6",
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    return out


def test_737_error_falls(run_737):
    r = CampaignResult.load(run_737)
    rms = r.column("rms_z1")
    assert r.success and len(rms) == 6
    assert rms[-1] < 0.5 * rms[0]
    assert r.column("max_abs_z1")[-1] < r.column("max_abs_z1")[0]


def test_737_assumptions_1_and_5_are_recorded(run_737):
    r = CampaignResult.load(run_737)
    assert {"max_abs_dV", "sat_steps", "reset_error"} <= set(r.columns)
    assert all(row["reset_error"] == 0.0 for row in r.rows)  # bit-identical re-trim
    assert all(0.0 < row["max_abs_dV"] < 1.0 for row in r.rows)  # autothrottle holds V_T
    report = (run_737 / "report.md").read_text()
    assert "Assumptions 1 and 5, trial by trial" in report and "fig10_airdata.png" in report
    assert (run_737 / "fig10_airdata.png").stat().st_size > 0


def test_jsbsim_campaign_is_bit_identical(run_737, tmp_path):
    out = tmp_path / "again"
    assert (
        main(
            [
                "run",
                str(REPO / "scenarios" / "jsbsim_737.yaml"),
                "--trials",
                "6",
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    same_result_files(out, run_737, checkpoint=False)
