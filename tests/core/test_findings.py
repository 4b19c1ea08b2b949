"""Every finding's verdict word follows from its own numbers by its stated rule, and its words do not
contradict it: a table of synthetic campaigns for each finding and each verdict (yes, partly, no,
n/a, undetermined), diverged campaigns, pinned estimates, growing u, disturbances on and off."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from ailc.commands.explain.reflights import TWIN, TWIN_CLIPPED, Outcome, _finding
from ailc.controllers import ailc_findings
from ailc.controllers.ailc_config import AILCConfig
from ailc.core.findings import RULES, THRESHOLDS, LearningBar
from ailc.flying.results import CampaignResult, Trace, finite_json
from ailc.judging.verdicts import (
    check_assumption3,
    check_assumption5,
    check_error_to_zero,
    check_learning,
    check_repetition,
    check_stability,
    check_u_in_range,
    check_u_physical,
    check_u_settles,
    check_u_smooth,
    twin_verdict,
)
from ailc.plants.facts import Assumption3, ModelParams, PlantFacts
from jsbsim_bridge import findings as jsbsim_findings

MODEL = ModelParams(Lbar_a=0.64, M_delta=2.4)  # P1 = 1/0.64 = 1.5625, P2 = 1/2.4 = 0.41667


def rows(z1, u=None, *, diverged_at=None, P=(1.5625, 0.41667), est_growth=1.0, sat=None, dv=None, reset=0.0):
    """Trial rows: max|z1| per trial (rms = half of it), max|u| (default flat 0.1), the AILC's
    estimates (P1, P2 at the end of each trial; the weights growing by ``est_growth`` over the
    campaign), the sat_steps and max_abs_dV columns when given. ``diverged_at``: that trial diverged."""
    n = len(z1)
    u = [0.1] * n if u is None else u
    out = []
    for i in range(n):
        k = i + 1
        g = est_growth ** (i / max(n - 1, 1))
        r = {
            "trial": k,
            "max_abs_z1": z1[i],
            "rms_z1": z1[i] / 2,
            "max_abs_u": u[i],
            "norm_u": u[i],
            "samples": 100,
            "diverged": int(k == diverged_at),
            "stop_time": 1.0,
            "reason": "boom" if k == diverged_at else "",
            "reset_error": reset,
            "w1_norm": g,
            "w2_norm": g,
            "w3_norm": g,
            "S1": 0.1,
            "S2": 0.1,
            "S3": 0.1,
            "P1": P[0],
            "P2": P[1],
            "delta_k": max(1.0 / k**2, 0.1),
        }
        if sat is not None:
            r["sat_steps"] = sat[i]
        if dv is not None:
            r["max_abs_dV"] = dv[i]
        out.append(r)
    return out


LEARN = [1.0, 0.5, 0.2, 0.1, 0.05]  # last / first = 5%
EARLY_GROWTH = [0.1, 0.1] + [0.1 * 1.5**i for i in range(5)] + [0.1 * 1.5**4] * 5  # then flat
STALL = [1.0, 0.8, 0.7, 0.6, 0.6]  # 60%
HALF = [1.0, 0.6, 0.4, 0.35, 0.3]  # 30%


def _judged_again(f) -> str:
    """The verdict the rule gives on the finding's numbers as summary.json holds them."""
    return RULES[f.key].verdict(json.loads(json.dumps(finite_json(f.numbers))))


CASES = [
    # (id, finding, expected verdict, words it must say, words it must not say)
    ("stability yes", lambda: check_stability(rows(LEARN)), "yes", ["without diverging"], ["stopped"]),
    ("stability no", lambda: check_stability(rows(LEARN, diverged_at=5)), "no", ["trial 5 diverged"], []),
    ("learning yes", lambda: check_learning(rows(LEARN)), "yes", ["the controller learns."], ["partly"]),
    ("learning partly", lambda: check_learning(rows(HALF)), "partly", ["learns only partly"], []),
    ("learning no", lambda: check_learning(rows(STALL)), "no", ["does not learn"], []),
    (
        "learning diverged after learning",
        lambda: check_learning(rows(LEARN + [1.0], diverged_at=6)),
        "partly",
        ["then trial 6 diverged"],
        ["the controller learns."],
    ),
    (
        "learning n/a",
        lambda: check_learning(rows([1.0, 2.0], diverged_at=2)),
        "n/a",
        ["Only one complete"],
        [],
    ),
    ("error_to_zero yes", lambda: check_error_to_zero(rows(LEARN)), "yes", ["5% of trial 1"], ["diverged"]),
    ("error_to_zero partly", lambda: check_error_to_zero(rows(HALF)), "partly", [], []),
    ("error_to_zero no", lambda: check_error_to_zero(rows(STALL)), "no", [], []),
    (
        "error_to_zero no: diverged",
        lambda: check_error_to_zero(rows(LEARN + [1.0], diverged_at=6)),
        "no",
        ["trial 6 diverged"],
        [],
    ),
    ("error_to_zero n/a", lambda: check_error_to_zero(rows([1.0])), "n/a", ["Too few"], []),
    ("u_settles yes", lambda: check_u_settles(rows(LEARN)), "yes", ["does not grow"], ["keeps growing"]),
    (
        "u_settles partly",
        lambda: check_u_settles(rows([1.0] * 12, EARLY_GROWTH)),
        "partly",
        ["settled late"],
        ["keeps growing"],
    ),
    (
        "u_settles no",
        lambda: check_u_settles(rows(LEARN, [0.1, 0.2, 0.4, 0.8, 1.6])),
        "no",
        ["keeps growing"],
        ["settled late"],
    ),
    (
        "u_settles no: diverged",
        lambda: check_u_settles(rows(LEARN + [1.0], diverged_at=6)),
        "no",
        ["trial 6 diverged"],
        ["does not grow"],
    ),
    ("u_settles n/a", lambda: check_u_settles(rows([1.0])), "n/a", ["Too few"], []),
    ("u_physical yes", lambda: check_u_physical(rows(LEARN, [0.3] * 5)), "yes", [], ["far beyond"]),
    ("u_physical no", lambda: check_u_physical(rows(LEARN, [3.0] * 5)), "no", ["far beyond"], []),
    ("u_in_range n/a", lambda: check_u_in_range(rows(LEARN), None), "n/a", ["No actuator range"], []),
    ("u_in_range yes", lambda: check_u_in_range(rows(LEARN, sat=[0] * 5), (-0.3, 0.3)), "yes", [], []),
    (
        "u_in_range partly",
        lambda: check_u_in_range(rows(LEARN, sat=[5, 2, 0, 0, 0]), (-0.3, 0.3)),
        "partly",
        ["7 samples in 2 trials (0 in the last)"],
        [],
    ),
    ("u_in_range no", lambda: check_u_in_range(rows(LEARN, sat=[5, 2, 0, 0, 1]), (-0.3, 0.3)), "no", [], []),
    ("assumption5 yes", lambda: check_assumption5(rows(LEARN)), "yes", ["bit-identical"], []),
    ("assumption5 no", lambda: check_assumption5(rows(LEARN, reset=1e-3)), "no", [], ["bit-identical"]),
    (
        "assumption3 yes",
        lambda: check_assumption3(MODEL, Assumption3(0.5, 0.9, 2.0, 3.0)),
        "yes",
        ["holds"],
        [],
    ),
    (
        "assumption3 no",
        lambda: check_assumption3(MODEL, Assumption3(0.7, 0.9, 2.0, 3.0)),
        "no",
        ["a1 = 0.64 < a1_min = 0.7"],
        [],
    ),
    ("assumption1 yes", lambda: jsbsim_findings.findings(rows(LEARN, dv=[0.3] * 5))[0], "yes", [], []),
    ("assumption1 n/a", lambda: jsbsim_findings.findings(rows(LEARN, dv=[math.nan] * 5))[0], "n/a", [], []),
    (
        "assumption1 no",
        lambda: jsbsim_findings.findings(rows(LEARN, dv=[0.3, 2.5, 0.3, 0.3, 0.3]))[0],
        "no",
        ["2.5 m/s (trial 2)"],
        [],
    ),
]

VARIED = PlantFacts("reduced", "reduced model", 0.01, disturbances=(("sensor", "noise"),), varied=True)
REPEATED = PlantFacts("reduced", "reduced model", 0.01, disturbances=(("gust", "repeated"),), varied=False)
FLOOR = list(np.geomspace(1.0, 0.05, 20)) + [0.05 * (1 + 0.01 * (-1) ** i) for i in range(30)]
RISING = list(np.geomspace(1.0, 0.05, 20)) + list(np.geomspace(0.05, 0.5, 30))
CASES += [
    (
        "repetition repeated, learned",
        lambda: check_repetition(rows(LEARN), REPEATED),
        "yes",
        ["learned it (last max|z1| 5%"],
        ["only partly"],
    ),
    (
        "repetition repeated, not learned",
        lambda: check_repetition(rows(STALL), REPEATED),
        "partly",
        ["only partly"],
        [],
    ),
    (
        "repetition repeated, diverged",
        lambda: check_repetition(rows(LEARN + [9.0], diverged_at=6), REPEATED),
        "no",
        ["yet trial 6 diverged"],
        ["may learn", "learned it (last"],
    ),
    (
        "repetition varied, floor",
        lambda: check_repetition(rows(FLOOR), VARIED),
        "partly",
        ["settled on a floor"],
        [],
    ),
    ("repetition varied, rising", lambda: check_repetition(rows(RISING), VARIED), "no", ["not falling"], []),
    (
        "repetition varied, diverged",
        lambda: check_repetition(rows(FLOOR[:-1] + [9.0], diverged_at=50), VARIED),
        "no",
        ["diverged: no floor"],
        [],
    ),
    ("repetition varied, too few", lambda: check_repetition(rows(LEARN[:4]), VARIED), "n/a", ["too few"], []),
]

BOXED = AILCConfig(P1_bounds=(1.0, 1.13), P2_bounds=(0.2, 0.9), nodes=9)
FREE = AILCConfig(nodes=9)


def ailc(key: str, r, config=FREE):
    return next(f for f in ailc_findings.findings(r, config, MODEL, Assumption3()) if f.key == key)


CASES += [
    ("p_estimates yes", lambda: ailc("p_estimates", rows(LEARN)), "yes", ["both estimate"], []),
    (
        "p_estimates partly: a factor 3 off",
        lambda: ailc("p_estimates", rows(LEARN, P=(1.13 / 3, 0.41667))),
        "partly",
        ["x0.241"],
        ["both estimate"],
    ),
    (
        "p_estimates partly: on its bound",
        lambda: ailc("p_estimates", rows(LEARN, P=(1.13, 0.41667)), BOXED),
        "partly",
        ["held at its projection bound"],
        ["both estimate"],
    ),
    (
        "p_estimates no: wrong sign",
        lambda: ailc("p_estimates", rows(LEARN, P=(-0.5, 0.41667))),
        "no",
        ["wrong sign"],
        [],
    ),
    (
        "p_estimates no: a factor 20",
        lambda: ailc("p_estimates", rows(LEARN, P=(1.5625 * 20, 0.41667))),
        "no",
        [],
        [],
    ),
    (
        "p_estimates: the last complete trial's",
        lambda: ailc("p_estimates", rows(LEARN + [1.0], diverged_at=6, P=(1.5, 0.4))),
        "yes",
        ["end of trial 5"],
        [],
    ),
    ("estimates_bounded yes", lambda: ailc("estimates_bounded", rows([1.0] * 10)), "yes", [], ["held by"]),
    (
        "estimates_bounded partly: growing",
        lambda: ailc("estimates_bounded", rows([1.0] * 10, est_growth=3.0)),
        "partly",
        ["still growing"],
        [],
    ),
    (
        "estimates_bounded partly: pinned",
        lambda: ailc("estimates_bounded", rows([1.0] * 10, P=(1.13, 0.4)), BOXED),
        "partly",
        ["held by the projection: P1 = 1.13"],
        [],
    ),
    ("estimates_bounded no", lambda: ailc("estimates_bounded", rows(LEARN, P=(math.nan, 0.4))), "no", [], []),
    ("estimates_bounded n/a", lambda: ailc("estimates_bounded", rows([1.0])), "n/a", [], []),
    ("robust_gain yes", lambda: ailc("robust_gain", rows(LEARN)), "yes", ["without destabilising"], []),
    (
        "robust_gain undetermined",
        lambda: ailc("robust_gain", rows([1.0] * 12 + [9.0], diverged_at=13)),
        "undetermined",
        ["unchanged from trial 12", "is not the cause (it did not grow)", "undetermined"],
        ["design itself", "lost stability"],
    ),
    (
        "robust_gain undetermined: it grew",
        lambda: ailc("robust_gain", rows([1.0, 9.0], diverged_at=2)),
        "undetermined",
        ["against 1 in trial 1", "whether its growth is the cause is undetermined"],
        ["not the cause"],
    ),
    (
        "robust_gain undetermined: trial 1",
        lambda: ailc("robust_gain", rows([9.0], diverged_at=1)),
        "undetermined",
        ["the first trial"],
        ["design itself"],
    ),
]


def _result(u: np.ndarray, dt: float = 0.01, u_range=(-0.3, 0.3)) -> CampaignResult:
    t = np.arange(len(u)) * dt
    data = np.column_stack([t, u])
    facts = PlantFacts("reduced", "x", dt, u_range=u_range)
    tr = Trace(1, data, ("t", "u"), np.zeros((len(u), 0)))
    return CampaignResult("x", facts, [], [], {1: tr}, np.zeros(0), 1)


def _agreement(different: list, rms: float, mx: float) -> dict:
    """compare's agreement of the two campaigns: the claims they differ on, last-trial ratios."""
    return {
        "same_verdict": ["a"],
        "different_verdict": different,
        "last_rms_z1_jsbsim_over_twin": rms,
        "last_max_abs_z1_jsbsim_over_twin": mx,
    }


T = np.arange(2000) * 0.01
CASES += [
    ("u_smooth yes", lambda: check_u_smooth(_result(0.1 * np.sin(0.5 * T))), "yes", ["smooth"], ["chatters"]),
    (
        "u_smooth no: 24 Hz",
        lambda: check_u_smooth(_result(0.05 * np.sin(2 * np.pi * 24 * T))),
        "no",
        ["chatters", "peak at 24 Hz"],
        [],
    ),
    (
        "u_smooth yes: a small ripple",
        lambda: check_u_smooth(_result(0.1 * np.sin(0.5 * T) + 1e-5 * np.sin(2 * np.pi * 24 * T))),
        "yes",
        [],
        ["chatters"],
    ),
    (
        "u_smooth n/a",
        lambda: check_u_smooth(
            CampaignResult("x", PlantFacts("reduced", "x", 0.01), [], [], {}, np.zeros(0), 1)
        ),
        "n/a",
        [],
        [],
    ),
    (
        "twin yes",
        lambda: twin_verdict(_agreement([], 0.86, 0.84)),
        "yes",
        ["a stand-in for learning"],
        ["not a stand-in"],
    ),
    ("twin partly", lambda: twin_verdict(_agreement([], 3.0, 1.0)), "partly", [], []),
    ("twin no", lambda: twin_verdict(_agreement(["u_settles"], 1.0, 1.0)), "no", ["differ on u_settles"], []),
]


def _o(name, saves, broad=False):
    return Outcome(name, f"what {name} removes", saves, broad, "runs to its end" if saves else "diverges")


AS_WAS = Outcome("as it was", "", None, False, "diverges (as recorded)")


def _cause(outcomes, **kw):
    return _finding(3, "diverged", [AS_WAS, *outcomes], **kw)


CASES += [
    (
        "cause yes: the one narrow removal that saves it",
        lambda: _cause([_o("a", True), _o("b", False), _o("c", True, broad=True)]),
        "yes",
        ["its cause is what a removes (removed by: a)", "c save it too"],
        ["undetermined"],
    ),
    (
        "cause undetermined: two narrow removals save it",
        lambda: _cause([_o("a", True), _o("b", True)]),
        "undetermined",
        ["2 narrow removals save it (a, b)"],
        ["its cause is what"],
    ),
    (
        "cause yes: no narrow one, one broad change",
        lambda: _cause([_o("a", False), _o("c", True, broad=True), _o("d", False, broad=True)]),
        "yes",
        ["its cause is what c removes", "no narrow suspect's removal saves it"],
        [],
    ),
    (
        "cause undetermined: two broad changes",
        lambda: _cause([_o("a", False), _o("c", True, broad=True), _o("d", True, broad=True)]),
        "undetermined",
        ["2 broad changes save it"],
        [],
    ),
    (
        "cause undetermined: nothing saves it",
        lambda: _cause([_o("a", False), _o("c", False, broad=True)]),
        "undetermined",
        ["no removal saves it"],
        ["its cause is what"],
    ),
    (
        "cause undetermined: not reproduced",
        lambda: _cause([_o("a", True)], reproduced=False),
        "undetermined",
        ["did not come out the same"],
        ["its cause is what"],
    ),
    (
        "cause undetermined: a narrow suspect beyond the budget",
        lambda: _cause([_o("c", True, broad=True)], unflown=(["a"], [])),
        "undetermined",
        ["the narrow suspects a were beyond the budget"],
        [],
    ),
    (
        "cause undetermined: a broad one beyond the budget",
        lambda: _cause([_o("a", False), _o("c", True, broad=True)], unflown=([], ["d"])),
        "undetermined",
        ["the broad changes d were beyond the budget"],
        [],
    ),
    (
        "cause undetermined: not flown",
        lambda: _finding(12, "diverged", [], flown=False, not_flown="it needs 13 trials"),
        "undetermined",
        ["it needs 13 trials"],
        [],
    ),
    (
        "cause yes: the twin flies unclipped, not within the limits",
        lambda: _cause([_o(TWIN, True, broad=True), _o(TWIN_CLIPPED, False, broad=True)]),
        "yes",
        ["its cause is the elevator's limits"],
        [],
    ),
    (
        "cause yes: the twin within the limits flies too: the aircraft",
        lambda: _cause([_o(TWIN, True, broad=True), _o(TWIN_CLIPPED, True, broad=True)]),
        "yes",
        [f"its cause is what {TWIN} removes"],
        ["limits ("],
    ),
    (
        "cause n/a",
        lambda: _finding(None, "no trial diverged and the learning bar is met", []),
        "n/a",
        ["Nothing to explain"],
        [],
    ),
]


@pytest.mark.parametrize("make, expected, say, never", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_finding_follows_its_rule_and_its_words_agree(make, expected, say, never):
    f = make()
    assert f.verdict == expected, f.text
    assert RULES[f.key].verdict(f.numbers) == f.verdict and _judged_again(f) == f.verdict
    assert f.rule == RULES[f.key].statement
    for words in say:
        assert words in f.text, (words, f.text)
    for words in never:
        assert words not in f.text, (words, f.text)


def test_every_rule_is_tried_for_each_of_its_verdicts():
    """The table above covers each rule's every verdict but those a rule cannot give."""
    seen = {}
    for _, make, expected, *_ in CASES:
        seen.setdefault(make().key, set()).add(expected)
    binary = {"partly", "n/a"}
    never = {
        "stability": binary,
        "u_physical": binary,
        "assumption5": binary,
        "assumption3": binary,
        "assumption1": {"partly"},
        "robust_gain": {"no", "partly", "n/a"},
        "u_smooth": {"partly"},
        "twin_learning": {"n/a"},
        "p_estimates": {"n/a"},
        "repetition": set(),
        "estimates_bounded": set(),
        "learning": set(),
        "error_to_zero": set(),
        "u_settles": set(),
        "u_in_range": set(),
        "cause": {"partly", "no"},
    }
    for key, verdicts in seen.items():
        assert verdicts | never[key] >= {"yes", "partly", "no", "n/a"} - {"undetermined"}, (key, verdicts)


def test_the_learning_bar_says_which_parts_it_misses():
    bar = LearningBar("t", z1_ratio=0.2, rms_ratio=0.1, max_abs_dV=1.0, min_trials=50)
    good = {"z1_ratio": 0.05, "rms_ratio": 0.02, "max_abs_dV": 0.4, "diverged_trial": None}
    assert bar.unmet(good, 20, 20) == ["at least 50 trials (20 run)"] and not bar.met(good, 20, 20)
    assert bar.unmet(good, 50, 50) == [] and bar.met(good, 50, 50)
    assert bar.unmet({**good, "rms_ratio": 0.3, "diverged_trial": 7}, 50, 50) == [
        "last rms z1 / trial 1's <= 0.1 (got 0.3)",
        "nothing diverged (trial 7 did)",
    ]
    assert THRESHOLDS["learns"] == 0.2
