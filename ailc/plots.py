"""Figures of a campaign, numbered as in the paper (2-9), plus air-data figures for plants
with telemetry. Every function returns the figure; :func:`write_figures` saves PNGs
atomically. Uses the Agg backend; never calls show()."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .fileio import write_bytes  # noqa: E402
from .results import CampaignResult, Trace  # noqa: E402

__all__ = ["write_figures", "learning_curve", "trajectory", "save_figure", "FIGURES"]

#: file name -> caption, in the paper's numbering
FIGURES = {
    "fig02_max_abs_z1.png": "Figure 2: max|z1,k| (and rms z1,k) against trial k",
    "fig03_w_norms.png": "Figure 3: ||w_hat_i,k|| at the end of each trial",
    "fig04_S_norms.png": "Figure 4: ||S_hat_i,k|| at the end of each trial",
    "fig05_P1.png": "Figure 5: ||P_hat_1,k|| at the end of each trial",
    "fig06_P2.png": "Figure 6: ||P_hat_2,k|| at the end of each trial",
    "fig07_u_norm.png": "Figure 7: ||u_k|| (L2 norm over [0, T]) and max|u_k|",
    "fig08_first_trial.png": "Figure 8: the first trial (no learning yet): reference and output",
    "fig09_last_trial.png": "Figure 9: the last completed trial: reference and output",
}
AIRDATA_FIGURE = ("fig10_airdata.png", "Figure 10: V_T, elevator and throttle over time, first and last trials")


def _trials_fig(result: CampaignResult, series: list[tuple[str, str]], ylabel: str, title: str, log=False):
    fig, ax = plt.subplots(figsize=(6.4, 3.6), constrained_layout=True)
    k = result.column("trial")
    for col, label in series:
        y = np.abs(result.column(col))
        ax.plot(k, y, marker="." if len(k) < 60 else None, label=label)
    values = np.abs([result.column(c) for c, _ in series])
    if log and np.all(np.isfinite(values)) and np.all(values > 0):
        ax.set_yscale("log")
    ax.set_xlabel("trial k")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def learning_curve(result: CampaignResult):
    return _trials_fig(result, [("max_abs_z1", "max|z1,k|"), ("rms_z1", "rms z1,k")], "rad",
                       f"{result.scenario_name}: tracking error per trial", log=True)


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
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].set_title(title, fontsize=10)
    return fig


def airdata(first: Trace, last: Trace, vt_trim: float | None):
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 6.4), sharex=True, constrained_layout=True)
    for tr, style in ((first, "--"), (last, "-")):
        t = tr["t"]
        axes[0].plot(t, tr["VT"], style, lw=1.0, label=f"trial {tr.trial}")
        axes[1].plot(t, tr["elevator"], style, lw=1.0, label=f"trial {tr.trial}")
        axes[2].plot(t, tr["throttle"], style, lw=1.0, label=f"trial {tr.trial}")
    if vt_trim is not None:
        axes[0].axhline(vt_trim, color="k", lw=0.8, alpha=0.6, label="V_T trim")
    axes[0].set_ylabel("V_T (m/s)")
    axes[1].set_ylabel("elevator u (rad, nose-up)")
    axes[2].set_ylabel("throttle (0-1)")
    axes[2].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    return fig


def save_figure(fig, path: Path) -> None:
    """Save ``fig`` as PNG at ``path`` atomically, and close it."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    write_bytes(path, buf.getvalue())


def write_figures(result: CampaignResult, run_dir: Path) -> dict[str, str]:
    """Write the figures into ``run_dir``; return {file name: caption} of those written."""
    written = {}
    specs = {
        "fig02_max_abs_z1.png": lambda: learning_curve(result),
        "fig03_w_norms.png": lambda: _trials_fig(result, [("w1_norm", "||w1||"), ("w2_norm", "||w2||"), ("w3_norm", "||w3||")],
                                                 "norm", "weight estimates"),
        "fig04_S_norms.png": lambda: _trials_fig(result, [("S1", "||S1||"), ("S2", "||S2||"), ("S3", "||S3||")],
                                                 "value", "S estimates", log=True),
        "fig05_P1.png": lambda: _trials_fig(result, [("P1", "||P1||")], "value", "P1 estimate (1/a1 = 1/Lbar_a)"),
        "fig06_P2.png": lambda: _trials_fig(result, [("P2", "||P2||")], "value", "P2 estimate (1/a3 = 1/M_delta)"),
        "fig07_u_norm.png": lambda: _trials_fig(result, [("norm_u", "||u_k|| (L2)"), ("max_abs_u", "max|u_k|")],
                                                "rad (L2: rad s^0.5)", "control effort", log=True),
    }
    complete = [r["trial"] for r in result.rows if not r["diverged"]]
    kept = sorted(result.traces)
    first = result.traces.get(1)
    last_k = max([k for k in kept if k in complete], default=None)
    if first is not None:
        specs["fig08_first_trial.png"] = lambda: trajectory(first, "trial 1 (before any learning)")
    if last_k is not None:
        specs["fig09_last_trial.png"] = lambda: trajectory(result.traces[last_k], f"trial {last_k} (last completed)")
    for name, make in specs.items():
        if result.rows:
            save_figure(make(), run_dir / name)
            written[name] = FIGURES[name]
    div = [k for k in kept if k not in complete]
    if div:
        name = f"fig09b_diverged_trial_{div[0]:04d}.png"
        save_figure(trajectory(result.traces[div[0]], f"trial {div[0]} (diverged)"), run_dir / name)
        written[name] = f"The diverged trial {div[0]}, up to the sample where it was stopped"
    if "VT" in result.telemetry_labels and first is not None and last_k is not None:
        save_figure(airdata(first, result.traces[last_k], result.plant.get("VT_trim")), run_dir / AIRDATA_FIGURE[0])
        written[AIRDATA_FIGURE[0]] = AIRDATA_FIGURE[1]
    return written
