"""``ailc.shipped`` (``ailc list``): the shipped files with their descriptions and paths; its text is
what the command prints; one row per file in pandas; nothing written."""

import os

import pytest
from conftest import REPO

import ailc
from ailc.cli import main
from ailc.core.errors import AILCError
from ailc.core.fileio import read_yaml


def test_the_text_is_what_ailc_list_prints_and_nothing_is_written(chdir_tmp, capsys):
    r = ailc.shipped()
    assert main(["list"]) == 0
    assert capsys.readouterr().out == r.text
    assert list(chdir_tmp.iterdir()) == [] and r.exit_code == 0 and r.folder is None
    assert r.text.startswith("aircraft profiles (a scenario's plant.aircraft: NAME):\n")
    # each kind under its title, in order, the command that takes it named; a name shipped as two
    # kinds (paper_tuned_assumption3: a sweep and a falsification) listed under each
    titles = [line for line in r.text.splitlines() if not line.startswith(" ")]
    assert titles == [
        "aircraft profiles (a scenario's plant.aircraft: NAME):",
        "scenarios (ailc run NAME):",
        "sweeps (ailc sweep NAME):",
        "falsifications (ailc falsify NAME):",
        "probability files (ailc probability NAME):",
    ]
    falsify = r.text.split("falsifications (ailc falsify NAME):\n")[1].split("probability files")[0]
    assert falsify.startswith("  jsbsim_737_dispersion ") and "  paper_tuned_assumption3 " in falsify
    assert falsify.rstrip().endswith(f"scenarios{os.sep}falsify)")
    assert r.text.rstrip().endswith(f"scenarios{os.sep}probability)") and "  paper_tuned_learning " in r.text
    assert all(len(line) <= 110 for line in r.text.splitlines())


def test_every_shipped_file_once_with_its_description():
    r = ailc.shipped()
    on_disk = {
        "aircraft": sorted(p.stem for p in (REPO / "aircraft").glob("*.yaml")),
        "scenarios": sorted(p.stem for p in (REPO / "scenarios").glob("*.yaml")),
        "sweeps": sorted(p.stem for p in (REPO / "scenarios" / "sweeps").glob("*.yaml")),
        "falsify": sorted(p.stem for p in (REPO / "scenarios" / "falsify").glob("*.yaml")),
        "probability": sorted(p.stem for p in (REPO / "scenarios" / "probability").glob("*.yaml")),
    }
    assert all(on_disk.values())  # (each kind ships at least one file)
    assert {k: sorted(r.of(k)) for k in on_disk} == on_disk
    paper = r.scenarios["paper_tuned"]
    assert paper.path.resolve() == (REPO / "scenarios" / "paper_tuned.yaml").resolve()
    assert paper.description == " ".join(read_yaml(paper.path)["description"].split())
    assert (
        "737" in r.aircraft and r.sweeps and repr(r).startswith(f"ShippedResult({len(r.aircraft)} aircraft")
    )
    assert r.falsifications == r.of("falsify") and r.probabilities == r.of("probability")
    learning = r.probabilities["paper_tuned_learning"]
    assert (
        learning.path.resolve()
        == (REPO / "scenarios" / "probability" / "paper_tuned_learning.yaml").resolve()
    )
    assert learning.description == " ".join(read_yaml(learning.path)["description"].split())
    assert repr(r).endswith(
        f"{len(r.falsifications)} falsifications, {len(r.probabilities)} probability files)"
    )
    with pytest.raises(AILCError, match="one of: aircraft, scenarios, sweeps, falsify, probability"):
        r.of("planes")


def test_to_pandas_one_row_per_file():
    pytest.importorskip("pandas")
    r = ailc.shipped()
    df = r.to_pandas()
    assert list(df.columns) == ["kind", "name", "description", "path"] and len(df) == len(r.files)
    assert df[df.kind == "scenarios"].name.tolist() == list(r.scenarios)
