"""Honest confidence, on a closed form: a linear limit state of two standard normal inputs,
g = beta - (x1 + x2) / sqrt(2), whose failure probability is Phi(-beta), through the estimator the
command uses (:func:`ailc.batch.reliability.estimate`) with a plain Python g instead of flights.
The stated 95% interval covers the truth in about 95% of 40 seeds (accepted: 34 to 40, i.e.
85-100%), and the stated c.o.v. is the estimator's spread over the seeds within a factor 1.5."""

import math
import statistics

import pytest

from ailc.batch.reliability import Marginal, Settings, estimate, joint

BETA = 3.0
TRUTH = 0.5 * math.erfc(BETA / math.sqrt(2))  # Phi(-3) = 1.35e-3


def _g(x):
    return BETA - (x[:, 0] + x[:, 1]) / math.sqrt(2)


@pytest.mark.parametrize(
    "method, settings",
    [
        ("subset", dict(budget=2000, batch=100, level_samples=500)),
        ("form_is", dict(budget=2000, batch=50, target_cov=0.2, form_calls=60)),
    ],
)
def test_the_95_percent_interval_covers_the_truth_in_about_95_percent_of_seeds(method, settings):
    dist = joint([Marginal("normal", (0.0, 1.0))] * 2, None)
    runs = [estimate(method, dist, _g, Settings(seed=seed, **settings)) for seed in range(40)]
    covered = sum(r.ci95[0] <= TRUTH <= r.ci95[1] for r in runs)
    assert 34 <= covered <= 40, covered
    spread = statistics.pstdev(r.p_f for r in runs) / TRUTH
    stated = statistics.mean(r.cov for r in runs)
    assert spread / 1.5 <= stated <= 1.5 * spread, (stated, spread)
    assert all(r.campaigns <= settings["budget"] for r in runs)
    if method == "form_is":  # FORM finds the design point of a linear g exactly: beta, on the diagonal
        assert all(abs(r.beta - BETA) < 1e-4 for r in runs)
        assert runs[0].design_point == pytest.approx((BETA / math.sqrt(2),) * 2, abs=1e-4)


def test_a_correlated_pair_shifts_the_probability_as_the_closed_form_says():
    """x1, x2 normal with correlation rho: (x1 + x2)/sqrt(2) has variance 1 + rho, so
    P(g < 0) = Phi(-beta / sqrt(1 + rho)); FORM on a linear g is exact."""
    rho = 0.5
    dist = joint([Marginal("normal", (0.0, 1.0))] * 2, [[1.0, rho], [rho, 1.0]])
    r = estimate("form_is", dist, _g, Settings(budget=2000, seed=1, batch=100, target_cov=0.05))
    truth = 0.5 * math.erfc(BETA / math.sqrt(1 + rho) / math.sqrt(2))
    assert r.beta == pytest.approx(BETA / math.sqrt(1 + rho), rel=1e-4)
    assert r.ci95[0] <= truth <= r.ci95[1] and r.cov <= 0.05
