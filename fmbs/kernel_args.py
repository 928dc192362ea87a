"""The arrays of the compiled kernels behind one handle of a fixed type.

The fused residual, Jacobian, projection and event kernels (compiled.py) read about 130 arrays
of a System. Passed as a tuple, those arrays make every compiled function that takes them
cost about 4 s of compilation (each array is seven or more machine arguments, and Python
calls unbox every one of them), and the tuple's type, which keys numba's caches, would differ
between models. Here the arrays are declared once, in groups (`Layout`), as a nested tuple
type that is the same for every model; `pack` writes that tuple's native representation (data
pointer, shape and strides of each array, no reference counts) into one int64 array, the
handle, which keeps the arrays alive. Compiled code reads group ``k`` with `group(handle, k)`:
one load, no copy, writes go to the System's own arrays. A group is a named tuple (one class
per group, `Layout.records`), so kernels read ``model.keep_rows``, not ``model[12]``.

Only C-contiguous arrays of the declared dtype and dimension are packed; a scratch array
that is written by the kernels is never copied (a copy would not be seen by Python).
"""

import collections
import ctypes

import numpy as np
from numba import types
from numba.core.registry import cpu_target
from numba.extending import intrinsic

_DTYPES = {"f8": (np.float64, types.float64), "i8": (np.int64, types.int64),
           "b1": (np.bool_, types.boolean)}


def _class_name(gname):
    return "".join(part.title() for part in gname.split("_")) + "Arrays"


class Layout:
    """Groups of named arrays, each ``(name, dtype code, ndim)``; its numba type is the tuple
    of named tuples of C-contiguous arrays in that order.

    ``module`` is the module that defines the layout: each group's named-tuple class (in
    `records`, named after the group: "spring_damper" → ``SpringDamperArrays``) must be
    bound there under its name, so that numba's disk cache can refer to it.
    """

    def __init__(self, groups, module):
        self.groups = tuple((gname, tuple(fields)) for gname, fields in groups)
        self.index = {gname: k for k, (gname, _) in enumerate(self.groups)}
        self.records = {}
        for gname, fields in self.groups:
            cls = collections.namedtuple(_class_name(gname), [name for name, _, _ in fields],
                                         module=module)
            self.records[cls.__name__] = cls
        self.numba_type = types.Tuple([
            types.NamedTuple([types.Array(_DTYPES[code][1], ndim, "C")
                              for _, code, ndim in fields], cls)
            for (_, fields), cls in zip(self.groups, self.records.values())])
        # meminfo, parent, nitems, itemsize, data, shape, strides (numba's ArrayModel)
        self.n_words = sum(5 + 2 * ndim for _, fields in self.groups for _, _, ndim in fields)

    def native_words(self):
        """Size of the native struct in 8-byte words, as numba lays it out."""
        context = cpu_target.target_context
        return context.get_abi_sizeof(context.get_value_type(self.numba_type)) // 8


def pack(layout, values, keep=()):
    """Pack ``values`` (group name → tuple of arrays in the layout's order) into a handle: an
    int64 array holding the native struct, whose buffer keeps the packed arrays alive (and the
    objects in ``keep``, such as C callbacks whose addresses are packed).

    Raises TypeError naming the group and array when one is missing, is not an ndarray, or has
    another dtype, dimension or memory order than the layout declares.
    """
    buffer = (ctypes.c_int64 * layout.n_words)()
    words = np.frombuffer(buffer, dtype=np.int64)
    kept = []
    w = 0
    for gname, fields in layout.groups:
        group = values.get(gname)
        if group is None or len(group) != len(fields):
            n = None if group is None else len(group)
            raise TypeError(f"kernel arrays: group {gname!r} needs {len(fields)} arrays, got "
                            f"{n}.")
        for (name, code, ndim), a in zip(fields, group):
            dtype = _DTYPES[code][0]
            if (not isinstance(a, np.ndarray) or a.dtype != dtype or a.ndim != ndim
                    or not a.flags.c_contiguous):
                got = (f"{a.dtype} {a.ndim}-D, C-contiguous={a.flags.c_contiguous}"
                       if isinstance(a, np.ndarray) else type(a).__name__)
                raise TypeError(f"kernel arrays: {gname}.{name} must be a C-contiguous "
                                f"{np.dtype(dtype)} array of dimension {ndim}, got {got}.")
            strides = [a.itemsize * int(np.prod(a.shape[k + 1:], dtype=np.int64))
                       for k in range(ndim)]
            words[w:w + 5 + 2 * ndim] = (0, 0, a.size, a.itemsize, a.ctypes.data, *a.shape,
                                         *strides)
            w += 5 + 2 * ndim
            kept.append(a)
    buffer.arrays = kept  # the handle's buffer keeps what it points to alive
    buffer.objects = tuple(keep)
    return words


def group_loader(layout):
    """The intrinsic ``group(handle, k)`` of ``layout``: group ``k`` (a compile-time integer)
    as the named tuple of arrays declared for it."""
    struct_type = layout.numba_type

    @intrinsic
    def group(typingctx, handle, k):
        if not isinstance(k, types.IntegerLiteral):
            return None  # numba retries with the literal value
        index = k.literal_value
        result = struct_type.types[index]

        def codegen(context, builder, signature, args):
            arr = context.make_array(signature.args[0])(context, builder, args[0])
            ptr = builder.bitcast(arr.data, context.get_value_type(struct_type).as_pointer())
            zero = context.get_constant(types.int32, 0)
            value = builder.load(builder.gep(ptr, [zero,
                                                   context.get_constant(types.int32, index)]))
            # the arrays have no meminfo (references are no-ops); the increment pairs with the
            # decrement numba emits when the value dies, so its pruning removes both
            context.nrt.incref(builder, result, value)
            return value

        return result(handle, k), codegen

    return group
