"""``ailc diff A B``: two run folders (or two sweep folders) side by side, one report
(:mod:`ailc.diff`, :mod:`ailc.commands.diff.report`)."""

from __future__ import annotations

from pathlib import Path

from ailc.cli.common import into_folder, out_arg
from ailc.commands.diff.diff import diff_folders
from ailc.commands.diff.report import write_diff

__all__ = ["add_arguments", "main"]


def add_arguments(p, name: str) -> None:
    p.add_argument("a", metavar="A", help="a run folder (or a sweep folder)")
    p.add_argument("b", metavar="B", help="another of the same kind")
    p.add_argument("--out", help="output folder (default: runs/diff_<A's name>_<B's name>)")


def main(args) -> int:
    a, b = Path(args.a), Path(args.b)
    summary, results = diff_folders(a, b)  # read and checked before anything is written
    out = out_arg(args.out, f"runs/diff_{a.resolve().name}_{b.resolve().name}")
    done = into_folder(
        out,
        "diff",
        lambda d: write_diff(d, summary, results),
        f"ailc diff {a} {b}",
        marker={"a": str(a), "b": str(b)},
    )
    if isinstance(done, int):
        return done
    changed = len(done["verdicts_changed"])
    print(
        f"{out}/diff.md: {done['identical_rows']} of {done.get('common_trials', done.get('common_cases'))} "
        f"{'trials' if done['kind'] == 'run' else 'cases'} identical; "
        f"{changed} verdict{'s' if changed != 1 else ''} changed"
    )
    return 0
