"""Type and value checks of the physical arguments of the model-building methods.

A physical parameter is a real number (Python int or float, numpy integer or floating) or an
array of them. A string ("500"), None, a bool, a complex number or any other object is a
``TypeError`` naming the element and the argument, even where ``float()`` would convert it; NaN,
±inf and values out of range are a ``ValueError``. Nothing is converted silently.
"""

import difflib
import numbers
import tomllib
from pathlib import Path

import numpy as np


def _describe(value):
    if isinstance(value, (bool, np.bool_)):
        return f"the bool {value!r}"
    if value is None:
        return "None"
    return f"{type(value).__name__} {value!r}"


def _is_real_scalar(x):
    return (isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))) or (
        isinstance(x, np.generic) and x.dtype.kind in "iuf")


def _check_leaves(where, label, value):
    """Every scalar of a (nested) list/tuple/array must be a real number (no bool)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "iuf":
            raise TypeError(f"{where}: `{label}` must hold real numbers, got an array of "
                            f"dtype {value.dtype}.")
        return
    if isinstance(value, (list, tuple)):
        for v in value:
            _check_leaves(where, label, v)
        return
    if not _is_real_scalar(value):
        raise TypeError(f"{where}: `{label}` must hold real numbers, got {_describe(value)}.")


def real(where, label, value, *, positive=False, nonnegative=False):
    """``value`` as a float: a finite real number, optionally > 0 or ≥ 0."""
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if not _is_real_scalar(value):
        raise TypeError(f"{where}: `{label}` must be a real number, got {_describe(value)}.")
    x = float(value)
    if not np.isfinite(x):
        raise ValueError(f"{where}: `{label}` must be finite, got {x}.")
    if positive and not x > 0:
        raise ValueError(f"{where}: `{label}` must be > 0, got {x}.")
    if nonnegative and x < 0:
        raise ValueError(f"{where}: `{label}` must be ≥ 0, got {x}.")
    return x


def real_array(where, label, value, shapes=None):
    """``value`` as a float array of finite real numbers with a shape among ``shapes``."""
    if value is None or isinstance(value, (str, bytes)) or not (
            isinstance(value, (list, tuple, np.ndarray)) or _is_real_scalar(value)):
        raise TypeError(f"{where}: `{label}` must be real numbers, got {_describe(value)}.")
    _check_leaves(where, label, value)
    try:
        a = np.asarray(value, dtype=float)
    except ValueError:
        raise ValueError(f"{where}: `{label}` is a ragged sequence, not an array.") from None
    if shapes is not None and a.shape not in shapes:
        want = " or ".join(f"{s[0]} values" if len(s) == 1 else "×".join(map(str, s))
                           for s in shapes)
        raise ValueError(f"{where}: `{label}` must be {want}, got shape {a.shape}.")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{where}: `{label}` must be finite, got {a}.")
    return a


def flag(where, label, value):
    """A bool switch (True/False); 1, "yes" etc. are refused."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{where}: `{label}` must be True or False, got {_describe(value)}.")
    return bool(value)


def time_value(where, label, value):
    """A TimeFunction (fmbs.timefn) or a finite real number (a constant)."""
    from .timefn import TimeFunction, constant

    if isinstance(value, TimeFunction):
        return value
    if not _is_real_scalar(value):
        raise TypeError(f"{where}: `{label}` must be a real number or an fmbs.timefn function "
                        f"(polynomial, ramp, harmonic, smooth_step, tabulated), got "
                        f"{_describe(value)}.")
    return constant(real(where, label, value))


def did_you_mean(name, choices):
    """" (did you mean 'x'?)" with the closest of ``choices`` to ``name``, or "" (difflib)."""
    close = difflib.get_close_matches(str(name), list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def read_toml(path, what, error=ValueError):
    """The dict of the TOML file ``path``; ``error`` names the file when it is missing
    (``what``: what the file is, "campaign file") or not valid TOML."""
    path = Path(path)
    if not path.is_file():
        raise error(f"{what} '{path}' not found.")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None
