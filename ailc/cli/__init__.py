"""The ``ailc`` command (and ``python -m ailc``): one module per command in this package.

Exit status: 0 every trial ran; 1 the campaign stopped on a diverged trial (results up to
it saved and reported), and nothing else; 2 bad input or a usage error (one line on stderr,
nothing changed); 3 the system refused a file operation (disk full, permissions: one line);
4 with ``--strict`` only: every campaign completed but one missed its learning bar (a sweep: a
case missed its pass criteria); 130 interrupted by Ctrl-C, 143 by SIGTERM (a run folder is then
resumable with ``ailc run --resume DIR``). An output folder the system will not let the
command write (read-only, no permission), found by the checks before any work, is bad input
like any other: 2, nothing changed; 3 is a refusal met during the work.

A command that writes a folder (``run``, ``compare``, ``baselines``, ...) checks everything that
can fail before its first trial (the scenario, the output folder, the plant built and
trimmed, the controller resolved: what ``validate`` checks) before it changes anything, holds
the folder's lock for its whole life and replaces a previous result as a whole
(:func:`ailc.commands.result.write_folder`, on :class:`ailc.flying.store.OutputFolder`).

Every command says what it is doing on stderr (:mod:`ailc.core.progress`: a line before each wait,
progress with the time left), unless it has ``--quiet`` and is given it.

Each command is a module ``ailc.cli.<module>`` with ``add_arguments(parser)`` and
``main(args) -> int`` that parses, calls the command's function (:mod:`ailc.commands`), prints
and returns the exit code its result gives; :data:`COMMANDS` names them. Only the module of the
command asked for is imported (the one deferred import here: ``ailc validate`` starts without
what ``ailc run`` needs).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from ailc.core.interrupt import exit_at_once_while_starting

exit_at_once_while_starting()  # (before the imports below: a second or so)

from ailc.cli.common import Parser, one_line, say  # noqa: E402  (after the handler: ~1 s of imports)
from ailc.commands.result import interrupt_message  # noqa: E402
from ailc.core.errors import AILCError  # noqa: E402
from ailc.core.fileio import os_message  # noqa: E402
from ailc.core.interrupt import check as check_interrupt  # noqa: E402
from ailc.core.interrupt import signals_as_exceptions  # noqa: E402
from ailc.core.progress import showing  # noqa: E402
from ailc.core.registry import PLANT_GROUP, names, plant_class  # noqa: E402
from ailc.core.version import versions  # noqa: E402

__all__ = ["main", "build_parser", "COMMANDS"]

#: command -> (its module in this package, its one-line help)
COMMANDS = {
    "run": ("run", "run a scenario's campaign and write a run folder"),
    "validate": (
        "validate",
        "check a scenario, profile, sweep, falsification or probability file without flying",
    ),
    "list": (
        "listing",
        "the shipped aircraft profiles, scenarios, sweeps, falsifications, probability files",
    ),
    "identify": ("identify", "estimate the reduced model's parameters of an aircraft profile or scenario"),
    "compare": ("compare", "fly a JSBSim scenario and its identified reduced-model twin; one report"),
    "baselines": (
        "baselines",
        "fly a scenario with its own controller and the baselines (ailc_no_learning, "
        "pd_ilc, lqr, pid); one report",
    ),
    "sweep": ("sweep", "a grid and/or Monte Carlo of whole campaigns; one report"),
    "falsify": ("falsify", "search an uncertainty box for a case that violates the requirements; one report"),
    "probability": (
        "probability",
        "the probability of violating the requirements under stated distributions",
    ),
    "margins": ("margins", "time-delay and gain margins of the learning loop, trial by trial"),
    "explain": (
        "explain",
        "the cause of a run's failing trial, by flying it again with one suspect removed at a time",
    ),
    "trim": (
        "maps",
        "trim an aircraft profile over a grid of true airspeed x altitude: where it trims, "
        "alpha, elevator, throttle, and why a point fails",
    ),
    "envelope": (
        "maps",
        "the reduced model's parameters (JSBSim's linearisation) over a grid of true "
        "airspeed x altitude, and the Assumption-3 box that covers it",
    ),
    "schema": (
        "schema",
        "print the JSON Schema of a scenario, profile, sweep or probability file (schemas/ holds them)",
    ),
    "init": ("init", "write a starting scenario for an aircraft from its identified model"),
    "report": (
        "report",
        "write a folder's report.html again (one self-contained, interactive page) from its files",
    ),
    "diff": (
        "diff",
        "two run folders (or sweep folders) side by side: learning curves, numbers, the "
        "verdicts that changed, the versions",
    ),
}


class _Version(argparse.Action):
    """``ailc --version``: ailc's version and those of what it flies with (numpy, numba, each
    installed plant's simulators), worked out only when asked for."""

    def __init__(self, option_strings, dest, **kw):
        super().__init__(
            option_strings, dest, nargs=0, help="the versions of ailc and of what it flies with, and exit"
        )

    def __call__(self, parser, namespace, values, option_string=None):
        simulators = []
        for name in names(PLANT_GROUP):
            try:
                simulators += [s for s in plant_class(name).simulators if s not in simulators]
            except AILCError:  # a plug-in that cannot be loaded has no version to say
                pass
        print(" ".join(f"{k} {v}" for k, v in versions(simulators).items()))
        parser.exit()


def _module(command: str):
    return importlib.import_module(f"{__name__}.{COMMANDS[command][0]}")


def build_parser(command: str | None = None) -> Parser:
    """The parser of ``ailc``: every command listed, the arguments of ``command`` (every command's
    when None)."""
    p = Parser(
        prog="ailc",
        description="Adaptive iterative learning control (Zhang, Tian, Yan 2022): "
        "run learning campaigns on the paper's reduced model or on JSBSim.",
    )
    p.add_argument("--version", action=_Version)
    sub = p.add_subparsers(dest="command", parser_class=Parser, required=True)
    for name, (_, text) in COMMANDS.items():
        sp = sub.add_parser(name, help=text)
        if command is None or name == command:
            _module(name).add_arguments(sp, name)
    return p


#: the commands whose folder stays resumable after a system error, and how to resume it
RESUMABLE = {
    "run": "ailc run --resume DIR",
    "sweep": "ailc sweep --resume DIR",
    "falsify": "ailc falsify --resume DIR",
}


def main(argv: list[str] | None = None) -> int:
    """Run ``ailc`` with ``argv`` (default: the command line); return the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    asked = next((a for a in argv if not a.startswith("-")), "")
    command = asked if asked in COMMANDS else ""
    try:
        with signals_as_exceptions():  # (before the command's modules are imported: seconds)
            args = build_parser(command).parse_args(argv)
            try:
                check_interrupt()
            except KeyboardInterrupt as err:
                raise interrupt_message(err, "interrupted while starting; nothing was done") from None
            with showing(not getattr(args, "quiet", False)):
                return _module(args.command).main(args)
    except AILCError as err:
        sys.stderr.write(f"{one_line(err)}\n")
        return 2
    except KeyboardInterrupt as err:  # its message says what was kept and how to go on
        say(getattr(err, "message", "interrupted"))
        return getattr(err, "exit_code", 130)
    except BrokenPipeError:  # e.g. `ailc list | head`: the reader left; say nothing more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as err:  # disk full, permissions: not a diverged trial (1), not bad input (2)
        where = f"{err.filename}: " if err.filename else ""
        hint = f" (the folder stays resumable with {RESUMABLE[command]})" if command in RESUMABLE else ""
        sys.stderr.write(f"{one_line(where + os_message(err))}{hint}\n")
        return 3
    except MemoryError:
        sys.stderr.write("out of memory (see the size limits in scenarios/README.md)\n")
        return 3
