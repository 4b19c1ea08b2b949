"""``ailc identify TARGET``: :func:`ailc.identify`, its YAML printed (the reduced model's
parameters of an aircraft profile or scenario, to paste into a scenario)."""

from __future__ import annotations

from ailc.commands.identify import identify

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("target", help="aircraft profile or scenario: a file, or the name of a shipped one")
    p.add_argument("--out", help="also write the YAML to this file")
    p.add_argument("--duration", type=float, default=40.0, help="excitation length, s (default 40)")
    p.add_argument("--amplitude", type=float, default=0.01, help="excitation amplitude, rad (default 0.01)")


def main(args) -> int:
    result = identify(
        args.target, duration=args.duration, amplitude=args.amplitude, out=args.out, progress=True
    )
    print(result.text, end="")
    return result.exit_code
