"""Every finding of the shipped scenarios' reports has the verdict its rule gives on its own
numbers, read back from the files (the reduced ones here, a few trials each; the JSBSim ones, the
comparison and the baselines behind the jsbsim marker)."""

from __future__ import annotations

import pytest
from conftest import REPO, assert_findings_follow_their_rules

from ailc.cli import main
from ailc.core.catalog import shipped
from ailc.scenario.file import load_scenario


def _kind(name: str) -> str:
    return load_scenario(REPO / "scenarios" / f"{name}.yaml").plant_type


REDUCED = [n for n in shipped("scenarios") if _kind(n) == "reduced"]
JSBSIM = [n for n in shipped("scenarios") if _kind(n) == "jsbsim"]


@pytest.mark.parametrize("name", REDUCED)
def test_a_shipped_reduced_scenario(name, tmp_path):
    assert main(["run", name, "--trials", "3", "--out", str(tmp_path / name), "--quiet"]) in (0, 1)
    assert assert_findings_follow_their_rules(tmp_path / name) > 10


@pytest.mark.jsbsim
@pytest.mark.parametrize("name", JSBSIM)
def test_a_shipped_jsbsim_scenario(name, tmp_path):
    assert main(["run", name, "--trials", "2", "--out", str(tmp_path / name), "--quiet"]) in (0, 1)
    assert assert_findings_follow_their_rules(tmp_path / name) > 10


@pytest.mark.jsbsim
def test_the_shipped_comparison_and_baselines(tmp_path):
    assert main(["compare", "jsbsim_737", "--trials", "2", "--out", str(tmp_path / "c"), "--quiet"]) in (0, 1)
    assert main(["baselines", "jsbsim_737", "--trials", "2", "--out", str(tmp_path / "b"), "--quiet"]) in (
        0,
        1,
    )
    assert assert_findings_follow_their_rules(tmp_path / "c") > 20
    assert assert_findings_follow_their_rules(tmp_path / "b") > 40
