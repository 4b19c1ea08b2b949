"""The margins report: a table and a figure of the margins against trial k, the yardsticks
drawn in (6 dB of gain; the time-delay margin against the sample period and the plant's
fastest mode), a verdict in words, and margins.json with every number."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

from ailc.commands.margins.search import ControllerMargins, to_db
from ailc.core.errors import AILCError
from ailc.core.fileio import write_json, write_text
from ailc.core.registry import plant_simulators
from ailc.core.units import fmt
from ailc.core.version import provenance
from ailc.flying.results import finite_json
from ailc.reports.figures import Figure, grid, integer_trials, legend, subplots, write_figures
from ailc.reports.markdown import figure_lines, made_with, markdown_table
from ailc.scenario.file import load_scenario

__all__ = ["write_margins_report", "margins_summary", "margins_figures", "verdict", "GAIN_YARDSTICK_DB"]

#: the classical gain-margin yardstick of linear flight control, dB (each side)
GAIN_YARDSTICK_DB = 6.0


def _cause(b) -> str:
    """How the failing trial failed: it diverged, or only its tracking error grew past the bar."""
    return "tracking" if b.why.startswith("max|z1|") else "diverges"


def _checked(t, kind: str, text: str, unit) -> str:
    """A bracket's words with its check's verdict where the loop was not stable at pass_at."""
    c = t.checks.get(kind)
    if c is None or c.stable is not False:
        return text
    m = t.margin(kind)
    return f"{unit(m)} (the {c.method}; flown: {text})"


def _delay_text(m: ControllerMargins, t) -> str:
    b = t.delay
    if b.fail_at is None:
        text = f">= {b.pass_at:g} samples ({1e3 * b.pass_at * m.dt:.4g} ms): no failure in the range"
    else:
        text = (
            f"fails at {b.fail_at:g} samples ({1e3 * b.fail_at * m.dt:.4g} ms; {_cause(b)}), passes at "
            f"{b.pass_at:g}"
        )
    return _checked(t, "delay", text, lambda d: f"{d:g} samples ({1e3 * d * m.dt:.4g} ms)")


def _gain_text(t, kind: str) -> str:
    b = getattr(t, kind)
    text = (
        f"beyond {b.pass_at:.4g} ({to_db(b.pass_at):+.3g} dB)"
        if b.fail_at is None
        else f"{b.fail_at:.4g} ({to_db(b.fail_at):+.3g} dB; {_cause(b)})"
    )
    return _checked(t, kind, text, lambda g: f"{g:.4g} ({to_db(g):+.3g} dB)")


def _checks_text(t) -> str:
    """What the checks of trial t's stated margins found, in one sentence."""
    methods = sorted({c.method for c in t.checks.values()})
    if not methods:
        return ""
    bad = {k: c for k, c in t.checks.items() if c.stable is False}
    unknown = {k: c for k, c in t.checks.items() if c.stable is None}
    names = {"delay": "time-delay", "gain_up": "upper gain", "gain_down": "lower gain"}
    head = (
        f"Each stated margin of trial {t.trial} was checked at its passing value on the "
        f"{' and '.join(methods)}"
    )
    if not bad and not unknown:
        return head + ": the loop is stable there on every side."
    parts = [f"the {names[k]} margin: {c.detail}" for k, c in bad.items()]
    parts += [f"the {names[k]} margin cannot be checked: {c.detail}" for k, c in unknown.items()]
    return head + "; " + "; ".join(parts) + (" (the margins above are the check's)" if bad else "") + "."


def verdict(m: ControllerMargins) -> list[str]:
    """Do the margins erode as the controller learns, and is the learned loop inside the
    yardsticks? One sentence each, then what the checks at the stated margins found."""
    first, last = m.trials[0], m.trials[-1]
    out = []

    def delay(t):
        d = t.margin("delay")
        return d if d is not None else math.inf

    if len(m.trials) > 1:
        d0, d1 = delay(first), delay(last)
        if d1 < d0:
            out.append(
                f"The time-delay margin erodes as it learns: from {fmt(d0, 6)} samples in trial "
                f"{first.trial} to {fmt(d1, 6)} in trial {last.trial}."
            )
        elif d1 > d0:
            out.append(
                f"The time-delay margin grows as it learns: from {fmt(d0, 6)} samples in trial "
                f"{first.trial} to {fmt(d1, 6)} in trial {last.trial} (trial {first.trial}'s "
                "start-up transient is the most fragile)."
            )
        else:
            out.append(
                f"The time-delay margin stays at {fmt(d1, 6)} samples from trial {first.trial} to "
                f"{last.trial}."
            )
        u0, u1 = first.margin("gain_up"), last.margin("gain_up")
        if u0 is not None and u1 is not None:
            out.append(f"The upper gain margin goes from {to_db(u0):+.3g} dB to {to_db(u1):+.3g} dB.")
    up, down = last.margin("gain_up"), last.margin("gain_down")
    inside_gain = (up is None or to_db(up) >= GAIN_YARDSTICK_DB) and (
        down is None or -to_db(down) >= GAIN_YARDSTICK_DB
    )
    d_s = last.delay_margin_s(m.dt)
    words = (
        f"In trial {last.trial} the gain margins are {_gain_text(last, 'gain_down')} and "
        f"{_gain_text(last, 'gain_up')} ('tracking': the trial stays bounded, but its max|z1| passes "
        f"{m.settings.error_ratio:g} x the nominal trial's; 'diverges': it loses stability): "
        f"{'inside' if inside_gain else 'outside'} the {GAIN_YARDSTICK_DB:g} dB yardstick on "
        f"{'both sides' if inside_gain else 'at least one side'}. "
    )
    if d_s is None:
        words += "No added delay up to the search limit made it fail."
    else:
        words += (
            f"It fails with {1e3 * d_s:.4g} ms of added delay, {d_s / m.dt:.3g} sample periods"
            + (
                f" and {d_s / m.fastest_mode_s:.3g} x the plant's fastest time constant "
                f"({m.fastest_mode_s:.3g} s)"
                if m.fastest_mode_s
                else ""
            )
            + "."
        )
    out.append(words)
    checks = [_checks_text(t) for t in m.trials]
    out += [c for c in checks if c]
    return out


def _figure(results: list[ControllerMargins]):
    fig, axes = subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
    for m in results:
        ks = [t.trial for t in m.trials]
        axes[0].plot(
            ks,
            [1e3 * (t.delay_margin_s(m.dt) or math.nan) for t in m.trials],
            marker="o",
            label=f"{m.controller_kind}: delay that fails",
        )
        for side, marker in (("gain_up", "^"), ("gain_down", "v")):
            stated = [(t.margin(side), getattr(t, side).pass_at) for t in m.trials]
            db = [to_db(g if g is not None else p) for g, p in stated]
            (line,) = axes[1].plot(ks, db, marker=marker, label=f"{m.controller_kind}: {side.split('_')[1]}")
            beyond = [(k, to_db(p)) for k, (g, p) in zip(ks, stated) if g is None]
            if beyond:  # no failure up to the search limit: the margin is at least this
                axes[1].scatter(
                    *zip(*beyond),
                    s=80,
                    facecolors="none",
                    edgecolors=line.get_color(),
                    label=f"{m.controller_kind}: no failure up to the search limit",
                )
    m = results[0]
    axes[0].axhline(1e3 * m.dt, color="k", ls=":", lw=1, label=f"one sample ({1e3 * m.dt:.3g} ms)")
    if m.fastest_mode_s:
        axes[0].axhline(
            1e3 * m.fastest_mode_s,
            color="C3",
            ls="--",
            lw=1,
            label=f"fastest plant mode ({m.fastest_mode_s:.3g} s)",
        )
    axes[0].set_yscale("log")
    axes[0].set_ylabel("time-delay margin (ms)")
    for y in (GAIN_YARDSTICK_DB, -GAIN_YARDSTICK_DB):
        axes[1].axhline(y, color="k", ls=":", lw=1)
    axes[1].set_ylabel("gain margin (dB); dotted: +-6 dB")
    axes[1].set_xlabel("trial k")
    integer_trials(axes[1])
    for ax in axes:
        legend(ax, fontsize=7)
    grid(axes)
    axes[0].set_title(f"{m.scenario_name}: margins against trial k", fontsize=10)
    return fig


def _simulators(source: str) -> tuple[str, ...]:
    """The simulators of the plant of the scenario file ``source`` (none when it cannot be read)."""
    try:
        return plant_simulators([load_scenario(Path(source)).plant_type])
    except (AILCError, OSError):
        return ()


def margins_figures(results: list[ControllerMargins]) -> list[Figure]:
    """The report's figure: the margins against trial k of every controller in ``results``."""
    return [
        Figure(
            "margins.png",
            "The margins against trial k (time-delay margin "
            "on top, gain margins below, the yardsticks dotted)",
            lambda: _figure(results),
        )
    ]


def margins_summary(
    results: list[ControllerMargins], source: str, skipped: list[tuple[str, str]], made: dict
) -> dict:
    """margins.json's content: every controller's margins (:meth:`ControllerMargins.to_json`), those
    without margins (``skipped``: (controller, why)) and the provenance ``made``."""
    return finite_json(
        {
            "tool": "ailc",
            "kind": "margins",
            "source": source,
            "results": [r.to_json() for r in results],
            "no_margins": [{"controller": k, "why": w} for k, w in skipped],
            "provenance": made,
        }
    )


def _document(
    results: list[ControllerMargins], source: str, skipped: Sequence[tuple[str, str]], figures: dict
) -> list[str]:
    """margins.md's lines, up to its provenance."""
    m = results[0]
    lines = [
        f"# Margins: {m.scenario_name}",
        "",
        f"- scenario: `{source}`; plant: **{m.plant_label}**; dt = {m.dt:g} s",
        f"- how: {m.settings.text()}",
        "",
        "## Verdict",
        "",
    ]
    lines += [f"- {v}" for v in verdict(m)]
    for other in results[1:]:
        lines += [f"- {other.controller_kind}: " + " ".join(verdict(other))]
    lines += [f"- {kind}: no margins: {why}" for kind, why in skipped]
    lines += ["", "## Margins, trial by trial", ""]
    rows = []
    for r in results:
        for t in r.trials:
            rows.append(
                [
                    r.controller_kind,
                    t.trial,
                    fmt(t.inv_delta),
                    f"{t.nominal_max_abs_z1:.4g}",
                    _delay_text(r, t),
                    _gain_text(t, "gain_down"),
                    _gain_text(t, "gain_up"),
                    t.delay.evaluations + t.gain_up.evaluations + t.gain_down.evaluations,
                ]
            )
    lines += [
        markdown_table(
            [
                "controller",
                "trial",
                "1/Delta_k",
                "nominal max|z1| (rad)",
                "time-delay margin",
                "lower gain margin",
                "upper gain margin",
                "trials flown",
            ],
            rows,
        ),
        "",
    ]
    lines += [
        "Each margin is bracketed by two trials actually flown: the trial fails at the value shown "
        "and passes at the one just inside it (margins.json: pass_at, fail_at, and why it failed). "
        "*diverges*: the failing trial left the divergence bounds or the envelope (a loss of "
        "stability); *tracking*: it stayed bounded but its max|z1| passed "
        f"{m.settings.error_ratio:g} x the nominal trial's (a loss of performance, a stricter test).",
        "",
    ]
    for name in figures:
        lines += figure_lines(name, figures)
    return lines


def write_margins_report(
    results: list[ControllerMargins],
    out: Path,
    source: str,
    skipped: Sequence[tuple[str, str]] = (),
    simulators: tuple[str, ...] | None = None,
) -> list[str]:
    """Write margins.md, margins.json and the figure into ``out``; return the verdict of the
    scenario's own controller (the first result). ``skipped``: (controller, why) of those
    whose nominal campaign diverged (no margins); ``simulators``: what the plant flies with, for
    the provenance (None: read from the scenario file ``source``)."""
    figures = write_figures(out, margins_figures(results))
    made = provenance(_simulators(source) if simulators is None else simulators)
    write_text(out / "margins.md", "\n".join(_document(results, source, skipped, figures) + made_with(made)))
    write_json(out / "margins.json", margins_summary(results, source, list(skipped), made))
    return verdict(results[0])
