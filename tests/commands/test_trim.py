"""Trim and envelope maps without JSBSim: the grid options (LIST, RANGE), their errors, the
default grid, the covering Assumption-3 box, and the JSBSim trim report parser."""

from __future__ import annotations

import json
import math

import pytest

from ailc.cli import main
from ailc.commands.trim.maps import (
    GRID_MOST,
    Grid,
    MapTarget,
    TrimResult,
    check_size,
    covering_box,
    default_grid,
    grid_from_options,
    grid_options,
    parse_grid,
)
from ailc.core.errors import AILCError
from ailc.plants.facts import Assumption3, ModelParams


def _speeds(text):
    return parse_grid(text, "--speeds", lo=1.0, hi=1000.0, unit="m/s")


def test_list_range_and_both():
    assert _speeds("150,200,250") == (150.0, 200.0, 250.0)
    assert _speeds("60:120:10") == (60.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0)
    assert _speeds("60:125:10")[-1] == 120.0  # stop included only when reached
    assert _speeds(" 80, 150:250:50 ,200") == (80.0, 150.0, 200.0, 250.0)  # sorted, distinct
    assert _speeds("1.5:2.0:0.25") == (1.5, 1.75, 2.0)
    assert _speeds("200") == (200.0,)


@pytest.mark.parametrize(
    "text, match",
    [
        ("", r"--speeds: must not be empty"),
        ("fast", r"--speeds: 'fast' is not a number or a range"),
        ("150,,200", r"--speeds: '' is not a number or a range"),
        ("120:60:10", r"a range needs step > 0 and stop >= start"),
        ("60:120:0", r"a range needs step > 0"),
        ("60:120", r"'60:120' is not a number or a range"),
        ("0,100", r"--speeds: 0 m/s is outside \[1, 1000\] m/s"),
        ("nan", r"outside \[1, 1000\]"),
        (f"1:{GRID_MOST + 5}:1", rf"more than {GRID_MOST} values"),
    ],
)
def test_bad_grid_is_a_one_line_error(text, match):
    with pytest.raises(AILCError, match=match) as info:
        _speeds(text)
    assert "\n" not in str(info.value)


def test_altitudes_bounds_and_grid_size():
    with pytest.raises(AILCError, match=r"--altitudes: 200000 ft is outside \[-1000, 100000\] ft"):
        grid_options(None, "10000,200000")
    assert grid_options("100,200", None) == ((100.0, 200.0), None)
    with pytest.raises(AILCError, match=rf"grid points; at most {GRID_MOST}"):
        check_size(Grid(tuple(range(1, 101)), tuple(range(0, 2100, 100))))


def test_default_grid_is_around_the_condition():
    g = default_grid(200.0, 20000.0)
    assert 200.0 in g.speeds_mps and 20000.0 in g.altitudes_ft
    assert min(g.speeds_mps) < 200.0 < max(g.speeds_mps) and len(g.speeds_mps) == 7
    assert min(g.altitudes_ft) == 0.0 and max(g.altitudes_ft) == 40000.0
    assert default_grid(200.0, 20000.0, floor_ft=3281.0).altitudes_ft == (
        4000.0,
        10000.0,
        20000.0,
        30000.0,
        40000.0,
    )
    low = default_grid(50.0, 4000.0)
    assert all(v > 0 for v in low.speeds_mps) and 50.0 in low.speeds_mps and 4000.0 in low.altitudes_ft
    t = MapTarget("p.yaml", 200.0, 20000.0, 0.0, Assumption3(), "")
    g2 = grid_from_options(((150.0, 250.0), None), t)
    assert g2.speeds_mps == (150.0, 250.0) and g2.altitudes_ft == g.altitudes_ft
    assert g2.points[0] == (150.0, g.altitudes_ft[0]) and len(g2.points) == 2 * len(g.altitudes_ft)


def _point(v, h, la, md, usable=True):
    return TrimResult(
        v,
        h,
        True,
        usable,
        0.02,
        0.01,
        0.6,
        0.0,
        "" if usable else "refused",
        ModelParams(Lbar_a=la, M_delta=md),
    )


def test_covering_box_has_the_margin_and_skips_unusable_points():
    pts = [_point(150, 0, 0.5, 2.0), _point(200, 0, 1.0, 4.0), _point(250, 0, 9.0, 99.0, usable=False)]
    box = covering_box(pts, margin=0.1)
    assert (box.a1_min, box.a1_max) == pytest.approx((0.45, 1.1))
    assert (box.a3_min, box.a3_max) == pytest.approx((1.8, 4.4))
    assert covering_box([TrimResult(1, 1, False, False, reason="x")]) is None


def test_box_verdict_says_whether_the_profile_box_covers():
    from ailc.commands.trim.report import box_verdict

    pts = [_point(150, 0, 0.5, 2.0), _point(200, 0, 1.0, 4.0)]
    _, words = box_verdict(pts, Assumption3(0.4, 1.2, 1.5, 5.0))
    assert "covers every point" in words[-1]
    _, words = box_verdict(pts, Assumption3(0.4, 0.9, 1.5, 5.0))
    assert "does NOT cover 1 of the 2 points: 200 m/s, 0 ft (a1 = 1 > a1_max = 0.9)" in words[-1]
    _, words = box_verdict(pts, Assumption3())
    assert words[-1] == "The profile gives no Assumption-3 bounds."


def test_short_period_of_a_point():
    from ailc.commands.trim.report import short_period

    p = ModelParams(Lbar_a=0.641, M_alpha=-2.635, M_q=-1.030, M_delta=2.44)
    wn, zeta = short_period(TrimResult(200, 20000, True, True, model=p))
    assert wn == pytest.approx(math.sqrt(2.635 + 0.641 * 1.030))
    assert zeta == pytest.approx((0.641 + 1.030) / (2 * wn))
    assert all(math.isnan(x) for x in short_period(TrimResult(1, 1, False, False)))


def test_cli_grid_errors_come_before_any_work(capsys):
    assert main(["trim", "737", "--speeds", "120:60:10"]) == 2
    assert "--speeds: '120:60:10': a range needs step > 0" in capsys.readouterr().err
    assert main(["envelope", "737", "--altitudes", "high"]) == 2
    assert "--altitudes: 'high' is not a number or a range" in capsys.readouterr().err
    assert main(["trim", "737", "--workers", "0"]) == 2
    assert "--workers: must be >= 1" in capsys.readouterr().err


def test_trim_report_parser():
    jsbsim_fdm = pytest.importorskip("jsbsim_bridge.fdm")  # the parser lives beside the FDM
    text = (
        "  Longitudinal Trim\n  Sorry, udot doesn't appear to be trimmable\n\n  Trim failed\n"
        "  Angle of Attack     : 1.1    wdot : 6.39e+00  Tolerance: 1e-03  Failed\n"
        "  Throttle            : 1      udot : -3.03e+00 Tolerance: 1e-03  Failed\n"
        "  Pitch Trim          : -1     qdot : 1.83e+00  Tolerance: 1e-04  Failed\n"
    )
    untrimmable, axes = jsbsim_fdm.parse_trim_report(text)
    assert untrimmable == ["udot"]
    assert [(a.control, a.value, a.state, a.passed) for a in axes] == [
        ("Angle of Attack", 1.1, "wdot", False),
        ("Throttle", 1.0, "udot", False),
        ("Pitch Trim", -1.0, "qdot", False),
    ]
    reason = jsbsim_fdm.trim_failure_reason(text)
    assert reason.startswith("thrust cannot balance the drag (udot not trimmable; throttle ended at 1)")
    assert "throttle at full (1): not enough thrust" in reason
    assert "the elevator at its nose-up limit" in reason
    assert jsbsim_fdm.trim_failure_reason("") == "JSBSim's trim did not complete (no trim report)"


def test_cli_unknown_profile_name_lists_the_shipped_ones(capsys):
    assert main(["trim", "747", "--speeds", "200"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("747: no shipped aircraft profile of that name (shipped: 737, A320, c172x, f16")


# --- ailc.trim and ailc.envelope: the commands as functions (what needs no flight) --------------


@pytest.mark.parametrize("kind", ["trim", "envelope"])
def test_the_functions_bad_input_is_the_commands_message_before_any_work(kind, tmp_path, monkeypatch, capsys):
    import ailc

    monkeypatch.chdir(tmp_path)
    for kw, argv in (
        ({"speeds": [0, 100]}, ["--speeds", "0,100"]),
        ({"speeds": "120:60:10"}, ["--speeds", "120:60:10"]),
        ({"altitudes": "high"}, ["--altitudes", "high"]),
        ({"altitudes": [float("nan")]}, ["--altitudes", "nan"]),
        ({"workers": 0}, ["--workers", "0"]),
    ):
        with pytest.raises(AILCError) as info:
            getattr(ailc, kind)("737", **kw)
        assert main([kind, "737", *argv]) == 2
        assert capsys.readouterr().err == f"{info.value}\n", kw
    with pytest.raises(AILCError, match=r"^747: no shipped aircraft profile of that name"):
        getattr(ailc, kind)("747", speeds=[200])
    assert list(tmp_path.iterdir()) == []


def _map(kind):
    """A map result of two points (one that did not trim), as the grid would give it."""
    from ailc.commands.envelope import EnvelopeResult
    from ailc.commands.trim import TrimResult as TrimMap

    target = MapTarget("737", 200.0, 20000.0, 0.0, Assumption3(0.4, 1.2, 1.5, 5.0), "V_T in (150, 250) m/s")
    points = (
        TrimResult(80.0, 20000.0, False, False, reason="lift cannot balance the weight"),
        TrimResult(
            200.0, 20000.0, True, True, 0.0326, 0.01, 0.6, 0.0, "", ModelParams(0.64, 0.05, -2.6, -1.0, 2.44)
        ),
    )
    return (TrimMap if kind == "trim" else EnvelopeResult)(
        target=target,
        plant_type="jsbsim",
        plant={"aircraft": "737"},
        grid=Grid((80.0, 200.0), (20000.0,)),
        points=points,
        engine="this process",
    )


@pytest.mark.parametrize("kind", ["trim", "envelope"])
def test_a_map_result_writes_the_commands_folder_and_reads_as_it(kind, tmp_path):
    import csv

    from matplotlib.figure import Figure

    from ailc.commands.trim.report import trim_table_text

    r = _map(kind)
    assert r.folder is None and r.usable == 1 and "in memory" in repr(r)
    assert r.headline.startswith("1 of 2 grid points trim and ")
    key = ("alpha_deg", "alpha, deg") if kind == "trim" else ("omega_n_radps", "short-period omega_n, rad/s")
    assert r.table == trim_table_text(r.grid, list(r.points), *key) and "x" in r.table.splitlines()[-1]
    saved = r.save(tmp_path / kind)
    names = {f"{kind}_map.csv", f"{kind}_map.png", "report.md", "report.html", "run.json"} | (
        {"envelope.json"} if kind == "envelope" else set()
    )
    assert {p.name for p in saved.folder.iterdir()} == names
    marker = json.loads((saved.folder / "run.json").read_text())
    assert marker.pop("host")["machine"]  # (what decides the bits: ailc.core.version.host)
    assert marker == {
        "tool": "ailc",
        "kind": kind,
        "profile": "737",
    }
    assert (saved.folder / "report.md").read_text().startswith(f"# {kind.capitalize()} map: 737")
    with open(saved.folder / f"{kind}_map.csv", newline="") as f:
        table = list(csv.reader(f))
    df = r.to_pandas()
    assert table[0] == list(df.columns) == list(r.columns) and len(df) == len(table) - 1 == 2
    assert df["VT_mps"].tolist() == [80.0, 200.0] and df["usable"].tolist() == ["no", "yes"]
    assert [p["VT_mps"] for p in r.summary()["points"]] == [80.0, 200.0]
    if kind == "envelope":
        assert r.box == covering_box(list(r.points)) and "covers every point" in r.verdict[-1]
        on_disk = saved.summary()
        assert on_disk == json.loads((saved.folder / "envelope.json").read_text())
        mine = r.summary()
        del on_disk["provenance"], mine["provenance"]
        assert mine == on_disk
    figures = r.plot()
    assert len(figures) == 1 and isinstance(figures[0], Figure)
