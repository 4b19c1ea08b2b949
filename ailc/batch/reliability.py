"""Failure probabilities of a limit state ``g(x) < 0`` under stated input distributions, by
OpenTURNS (1.28): subset simulation (``ot.SubsetSampling``), FORM's design point followed by
importance sampling around it (``ot.FORM`` with ``ot.AbdoRackwitz``, then
``ot.ProbabilitySimulationAlgorithm`` with ``ot.ImportanceSamplingExperiment``), and crude Monte
Carlo (``ot.ProbabilitySimulationAlgorithm`` with ``ot.MonteCarloExperiment``).

The limit state is any function of a batch of input points (an (n, d) array in the inputs' own
units) that returns their n values of g: OpenTURNS sees it as an ``ot.PythonFunction`` whose
``func_sample`` is called once per block of ``batch`` points (a command flies each block's
campaigns together on its runner). The order of the blocks and their points depends only on the
seed (``ot.RandomGenerator.SetSeed``) and the settings, never on how g is computed, so a rerun
asks for the same points in the same order: what makes a killed estimate resumable from a cache
of the values already computed.

The c.o.v. stated is each method's own estimate:

- subset simulation (Au & Beck 2001): delta^2 = sum_i (1 + gamma_i) (1 - p_i) / (p_i N), the
  level-i conditional probability p_i, N samples per level, gamma_i the correlation factor of
  level i's Markov chains (OpenTURNS' ``getGammaPerStep``; gamma_1 = 0, level 1 being plain Monte
  Carlo). OpenTURNS 1.28's own ``getCoefficientOfVariation`` leaves level 1's term out (its
  ``SubsetSampling::run`` starts the sum at level 2), so the sum is made here with it. The
  correlation between levels is not counted (Au & Beck's estimate, a lower bound of the true
  c.o.v. when the levels are positively correlated). Its upper bound, the levels fully
  correlated, is delta_up = sum_i delta_i (``cov_upper``); the 95% interval is drawn with it,
  since on a closed form (a linear g of normal inputs, 200 seeds) the interval of delta covers the
  truth in only 81-86% of seeds and that of delta_up in 99-100%;
- importance sampling and Monte Carlo: the sample c.o.v. of the estimator (independent samples).

The 95% interval: for subset simulation and importance sampling p_f exp(+-1.96 s),
s^2 = ln(1 + c^2) (a lognormal estimator: positive, skewed as these are), c the c.o.v. (subset
simulation's upper bound);
for crude Monte Carlo, Clopper-Pearson's exact binomial interval of k failures in n.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ailc.core.errors import AILCError

__all__ = [
    "Marginal",
    "Level",
    "Stage",
    "Estimate",
    "Settings",
    "METHODS",
    "MARGINALS",
    "joint",
    "estimate",
    "lognormal_interval",
    "standard_point",
    "density",
]

#: the methods, in the order a report lists them
METHODS = ("subset", "form_is", "monte_carlo")
#: the marginal distributions and their parameters
MARGINALS = {
    "normal": ("mean", "sd"),
    "lognormal": ("mu_log", "sigma_log"),  # the mean and sd of ln x
    "uniform": ("low", "high"),
    "truncated_normal": ("mean", "sd", "low", "high"),
}
#: the conditional probability of a subset level (Au & Beck's p0)
P0 = 0.1
#: FORM's finite-difference step, in standard deviations of each input
FD_STEP = 0.01
#: z of a two-sided 95% interval
_Z95 = 1.959963984540054


@dataclass(frozen=True)
class Marginal:
    """One input's distribution: ``kind`` (a key of :data:`MARGINALS`) and its parameters, in
    the input's units (``lognormal``: mu and sigma of ln x)."""

    kind: str
    args: tuple[float, ...]

    def distribution(self):
        """The OpenTURNS distribution."""
        import openturns as ot  # deferred (OpenTURNS): a probability only

        a = self.args
        if self.kind == "normal":
            return ot.Normal(a[0], a[1])
        if self.kind == "lognormal":
            return ot.LogNormal(a[0], a[1], 0.0)
        if self.kind == "uniform":
            return ot.Uniform(a[0], a[1])
        return ot.TruncatedNormal(a[0], a[1], a[2], a[3])

    def text(self) -> str:
        return (
            f"{self.kind}(" + ", ".join(f"{n} {v:g}" for n, v in zip(MARGINALS[self.kind], self.args)) + ")"
        )


@dataclass(frozen=True)
class Settings:
    """How an estimate spends its budget: ``budget`` (the most evaluations of g), ``seed``,
    ``batch`` (points per call of g: OpenTURNS' block size), ``level_samples`` (subset
    simulation's N per level, a multiple of ``batch``), ``target_cov`` (importance sampling and
    Monte Carlo stop at a block whose c.o.v. is at most this; 0: spend the budget) and
    ``form_calls`` (the most evaluations FORM's search may spend)."""

    budget: int
    seed: int = 0
    batch: int = 100
    level_samples: int = 1000
    target_cov: float = 0.1
    form_calls: int = 100


@dataclass(frozen=True)
class Level:
    """A subset level: its threshold on g, its conditional probability p_i, its chains'
    correlation factor gamma_i, the estimate so far and the c.o.v. so far (levels 1..i)."""

    threshold: float
    probability: float
    gamma: float
    p_f: float
    cov: float


@dataclass(frozen=True)
class Stage:
    """A stretch of the evaluations, in the order g was asked: ``name`` and [start, stop)."""

    name: str
    start: int
    stop: int


@dataclass(frozen=True)
class Estimate:
    """A failure probability: ``p_f``, its ``cov`` and 95% interval ``ci95``, the evaluations of g
    spent (``campaigns``), the ``method``, the stages of the evaluations, the subset ``levels``,
    FORM's reliability index ``beta``, its design point (``design_point``: the inputs' units;
    ``design_point_u``: standard space) and FORM's own estimate Phi(-beta) (``form_p_f``)."""

    method: str
    p_f: float
    cov: float
    ci95: tuple[float, float]
    campaigns: int
    failures: int
    stages: tuple[Stage, ...] = ()
    levels: tuple[Level, ...] = ()
    beta: float | None = None
    design_point: tuple[float, ...] | None = None
    design_point_u: tuple[float, ...] | None = None
    form_p_f: float | None = None
    cov_upper: float | None = None


def joint(marginals: list[Marginal], correlation: list[list[float]] | None):
    """The joint distribution: independent marginals, or (``correlation``: the matrix of the
    inputs' normal scores) a Gaussian copula (``ot.NormalCopula``) over them."""
    import openturns as ot  # deferred (OpenTURNS): a probability only

    dists = [m.distribution() for m in marginals]
    if correlation is None:
        return ot.JointDistribution(dists)
    r = ot.CorrelationMatrix(len(dists))
    for i, row in enumerate(correlation):
        for j, v in enumerate(row):
            r[i, j] = float(v)
    if float(np.min(np.linalg.eigvalsh(np.array(correlation, dtype=float)))) <= 0.0:
        raise AILCError("correlation: the matrix is not positive definite")
    return ot.JointDistribution(dists, ot.NormalCopula(r))


def lognormal_interval(p: float, cov: float) -> tuple[float, float]:
    """p exp(+-1.96 s), s^2 = ln(1 + cov^2): the 95% interval of a lognormal estimator."""
    if not (p > 0 and math.isfinite(cov)):
        return (0.0, math.inf) if p > 0 else (0.0, 0.0)
    s = math.sqrt(math.log1p(cov * cov))
    return (p * math.exp(-_Z95 * s), p * math.exp(_Z95 * s))


def _clopper_pearson(k: int, n: int) -> tuple[float, float]:
    import scipy.stats  # deferred (scipy): a probability only

    lo = 0.0 if k == 0 else float(scipy.stats.beta.ppf(0.025, k, n - k + 1))
    hi = 1.0 if k == n else float(scipy.stats.beta.ppf(0.975, k + 1, n - k))
    return (lo, hi)


class _Budget(Exception):
    """g was asked for more evaluations than the budget."""


class _LimitState:
    """g as OpenTURNS calls it: counted against the budget; an exception of g kept to be raised
    again outside OpenTURNS (which would turn it into a RuntimeError)."""

    def __init__(self, g: Callable[[np.ndarray], np.ndarray], budget: int):
        self.g, self.budget, self.calls = g, budget, 0
        self.error: BaseException | None = None
        self.failures = 0

    def __call__(self, x) -> list[list[float]]:
        pts = np.array(x, dtype=float)
        try:
            if self.calls + len(pts) > self.budget:
                raise _Budget()
            y = np.asarray(self.g(pts), dtype=float).reshape(len(pts))
        except BaseException as err:  # noqa: BLE001 (kept, raised again by run())
            self.error = err
            raise
        self.calls += len(pts)
        self.failures += int(np.sum(y < 0))
        return [[float(v)] for v in y]

    def run(self, work: Callable[[], None]) -> None:
        """``work()`` (an OpenTURNS algorithm's run), g's own exception raised as it was."""
        try:
            work()
        except Exception as err:
            if isinstance(self.error, _Budget):
                raise
            if self.error is not None:
                raise self.error from None
            raise AILCError(f"OpenTURNS: {str(err).splitlines()[0]}") from None


def _event(dist, ls: _LimitState):
    import openturns as ot  # deferred (OpenTURNS): a probability only

    d = dist.getDimension()
    f = ot.PythonFunction(d, 1, func_sample=ls)
    # FORM's gradient: centred differences of FD_STEP input standard deviations (a campaign's
    # robustness is smooth on that scale; at OpenTURNS' default 1e-5 absolute, a trimmed JSBSim
    # plant's is noise)
    steps = [FD_STEP * float(dist.getMarginal(i).getStandardDeviation()[0]) for i in range(d)]
    f.setGradient(ot.CenteredFiniteDifferenceGradient(ot.Point(steps), f.getEvaluation()))
    return ot.ThresholdEvent(ot.CompositeRandomVector(f, ot.RandomVector(dist)), ot.Less(), 0.0)


def estimate(method: str, dist, g: Callable[[np.ndarray], np.ndarray], settings: Settings) -> Estimate:
    """P(g(X) < 0) for X of the joint distribution ``dist`` (:func:`joint`) by ``method`` (one of
    :data:`METHODS`) within ``settings.budget`` evaluations of ``g`` (module docstring)."""
    import openturns as ot  # deferred (OpenTURNS): a probability only

    if method not in METHODS:
        raise AILCError(f"method: one of {', '.join(METHODS)}, got {method!r}")
    ot.RandomGenerator.SetSeed(int(settings.seed))
    ls = _LimitState(g, settings.budget)
    try:
        if method == "subset":
            return _subset(dist, ls, settings)
        if method == "form_is":
            return _form_is(dist, ls, settings)
        return _monte_carlo(dist, ls, settings)
    except _Budget:
        raise AILCError(
            f"{method}: the budget of {settings.budget} campaigns was spent before the estimate was "
            f"made ({ls.calls} flown)"
            + (
                "; the failure domain was not reached: P(violation) is below about "
                f"{P0 ** (ls.calls // settings.level_samples):.0e}, raise the budget"
                if method == "subset"
                else ""
            )
        ) from None


def _subset(dist, ls: _LimitState, s: Settings) -> Estimate:
    import openturns as ot  # deferred (OpenTURNS): a probability only

    algo = ot.SubsetSampling(_event(dist, ls), 2.0, P0)
    algo.setBlockSize(s.batch)
    algo.setMaximumOuterSampling(s.level_samples // s.batch)
    ls.run(algo.run)
    n = s.level_samples
    thresholds = list(algo.getThresholdPerStep())
    gammas = list(algo.getGammaPerStep())
    running = list(algo.getProbabilityEstimatePerStep())
    levels, d2, d_sum = [], 0.0, 0.0
    for i, (t, gam, p) in enumerate(zip(thresholds, gammas, running)):
        cond = p if i == 0 else p / running[i - 1]
        if cond > 0:
            di2 = (1.0 + gam) * (1.0 - cond) / (cond * n)  # Au & Beck (2001): level i's c.o.v.^2
            d2, d_sum = d2 + di2, d_sum + math.sqrt(di2)
        levels.append(Level(float(t), float(cond), float(gam), float(p), math.sqrt(d2)))
    p_f = float(running[-1])
    cov, up = (math.sqrt(d2), d_sum) if p_f > 0 else (math.inf, math.inf)
    stages = tuple(Stage(f"level {i + 1}", i * n, (i + 1) * n) for i in range(len(levels)))
    return Estimate(
        "subset",
        p_f,
        cov,
        lognormal_interval(p_f, up),
        ls.calls,
        ls.failures,
        stages,
        tuple(levels),
        cov_upper=up,
    )


def _simulation(event, experiment, ls: _LimitState, s: Settings, budget: int):
    import openturns as ot  # deferred (OpenTURNS): a probability only

    algo = ot.ProbabilitySimulationAlgorithm(event, experiment)
    algo.setBlockSize(s.batch)
    algo.setMaximumOuterSampling(max(1, budget // s.batch))
    algo.setMaximumCoefficientOfVariation(s.target_cov)
    ls.run(algo.run)
    r = algo.getResult()
    p = float(r.getProbabilityEstimate())
    cov = float(r.getCoefficientOfVariation()) if p > 0 else math.inf
    return p, cov


def _form_is(dist, ls: _LimitState, s: Settings) -> Estimate:
    import openturns as ot  # deferred (OpenTURNS): a probability only

    event = _event(dist, ls)
    optimiser = ot.AbdoRackwitz()
    optimiser.setMaximumCallsNumber(s.form_calls)
    optimiser.setCheckStatus(False)  # at its call limit FORM keeps the best point found (not an error)
    optimiser.setStartingPoint(dist.getMean())
    form = ot.FORM(optimiser, event)
    ls.run(form.run)
    fr = form.getResult()
    n_form = ls.calls
    u = fr.getStandardSpaceDesignPoint()
    beta = float(fr.getHasoferReliabilityIndex())
    d = dist.getDimension()
    experiment = ot.ImportanceSamplingExperiment(ot.Normal(u, ot.CovarianceMatrix(d)))
    p, cov = _simulation(ot.StandardEvent(event), experiment, ls, s, s.budget - n_form)
    return Estimate(
        "form_is",
        p,
        cov,
        lognormal_interval(p, cov),
        ls.calls,
        ls.failures,
        (Stage("FORM", 0, n_form), Stage("importance sampling", n_form, ls.calls)),
        beta=beta,
        design_point=tuple(float(v) for v in fr.getPhysicalSpaceDesignPoint()),
        design_point_u=tuple(float(v) for v in u),
        form_p_f=float(fr.getEventProbability()),
    )


def _monte_carlo(dist, ls: _LimitState, s: Settings) -> Estimate:
    import openturns as ot  # deferred (OpenTURNS): a probability only

    p, cov = _simulation(_event(dist, ls), ot.MonteCarloExperiment(), ls, s, s.budget)
    k = ls.failures
    return Estimate(
        "monte_carlo",
        p,
        cov,
        _clopper_pearson(k, ls.calls),
        ls.calls,
        k,
        (Stage("Monte Carlo", 0, ls.calls),),
    )


def standard_point(dist, x) -> tuple[float, ...]:
    """Point ``x`` (the inputs' units) in standard normal space (the Rosenblatt/Nataf transform
    OpenTURNS uses)."""
    t = dist.getIsoProbabilisticTransformation()
    return tuple(float(v) for v in t(list(map(float, x))))


def density(dist, x) -> float:
    """The joint density at ``x`` (the inputs' units)."""
    return float(dist.computePDF(list(map(float, x))))
