"""Adaptive iterative learning control (Zhang, Tian, Yan 2022) and its flight validation.

Every command of the ``ailc`` command line is a function here, which takes typed inputs and
returns a typed, immutable result (:class:`ailc.commands.result.CommandResult`: the numbers, the
verdicts, ``summary()``, ``to_pandas()``, ``plot()``, ``save(folder)``); nothing is written unless
it is given ``out`` (a folder: refused, as ``--out``, when it holds anything but the command's own
kind of folder; or :data:`AUTO`: a fresh folder named as the command line's default, ``runs/<name>``,
``runs/<name>-2``, ... relative to the working folder, so a notebook cell run again writes a new
one) or saved; a :class:`Scenario` is read-only (``with_overrides`` makes a changed one)::

    import ailc
    s = ailc.load("paper_tuned", trials=20, overrides={"controller.c1": 25})
    r = ailc.run(s)                     # a RunResult, in memory
    r.diagnosis.bar_met, r.to_pandas()  # the verdicts, the per-trial rows
    r.save("runs/pt")                   # the run folder `ailc run` writes

The house, one folder per layer (a folder imports only folders below it; docs/DESIGN.md):
:mod:`ailc.core` (the vocabulary), :mod:`ailc.kernels` (compiled code), :mod:`ailc.plants`,
:mod:`ailc.controllers`, :mod:`ailc.scenario`, :mod:`ailc.flying` (trial, campaign, store,
result), :mod:`ailc.judging`, :mod:`ailc.reports`, :mod:`ailc.batch` (many campaigns: the job
runner, sweeps), :mod:`ailc.commands` (one package per command), :mod:`ailc.cli` (the command
line). The JSBSim plant is the ``jsbsim_bridge`` package, a plug-in that ``ailc`` never imports.

What this module offers is imported on first use (PEP 562), so that ``import ailc`` and the
command line start without numba.
"""

from __future__ import annotations

import importlib

from ailc.core.interrupt import exit_at_once_while_starting

exit_at_once_while_starting()  # (the command line only: a Ctrl-C in its imports is one line)

from ailc.core.version import __version__  # noqa: E402

#: name -> the module that defines it
_EXPORTS = {
    "load": "ailc.commands.inputs",
    "AUTO": "ailc.commands.inputs",
    "Scenario": "ailc.scenario.file",
    "CommandResult": "ailc.commands.result",
    "AILCError": "ailc.core.errors",
    "ScenarioError": "ailc.core.errors",
    "CampaignResult": "ailc.flying.results",
    "Trace": "ailc.flying.results",
    "Diagnosis": "ailc.core.findings",
    "Finding": "ailc.core.findings",
    "run": "ailc.commands.run",
    "open_run": "ailc.commands.run",
    "RunResult": "ailc.commands.run",
    "validate": "ailc.commands.validate",
    "ValidateResult": "ailc.commands.validate",
    "shipped": "ailc.commands.list",
    "ShippedResult": "ailc.commands.list",
    "identify": "ailc.commands.identify",
    "IdentifyResult": "ailc.commands.identify",
    "compare": "ailc.commands.compare",
    "CompareResult": "ailc.commands.compare",
    "baselines": "ailc.commands.baselines",
    "BaselinesResult": "ailc.commands.baselines",
    "BaselineSweepResult": "ailc.commands.baselines",
    "sweep": "ailc.commands.sweep",
    "SweepResult": "ailc.commands.sweep",
    "falsify": "ailc.commands.falsify",
    "FalsifyResult": "ailc.commands.falsify",
    "probability": "ailc.commands.probability",
    "ProbabilityResult": "ailc.commands.probability",
    "margins": "ailc.commands.margins",
    "MarginsResult": "ailc.commands.margins",
    "explain": "ailc.commands.explain",
    "ExplainResult": "ailc.commands.explain",
    "diff": "ailc.commands.diff",
    "DiffResult": "ailc.commands.diff",
    "report": "ailc.commands.report",
    "ReportResult": "ailc.commands.report",
    "trim": "ailc.commands.trim",
    "TrimResult": "ailc.commands.trim",
    "envelope": "ailc.commands.envelope",
    "EnvelopeResult": "ailc.commands.envelope",
    "init": "ailc.commands.init",
    "InitResult": "ailc.commands.init",
    "schema": "ailc.commands.schema",
    "SchemaResult": "ailc.commands.schema",
}

__all__ = [*_EXPORTS, "__version__"]


def __getattr__(name: str):
    """``ailc.NAME`` for the names of :data:`_EXPORTS`, imported on first use."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'ailc' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
