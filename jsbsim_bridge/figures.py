"""The JSBSim plant's own figure in a run report: air data (V_T, elevator, throttle)."""

from __future__ import annotations

from ailc.report.figures import Figure, grid, panels, trace_line
from ailc.results import CampaignResult, Trace

__all__ = ["figures", "airdata"]


def figures(result: CampaignResult) -> list[Figure]:
    """Figure 10 of a run folder: the first and the last completed trial's air data."""
    first, last_k = result.traces.get(1), result.last_complete_trace()
    if first is None or last_k is None:
        return []
    caption = "Figure 10: V_T, elevator and throttle over time, first and last trials"
    return [Figure("fig10_airdata.png", caption,
                   lambda: airdata(first, result.traces[last_k], result.facts.trim.get("VT_trim")))]


def airdata(first: Trace, last: Trace, vt_trim: float | None):
    """V_T, the applied elevator and the throttle over the first and the last trial."""
    fig, axes = panels(3, 6.4, sharex=True)
    for tr, style in ((first, "--"), (last, "-")):
        t = tr["t"]
        for ax, name in zip(axes, ("VT", "elevator", "throttle")):
            trace_line(ax, t, tr[name], style, lw=1.0, label=f"trial {tr.trial}")
    if vt_trim is not None:
        axes[0].axhline(vt_trim, color="k", lw=0.8, alpha=0.6, label="V_T trim")
    axes[0].set_ylabel("V_T (m/s)")
    axes[1].set_ylabel("elevator u (rad, nose-up)")
    axes[2].set_ylabel("throttle (0-1)")
    axes[2].set_xlabel("t (s)")
    grid(axes)
    for ax in axes:
        ax.legend(fontsize=8)
    return fig
