"""The comparison's document: figures and Markdown of ``ailc compare`` (see :mod:`ailc.compare`).

:func:`write_compare_figures` draws from the saved campaigns and open-loop arrays;
:func:`render_compare` writes the report from the summary alone, so every number the report
shows is one that ``compare.json`` holds. Matplotlib's Agg backend; never calls show().
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ailc.core.units import fmt
from ailc.core.units import pct as _pct
from ailc.flying.results import CampaignResult
from ailc.reports.figures import DEG, Figure, integer_trials, subplots, trace_line, write_figures
from ailc.reports.figures import grid as _grid
from ailc.reports.figures import legend as _legend
from ailc.reports.markdown import figure_lines as _figure
from ailc.reports.markdown import made_with, markdown_table

__all__ = [
    "FIGURES",
    "compare_figures",
    "write_compare_figures",
    "render_compare",
    "open_loop_figure",
    "open_loop_error_figure",
    "learning_figure",
    "trials_figure",
    "effort_figure",
]


def _n(x, digits: int = 4) -> str:
    """A number of the report: ``digits`` significant digits (:func:`ailc.core.units.fmt`)."""
    return fmt(x, digits)


#: file name -> caption
FIGURES = {
    "cmp_open_loop.png": "Open loop: the same elevator sequences on JSBSim (solid) and on the reduced twin "
    "(dashed)",
    "cmp_open_loop_error.png": "Open-loop error, JSBSim minus reduced twin (and JSBSim's airspeed change, "
    "which the reduced model does not have)",
    "cmp_learning.png": "Learning curves: max|z1,k| and rms z1,k per trial on both plants",
    "cmp_trials.png": "First and last trials on both plants, with the reference",
    "cmp_effort.png": "Control effort (max|u_k|) and elevator saturation per trial on both plants",
}
COLOR = {"reduced": "C0", "jsbsim": "C1", "least_squares": "C2"}
STATES = (("gamma", "gamma - gamma_trim (deg)"), ("alpha", "alpha - alpha_trim (deg)"), ("q", "q (deg/s)"))
OL_INPUTS = ("multistep", "trial1")
#: how the report names the open-loop inputs
OL_NAMES = {"multistep": "multistep", "trial1": "trial-1 elevator"}


# --- figures -------------------------------------------------------------------------------------


def open_loop_figure(ol: dict, summary: dict):
    """Input u and the states of both plants (deviations from x0) for each open-loop input."""
    keys = [k for k in OL_INPUTS if f"{k}_u" in ol]
    dt = float(ol["dt"])
    labels = _labels(summary)
    fig, axes = subplots(4, len(keys), figsize=(5.2 * len(keys), 7.6), sharex="col", squeeze=False)
    for j, key in enumerate(keys):
        u = ol[f"{key}_u"]
        axes[0, j].step(np.arange(len(u)) * dt, DEG * u, where="post", color="k", lw=1.0)
        axes[0, j].set_title(summary["open_loop"][key]["input"], fontsize=9)
        for side, style in (("jsbsim", "-"), ("reduced", "--")):
            x = ol[f"{key}_x_{side}"]
            t = np.arange(len(x)) * dt
            for i, (_, ylabel) in enumerate(STATES):
                trace_line(
                    axes[i + 1, j],
                    t,
                    DEG * (x[:, i] - x[0, i]),
                    style,
                    color=COLOR[side],
                    lw=1.1,
                    label=labels[side],
                )
                axes[i + 1, j].set_ylabel(ylabel if j == 0 else "")
        axes[0, j].set_ylabel("u (deg, nose-up)" if j == 0 else "")
        axes[-1, j].set_xlabel("t (s)")
        _legend(axes[1, j], fontsize=8)
    _grid(axes)
    return fig


def open_loop_error_figure(ol: dict, summary: dict):
    """JSBSim minus twin per state (and the least-squares twin's error), JSBSim's V_T change."""
    keys = [k for k in OL_INPUTS if f"{k}_u" in ol]
    dt = float(ol["dt"])
    has_dv = any(f"{k}_dV_jsbsim" in ol for k in keys)
    rows = 3 + int(has_dv)
    fig, axes = subplots(
        rows, len(keys), figsize=(5.2 * len(keys), 1.9 * rows + 0.6), sharex="col", squeeze=False
    )
    for j, key in enumerate(keys):
        xj = ol[f"{key}_x_jsbsim"]
        for twin, label, lw in (
            ("reduced", "JSBSim - reduced twin (linearisation)", 1.1),
            ("least_squares", "JSBSim - least-squares twin", 0.8),
        ):
            if f"{key}_x_{twin}" not in ol:
                continue
            xt = ol[f"{key}_x_{twin}"]
            m = min(len(xj), len(xt))
            for i, (name, ylabel) in enumerate(STATES):
                trace_line(
                    axes[i, j],
                    np.arange(m) * dt,
                    DEG * (xj[:m, i] - xt[:m, i]),
                    color=COLOR[twin],
                    lw=lw,
                    label=label,
                )
                axes[i, j].set_ylabel(
                    f"error in {name}" + (" (deg/s)" if name == "q" else " (deg)") if j == 0 else ""
                )
        if has_dv and f"{key}_dV_jsbsim" in ol:
            dv = ol[f"{key}_dV_jsbsim"]
            trace_line(axes[3, j], (np.arange(len(dv)) + 1) * dt, dv, color=COLOR["jsbsim"], lw=1.0)
            axes[3, j].set_ylabel("JSBSim V_T - V_T trim (m/s)" if j == 0 else "")
        axes[0, j].set_title(summary["open_loop"][key]["input"], fontsize=9)
        _legend(axes[0, j], fontsize=7)
        axes[-1, j].set_xlabel("t (s)")
    _grid(axes)
    return fig


def learning_figure(results: dict[str, CampaignResult], summary: dict):
    """max|z1,k| (solid) and rms z1,k (dashed) against k, both plants, log scale."""
    fig, ax = subplots(figsize=(6.6, 3.8))
    labels = _labels(summary)
    for side, res in results.items():
        k = res.column("trial")
        marker = "." if len(k) < 60 else None
        ax.plot(
            k,
            DEG * res.column("max_abs_z1"),
            "-",
            marker=marker,
            color=COLOR[side],
            label=f"{labels[side]}: max|z1,k|",
        )
        ax.plot(
            k,
            DEG * res.column("rms_z1"),
            "--",
            marker=marker,
            color=COLOR[side],
            label=f"{labels[side]}: rms z1,k",
        )
    if all(np.all(res.column(c) > 0) for res in results.values() for c in ("max_abs_z1", "rms_z1")):
        ax.set_yscale("log")
    ax.set_xlabel("trial k")
    ax.set_ylabel("tracking error z1 = gamma - y_r (deg)")
    ax.set_title(f"{summary['scenario']['name']}: learning curves", fontsize=10)
    _legend(ax, fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    integer_trials(ax)
    return fig


def _range_lines(ax, u_range) -> None:
    """The elevator range as dashed lines if the plotted u comes within half of it, else a note."""
    if not u_range:
        return
    peak = max((np.max(np.abs(line.get_ydata())) for line in ax.get_lines()), default=0.0)
    if peak >= 0.5 * DEG * min(abs(u_range[0]), abs(u_range[1])):
        for b in u_range:
            ax.axhline(DEG * b, color="k", lw=0.8, ls="--", alpha=0.6)
        ax.text(0.01, 0.02, "-- elevator range", transform=ax.transAxes, fontsize=7)
    else:
        ax.text(
            0.01,
            0.03,
            f"elevator range [{DEG * u_range[0]:.3g}, {DEG * u_range[1]:.3g}] deg, off scale",
            transform=ax.transAxes,
            fontsize=7,
        )


def trials_figure(results: dict[str, CampaignResult], summary: dict):
    """Columns: first trial, last completed trial; rows: gamma with y_r, z1, u; both plants."""
    labels = _labels(summary)
    u_range = summary["plants"]["jsbsim"].get("u_range")
    fig, axes = subplots(3, 2, figsize=(10.4, 7.2), sharex=True)
    for j, which in enumerate(("first", "last")):
        ref_drawn = False
        for side, res in results.items():
            k = 1 if which == "first" else res.last_complete_trace()
            if k is None or k not in res.traces:
                continue
            tr = res.traces[k]
            t = tr["t"]
            if not ref_drawn:
                trace_line(axes[0, j], t, DEG * tr["yr"], "k:", lw=1.4, label="reference y_r")
                ref_drawn = True
            for i, name in enumerate(("x1", "z1", "u")):
                trace_line(
                    axes[i, j],
                    t,
                    DEG * tr[name],
                    color=COLOR[side],
                    lw=1.0,
                    label=f"{labels[side]}, trial {k}",
                )
        _range_lines(axes[2, j], u_range)
        axes[0, j].set_title(f"{which} {'trial' if which == 'first' else 'completed trial'}", fontsize=10)
        _legend(axes[0, j], fontsize=7)
        _legend(axes[1, j], fontsize=7)
        axes[2, j].set_xlabel("t (s)")
    axes[0, 0].set_ylabel("gamma (deg)")
    axes[1, 0].set_ylabel("z1 (deg)")
    axes[2, 0].set_ylabel("u demanded (deg)")
    _grid(axes)
    return fig


def effort_figure(results: dict[str, CampaignResult], summary: dict):
    """max|u_k| per trial (with the elevator range) beside the saturated share of each trial."""
    labels = _labels(summary)
    u_range = summary["plants"]["jsbsim"].get("u_range")
    fig, (a, b) = subplots(1, 2, figsize=(10.4, 3.8))
    for side, res in results.items():
        k = res.column("trial")
        marker = "." if len(k) < 60 else None
        a.plot(k, DEG * res.column("max_abs_u"), marker=marker, color=COLOR[side], label=labels[side])
        if "sat_steps" in res.columns:
            share = 100 * res.column("sat_steps") / np.maximum(res.column("samples"), 1)
            b.plot(k, share, marker=marker, color=COLOR[side], label=labels[side])
    if u_range:
        a.axhline(DEG * u_range[1], color="k", ls="--", lw=0.8, label="nose-up range u_max")
        a.axhline(-DEG * u_range[0], color="k", ls=":", lw=0.8, label="nose-down range |u_min|")
    a.set_ylim(bottom=0)
    b.set_ylim(bottom=0, top=max(1.0, 1.1 * b.get_ylim()[1]))
    if not b.get_lines():
        b.text(
            0.5, 0.5, "no elevator range known for this plant", transform=b.transAxes, ha="center", fontsize=9
        )
    a.set_xlabel("trial k")
    a.set_ylabel("max|u_k| demanded (deg)")
    a.set_title("control effort", fontsize=10)
    b.set_xlabel("trial k")
    b.set_ylabel("samples beyond the elevator range (%)")
    b.set_title("saturation (JSBSim: limiter clipped u; twin: u beyond the same range)", fontsize=9)
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        _legend(ax, fontsize=8)
        integer_trials(ax)
    return fig


def compare_figures(summary: dict, results: dict[str, CampaignResult], open_loop: dict) -> list[Figure]:
    """The document's figures (the open-loop ones when the folder has the open-loop series)."""
    draw = {
        "cmp_open_loop.png": lambda: open_loop_figure(open_loop, summary),
        "cmp_open_loop_error.png": lambda: open_loop_error_figure(open_loop, summary),
        "cmp_learning.png": lambda: learning_figure(results, summary),
        "cmp_trials.png": lambda: trials_figure(results, summary),
        "cmp_effort.png": lambda: effort_figure(results, summary),
    }
    if not any(f"{k}_u" in open_loop for k in OL_INPUTS):
        draw.pop("cmp_open_loop.png")
        draw.pop("cmp_open_loop_error.png")
    return [Figure(name, FIGURES[name], f) for name, f in draw.items()]


def write_compare_figures(
    out_dir: Path, summary: dict, results: dict[str, CampaignResult], open_loop: dict
) -> dict[str, str]:
    """Write the cmp_*.png figures into ``out_dir``; return {file name: caption}."""
    return write_figures(out_dir, compare_figures(summary, results, open_loop))


# --- the report ----------------------------------------------------------------------------------


def _labels(summary: dict) -> dict[str, str]:
    return {"reduced": "reduced twin", "jsbsim": summary["plants"]["jsbsim"]["label"]}


def _eig(e: list) -> str:
    re_, im = e
    return _n(re_, 3) if abs(im) < 1e-12 else f"{_n(re_, 3)} {'+' if im > 0 else '-'} {_n(abs(im), 3)}j"


def _intro(s: dict) -> list[str]:
    sc, jp, tw = s["scenario"], s["plants"]["jsbsim"], s["plants"]["reduced"]
    label = jp["label"]
    trim = []
    if "VT_trim" in jp:
        trim.append(f"V_T = {_n(jp['VT_trim'])} m/s")
    if "altitude_trim_ft" in jp:
        trim.append(f"{_n(jp['altitude_trim_ft'], 5)} ft")
    if "gamma_trim" in jp:
        trim.append(f"gamma_trim = {_n(jp['gamma_trim'], 3)} rad")
    if "alpha_trim" in jp:
        trim.append(f"alpha_trim = {_n(jp['alpha_trim'])} rad")
    ur = jp.get("u_range")
    p = tw["params"]
    lines = [
        f"# Reduced model vs {label}: `{sc['name']}`",
        "",
        sc["description"],
        "",
        f"One scenario (`{sc['source']}`: {sc['trials']} trials of T = {_n(sc['T'])} s "
        f"at dt = {_n(sc['dt'])} s, {sc['samples_per_trial']} samples each) flown on two plants:",
        "",
        f"- **{label}**"
        + (f" (`{jp['aircraft']}`)" if "aircraft" in jp else "")
        + (f", trimmed at {', '.join(trim)}" if trim else "")
        + (
            f"; the elevator can move u in [{_n(ur[0])}, {_n(ur[1])}] rad from its trimmed deflection "
            "(u = nose-up deviation from trim)"
            if ur
            else ""
        )
        + ".",
        f"- **the reduced twin**: the paper's reduced model (eq. 2) with the parameters of JSBSim's "
        f"{tw['source']} at that trim point (Lbar_a = {_n(p['Lbar_a'])}, Lbar_0 = {_n(p['Lbar_0'])}, "
        f"M_alpha = {_n(p['M_alpha'])}, M_q = {_n(p['M_q'])}, M_delta = {_n(p['M_delta'])}; section 3), "
        f"started at the same x0 = ({', '.join(_n(v) for v in tw['initial_state'])}), without uncertainty "
        f"terms, RK4 with {tw['substeps']} sub-steps per sample. "
        "Its states are JSBSim's coordinates: gamma, alpha - alpha_trim, q.",
        "",
        "Reference, controller (gains, networks, initial estimates, projection), number of trials and "
        "divergence bounds are identical. The twin uses the **linearisation** rather than the least-squares "
        "fit because it is JSBSim's own tangent model at the trim point: exact for small perturbations, "
        "independent of a chosen excitation, and trimmed exactly at x0 (Lbar_0 = (g/V_T) cos gamma_trim, "
        "M_0 = 0 in deviation coordinates). The least-squares fit is shown beside it in sections 1 and 3.",
        "",
    ]
    return lines


def _summary_section(s: dict) -> list[str]:
    labels = _labels(s)
    cl = s["closed_loop"]
    rows = []
    for side in ("reduced", "jsbsim"):
        c, d = cl[side], cl[side]["diagnosis"]
        rows.append(
            [
                labels[side],
                f"{c['status']} ({c['trials_run']} of {c['trials_planned']} trials)",
                f"{_n(d.get('first_max_abs_z1'))} -> {_n(d.get('last_max_abs_z1'))} "
                f"({_pct(d.get('z1_ratio'))})",
                _n(d.get("max_abs_u_overall")),
                *[c["verdicts"][k]["verdict"] for k in ("error_to_zero", "estimates_bounded", "u_settles")],
            ]
        )
    a = s["agreement"]
    label = labels["jsbsim"]
    if a["different_verdict"]:
        agree = (
            "The two plants reach different verdicts on: "
            f"{', '.join(s['claims'][k] for k in a['different_verdict'])}"
            f" (same on the other {len(a['same_verdict'])} checks)."
        )
    else:
        agree = (
            f"The twin and {label} reach the same verdict on all {len(a['same_verdict'])} checks of "
            "section 4."
        )
    ratios = [
        (k, t)
        for k, t in (
            ("first_max_abs_z1", "max|z1| of trial 1"),
            ("last_max_abs_z1", "max|z1| of the last trial"),
            ("max_abs_u_overall", "largest |u|"),
        )
        if a.get(f"{k}_jsbsim_over_twin")
    ]
    if ratios:
        agree += (
            f" Against the twin, {label} has "
            + ", ".join(f"x{_n(a[f'{k}_jsbsim_over_twin'], 3)} the {t}" for k, t in ratios)
            + "."
        )
    learning = s["twin"]["learning"]
    return [
        "## Summary",
        "",
        markdown_table(
            [
                "plant",
                "campaign",
                "max|z1| trial 1 -> last (rad)",
                "largest |u| (rad)",
                "error -> 0?",
                "estimates bounded?",
                "u settles?",
            ],
            rows,
        ),
        "",
        agree + " The verdicts are argued in section 4, with their rules.",
        "",
        f"**The twin for learning ({learning['verdict']}): {learning['text']}** (the rule: "
        f"{learning['rule']}). For the open-loop response it is {s['twin']['open_loop']['words']} "
        "(section 1): two separate statements.",
        "",
    ]


def _open_loop_section(s: dict, figures: dict) -> list[str]:
    ol = s["open_loop"]
    label = s["plants"]["jsbsim"]["label"]
    lines = [
        "## 1. Open loop: the same elevator input on both plants",
        "",
        "Each input sequence is flown from the trimmed state with no controller (on JSBSim the "
        "autothrottle still holds V_T, as in the closed loop; the reduced model has V_T constant by "
        "assumption):",
        "",
    ]
    for key, e in ol.items():
        lines.append(
            f"- **{OL_NAMES[key]}**: {e['input']}; {e['samples']} samples, "
            f"max|u| = {_n(e['max_abs_u'])} rad"
            + (
                f"; JSBSim flew {e['flown_jsbsim']} of them (it left its envelope)"
                if e["flown_jsbsim"] < e["samples"]
                else ""
            )
            + "."
        )
    lines += ["", *_figure("cmp_open_loop.png", figures)]
    rows = []
    for key, e in ol.items():
        for name, _ in (("gamma", ""), ("alpha", ""), ("q", "")):
            tw = e["errors"]["reduced"][name]
            ls = e["errors"].get("least_squares", {}).get(name)
            rows.append(
                [
                    OL_NAMES[key],
                    name,
                    _n(tw["rms_signal"]),
                    _n(tw["rms"]),
                    _n(tw["max"]),
                    _pct(tw["relative"]),
                    _n(ls["rms"]) if ls else "-",
                    _pct(ls["relative"]) if ls else "-",
                ]
            )
    lines += [
        f"Error = {label} minus twin, over the samples both flew (rad; q in rad/s). *Signal* is "
        f"the rms of {label}'s own deviation from its initial value.",
        "",
        markdown_table(
            [
                "input",
                "state",
                "rms signal",
                "rms error",
                "max |error|",
                "error/signal",
                "least-squares twin: rms error",
                "error/signal",
            ],
            rows,
        ),
        "",
    ]
    lines += _figure("cmp_open_loop_error.png", figures)
    notes = []
    for key, e in ol.items():
        g = e["errors"]["reduced"]["gamma"]
        text = (
            f"with the {OL_NAMES[key]} input the twin's gamma is off by {_pct(g['relative'])} "
            f"of the signal (rms), at most {_n(g['max'])} rad"
        )
        if "max_abs_dV_jsbsim" in e:
            text += f"; JSBSim's airspeed moved by up to {_n(e['max_abs_dV_jsbsim'])} m/s"
        notes.append(text)
    ls = [
        (
            OL_NAMES[k],
            e["errors"]["reduced"]["gamma"]["relative"],
            e["errors"]["least_squares"]["gamma"]["relative"],
        )
        for k, e in ol.items()
        if "least_squares" in e["errors"]
    ]
    if ls and all(a is not None and b is not None for _, a, b in ls):
        better = (
            "linearisation"
            if all(a <= b for _, a, b in ls)
            else "least-squares fit"
            if all(b <= a for _, a, b in ls)
            else None
        )
        notes.append(
            (
                f"the {better} predicts gamma better on every input"
                if better
                else "neither identification predicts gamma better on every input"
            )
            + " ("
            + ", ".join(f"{name}: {_pct(a)} against {_pct(b)}" for name, a, b in ls)
            + ")"
        )
    quality = s["twin"]["open_loop"]
    lines += [
        f"**As a stand-in for the open-loop response the twin is {quality['words']}** (the worst of "
        "the "
        f"inputs above; the rule: {quality['rule']}). Whether it stands in for learning is a separate "
        "question, answered by the closed loops (the summary and section 4).",
        "",
    ]
    lines += [
        "Reading: " + "; ".join(notes) + ". The reduced model has no speed state (Assumption 1 holds "
        "V_T constant), no phugoid, no engine or pitch-attitude coupling and no nonlinearity in alpha; "
        "what remains in the error figure is what those leave out at this amplitude.",
        "",
    ]
    return lines


def _closed_loop_section(s: dict, figures: dict) -> list[str]:
    labels = _labels(s)
    cl = s["closed_loop"]
    tw = s["parameters"]["twin"]["properties"]
    d = {side: cl[side]["diagnosis"] for side in ("reduced", "jsbsim")}
    sat = {side: cl[side]["verdicts"]["u_in_range"]["numbers"] for side in ("reduced", "jsbsim")}

    def row(name, f):
        return [name] + [f(side) for side in ("reduced", "jsbsim")]

    n_samples = s["scenario"]["samples_per_trial"]
    rows = [
        row(
            "status",
            lambda x: f"{cl[x]['status']}, {cl[x]['trials_run']} of {cl[x]['trials_planned']} trials",
        ),
        row(
            "max|z1| (rad): trial 1 -> last",
            lambda x: (
                f"{_n(d[x].get('first_max_abs_z1'))} -> "
                f"{_n(d[x].get('last_max_abs_z1'))} ({_pct(d[x].get('z1_ratio'))})"
            ),
        ),
        row(
            "rms z1 (rad): trial 1 -> last",
            lambda x: (
                f"{_n(d[x].get('first_rms_z1'))} -> "
                f"{_n(d[x].get('last_rms_z1'))} ({_pct(d[x].get('rms_ratio'))})"
            ),
        ),
        row(
            "best trial (max|z1|, rad)",
            lambda x: f"{d[x].get('best_trial', '-')} ({_n(d[x].get('best_max_abs_z1'))})",
        ),
        row(
            "max|u| (rad): largest, last trial",
            lambda x: f"{_n(d[x].get('max_abs_u_overall'))}, {_n(d[x].get('max_abs_u_last'))}",
        ),
        row(
            f"samples beyond the elevator range (of {n_samples} per trial): trial 1, last, all trials",
            lambda x: (
                "-"
                if sat[x]["sat_steps_total"] is None
                else f"{sat[x]['sat_steps_first']}, {sat[x]['sat_steps_last']}, {sat[x]['sat_steps_total']}"
            ),
        ),
        row(
            "max|V_T - V_T trim| over all trials (m/s)",
            lambda x: (
                _n(max(cl[x]["per_trial"]["max_abs_dV"]))
                if "max_abs_dV" in cl[x]["per_trial"]
                else "0 (V_T constant by assumption)"
            ),
        ),
        row(f"P1_hat at the end (1/Lbar_a = {_n(tw['P1_true'])})", lambda x: _n(d[x].get("final_P1"))),
        row(f"P2_hat at the end (1/M_delta = {_n(tw['P2_true'])})", lambda x: _n(d[x].get("final_P2"))),
        row("robust gain 1/Delta_k at the end", lambda x: _n(d[x].get("final_inv_delta"))),
        row(
            "the plant's own learning bar (its run folder's report)",
            lambda x: (
                "met"
                if cl[x]["learning_bar"]["met"]
                else "not met (" + "; ".join(cl[x]["learning_bar"].get("unmet") or ["-"]) + ")"
            ),
        ),
    ]
    lines = [
        "## 2. Closed loop: the same controller on both plants",
        "",
        *_figure("cmp_learning.png", figures),
        markdown_table(["", labels["reduced"], labels["jsbsim"]], rows),
        "",
        "P1_hat and P2_hat are compared with 1/Lbar_a and 1/M_delta of the twin (JSBSim's "
        "linearisation): the values the paper's P estimates stand for (P1 = 1/a1, P2 = 1/a3). "
        "The learning bars are the tool's, per plant: reduced model, "
        f"{cl['reduced']['learning_bar']['bar']}; {labels['jsbsim']}, "
        f"{cl['jsbsim']['learning_bar']['bar']}. Section 4 instead applies one rule to both plants.",
        "",
        *_figure("cmp_trials.png", figures),
        *_figure("cmp_effort.png", figures),
        "Saturation: on JSBSim, a sample counts when the bridge's elevator limiter clipped the demanded "
        "u (position or rate); the twin has no elevator and applies u unclipped, so there a sample "
        "counts when u lies outside the same range from trim. Both controllers see their own plant's "
        "response, so after trial 1 the two campaigns no longer apply the same inputs.",
        "",
        "Each campaign's own report, with the paper's figures 2-9: "
        "[reduced/report.md](reduced/report.md), [jsbsim/report.md](jsbsim/report.md).",
        "",
    ]
    return lines


#: parameters whose twin/paper ratio means something (Lbar_0 is in different coordinates)
RATIO_SHOWN = ("Lbar_a", "M_alpha", "M_q", "M_delta")
PARAM_ROWS = (
    ("Lbar_a", "1/s", "lift slope L_alpha/(m V_T) = a1: how fast gamma follows alpha"),
    ("Lbar_0", "1/s", "lift at x2 = 0, L_0/(m V_T)"),
    ("M_alpha", "1/s^2", "static (pitch) stability: < 0 restores alpha, > 0 diverges"),
    ("M_q", "1/s", "pitch damping: < 0 damps q"),
    ("M_delta", "1/s^2 per rad", "control power = a3: pitch acceleration per rad of elevator"),
    ("M_0", "1/s^2", "constant moment"),
    ("VT", "m/s", "airspeed"),
    ("g", "m/s^2", "gravity"),
)


def _parameter_section(s: dict) -> list[str]:
    P = s["parameters"]
    models = [("paper", "paper (section 4)"), ("twin", f"twin (JSBSim {P['twin']['source']})")]
    if "least_squares" in P:
        models.append(("least_squares", "JSBSim least squares"))
    ratio = P.get("ratio_twin_to_paper", {})
    rows = [
        [
            f"{k} ({unit})",
            *[_n(P[m]["params"][k]) for m, _ in models],
            _n(ratio.get(k), 3) if k in RATIO_SHOWN else "",
            meaning,
        ]
        for k, unit, meaning in PARAM_ROWS
    ]
    lines = [
        "## 3. The paper's airframe beside the identified one",
        "",
        "All parameters in the reduced model's terms (eq. 1/2: gamma_dot = Lbar_a x2 - (g/V_T) cos "
        "gamma + Lbar_0, q_dot = M_alpha x2 + M_q q + M_delta u + M_0), u the nose-up elevator in rad. "
        "The paper's x2 is the absolute alpha, the twin's alpha - alpha_trim"
        + (
            f" (in absolute alpha JSBSim's Lbar_0 would be {_n(P['linearisation']['Lbar_0_absolute_alpha'])})"
            if P.get("linearisation", {}).get("Lbar_0_absolute_alpha") is not None
            else ""
        )
        + ".",
        "",
        markdown_table(["parameter", *[t for _, t in models], "twin / paper", "what it is"], rows),
        "",
    ]

    def prop(name, f):
        return [name] + [f(P[m]["properties"]) for m, _ in models]

    rows = [
        prop("statically stable (M_alpha < 0)", lambda p: _n(p["statically_stable"])),
        prop(
            "sqrt(-M_alpha) (rad/s)",
            lambda p: (
                _n(p["sqrt_minus_M_alpha_radps"]) if p["sqrt_minus_M_alpha_radps"] else "none (M_alpha >= 0)"
            ),
        ),
        prop("(alpha, q) eigenvalues (1/s)", lambda p: ", ".join(_eig(e) for e in p["eigenvalues"])),
        prop("(alpha, q) subsystem stable", lambda p: _n(p["stable"])),
        prop("short-period omega_n (rad/s)", lambda p: _n(p["omega_n_radps"])),
        prop("short-period damping ratio zeta", lambda p: _n(p["zeta"])),
        prop("damped period (s)", lambda p: _n(p["damped_period_s"])),
        prop(
            "unstable root (1/s); time to double (s)",
            lambda p: (
                "none"
                if p["unstable_root_per_s"] is None
                else f"{_n(p['unstable_root_per_s'])}; {_n(p['time_to_double_s'])}"
            ),
        ),
        prop("flight-path lag 1/Lbar_a (s) = P1", lambda p: _n(p["path_lag_s"])),
        prop("1/M_delta = P2", lambda p: _n(p["P2_true"])),
        prop("steady alpha per rad of elevator, M_delta/omega_n^2", lambda p: _n(p["alpha_per_elevator"])),
        prop("gamma_dot at its x0 with u = 0 (rad/s)", lambda p: _n(p["gamma_dot_at_x0_radps"])),
        prop("q_dot at its x0 with u = 0 (rad/s^2)", lambda p: _n(p["q_dot_at_x0_radps2"])),
    ]
    a3 = P["assumption3"]
    if any(v is not None for c in a3["checks"].values() for v in c.values()):
        b = a3["bounds"]
        rows.append(
            [
                f"Assumption 3: a1 in [{_n(b.get('a1_min'))}, {_n(b.get('a1_max'))}], "
                f"a3 in [{_n(b.get('a3_min'))}, {_n(b.get('a3_max'))}] "
                f"(bounds from the {a3['bounds_source']})"
            ]
            + [
                ", ".join(
                    f"{a} {'inside' if ok else 'OUTSIDE'}"
                    for a, ok in a3["checks"][m].items()
                    if ok is not None
                )
                for m, _ in models
            ]
        )
    lines += [
        "What follows from them, computed from the 2x2 (alpha, q) subsystem at constant gamma, "
        "A = [[-Lbar_a, 1], [M_alpha, M_q]]: characteristic polynomial s^2 + (Lbar_a - M_q) s + "
        "(-M_alpha - Lbar_a M_q), so omega_n^2 = -M_alpha - Lbar_a M_q and "
        "zeta = (Lbar_a - M_q)/(2 omega_n).",
        "",
        markdown_table(["", *[t for _, t in models]], rows),
        "",
    ]
    lines += ["What the differences mean:", "", *[f"- {t}" for t in _meaning(s)], ""]
    if "least_squares" in P:
        ls = P["least_squares"]
        ex, r2, rp = ls["excitation"], ls["r2"], ls["replay"]
        lines += [
            f"The least-squares fit used a {ex['kind']} of {_n(ex['amplitude_rad'])} rad over "
            f"{_n(ex['T_s'])} s (seed {ex['seed']}) on JSBSim: "
            f"R^2 {_n(r2['gamma_eq'])} (gamma equation), {_n(r2['q_eq'])} (q equation); "
            f"replayed on a fresh multistep its gamma error is {_n(rp['rms_gamma'])} rad rms "
            f"against a signal of {_n(rp['rms_signal_gamma'])} rad.",
            "",
        ]
    return lines


def _meaning(s: dict) -> list[str]:
    """Plain-words consequences of the parameter differences (numbers from the summary)."""
    P = s["parameters"]
    p, t = P["paper"]["params"], P["twin"]["params"]
    pp, tp = P["paper"]["properties"], P["twin"]["properties"]
    ratio = P["ratio_twin_to_paper"]
    out = []

    def stab(m, prop):
        if prop["statically_stable"]:
            return (
                f"M_alpha = {_n(m['M_alpha'])} < 0, statically stable: "
                "an alpha disturbance meets a restoring pitch acceleration "
                f"(stiffness sqrt(-M_alpha) = {_n(prop['sqrt_minus_M_alpha_radps'])} rad/s)"
            )
        return (
            f"M_alpha = {_n(m['M_alpha'])} > 0, statically unstable: a nose-up alpha disturbance "
            "produces a nose-up pitch acceleration"
        )

    out.append(
        f"**Static stability.** The paper's airframe: {stab(p, pp)}. The identified one: {stab(t, tp)}."
    )
    out.append(
        f"**Damping.** M_q = {_n(p['M_q'])} (paper) against {_n(t['M_q'])} (x{_n(ratio['M_q'], 3)}): "
        + (
            "the paper's airframe has almost no pitch damping."
            if abs(p["M_q"]) < 0.1 * abs(t["M_q"])
            else "comparable pitch damping."
        )
    )

    def sp(prop):
        if prop["omega_n_radps"] and prop["zeta"] is not None and prop["zeta"] < 1:
            return (
                f"a short-period oscillation with omega_n = {_n(prop['omega_n_radps'])} rad/s, zeta = "
                f"{_n(prop['zeta'])} (period {_n(prop['damped_period_s'])} s)"
            )
        if prop["stable"]:
            return (
                f"two real stable roots ({', '.join(_eig(e) for e in prop['eigenvalues'])} 1/s), "
                "no oscillation"
            )
        return (
            "no short-period oscillation at all: real roots "
            f"{', '.join(_eig(e) for e in prop['eigenvalues'])} 1/s, "
            f"the positive one doubling an (alpha, q) disturbance every {_n(prop['time_to_double_s'])} s"
        )

    out.append(
        f"**Short period.** Paper: {sp(pp)}. Identified: {sp(tp)}. A controller designed on the "
        "paper's model has to create the short-period stability and damping itself; the JSBSim "
        "airframe brings them along, and the controller only has to shape the flight path."
    )
    pb = P.get("paper_bounds", {})
    out.append(
        f"**Control power.** M_delta = {_n(p['M_delta'])} (paper) against {_n(t['M_delta'])} "
        f"(x{_n(ratio['M_delta'], 3)}): the same elevator gives {_n(ratio['M_delta'], 3)} times "
        f"the pitch acceleration, and the value P2_hat learns, 1/M_delta, is {_n(pp['P2_true'])} "
        f"against {_n(tp['P2_true'])}."
        + (
            f" (The paper's own bound a3M = {_n(pb['a3_max'])} is below its M_delta: "
            "Assumption 3 fails on its own model.)"
            if pb.get("a3_max") is not None and pb["a3_max"] < p["M_delta"]
            else ""
        )
    )
    out.append(
        f"**Lift slope.** Lbar_a = {_n(p['Lbar_a'])} (paper) against {_n(t['Lbar_a'])} "
        f"(x{_n(ratio['Lbar_a'], 3)}): gamma follows alpha with a lag 1/Lbar_a of "
        f"{_n(pp['path_lag_s'])} s against {_n(tp['path_lag_s'])} s; P1_hat learns 1/Lbar_a."
    )
    trimmed = abs(tp["gamma_dot_at_x0_radps"]) < 1e-9 and abs(tp["q_dot_at_x0_radps2"]) < 1e-9
    out.append(
        f"**Trim.** At its initial state x(0) = 0 the paper's model has gamma_dot = "
        f"{_n(pp['gamma_dot_at_x0_radps'])} rad/s (Lbar_0 - g/V_T): it is not an equilibrium, "
        f"every trial starts with the flight path already bending. The twin starts "
        + ("trimmed" if trimmed else "off trim")
        + f" (gamma_dot = {_n(tp['gamma_dot_at_x0_radps'])} rad/s, "
        f"q_dot = {_n(tp['q_dot_at_x0_radps2'])} rad/s^2)."
    )
    return out


VERDICT_WORD = {
    "yes": "**holds**",
    "partly": "**partly**",
    "no": "**does not hold**",
    "n/a": "n/a",
    "undetermined": "**undetermined**",
}


def _verdict_cell(v: dict) -> str:
    return f"{VERDICT_WORD[v['verdict']]}: {v['text']}"


def _verdict_section(s: dict) -> list[str]:
    labels = _labels(s)
    v = {side: s["closed_loop"][side]["verdicts"] for side in ("reduced", "jsbsim")}
    rows = [
        [text, *[_verdict_cell(v[side][key]) for side in ("reduced", "jsbsim")]]
        for key, text in s["claims"].items()
    ]
    r = s["rules"]
    return [
        "## 4. Verdicts: the paper's claims on each plant",
        "",
        markdown_table(["claim", labels["reduced"], labels["jsbsim"]], rows),
        "",
        "Rules. *Error tends to zero*: holds when the last max|z1| is at most "
        f"{_pct(r['error_to_zero'])} of trial 1's (the paper's claim; the learning bars are the plants' "
        "own, "
        "section 2), "
        f"partly up to {_pct(r['partly'])}, and not when a trial diverged. "
        "*Estimates bounded*: every estimate finite in every trial and the "
        "Euclidean norm of (|w1|, |w2|, |w3|, S1, S2, S3, P1, P2) grows at most "
        f"x{_n(r['estimates_growth'])} over the last {_pct(r['tail_fraction'])} of the trials; "
        "partly when finite but still growing (a finite campaign cannot show boundedness, "
        "only its absence or a levelling off). *u settles*: max|u_k| grows at most "
        f"x{_n(r['u_growth'])} over the last min({r['u_window']}, K) trials; partly when that holds "
        "only over the last 20%. An estimate held at a projection bound is bounded by the projection "
        "(a change to the paper), not by its adaptive law.",
        "",
    ]


def render_compare(s: dict) -> str:
    """The Markdown text of compare.md from the summary (compare.json's content)."""
    figures = s.get("figures", {})
    lines = [
        *_intro(s),
        *_summary_section(s),
        *_open_loop_section(s, figures),
        *_closed_loop_section(s, figures),
        *_parameter_section(s),
        *_verdict_section(s),
    ]
    lines += [
        "## Files",
        "",
        "`compare.json` holds every number above; `open_loop.npz` the open-loop time series "
        "(`{input}_u`, `{input}_x_{plant}` with columns gamma, alpha - alpha_trim, q); "
        "`identification.json` both identifications; `reduced/` and `jsbsim/` are complete run folders "
        "(`ailc run --resume` works on them).",
        "",
    ]
    return "\n".join(lines + made_with(s.get("provenance")))
