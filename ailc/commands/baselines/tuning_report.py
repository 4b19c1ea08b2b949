"""tuning.md: the equal-effort tuning of ``ailc baselines --tune`` (:mod:`ailc.commands.baselines.tuning`)
from its summary alone: the budget, the optimiser and seed, the box, the objective; per controller the
default and tuned knob values, and default against tuned last-trial rms z1 and max|u| (rad)."""

from __future__ import annotations

from ailc.core.units import fmt
from ailc.reports.markdown import markdown_table

__all__ = ["render_tuning"]


def _num(v, digits: int = 4) -> str:
    return fmt(v, digits) if isinstance(v, (int, float)) else "-"


def _ratio(a, b) -> str:
    ok = isinstance(a, (int, float)) and isinstance(b, (int, float)) and b > 0
    return f"{a / b:.3g}x" if ok else "-"


def _edge(value, default, box: float) -> str:
    """The tuned/default factor, marked when it lies at the box's edge (within 10% of it, on
    the log scale's ends): the optimum may lie beyond the box."""
    ok = isinstance(value, (int, float)) and isinstance(default, (int, float)) and default != 0
    if not ok:
        return "-"
    r = value / default
    return f"{r:.3g}x" + (" (at the box's edge)" if r >= box / 1.1 or r <= 1.1 / box else "")


def _flown(e: dict) -> str:
    return "yes" if e["feasible"] else f"no: {e['why']}"


def render_tuning(s: dict) -> str:
    sc = s["scenario"]
    travel = s["travel"]
    lines = [
        f"# Equal tuning effort: {sc['name']}",
        "",
        f"Plant: {sc['plant']}; T = {sc['T']:g} s, dt = {sc['dt']:g} s, {sc['trials']} trials per campaign, "
        "the nominal case (the scenario as given).",
        "",
        f"- **Budget**: {s['budget']} campaigns per controller (each evaluation one whole campaign).",
        f"- **Optimiser**: {s['optimizer']}.",
        f"- **Box**: every knob within [default / {s['box']:g}, default x {s['box']:g}], searched on a log "
        "scale (the default at the box's centre).",
        f"- **Objective**: {s['objective']}.",
        "- **Elevator travel**: "
        + (
            f"[{travel[0]:.4g}, {travel[1]:.4g}] rad from trim"
            if travel
            else "none (the plant has no elevator limit): only divergence is infeasible"
        ),
        "",
        "## Default against tuned",
        "",
    ]
    rows = []
    for k in s["controllers"]:
        t = s["tuning"][k]
        d, b = t["default"], t["tuned"]
        rows.append(
            [
                k,
                len(t["evaluations"]),
                t["feasible"],
                _num(d["rms_last"]),
                _num(b["rms_last"]),
                _ratio(d["rms_last"], b["rms_last"]) if d["feasible"] else "-",
                _num(d["max_abs_u"]),
                _num(b["max_abs_u"]),
                "yes" if d["feasible"] else "no",
                b["eval"] if t["improved"] else "the default",
            ]
        )
    lines += [
        markdown_table(
            [
                "controller",
                "evaluations",
                "feasible",
                "default rms z1 (rad)",
                "tuned rms z1 (rad)",
                "default / tuned",
                "default max|u| (rad)",
                "tuned max|u| (rad)",
                "default feasible",
                "tuned is",
            ],
            rows,
        ),
        "",
    ]
    lines += _tuned_against_tuned(s)
    for k in s["controllers"]:
        lines += _controller(k, s["tuning"][k], s["box"])
    lines += [
        "Each evaluation's scenario is `tuning/<controller>/eNNNN.yaml` and the tuned one "
        "`tuning/<controller>/tuned.yaml`: `ailc run` on it flies that campaign again.",
        "",
    ]
    return "\n".join(lines)


def _tuned_against_tuned(s: dict) -> list[str]:
    """The sentence comparing the own controller's tuned design with each tuned baseline's."""
    own = s["own"]
    ob = s["tuning"][own]["tuned"]
    lines = []
    if ob["feasible"]:
        said = []
        for k in s["controllers"][1:]:
            b = s["tuning"][k]["tuned"]
            if not b["feasible"]:
                said.append(f"{k}: no feasible design in the budget")
            else:
                who = own if ob["rms_last"] < b["rms_last"] else k
                hi, lo = max(ob["rms_last"], b["rms_last"]), min(ob["rms_last"], b["rms_last"])
                said.append(f"{k} tuned {fmt(b['rms_last'], 4)} rad ({who} lower, {_ratio(hi, lo)})")
        lines += [
            f"Tuned against tuned, last-trial rms z1: {own} tuned {fmt(ob['rms_last'], 4)} rad; "
            + "; ".join(said)
            + ".",
            "",
        ]
    return lines


def _controller(k: str, t: dict, box: float) -> list[str]:
    """One controller's section: its knobs default against tuned, and every evaluation."""
    d, b = t["default"], t["tuned"]
    lines = [
        f"## {k}",
        "",
        f"Stopped: {t['stop']}. Default: {_flown(d)}. Tuned ({b['eval']}): {_flown(b)}.",
        "",
    ]
    lines += [
        markdown_table(
            ["knob", "unit", "sets", "default", "tuned", "tuned / default"],
            [
                [
                    kn["name"],
                    kn["unit"] or "-",
                    kn["sets"],
                    _num(d["values"][kn["name"]]),
                    _num(b["values"][kn["name"]]),
                    _edge(b["values"][kn["name"]], d["values"][kn["name"]], box),
                ]
                for kn in t["knobs"]
            ],
        ),
        "",
    ]
    lines += [
        "<details><summary>every evaluation</summary>",
        "",
        markdown_table(
            [
                "eval",
                "generation",
                *(kn["name"] for kn in t["knobs"]),
                "rms z1 (rad)",
                "max|u| (rad)",
                "feasible",
            ],
            [
                [
                    e["eval"],
                    e["generation"],
                    *(_num(e["values"][kn["name"]]) for kn in t["knobs"]),
                    _num(e["rms_last"]),
                    _num(e["max_abs_u"]),
                    _flown(e),
                ]
                for e in t["evaluations"]
            ],
        ),
        "",
        "</details>",
        "",
    ]
    return lines
