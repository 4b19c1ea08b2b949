"""The ``ailc baselines`` document: learning curves overlaid, the last trials on the same
axes, control effort, the table and the verdict, from ``baselines.json``'s summary."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ailc.core.units import fmt, pct
from ailc.flying.results import CampaignResult
from ailc.reports.figures import (
    DEG,
    Figure,
    grid,
    integer_trials,
    legend,
    subplots,
    trace_line,
    write_figures,
)
from ailc.reports.markdown import figure_lines, made_with, markdown_table

__all__ = ["write_baselines_figures", "render_baselines", "baselines_figures"]


def _n(x, digits: int = 4) -> str:
    """A number of the report: ``digits`` significant digits (:func:`ailc.core.units.fmt`)."""
    return fmt(x, digits)


#: the per-trial columns that are angles (rad in the files, deg in the figures)
_ANGLES = ("rms_z1", "max_abs_z1", "max_abs_u", "norm_u")


def _curves(summary: dict, panels: list[tuple[str, str]], title: str):
    """Per-trial columns (one panel each) of every controller, overlaid, log y."""
    fig, axes = subplots(len(panels), 1, figsize=(6.4, 2.9 * len(panels)), sharex=True, squeeze=False)
    for ax, (col, ylabel) in zip(axes[:, 0], panels):
        for kind in summary["controllers"]:
            per = summary["numbers"][kind]["per_trial"]
            if col in per:
                v = np.abs(np.array(per[col], dtype=float)) * (DEG if col in _ANGLES else 1.0)
                ax.plot(per["trial"], v, marker="." if len(v) < 60 else None, label=kind)
                if np.all(np.isfinite(v)) and np.all(v > 0):
                    ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        legend(ax, fontsize=8)
        integer_trials(ax)
    axes[-1, 0].set_xlabel("trial k")
    axes[0, 0].set_title(title, fontsize=10)
    grid(axes)
    return fig


def _last_trials(summary: dict, results: dict[str, CampaignResult]):
    """z1(t) and u(t) of every controller's last complete trial, on the same axes."""
    fig, axes = subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    for kind in summary["controllers"]:
        r = results[kind]
        k = r.last_complete_trace()
        if k is None:
            continue
        tr = r.traces[k]
        trace_line(axes[0], tr["t"], DEG * tr["z1"], lw=1.0, label=f"{kind} (trial {k})")
        trace_line(axes[1], tr["t"], DEG * tr["u"], lw=1.0, label=kind)
    axes[0].set_ylabel("z1 = gamma - y_r (deg)")
    axes[1].set_ylabel("u (deg)")
    axes[1].set_xlabel("t (s)")
    legend(axes[0], fontsize=8)
    axes[0].set_title("the last completed trial of each controller", fontsize=10)
    grid(axes)
    return fig


def baselines_figures(summary: dict, results: dict[str, CampaignResult]) -> list[Figure]:
    """The document's figures."""
    effort = [("max_abs_u", "max|u_k| (deg)"), ("norm_u", "||u_k|| L2 (deg s^0.5)")]
    if any("sat_steps" in summary["numbers"][k]["per_trial"] for k in summary["controllers"]):
        effort.append(("sat_steps", "saturated samples"))
    return [
        Figure(
            "bl_learning_curves.png",
            "Learning curves: rms z1 and max|z1| per trial, every controller",
            lambda: _curves(
                summary,
                [("rms_z1", "rms z1,k (deg)"), ("max_abs_z1", "max|z1,k| (deg)")],
                f"{summary['scenario']['name']}: tracking error per trial",
            ),
        ),
        Figure(
            "bl_last_trial.png",
            "The last completed trial of each controller: z1(t) and u(t)",
            lambda: _last_trials(summary, results),
        ),
        Figure(
            "bl_effort.png",
            "Control effort per trial: max|u|, ||u|| (and saturated samples)",
            lambda: _curves(summary, effort, "control effort"),
        ),
    ]


def write_baselines_figures(out_dir: Path, summary: dict, results: dict[str, CampaignResult]) -> dict:
    return write_figures(Path(out_dir), baselines_figures(summary, results))


def _table(summary: dict) -> list[str]:
    extra = [
        c
        for c in ("sat_steps_total", "max_abs_dV")
        if any(c in summary["numbers"][k] for k in summary["controllers"])
    ]
    names = {"sat_steps_total": "saturated samples", "max_abs_dV": "max|dV| (m/s)"}
    head = [
        "controller",
        "status",
        "trials",
        "rms z1 first -> last (rad)",
        "ratio",
        "max|z1| first -> last (rad)",
        "trials to 10% (rms / max)",
        "max|u| (rad)",
        "max|u| last trial (rad)",
        *[names[c] for c in extra],
    ]
    rows = []
    for k in summary["controllers"]:
        n = summary["numbers"][k]
        if "last_rms_z1" not in n:
            rows.append([k, n["status"], n["trials_run"], "-", "-", "-", "-", "-", "-", *["-"] * len(extra)])
            continue
        rows.append(
            [
                f"`{k}`" + (" (own)" if k == summary["own"] else ""),
                n["status"],
                n["trials_run"],
                f"{_n(n['first_rms_z1'])} -> {_n(n['last_rms_z1'])}",
                pct(n["rms_ratio"]),
                f"{_n(n['first_max_abs_z1'])} -> {_n(n['last_max_abs_z1'])}",
                f"{_n(n['trials_to_10pct_rms'])} / {_n(n['trials_to_10pct_max'])}",
                _n(n["max_abs_u"]),
                _n(n["last_max_abs_u"]),
                *[_n(n.get(c)) for c in extra],
            ]
        )
    return [markdown_table(head, rows), ""]


def _basis(summary: dict) -> list[str]:
    """The facts the default designs were drawn from (any model-based baseline's ``basis``)."""
    b = next((d["basis"] for d in summary["designs"].values() if d.get("basis")), None)
    if not b:
        return []
    r = b.get("u_range")
    travel = f"[{_n(r[0])}, {_n(r[1])}] rad" if r else "none (the plant has no elevator limit)"
    return [
        f"Design basis (the plant's and the reference's facts, `ailc.batch.designs`): the reference's "
        f"peak deviation from its offset {_n(b['gamma'])} rad, its time scale {_n(b['time'])} s (peak "
        f"deviation / peak rate), the half-spans it asks through the model of alpha_r "
        f"{_n(b['alpha'])} rad, q_r {_n(b['q'])} rad/s and u_r {_n(b['u_ask'])} rad; "
        f"the elevator's travel from trim {travel}.",
        "",
    ]


def _weights(d: dict) -> list[str]:
    """One sub-item per LQR weight: its value and the rule that set it."""
    return [f"  - weight on {k}: {_n(w['value'])} ({w['rule']})" for k, w in d.get("weights", {}).items()]


def _gm(g: float | None) -> str:
    """A gain margin as a factor and in dB ("none": no gain reaches the stability boundary)."""
    return "none" if g is None else f"{_n(g)} ({_n(20 * math.log10(g))} dB)"


def _pid(d: dict) -> list[str]:
    """The pid's law and every gain with the rule that set it."""
    r = d["rules"]
    lo, hi = d["u_range"]
    clip = (
        f"clipped to the travel [{_n(lo)}, {_n(hi)}] rad, xi held while clipped and pushing further"
        if lo is not None and hi is not None
        else "unclipped (the plant has no elevator limit)"
    )
    return [
        f"- `pid`: u = u_ff - (K_p (gamma - y_r) + K_i xi + K_q (q - q_r)) {clip}:",
        f"  - K_q = {_n(d['K_q'])} rad s/rad ({r['K_q']}; short-period damping with it "
        f"{_n(d['damped_zeta'])})",
        f"  - crossover w_c = {_n(d['crossover_rad_s'])} rad/s ({r['crossover']}); measured phase margin "
        f"{_n(d['phase_margin_deg'])} deg",
        f"  - K_p = {_n(d['K_p'])} rad/rad ({r['K_p']}); K_i = {_n(d['K_i'])} 1/s ({r['K_i']})",
        f"  - gain margins of the loop broken at the elevator (sampled closed loop's spectral radius "
        f"= 1): up {_gm(d['gain_margin_up'])}, down {_gm(d['gain_margin_down'])}",
    ]


def _designs(summary: dict) -> list[str]:
    lines = []
    lqr = summary["designs"].get("lqr")
    if lqr:
        rates = [round(v, 3) for v in lqr["closed_loop_decay_rates_1_s"]]
        lines += [
            f"- `lqr`: K = {[round(v, 4) for v in lqr['K'][0]]} on (gamma - y_r, alpha - alpha_r, "
            f"q - q_r, integral); closed-loop decay rates {rates} 1/s; stable: {_n(lqr['stable'])}.",
            *_weights(lqr),
        ]
    ilc = summary["designs"].get("pd_ilc")
    if ilc:
        fb = ilc["feedback"]
        lines += [
            f"- `pd_ilc`: feedback K = {[round(v, 4) for v in fb['K'][0]]} (no integrator); "
            f"closed-loop "
            f"DC gain {_n(ilc['dc_gain'])} rad/rad, group delay {_n(ilc['group_delay_s'])} s; "
            f"lead {ilc['lead_samples']} samples, L_p = {_n(ilc['learning_gain_p'])}, "
            f"L_d = {_n(ilc['learning_gain_d'])}, Q cutoff {_n(ilc['q_cutoff_hz'])} Hz "
            f"(by the rule: {', '.join(ilc['from_rule']) or 'none'}); monotonic-convergence condition "
            f"max|Q (1 - L P)| = {_n(ilc['rho'])} at {_n(ilc['rho_at_rad_s'])} rad/s: "
            f"**{'holds' if ilc['condition_holds'] else 'violated'}**.",
            *_weights(ilc),
        ]
    pid = summary["designs"].get("pid")
    if pid:
        lines += _pid(pid)
    return lines


def render_baselines(summary: dict) -> str:
    """The Markdown text of baselines.md."""
    s, own = summary["scenario"], summary["own"]
    lines = [
        f"# Baselines: {s['name']}",
        "",
        s["description"],
        "",
        f"- plant: **{s['plant']}**; scenario `{s['source']}`; {s['trials']} trials of {s['T']:g} s at "
        f"dt = {s['dt']:g} s",
        f"- controllers: {', '.join(f'`{k}`' for k in summary['controllers'])} (the scenario's own: "
        f"`{own}`), each a run folder `{'/`, `'.join(summary['controllers'])}/` with its own report",
        "",
        "## Verdict",
        "",
    ]
    lines += [f"- {v['text']}" for v in summary["verdicts"].values()]
    lines += [
        "",
        "## Table",
        "",
        *_table(summary),
        f"Trials to 10%: {summary['rules']['trials_to']} (- : never). Beats: {summary['rules']['beats']}.",
        "",
        "## Figures",
        "",
    ]
    for name in summary.get("figures", {}):
        lines += figure_lines(name, summary["figures"])
    lines += ["## The baselines' designs", ""]
    model = summary.get("design_model")
    if model:
        lines += [
            "Design model (the plant's reduced model): "
            + ", ".join(f"{k} = {_n(v)}" for k, v in model.items())
            + ".",
            "",
        ]
    lines += [*_basis(summary), *_designs(summary)]
    lines += [
        "- `ailc_no_learning`: the scenario's AILC, every estimate reset to its initial value and "
        "Delta_k held at Delta_1 at the start of every trial.",
        "",
    ]
    return "\n".join(lines + made_with(summary.get("provenance")))
