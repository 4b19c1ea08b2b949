"""Figures: one style, one way to save, one registry, and the plots every report shares.

A document declares its figures as :class:`Figure` entries (file name, caption, a function
that draws it); :func:`write_figures` draws and saves them atomically and returns
{file name: caption} of those written. Matplotlib's Agg backend; never calls show().
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from ..fileio import write_bytes  # noqa: E402
from ..results import CampaignResult, Trace  # noqa: E402

__all__ = ["Figure", "write_figures", "save_figure", "grid", "legend", "per_trial", "trajectory",
           "integer_trials", "disturbance_figure"]


@dataclass(frozen=True)
class Figure:
    """A figure of a document: its file name, caption and the function that draws it."""

    name: str
    caption: str
    draw: Callable[[], "matplotlib.figure.Figure"]


def save_figure(fig, path: Path) -> None:
    """Save ``fig`` as PNG at ``path`` atomically, and close it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    write_bytes(path, buf.getvalue())


def write_figures(out_dir: Path, figures: list[Figure]) -> dict[str, str]:
    """Draw and save ``figures`` into ``out_dir``; return {file name: caption}."""
    written = {}
    for f in figures:
        save_figure(f.draw(), Path(out_dir) / f.name)
        written[f.name] = f.caption
    return written


def grid(axes) -> None:
    for ax in np.ravel(axes):
        ax.grid(True, alpha=0.3)


def legend(ax, **kw) -> None:
    """A legend if the axes has labelled artists."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def integer_trials(ax) -> None:
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def per_trial(result: CampaignResult, series: list[tuple[str, str]], ylabel: str, title: str, log=False):
    """Columns of trials.csv (absolute values) against trial k."""
    fig, ax = plt.subplots(figsize=(6.4, 3.6), constrained_layout=True)
    k = result.column("trial")
    for col, label in series:
        ax.plot(k, np.abs(result.column(col)), marker="." if len(k) < 60 else None, label=label)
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
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 6.4), sharex=True, constrained_layout=True)
    t = tr["t"]
    axes[0].plot(t, tr["yr"], "k--", lw=1.2, label="reference y_r")
    axes[0].plot(t, tr["x1"], lw=1.0, label="output x1 = gamma")
    axes[0].set_ylabel("rad")
    axes[0].legend(fontsize=8)
    axes[1].plot(t, tr["z1"], lw=1.0)
    axes[1].set_ylabel("z1 (rad)")
    axes[2].plot(t, tr["u"], lw=1.0)
    axes[2].set_ylabel("u (rad)")
    axes[2].set_xlabel("t (s)")
    grid(axes)
    axes[0].set_title(title, fontsize=10)
    return fig


def disturbance_figure(result: CampaignResult, trials: list[int]):
    """Per kept trial: the vertical gust (m/s), the applied against the commanded u (rad) and
    the true against the sensed gamma (rad), for those of them the run has."""
    tr0 = result.traces[trials[0]]
    panels = [p for p, need in (("gust", "gust"), ("u", "u_applied"), ("gamma", "gamma_true"))
              if need in tr0.telemetry_labels]
    fig, axes = plt.subplots(max(1, len(panels)), 1, figsize=(6.4, 2.2 * max(1, len(panels)) + 0.6),
                             sharex=True, constrained_layout=True, squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        for k in trials:
            tr = result.traces[k]
            t = tr["t"]
            if panel == "gust":
                ax.plot(t, tr["gust"], lw=0.9, label=f"trial {k}")
                ax.set_ylabel("gust w_g (m/s, + up)")
            elif panel == "u":
                ax.plot(t, tr["u"], lw=0.9, label=f"trial {k}: commanded")
                ax.plot(t, tr["u_applied"], lw=0.9, ls="--", label=f"trial {k}: applied")
                ax.set_ylabel("u (rad)")
            else:
                ax.plot(t, tr["x1"], lw=0.7, label=f"trial {k}: sensed")
                ax.plot(t, tr["gamma_true"], lw=0.9, label=f"trial {k}: true")
                ax.set_ylabel("gamma (rad)")
        legend(ax, fontsize=7)
    axes[-1, 0].set_xlabel("t (s)")
    grid(axes)
    axes[0, 0].set_title(f"{result.scenario_name}: disturbances", fontsize=10)
    return fig
