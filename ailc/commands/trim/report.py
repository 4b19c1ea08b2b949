"""The trim map and envelope map folders: a CSV table, heat-map figures and report.md.

``trim_map.csv`` (or ``envelope_map.csv``) has one row per grid point; the figures are heat
maps over true airspeed x altitude, with the points where JSBSim did not trim marked ``x``
and those it trimmed but the plant refuses (outside the profile's envelope or elevator
limits) marked ``o``; report.md says what was mapped, how, and the reasons of every failure.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ailc.commands.trim.maps import BOX_MARGIN, Grid, MapTarget, TrimResult, covering_box
from ailc.core.fileio import write_csv, write_json, write_text
from ailc.core.registry import profile_plant
from ailc.core.version import provenance
from ailc.flying.results import finite_json
from ailc.plants.facts import Assumption3
from ailc.reports.figures import Figure, subplots, write_figures
from ailc.reports.markdown import figure_lines, made_with, markdown_table
from ailc.scenario.twin import model_properties

__all__ = [
    "TRIM_COLUMNS",
    "ENVELOPE_COLUMNS",
    "short_period",
    "write_trim_map",
    "write_envelope_map",
    "map_rows",
    "trim_headline",
    "envelope_headline",
    "trim_figures",
    "envelope_figures",
    "envelope_summary",
    "map_provenance",
    "trim_table_text",
    "box_verdict",
]

TRIM_COLUMNS = [
    "VT_mps",
    "altitude_ft",
    "trimmed",
    "usable",
    "alpha_rad",
    "elevator_rad",
    "throttle",
    "gamma_rad",
    "reason",
]
#: the envelope map's parameters: (column, label with unit)
_ENVELOPE_PARAMS = (
    ("Lbar_a", "Lbar_a = a1 (1/s)"),
    ("M_alpha", "M_alpha (1/s^2)"),
    ("M_q", "M_q (1/s)"),
    ("M_delta", "M_delta = a3 (1/s^2)"),
    ("omega_n_radps", "short-period omega_n (rad/s)"),
    ("zeta", "short-period damping zeta"),
)
ENVELOPE_COLUMNS = TRIM_COLUMNS[:8] + [
    "Lbar_a",
    "Lbar_0",
    "M_alpha",
    "M_q",
    "M_delta",
    "omega_n_radps",
    "zeta",
    "reason",
]


def short_period(r: TrimResult) -> tuple[float, float]:
    """(omega_n rad/s, zeta) of the point's (alpha, q) matrix (:func:`ailc.scenario.twin.model_properties`);
    NaN without a model or with real roots of opposite sign."""
    if r.model is None:
        return math.nan, math.nan
    p = model_properties(r.model)
    return (
        math.nan if p["omega_n_radps"] is None else p["omega_n_radps"],
        math.nan if p["zeta"] is None else p["zeta"],
    )


def _row(r: TrimResult, envelope: bool) -> list:
    row = [
        r.VT_mps,
        r.altitude_ft,
        "yes" if r.trimmed else "no",
        "yes" if r.usable else "no",
        r.alpha_rad,
        r.elevator_rad,
        r.throttle,
        r.gamma_rad,
    ]
    if envelope:
        m = r.model
        row += [getattr(m, k) if m else math.nan for k in ("Lbar_a", "Lbar_0", "M_alpha", "M_q", "M_delta")]
        row += list(short_period(r))
    return row + [r.reason]


def _value(r: TrimResult, key: str) -> float:
    if key == "alpha_deg":
        return math.degrees(r.alpha_rad)
    if key == "elevator_deg":
        return math.degrees(r.elevator_rad)
    if key == "throttle":
        return r.throttle
    if key in ("omega_n_radps", "zeta"):
        return short_period(r)[0 if key == "omega_n_radps" else 1]
    return getattr(r.model, key) if r.model is not None else math.nan


def _shown(r: TrimResult, key: str) -> bool:
    """Whether a point's ``key`` is drawn: usable points; for the trimmed values (alpha,
    elevator, throttle) also the points trimmed but refused by the plant."""
    return r.usable or (r.trimmed and key in ("alpha_deg", "elevator_deg", "throttle"))


def _panel(ax, fig, grid: Grid, results: list[TrimResult], key: str, label: str) -> None:
    """One heat map of ``key`` over the grid (:func:`_shown`), failures marked x, refused o."""
    xs, ys = grid.speeds_mps, grid.altitudes_ft
    z = np.full((len(ys), len(xs)), np.nan)
    for r in results:
        if _shown(r, key):
            z[ys.index(r.altitude_ft), xs.index(r.VT_mps)] = _value(r, key)
    im = ax.imshow(np.ma.masked_invalid(z), origin="lower", aspect="auto", cmap="viridis")
    for r in results:
        i, j = ys.index(r.altitude_ft), xs.index(r.VT_mps)
        if math.isfinite(z[i, j]):
            ax.text(
                j,
                i,
                f"{z[i, j]:.3g}" + ("" if r.usable else " (o)"),
                ha="center",
                va="center",
                fontsize=6,
                color="tab:red" if not r.usable else "w" if z[i, j] < np.nanmean(z) else "k",
            )
        elif not r.usable:
            ax.text(j, i, "o" if r.trimmed else "x", ha="center", va="center", fontsize=10, color="tab:red")
    ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs], fontsize=7)
    ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys], fontsize=7)
    ax.set_xlabel("true airspeed (m/s)", fontsize=8)
    ax.set_ylabel("altitude (ft)", fontsize=8)
    ax.set_title(label, fontsize=9)
    if np.isfinite(z).any():
        fig.colorbar(im, ax=ax, shrink=0.85)


def _maps(grid: Grid, results: list[TrimResult], panels, title: str):
    ncols = 2
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = subplots(nrows, ncols, figsize=(10.5, 3.6 * nrows), squeeze=False)
    for ax, (key, label) in zip(axes.ravel(), panels):
        _panel(ax, fig, grid, results, key, label)
    for ax in axes.ravel()[len(panels) :]:
        ax.set_visible(False)
    fig.suptitle(title + "  (x: JSBSim did not trim; o: trimmed, refused by the plant)", fontsize=10)
    return fig


def trim_table_text(
    grid: Grid, results: list[TrimResult], key: str = "alpha_deg", label: str = "alpha, deg"
) -> str:
    """A short text table, altitude rows x airspeed columns: ``key`` at usable points, ``x``
    where JSBSim did not trim, ``o`` where the plant refuses the trim."""
    at = {(r.VT_mps, r.altitude_ft): r for r in results}
    head = "ft \\ m/s".rjust(10) + "".join(f"{v:>8g}" for v in grid.speeds_mps)
    lines = [f"{label} at trim (x: did not trim; o: trimmed, refused)", head]
    for h in reversed(grid.altitudes_ft):
        cells = []
        for v in grid.speeds_mps:
            r = at[(v, h)]
            cells.append(f"{_value(r, key):8.3g}" if r.usable else f"{'o' if r.trimmed else 'x':>8}")
        lines.append(f"{h:>10g}" + "".join(cells))
    return "\n".join(lines)


def _failures(results: list[TrimResult]) -> list[str]:
    bad = [r for r in results if not r.usable]
    if not bad:
        return ["Every grid point trims inside the profile's envelope and elevator limits.", ""]
    rows = [[f"{r.VT_mps:g}", f"{r.altitude_ft:g}", "yes" if r.trimmed else "no", r.reason] for r in bad]
    return [
        f"{len(bad)} of {len(results)} points cannot be flown:",
        "",
        markdown_table(["V_T (m/s)", "altitude (ft)", "JSBSim trimmed", "why not"], rows),
        "",
    ]


def _intro(kind: str, target: MapTarget, grid: Grid, results: list[TrimResult], engine: str) -> list[str]:
    usable = sum(r.usable for r in results)
    trimmed = sum(r.trimmed for r in results)
    return [
        f"# {kind}: {target.label}",
        "",
        f"- profile: `{target.label}`; its own condition: V_T = {target.VT_mps:g} m/s, "
        f"{target.altitude_ft:g} ft, gamma = {target.gamma_deg:g} deg (kept at every point)",
        f"- grid: true airspeed {', '.join(f'{v:g}' for v in grid.speeds_mps)} m/s x altitude "
        f"{', '.join(f'{h:g}' for h in grid.altitudes_ft)} ft ({len(results)} points); {engine}",
        f"- envelope of the profile: {target.envelope}",
        f"- result: JSBSim trimmed {trimmed} of {len(results)} points; {usable} can be flown "
        "(trimmed inside the profile's envelope and elevator limits)",
        "",
        "Each point is the plant built at that condition as `ailc run` builds it (a socket-free "
        "model, the profile's properties, the elevator mapping checked, a longitudinal trim), so a "
        "point that fails here fails the same way in a scenario; the reason of a failed trim is read "
        "from JSBSim's own trim report (the acceleration it could not zero and the controls' last "
        "values; a control at the end of its range is named).",
        "",
    ]


def map_provenance() -> dict:
    """The provenance of a map (:func:`ailc.core.version.provenance`): the profiles' plant's simulators."""
    return provenance(profile_plant().simulators)


def map_rows(results: list[TrimResult], envelope: bool = False) -> list[list]:
    """The rows of trim_map.csv (``envelope``: of envelope_map.csv), one per grid point, in the
    columns :data:`TRIM_COLUMNS` (:data:`ENVELOPE_COLUMNS`)."""
    return [_row(r, envelope) for r in results]


def trim_headline(results: list[TrimResult]) -> str:
    """The trim map's headline: how many points trim and can be flown."""
    return f"{sum(r.usable for r in results)} of {len(results)} grid points trim and can be flown"


def trim_figures(target: MapTarget, grid: Grid, results: list[TrimResult]) -> list[Figure]:
    """The trim map's figure: alpha, elevator and throttle at trim, heat maps over the grid."""
    panels = [
        ("alpha_deg", "alpha at trim (deg)"),
        ("elevator_deg", "nose-up elevator at trim (deg)"),
        ("throttle", "throttle at trim"),
    ]
    return [
        Figure(
            "trim_map.png",
            "Where the profile trims: alpha, elevator (nose-up, "
            "from neutral) and throttle at trim over the grid",
            lambda: _maps(grid, results, panels, target.label),
        )
    ]


def write_trim_map(out: Path, target: MapTarget, grid: Grid, results: list[TrimResult], engine: str) -> str:
    """Write trim_map.csv, trim_map.png and report.md into ``out``; return the headline."""
    write_csv(out / "trim_map.csv", TRIM_COLUMNS, map_rows(results))
    figures = write_figures(out, trim_figures(target, grid, results))
    lines = _intro("Trim map", target, grid, results, engine)
    lines += ["## Where it trims", "", "```", trim_table_text(grid, results), "```", ""]
    lines += _failures(results)
    for name in figures:
        lines += figure_lines(name, figures)
    lines += [
        "All points: `trim_map.csv` (alpha and gamma rad, elevator the nose-up deflection from neutral "
        "in rad, throttle 0-1, the reason of a failure).",
        "",
    ]
    write_text(out / "report.md", "\n".join(lines + made_with(map_provenance())))
    return trim_headline(results)


def box_verdict(results: list[TrimResult], profile_box: Assumption3) -> tuple[Assumption3 | None, list[str]]:
    """The Assumption-3 box covering the usable points (:func:`ailc.commands.trim.maps.covering_box`) and, in
    words, whether the profile's own box covers them (and which points it leaves out)."""
    box = covering_box(results)
    if box is None:
        return None, ["No point trimmed with a model: no Assumption-3 box to give."]
    models = [(r, r.model) for r in results if r.usable and r.model is not None]  # (point, its model)
    a1 = [m.Lbar_a for _, m in models]
    a3 = [m.M_delta for _, m in models]
    words = [
        f"Over the {len(models)} points that can be flown, a1 = Lbar_a spans [{min(a1):.4g}, "
        f"{max(a1):.4g}] 1/s and a3 = M_delta spans [{min(a3):.4g}, {max(a3):.4g}] 1/s^2; the box "
        f"with a {100 * BOX_MARGIN:g}% margin each side is a1 in [{box.a1_min:.4g}, {box.a1_max:.4g}], "
        f"a3 in [{box.a3_min:.4g}, {box.a3_max:.4g}] (profile keys bounds.a1_min ... a3_max)."
    ]
    if min(a1) <= 0 or min(a3) <= 0:
        words.append("Assumption 3 needs a1 > 0 and a3 > 0; it fails at some points.")
    if not profile_box:
        words.append("The profile gives no Assumption-3 bounds.")
        return box, words
    outside = [(r, m) for r, m in models if profile_box.check(m)]
    if not outside:
        words.append(
            f"The profile's box (a1 in [{profile_box.a1_min:g}, {profile_box.a1_max:g}], a3 in "
            f"[{profile_box.a3_min:g}, {profile_box.a3_max:g}]) covers every point: one controller "
            "design with these bounds is valid over this envelope."
        )
    else:
        where = "; ".join(
            f"{r.VT_mps:g} m/s, {r.altitude_ft:g} ft ({', '.join(profile_box.check(m))})"
            for r, m in outside[:8]
        )
        words.append(
            f"The profile's box (a1 in [{profile_box.a1_min:g}, {profile_box.a1_max:g}], a3 in "
            f"[{profile_box.a3_min:g}, {profile_box.a3_max:g}]) does NOT cover {len(outside)} of "
            "the "
            f"{len(models)} points: {where}{' ...' if len(outside) > 8 else ''}."
        )
    return box, words


def envelope_headline(results: list[TrimResult], box: Assumption3 | None) -> str:
    """The envelope map's headline: how many points trim and are linearised, and the box."""
    usable = sum(r.usable for r in results)
    return f"{usable} of {len(results)} grid points trim and are linearised; " + (
        "no box"
        if box is None
        else f"Assumption-3 box a1 in [{box.a1_min:.4g}, {box.a1_max:.4g}], "
        f"a3 in [{box.a3_min:.4g}, {box.a3_max:.4g}]"
    )


def envelope_figures(target: MapTarget, grid: Grid, results: list[TrimResult]) -> list[Figure]:
    """The envelope map's figure: the reduced model's parameters, heat maps over the grid."""
    return [
        Figure(
            "envelope_map.png",
            "The reduced model's parameters over the grid (JSBSim's linearisation at each trimmed point)",
            lambda: _maps(grid, results, list(_ENVELOPE_PARAMS), target.label),
        )
    ]


def envelope_summary(
    target: MapTarget, results: list[TrimResult], box: Assumption3 | None, words: list[str], made: dict
) -> dict:
    """envelope.json's content: the covering box, its verdict ``words`` (:func:`box_verdict`), every
    point (the columns of :data:`ENVELOPE_COLUMNS`) and the provenance ``made``."""
    return finite_json(
        {
            "tool": "ailc",
            "kind": "envelope",
            "profile": target.label,
            "box": box.as_dict() if box else None,
            "box_margin": BOX_MARGIN,
            "profile_bounds": target.bounds.as_dict(),
            "verdict": words,
            "points": [dict(zip(ENVELOPE_COLUMNS, row)) for row in map_rows(results, True)],
            "provenance": made,
        }
    )


def write_envelope_map(
    out: Path, target: MapTarget, grid: Grid, results: list[TrimResult], engine: str
) -> tuple[str, Assumption3 | None]:
    """Write envelope_map.csv, envelope_map.png, envelope.json and report.md into ``out``;
    return (headline, the covering Assumption-3 box)."""
    write_csv(out / "envelope_map.csv", ENVELOPE_COLUMNS, map_rows(results, True))
    figures = write_figures(out, envelope_figures(target, grid, results))
    box, words = box_verdict(results, target.bounds)
    lines = _intro("Envelope map", target, grid, results, engine)
    lines += [
        "The reduced model's parameters at each point are JSBSim's linearisation there (what "
        "`ailc identify` gives the reduced twin); the short period is the (alpha, q) matrix "
        "[[-Lbar_a, 1], [M_alpha, M_q]]: omega_n^2 = -M_alpha - Lbar_a M_q, "
        "zeta = (Lbar_a - M_q) / (2 omega_n).",
        "",
        "## Assumption 3 over the envelope",
        "",
    ]
    lines += [f"- {w}" for w in words] + [""]
    lines += ["## Parameters", "", "```"]
    for key, label in _ENVELOPE_PARAMS:
        lines += [trim_table_text(grid, results, key, label), ""]
    lines += ["```", ""]
    lines += _failures(results)
    for name in figures:
        lines += figure_lines(name, figures)
    lines += ["All points: `envelope_map.csv`; the box: `envelope.json`.", ""]
    made = map_provenance()
    write_text(out / "report.md", "\n".join(lines + made_with(made)))
    write_json(out / "envelope.json", envelope_summary(target, results, box, words, made))
    return envelope_headline(results, box), box
