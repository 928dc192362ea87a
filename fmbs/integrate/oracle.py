"""The source of compiled kernels run by the Python interpreter: the BDF's test oracle.

`interpreted(dispatcher)` is the kernel's ``py_func`` with its module globals copied and every
compiled function it calls (a numba dispatcher) replaced by its own interpreted version, and
every external LAPACK/BLAS function (lapack.py) by the ctypes function at the same address.
The Python interpreter then runs the very source that numba compiles, from the stepping loop
down to the LAPACK calls, with Python callables where the compiled loop takes first-class
function values. Slow (about 100 times the compiled loop): for tests.
"""

import types as pytypes

from numba import types
from numba.core.dispatcher import Dispatcher

from .lapack import as_ctypes

_GLOBALS = {}       # id(module globals) -> their interpreted copy
_FUNCTIONS = {}     # dispatcher -> its interpreted function


def _interpreted_globals(module_globals):
    copy = _GLOBALS.get(id(module_globals))
    if copy is None:
        copy = _GLOBALS[id(module_globals)] = dict(module_globals)
        for name, value in module_globals.items():
            if isinstance(value, Dispatcher):
                copy[name] = interpreted(value)
            elif isinstance(value, types.ExternalFunction):
                copy[name] = as_ctypes(value)
    return copy


def interpreted(dispatcher):
    """The interpreted version of the numba dispatcher ``dispatcher`` (see the module
    docstring)."""
    f = dispatcher.py_func
    g = _interpreted_globals(f.__globals__)
    if dispatcher not in _FUNCTIONS:  # (building `g` may have made it)
        _FUNCTIONS[dispatcher] = pytypes.FunctionType(f.__code__, g, f.__name__,
                                                      f.__defaults__, f.__closure__)
    return _FUNCTIONS[dispatcher]
