"""``ailc trim PROFILE`` and ``ailc envelope PROFILE``: :func:`ailc.trim` and :func:`ailc.envelope`
into a folder (an aircraft profile trimmed, and linearised, over a grid of true airspeed x
altitude)."""

from __future__ import annotations

from ailc.commands.envelope import envelope
from ailc.commands.inputs import DEFAULT
from ailc.commands.trim import trim

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument(
        "profile", help="aircraft profile: a shipped name (ailc list), a profile file, or a JSBSim scenario"
    )
    p.add_argument(
        "--speeds",
        help="true airspeeds, m/s: a list 150,200,250 or a range start:stop:step "
        "(stop included; default: 7 around the profile's)",
    )
    p.add_argument(
        "--altitudes",
        help="altitudes, ft: a list or a range as --speeds (default: 5 from 0 to twice the profile's)",
    )
    p.add_argument("--out", help=f"output folder (default: runs/{name}_<profile name>)")
    p.add_argument("--workers", type=int, help="parallel processes (default: the cores)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def main(args) -> int:
    result = (trim if args.command == "trim" else envelope)(
        args.profile,
        speeds=args.speeds,
        altitudes=args.altitudes,
        workers=args.workers,
        out=DEFAULT if args.out is None else args.out,
        progress=not args.quiet,
    )
    print(result.table)
    print(f"{result.folder}/report.md: {result.headline}")
    return result.exit_code
