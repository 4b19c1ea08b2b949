"""Differential evolution within a budget of evaluations: the one driver of scipy's optimiser that
``ailc falsify`` (:mod:`ailc.commands.falsify.search`) and ``ailc baselines --tune``
(:mod:`ailc.commands.baselines.tuning`) share. Each evaluation is a whole campaign, so the budget counts
evaluations, not generations.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["minimise_within"]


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
