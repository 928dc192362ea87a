"""Common machinery of the force-element families.

A family holds all elements of one type as arrays (``arrays``: its group of the compiled
kernels' arrays, fmbs/compiled.py ``LAYOUT``) and evaluates them in one numba kernel
(DESIGN.md, decision 2; STYLE.md, practice 8). Every family splits an element into three
parts, each written once and shared by the residual, the tangents (fmbs/linear) and the
outputs:

- its kinematics: the relative coordinates x and their rates ẋ from the marker states
  (P: origin, A: axes R_WM, V: velocity, W: angular velocity, all world;
  ``joints/primitives.marker_states``);
- its law: the load w(x, ẋ, parameters) and its derivatives ∂w/∂x, ∂w/∂ẋ;
- the map of w to the bodies' generalised forces ``f`` (n_bodies × 6: F_W, τ_B), linear in w.

The compiled residual (``_<family>_jit``) fuses the three per element and writes the
element's channels, declared once in ``channels``; the tangent interface (``coordinates``,
``law``, ``apply``, ``input_map``) exposes them one by one on a ``MarkerStates``.
"""


from typing import NamedTuple

import numpy as np

from ..checks import real, real_array, time_value


def check_number(name, label, value, *, positive=False, nonnegative=False):
    """A finite real number (fmbs/checks.py: no str, None, bool or complex)."""
    return real(name, label, value, positive=positive, nonnegative=nonnegative)


def check_table(name, label, table):
    """A (x, y) table with strictly increasing x, ≥ 2 points, finite values."""
    if table is None:
        return None
    if isinstance(table, np.ndarray) and table.ndim == 2 and table.shape[0] == 2:
        table = tuple(table)
    if not isinstance(table, (list, tuple)) or len(table) != 2:
        raise TypeError(f"{name}: `{label}` must be a pair (x, y) of arrays, got "
                        f"{type(table).__name__}.")
    x, y = (real_array(name, f"{label}[{k}]", a) for k, a in enumerate(table))
    if x.ndim != 1 or x.shape != y.shape or x.size < 2:
        raise ValueError(f"{name}: `{label}` needs x and y of equal length ≥ 2.")
    if np.any(np.diff(x) <= 0):
        i = int(np.argmax(np.diff(x) <= 0))
        raise ValueError(f"{name}: `{label}` x values must increase strictly "
                         f"(x[{i}] = {x[i]} ≥ x[{i + 1}] = {x[i + 1]}).")
    return x, y


class TablePack:
    """Many 1-D tables concatenated: element k uses x[o[k]:o[k+1]] (empty if none)."""

    def __init__(self, tables):
        xs, ys, off = [], [], [0]
        for t in tables:
            if t is not None:
                xs.append(t[0])
                ys.append(t[1])
                off.append(off[-1] + len(t[0]))
            else:
                off.append(off[-1])
        self.x = np.concatenate(xs) if xs else np.zeros(0)
        self.y = np.concatenate(ys) if ys else np.zeros(0)
        self.offsets = np.array(off, dtype=np.int64)


def time_function_components(name, label, values):
    """Three components, each a number or a time function."""
    if isinstance(values, (list, tuple)) and len(values) == 3:
        return [time_value(name, f"{label}[{k}]", v) for k, v in enumerate(values)]
    if isinstance(values, np.ndarray) and values.shape == (3,):
        a = real_array(name, label, values)
        return [time_value(name, f"{label}[{k}]", float(v)) for k, v in enumerate(a)]
    if not isinstance(values, (list, tuple, np.ndarray)):
        raise TypeError(f"{name}: `{label}` must have 3 components (numbers or time functions), "
                        f"got {type(values).__name__} {values!r}.")
    raise ValueError(f"{name}: `{label}` must have 3 components (numbers or time functions).")


#: the energy terms of every element (``ForceFamily.energy``, fmbs/energy.py), channel
#: ``force/<element>/energies``: its elastic potential, the energy it dissipated and the
#: external work of an element whose power is not split into those two (applied loads, user
#: forces)
ENERGY_SUFFIX = "energies"
ENERGY_COMPONENTS = ("potential", "dissipated", "external")


class MarkerStates(NamedTuple):
    """What the tangent interface of the families reads at one point: the marker states P, A,
    V, W, the body of every marker for forces ``mb`` (a flexible body's markers: pseudo bodies,
    fmbs/flexible/kernels.py) with the positions r and rotations R of those bodies, the
    angular velocities w_B, w_C of the rigid bodies (fmbs/system.py), the values ``fvals`` of
    all time functions (n × 3: f, f', f''), the time t, all multipliers ``lam`` and the user
    forces' parameters of the run (system.SwitchState.user_params, writable)."""

    mb: np.ndarray
    P: np.ndarray
    A: np.ndarray
    V: np.ndarray
    W: np.ndarray
    r: np.ndarray
    R: np.ndarray
    w_B: np.ndarray
    w_C: np.ndarray
    fvals: np.ndarray
    t: float
    lam: np.ndarray
    user_params: np.ndarray


class ForceFamily:
    """Base class: subclasses set ``family``, ``arrays``, ``channels``, ``law_shape``,
    ``energy_description`` and implement ``check``, ``pack``, ``energy`` and the tangent
    interface ``coordinates``, ``law`` and ``apply``."""

    family = ""
    # the family's kernel arrays (name, dtype code, ndim), attributes of the instance set by
    # ``pack``, in the order of its compiled kernel's arguments
    arrays: tuple = ()
    # per element: (channel suffix, unit, components, description); the kernel writes them
    # in this order into its row of ``ch``
    channels: tuple = ()
    # (n_x, n_xd, n_w): sizes of the relative coordinates x, their rates ẋ and the law output w;
    # ẋ[:n_x] are the rates of x (of a rotation vector: the relative angular velocity)
    law_shape = (0, 0, 0)
    # (names of x, names of ẋ): how a user names the law coordinates (the amplitudes of a
    # describing function, fmbs/linear/describing.py)
    law_names: tuple = ((), ())
    # the components of x that are a rotation vector θ: ∂θ/∂q = J_l(θ)⁻¹ ∂ẋ/∂v for them
    # (their ẋ is the relative angular velocity), ∂x/∂q = ∂ẋ/∂v for the others
    rotation_coordinates: tuple = ()
    # what the components of ``force/<element>/energies`` (ENERGY_COMPONENTS) are for the family
    energy_description = ""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        cls.n_channels = sum(max(1, len(c[2])) for c in cls.channels)

    def __init__(self, elements, marker_id, register_time_function, joint_rows):
        self.elements = list(elements)
        self.names = [e.name for e in self.elements]
        self.n = len(self.elements)
        self.pack(marker_id, register_time_function, joint_rows)

    def kernel_arrays(self, **replace):
        """The family's arrays in the order of ``arrays``, those named in ``replace`` replaced
        (a run's user-force parameters, system.SwitchState.user_params)."""
        return tuple(replace[name] if name in replace else getattr(self, name)
                     for name, _, _ in self.arrays)

    @classmethod
    def empty_arrays(cls):
        """``kernel_arrays`` of a system without elements of this family."""
        dtypes = {"f8": np.float64, "i8": np.int64, "b1": np.bool_}
        return tuple(np.zeros((0,) * ndim, dtype=dtypes[code]) for _, code, ndim in cls.arrays)

    @staticmethod
    def check(name, params):
        raise NotImplementedError

    def pack(self, marker_id, register_time_function, joint_rows):
        raise NotImplementedError

    # ---------------------------------------------------------------- tangent interface
    def coordinates(self, st, X, Xd):
        """x (n × n_x) and ẋ (n × n_xd) of every element at the marker states ``st``."""
        raise NotImplementedError

    def law(self, st, X, Xd, W, Wx, Wxd):
        """The law output w (n × n_w) at (X, Xd) with ∂w/∂x (n × n_w × n_x) and ∂w/∂ẋ
        (n × n_w × n_xd)."""
        raise NotImplementedError

    def wrench(self, st, X, Xd, W):
        """The law output w (n × n_w) at (X, Xd) alone, where its derivatives are not needed
        (interface loads, input maps); ``law`` with scratch derivatives unless a family whose
        derivatives are dear (user functions: central differences) overrides it."""
        nx, nxd, nw = self.law_shape
        self.law(st, X, Xd, W, np.zeros((self.n, nw, nx)), np.zeros((self.n, nw, nxd)))

    def apply(self, st, W, f):
        """Add the generalised forces of the law outputs W (n × n_w) at the marker states to
        ``f`` (n_bodies × 6); linear in W."""
        raise NotImplementedError

    def input_map(self, st, X, Xd, slots):
        """∂w/∂u (n × n_w × len(slots)) at (X, Xd) of the inputs whose time functions are
        ``slots`` (fmbs.model.Model.add_input); zero for families that read no input."""
        return np.zeros((self.n, self.law_shape[2], len(slots)))

    def switched_elements(self):
        """{element index: reason} of the elements whose law output depends on a state that
        events switch (fmbs/switching.py), not on (x, ẋ) alone: no describing function is a
        quadrature of their law (fmbs/linear/describing.py). None by default."""
        return {}

    def energy(self, P, A, V, W, Om, ch, out):
        """At an output point, after ``evaluate`` wrote ``ch``: per element the elastic
        potential [J], the dissipated power [W] (the power the element absorbs less the rate
        of its potential) and the external power [W] (the power on the bodies of an element
        whose power is not split) into ``out`` (n × 3, ENERGY_COMPONENTS). Om are the
        angular velocities of the material the markers sit on (``kinematics.wrench_power``)."""
        raise NotImplementedError

    def marker_ids(self, marker_id, k):
        """System marker indices of the k-th marker of every element."""
        return np.array([marker_id(e.markers[k]) for e in self.elements], dtype=np.int64)
