"""Minimising within a budget of evaluations over the unit cube: differential evolution (the one
driver of scipy's optimiser that ``ailc falsify`` (:mod:`ailc.commands.falsify.search`) and ``ailc
baselines --tune`` (:mod:`ailc.commands.baselines.tuning`) share) and Optuna's samplers that model the
response (:func:`sample_within`: TPE, CMA-ES, and a Gaussian-process Bayesian optimisation on
scikit-learn's regressor, :class:`GPSampler`), driven by ask and tell in batches. Each evaluation is a
whole campaign, so the budget counts evaluations, not generations; both call ``batch(points,
generation)`` with a batch of points (rows, the unit cube) that fly together and return their energies.
"""

from __future__ import annotations

import warnings
from typing import Callable

import numpy as np

from ailc.core.errors import AILCError

__all__ = ["minimise_within", "sample_within", "SAMPLERS", "GPSampler"]

#: the samplers :func:`sample_within` drives (Optuna's TPE and CMA-ES, :class:`GPSampler`)
SAMPLERS = ("tpe", "cmaes", "gp")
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
    if method == "gp":
        try:
            import sklearn  # noqa: F401  # deferred (scikit-learn): gp only
        except ImportError:
            raise AILCError(
                "optimizer.method gp needs scikit-learn (pip install scikit-learn), or name another method"
            ) from None
        sampler = type("GPSampler", (GPSampler, optuna.samplers.BaseSampler), {})
        space = {f"x{j}": optuna.distributions.FloatDistribution(0.0, 1.0) for j in range(d)}
        return sampler(seed=seed, startup=startup, space=space)
    raise ValueError(f"unknown sampler {method!r}")


#: candidates the acquisition is evaluated on per point asked: a scrambled Sobol set of the cube
#: and as many Gaussian steps around the lowest points told
_CANDIDATES = 1024
_LOCAL_SD = 0.05
#: L-BFGS-B iterations of a kernel fit at most
_FIT_ITERATIONS = 30


class GPSampler:
    """Bayesian optimisation as an Optuna sampler over the unit cube (:func:`_sampler` makes it a
    subclass of Optuna's ``BaseSampler``, optuna imported only there): after ``startup`` points of
    a scrambled Sobol sequence (seeded ``seed``; the corner stage's points count), each point asked
    maximises the expected improvement (EI) below the lowest energy told, of scikit-learn's
    ``GaussianProcessRegressor`` (Matern 5/2, one length scale per key, a small white noise;
    the energies normalised; a non-finite energy or :data:`WORST_ENERGY` as the largest finite
    one) fitted to the points told, over :data:`_CANDIDATES` Sobol candidates and as many Gaussian
    steps (sd :data:`_LOCAL_SD`) around the five lowest points. The batch's points asked but not
    yet told count at the lowest energy told (the constant liar), so a batch spreads; the kernel's
    hyperparameters are fitted once a batch (to the points told), the liars added without a new fit.
    Deterministic: point n's candidates are drawn from the stream seeded (``seed``, n)."""

    def __init__(self, seed: int, startup: int, space: dict):
        self.seed, self.startup, self.space = int(seed), int(startup), space
        self._fitted: tuple | None = None  # (points told, the kernel fitted to them)

    def infer_relative_search_space(self, study, trial):
        return dict(self.space)  # the cube, from the first point on (not only once a point is told)

    def sample_independent(self, study, trial, name, distribution):
        j = sorted(self.space).index(name) if name in self.space else len(self.space)
        return float(np.random.default_rng([self.seed, trial.number, 1, j]).random())  # not reached

    def _sobol(self, n: int, d: int) -> np.ndarray:
        """Point ``n`` of the scrambled Sobol sequence seeded ``seed`` (the uniform start)."""
        import scipy.stats.qmc as qmc  # deferred (scipy): a search only

        return qmc.Sobol(d, scramble=True, rng=np.random.default_rng([self.seed, 0])).random(n + 1)[n]

    def sample_relative(self, study, trial, space):
        import optuna  # deferred (optuna): a search by a sampler only

        names = sorted(space) if space else []
        if not names:
            return {}
        state = optuna.trial.TrialState
        told = study.get_trials(deepcopy=False, states=(state.COMPLETE,))
        asked = [
            t for t in study.get_trials(deepcopy=False, states=(state.RUNNING,)) if t.number != trial.number
        ]
        n = trial.number
        if len(told) < max(self.startup, 2):
            x = self._sobol(n, len(names))
        else:
            x = self._next(
                np.array([[t.params[k] for k in names] for t in told]),
                np.array([float(t.value) for t in told]),
                np.array([[t.params[k] for k in names] for t in asked]).reshape(-1, len(names)),
                n,
            )
        return {k: float(v) for k, v in zip(names, x)}

    def _next(self, X: np.ndarray, y: np.ndarray, pending: np.ndarray, n: int) -> np.ndarray:
        from threadpoolctl import threadpool_limits  # deferred (scikit-learn's): gp only

        with threadpool_limits(1):  # one BLAS thread: the workers have the cores (and the same sums)
            return self._ei_best(X, y, pending, n)

    def _ei_best(self, X: np.ndarray, y: np.ndarray, pending: np.ndarray, n: int) -> np.ndarray:
        """The candidate of largest expected improvement below min(y) given the points told ``X``
        (energies ``y``) and the points ``pending`` (told at min(y))."""
        import scipy.stats as st  # deferred (scipy): a search only
        import scipy.stats.qmc as qmc  # deferred (scipy): a search only
        from sklearn.gaussian_process import GaussianProcessRegressor  # deferred (sklearn): gp only
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel  # deferred

        d = X.shape[1]
        finite = y[np.isfinite(y) & (y < WORST_ENERGY)]
        top = float(finite.max()) if len(finite) else 1.0
        y = np.where(np.isfinite(y) & (y < WORST_ENERGY), y, top)
        best = float(y.min())
        if self._fitted is None or self._fitted[0] != len(X):  # the batch's first: fit the kernel
            kernel = (
                self._fitted[1]
                if self._fitted
                else ConstantKernel(1.0, (1e-3, 1e3))
                * Matern(length_scale=np.full(d, 0.3), length_scale_bounds=(1e-2, 1e1), nu=2.5)
                + WhiteKernel(1e-6, (1e-9, 1e-2))
            )  # from the last batch's fit on (warm)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a length scale at its bound (ConvergenceWarning)
                fit = GaussianProcessRegressor(kernel, normalize_y=True, optimizer=_lbfgs).fit(X, y)
            self._fitted = (len(X), fit.kernel_)
        # the batch's kernel kept, the points pending added at the liar's value (no new fit)
        rng = np.random.default_rng([self.seed, n])
        cand = qmc.Sobol(d, scramble=True, rng=rng).random(_CANDIDATES)
        lows = X[np.argsort(y, kind="stable")[:5]]
        steps = lows[rng.integers(0, len(lows), _CANDIDATES)] + rng.normal(0, _LOCAL_SD, (_CANDIDATES, d))
        cand = np.vstack([cand, np.clip(steps, 0.0, 1.0)])
        gp = GaussianProcessRegressor(self._fitted[1], normalize_y=True, optimizer=None).fit(
            np.vstack([X, pending]), np.concatenate([y, np.full(len(pending), best)])
        )
        mu, sd = gp.predict(cand, return_std=True)
        sd = np.maximum(sd, 1e-12)
        z = (best - mu) / sd
        ei = (best - mu) * st.norm.cdf(z) + sd * st.norm.pdf(z)  # expected improvement below best
        return cand[int(np.argmax(ei))]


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
    """Minimise over the unit cube [0, 1]^d with the sampler ``method`` (``tpe``: multivariate
    TPE, its first ``startup`` points uniform; ``cmaes``: CMA-ES with a generation of
    ``batch_size``; ``gp``: :class:`GPSampler`), seeded ``seed``, in an in-memory study: ask
    ``batch_size`` points (fewer where the budget ends), ``batch(points, generation)`` their
    energies, tell them in order; until ``used()`` evaluations reach ``budget`` (the batch is a
    sequence whose points are asked as ``batch`` reads them, :class:`_Asked`: a point flies while
    the next is asked). ``told``: (point, energy) pairs evaluated before (the corner stage),
    added to the study first. Deterministic: the same seed, the same energies told in the same
    order give the same points, so a search run again from its start, told the recorded
    energies, asks the same points (the resume). A non-finite energy is told as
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
            asked = _Asked(study, dist, names, min(batch_size, budget - used()))
            values = batch(asked, gen)  # type: ignore[arg-type]  # (a sequence of points, asked as read)
            for t, e in zip(asked.trials, values):
                study.tell(t, _energy(e))
            gen += 1


def _lbfgs(obj_func, initial_theta, bounds):
    """scikit-learn's kernel fit, its L-BFGS-B at most :data:`_FIT_ITERATIONS` iterations (from the
    last batch's kernel, a few suffice)."""
    import scipy.optimize as opt  # deferred (scipy): a search only

    r = opt.minimize(
        obj_func,
        initial_theta,
        method="L-BFGS-B",
        jac=True,
        bounds=bounds,
        options={"maxiter": _FIT_ITERATIONS},
    )
    return r.x, r.fun


class _Asked:
    """A batch of ``size`` points asked of ``study`` one by one as they are read (so the first flies
    while the next is asked: the same points as asking all first, since no value is told between):
    ``len`` is the batch's size, iterating asks and yields each point (an array over ``names``),
    ``trials`` holds the trials asked, in order."""

    def __init__(self, study, dist: dict, names: list[str], size: int):
        self.study, self.dist, self.names, self.size = study, dist, names, size
        self.trials: list = []

    def __len__(self) -> int:
        return self.size

    def __iter__(self):
        for i in range(self.size):
            if i == len(self.trials):
                self.trials.append(self.study.ask(self.dist))
            yield np.array([self.trials[i].params[n] for n in self.names])


def _energy(e: float) -> float:
    return float(e) if np.isfinite(e) else WORST_ENERGY
