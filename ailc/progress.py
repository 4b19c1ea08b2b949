"""Progress of a campaign on stderr: trial k of K, the current max|z1|."""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """A ``progress(k, K, row)`` callback for :func:`ailc.campaign.run_campaign`.

    At most one line every ``every`` s, plus the first trial, the last one and a diverged
    one. On a terminal the line is rewritten in place, unless ``label`` is given (several
    processes writing to one terminal: plain lines, each prefixed ``label:``).
    """

    def __init__(self, quiet: bool = False, every: float = 1.0, label: str = ""):
        self.quiet, self.label = quiet, label
        self.in_place = sys.stderr.isatty() and not label
        self.every = 0.1 if self.in_place else every
        self.t0, self.last = time.perf_counter(), -float("inf")

    def __call__(self, k: int, K: int, row: dict) -> None:
        if self.quiet:
            return
        now = time.perf_counter()
        final = k == K or bool(row["diverged"])
        if not (final or k == 1) and now - self.last < self.every:
            return
        self.last = now
        msg = (f"{self.label + ': ' if self.label else ''}trial {k}/{K}  "
               f"max|z1| = {row['max_abs_z1']:.4g} rad  rms z1 = {row['rms_z1']:.3g} rad  "
               f"max|u| = {row['max_abs_u']:.3g} rad  ({now - self.t0:.1f} s)"
               + ("  DIVERGED" if row["diverged"] else ""))
        if self.in_place:
            sys.stderr.write("\r" + msg.ljust(110) + ("\n" if final else ""))
        else:
            sys.stderr.write(msg + "\n")
        sys.stderr.flush()
