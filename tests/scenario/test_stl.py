"""ailc.scenario.stl: rtamt's formulas, evaluated with numpy by rtamt's own discrete-time offline semantics
(checked against rtamt's evaluator, sample by sample), and the errors a formula can give."""

import numpy as np
import pytest

from ailc.scenario import stl

FORMULAS = [
    "always(abs(u) <= 0.3)",
    "eventually(z1 > 0.2)",
    "always[0.5:1.2](abs(z1) <= 0.8)",
    "eventually[0:0.3](u < -0.5) and historically(z1 >= -2)",
    "once[0.1:0.4](u*2 - z1 > 0.1) or not(always(u !== 0.3))",
    "historically[0:0.05](z1 == u) implies eventually[0.02:2.99](abs(u+z1) < 1)",
    "always[1.5:3.5](u <= 1)",  # the window runs past the end
    "(u >= z1) iff (z1 <= 0.1)",
    "(u >= z1) xor always(z1 <= 0.1)",
    "always[0s:500ms](sqrt(abs(u)) < exp(z1))",
    "once(u - z1 >= pow(z1, 2)) and historically[0.03:0.09](u / 2 > -3)",
]


def _rtamt(text: str, signals: dict, dt: float) -> np.ndarray:
    import rtamt

    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    for name in signals:
        spec.declare_var(name, "float")
    spec.spec = text
    spec.set_sampling_period(int(round(dt * 1000)), "ms", 0.1)
    spec.parse()
    n = len(next(iter(signals.values())))
    data = {"time": (np.arange(n) * dt).tolist(), **{k: v.tolist() for k, v in signals.items()}}
    return np.array([r[1] for r in spec.evaluate(data)])


@pytest.mark.parametrize("text", FORMULAS)
def test_robustness_equals_rtamts_own_evaluator_at_every_sample(text):
    rng = np.random.default_rng(abs(hash(text)) % 2**32)
    sig = {"u": rng.normal(size=200), "z1": rng.normal(size=200)}
    ref = _rtamt(text, sig, 0.01)
    f = stl.parse(text, ("u", "z1"), 0.01)
    mine = stl._Robustness(0.01, sig).visit(f.node)
    assert np.array_equal(np.isinf(mine), np.isinf(ref))
    fin = np.isfinite(ref)
    assert np.max(np.abs(mine[fin] - ref[fin])) <= 1e-12
    assert f.robustness(sig)[0] == mine[0]


def test_the_deciding_sample_is_the_extremum_of_the_outermost_operator():
    u = np.array([0.0, 0.1, 0.5, 0.2, 0.4, 0.0])
    f = stl.parse("always(abs(u) <= 0.3)", ("u",), 1.0)
    assert f.robustness({"u": u}) == (pytest.approx(-0.2), 2)
    g = stl.parse("always[3:5](u <= 0.3)", ("u",), 1.0)  # samples 3..5 from 0
    assert g.robustness({"u": u}) == (pytest.approx(-0.1), 4)
    assert g.robustness({"u": u}, at=1) == (pytest.approx(-0.1), 4)
    h = stl.parse("eventually(u >= 0.45)", ("u",), 1.0)
    assert h.robustness({"u": u}, at=3) == (pytest.approx(-0.05), 4)
    assert f.signals == ("u",) and stl.parse("always(u < z1)", ("z1", "u"), 1.0).signals == ("z1", "u")


@pytest.mark.parametrize(
    "text, period, words",
    [
        ("always(w <= 1)", 0.01, "unknown signal 'w' (signals: u, z1)"),
        ("always(u <= 1", 0.01, "Syntax ERROR"),
        ("u until z1 > 0", 0.01, "the operator 'until' is not supported"),
        ("rise(u > 1)", 0.01, "the operator 'rise' is not supported"),
        ("always[0.005:1](u < 1)", 0.01, "not a whole number of sample periods"),
        ("always[2:1](u < 1)", 0.01, "is empty"),
        ("always[1s:2s](u < 1)", 1.0, "no time unit"),
        ("   ", 0.01, "must be a formula"),
    ],
)
def test_a_bad_formula_says_why_in_one_line(text, period, words):
    with pytest.raises(stl.FormulaError) as e:
        stl.parse(text, ("u", "z1"), period, unit_free=period == 1.0)
    assert words in str(e.value) and "\n" not in str(e.value)


# --- hostile formulas (issue 36): refused in one line, fast, with nothing on stderr --------------

HOSTILE = [
    # a bound below 0 (the always[-1:2]; these two are not the issue's)
    ("always[-1:2](u <= 1)", "is negative"),
    ("historically[-3:-1](u <= 1)", "is negative"),
    ("eventually[0:-0.5](u <= 1)", "is negative"),
    # a bound too large for a float, and a constant that is
    ("always[0:" + "9" * 400 + "](u <= 1)", "digits"),
    ("once[0:" + "7" * 40 + "ms](u <= 1)", "past the end"),
    ("u <= 1e400", "too large for a float"),
    # a character the lexer does not know (it skipped it and read another formula)
    ("abs(u) >= \u22121", "U+2212 (MINUS SIGN)"),
    ("abs(u) \u2264 1", "U+2264"),
    ("always(u <=\u00a01)", "U+00A0"),
    ("always(u <= \uff11)", "U+FF11"),
    ("always(u <= 1)\x07", "U+0007"),
    # too long, too deep
    ("always(u <= 1) and " * 60000 + "always(u <= 1)", "characters long"),
    ("not " * 150 + "(u <= 1)", "nested too deeply"),
    ("(" * 600 + "u <= 1" + ")" * 600, "nested too deeply"),
    ("abs(" * 120 + "u" + ")" * 120 + " <= 1", "nested too deeply"),
    ("u" + "+u" * 500 + " <= 1", "nested too deeply"),
]


@pytest.mark.parametrize("text, words", HOSTILE, ids=[w + f"-{i}" for i, (_, w) in enumerate(HOSTILE)])
def test_a_hostile_formula_is_refused_in_one_line_fast_and_quietly(text, words, capfd):
    import time

    t0 = time.perf_counter()
    with pytest.raises(stl.FormulaError) as e:
        stl.parse(text, ("u", "z1"), 0.01, horizon=(300, "the trial (time.T = 3 s)"))
    assert time.perf_counter() - t0 < 3.0
    assert words in str(e.value) and "\n" not in str(e.value), str(e.value)
    out, err = capfd.readouterr()
    assert out == err == ""  # rtamt's lexer lines (token recognition error ...) are not printed


def test_a_window_past_the_signal_reads_what_exists_and_costs_no_memory():
    u = np.array([0.0, 0.5, 0.2, 0.9])
    for text in ("always[0:1e9](u <= 1)", "historically[0:1e12](u <= 1)"):
        f = stl.parse(text, ("u",), 1.0)  # (no horizon: parse alone clips at the signal)
        assert f.robustness({"u": u})[0] == pytest.approx(0.1 if text[0] == "a" else 1.0)
    late = stl.parse("eventually[5:1e9](u >= 0)", ("u",), 1.0)
    assert late.robustness({"u": u}) == (-np.inf, 0)  # no sample in the window: rtamt's -inf


def test_undetermined_samples_are_left_out_and_the_rest_decide(capfd):
    """NaN where a sample is undetermined (sqrt of a negative, 0/0, inf - inf); the others decide;
    -inf is a violation (u/0 of a negative u), +inf holds; no numpy warning."""
    u = np.array([-1.0, 0.25, -4.0, 0.81])
    f = stl.parse("always(sqrt(u) >= 0.6)", ("u",), 1.0)
    assert f.robustness({"u": u}) == (pytest.approx(-0.1), 1)  # sqrt(0.25) = 0.5 at sample 1
    g = stl.parse("eventually[0:1](pow(u, 0.5) >= 0.6)", ("u",), 1.0)
    assert g.robustness({"u": u}, at=2) == (pytest.approx(0.3), 3)
    h = stl.parse("always(u / z1 <= 1)", ("u", "z1"), 1.0)
    assert h.robustness({"u": np.array([0.0, 1.0]), "z1": np.array([0.0, 0.0])})[0] == -np.inf
    k = stl.parse("always(exp(u) >= 1) or always(u <= 0)", ("u",), 1.0)
    assert np.isnan(stl.parse("always(sqrt(u) >= 1)", ("u",), 1.0).robustness({"u": -np.ones(3)})[0])
    assert k.robustness({"u": np.array([1000.0, 800.0])})[0] == np.inf
    j = stl.parse("always[0:2](sqrt(u) >= 0.6)", ("u",), 1.0)
    assert j.robustness({"u": u})[0] == pytest.approx(-0.1)  # the sliding window too
    assert capfd.readouterr() == ("", "")
