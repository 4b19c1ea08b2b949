"""``ailc list``: the shipped aircraft profiles, scenarios and sweeps, each with its description."""

from __future__ import annotations

from ..catalog import display, shipped
from ..fileio import read_yaml

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    """No arguments."""


def main(args) -> int:
    for kind, title in (("aircraft", "aircraft profiles (a scenario's plant.aircraft: NAME)"),
                        ("scenarios", "scenarios (ailc run NAME)"), ("sweeps", "sweeps (ailc sweep NAME)")):
        print(f"{title}:")
        for name, path in shipped(kind).items():
            text = " ".join(str((read_yaml(path) or {}).get("description", "")).split())
            print(f"  {name:24s} {text[:90] + ('...' if len(text) > 90 else '')}")
        print(f"  (in {display(path.parent)})" if shipped(kind) else "  (none)")
    return 0
