"""Issue 29: every report renders as GitHub-flavoured Markdown with its tables, checked by a real
parser (markdown-it-py with its GFM table rule), for every report kind, each produced by a small
cheap run: run, diff, baselines, sweep, margins here; compare, trim, envelope on JSBSim (-m jsbsim).

A table counts as valid when the parser finds it where the source has its delimiter row (one
found per delimiter row: a header cell split by a ``|`` loses the table, as it did for
``max|z1|``) and each of its rows has the header's number of cells (a row with one cell too many
is cut silently by a renderer; each row is parsed alone as a header for that)."""

from __future__ import annotations

import copy
import json

import pytest
from conftest import SMALL, write_yaml
from support import check_gfm

from ailc.cli import main
from ailc.reports.markdown import markdown_table


@pytest.mark.parametrize(
    "header,rows",
    [
        (["max|z1| (rad)", "a\\b", "`x|y`"], [["1|2", "line\nbreak", 0.5]]),
        (["a", "b", "c"], [["only one"]]),
        (["|", "||"], [["|", "|||"]]),
    ],
)
def test_the_table_writer_writes_gfm_tables_whatever_the_text(header, rows):
    assert check_gfm(markdown_table(header, rows)) == 1


def test_a_row_longer_than_the_header_is_refused():
    with pytest.raises(ValueError, match="3 cells for 2 columns"):
        markdown_table(["a", "b"], [[1, 2, 3]])


def test_the_checker_finds_a_broken_header():
    broken = "| max|z1| | u |\n|---|---|\n| 1 | 2 |\n"
    with pytest.raises(AssertionError):
        check_gfm(broken)


def _small(tmp_path, name="s", **changes):
    raw = copy.deepcopy(SMALL)
    raw.update(trials=2, time={"T": 0.5, "dt": 0.001}, traces={"keep": []}, **changes)
    return write_yaml(tmp_path / f"{name}.yaml", raw)


def test_run_and_diff_reports_are_gfm(tmp_path, chdir_tmp):
    f = _small(tmp_path)
    assert main(["run", str(f), "--out", "a", "--quiet"]) == 0
    assert main(["run", str(f), "--out", "b", "--trials", "3", "--quiet"]) == 0
    assert check_gfm((tmp_path / "a" / "report.md").read_text()) >= 2
    assert main(["diff", "a", "b", "--out", "d"]) == 0
    assert check_gfm((tmp_path / "d" / "diff.md").read_text()) == 3
    summary = json.loads((tmp_path / "d" / "diff.json").read_text())
    assert summary["identical_rows"] == summary["common_trials"] == 2  # the same two trials
    changed = {v["key"]: (v["a"], v["b"]) for v in summary["verdicts_changed"]}
    assert changed["learning"] == ("partly", "yes")  # a third trial learns further


def test_baselines_report_is_gfm(tmp_path, chdir_tmp):
    f = _small(tmp_path)
    assert (
        main(["baselines", str(f), "--out", "bl", "--workers", "1", "--controllers", "lqr", "--quiet"]) == 0
    )
    text = (tmp_path / "bl" / "baselines.md").read_text()
    assert check_gfm(text) >= 1 and "max\\|z1\\|" in text


def test_sweep_and_its_diff_are_gfm(tmp_path, chdir_tmp):
    base = _small(tmp_path, "base")
    raw = {"name": "t", "base": str(base), "grid": {"controller.c1": [20, 23]}, "pass": {"rms_ratio": 0.9}}
    sweep = write_yaml(tmp_path / "sw.yaml", raw)
    assert main(["sweep", str(sweep), "--out", "sa", "--workers", "1", "--quiet"]) == 0
    assert check_gfm((tmp_path / "sa" / "sweep.md").read_text()) >= 1
    assert main(["sweep", str(sweep), "--out", "sb", "--workers", "1", "--quiet"]) == 0
    assert main(["diff", "sa", "sb", "--out", "d"]) == 0
    assert check_gfm((tmp_path / "d" / "diff.md").read_text()) >= 1
    assert json.loads((tmp_path / "d" / "diff.json").read_text())["identical_rows"] == 2


def test_margins_report_is_gfm(tmp_path, chdir_tmp):
    import ailc

    rep = ailc.margins(_small(tmp_path), at=[1, 2], workers=1, out=tmp_path / "m")
    assert rep.exit_code == 0 and check_gfm(rep.paths["document"].read_text()) == 1
    assert rep.summary()["provenance"]["ailc"] == ailc.__version__


@pytest.mark.jsbsim
def test_compare_trim_and_envelope_reports_are_gfm(tmp_path, chdir_tmp):
    assert main(["compare", "jsbsim_737", "--out", "c", "--trials", "2", "--quiet"]) == 0
    assert check_gfm((tmp_path / "c" / "compare.md").read_text()) >= 4
    for kind in ("trim", "envelope"):
        assert (
            main(
                [
                    kind,
                    "737",
                    "--speeds",
                    "190,210",
                    "--altitudes",
                    "20000",
                    "--out",
                    kind,
                    "--workers",
                    "1",
                    "--quiet",
                ]
            )
            == 0
        )
        check_gfm((tmp_path / kind / "report.md").read_text())
