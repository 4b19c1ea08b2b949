"""The report toolkit's figures (issue 12): long traces thinned to their envelope, drawn once."""

from __future__ import annotations

import numpy as np
import pytest

from ailc.report.figures import PLOT_BUCKETS, _clipped, envelope, panels, save_figure, trace_line


def bucket_edges(n: int, buckets: int) -> np.ndarray:
    return np.linspace(0, n, buckets + 1).astype(np.int64)


@pytest.mark.parametrize("n,buckets", [(100_003, 64), (50_000, PLOT_BUCKETS), (4097, 2048 // 2)])
def test_thinned_data_is_the_full_datas_envelope(n, buckets):
    """In every bucket the thinned points hold its smallest and largest value (NaN skipped) and
    nothing else from outside it; the first and the last sample are kept; every point is a sample."""
    rng = np.random.default_rng(7)
    t = np.arange(n) * 1e-3
    y = np.cumsum(rng.standard_normal(n))
    y[n // 3: n // 3 + 5] = np.nan                  # a gap: the line must break there too
    y[-40:] = np.nan                                 # a refused tail
    tx, ty = envelope(t, y, buckets)
    assert len(tx) <= 3 * buckets + 2 < n
    i = np.searchsorted(t, tx)
    assert np.array_equal(t[i], tx) and np.array_equal(y[i], ty, equal_nan=True)   # samples, in order
    assert np.all(np.diff(i) > 0) and i[0] == 0 and i[-1] == n - 1
    edges = bucket_edges(n, buckets)
    for b in range(buckets):
        lo, hi = edges[b], edges[b + 1]
        full = y[lo:hi]
        mine = ty[(i >= lo) & (i < hi)]
        if np.isnan(full).all():
            assert np.isnan(mine).all()
            continue
        assert np.nanmin(mine) == np.nanmin(full) and np.nanmax(mine) == np.nanmax(full), b
        assert np.isnan(mine).any() == np.isnan(full).any(), b


def test_a_short_trace_is_drawn_whole_and_a_long_one_thinned():
    t = np.linspace(0.0, 1.0, 2 * PLOT_BUCKETS)
    x, y = envelope(t, np.sin(t))
    assert x is not None and np.array_equal(x, t)
    fig, axes = panels(1, 3.0, squeeze=False)
    long_t = np.linspace(0.0, 100.0, 300_000)
    line, = trace_line(axes[0, 0], long_t, np.sin(long_t), lw=1.0)
    assert len(line.get_xdata()) <= 2 * PLOT_BUCKETS + 2
    assert np.max(line.get_ydata()) == np.max(np.sin(long_t))
    import matplotlib.pyplot as plt
    plt.close(fig)


def test_a_label_beyond_the_fixed_margins_is_caught_and_laid_out(tmp_path, monkeypatch):
    """Fixed margins are drawn once; a label they cannot hold is found and the figure laid out
    by the constrained layout instead, so nothing is cut off."""
    fig, ax = panels(1, 3.0)
    ax.plot([0, 1], [0, 1])
    ax.set_ylabel("rad")
    fig.canvas.draw()
    assert not _clipped(fig)
    ax.set_yticks([0.0, 1.0], ["a tick label far too long for the margin", "1"])
    fig.canvas.draw()
    assert _clipped(fig)
    monkeypatch.setattr("ailc.report.figures.plt.close", lambda fig: None)     # to look at it after
    save_figure(fig, tmp_path / "f.png")
    assert fig.get_layout_engine() is not None and not _clipped(fig)
    assert (tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")
