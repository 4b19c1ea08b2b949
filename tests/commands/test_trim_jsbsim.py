"""``ailc trim`` and ``ailc envelope`` on JSBSim's 737: where it trims and why not, the reduced
model over a grid, the folder contract.

Run with ``python -m pytest -m jsbsim tests/commands/test_trim_jsbsim.py`` (deselected by default).
"""

from __future__ import annotations

import csv
import json
import math

import pytest

pytestmark = pytest.mark.jsbsim

jsbsim = pytest.importorskip("jsbsim")

from ailc.cli import main  # noqa: E402
from ailc.core.registry import plant_class  # noqa: E402


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_trim_map_737_trims_and_says_why_not(tmp_path, capsys):
    out = tmp_path / "tm"
    assert (
        main(
            [
                "trim",
                "737",
                "--speeds",
                "80,200",
                "--altitudes",
                "20000",
                "--out",
                str(out),
                "--workers",
                "1",
                "--quiet",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "alpha, deg at trim" in printed and f"{out}/report.md: 1 of 2 grid points trim" in printed
    assert json.loads((out / "run.json").read_text())["kind"] == "trim"
    assert {"trim_map.csv", "trim_map.png", "report.md", "run.json"} <= {p.name for p in out.iterdir()}
    slow, ok = _rows(out / "trim_map.csv")
    assert (slow["VT_mps"], slow["trimmed"], slow["usable"]) == ("80.0", "no", "no")
    # JSBSim's own report: the angle of attack cannot make the lift at 80 m/s
    assert slow["reason"].startswith("lift cannot balance the weight (wdot not trimmable")
    assert math.isnan(float(slow["alpha_rad"]))
    assert (ok["trimmed"], ok["usable"], ok["reason"]) == ("yes", "yes", "")
    assert math.degrees(float(ok["alpha_rad"])) == pytest.approx(1.867, abs=0.01)  # shared notes
    assert 0.0 < float(ok["throttle"]) < 1.0
    report = (out / "report.md").read_text()
    assert "1 of 2 points cannot be flown" in report and "lift cannot balance the weight" in report


def test_trimmed_but_outside_the_envelope_is_refused_with_the_reason():
    r = plant_class("jsbsim").trim_condition(
        {"aircraft": "737", "overrides": {"envelope": {"alpha_max_rad": 0.03}}}, 200.0, 20000.0
    )  # trims at alpha 0.0326 rad
    assert (r.trimmed, r.usable) == (True, False)
    assert r.alpha_rad == pytest.approx(0.0326, abs=1e-3)
    assert r.reason.startswith("starts outside its envelope: alpha 0.033 rad above")


def test_a_point_on_the_speed_bands_edge_is_refused_whatever_the_trims_last_digits():
    """150 and 250 m/s on the 737's [150, 250] band: both refused, for the same reason (the trimmed
    V_T falls a hair either side of the edge, which decided it before)."""
    for vt in (150.0, 250.0):
        for alt in (10000.0, 20000.0):
            r = plant_class("jsbsim").trim_condition({"aircraft": "737"}, vt, alt)
            assert r.trimmed and not r.usable, (vt, alt)
            assert f"V_T = {vt:g} m/s, not inside the envelope's speed band (150, 250)" in r.reason
    assert plant_class("jsbsim").trim_condition({"aircraft": "737"}, 249.0, 20000.0).usable


def test_failed_trim_error_carries_the_reason():
    from ailc.core.errors import AILCError
    from jsbsim_bridge import JSBSimPlant

    over = {"flight_condition": {"VT_mps": 300.0}, "envelope": {"speed_max_mps": 350.0}}
    with pytest.raises(
        AILCError,
        match=r"could not trim the 737 at VT 300 m/s, 20000 ft, gamma 0 deg "
        r"\(thrust cannot balance the drag \(udot not trimmable.*`ailc trim",
    ):
        JSBSimPlant.from_config({"aircraft": "737", "overrides": over}, dt=1 / 120, run_dir=None, source="s")


def test_envelope_map_2x2(tmp_path, capsys):
    out = tmp_path / "env"
    assert (
        main(
            [
                "envelope",
                "737",
                "--speeds",
                "180,220",
                "--altitudes",
                "15000,25000",
                "--out",
                str(out),
                "--workers",
                "1",
                "--quiet",
            ]
        )
        == 0
    )
    assert "short-period omega_n" in capsys.readouterr().out
    rows = _rows(out / "envelope_map.csv")
    assert len(rows) == 4 and all(r["usable"] == "yes" for r in rows)
    la = {(float(r["VT_mps"]), float(r["altitude_ft"])): float(r["Lbar_a"]) for r in rows}
    # more lift slope per unit mass at higher dynamic pressure
    assert la[(220.0, 15000.0)] > la[(180.0, 15000.0)] > la[(180.0, 25000.0)] > 0
    # each point is the linearisation the plant itself gives at that condition
    one = plant_class("jsbsim").trim_condition({"aircraft": "737"}, 220.0, 25000.0, linearise=True)
    row = next(r for r in rows if (r["VT_mps"], r["altitude_ft"]) == ("220.0", "25000.0"))
    assert float(row["M_delta"]) == pytest.approx(one.model.M_delta, rel=1e-12)
    wn = float(row["omega_n_radps"])
    assert wn == pytest.approx(math.sqrt(-one.model.M_alpha - one.model.Lbar_a * one.model.M_q), rel=1e-9)
    env = json.loads((out / "envelope.json").read_text())
    a1 = [float(r["Lbar_a"]) for r in rows]
    assert env["box"]["a1_min"] == pytest.approx(0.9 * min(a1)) and env["box"]["a1_max"] == pytest.approx(
        1.1 * max(a1)
    )
    assert env["profile_bounds"] == {"a1_min": 0.385, "a1_max": 0.897, "a3_min": 1.46, "a3_max": 3.42}
    assert any("profile's box" in w for w in env["verdict"])
    assert (out / "envelope_map.png").is_file()


def test_map_folder_contract(tmp_path, capsys):
    out = tmp_path / "tm"
    args = ["trim", "737", "--speeds", "200", "--altitudes", "20000", "--out", str(out), "--quiet"]
    assert main(args) == 0
    (out / "mine.txt").write_text("stale")
    assert main(args) == 0  # a trim folder is replaced as a whole
    assert not (out / "mine.txt").exists()
    assert main(["envelope", "737", "--speeds", "200", "--altitudes", "20000", "--out", str(out)]) == 2
    assert "an ailc trim folder, not a envelope folder" in capsys.readouterr().err
    other = tmp_path / "other"
    other.mkdir()
    (other / "x.txt").write_text("keep")
    assert main(["trim", "737", "--speeds", "200", "--altitudes", "20000", "--out", str(other)]) == 2
    assert (other / "x.txt").read_text() == "keep"


def test_map_of_a_scenario_and_of_a_non_jsbsim_one(tmp_path, capsys):
    out = tmp_path / "tm"
    assert (
        main(["trim", "jsbsim_737", "--speeds", "200", "--altitudes", "20000", "--out", str(out), "--quiet"])
        == 0
    )
    assert _rows(out / "trim_map.csv")[0]["usable"] == "yes"
    assert main(["trim", "paper", "--speeds", "200", "--out", str(tmp_path / "p")]) == 2
    assert (
        "a reduced scenario; ailc trim and ailc envelope map a JSBSim aircraft profile"
        in capsys.readouterr().err
    )


def _document(path):
    return [line for line in path.read_text().splitlines() if not line.startswith("Made with ailc")]


@pytest.mark.parametrize("kind", ["trim", "envelope"])
def test_in_memory_writes_nothing_and_saves_the_commands_folder(kind, tmp_path, monkeypatch, capsys):
    """A 2 x 1 grid (80 m/s does not trim, 200 m/s does) in memory, then the command and the result
    saved: the same files, the table and headline the command prints."""
    import ailc

    monkeypatch.chdir(tmp_path)
    r = getattr(ailc, kind)("737", speeds=[80, 200], altitudes="20000", workers=1)
    assert list(tmp_path.iterdir()) == [] and r.folder is None
    assert r.grid.points == ((80.0, 20000.0), (200.0, 20000.0)) and r.plant == {"aircraft": "737"}
    assert [(p.trimmed, p.usable) for p in r.points] == [(False, False), (True, True)]
    assert (r.points[1].model is not None) == (kind == "envelope")
    argv = [kind, "737", "--speeds", "80,200", "--altitudes", "20000", "--out", "cli", "--workers", "1"]
    assert main([*argv, "--quiet"]) == 0
    assert capsys.readouterr().out == f"{r.table}\ncli/report.md: {r.headline}\n"
    saved = r.save("saved")
    cli = tmp_path / "cli"
    assert sorted(p.name for p in saved.folder.iterdir()) == sorted(p.name for p in cli.iterdir())
    for name in (f"{kind}_map.csv", f"{kind}_map.png", "run.json"):
        assert (saved.folder / name).read_bytes() == (cli / name).read_bytes(), name
    assert _document(saved.folder / "report.md") == _document(cli / "report.md")
    rows = _rows(cli / f"{kind}_map.csv")
    df = r.to_pandas()
    assert list(df.columns) == list(rows[0]) and df["reason"].tolist() == [row["reason"] for row in rows]
    if kind == "envelope":
        a, b = r.summary(), json.loads((cli / "envelope.json").read_text())
        del a["provenance"], b["provenance"]
        assert a == b and r.box is not None
