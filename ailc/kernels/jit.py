"""The one JIT toolbox: numba's on-disk cache guarded against stale kernels, the compiled entry
point of a dispatcher, and the registries of the cached specialisations.

**The cache guard.** numba caches a compiled function on disk and checks only the file that
defines it. A kernel that compiles in code or constants from other files (the laws, the
networks, the slot numbers of a layout module, an inlined plant step) would be loaded stale
after one of those files changed. :func:`guard` drops a dispatcher's cache when a file it
compiles in is newer than the cache's index. The files are found, not listed by hand
(:func:`sources`): the dispatcher's own file, and, following the names its code reads, every
compiled function it calls (recursively), every module it reads an attribute of and the module
each constant it reads was imported from. Each kernel module guards its own functions.

**Cached specialisations.** numba cannot cache a function that takes compiled functions as
arguments, so the trial loop (:mod:`ailc.kernels.loop`) and a disturbed step
(:mod:`ailc.kernels.disturbed`) around a given plant and controller are cached only as
module-level functions that name those kernels as globals. Each package declares its own in
one module (``ailc.kernels.fastpaths``, ``jsbsim_bridge.fastpaths``), imported by the plant whose step
they specialise when it hands out its kernel, and registers them here: :func:`register_loop`
(found by :func:`cached_loop`), :func:`register_step` (found by :func:`cached_step`).

**Saying when numba compiles.** numba raises its ``numba:compile`` event only when it compiles a
function, never when it loads one from its cache; a listener on it (:class:`_Compiling`) says so
(:func:`ailc.core.progress.phase`) before the wait, and how long the wait took after it. A trial loop
is said with its usual cost (:func:`describe`; :func:`register_loop` describes the loops it
registers), any other kernel once per process.
"""

from __future__ import annotations

import ast
import functools
import inspect
import os
import sys
import time
import warnings
from pathlib import Path
from types import CodeType, ModuleType
from typing import Any, TypeGuard

import numba as nb
import numba.core.event

from ailc.core.progress import phase

__all__ = [
    "is_compiled",
    "entry_point",
    "sources",
    "guard",
    "register_loop",
    "cached_loop",
    "register_step",
    "cached_step",
    "describe",
    "LOOP_COMPILE_S",
    "LOOP_OPTIONS",
]

#: the folders whose files count as the project's (a kernel's sources are looked for there)
_ROOTS = {str(Path(__file__).resolve().parents[2])}


def is_compiled(f) -> bool:
    """True for a numba dispatcher (a compiled function)."""
    return isinstance(f, nb.core.dispatcher.Dispatcher)


def entry_point(dispatcher, *args):
    """The compiled entry point of ``dispatcher`` for ``args`` (compiling it if need be): the
    same machine code, called without the dispatcher's type matching (~0.3 us a call)."""
    sig = tuple(nb.typeof(a) for a in args)
    dispatcher.compile(sig)
    return dispatcher.overloads[sig].entry_point


# --- the cache guard ------------------------------------------------------------------------------


def _project_file(path: str | None) -> TypeGuard[str]:
    if not path:
        return False
    return any(os.path.abspath(path).startswith(root + os.sep) for root in _ROOTS)


def _names(code: CodeType) -> set[str]:
    """Every global or attribute name ``code`` (and the code nested in it) reads."""
    out = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, CodeType):
            out |= _names(c)
    return out


@functools.lru_cache(maxsize=None)
def _imported_from(path: str, module: str) -> dict[str, str]:
    """Names the module file ``path`` (module ``module``) binds by ``from X import name``: name -> X."""
    package = module if path.endswith("__init__.py") else module.rpartition(".")[0]
    out = {}
    for node in ast.walk(ast.parse(Path(path).read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
            source = ".".join(base + ([node.module] if node.module else []))
            out.update({a.asname or a.name: source for a in node.names})
    return out


def _module_file(name: str) -> str | None:
    m = sys.modules.get(name)
    return getattr(m, "__file__", None) if m is not None else None


def _collect(func, files: set[str], seen: set[int]) -> None:
    """Add the project files ``func`` (a Python function) compiles in to ``files``."""
    if id(func) in seen or not _project_file(func.__code__.co_filename):
        return
    seen.add(id(func))
    files.add(os.path.abspath(func.__code__.co_filename))
    g = func.__globals__
    imported = _imported_from(func.__code__.co_filename, g.get("__name__", ""))
    names = _names(func.__code__)
    for name in names:
        if name not in g:
            continue
        v = g[name]
        if is_compiled(v) or inspect.isfunction(v):
            _collect(v.py_func if is_compiled(v) else v, files, seen)
        elif isinstance(v, ModuleType):
            if _project_file(path := getattr(v, "__file__", None)):
                files.add(os.path.abspath(path))
                for attr in names:
                    w: Any = getattr(v, attr, None)  # (any attribute of the module)
                    if is_compiled(w) or inspect.isfunction(w):
                        _collect(w.py_func if is_compiled(w) else w, files, seen)
        elif name in imported and _project_file(path := _module_file(imported[name])):
            files.add(os.path.abspath(path))  # a constant compiled in


def sources(dispatcher) -> list[str]:
    """The project files whose code or constants ``dispatcher`` compiles in (module docstring)."""
    files: set[str] = set()
    _collect(dispatcher.py_func, files, set())
    return sorted(files)


def _index_path(dispatcher) -> str | None:
    """Where numba keeps ``dispatcher``'s cache index (numba's own attribute; None if it moved)."""
    try:
        return dispatcher._cache._cache_file._index_path
    except AttributeError:
        return None


def guard(*dispatchers) -> None:
    """Drop each dispatcher's numba cache when one of its :func:`sources` is newer than the cache's
    index. Where numba keeps its index elsewhere than this guard knows (a numba version with
    other internals), the dispatcher's cache is switched off instead, with a warning: it is then
    compiled in every process, never loaded stale (tests/kernels/test_fastpaths.py checks that this
    numba has the index where the guard looks)."""
    for d in dispatchers:
        index = _index_path(d)
        if index is None:
            warnings.warn(
                f"ailc: numba's cache index is not where ailc.kernels.jit looks for it; "
                f"{d.__name__} is "
                "compiled in every process instead of loaded from numba's cache",
                stacklevel=2,
            )
            d._cache = nb.core.caching.NullCache()
            continue
        if os.path.exists(index) and os.path.getmtime(index) < max(os.path.getmtime(f) for f in sources(d)):
            d._cache.flush()


# --- the registries of cached specialisations -----------------------------------------------------

#: numba's options for a cached trial loop (``nb.njit(**LOOP_OPTIONS)``): cached, and compiled
#: without numba's reference counting. A loop allocates nothing; the counting of every array a
#: kernel takes out of its records (an atomic increment and decrement each, tens per sample) was
#: the largest cost of a reduced-model sample (benchmarks/throughput.py: 2.2x its floor counted,
#: 1.2x not). A kernel that allocates cannot be compiled into such a loop.
LOOP_OPTIONS: dict[str, Any] = {"cache": True, "_nrt": False}

_LOOPS: dict = {}
_STEPS: dict = {}


def register_loop(plant_step, ctl_step, loop, *, compile_s: float | None = None) -> None:
    """Fly trials of the kernel steps ``plant_step`` and ``ctl_step`` with ``loop``, a cached
    specialisation of :func:`ailc.kernels.loop.fly_trial` for them (called as ``loop(ph, pp, ch,
    cp, readings, x, yr, yr_dot, dt, max_abs_u, trace, telem)``, the arguments of fly_trial
    after ``io``); compiling it usually takes ``compile_s`` (default :data:`LOOP_COMPILE_S`)."""
    _LOOPS[(plant_step, ctl_step)] = loop
    describe(loop, loop_name(plant_step, ctl_step), LOOP_COMPILE_S if compile_s is None else compile_s)


def cached_loop(plant_step, ctl_step):
    """The registered trial loop of these kernel steps, or None."""
    return _LOOPS.get((plant_step, ctl_step))


def register_step(wrapper: str, inner_step, step) -> None:
    """Use ``step``, a cached specialisation of the wrapper ``wrapper``'s step (e.g. "disturbed":
    :func:`ailc.kernels.disturbed.compose`) around the compiled ``inner_step``."""
    _STEPS[(wrapper, inner_step)] = step


def cached_step(wrapper: str, inner_step):
    """The registered step of ``wrapper`` around ``inner_step``, or None."""
    return _STEPS.get((wrapper, inner_step))


# --- saying when numba compiles -------------------------------------------------------------------

#: seconds compiling a trial loop (its kernels called, not inlined) usually takes on 2 cores, once
#: (measured: the JSBSim and the disturbed loops, 2026-12)
LOOP_COMPILE_S = 10.0
_DESCRIBED: dict = {}


def loop_name(plant_step, ctl_step) -> str:
    """How a trial loop of these kernel steps is named in a phase line."""
    return f"the trial loop of {_name(plant_step)} with {_name(ctl_step)}"


def _name(f) -> str:
    return getattr(f, "__name__", type(f).__name__)


def describe(dispatcher, what: str, seconds: float) -> None:
    """Name ``dispatcher`` ``what`` in the line said when numba compiles it, which usually takes
    ``seconds``; said with "once, then cached" for a dispatcher numba caches, "in every process"
    otherwise."""
    _DESCRIBED[dispatcher] = (what, seconds)


class _Compiling(numba.core.event.Listener):
    """Says when numba compiles a project kernel (module docstring): the outermost compilation
    only (a kernel compiles the ones it calls within its own); a described one with its usual
    cost, the others once per process; after a compilation of 2 s or more, how long it took."""

    def __init__(self):
        self.depth, self.t0, self.what, self.said = 0, 0.0, None, False

    def on_start(self, event):
        self.depth += 1
        d = event.data.get("dispatcher") if isinstance(event.data, dict) else None
        code = getattr(getattr(d, "py_func", None), "__code__", None)
        if self.depth != 1 or code is None or not _project_file(code.co_filename):
            return
        self.t0 = time.perf_counter()
        found = _DESCRIBED.get(d)
        cached = not isinstance(getattr(d, "_cache", None), nb.core.caching.NullCache)
        once = "once after an install or an update of ailc"
        if found is not None:
            self.what = found[0]
            how = (
                f"{once}, usually about {found[1]:.0f} s"
                if cached
                else f"in every process (not cached), usually about {found[1]:.0f} s"
            )
            phase(
                f"compiling {self.what} (numba; {how}"
                + ("; later runs load it from numba's cache)" if cached else ")"),
                workers=True,
            )
        else:
            self.what = "the kernels"
            if not self.said:
                phase(
                    f"compiling the kernels (numba; {once}; later runs load them from numba's cache)",
                    workers=True,
                )
        self.said = True

    def on_end(self, event):
        self.depth -= 1
        if self.depth == 0 and self.what is not None:
            took = time.perf_counter() - self.t0
            if took >= 2.0:
                phase(f"compiled {self.what} in {took:.0f} s", workers=True)
            self.what = None


_LISTENER = _Compiling()
numba.core.event.register("numba:compile", _LISTENER)
