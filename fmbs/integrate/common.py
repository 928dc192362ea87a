"""Helpers of the BDF: argument checks, norms, the first step.

The checks raise ``ValueError`` naming the offending argument, in the way of
``scipy.integrate._ivp.common`` (STYLE practice 12).
"""

import numbers

import numpy as np

EPS = np.finfo(float).eps

#: Fraction of the integration interval used as first-step guess (IDA uses 0.001).
FIRST_STEP_FRACTION = 1e-3
#: The first step keeps ``h * ||yp0||_w`` at or below this value (IDA uses 0.5).
FIRST_STEP_MAX_CHANGE = 0.5
#: Relative size of the second, smaller finite-difference increment (see bdf.fd_matrix).
FD_MAX_REL_INCREMENT = 0.01


def rms_norm(x):
    """Root-mean-square norm of a 1-D array."""
    return float(np.sqrt(np.dot(x, x) / x.size))


def weighted_rms_norm(v, w, n_active=None):
    """Weighted RMS norm ``sqrt(sum((v * w)**2) / n_active)``.

    Parameters
    ----------
    v : ndarray, shape (n,)
        Vector to measure.
    w : ndarray, shape (n,)
        Weights, usually ``1 / (atol + rtol * |y|)``; a zero weight excludes a component.
    n_active : int, optional
        Number of components the mean is taken over. Defaults to ``n``.
    """
    x = v * w
    return float(np.sqrt(np.dot(x, x) / (x.size if n_active is None else n_active)))


def component_label(i, names):
    """Human-readable label of component ``i`` for messages."""
    return f"{i}" if names is None else f"'{names[i]}'"


def nonfinite_kind(value):
    """'NaN', 'inf' or '-inf' for a non-finite float."""
    if np.isnan(value):
        return "NaN"
    return "inf" if value > 0 else "-inf"


def select_initial_step(t0, t_bound, yp0, weights, max_step):
    """First step size of a DAE integration, in the way of IDA.

    With only ``y0`` and ``yp0`` available (no second derivative can be formed
    without solving the DAE), the guess is a fixed fraction of the interval,
    reduced so that the predicted change ``h * yp0`` stays below half the
    error tolerance-scaled unit.

    Parameters
    ----------
    t0, t_bound : float
        Integration interval.
    yp0 : ndarray, shape (n,)
        Initial derivative.
    weights : ndarray, shape (n,)
        Error weights ``1 / (atol + rtol * |y0|)`` (times any error scale).
    max_step : float
        Upper bound of the step size.

    Returns
    -------
    h : float
        Positive first step.

    References
    ----------
    .. [1] A. C. Hindmarsh et al., "SUNDIALS: Suite of nonlinear and
           differential/algebraic equation solvers", ACM TOMS 31 (2005),
           IDA initial step selection.
    """
    interval = abs(t_bound - t0)
    h = FIRST_STEP_FRACTION * interval
    yp_norm = weighted_rms_norm(yp0, weights)
    if yp_norm * h > FIRST_STEP_MAX_CHANGE:
        h = FIRST_STEP_MAX_CHANGE / yp_norm
    h = min(h, max_step, interval)
    return max(h, 100 * EPS * max(abs(t0), abs(t_bound)), np.finfo(float).tiny)


# --------------------------------------------------------------------------- checks


def validate_state(y, name, n=None):
    """Convert ``y0``/``yp0`` to a finite float 1-D array, naming the argument on error."""
    try:
        arr = np.array(y, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"`{name}` must be a 1-dimensional array of real numbers.") from exc
    if arr.ndim != 1:
        raise ValueError(f"`{name}` must be 1-dimensional, got shape {arr.shape}.")
    if n is not None and arr.shape != (n,):
        raise ValueError(f"`{name}` must have shape ({n},) like `y0`, got {arr.shape}.")
    if arr.size == 0:
        raise ValueError(f"`{name}` must not be empty.")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"`{name}` has a non-finite entry at index {bad[0]} "
                         f"({arr[bad[0]]}).")
    return arr


def validate_time(t, name):
    """A finite real time value."""
    if not isinstance(t, numbers.Real) or not np.isfinite(t):
        raise ValueError(f"`{name}` must be a finite real number, got {t!r}.")
    return float(t)


def validate_t_span(t_span):
    """``(t0, t_bound)`` with ``t_bound > t0``; returns two floats."""
    try:
        t0, t1 = t_span
    except (TypeError, ValueError) as exc:
        raise ValueError("`t_span` must be a pair (t0, t_end).") from exc
    t0 = validate_time(t0, "t_span[0]")
    t1 = validate_time(t1, "t_span[1]")
    if not t1 > t0:
        raise ValueError(f"`t_span` must be increasing (t_end > t0), got ({t0}, {t1}).")
    return t0, t1


def validate_tol(rtol, atol, n):
    """Check ``rtol`` (positive scalar) and ``atol`` (positive scalar or shape (n,))."""
    if not isinstance(rtol, numbers.Real) or not np.isfinite(rtol) or rtol <= 0:
        raise ValueError(f"`rtol` must be a positive finite real number, got {rtol!r}.")
    if rtol < 100 * EPS:
        raise ValueError(f"`rtol` must be at least 100 * eps = {100 * EPS:.3g}, got {rtol!r}.")
    atol_arr = np.asarray(atol, dtype=float)
    if atol_arr.ndim > 1 or (atol_arr.ndim == 1 and atol_arr.shape != (n,)):
        raise ValueError(f"`atol` must be a scalar or have shape ({n},), got {atol_arr.shape}.")
    if not np.all(np.isfinite(atol_arr)) or np.any(atol_arr <= 0):
        # A zero atol makes the weight of a zero component infinite; exclude a
        # component from the error test with `error_scale` instead.
        raise ValueError("`atol` must be finite and positive.")
    return float(rtol), (float(atol_arr) if atol_arr.ndim == 0 else atol_arr.copy())


def validate_positive(value, name, allow_inf=False):
    """A positive real number (``inf`` allowed when ``allow_inf``)."""
    if not isinstance(value, numbers.Real) or np.isnan(value) or value <= 0:
        raise ValueError(f"`{name}` must be a positive real number, got {value!r}.")
    if not allow_inf and not np.isfinite(value):
        raise ValueError(f"`{name}` must be finite, got {value!r}.")
    return float(value)


def validate_first_step(first_step, t0, t_bound):
    """``first_step`` in ``(0, t_bound - t0]``."""
    first_step = validate_positive(first_step, "first_step")
    if first_step > abs(t_bound - t0):
        raise ValueError("`first_step` exceeds the integration interval.")
    return first_step


def validate_int(value, name, low, high=None):
    """An integer in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"`{name}` must be an integer, got {value!r}.")
    if value < low or (high is not None and value > high):
        rng = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"`{name}` must be {rng}, got {value}.")
    return int(value)


def validate_error_scale(error_scale, n):
    """Per-component error multipliers (>= 0, at least one > 0); None means ones."""
    if error_scale is None:
        return None
    arr = np.array(error_scale, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"`error_scale` must have shape ({n},), got {arr.shape}.")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError("`error_scale` must be finite and non-negative.")
    if not np.any(arr > 0):
        raise ValueError("`error_scale` excludes every component from the error test.")
    return arr


def validate_index2(index2, n):
    """Boolean mask of index-2 components; None means no such component."""
    if index2 is None:
        return None
    arr = np.asarray(index2)
    if arr.shape != (n,) or arr.dtype != bool:
        raise ValueError(f"`index2` must be a boolean array of shape ({n},).")
    return arr.copy() if arr.any() else None


def validate_component_names(names, n):
    """Sequence of ``n`` names, converted to a tuple of str."""
    if names is None:
        return None
    if isinstance(names, str):
        raise ValueError("`component_names` must be a sequence of strings, not one string.")
    names = tuple(str(s) for s in names)
    if len(names) != n:
        raise ValueError(f"`component_names` must have {n} entries, got {len(names)}.")
    return names


def validate_callable(f, name, allow_none=False):
    """``f`` is callable (or None when allowed)."""
    if f is None and allow_none:
        return None
    if not callable(f):
        raise ValueError(f"`{name}` must be callable, got {type(f).__name__}.")
    return f
