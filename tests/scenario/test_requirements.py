"""ailc.scenario.requirements: the issue's example requirements on a campaign (their robustness against
the numbers they read, computed here by hand), the campaign's robustness in summary.json, and a
bad block is one line naming the file and the key."""

import copy
import csv
import json
import math

import numpy as np
import pytest
from conftest import write_yaml

from ailc.cli import main
from ailc.scenario import requirements as req

SERIES = ("trial", "rms_z1", "max_abs_z1", "max_abs_u", "norm_u", "stop_time", "diverged", "sat_steps")


def _reqs(block, T=3.0, dt=0.001):
    return req.validate("requirements", block, T=T, dt=dt, trace=req.TRACE_SIGNALS[:-1], series=SERIES)


def _rows(max_z1, diverged=None):
    return [
        {
            "trial": k + 1,
            "rms_z1": 0.5 * m,
            "max_abs_z1": m,
            "max_abs_u": 0.1,
            "norm_u": 1.0,
            "stop_time": 3.0,
            "diverged": (diverged or [0] * len(max_z1))[k],
            "sat_steps": 0,
        }
        for k, m in enumerate(max_z1)
    ]


def test_from_trial_k_on_normalised_by_trial_one():
    """'from trial 3 on, max|z1| <= 10% of trial 1's': 0.1 - the largest ratio from trial 3 (holds
    when >= 0), decided where that ratio is largest; a sign error or a missed normalisation fails."""
    rs = _reqs(
        {
            "learned": {
                "over": "trials",
                "at": 3,
                "normalise": ["max_abs_z1"],
                "formula": "always(max_abs_z1 <= 0.1)",
            }
        }
    )
    v = req.evaluate(rs, _rows([2.0, 0.5, 0.15, 0.12, 0.1]), 5)
    (o,) = v.outcomes
    assert o.robustness == pytest.approx(0.1 - 0.15 / 2.0) and o.trial == 3 and o.holds
    v = req.evaluate(rs, _rows([2.0, 0.5, 0.15, 0.3, 0.1]), 5)
    assert v.robustness == pytest.approx(0.1 - 0.15) and v.outcomes[0].trial == 4 and v.violated == "learned"


def test_last_trial_scale_and_no_divergence():
    rs = _reqs(
        {
            "last": {
                "over": "trials",
                "at": "last",
                "normalise": ["rms_z1"],
                "scale": 0.1,
                "formula": "always(rms_z1 <= 0.1)",
            },
            "no_divergence": {"over": "trials", "formula": "always(diverged < 0.5)", "scale": 0.5},
        }
    )
    v = req.evaluate(rs, _rows([1.0, 0.5, 0.3, 0.05]), 4)
    assert [o.robustness for o in v.outcomes] == pytest.approx([(0.1 - 0.05) / 0.1, 1.0])
    assert v.robustness == pytest.approx(0.5) and v.violated == ""
    # a campaign that stopped at trial 2 (diverged): the trials after it repeat trial 2
    v = req.evaluate(rs, _rows([1.0, 3.0], diverged=[0, 1]), 4)
    assert v.outcomes[1].robustness == -1.0 and v.outcomes[1].trial == 2
    assert v.outcomes[0].robustness == pytest.approx((0.1 - 3.0) / 0.1) and v.violated == "last"


def test_trace_requirements_on_a_flown_campaign(small, tmp_path):
    """'in every trial, always |u| <= B' and 'in the last trial, after t = 1 s, always |z1| <= b'
    against the trace kept: B - max|u| and b - max_{t >= 1} |z1|; summary.json states them."""
    raw = copy.deepcopy(small)
    raw["trials"], raw["time"], raw["traces"] = 3, {"T": 2.0, "dt": 0.001}, {"keep": [1, 2, 3]}
    raw["requirements"] = {
        "elevator": {"over": "trace", "formula": "always(abs(u) <= 40)"},
        "settled": {"over": "trace", "trials": "last", "at": 1.0, "formula": "always(abs(z1) <= 0.0087)"},
    }
    f = write_yaml(tmp_path / "s.yaml", raw)
    assert main(["run", str(f), "--out", str(tmp_path / "r"), "--quiet"]) == 0
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())["requirements"]
    traces = sorted((tmp_path / "r" / "traces").glob("trial_*.npz"))
    assert len(traces) == 3, traces
    data = []
    for p in traces:
        z = np.load(p)
        labels = list(z["trace_labels"])
        data.append({k: z["data"][:, labels.index(k)] for k in ("t", "u", "z1")})
    max_u = max(float(np.max(np.abs(d["u"]))) for d in data)
    last = data[-1]
    late = last["t"] >= 1.0 - 1e-9
    got = {o["name"]: o for o in summary["requirements"]}
    assert got["elevator"]["robustness"] == pytest.approx(40 - max_u, abs=1e-9)
    assert got["settled"]["robustness"] == pytest.approx(
        0.0087 - float(np.max(np.abs(last["z1"][late]))), abs=1e-9
    )
    assert got["settled"]["trial"] == 3 and got["settled"]["time_s"] >= 1.0
    assert summary["robustness"] == pytest.approx(min(o["robustness"] for o in got.values()))
    rows = list(csv.DictReader(open(tmp_path / "r" / "trials.csv")))
    assert "req_elevator" in rows[0] and math.isfinite(float(rows[0]["req_elevator"]))


BAD = [
    (
        {"x": {"over": "trace", "formula": "always(abs(w) <= 1)"}},
        "requirements.x.formula: unknown signal 'w'",
    ),
    ({"x": {"over": "trace", "formula": "always(abs(u) <= 1"}}, "requirements.x.formula: "),
    ({"x": {"over": "trials", "formula": "always(max_abs_u <= 1)", "at": 0}}, "requirements.x.at: "),
    ({"x": {"over": "trials", "formula": "always(max_abs_u <= 1)", "at": "first"}}, "requirements.x.at: "),
    ({"x": {"over": "trace", "formula": "always(u <= 1)", "at": 9.0}}, "requirements.x.at: must be within"),
    ({"x": {"over": "trace", "formula": "always(u <= 1)", "normalise": ["u"]}}, "requirements.x.normalise: "),
    (
        {"x": {"over": "trials", "formula": "always(rms_z1 <= 1)", "trials": "last"}},
        "requirements.x.trials: ",
    ),
    (
        {"x": {"over": "trials", "formula": "always(rms_z1 <= 1)", "normalise": ["zz"]}},
        "requirements.x.normalise: 'zz' is not",
    ),
    ({"x": {"over": "space", "formula": "always(u <= 1)"}}, "requirements.x.over: "),
    ({"x": {"formula": "always(u <= 1)"}}, "requirements.x"),
    ({"x": {"over": "trace", "formula": "always(u <= 1)", "scale": 0}}, "requirements.x.scale: must be > 0"),
    ({"1x": {"over": "trace", "formula": "always(u <= 1)"}}, "requirements.1x: "),
    ({"x": {"over": "trace", "formula": "always(V_T <= 1)"}}, "requirements.x.formula: unknown signal 'V_T'"),
    ([1, 2], "requirements: must be a mapping"),
]


@pytest.mark.parametrize("block, words", BAD, ids=[w for _, w in BAD])
def test_a_bad_requirements_block_is_one_line_naming_the_file_and_key(small, tmp_path, capsys, block, words):
    raw = copy.deepcopy(small)
    raw["requirements"] = block
    f = write_yaml(tmp_path / "bad.yaml", raw)
    assert main(["run", str(f), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(str(f)) and words in err, err
    assert not (tmp_path / "r").exists()


# --- issue 36 ----------------------------------------------------------------------------------

BOUNDS = [
    (
        {"x": {"over": "trace", "formula": "always[-1:2](u <= 1)"}},
        "requirements.x.formula: the time bound -1 is negative",
    ),
    (
        {"x": {"over": "trace", "formula": "once[-0.2:0](u <= 1)"}},
        "requirements.x.formula: the time bound -0.2 is negative",
    ),
    (
        {"x": {"over": "trials", "formula": "always[0:" + "9" * 400 + "](rms_z1 <= 1)"}},
        "digits) is past the end",
    ),
    (
        {"x": {"over": "trace", "formula": "always[0:1e9](u <= 1)"}},
        "is past the end of the trial (time.T = 3 s)",
    ),
    ({"x": {"over": "trace", "formula": "eventually[0:3.5](u <= 1)"}}, "past the end of the trial"),
    ({"x": {"over": "trials", "formula": "always[0:200000](rms_z1 <= 1)"}}, "past the end of the trials"),
    (
        {"x": {"over": "trace", "formula": "abs(u) >= \u22121"}},
        "requirements.x.formula: character 11 is U+2212",
    ),
    ({"x": {"over": "trace", "formula": "always(u \u2265 0)"}}, "write >="),
]


@pytest.mark.parametrize("block, words", BOUNDS, ids=[w[-30:] for _, w in BOUNDS])
def test_a_bound_or_character_that_cannot_be_is_refused_by_validate_in_one_line(
    small, tmp_path, capfd, block, words
):
    raw = copy.deepcopy(small)
    raw["requirements"] = block
    f = write_yaml(tmp_path / "bad.yaml", raw)
    assert main(["validate", str(f)]) == 2
    out, err = capfd.readouterr()
    assert err.count("\n") == 1 and err.startswith(f"{f}: requirements.x.formula: ") and words in err, err
    assert "token recognition" not in err + out


def test_a_trace_requirements_robustness_is_divided_by_its_scale():
    """The trials' req_<name> columns hold the formula's robustness; the outcome is the smallest
    over the selected trials divided by scale (0.25: x 4), at the trial and time that decide it."""
    (r,) = _reqs({"x": {"over": "trace", "formula": "always(abs(u) <= 1)", "scale": 0.25, "trials": [2, 3]}})
    rows = [
        {"req_x": -0.5, "req_x_t": 0.1},  # trial 1: not selected
        {"req_x": 0.3, "req_x_t": 0.2},
        {"req_x": -0.1, "req_x_t": 0.7},
    ]
    (o,) = req.evaluate((r,), rows, 3).outcomes
    assert (o.robustness, o.trial, o.time) == (pytest.approx(-0.4), 3, 0.7) and o.holds is False
    (one,) = _reqs({"x": {"over": "trace", "formula": "always(abs(u) <= 1)", "scale": 2.0}})
    assert req.evaluate((one,), rows, 3).robustness == pytest.approx(-0.25)


def test_a_violation_without_bound_is_judged_and_nan_is_undetermined():
    (a, b) = _reqs(
        {
            "a": {"over": "trace", "formula": "always(abs(u) <= 1)"},
            "b": {"over": "trace", "formula": "always(u <= 2)"},
        }
    )
    rows = [{"req_a": -math.inf, "req_a_t": 0.5, "req_b": math.nan, "req_b_t": math.nan}]
    v = req.evaluate((a, b), rows, 1)
    assert [o.holds for o in v.outcomes] == [False, None]
    assert v.robustness == -math.inf and v.violated == "a"


def test_requirements_that_a_campaign_never_evaluates_are_warned_of():
    reqs = _reqs(
        {
            "late": {"over": "trials", "formula": "always(rms_z1 <= 1)", "at": 1000},
            "third": {"over": "trials", "formula": "always(rms_z1 <= 1)", "at": 3},
            "listed": {"over": "trace", "formula": "always(u <= 1)", "trials": [4, 7]},
            "partly": {"over": "trace", "formula": "always(u <= 1)", "trials": [1, 9]},
            "fine": {"over": "trials", "formula": "always(rms_z1 <= 1)", "at": "last"},
        }
    )
    words = req.unevaluated(reqs, 2)
    assert len(words) == 4 and all("\n" not in w for w in words)
    assert words[0].startswith("requirements.late.at: trial 1000 is after the campaign's last (2 trials)")
    assert words[1].startswith("requirements.third.at: trial 3")
    assert words[2].startswith("requirements.listed.trials: trial(s) 4, 7") and "never evaluated" in words[2]
    assert words[3].startswith("requirements.partly.trials: trial(s) 9") and "not read" in words[3]
    assert req.unevaluated(reqs, 1000) == []
    rows = _rows([0.1, 0.05])
    assert math.isnan(req.evaluate(reqs[:1], rows, 2).outcomes[0].robustness)
