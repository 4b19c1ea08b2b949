"""``ailc compare`` on the reduced model only (CI): the comparison in memory and saved, report
assembly from saved results, the parameter table, the verdict logic, the saturation meter, the
function's and the command line's bad input.

The JSBSim plant is replaced by a *stand-in*: a reduced model with the linearised 737's
parameters plus uncertainty terms, so that the twin identified from it (its own parameters,
no uncertainty) differs from it a little, as the real twin differs from JSBSim.
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil

import numpy as np
import pytest
from conftest import numbers, write_yaml

import ailc
from ailc.cli import main
from ailc.commands.compare import CompareResult, fly_compare, into
from ailc.commands.compare.sides import CLAIMS, SIDES, assemble
from ailc.commands.identify.fit import fly_open_loop, multistep
from ailc.core.errors import AILCError
from ailc.flying.results import CampaignResult
from ailc.judging.verdicts import diagnose
from ailc.plants.facts import Assumption3, ModelParams, PlantFacts
from ailc.plants.reduced import ReducedPlant
from ailc.plants.wrappers import InputMeter
from ailc.scenario.file import parse_scenario
from ailc.scenario.twin import PAPER_PARAMS, model_properties, open_loop_errors, twin_scenario

G = 9.80665
P737 = {
    "Lbar_a": 0.641,
    "Lbar_0": G / 200.0,
    "M_alpha": -2.635,
    "M_q": -1.03,
    "M_delta": 2.436,
    "VT": 200.0,
    "g": G,
}

#: a tiny stand-in for a JSBSim scenario: 4 trials of 4 s at 50 Hz
STANDIN = {
    "name": "standin",
    "description": "Reduced-model stand-in for a JSBSim scenario (CI).",
    "plant": {
        "type": "reduced",
        "params": P737,
        "substeps": 2,
        "uncertainty": {"Delta1": [{"amp": 0.0005, "sin": 0.5}], "Delta3": [{"amp": 0.005, "sin": 1.0}]},
    },
    "reference": {"amplitude": 0.05, "period": 8.0, "offset": "initial", "ramp_tau": 0.5},
    "time": {"T": 4.0, "dt": 0.02},
    "controller": {
        "c1": 2.0,
        "c2": 4.0,
        "c3": 1.0,
        "G1": 0.5,
        "G2": 1.0,
        "G3": 5.0,
        "G4": 0.5,
        "G5": 1.0,
        "G6": 0.5,
        "G7": 1.0,
        "G8": 0.5,
        "rbf": {
            "nodes": 9,
            "gamma": {"range": [-0.06, 0.06], "width": 1.0},
            "alpha": {"range": [-0.05, 0.05], "width": 1.0},
            "q": {"range": [-0.05, 0.05], "width": 1.0},
        },
        "initial": {
            "w1": 0.0,
            "w2": 0.0,
            "w3": 0.0,
            "S1": 0.01,
            "S2": 0.01,
            "S3": 0.01,
            "P1": 0.01,
            "P2": 0.01,
        },
        "delta_k": {"a": 1.0, "l": 2, "floor": 0.2},
        "derivative": {"method": "filter", "tau": 0.05},
        "projection": {"P1": [0.5, 3.0], "P2": [0.1, 1.0], "S_max": [1.0, 1.0, 1.0]},
        "bounds": {"a1_min": 0.385, "a1_max": 0.897, "a3_min": 1.46, "a3_max": 3.42},
    },
    "trials": 4,
}
SECTIONS = ("## 1. Open loop", "## 2. Closed loop", "## 3. The paper's airframe", "## 4. Verdicts")
FIGURES = (
    "cmp_open_loop.png",
    "cmp_open_loop_error.png",
    "cmp_learning.png",
    "cmp_trials.png",
    "cmp_effort.png",
)


def standin(**changes):
    data = copy.deepcopy(STANDIN)
    data.update(changes)
    s = parse_scenario(data, "standin.yaml")
    s.source = "standin.yaml"
    return s


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    """One comparison of the stand-in in memory, through the two-process pool (as on a 2-core
    machine), flown from an empty working folder; (the result, that folder)."""
    here, cwd = tmp_path_factory.mktemp("in_memory"), os.getcwd()
    os.chdir(here)
    try:
        return fly_compare(standin(), workers=2, quiet=True), here
    finally:
        os.chdir(cwd)


@pytest.fixture(scope="module")
def compared(flown, tmp_path_factory):
    """That comparison saved: (its folder, compare.json's content)."""
    out = tmp_path_factory.mktemp("compare") / "cmp"
    saved = flown[0].save(out)
    return out, saved.summary()


# --- the whole comparison, assembled from saved results ------------------------------------------


def test_compare_writes_two_run_folders_a_report_and_figures(compared):
    out, summary = compared
    for side in SIDES:
        for name in ("trials.csv", "traces/trial_0001.npz", "summary.json", "report.md", "scenario.yaml"):
            assert (out / side / name).is_file(), f"{side}/{name}"
        assert CampaignResult.load(out / side).trials_run == 4
    for name in ("compare.md", "compare.json", "open_loop.npz", "identification.json", *FIGURES):
        assert (out / name).is_file(), name
    text = (out / "compare.md").read_text()
    for heading in SECTIONS:
        assert heading in text, heading
    for name in FIGURES:
        assert f"]({name})" in text, name
    assert summary["status"] == {"reduced": "completed", "jsbsim": "completed"} and summary["exit_code"] == 0


def test_compare_json_is_the_summary_and_strict_json(compared):
    out, summary = compared
    on_disk = json.loads((out / "compare.json").read_text())
    assert on_disk == json.loads(json.dumps(summary))
    assert all(math.isfinite(x) for x in numbers(on_disk))
    cl = on_disk["closed_loop"]
    for side in SIDES:
        assert set(cl[side]["verdicts"]) == set(CLAIMS)
        assert len(cl[side]["per_trial"]["max_abs_z1"]) == 4


def test_report_numbers_come_from_the_json(compared):
    out, summary = compared
    text = (out / "compare.md").read_text()
    for side in SIDES:
        d = summary["closed_loop"][side]["diagnosis"]
        assert f"{d['first_max_abs_z1']:.4g} -> {d['last_max_abs_z1']:.4g}" in text
    tw = summary["parameters"]["twin"]["properties"]
    assert f"{tw['omega_n_radps']:.4g}" in text and f"{tw['zeta']:.4g}" in text
    e = summary["open_loop"]["multistep"]["errors"]["reduced"]["gamma"]
    assert f"{e['rms']:.4g}" in text


def test_twin_is_the_identified_model_without_uncertainty(compared):
    out, summary = compared
    twin = parse_scenario(__import__("yaml").safe_load((out / "reduced" / "scenario.yaml").read_text()))
    assert twin.plant_type == "reduced"
    assert twin.plant["uncertainty"] == {"Delta1": [], "Delta2": [], "Delta3": []}
    for k, v in P737.items():
        assert twin.plant["params"][k] == pytest.approx(v, rel=1e-12), k
    full = standin()
    for key in ("reference", "time", "controller", "trials"):
        assert twin.data[key] == full.data[key], key
    assert summary["plants"]["reduced"]["source"] == "linearisation"


def test_open_loop_error_is_the_uncertainty(compared):
    """The stand-in differs from its twin only by the Delta terms: small but non-zero errors."""
    _, summary = compared
    for key in ("multistep", "trial1"):
        g = summary["open_loop"][key]["errors"]["reduced"]["gamma"]
        assert 0 < g["rms"] < 0.5 * g["rms_signal"], key


def test_assembly_from_the_saved_folder_is_deterministic(compared, tmp_path):
    out, _ = compared
    copy_dir = tmp_path / "again"
    shutil.copytree(out, copy_dir)
    for name in ("compare.md", "compare.json", *FIGURES):
        (copy_dir / name).unlink()
    assemble(copy_dir)
    for name in ("compare.md", "compare.json", *FIGURES):
        assert (copy_dir / name).read_bytes() == (out / name).read_bytes(), name


def test_serial_run_into_the_folder_equals_the_parallel_one_saved_from_memory(compared, tmp_path):
    """Flown into its folder in this process, and flown on the pool in memory and saved: the same
    files, byte for byte (the documents' dates and wall times aside: the run folders' report.md
    and summary.json)."""
    out, _ = compared
    serial = into(standin(), tmp_path / "serial", workers=1)
    assert serial.folder == tmp_path / "serial" and serial.jsbsim.folder == tmp_path / "serial" / "jsbsim"
    names = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert names == sorted(str(p.relative_to(serial.folder)) for p in serial.folder.rglob("*") if p.is_file())
    varying = {f"{side}/{name}" for side in SIDES for name in ("report.md", "summary.json")}
    assert {"run.json", "jsbsim/checkpoint.npz", "reduced/traces/trial_0004.npz", *FIGURES} <= set(names)
    for name in sorted(set(names) - varying):
        assert (serial.folder / name).read_bytes() == (out / name).read_bytes(), name
    for side in SIDES:
        a, b = (json.loads((d / side / "summary.json").read_text()) for d in (out, serial.folder))
        for d in (a, b):
            del d["timing"], d["provenance"]
        assert a == b, side


def test_in_memory_it_writes_nothing_and_summary_is_the_folders_json(flown, compared):
    result, here = flown
    out, on_disk = compared
    assert list(here.iterdir()) == [] and result.folder is None and result.paths == {}
    assert result.summary() == json.loads((out / "compare.json").read_text()) == on_disk
    assert result.exit_code == on_disk["exit_code"] == 0 and result.headline == on_disk["headline"]
    assert (
        result.missed
        == on_disk["missed_bar"]
        == (not result.jsbsim.diagnosis.bar_met or not result.reduced.diagnosis.bar_met)
    )
    assert result.strict_exit_code(True) == (4 if result.missed else 0)
    assert list(result.sides) == list(SIDES) and result.campaigns["jsbsim"] is result.jsbsim.campaign
    assert result.reduced.scenario.plant_type == "reduced" and result.jsbsim.campaign.trials_run == 4
    assert repr(result) == f"CompareResult({result.headline}; in memory)"


def test_the_result_as_a_table_and_figures(flown):
    result, _ = flown
    table = result.to_pandas()
    assert list(table.index) == list(SIDES)
    for side in SIDES:
        d = result.summary()["closed_loop"][side]
        assert table.loc[side, "status"] == d["status"] and table.loc[side, "trials_run"] == 4
        assert table.loc[side, "last_max_abs_z1"] == d["diagnosis"]["last_max_abs_z1"]
    from matplotlib.figure import Figure

    figures = result.plot()
    assert len(figures) == len(FIGURES) and all(isinstance(f, Figure) for f in figures)


def test_a_side_saves_as_the_run_folder_it_holds(flown, compared, tmp_path):
    result, _ = flown
    out, _ = compared
    side = result.reduced.save(tmp_path / "reduced")
    for name in ("trials.csv", "checkpoint.npz", "scenario.yaml", "traces/trial_0001.npz"):
        assert (side.folder / name).read_bytes() == (out / "reduced" / name).read_bytes(), name


def test_a_diverged_campaign_is_reported_with_exit_code_1(tmp_path):
    s = standin(divergence={"max_abs_u": 0.005})
    result = into(s, tmp_path / "div", workers=1)
    summary = result.summary()
    assert summary["exit_code"] == result.exit_code == result.strict_exit_code(True) == 1
    v = summary["closed_loop"]["jsbsim"]["verdicts"]
    assert v["stability"]["verdict"] == "no" and v["stability"]["numbers"]["diverged_trial"] == 1
    assert (
        "**does not hold**: The campaign stopped: trial 1 diverged"
        in (tmp_path / "div" / "compare.md").read_text()
    )


# --- the parameter table -------------------------------------------------------------------------


def test_paper_parameters_are_section_4():
    assert {k: getattr(PAPER_PARAMS, k) for k in ("Lbar_0", "Lbar_a", "M_alpha", "M_q", "M_delta")} == {
        "Lbar_0": -0.1,
        "Lbar_a": 0.74,
        "M_alpha": 0.1,
        "M_q": -0.02,
        "M_delta": 1.36,
    }


def test_paper_airframe_is_statically_unstable_with_a_real_unstable_root():
    p = model_properties(PAPER_PARAMS, (0.0, 0.0, 0.0))
    # s^2 + (La - Mq) s + (-Ma - La Mq) = s^2 + 0.76 s - 0.0852
    disc = math.sqrt(0.76**2 + 4 * 0.0852)
    assert [e[0] for e in p["eigenvalues"]] == pytest.approx(
        [(-0.76 - disc) / 2, (-0.76 + disc) / 2], rel=1e-12
    )
    assert all(e[1] == 0 for e in p["eigenvalues"])
    assert not p["statically_stable"] and not p["stable"]
    assert p["sqrt_minus_M_alpha_radps"] is None and p["omega_n_radps"] is None and p["zeta"] is None
    assert p["time_to_double_s"] == pytest.approx(math.log(2) / ((-0.76 + disc) / 2))
    assert p["gamma_dot_at_x0_radps"] == pytest.approx(-0.1 - 9.8 / 200, abs=1e-15)  # not trimmed at x(0) = 0


def test_737_short_period_from_the_2x2_subsystem():
    p = model_properties(ModelParams(**P737), (0.0, 0.0, 0.0))
    wn2 = 2.635 + 0.641 * 1.03
    assert p["omega_n_radps"] == pytest.approx(math.sqrt(wn2), rel=1e-12)
    assert p["zeta"] == pytest.approx((0.641 + 1.03) / (2 * math.sqrt(wn2)), rel=1e-12)
    assert p["sqrt_minus_M_alpha_radps"] == pytest.approx(math.sqrt(2.635))
    assert p["alpha_per_elevator"] == pytest.approx(2.436 / wn2)
    assert p["stable"] and p["statically_stable"] and p["unstable_root_per_s"] is None
    re_, im = p["eigenvalues"][1]
    assert math.hypot(re_, im) == pytest.approx(p["omega_n_radps"])
    assert p["gamma_dot_at_x0_radps"] == pytest.approx(0.0, abs=1e-15)


def test_parameter_table_in_the_report(compared):
    out, summary = compared
    text = (out / "compare.md").read_text()
    assert "| M_alpha (1/s^2) | 0.1 | -2.635 |" in text
    assert "statically unstable" in text and "statically stable" in text
    assert summary["parameters"]["ratio_twin_to_paper"]["M_delta"] == pytest.approx(2.436 / 1.36)


def test_open_loop_errors_by_hand():
    xf = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, 2.0, 0.0]])
    xt = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    e = open_loop_errors(xf, xt)
    assert e["samples"] == 2
    assert e["alpha"]["rms"] == pytest.approx(math.sqrt(0.5)) and e["alpha"]["max"] == 1.0
    assert e["alpha"]["rms_signal"] == pytest.approx(math.sqrt(2.0)) and e["alpha"][
        "relative"
    ] == pytest.approx(0.5)
    assert e["q"]["relative"] is None


# --- the verdict logic ---------------------------------------------------------------------------


def fake_result(z1, umax, *, est_growth=1.0, sat=None, diverged_at=None):
    """A CampaignResult with the given per-trial max|z1| and max|u| (and estimates scaled)."""
    rows = []
    for i, (z, u) in enumerate(zip(z1, umax)):
        k = i + 1
        scale = est_growth ** (i / max(len(z1) - 1, 1))
        row = {
            "trial": k,
            "max_abs_z1": z,
            "rms_z1": z / 2,
            "max_abs_u": u,
            "norm_u": u,
            "w1_norm": 0.1 * scale,
            "w2_norm": 0.1 * scale,
            "w3_norm": 0.1 * scale,
            "S1": 0.01 * scale,
            "S2": 0.01 * scale,
            "S3": 0.01 * scale,
            "P1": 1.0 * scale,
            "P2": 0.5 * scale,
            "delta_k": 0.2,
            "samples": 100,
            "diverged": int(k == diverged_at),
            "stop_time": 1.0,
            "reason": "boom" if k == diverged_at else "",
            "reset_error": 0.0,
        }
        if sat is not None:
            row["sat_steps"] = sat[i]
        rows.append(row)
    cols = list(rows[0])
    facts = PlantFacts("reduced", "stand-in", 0.02, u_range=(-0.3, 0.25))
    return CampaignResult(
        "fake", facts, cols, rows, {}, np.zeros(1), len(rows), "diverged" if diverged_at else "completed"
    )


def verdicts(result):
    """Each finding of the one verdict engine, as {key: {"verdict": ..., **numbers}}."""
    return {f.key: {"verdict": f.verdict, **f.numbers} for f in diagnose(result, standin()).findings}


FLAT_U = [0.1] * 10


@pytest.mark.parametrize(
    "z1, expected",
    [
        ([1.0] + [0.04] * 9, "yes"),
        ([1.0] + [0.3] * 9, "partly"),
        ([1.0] + [0.9] * 9, "no"),
        ([1.0], "n/a"),
    ],
    ids=["to-5pct", "to-30pct", "to-90pct", "one-trial"],
)
def test_error_verdict(z1, expected):
    assert verdicts(fake_result(z1, FLAT_U[: len(z1)]))["error_to_zero"]["verdict"] == expected


def test_error_verdict_is_no_when_a_trial_diverged():
    v = verdicts(fake_result([1.0, 0.01, 0.01, 0.01], [0.1] * 4, diverged_at=4))
    assert v["error_to_zero"]["verdict"] == "no"
    assert v["stability"] == {
        "verdict": "no",
        "diverged_trial": 4,
        "stop_time_s": 1.0,
        "reason": "boom",
        "trials_run": 4,
    }


@pytest.mark.parametrize(
    "growth, expected", [(1.0, "yes"), (1.2, "yes"), (3.0, "partly")], ids=["flat", "slow", "growing"]
)
def test_estimates_verdict(growth, expected):
    # the tail (last 2 of 10 trials) of a geometric growth g over the campaign grows g^(1/9)
    v = verdicts(fake_result([1.0] * 10, FLAT_U, est_growth=growth))["estimates_bounded"]
    assert v["verdict"] == expected
    assert v["norm_growth"] == pytest.approx(growth ** (1 / 9))


def test_estimates_verdict_no_when_not_finite():
    r = fake_result([1.0] * 3, [0.1] * 3)
    r.rows[-1]["P2"] = math.nan
    assert verdicts(r)["estimates_bounded"]["verdict"] == "no"


def test_estimate_on_its_projection_bound_is_named():
    r = fake_result([1.0] * 3, [0.1] * 3)
    r.rows[-1]["P1"] = 0.5  # the stand-in's P1 box is [0.5, 3.0]
    assert verdicts(r)["estimates_bounded"]["at_projection_bound"] == ["P1 = 0.5"]


@pytest.mark.parametrize(
    "umax, expected",
    [
        (FLAT_U, "yes"),
        ([0.1] * 5 + [0.2] * 5, "partly"),
        ([0.1 * 1.1**i for i in range(10)], "no"),
    ],
    ids=["flat", "settled-late", "growing"],
)
def test_u_settles_verdict(umax, expected):
    assert verdicts(fake_result([1.0] * 10, umax))["u_settles"]["verdict"] == expected


@pytest.mark.parametrize(
    "sat, expected",
    [([0, 0, 0], "yes"), ([5, 0, 0], "partly"), ([0, 0, 2], "no"), (None, "n/a")],
    ids=["never", "early", "last", "unknown"],
)
def test_u_in_range_verdict(sat, expected):
    v = verdicts(fake_result([1.0] * 3, [0.1] * 3, sat=sat))["u_in_range"]
    assert v["verdict"] == expected
    if sat:
        assert v["sat_steps_total"] == sum(sat) and v["sat_steps_last"] == sat[-1]


# --- the saturation meter and the twin -----------------------------------------------------------


def test_metered_plant_flies_the_same_and_counts_samples_beyond_the_range():
    dt, params = 0.02, ModelParams(**P737)
    u = multistep(dt, 10.0, 0.02, seed=5)
    plain = ReducedPlant(params, dt=dt, horizon=10.0, substeps=2)
    metered = InputMeter(ReducedPlant(params, dt=dt, horizon=10.0, substeps=2), (-0.01, 0.015))
    x_plain, _, _ = fly_open_loop(plain, u)
    x_meter, telem, n = fly_open_loop(metered, u)
    np.testing.assert_array_equal(x_plain, x_meter)  # u applied unclipped
    beyond = (u < -0.01) | (u > 0.015)
    np.testing.assert_array_equal(telem[:, 0], beyond.astype(float))
    assert metered.trial_metrics(telem) == {"sat_steps": int(beyond.sum())} and beyond.sum() > 0


def test_twin_copies_the_plants_assumption3_bounds_when_the_scenario_has_none():
    data = copy.deepcopy(STANDIN)
    del data["controller"]["bounds"]
    s = parse_scenario(data, "x.yaml")
    bounds = Assumption3(a1_min=0.4, a1_max=0.9, a3_min=1.5, a3_max=3.5)
    twin = twin_scenario(s, ModelParams(**P737), (0.0, 0.0, 0.0), plant_bounds=bounds)
    assert twin.controller.bounds == bounds
    assert twin_scenario(
        standin(), ModelParams(**P737), (0.0, 0.0, 0.0), plant_bounds=bounds
    ).controller.bounds == Assumption3.from_mapping(STANDIN["controller"]["bounds"])


def test_an_invalid_identified_twin_is_a_clear_error():
    with pytest.raises(
        AILCError,
        match=r"standin.yaml: the identified reduced twin is not a valid model "
        r"\(plant.params.M_delta: must be > 0",
    ):
        twin_scenario(standin(), ModelParams(**(P737 | {"M_delta": -1.0})), (0.0, 0.0, 0.0))


# --- the command line ----------------------------------------------------------------------------


def test_compare_refuses_a_reduced_scenario_and_writes_nothing(chdir_tmp, capsys):
    f = write_yaml(chdir_tmp / "standin.yaml", STANDIN)
    assert main(["compare", str(f), "--out", "out"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"{f}: plant.type: ailc compare needs a jsbsim scenario")
    assert not (chdir_tmp / "out").exists() and not (chdir_tmp / "runs").exists()


@pytest.mark.parametrize(
    "change, args, message",
    [
        (lambda d: d["controller"].update(c1=-3), [], "controller.c1: must be > 0, got -3"),
        (lambda d: d.update(colour="red"), [], "colour: unknown key"),
        (None, ["--trials", "0"], "--trials: must be >= 1, got 0"),
    ],
    ids=["bad-value", "unknown-key", "trials"],
)
def test_compare_bad_input_is_one_line_and_exit_2(chdir_tmp, capsys, change, args, message):
    data = copy.deepcopy(STANDIN)
    data["plant"] = {"type": "jsbsim", "aircraft": "737"}
    if change:
        change(data)
    f = write_yaml(chdir_tmp / "s.yaml", data)
    assert main(["compare", str(f), "--out", "out", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert not (chdir_tmp / "out").exists()


@pytest.mark.parametrize(
    "scenario, options, message",
    [
        ("standin.yaml", {"trials": 0}, "standin.yaml: plant.type: ailc compare needs a jsbsim scenario"),
        ("s.yaml", {"trials": 0}, "--trials: must be >= 1, got 0"),
        ("s.yaml", {"workers": 0}, "--workers: must be >= 1, got 0"),
        ("s.yaml", {"out": " "}, "--out: must not be empty"),
        ("s.yaml", {"overrides": {"controller.c1": -3}}, "controller.c1: must be > 0, got -3"),
        ("nope.yaml", {}, "nope.yaml: no such scenario file"),
    ],
    ids=["reduced", "trials", "workers", "out", "override", "missing"],
)
def test_the_function_refuses_bad_input_with_the_commands_message(chdir_tmp, scenario, options, message):
    write_yaml(chdir_tmp / "standin.yaml", STANDIN)
    write_yaml(chdir_tmp / "s.yaml", {**STANDIN, "plant": {"type": "jsbsim", "aircraft": "737"}})
    with pytest.raises(AILCError) as err:
        ailc.compare(scenario, **options)
    assert str(err.value).startswith(message) or message in str(err.value)
    assert sorted(os.listdir(chdir_tmp)) == ["s.yaml", "standin.yaml"]
    assert ailc.CompareResult is CompareResult


def test_compare_missing_file(chdir_tmp, capsys):
    assert main(["compare", "nope.yaml"]) == 2
    assert capsys.readouterr().err.strip() == "nope.yaml: no such scenario file"
    assert not (chdir_tmp / "runs").exists()
