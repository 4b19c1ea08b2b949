"""summarize_trial's quick sums are np.nanmax / np.nanmean / np.nansum bit for bit: with and without
the NaN rows of refused samples, with a sensed state, over a single sample."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from ailc.flying.campaign import summarize_trial
from ailc.kernels.ailc_layout import TRACE_LABELS

L = TRACE_LABELS


def _reference(trace, done, dt, truth=None):
    """The row's sums as they were written before (the nan- functions over every sample)."""
    tr = trace[:done]
    z1, u = tr[:, L.index("z1")], tr[:, L.index("u")]
    sensed = None
    if truth is not None:
        sensed, z1 = z1, truth[:done, 0] - tr[:, L.index("yr")]
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        out = {
            "max_abs_z1": float(np.nanmax(np.abs(z1))),
            "rms_z1": float(np.sqrt(np.nanmean(z1 * z1))),
            "max_abs_u": float(np.nanmax(np.abs(u))),
            "norm_u": float(np.sqrt(dt * np.nansum(u * u))),
        }
        if sensed is not None:
            out["rms_z1_sensed"] = float(np.sqrt(np.nanmean(sensed * sensed)))
    return out


def _trace(n, seed):
    rng = np.random.default_rng(seed)
    tr = rng.standard_normal((n, len(L))) * rng.uniform(1e-6, 10.0, len(L))
    tr[:, 0] = np.arange(n) * 1e-3
    return tr


@pytest.mark.parametrize("nan_rows", ((), (0,), (7, 100), tuple(range(300))))
@pytest.mark.parametrize("sensor", (False, True))
def test_the_quick_sums_are_the_nan_functions_bit_for_bit(nan_rows, sensor):
    tr = _trace(300, len(nan_rows))
    tr[list(nan_rows), 1:] = np.nan
    truth = _trace(300, 9)[:, 1:4] if sensor else None
    for done in (1, 129, 300):
        row = summarize_trial(3, tr, L, 1e-3, done, "", 0.0, truth)
        ref = _reference(tr, done, 1e-3, truth)
        got = {k: row[k] for k in ref}
        assert np.array_equal(np.array(list(got.values())), np.array(list(ref.values())), equal_nan=True), (
            got,
            ref,
        )
        assert np.array_equal(got["rms_z1"], ref["rms_z1"], equal_nan=True)


def test_an_infinite_sample_gives_what_the_nan_functions_give():
    tr = _trace(50, 1)
    tr[3, L.index("u")] = np.inf
    tr[4, L.index("z1")] = -np.inf
    row, ref = summarize_trial(1, tr, L, 1e-3, 50, "", 0.0), _reference(tr, 50, 1e-3)
    assert all(row[k] == ref[k] == np.inf for k in ref)
