"""Issue 25, the second half: tests that fail when a formula of the newer features is wrong.

Each value is compared with a closed form or an independent computation: the sweep's one-sided
Clopper-Pearson bound with the Beta quantile; the Dryden gust's spectrum with MIL-F-8785C's
formula (Welch's estimate over many realisations) and its start with the stationary variance;
the initial-state offset with the trace's first sample; the PD-ILC's lead with an impulse
and with the closed loop's group delay; the Monte Carlo draws with their stated seed rule,
whatever the order of the keys in the file.
"""

from __future__ import annotations

import copy
import math
import zlib

import numpy as np
import pytest
import scipy.signal
import scipy.stats
from conftest import SMALL, write_yaml

from ailc.batch.cases import parse_sweep
from ailc.batch.sweep import SweepOutcome, summary
from ailc.core.registry import controller_class
from ailc.flying.campaign import run_campaign
from ailc.plants import disturbances as dist
from ailc.plants.facts import Assumption3
from ailc.scenario.file import parse_scenario

# --- the one-sided 95% lower bound of a sweep's pass rate ---------------------------------------------

BOUNDS = [(20, 20), (20, 19), (10, 5), (1, 1), (1, 0), (100, 97), (8, 0), (37, 12), (400, 399)]


@pytest.mark.parametrize("n,k", BOUNDS, ids=[f"{k}_of_{n}" for n, k in BOUNDS])
def test_the_pass_rate_bound_is_the_one_sided_95_percent_clopper_pearson_bound(n, k):
    """The lower end of the exact one-sided 95% interval is Beta(k, n - k + 1)'s 5% quantile
    (0 for k = 0; 0.05^(1/n) for k = n): a two-sided bound (2.5%) or a 90% one (10%) fails."""
    rows = [{"pass": int(i < k), "error": "", "diverged": 0} for i in range(n)]
    got = summary(SweepOutcome(None, [], rows, "inline"))["pass_rate_lower_95"]
    want = 0.0 if k == 0 else scipy.stats.beta.ppf(0.05, k, n - k + 1)
    assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
    if k == n:
        assert got == pytest.approx(0.05 ** (1.0 / n), rel=1e-9)
    if 0 < k:
        for wrong in (0.025, 0.10):  # a two-sided 95% bound, a one-sided 90% bound
            assert abs(got - scipy.stats.beta.ppf(wrong, k, n - k + 1)) > 1e-4


# --- the Dryden vertical gust -------------------------------------------------------------------------


def _dryden_psd(f_hz, sigma, L, V):
    """MIL-F-8785C's vertical spectrum as a one-sided PSD in (m/s)^2/Hz: 2 pi Phi_w(2 pi f) with
    Phi_w(omega) = sigma^2 L/(pi V) (1 + 3 (L omega/V)^2) / (1 + (L omega/V)^2)^2, whose
    integral over omega in [0, inf) is sigma^2."""
    x = L * 2 * np.pi * f_hz / V
    return 2 * np.pi * sigma**2 * L / (np.pi * V) * (1 + 3 * x * x) / (1 + x * x) ** 2


def _gust(sigma, L, seed):
    return dist.from_config({"gust": {"sigma_mps": sigma, "length_m": L, "seed": seed, "per_trial": "vary"}})


#: octave bands, as multiples of the knee frequency V/(2 pi L)
BANDS = [0.25, 0.5, 1, 2, 4, 8, 16]


@pytest.fixture(scope="module")
def gust_spectrum():
    """Welch's PSD (20 s segments) of 40 realisations of 80 s (sigma 2 m/s, L 50 m, V 100 m/s:
    L/V = 0.5 s, the knee at 0.32 Hz; dt 0.01 s), averaged over the realisations."""
    d = _gust(2.0, 50.0, 7)
    psd = []
    for k in range(1, 41):
        f, p = scipy.signal.welch(dist.vertical_gust(d, 100.0, 0.01, 8000, k), fs=100.0, nperseg=2000)
        psd.append(p)
    return f, np.mean(psd, axis=0)


@pytest.mark.parametrize("band", BANDS, ids=[f"{b:g}x_the_knee" for b in BANDS])
def test_the_dryden_gust_has_mil_f_8785c_s_spectrum(gust_spectrum, band):
    """Octave by octave from a quarter of the knee to 32 times it, within 12% (280 averaged
    segments; measured within 5%): a filter pole off by 2 (L/V twice or half) moves the level
    below the knee by 2x, a first-order filter (no sqrt(3) zero) by 2x too, and the shape above."""
    f, p = gust_spectrum
    knee = 100.0 / 50.0 / (2 * np.pi)
    inside = (f >= band * knee) & (f < 2 * band * knee)
    assert np.mean(p[inside]) == pytest.approx(np.mean(_dryden_psd(f[inside], 2.0, 50.0, 100.0)), rel=0.12)


@pytest.mark.parametrize(
    "sigma,L,V,dt", [(1.5, 533.4, 200.0, 0.01), (3.0, 50.0, 100.0, 0.001)], ids=["737-like", "short-scale"]
)
def test_the_dryden_gust_starts_from_its_stationary_distribution(sigma, L, V, dt):
    """w(0) over 400 realisations has variance sigma^2 (within 30%: 4 standard errors), not 0
    (a start at rest), and the same as later samples (stationary from the first sample)."""
    d = _gust(sigma, L, 5)
    w = np.array([dist.vertical_gust(d, V, dt, 3, k) for k in range(1, 401)])
    assert np.var(w[:, 0]) == pytest.approx(sigma**2, rel=0.3)
    assert np.var(w[:, 2]) == pytest.approx(sigma**2, rel=0.3)
    assert abs(np.mean(w[:, 0])) < 4 * sigma / np.sqrt(400)


# --- the initial-state error: its sign against the trace ----------------------------------------------


@pytest.fixture(scope="module")
def offset_campaign():
    raw = copy.deepcopy(SMALL)
    raw["time"]["T"], raw["trials"], raw["traces"] = 0.05, 3, {"keep": [1, 2, 3]}
    raw["plant"]["initial_state"] = [0.05, 0.02, -0.01]
    raw["divergence"] = {"max_abs_u": 1e12, "max_abs_state": 1e6}  # (only t = 0 matters here)
    raw["reference"]["offset"] = "initial"
    raw["disturbances"] = {
        "initial_error": {
            "gamma_rad": 0.02,
            "alpha_rad": 0.01,
            "q_radps": 0.005,
            "seed": 4,
            "per_trial": "vary",
        }
    }
    return run_campaign(parse_scenario(raw))


@pytest.mark.parametrize("k", [1, 2, 3])
@pytest.mark.parametrize("column,x", [("init_dgamma", "x1"), ("init_dalpha", "x2"), ("init_dq", "x3")])
def test_the_initial_offset_in_trials_csv_is_the_trace_s_first_sample_minus_the_nominal(
    offset_campaign, k, column, x
):
    r = offset_campaign
    nominal = dict(zip(("x1", "x2", "x3"), (0.05, 0.02, -0.01)))
    tr = r.traces[k]
    first = tr.data[0, tr.labels.index(x)]
    d = r.rows[k - 1][column]
    assert abs(d) > 1e-4  # (drawn non-zero here, so that a sign shows)
    assert first - nominal[x] == pytest.approx(d, abs=1e-15)


# --- the PD-ILC's lead --------------------------------------------------------------------------------


def _pd_ilc(params: dict, **keys):
    raw = copy.deepcopy(SMALL)
    raw["time"]["T"] = 1.0
    raw["controller"] = {"type": "pd_ilc", "model": dict(params), **keys}
    s = parse_scenario(raw)
    return controller_class("pd_ilc").build(s.controller, s.dt, Assumption3())


LEADS = [0, 1, 2, 7, 40]


@pytest.mark.parametrize("lead", LEADS)
def test_the_pd_ilc_update_reads_the_error_lead_samples_ahead(lead):
    """An error impulse at sample n0 moves the (zero-phase filtered) feed-forward's peak to
    n0 - lead exactly: u_ff,k+1[n] uses e_k[n + lead]."""
    ctl = _pd_ilc(
        SMALL["plant"]["params"], lead=lead, learning_gain_p=1.0, learning_gain_d=0.0, q_cutoff=50.0
    )
    n0 = 500
    trace = np.zeros((ctl.n_samples, len(ctl.trace_labels)))
    trace[n0, ctl.trace_labels.index("z1")] = -1.0  # e = -z1: +1 at n0
    ctl.begin_trial(1)
    ctl.end_trial(1, trace)
    assert int(np.argmax(ctl.state())) == n0 - lead
    assert ctl.state()[n0 - lead] > 0


MODELS = {
    "paper": SMALL["plant"]["params"],
    "weak_elevator": {
        "Lbar_0": 0.0,
        "Lbar_a": 1.2,
        "M_alpha": -1.0,
        "M_q": -0.5,
        "M_delta": 0.5,
        "VT": 150.0,
        "g": 9.8,
    },
    "737_linearised": {
        "Lbar_0": 0.049,
        "Lbar_a": 0.641,
        "M_alpha": -2.635,
        "M_q": -1.03,
        "M_delta": 2.436,
        "VT": 230.0,
        "g": 9.81,
    },
}


@pytest.mark.parametrize("model", list(MODELS))
def test_the_default_lead_is_the_closed_loop_s_group_delay_in_samples(model):
    """The default lead is round(the low-frequency group delay / dt): independently, the centroid
    sum n h[n] / sum h[n] of the closed loop's impulse response h[n] = C A_cl^(n-1) B_d."""
    ctl = _pd_ilc(MODELS[model])
    fb = ctl.ilc.feedback
    x, num, den = fb.Bd.copy(), 0.0, 0.0
    for n in range(1, 200_000):
        h = float((fb.C @ x)[0, 0])
        num, den = num + n * h, den + h
        x = fb.A_cl @ x
        if n > 1000 and np.max(np.abs(x)) < 1e-14 * np.max(np.abs(fb.Bd)):
            break
    assert "lead" in ctl.ilc.defaults
    assert ctl.ilc.lead == round(num / den), (ctl.ilc.lead, num / den)


# --- Monte Carlo draws: the seed rule, whatever the order of the keys -----------------------------------

DRAWS = {
    "controller.c1": {"uniform": [15, 30]},
    "plant.params.M_q": {"normal": [-0.02, 0.005]},
    "reference.amplitude": {"truncated_normal": [1.0, 0.2, 0.5, 1.5]},
    "controller.c2": {"choice": [2, 3, 4]},
}
ORDERS = {
    "as_written": list(DRAWS),
    "reversed": list(reversed(DRAWS)),
    "shuffled": ["reference.amplitude", "controller.c1", "controller.c2", "plant.params.M_q"],
}


@pytest.fixture(scope="module")
def base_file(tmp_path_factory):
    raw = copy.deepcopy(SMALL)
    raw["time"]["T"], raw["trials"] = 0.2, 1
    return write_yaml(tmp_path_factory.mktemp("mc") / "base.yaml", raw)


def _mc_cases(base_file, order):
    raw = {
        "name": "mc",
        "base": str(base_file),
        "grid": {"controller.c3": [40, 41]},
        "monte_carlo": {"samples": 3, "seed": 9, "keys": {k: DRAWS[k] for k in order}},
    }
    return parse_sweep(raw, "mc.yaml", base_file.parent).cases()


@pytest.mark.parametrize("order", list(ORDERS))
def test_monte_carlo_draws_follow_the_seed_rule_whatever_the_key_order(base_file, order):
    """Sample s's draw of key K comes from SeedSequence(seed, spawn_key=(s, crc32(K))) alone: the
    same values for every order of the keys in the file (and at every grid point)."""
    cases = _mc_cases(base_file, ORDERS[order])
    spec_draws = parse_sweep(
        {"name": "mc", "base": str(base_file), "monte_carlo": {"samples": 1, "seed": 9, "keys": DRAWS}},
        "mc.yaml",
        base_file.parent,
    ).draws
    for i, c in enumerate(cases):
        s = i % 3
        for key in DRAWS:
            rng = np.random.default_rng(np.random.SeedSequence(9, spawn_key=(s, zlib.crc32(key.encode()))))
            assert c.values[key] == spec_draws[key].draw(rng), (order, c.id, key)
    first = _mc_cases(base_file, ORDERS["as_written"])
    values = [{k: c.values[k] for k in DRAWS} for c in cases]
    assert values == [{k: c.values[k] for k in DRAWS} for c in first]
    assert all(math.isfinite(c.values["controller.c1"]) for c in cases)


@pytest.mark.jsbsim
def test_the_initial_offset_on_jsbsim_is_the_trace_s_first_sample_minus_the_trim():
    from ailc.core.catalog import find_scenario
    from ailc.scenario.file import load_scenario

    s = load_scenario(find_scenario("jsbsim_737")).with_overrides(
        {
            "trials": 2,
            "time.T": 1.0,
            "traces.keep": [1, 2],
            "disturbances": {
                "initial_error": {
                    "gamma_rad": 0.01,
                    "alpha_rad": 0.005,
                    "q_radps": 0.005,
                    "seed": 4,
                    "per_trial": "vary",
                }
            },
        }
    )
    r = run_campaign(s)
    for k in (1, 2):
        tr = r.traces[k]
        for i, (column, x) in enumerate((("init_dgamma", "x1"), ("init_dalpha", "x2"), ("init_dq", "x3"))):
            d = r.rows[k - 1][column]
            assert abs(d) > 1e-4
            assert tr.data[0, tr.labels.index(x)] - r.facts.x0[i] == pytest.approx(d, abs=1e-9), (k, column)
