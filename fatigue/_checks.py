"""Argument checks shared by the fatigue modules (bad input fails early and names the argument)."""

import numpy as np


def as_finite_array(x, name):
    """`x` as a float64 array with only finite entries, else ``ValueError`` naming `name`."""
    a = np.asarray(x, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"`{name}` must be finite (no NaN or inf).")
    return a


def as_counts(count, name="count"):
    """Cycle counts: finite and non-negative."""
    c = as_finite_array(count, name)
    if np.any(c < 0.0):
        raise ValueError(f"`{name}` must be non-negative.")
    return c


def as_nonnegative(x, name):
    """Finite, non-negative values (amplitudes, ranges)."""
    a = as_finite_array(x, name)
    if np.any(a < 0.0):
        raise ValueError(f"`{name}` must be non-negative.")
    return a


def positive_scalar(x, name, *, allow_inf=False):
    """A positive float; ``inf`` only when `allow_inf`."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"`{name}` must be a real number, got {x!r}.") from None
    if np.isnan(v) or v <= 0.0 or (np.isinf(v) and not allow_inf):
        kind = "positive" if allow_inf else "positive and finite"
        raise ValueError(f"`{name}` must be {kind}, got {x!r}.")
    return v


def same_shape(arrays, names):
    """Broadcast-free shape check: all arrays must have the shape of the first."""
    shape = arrays[0].shape
    for a, n in zip(arrays[1:], names[1:]):
        if a.shape != shape:
            raise ValueError(f"`{n}` must have the shape of `{names[0]}` {shape}, got {a.shape}.")
