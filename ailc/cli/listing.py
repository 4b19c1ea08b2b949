"""``ailc list``: :func:`ailc.shipped`, the shipped aircraft profiles, scenarios, sweeps, falsifications
and probability files, each with its description."""

from __future__ import annotations

import sys

from ailc.commands.list import shipped

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    """No arguments."""


def main(args) -> int:
    result = shipped()
    sys.stdout.write(result.text)
    return result.exit_code
