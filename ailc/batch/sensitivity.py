"""Which uncertainty matters: variance-based (Sobol') sensitivity of a sweep's outcomes to its
Monte Carlo keys (``sensitivity: sobol`` in a sweep file), by SALib.

Saltelli's design (``SALib.sample.sobol.sample``, no second-order terms, scrambled, seeded by
the sweep's seed): N base samples over the unit cube of the d keys, each giving d + 2 cases
(A, AB_1..AB_d, B, SALib's order): N (d + 2) cases. A unit coordinate becomes a key's value
through its distribution's inverse CDF (uniform, normal, truncated normal; a choice of n
values: the value floor(u n)).

The indices are SALib's (``SALib.analyze.sobol.analyze``: first order by Saltelli 2010, total
by Jansen 1999) with their 95% bootstrap confidence intervals (SALib's half-widths, 1000
resamples, seeded). An outcome that is not a number for every case (a learning ratio where a
case diverged) or that does not vary (every case passes) has no indices: undetermined, with
the reason.
"""

from __future__ import annotations

import copy
import math
import warnings
from dataclasses import dataclass

import numpy as np

__all__ = ["saltelli_values", "Indices", "sobol", "is_power_of_two"]


def is_power_of_two(n: int) -> bool:
    return n >= 2 and n & (n - 1) == 0


def _value(kind: str, args: tuple, u: float):
    """A distribution's value at unit coordinate ``u`` (its inverse CDF)."""
    if kind == "uniform":
        return float(args[0] + u * (args[1] - args[0]))
    if kind == "choice":
        return copy.deepcopy(args[min(int(math.floor(u * len(args))), len(args) - 1)])
    import scipy.stats  # deferred (scipy): a sweep file is read without it

    if kind == "normal":
        return float(scipy.stats.norm.ppf(u, loc=args[0], scale=args[1]))
    mean, std, lo, hi = args
    return float(scipy.stats.truncnorm.ppf(u, (lo - mean) / std, (hi - mean) / std, loc=mean, scale=std))


#: bootstrap resamples of the confidence intervals
RESAMPLES = 1000


def _problem(keys: list[str]) -> dict:
    """SALib's problem over the unit cube of ``keys`` (SALib's own, string-keyed, format)."""
    return {"num_vars": len(keys), "names": list(keys), "bounds": [[0.0, 1.0]] * len(keys)}


def saltelli_values(draws: dict[str, tuple[str, tuple]], n: int, seed: int) -> list[dict]:
    """The key values of the N (d + 2) cases (module docstring): ``draws`` maps each key to its
    distribution (kind, args); ``n`` a power of two."""
    from SALib.sample import sobol as saltelli  # deferred (SALib): a sweep file is read without it

    keys = list(draws)
    unit = saltelli.sample(_problem(keys), n, calc_second_order=False, scramble=True, seed=seed)
    unit = np.clip(unit, 1e-12, 1.0 - 1e-12)  # (an inverse CDF at 0 or 1 is infinite)
    return [{k: _value(*draws[k], float(u)) for k, u in zip(keys, row)} for row in unit]


@dataclass(frozen=True)
class Indices:
    """An outcome's first-order and total indices per key, each with the half-width of its 95%
    bootstrap interval; or why there are none (``undetermined``)."""

    outcome: str
    keys: tuple[str, ...]
    first: tuple[float, ...] = ()
    first_conf: tuple[float, ...] = ()
    total: tuple[float, ...] = ()
    total_conf: tuple[float, ...] = ()
    undetermined: str = ""

    def to_json(self) -> dict:
        if self.undetermined:
            return {"outcome": self.outcome, "undetermined": self.undetermined}
        return {
            "outcome": self.outcome,
            "keys": {
                k: {"first": f, "first_conf95": fc, "total": t, "total_conf95": tc}
                for k, f, fc, t, tc in zip(
                    self.keys, self.first, self.first_conf, self.total, self.total_conf
                )
            },
        }


def sobol(outcome: str, values: list[float], keys: list[str], n: int, seed: int) -> Indices:
    """The indices of ``outcome`` from its value at each case (SALib's order, N (d + 2) of them)."""
    from SALib.analyze import sobol as analyze  # deferred (SALib): a report only

    d = len(keys)
    y = np.asarray(values, dtype=float)
    if y.shape != (n * (d + 2),):
        return Indices(outcome, tuple(keys), undetermined=f"{y.size} cases, not N (d + 2) = {n * (d + 2)}")
    bad = int((~np.isfinite(y)).sum())
    if bad:
        return Indices(
            outcome, tuple(keys), undetermined=f"{bad} of {y.size} cases have no value (diverged or failed)"
        )
    if np.ptp(y) == 0:
        return Indices(outcome, tuple(keys), undetermined=f"the same value ({y[0]:g}) in every case")
    with warnings.catch_warnings():  # a key without effect: a degenerate bootstrap
        warnings.simplefilter("ignore")
        res = analyze.analyze(
            _problem(keys), y, calc_second_order=False, num_resamples=RESAMPLES, conf_level=0.95, seed=seed
        )

    def flat(name: str) -> tuple[float, ...]:
        return tuple(float(v) for v in res[name])

    return Indices(outcome, tuple(keys), flat("S1"), flat("S1_conf"), flat("ST"), flat("ST_conf"))
