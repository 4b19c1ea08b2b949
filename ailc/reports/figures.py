"""Figures: one style, one way to save, one registry, and the plots every report shares.

A document declares its figures as :class:`Figure` entries (file name, caption, a function
that draws it); :func:`write_figures` draws and saves them atomically and returns
{file name: caption} of those written. Matplotlib's Agg backend; never calls show().

Cheap to draw, so that a short run's figures do not cost more than its trials: a long trace
is thinned to the envelope of its samples per pixel-wide bucket (:func:`envelope`, used by
:func:`trace_line` for every time trace), which a line plot of the full trace draws alike;
the toolkit's own plots (:func:`panels`) use fixed margins and are drawn once, falling back to
matplotlib's constrained layout only when a label would leave the figure. No pyplot: a figure is
a :class:`matplotlib.figure.Figure` on its own Agg canvas (:func:`subplots`), made in the one
:data:`STYLE`, whose titles sit at a fixed height (matplotlib's automatic title placement measures
every tick label on every draw) unless something would be drawn there (:func:`_place_titles`).
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Literal

import matplotlib
import matplotlib.image
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure as MplFigure
from matplotlib.ticker import MaxNLocator

from ailc.core.fileio import write_bytes
from ailc.core.progress import phase
from ailc.flying.results import CampaignResult, Trace

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

__all__ = [
    "Figure",
    "NotebookFigure",
    "write_figures",
    "save_figure",
    "grid",
    "legend",
    "per_trial",
    "trajectory",
    "integer_trials",
    "disturbance_figure",
    "trace_panels",
    "envelope",
    "trace_line",
    "panels",
    "DEG",
    "in_degrees",
    "deg_label",
    "subplots",
    "STYLE",
    "PLOT_BUCKETS",
    "DPI",
    "PNG_COMPRESSION",
]

#: the resolution of every saved figure (dots per inch)
DPI = 110
#: the buckets a long trace is thinned to for plotting: more than a figure's width in pixels
#: (6.4 in at :data:`DPI` is 704 px), so that each bucket is at most a pixel wide
PLOT_BUCKETS = 1024
#: fixed margins of :func:`panels` (inches): left, right, bottom, top, and between panels
_MARGINS = (1.0, 0.2, 0.5, 0.35, 0.22)
#: the toolkit's one style (rcParams in force where :func:`subplots` makes a figure): a title at
#: the top of its axes, where matplotlib's automatic placement puts it unless something is there
STYLE: dict[RcKeyType, Any] = {"axes.titley": 1.0}
#: zlib level of the saved PNGs: 1 encodes in 0.6x the time of the default 6, files 1.2x larger
PNG_COMPRESSION = 1
#: degrees per radian: a figure shows an angle (gamma, alpha, z1, u, q) in deg, deg/s; the data
#: files keep rad
DEG = 180.0 / np.pi
_DEG_UNITS = {"rad": "deg", "rad/s": "deg/s", "rad/s^2": "deg/s^2", "rad s^0.5": "deg s^0.5"}


def in_degrees(values, unit: str):
    """``values`` in ``unit`` as a figure shows them: (values, unit) in deg (deg/s, ...) for an
    angle in rad (rad/s, ...), else unchanged."""
    if unit in _DEG_UNITS:
        return np.asarray(values, dtype=float) * DEG, _DEG_UNITS[unit]
    return values, unit


def deg_label(label: str) -> str:
    """A label that says rad (rad/s, ...) saying deg (deg/s, ...) instead."""
    return re.sub(r"\brad\b", "deg", label)


@dataclass(frozen=True)
class Figure:
    """A figure of a document: its file name, caption and the function that draws it."""

    name: str
    caption: str
    draw: Callable[[], "matplotlib.figure.Figure"]


def save_figure(fig, path: Path) -> None:
    """Save ``fig`` as PNG at ``path`` atomically (at :data:`DPI`).

    A figure without a layout engine (:func:`panels`) is drawn once; if a label, title, legend
    or tick label then lies outside the figure, it is drawn again with the constrained layout.
    A figure with one is saved as matplotlib saves it (a layout pass, then the drawing). Either
    is drawn again if a title must be placed by matplotlib after all (:func:`_place_titles`).
    """
    png: dict[str, Any] = {  # (keywords of several types)
        "format": "png",
        "dpi": DPI,
        "metadata": {"Software": None},
        "pil_kwargs": {"compress_level": PNG_COMPRESSION},
    }
    buf = io.BytesIO()
    fig.set_dpi(DPI)  # as drawn, so that what a draw placed in pixels can be measured
    if fig.get_layout_engine() is None:
        fig.canvas.draw()
        if _clipped(fig):
            fig.set_layout_engine("constrained")
            fig.canvas.draw()
        if _place_titles(fig):
            fig.canvas.draw()
        matplotlib.image.imsave(buf, fig.canvas.buffer_rgba(), origin="upper", **png)
    else:
        fig.savefig(buf, **png)
        if _place_titles(fig):
            buf = io.BytesIO()
            fig.savefig(buf, **png)
    write_bytes(path, buf.getvalue())


def write_figures(out_dir: Path, figures: list[Figure]) -> dict[str, str]:
    """Draw and save ``figures`` into ``out_dir``; return {file name: caption}."""
    if figures:
        phase(f"drawing {len(figures)} figure{'s' if len(figures) > 1 else ''} for the report")
    written = {}
    for f in figures:
        save_figure(f.draw(), Path(out_dir) / f.name)
        written[f.name] = f.caption
    return written


def _clipped(fig) -> bool:
    """Whether a drawn figure's text (axis labels, titles, offset texts, legends, the tick labels
    shown) reaches beyond its edges (by more than a pixel)."""
    renderer = fig.canvas.get_renderer()
    W, H = fig.bbox.width, fig.bbox.height
    texts = list(fig.legends)
    for ax in fig.axes:
        texts += [ax.title, ax.get_legend()]
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            texts += [axis.label, axis.get_offset_text()]
            texts += [t.label1 for t in axis.get_major_ticks() if lo <= t.get_loc() <= hi]
    for a in texts:
        if a is None or not a.get_visible() or (hasattr(a, "get_text") and not a.get_text()):
            continue
        b = a.get_window_extent(renderer)
        if b.x0 < -1 or b.y0 < -1 or b.x1 > W + 1 or b.y1 > H + 1:
            return True
    return False


def _place_titles(fig) -> bool:
    """Hand the titles of a drawn figure that :data:`STYLE`'s fixed height would put onto something
    (x tick labels or label on top, the y axis' offset text such as ``1e-5``) back to matplotlib's
    own placement, which lifts them above it; whether any was."""
    renderer = fig.canvas.get_renderer()
    moved = False
    for ax in fig.axes:
        if not ax.get_title() or getattr(ax, "_autotitlepos", True):
            continue
        top = (ax.xaxis.get_label_position() == "top" and ax.xaxis.label.get_text()) or any(
            t.label2.get_visible() for t in ax.xaxis.majorTicks
        )
        offset = ax.yaxis.offsetText
        if top or (
            offset.get_visible()
            and offset.get_text()
            and offset.get_window_extent(renderer).overlaps(ax.title.get_window_extent(renderer))
        ):
            ax._autotitlepos = True  # matplotlib's own switch (tests/reports/test_figures.py)
            moved = True
    return moved


class NotebookFigure(MplFigure):
    """A matplotlib figure on its own Agg canvas (no pyplot) that a notebook shows as it is: its
    PNG is its rich display (``_repr_png_``, which IPython asks for), whether or not pyplot and
    its inline backend were ever imported."""

    def _repr_png_(self) -> bytes:
        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=DPI)
        return buf.getvalue()


def subplots(
    nrows: int = 1,
    ncols: int = 1,
    *,
    figsize: tuple[float, float],
    layout: Literal["constrained", "compressed", "tight"] | None = "constrained",
    **kw,
):
    """``(figure, axes)`` as ``pyplot.subplots(nrows, ncols, figsize=..., layout=..., **kw)``
    gives them, without pyplot (its import, figure manager and registry of open figures): a
    :class:`NotebookFigure` on its own Agg canvas, made in :data:`STYLE`; ``figsize``
    in inches; ``layout`` None for fixed margins (:func:`panels`). Freed when unreferenced."""
    with matplotlib.rc_context(STYLE):
        fig = NotebookFigure(figsize=figsize, layout=layout)
        FigureCanvasAgg(fig)
        return fig, fig.subplots(nrows, ncols, **kw)


def panels(rows: int, height: float, width: float = 6.4, **kw):
    """A figure of ``rows`` panels stacked (``width`` x ``height`` in), with the toolkit's fixed
    margins (no layout engine: :func:`save_figure` draws it once); ``kw`` go to :func:`subplots`."""
    left, right, bottom, top, between = _MARGINS
    fig, axes = subplots(rows, 1, figsize=(width, height), layout=None, **kw)
    inner = height - bottom - top
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        bottom=bottom / height,
        top=1 - top / height,
        hspace=between * rows / max(inner - between * (rows - 1), 1e-9),
    )
    return fig, axes


def envelope(x, y, buckets: int = PLOT_BUCKETS) -> tuple[np.ndarray, np.ndarray]:
    """The samples of ``y`` (against ``x``) a line plot needs: in each of ``buckets`` equal runs
    of samples its smallest and largest value (and its first NaN, where the line breaks), in
    their order, with the first and the last sample; the whole trace when it has at most
    2 x ``buckets`` samples. Drawn at a bucket per pixel or less, it looks as the full trace."""
    x, y = np.asarray(x), np.asarray(y)
    n = len(y)
    if n <= 2 * buckets:
        return x, y
    edges = np.linspace(0, n, buckets + 1).astype(np.int64)
    width = int(np.max(np.diff(edges)))
    # each bucket's samples as a row (a short bucket repeats its last sample)
    idx = np.minimum(edges[:-1, None] + np.arange(width), edges[1:, None] - 1)
    v, rows = y[idx], np.arange(buckets)
    nan = np.isnan(v)
    lo = idx[rows, np.argmin(np.where(nan, np.inf, v), axis=1)]
    hi = idx[rows, np.argmax(np.where(nan, -np.inf, v), axis=1)]
    gap = idx[rows, np.argmax(nan, axis=1)][nan.any(axis=1)]
    keep = np.unique(np.concatenate(([0, n - 1], lo, hi, gap)))
    return x[keep], y[keep]


def trace_line(ax, t, y, *fmt, **kw):
    """``ax.plot(t, y, *fmt, **kw)`` of a time trace, thinned to its :func:`envelope`."""
    return ax.plot(*envelope(t, y), *fmt, **kw)


def grid(axes) -> None:
    for ax in np.ravel(axes):
        ax.grid(True, alpha=0.3)


def legend(ax, **kw) -> None:
    """A legend if the axes has labelled artists."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def integer_trials(ax) -> None:
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def per_trial(
    result: CampaignResult,
    series: list[tuple[str, str]],
    ylabel: str,
    title: str,
    log=False,
    scale: float = 1.0,
):
    """Columns of trials.csv (absolute values, times ``scale``: :data:`DEG` for angles) against k."""
    fig, ax = panels(1, 3.6)
    k = result.column("trial")
    for col, label in series:
        ax.plot(k, scale * np.abs(result.column(col)), marker="." if len(k) < 60 else None, label=label)
    values = np.abs([result.column(c) for c, _ in series])
    if log and np.all(np.isfinite(values)) and np.all(values > 0):
        ax.set_yscale("log")
    ax.set_xlabel("trial k")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def trajectory(tr: Trace, title: str):
    """gamma and reference (same axes), z1, and u over the trial."""
    fig, axes = panels(3, 6.4, sharex=True)
    t = tr["t"]
    trace_line(axes[0], t, DEG * tr["yr"], "k--", lw=1.2, label="reference y_r")
    trace_line(axes[0], t, DEG * tr["x1"], lw=1.0, label="output x1 = gamma")
    axes[0].set_ylabel("deg")
    axes[0].legend(fontsize=8)
    trace_line(axes[1], t, DEG * tr["z1"], lw=1.0)
    axes[1].set_ylabel("z1 (deg)")
    trace_line(axes[2], t, DEG * tr["u"], lw=1.0)
    axes[2].set_ylabel("u (deg)")
    axes[2].set_xlabel("t (s)")
    grid(axes)
    axes[0].set_title(title, fontsize=10)
    return fig


def disturbance_figure(result: CampaignResult, trials: list[int]):
    """Per kept trial: the vertical gust (m/s), the applied against the commanded u (deg) and
    the true against the sensed gamma (deg), for those of them the run has."""
    tr0 = result.traces[trials[0]]
    shown = [
        p
        for p, need in (("gust", "gust"), ("u", "u_applied"), ("gamma", "gamma_true"))
        if need in tr0.telemetry_labels
    ]
    fig, axes = panels(max(1, len(shown)), 2.2 * max(1, len(shown)) + 0.6, sharex=True, squeeze=False)
    for ax, panel in zip(axes[:, 0], shown):
        for k in trials:
            tr = result.traces[k]
            t = tr["t"]
            if panel == "gust":
                trace_line(ax, t, tr["gust"], lw=0.9, label=f"trial {k}")
                ax.set_ylabel("gust w_g (m/s, + up)")
            elif panel == "u":
                trace_line(ax, t, DEG * tr["u"], lw=0.9, label=f"trial {k}: commanded")
                trace_line(ax, t, DEG * tr["u_applied"], lw=0.9, ls="--", label=f"trial {k}: applied")
                ax.set_ylabel("u (deg)")
            else:
                trace_line(ax, t, DEG * tr["x1"], lw=0.7, label=f"trial {k}: sensed")
                trace_line(ax, t, DEG * tr["gamma_true"], lw=0.9, label=f"trial {k}: true")
                ax.set_ylabel("gamma (deg)")
        legend(ax, fontsize=7)
    axes[-1, 0].set_xlabel("t (s)")
    grid(axes)
    axes[0, 0].set_title(f"{result.scenario_name}: disturbances", fontsize=10)
    return fig


def trace_panels(result: CampaignResult, spec):
    """A :class:`ailc.plants.companion.TracePanels` figure: each panel's column over the spec's kept
    trials (the first dashed, the others solid), its horizontal line, the y labels; a column in
    rad (rad/s) drawn in deg (deg/s), its label saying so (:func:`in_degrees`)."""
    fig, axes = panels(len(spec.panels), 6.4, sharex=True, squeeze=False)
    axes = axes[:, 0]
    units = {}
    for k, style in zip(spec.trials, ("--",) + ("-",) * (len(spec.trials) - 1)):
        tr = result.trace(k)
        t = tr["t"]
        for ax, panel in zip(axes, spec.panels):
            y, units[panel.column] = in_degrees(tr[panel.column], tr.unit(panel.column))
            trace_line(ax, t, y, style, lw=1.0, label=f"trial {tr.trial}")
    for ax, panel in zip(axes, spec.panels):
        deg = units.get(panel.column, "").startswith("deg")
        if panel.hline is not None:
            ax.axhline(
                panel.hline * (DEG if deg else 1.0), color="k", lw=0.8, alpha=0.6, label=panel.hline_label
            )
        ax.set_ylabel(deg_label(panel.ylabel) if deg else panel.ylabel)
    axes[-1].set_xlabel("t (s)")
    grid(axes)
    for ax in axes:
        ax.legend(fontsize=8)
    return fig
