"""JSBSim's own C++ entry points, called from compiled code: ``FGFDMExec::Run()`` and the
double value of a property node, without a Python call per step.

The jsbsim wheel's extension module (``jsbsim/_jsbsim.so``) exports JSBSim's C++ symbols.
This module makes them callable from numba (:data:`run`, :data:`get_double`,
:data:`set_double`, declared as external functions by their mangled names, so that the code
that calls them can be cached: the names are resolved in each process, the addresses are
not compiled in) and reads the C++ object behind a Python ``FGFDMExec`` or
``FGPropertyNode`` (:func:`fdm_pointer`, :func:`node_pointer`).

The C++ pointer is a field of the Cython object (jsbsim's ``python/jsbsim.pyx.in``:
``FGJSBBase.baseptr``, the same object as ``FGFDMExec.thisptr``, after the object header;
``FGPropertyNode.thisptr`` after the header and Cython's method table). Every pointer is
checked before it is used: the C++ object it points to must begin with the virtual table of
its class (``JSBSim::FGFDMExec``, ``SGPropertyNode``), which the same library exports. When a
check fails (another jsbsim build, another layout), :func:`fdm_pointer`/:func:`node_pointer`
return 0 and the bridge flies its Python I/O path instead
(:func:`jsbsim_bridge.kernel.make_kernel`).

The compiled caller must hold the GIL (numba's default): JSBSim's log messages call back into
Python. A C++ exception thrown by ``Run()`` cannot cross compiled code: JSBSim throws from
``Run()`` only for a model it cannot fly at all (an unknown axis system or integrator), which
the trim before every trial, run through the Python API, reports first.
"""

from __future__ import annotations

import ctypes
import functools

import jsbsim
import llvmlite.binding as llvm
from jsbsim import _jsbsim  # type: ignore[attr-defined]  # (jsbsim's stubs omit its C module)
from numba import types

__all__ = ["run", "get_double", "set_double", "fdm_pointer", "node_pointer"]

_LIBRARY = _jsbsim.__file__
try:
    llvm.load_library_permanently(_LIBRARY)  # the external functions below resolve in it
    _LOADED = True
except RuntimeError:  # (then no pointer is handed out: the Python I/O path)
    _LOADED = False

#: ``bool JSBSim::FGFDMExec::Run()``: one time step; 0 when the simulation has terminated
run = types.ExternalFunction("_ZN6JSBSim9FGFDMExec3RunEv", types.uint8(types.intp))
#: ``double SGPropertyNode::getDoubleValue() const``
get_double = types.ExternalFunction("_ZNK14SGPropertyNode14getDoubleValueEv", types.float64(types.intp))
#: ``bool SGPropertyNode::setDoubleValue(double)``
set_double = types.ExternalFunction(
    "_ZN14SGPropertyNode14setDoubleValueEd", types.uint8(types.intp, types.float64)
)

_HEADER = 16  # bytes of a PyObject header (reference count, type) on 64-bit CPython
_FDM_OFFSET = _HEADER  # FGJSBBase.baseptr
_NODE_OFFSET = _HEADER + 8  # FGPropertyNode.thisptr (after Cython's vtab pointer)


@functools.lru_cache(maxsize=None)
def _vtable(symbol: str) -> int:
    """The address objects of a class store at their start: its vtable symbol + 2 words (Itanium ABI);
    0 when the library does not export it."""
    try:
        return ctypes.addressof(ctypes.c_char.in_dll(ctypes.CDLL(_LIBRARY), symbol)) + 16
    except (OSError, ValueError):
        return 0


def _field(obj, offset: int, vtable: int) -> int:
    """The pointer ``offset`` bytes into the Python object ``obj`` when it points to a C++ object
    whose vtable is ``vtable``, else 0."""
    if not _LOADED or vtable == 0 or ctypes.sizeof(ctypes.c_void_p) != 8:
        return 0
    if type(obj).__basicsize__ < offset + 8:
        return 0
    pointer = ctypes.c_void_p.from_address(id(obj) + offset).value
    if not pointer or pointer % 8:
        return 0
    return pointer if ctypes.c_void_p.from_address(pointer).value == vtable else 0


def fdm_pointer(fdm: jsbsim.FGFDMExec) -> int:
    """The ``JSBSim::FGFDMExec*`` behind ``fdm``, or 0 when it cannot be found safely."""
    return _field(fdm, _FDM_OFFSET, _vtable("_ZTVN6JSBSim9FGFDMExecE"))


def node_pointer(node: jsbsim.FGPropertyNode) -> int:
    """The ``SGPropertyNode*`` behind ``node``, or 0 when it cannot be found safely. The node stays
    alive as long as its FDM does (the property tree owns it)."""
    return _field(node, _NODE_OFFSET, _vtable("_ZTV14SGPropertyNode"))
