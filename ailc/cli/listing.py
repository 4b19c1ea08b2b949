"""``ailc list``: the shipped aircraft profiles, scenarios and sweeps, each with its description."""

from __future__ import annotations

from ailc.core.catalog import display, shipped
from ailc.core.fileio import read_yaml

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    """No arguments."""


#: the width of a listing line (characters); a description is cut to what is left of it
WIDTH = 110


def main(args) -> int:
    kinds = (
        ("aircraft", "aircraft profiles (a scenario's plant.aircraft: NAME)"),
        ("scenarios", "scenarios (ailc run NAME)"),
        ("sweeps", "sweeps (ailc sweep NAME)"),
    )
    found = {kind: shipped(kind) for kind, _ in kinds}
    width = max((len(name) for files in found.values() for name in files), default=0)  # one column for all
    room = max(20, WIDTH - width - 3)
    for kind, title in kinds:
        print(f"{title}:")
        for name, path in found[kind].items():
            text = " ".join(str((read_yaml(path) or {}).get("description", "")).split())
            print(f"  {name:{width}s} {text if len(text) <= room else text[: room - 3] + '...'}")
        print(f"  (in {display(path.parent)})" if found[kind] else "  (none)")
    return 0
