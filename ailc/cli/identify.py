"""``ailc identify TARGET``: the reduced model's parameters of an aircraft profile or scenario
(JSBSim's linearisation and a least-squares fit), as YAML to paste into a scenario."""

from __future__ import annotations

from pathlib import Path

from ailc.commands.identify.identify import check_excitation, identify_plant, yaml_text
from ailc.commands.init.starter import resolve_target
from ailc.core.errors import AILCError
from ailc.core.fileio import check_can_write, write_text

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("target", help="aircraft profile or scenario: a file, or the name of a shipped one")
    p.add_argument("--out", help="also write the YAML to this file")
    p.add_argument("--duration", type=float, default=40.0, help="excitation length, s (default 40)")
    p.add_argument("--amplitude", type=float, default=0.01, help="excitation amplitude, rad (default 0.01)")


def main(args) -> int:
    check_excitation(args.duration, args.amplitude)  # every argument before the work
    if args.out is not None:
        if not args.out.strip():
            raise AILCError("--out: must not be empty")
        check_can_write(Path(args.out))
    plant = resolve_target(args.target).build()
    try:
        try:
            ident = identify_plant(plant, T=args.duration, amplitude=args.amplitude)
        except RuntimeError as err:
            raise AILCError(f"{args.target}: {err}") from None
    finally:
        plant.close()
    text = yaml_text(ident, args.target)
    if args.out:
        write_text(args.out, text)
    print(text, end="")
    return 0
