"""Minimising within a budget of evaluations over the unit cube: differential evolution (the one
driver of scipy's optimiser that ``ailc falsify`` (:mod:`ailc.commands.falsify.search`) and ``ailc
baselines --tune`` (:mod:`ailc.commands.baselines.tuning`) share) and Optuna's samplers that model the
response (:func:`sample_within`: TPE, CMA-ES), driven by ask and tell in batches. Each evaluation is a
whole campaign, so the budget counts evaluations, not generations; both call ``batch(points,
generation)`` with a batch of points (rows, the unit cube) that fly together and return their energies.
"""

from __future__ import annotations

import warnings
from typing import Callable

import numpy as np

__all__ = ["minimise_within", "sample_within", "SAMPLERS"]

#: Optuna's samplers :func:`sample_within` drives
SAMPLERS = ("tpe", "cmaes")
#: an energy that is not finite (a case that failed to run: no violation shown) is told as this
WORST_ENERGY = 1e12


class _Spent(Exception):
    """The budget of evaluations is spent."""


def minimise_within(
    batch: Callable[[np.ndarray, int], list[float]],
    d: int,
    budget: int,
    used: Callable[[], int],
    *,
    init,
    seed: int,
    popsize: int,
):
    """Minimise over the unit cube [0, 1]^d with ``scipy.optimize.differential_evolution``
    (vectorised, deferred updating, no polish, no convergence tolerance, seeded ``seed``, initial
    population ``init``, ``popsize``) where ``batch(points, generation)`` returns the energies of
    the rows of ``points``; stopped once ``used()`` evaluations reach ``budget`` (a generation
    that would pass it is evaluated only up to it). Returns scipy's result when the population
    converged first, None when the budget stopped it."""
    import scipy.optimize as opt  # deferred (scipy): a search only

    gen = [0]

    def energies(X: np.ndarray) -> np.ndarray:
        pts = np.atleast_2d(X.T)
        left = budget - used()
        if left <= 0:
            raise _Spent
        vals = batch(pts[:left], gen[0])
        gen[0] += 1
        if len(pts) > left:
            raise _Spent
        return np.array(vals)

    try:
        return opt.differential_evolution(
            energies,
            [(0.0, 1.0)] * d,
            popsize=popsize,
            init=init,
            rng=seed,
            maxiter=1_000_000,
            tol=0.0,
            atol=0.0,
            polish=False,
            vectorized=True,
            updating="deferred",
        )
    except _Spent:
        return None


def _sampler(method: str, seed: int, d: int, batch_size: int, startup: int):
    """Optuna's sampler ``method`` (:data:`SAMPLERS`), seeded ``seed``."""
    import optuna  # deferred (optuna): a search by a sampler only

    if method == "tpe":  # multivariate TPE; the batch's members apart by the constant liar
        return optuna.samplers.TPESampler(
            seed=seed, n_startup_trials=startup, multivariate=True, constant_liar=True
        )
    if method == "cmaes":  # CMA-ES from the centre, sigma0 a third of the cube, one generation a batch
        return optuna.samplers.CmaEsSampler(
            x0={f"x{j}": 0.5 for j in range(d)},
            sigma0=1.0 / 3.0,
            seed=seed,
            popsize=batch_size,
            n_startup_trials=0,
            warn_independent_sampling=False,
        )
    raise ValueError(f"unknown sampler {method!r}")


def sample_within(
    batch: Callable[[np.ndarray, int], list[float]],
    d: int,
    budget: int,
    used: Callable[[], int],
    *,
    method: str,
    seed: int,
    batch_size: int,
    startup: int = 0,
    told: tuple[tuple[np.ndarray, float], ...] = (),
) -> None:
    """Minimise over the unit cube [0, 1]^d with Optuna's sampler ``method`` (``tpe``: multivariate
    TPE, its first ``startup`` points uniform; ``cmaes``: CMA-ES with a generation of
    ``batch_size``), seeded ``seed``, in an in-memory study: ask ``batch_size`` points (fewer where
    the budget ends), ``batch(points, generation)`` their energies, tell them in order; until
    ``used()`` evaluations reach ``budget``. ``told``: (point, energy) pairs evaluated before (the
    corner stage), added to the study first. Deterministic: the same seed, the same energies told
    in the same order give the same points, so a search run again from its start, told the
    recorded energies, asks the same points (the resume). A non-finite energy is told as
    :data:`WORST_ENERGY`."""
    import optuna  # deferred (optuna): a search by a sampler only

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    names = [f"x{j}" for j in range(d)]
    dist: dict[str, optuna.distributions.BaseDistribution] = {
        n: optuna.distributions.FloatDistribution(0.0, 1.0) for n in names
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # optuna's ExperimentalWarning (multivariate TPE)
        study = optuna.create_study(sampler=_sampler(method, seed, d, batch_size, startup))
        for x, e in told:
            params = {n: float(v) for n, v in zip(names, x)}
            study.add_trial(optuna.trial.create_trial(params=params, distributions=dist, value=_energy(e)))
        gen = 0
        while used() < budget:
            trials = [study.ask(dist) for _ in range(min(batch_size, budget - used()))]
            points = np.array([[t.params[n] for n in names] for t in trials])
            for t, e in zip(trials, batch(points, gen)):
                study.tell(t, _energy(e))
            gen += 1


def _energy(e: float) -> float:
    return float(e) if np.isfinite(e) else WORST_ENERGY
