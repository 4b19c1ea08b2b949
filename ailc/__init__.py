"""Adaptive iterative learning control (Zhang, Tian, Yan 2022) and its flight validation.

The house (docs/DESIGN.md draws it):

- :mod:`ailc.plants` - the Plant contract, typed plant facts, the reduced model (eq. 2/39),
  wrappers between controller and plant; the JSBSim plant is ``jsbsim_bridge``
- :mod:`ailc.controllers` - the Controller contract and the paper's AILC (laws 21-26)
- :mod:`ailc.kernels.laws`, :mod:`ailc.controllers.rbf` - the paper's equations and its RBF networks
- :mod:`ailc.core.registry` - plants and controllers by name (entry points)
- :mod:`ailc.core.schema`, :mod:`ailc.scenario.file` - the schema toolkit and the scenario file
- :mod:`ailc.flying.trial` - the one per-sample trial loop; :mod:`ailc.flying.campaign` - the one campaign
  loop; :mod:`ailc.flying.store` - where it checkpoints; :mod:`ailc.flying.results` - the result type
- :mod:`ailc.judging.verdicts` - the one verdict engine; :mod:`ailc.reports` - the one report toolkit
- :mod:`ailc.batch.runner` - the one job runner (inline, process pool)
- :mod:`ailc.identify`, :mod:`ailc.scenario.twin`, :mod:`ailc.compare` - identification and the
  reduced-vs-JSBSim comparison; :mod:`ailc.cli` - the ``ailc`` command;
  :mod:`ailc.api` - the same from Python (``ailc.run("paper_tuned", trials=10)``)

From Python: ``ailc.load``, ``ailc.run``, ``ailc.open_run``, ``ailc.diagnose``, ``ailc.figures``,
``ailc.compare``, ``ailc.baselines``, ``ailc.sweep``, ``ailc.margins`` (:mod:`ailc.api`;
README.md, "From Python"). Four of these share their names with modules (``ailc/compare.py``,
...): ``ailc.compare`` is always the API's function (the package keeps it when the module is
imported: :class:`_Facade`), and it also reads as the module (:class:`_Command`: ``ailc.batch.sweep``,
``import ailc.batch.sweep as m`` and ``from ailc.compare import ...`` reach the modules).
"""

import functools
import importlib
import sys
import types

from ailc.core.version import __version__

#: what ``ailc.NAME`` gives from :mod:`ailc.api`, imported on first use
API = ("load", "run", "open_run", "diagnose", "figures", "compare", "baselines", "sweep", "margins", "Report")

__all__ = [*API, "__version__"]


#: the API's functions that share their names with modules of the package
MODULE_NAMES = ("compare", "baselines", "sweep", "margins")


class _Command:
    """An API function (``ailc.api.NAME``) that also reads as the module ``ailc.NAME``: called, it
    runs the command; an attribute is the module's, so ``ailc.batch.sweep`` and ``import
    ailc.batch.sweep as m`` give the module (Python's import walks ``ailc.sweep`` then ``.run``)."""

    def __init__(self, fn, module: str):
        functools.update_wrapper(self, fn)
        self._module = module

    def __call__(self, *args, **kwargs):
        return self.__wrapped__(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(importlib.import_module(self._module), name)

    def __repr__(self):
        return f"<ailc.{self.__name__}: the API's function; also the module {self._module}>"


def __getattr__(name):
    """``ailc.load``, ``ailc.run``, ... (:data:`API`, from :mod:`ailc.api`), imported on first use so
    that the command line starts without numba when it does not need it."""
    if name in API:
        from ailc import api  # deferred (start-up): `import ailc` loads no campaign machinery
        fn = getattr(api, name)
        if name in MODULE_NAMES:
            fn = _Command(fn, f"{__name__}.{name}")
            globals()[name] = fn
        return fn
    raise AttributeError(f"module 'ailc' has no attribute {name!r}")


class _Facade(types.ModuleType):
    """The package ``ailc`` itself: importing its module ``ailc.compare`` (``ailc.sweep``, ...) does
    not bind that module in place of the API's function of the same name (:data:`API`)."""

    def __setattr__(self, name, value):
        if name in API and isinstance(value, types.ModuleType):
            return                   # the module stays in sys.modules; ailc.NAME stays the API's
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Facade


def __dir__():
    """What ``dir(ailc)`` shows: the API (not yet imported) beside what the package holds."""
    return sorted(set(globals()) | set(API))
