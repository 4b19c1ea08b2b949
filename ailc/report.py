"""The run folder's Markdown report: verdicts in plain words, the figures, the choices made."""

from __future__ import annotations

import math
from pathlib import Path

from .fileio import write_text
from .results import CampaignResult
from .scenario import Scenario

__all__ = ["render_report", "choices_table", "markdown_table"]

P_SIGN_TEXT = {
    "lyapunov": "Lyapunov-consistent: P1_hat_dot = -G3 yr_dot z1, P2_hat_dot = -G8 alpha2_dot z3. With alpha1 = ... + "
                "P1_hat yr_dot the z1 equation leaves a1 z1 yr_dot (P1_hat - P1); only the minus sign cancels it "
                "against a1 G3^-1 P1~ P1_hat_dot in V_dot (likewise for P2 with a3 and alpha2_dot).",
    "as_printed": "as printed in eq. 24 and 26 (P_hat_dot = +G ... z); this sign does not cancel the P-terms in V_dot "
                  "(see docs/DESIGN.md), so the paper's stability proof does not cover it.",
}


def choices_table(s: Scenario) -> list[tuple[str, str]]:
    """(setting, value and why) rows for the report; what the paper leaves open is marked."""
    c = s.controller
    ref = s.reference
    rows = [
        ("trial length T (paper: not given)", f"{s.T:g} s"),
        ("sample period dt (paper: continuous time)", f"{s.dt:g} s ({1 / s.dt:g} Hz); the controller is sampled, u held over dt"),
        ("Delta_k = a/k^l (paper: a, l not given)", f"a = {c.delta_a:g}, l = {c.delta_l}, floor = {c.delta_floor:g}"
         + (" (no floor: the robust gain 1/Delta_k grows like k^l)" if c.delta_floor == 0 else
            f" (1/Delta_k never exceeds {1 / c.delta_floor:g})")),
        ("P-law sign (paper: eq. 24/26 print +)", P_SIGN_TEXT[c.p_sign]),
        ("alpha1_dot, alpha2_dot (paper: not said)",
         f"first-order command filter, tau = {c.tau:g} s" if c.derivative == "filter" else "backward difference over dt"),
        ("RBF basis (paper: not spelled out)", f"{c.nodes} Gaussian nodes, xi_j = exp(-sum (z_m - c_jm)^2 / (2 b_m^2)), "
         "centres evenly spaced per input: " + ", ".join(f"{k} {tuple(round(v, 4) for v in c.ranges[k])} b = {c.widths[k]:g}"
                                                       for k in c.ranges)
         + ("; time t is an extra input of every network" if c.time_input else "")),
        ("reference", f"y_r = {ref.offset:g} + {ref.amplitude:g} sin({ref.omega:g} t + {ref.phase:g})"
         + (f" faded in by (1 - exp(-t/{ref.ramp_tau:g}))^2 so that y_r_dot(0) = 0" if ref.ramp_tau > 0 else "")
         + (" (offset = the trial's initial gamma)" if s.reference_offset_initial else "")),
        ("projection", ("P1, P2 on [1/a_iM, 1/a_im] from the bounds of Assumption 3; " if s.P_from_assumption3 else "") + ", ".join(x for x in (
            f"P1 in {c.P1_bounds}" if c.P1_bounds else "", f"P2 in {c.P2_bounds}" if c.P2_bounds else "",
            f"S_hat <= {c.S_max}" if c.S_max else "") if x) or "none (as in the paper)"),
        ("divergence bounds", f"|u| <= {s.max_abs_u:g} rad, |gamma|, |alpha|, |q| <= {s.max_abs_x}"),
    ]
    if s.plant_type == "reduced":
        rows.insert(0, ("plant", f"reduced model (eq. 2, f_i of eq. 39), RK4 with {s.plant['substeps']} sub-step(s) per sample; "
                        + ", ".join(f"{k} = {v:g}" for k, v in s.plant["params"].items())))
    return rows


def markdown_table(header: list[str], rows: list[list]) -> str:
    """A Markdown table; floats to 4 significant digits, | escaped."""
    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}" if math.isfinite(v) else str(v)
        return str(v).replace("|", "\\|")
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
    return "\n".join(out)


def _sample_rows(n: int) -> list[int]:
    """Indices of rows to show: the first 5, ~10 in between, the last 5."""
    if n <= 20:
        return list(range(n))
    mid = sorted(set(round(i * (n - 1) / 10) for i in range(1, 10)))
    return sorted(set(list(range(5)) + mid + list(range(n - 5, n))))


def _plant_rows(p: dict) -> list[list[str]]:
    """Rows about a JSBSim plant: trim point, elevator range, autothrottle, linearised model."""
    if "aircraft" not in p:
        return []
    el, at = p.get("elevator", {}), p.get("autothrottle", {})
    rows = [["plant", f"JSBSim {p.get('model')} ({p.get('aircraft')}), trimmed at V_T = {p.get('VT_trim', float('nan')):.5g} m/s, "
                      f"{p.get('altitude_trim_ft', float('nan')):.6g} ft, gamma = {p.get('gamma_trim', float('nan')):.3g} rad, "
                      f"alpha = {p.get('alpha_trim', float('nan')):.4g} rad; dt = {p.get('dt', float('nan')):.5g} s "
                      "(one JSBSim step per sample); re-trimmed before every trial"],
            ["states and input", "x = (gamma, alpha - alpha_trim, q); u = nose-up elevator deviation from trim, limited to "
                                 f"[{el.get('u_min_rad', float('nan')):.4g}, {el.get('u_max_rad', float('nan')):.4g}] rad"
                                 + (f", rate <= {el['rate_limit_radps']:g} rad/s" if el.get("rate_limit_radps") else "")],
            ["autothrottle (Assumption 1)", f"PI on all engines, kp = {at.get('kp')}, ki = {at.get('ki')} (throttle per m/s, per m)"]]
    lin = p.get("linearised")
    if lin:
        rows.append(["linearised reduced model", ", ".join(f"{k} = {lin[k]:.4g}" for k in ("Lbar_a", "Lbar_0", "M_alpha", "M_q", "M_delta"))])
    return rows


def _assumption_table(result: CampaignResult, limit_dV: float = 1.0) -> list[str]:
    """Per trial: did Assumption 1 (V_T held within limit_dV m/s) and 5 (identical initial state) hold?"""
    rows = [[r["trial"], r["max_abs_dV"], "yes" if r["max_abs_dV"] <= limit_dV else "**no**", r["reset_error"],
             "yes" if r["reset_error"] == 0 else "**no**", r["sat_steps"]] for r in result.rows]
    bad = [r for r in rows if r[2] != "yes" or r[4] != "yes"]
    shown = rows if len(rows) <= 100 else [rows[i] for i in _sample_rows(len(rows))] + bad
    out = ["## Assumptions 1 and 5, trial by trial", "",
           f"Assumption 1: V_T within {limit_dV:g} m/s of trim (max |V_T - V_T trim| over the trial). Assumption 5: the "
           "trial starts from the identical trimmed state (largest difference from trial 1's initial state). "
           f"{len(bad)} of {len(rows)} trials violate either." + ("" if len(rows) <= 100 else " Excerpt; all trials in trials.csv."), "",
           markdown_table(["trial", "max_abs_dV (m/s)", "A1 held", "reset_error", "A5 held", "sat_steps"],
                  sorted(shown, key=lambda r: r[0])), ""]
    return out


def render_report(result: CampaignResult, scenario: Scenario, diagnosis: dict, figures: dict[str, str],
                  extra_sections: list[str] = ()) -> str:
    """The report's Markdown text."""
    status = ("completed" if result.success else "STOPPED (diverged)")
    lines = [
        f"# AILC campaign: {scenario.name}",
        "",
        scenario.description.strip(),
        "",
        f"- plant: **{result.plant.get('plant')}**" + (f" ({result.plant.get('aircraft')})" if result.plant.get("aircraft") else ""),
        f"- trials: {result.trials_run} of {result.trials_planned} planned, status: **{status}**",
        f"- scenario file: `{scenario.source}`",
        "",
        "## Verdict",
        "",
    ]
    bar = diagnosis.get("bar_met")
    lines.append(f"**Learning bar** ({diagnosis['bar']}): **{'met' if bar else 'not met'}**.")
    lines.append("")
    for f in diagnosis["findings"]:
        lines.append(f"- {'OK' if f['ok'] else '**NO**'} ({f['key']}): {f['text']}")
    lines += ["", *extra_sections, "## Figures", ""]
    for name, caption in figures.items():
        lines += [f"![{caption}]({name})", "", f"*{caption}*", ""]
    choices = [list(r) for r in choices_table(scenario)] + _plant_rows(result.plant)
    lines += ["## Choices made (what the paper leaves open)", "",
              markdown_table(["setting", "value"], choices), ""]
    if "max_abs_dV" in result.columns:
        lines += _assumption_table(result)
    cols = ["trial", "max_abs_z1", "rms_z1", "max_abs_u", "norm_u", "S3", "P1", "P2", "delta_k", "diverged"]
    cols += [c for c in result.columns if c not in cols and c in ("max_abs_dV", "sat_steps", "reset_error")]
    lines += ["## Per-trial summary (excerpt; all trials in trials.csv)", "",
              markdown_table(cols, [[result.rows[i][c] for c in cols] for i in _sample_rows(len(result.rows))]), ""]
    if result.message:
        lines += ["## Stop", "", result.message, ""]
    t = result.timing
    if t:
        lines += [f"Wall time {t.get('wall_s', float('nan')):.3g} s for {t.get('trials_this_run', 0)} trials in this run.", ""]
    return "\n".join(lines)


def write_report(run_dir: Path, text: str) -> None:
    write_text(Path(run_dir) / "report.md", text)
