"""The report toolkit's figures (issue 12): long traces thinned to their envelope, drawn once,
without pyplot, titles at a fixed height unless something is drawn there."""

from __future__ import annotations

import subprocess
import sys

import matplotlib.image
import numpy as np
import pytest
import yaml
from conftest import REPO, SMALL

import ailc.reports.figures as F
from ailc.reports.figures import PLOT_BUCKETS, _clipped, envelope, panels, save_figure, trace_line


def bucket_edges(n: int, buckets: int) -> np.ndarray:
    return np.linspace(0, n, buckets + 1).astype(np.int64)


@pytest.mark.parametrize("n,buckets", [(100_003, 64), (50_000, PLOT_BUCKETS), (4097, 2048 // 2)])
def test_thinned_data_is_the_full_datas_envelope(n, buckets):
    """In every bucket the thinned points hold its smallest and largest value (NaN skipped) and
    nothing else from outside it; the first and the last sample are kept; every point is a sample."""
    rng = np.random.default_rng(7)
    t = np.arange(n) * 1e-3
    y = np.cumsum(rng.standard_normal(n))
    y[n // 3 : n // 3 + 5] = np.nan  # a gap: the line must break there too
    y[-40:] = np.nan  # a refused tail
    tx, ty = envelope(t, y, buckets)
    assert len(tx) <= 3 * buckets + 2 < n
    i = np.searchsorted(t, tx)
    assert np.array_equal(t[i], tx) and np.array_equal(y[i], ty, equal_nan=True)  # samples, in order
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
    (line,) = trace_line(axes[0, 0], long_t, np.sin(long_t), lw=1.0)
    assert len(line.get_xdata()) <= 2 * PLOT_BUCKETS + 2
    assert np.max(line.get_ydata()) == np.max(np.sin(long_t))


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
    save_figure(fig, tmp_path / "f.png")
    assert fig.get_layout_engine() is not None and not _clipped(fig)
    assert (tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")


#: a fresh process: a run's report (its figures) and every report module, then which modules it has
NO_PYPLOT = """import sys
from ailc.cli import main
assert main(["run", sys.argv[1], "--trials", "1", "--out", sys.argv[2], "--quiet"]) == 0
import ailc.commands.baselines.report, ailc.commands.compare.report, ailc.commands.margins.report
import ailc.commands.sweep.report, ailc.commands.trim.report
import jsbsim_bridge.findings
print(sorted(m for m in sys.modules if m.startswith("matplotlib.")))
"""


def test_a_runs_figures_are_drawn_without_pyplot(tmp_path):
    """No report module imports pyplot (its import, figure manager and registry of open figures
    cost a run's start-up), and a run still writes its figures."""
    f = tmp_path / "small.yaml"
    f.write_text(yaml.safe_dump(SMALL))
    out = subprocess.run(
        [sys.executable, "-c", NO_PYPLOT, str(f), str(tmp_path / "run")],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    modules = eval(out.strip().splitlines()[-1])
    assert "matplotlib.figure" in modules and "matplotlib.pyplot" not in modules
    assert (tmp_path / "run" / "fig08_first_trial.png").read_bytes().startswith(b"\x89PNG")


def _pixels(path):
    return matplotlib.image.imread(path)


def _titled(title: str, y):
    fig, ax = panels(1, 3.0)
    ax.plot([0, 1], y)
    ax.set_title(title, fontsize=10)
    return fig, ax


def test_the_styles_fixed_title_is_where_matplotlib_places_it(tmp_path, monkeypatch):
    """The style's fixed title height skips matplotlib's automatic placement (which measures the
    tick labels on every draw) and draws the same picture, for the toolkit's own and the
    constrained layout."""
    assert F.STYLE["axes.titley"] == 1.0
    for layout in (None, "constrained"):
        fig, ax = _titled("trial 1 (before any learning)", [0.0, 1.0])
        assert fig.axes[0]._autotitlepos is False
        fig.set_layout_engine(layout)
        save_figure(fig, tmp_path / "fixed.png")
        monkeypatch.setattr(F, "STYLE", {})
        fig, ax = _titled("trial 1 (before any learning)", [0.0, 1.0])
        fig.set_layout_engine(layout)
        save_figure(fig, tmp_path / "auto.png")
        monkeypatch.undo()
        assert np.array_equal(_pixels(tmp_path / "fixed.png"), _pixels(tmp_path / "auto.png")), layout


@pytest.mark.parametrize("layout", [None, "constrained"])
@pytest.mark.parametrize("under", ["offset text", "x tick labels on top"])
def test_a_title_that_would_be_drawn_over_is_placed_by_matplotlib(tmp_path, monkeypatch, layout, under):
    """Where the y axis' offset text (1e-5, +1e6) or x tick labels on top reach under the title
    at its fixed height, the title is handed back to matplotlib, which lifts it above them: it
    ends where matplotlib's own placement puts it."""
    wide = "a title as wide as the axes, far wider than any the reports draw, reaching far left"

    def saved(check):
        fig, ax = _titled(wide, [1e6, 1e6 + 1])
        if under != "offset text":
            ax.xaxis.tick_top()
        fig.set_layout_engine(layout)
        fig.set_dpi(F.DPI)
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        if check:  # the fixed height would draw the title over them
            below = (
                ax.yaxis.offsetText.get_window_extent(renderer)
                if under == "offset text"
                else ax.xaxis.get_tightbbox(renderer)
            )
            assert below.overlaps(ax.title.get_window_extent(renderer))
        save_figure(fig, tmp_path / "f.png")
        return ax.title.get_window_extent(fig.canvas.get_renderer())

    mine = saved(check=True)
    monkeypatch.setattr(F, "STYLE", {})  # matplotlib's automatic placement throughout
    auto = saved(check=False)
    assert np.allclose(mine.bounds, auto.bounds, atol=1.0), (mine, auto)
