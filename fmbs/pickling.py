"""Pickling a System: its user functions (numba dispatchers) by reference, module and
qualified name, so that a load in another process (a campaign worker, the durability
conditions' workers) gets the same function objects and their cached compilation."""

import importlib
import io
import pickle

from numba.core.dispatcher import Dispatcher

__all__ = ["ByReference", "dumps_by_reference", "function_owners", "import_function"]

def function_owners(system):
    """id of every user function (numba dispatcher) of ``system`` → the element using it."""
    owners = {}
    for fam in system.families:
        if fam.family == "user":
            for el in fam.elements:
                owners.setdefault(id(el.params["function"]), f"user force '{el.name}'")
                out = el.params.get("outputs")
                if out is not None:
                    owners.setdefault(id(out.function), f"user force '{el.name}' (outputs)")
    for c in system.model.constraints.values():
        owners.setdefault(id(c.function), f"user constraint '{c.name}'")
    return owners


def import_function(module, qualname):
    obj = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


class ByReference(pickle.Pickler):
    """Pickles numba dispatchers by reference (module and qualified name), so that a load
    in another process gets the same function objects (``joint_friction`` is one) and its
    cached compilation; a function that cannot be imported so is an error naming the
    element that uses it."""

    def __init__(self, file, owners):
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self.owners = owners

    def reducer_override(self, obj):
        if not isinstance(obj, Dispatcher):
            return NotImplemented
        fn = obj.py_func
        module, qualname = fn.__module__, fn.__qualname__
        try:
            found = import_function(module, qualname)
        except (ImportError, AttributeError):
            found = None
        if found is not obj:
            who = self.owners.get(id(obj), "an element")
            raise TypeError(
                f"cannot pickle the system: {who} uses the function {qualname!r} of module "
                f"{module!r}, which cannot be imported by that name (a lambda or a function "
                f"defined inside another function); define it at module level.")
        return import_function, (module, qualname)


def dumps_by_reference(obj, owners):
    """``obj`` pickled with `ByReference` (``owners``: `function_owners` of its system)."""
    buffer = io.BytesIO()
    ByReference(buffer, owners).dump(obj)
    return buffer.getvalue()
