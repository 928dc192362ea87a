"""The user-facing model: bodies, markers, joints, drivers and force elements.

A ``Model`` is a plain description built in a Python script; it holds no state. ``finalize()``
checks it and compiles it into a ``System`` of flat arrays and batched kernels (DESIGN.md,
decision 1; Drake's ``MultibodyPlant::Finalize`` is the example to follow).

Units are SI. Positions of markers are given in the body frame, whose origin need not be the
centre of mass (``com``). Initial poses are world quantities of the body frame; ``finalize``
assembles them to satisfy the joints (see assembly.py).
"""

from __future__ import annotations

import dataclasses
import difflib
from dataclasses import dataclass, field

import numpy as np

from . import timefn, warmup
from .checks import flag, real, real_array, time_value
from .joints.library import JOINT_COORDINATES, JOINT_ROWS
from .joints.primitives import FRAME_COORDINATES
from .rotations import rotation_matrix
from .system import build_system


def _vector(value, where, label):
    return real_array(where, label, value, ((3,),))


def _direction(value, where, label):
    a = _vector(value, where, label)
    if np.linalg.norm(a) < 1e-12:
        raise ValueError(f"{where}: `{label}` must be a non-zero vector, got {a}.")
    return a


def _orientation(value, where, label="orientation"):
    """A rotation matrix from a 3×3 matrix or a quaternion (w, x, y, z)."""
    a = real_array(where, label, value, ((3, 3), (4,)))
    name = f"{where} {label}"
    if a.shape == (4,):
        if np.linalg.norm(a) < 1e-12:
            raise ValueError(f"{name}: quaternion must be non-zero.")
        return rotation_matrix(a / np.linalg.norm(a))
    if np.abs(a @ a.T - np.eye(3)).max() > 1e-6 or np.linalg.det(a) < 0:
        raise ValueError(f"{name}: not a proper rotation matrix (RᵀR ≠ I or det R < 0).")
    # re-orthonormalise small round-off
    u, _, vt = np.linalg.svd(a)
    return u @ vt


@dataclass(eq=False)
class Marker:
    """A frame fixed on a body: origin ``position`` and axes ``orientation`` (R_BM) in the body
    frame."""

    name: str
    body: Body
    position: np.ndarray
    orientation: np.ndarray

    @property
    def path(self):
        return f"{self.body.name}.{self.name}"

    def __repr__(self):
        return f"Marker('{self.path}')"


@dataclass(eq=False)
class Body:
    """A rigid body. ``inertia`` is about the centre of mass in body axes (3×3 or its 3 diagonal
    entries), ``com`` the centre of mass in the body frame. Initial pose and velocity refer to the
    body frame: ``position`` of its origin and ``orientation`` R_WB in world axes, ``velocity`` of
    its origin and ``angular_velocity`` in world axes. ``spin_axis`` ('x', 'y' or 'z') marks an
    axisymmetric body (a wheelset, a rotor) whose rotation angle about that body axis is cyclic:
    it is left out of the error test, so the step size need not resolve the spin."""

    name: str
    mass: float
    inertia: np.ndarray
    com: np.ndarray
    position: np.ndarray
    orientation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    free: bool = False
    spin_axis: str | None = None
    markers: dict = field(default_factory=dict)
    model: Model | None = None

    @property
    def is_ground(self):
        return False

    @property
    def is_frame(self):
        return False

    def add_marker(self, name, position=(0.0, 0.0, 0.0), orientation=None, *, z_axis=None,
                   x_axis=None):
        """Add a marker; its axes are ``orientation`` (R_BM), or built from ``z_axis`` (and
        optionally ``x_axis``), or the body axes."""
        if not isinstance(name, str) or not name or "." in name:
            raise ValueError(f"body '{self.name}': marker name must be a non-empty string "
                             f"without '.', got {name!r}.")
        if name in self.markers:
            raise ValueError(f"body '{self.name}': duplicate marker '{name}'.")
        label = f"marker '{self.name}.{name}'"
        if orientation is not None and (z_axis is not None or x_axis is not None):
            raise ValueError(f"{label}: give `orientation` or `z_axis`/`x_axis`, not both.")
        if z_axis is not None or x_axis is not None:
            from .rotations import frame_from_axes

            z = None if z_axis is None else _direction(z_axis, label, "z_axis")
            x = None if x_axis is None else _direction(x_axis, label, "x_axis")
            try:
                A = frame_from_axes(z=z, x=x)
            except ValueError as exc:
                raise ValueError(f"{label}: {exc}") from None
        elif orientation is not None:
            A = _orientation(orientation, label)
        else:
            A = np.eye(3)
        m = Marker(name, self, _vector(position, label, "position"), A)
        self.markers[name] = m
        return m

    def marker(self, name):
        try:
            return self.markers[name]
        except KeyError:
            close = difflib.get_close_matches(name, list(self.markers), n=3)
            hint = f" Did you mean {close}?" if close else ""
            raise KeyError(f"body '{self.name}' has no marker '{name}'.{hint}") from None

    def __repr__(self):
        return f"Body('{self.name}', mass={self.mass})"


@dataclass(eq=False)
class FlexibleBody(Body):
    """A floating-frame flexible body (fmbs/flexible): a ``FlexibleBodyData`` (modes and
    inertia invariants of a reduced FE model) on a body whose frame is the FE frame. Markers
    sit on FE nodes (``add_marker(name, node=...)``) and move and rotate with the modes.
    ``invariants`` selects the order of the inertia invariants ("full", "linear",
    "constant"); ``geometric_stiffening`` needs data made with ``geometric_stiffening=True``."""

    data: object = None
    invariants: str = "full"
    geometric_stiffening: bool = False
    eta: object = None

    def add_marker(self, name, position=None, orientation=None, *, node=None, z_axis=None,
                   x_axis=None):
        """Add a marker at FE node id ``node``; axes as for rigid bodies (in FE axes)."""
        label = f"marker '{self.name}.{name}'"
        if node is None:
            raise ValueError(f"{label}: markers on flexible body '{self.name}' need `node` (an "
                             f"FE node id, e.g. one of the interface nodes "
                             f"{list(self.data.interface_node_ids)[:6]}).")
        if position is not None:
            raise ValueError(f"{label}: give `node`, not `position` (the node fixes it).")
        try:
            i = self.data.node_index(node)
        except ValueError as exc:
            raise ValueError(f"{label}: {exc}") from None
        m = super().add_marker(name, self.data.nodes[i], orientation, z_axis=z_axis,
                               x_axis=x_axis)
        m.node_index = i
        return m


class Ground(Body):
    """The inertial frame. Its markers are world frames."""

    def __init__(self, model):
        super().__init__("ground", np.inf, np.zeros((3, 3)), np.zeros(3), np.zeros(3), np.eye(3),
                         np.zeros(3), np.zeros(3), model=model)

    @property
    def is_ground(self):
        return True

    def __repr__(self):
        return "Ground()"


class MovingFrame(Body):
    """A reference frame in prescribed motion, with no unknowns: its origin at (x, y, z)(t)
    [m] in world axes and its axes R_WF = Rz(angle_z) Ry(angle_y) Rx(angle_x) [rad] (yaw,
    pitch, roll: Cardan angles, Haug 1989 §6.1), each a time function (``functions``,
    coordinate → TimeFunction or None for 0). Its markers move with it; joints and force
    elements on them act on it as on the ground, with the frame's velocity and acceleration
    in their Φ_t and γ (joints/primitives.py). ``position``, ``orientation``, ``velocity``
    and ``angular_velocity`` are its state at t = 0 (world axes), to place bodies on it."""

    def __init__(self, model, name, functions):
        c = {k: (0.0, 0.0, 0.0) if f is None else f(0.0) for k, f in functions.items()}
        psi, th, ph = c["angle_z"][0], c["angle_y"][0], c["angle_x"][0]
        Rz = np.array([[np.cos(psi), -np.sin(psi), 0.0], [np.sin(psi), np.cos(psi), 0.0],
                       [0.0, 0.0, 1.0]])
        Ry = np.array([[np.cos(th), 0.0, np.sin(th)], [0.0, 1.0, 0.0],
                       [-np.sin(th), 0.0, np.cos(th)]])
        u_y, u_x = Rz[:, 1], (Rz @ Ry)[:, 0]
        w = c["angle_z"][1] * np.array([0.0, 0.0, 1.0]) + c["angle_y"][1] * u_y + \
            c["angle_x"][1] * u_x
        R = Rz @ Ry @ np.array([[1.0, 0.0, 0.0], [0.0, np.cos(ph), -np.sin(ph)],
                                [0.0, np.sin(ph), np.cos(ph)]])
        # the pose and velocity at t = 0, as a body's initial ones (for placing bodies on it)
        super().__init__(name, np.inf, np.zeros((3, 3)), np.zeros(3),
                         np.array([c[k][0] for k in ("x", "y", "z")]), R,
                         np.array([c[k][1] for k in ("x", "y", "z")]), w, model=model)
        self.functions = functions

    @property
    def is_frame(self):
        return True

    def __repr__(self):
        return f"MovingFrame('{self.name}')"


@dataclass(eq=False)
class Joint:
    name: str
    kind: str
    marker_i: Marker
    marker_j: Marker

    @property
    def rows(self):
        return JOINT_ROWS[self.kind]


@dataclass(eq=False)
class Driver:
    """A rheonomic constraint: a joint coordinate or a marker-relative motion as f(t)."""

    name: str
    kind: str  # "angle" or "distance"
    marker_i: Marker
    marker_j: Marker
    axis: int
    function: timefn.TimeFunction


@dataclass(eq=False)
class UserConstraint:
    """A user constraint row (joints/user.py)."""

    name: str
    marker_i: object
    marker_j: object
    function: object
    params: np.ndarray
    unilateral: bool


@dataclass(eq=False)
class ForceElement:
    """A force element of one family (forces/*.py) with its parameters."""

    name: str
    family: str
    markers: tuple
    params: dict


class Model:
    """A multibody model under construction.

    Parameters
    ----------
    name : str
    gravity : 3 numbers, m/s². Required (use (0, 0, 0) for none): the global frame has z up,
        so standard gravity is (0, 0, -9.81).
    """

    def __init__(self, name, *, gravity):
        self.name = str(name)
        self.gravity = _vector(gravity, f"model '{self.name}'", "gravity")
        self.ground = Ground(self)
        self.bodies = {}
        self.frames = {}  # moving reference frames (MovingFrame)
        self.joints = {}
        self.drivers = {}
        # switched joint friction: element name -> (joint name, adds a stick constraint row)
        self.stiction = {}
        self.constraints = {}  # user constraints (joints/user.py)
        self.forces = {}
        self.inputs = {}  # name -> timefn.Input
        self._element_names = set()

    # ----------------------------------------------------------------- bodies and markers
    def add_body(self, name, *, mass, inertia, com=(0.0, 0.0, 0.0), position=(0.0, 0.0, 0.0),
                 orientation=None, velocity=(0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, 0.0),
                 free=False, spin_axis=None):
        """Add a rigid body (see ``Body``). ``free=True`` allows a body without any connection;
        ``spin_axis`` marks a cyclic spin (axisymmetric bodies only, checked by finalize)."""
        if not isinstance(name, str) or not name or "." in name or "/" in name:
            raise ValueError(f"body name must be a non-empty string without '.' or '/', "
                             f"got {name!r}.")
        if name in self.bodies or name in self.frames or name == "ground":
            raise ValueError(f"duplicate body name '{name}'.")
        label = f"body '{name}'"
        mass = real(label, "mass", mass)
        if not mass > 0:
            raise ValueError(f"{label}: mass must be positive and finite, got {mass}.")
        inertia = real_array(label, "inertia", inertia, ((3,), (3, 3)))
        if inertia.shape == (3,):
            inertia = np.diag(inertia)
        R = np.eye(3) if orientation is None else _orientation(orientation, label)
        b = Body(name, mass, inertia, _vector(com, label, "com"),
                 _vector(position, label, "position"), R,
                 _vector(velocity, label, "velocity"),
                 _vector(angular_velocity, label, "angular_velocity"), flag(label, "free", free),
                 spin_axis=spin_axis, model=self)
        if spin_axis not in (None, "x", "y", "z"):
            raise ValueError(f"{label}: `spin_axis` must be None, 'x', 'y' or 'z', got "
                             f"{spin_axis!r}.")
        self.bodies[name] = b
        return b

    def add_flexible_body(self, name, data, *, position=(0.0, 0.0, 0.0), orientation=None,
                          velocity=(0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, 0.0),
                          invariants="full", geometric_stiffening=False, free=False, eta=None):
        """Add a flexible body from a ``fmbs.flexible.FlexibleBodyData``; ``position`` and
        ``orientation`` place the FE frame in the world (see ``FlexibleBody``); ``eta``
        (n_modes,) the initial modal coordinates (default 0, e.g. a static deflection)."""
        # deferred, not a cycle: flexible.data loads fe/ and scipy.sparse.linalg (0.4-0.6 s),
        # which a rigid model never needs
        from .flexible.data import FlexibleBodyData
        from .flexible.kernels import ORDERS

        label = f"body '{name}'"
        if not isinstance(data, FlexibleBodyData):
            raise TypeError(f"{label}: `data` must be a FlexibleBodyData, got "
                            f"{type(data).__name__}.")
        flag(label, "geometric_stiffening", geometric_stiffening)
        if invariants not in ORDERS:
            raise ValueError(f"{label}: `invariants` must be one of {ORDERS}, got "
                             f"{invariants!r}.")
        if geometric_stiffening and data.geometric_stiffness is None:
            raise ValueError(f"{label}: geometric_stiffening=True needs data built with "
                             f"FlexibleBodyData.from_model(..., geometric_stiffening=True).")
        if eta is not None:
            eta = np.asarray(eta, dtype=float)
            if eta.shape != (data.n_modes,) or not np.all(np.isfinite(eta)):
                raise ValueError(f"{label}: `eta` must be {data.n_modes} finite modal "
                                 f"coordinates (one per mode of `data`), got shape "
                                 f"{eta.shape}.")
        rigid = self.add_body(name, mass=data.mass, inertia=data.inertia,
                              com=data.center_of_mass, position=position,
                              orientation=orientation, velocity=velocity,
                              angular_velocity=angular_velocity, free=free)
        b = FlexibleBody(**{f.name: getattr(rigid, f.name) for f in
                            dataclasses.fields(Body)},
                         data=data, invariants=invariants,
                         geometric_stiffening=bool(geometric_stiffening), eta=eta)
        self.bodies[name] = b
        return b

    def add_frame(self, name, *, x=None, y=None, z=None, angle_z=None, angle_y=None,
                  angle_x=None):
        """Add a reference frame in prescribed motion (see ``MovingFrame``): its origin
        (``x``, ``y``, ``z``) [m] in world axes and its axes Rz(``angle_z``) Ry(``angle_y``)
        Rx(``angle_x``) [rad], each a time function (fmbs.timefn) or a number; None is 0.
        It adds no unknowns (unlike a body on drivers): markers on it are moving ground
        markers, e.g. a track frame running along a curved track (wheelrail/track_frame.py).
        Model inputs cannot drive it (a linearization would miss the frame's motion)."""
        if not isinstance(name, str) or not name or "." in name or "/" in name:
            raise ValueError(f"frame name must be a non-empty string without '.' or '/', "
                             f"got {name!r}.")
        if name in self.bodies or name in self.frames or name == "ground":
            raise ValueError(f"duplicate body name '{name}' (frames and bodies share one "
                             f"name space).")
        label = f"frame '{name}'"
        functions = {}
        given = dict(x=x, y=y, z=z, angle_z=angle_z, angle_y=angle_y, angle_x=angle_x)
        for key in FRAME_COORDINATES:
            f = given[key]
            if isinstance(f, timefn.Input):
                raise TypeError(f"{label}: `{key}` is the model input '{f.name}'; a frame "
                                f"takes time functions only (drive a body with "
                                f"add_motion to follow an input).")
            functions[key] = None if f is None else time_value(label, key, f)
        fr = MovingFrame(self, name, functions)
        self.frames[name] = fr
        return fr

    def body(self, name):
        if name == "ground":
            return self.ground
        if name in self.frames:
            return self.frames[name]
        try:
            return self.bodies[name]
        except KeyError:
            close = difflib.get_close_matches(name, list(self.bodies), n=3)
            hint = f" Did you mean {close}?" if close else ""
            raise KeyError(f"model '{self.name}' has no body '{name}'.{hint}") from None

    def _marker(self, m, where):
        """Resolve a Marker object or a 'body.marker' path."""
        if isinstance(m, Marker):
            if m.body.model is not self:
                raise ValueError(f"{where}: marker '{m.path}' belongs to another model.")
            return m
        if isinstance(m, str):
            if "." not in m:
                raise ValueError(f"{where}: marker reference must be 'body.marker', got '{m}'.")
            bname, mname = m.split(".", 1)
            try:
                return self.body(bname).marker(mname)
            except KeyError as exc:
                raise ValueError(f"{where}: unknown marker '{m}': {exc.args[0]}") from None
        raise TypeError(f"{where}: expected a Marker or 'body.marker', got {type(m).__name__}.")

    def _new_element(self, name):
        if not isinstance(name, str) or not name or "/" in name:
            raise ValueError(f"element name must be a non-empty string without '/', got {name!r}.")
        if name in self._element_names:
            raise ValueError(f"duplicate element name '{name}' (joints, drivers and force "
                             f"elements share one name space).")
        self._element_names.add(name)

    # ----------------------------------------------------------------- joints
    def add_joint(self, kind, name, marker_i, marker_j):
        """Add a joint of ``kind`` (fixed, revolute, spherical, universal, cylindrical, prismatic,
        planar) between marker i (base) and marker j (follower); see joints/library.py."""
        if kind not in JOINT_ROWS:
            raise ValueError(f"joint '{name}': unknown kind '{kind}'; choose from "
                             f"{sorted(JOINT_ROWS)}.")
        mi = self._marker(marker_i, f"joint '{name}'")
        mj = self._marker(marker_j, f"joint '{name}'")
        if mi.body is mj.body:
            raise ValueError(f"joint '{name}': both markers are on body '{mi.body.name}'.")
        self._new_element(name)
        j = Joint(name, kind, mi, mj)
        self.joints[name] = j
        return j

    def add_fixed(self, name, marker_i, marker_j):
        return self.add_joint("fixed", name, marker_i, marker_j)

    def add_revolute(self, name, marker_i, marker_j):
        """Revolute joint about the common z-axis of the two markers."""
        return self.add_joint("revolute", name, marker_i, marker_j)

    def add_spherical(self, name, marker_i, marker_j):
        return self.add_joint("spherical", name, marker_i, marker_j)

    def add_universal(self, name, marker_i, marker_j):
        """Universal joint with cross axes z_i (on body I) and z_j (on body J), perpendicular."""
        return self.add_joint("universal", name, marker_i, marker_j)

    def add_cylindrical(self, name, marker_i, marker_j):
        return self.add_joint("cylindrical", name, marker_i, marker_j)

    def add_prismatic(self, name, marker_i, marker_j):
        """Prismatic joint sliding along the z-axis of marker i."""
        return self.add_joint("prismatic", name, marker_i, marker_j)

    def add_planar(self, name, marker_i, marker_j):
        """Marker j's origin moves in the x–y plane of marker i, with z_j parallel to z_i."""
        return self.add_joint("planar", name, marker_i, marker_j)

    def add_user_constraint(self, name, marker_i, marker_j, function, params=(), *,
                            unilateral=False):
        """One scalar constraint Φ(t, x) = 0 on marker j's coordinates x relative to marker i
        (translation and rotation vector in marker i axes, as for the bushing), from a
        ``numba.njit`` function ``function(t, x, params, out)`` that writes Φ, ∂Φ/∂x (6) and
        ∂Φ/∂t into ``out`` (8) (joints/user.py). ``unilateral=True`` makes it a contact:
        Φ is the gap [m], the constraint holds only while it pushes (multiplier λ < 0, the
        contact force −λ ≥ 0 along ∇Φ), lifts off when −λ falls to 0 and closes with a
        plastic impact when the gap closes (fmbs/switching.py)."""
        from numba.extending import is_jitted

        from .joints.user import c_callback

        ms = tuple(self._marker(m, f"constraint '{name}'") for m in (marker_i, marker_j))
        if ms[0].body is ms[1].body:
            raise ValueError(f"constraint '{name}': both markers are on body "
                             f"'{ms[0].body.name}'.")
        if not is_jitted(function):
            raise TypeError(f"constraint '{name}': `function` must be compiled with "
                            f"numba.njit (got {type(function).__name__}).")
        arr = real_array(f"constraint '{name}'", "params", params).ravel()
        flag(f"constraint '{name}'", "unilateral", unilateral)
        try:
            c_callback(function)
        except Exception as exc:
            raise TypeError(f"constraint '{name}': `function` must have the form "
                            f"f(t, x, params, out) -> None for float64 arrays (see "
                            f"fmbs.joints.user): {exc}") from exc
        self._new_element(name)
        c = UserConstraint(name, ms[0], ms[1], function, arr, bool(unilateral))
        self.constraints[name] = c
        return c

    # ----------------------------------------------------------------- drivers
    def add_joint_driver(self, name, joint, coordinate, function):
        """Prescribe a joint coordinate (``"angle"`` of a revolute or cylindrical joint, rad;
        ``"distance"`` along a prismatic or cylindrical joint, m) as a function of time."""
        if isinstance(joint, str):
            if joint not in self.joints:
                raise ValueError(f"driver '{name}': unknown joint '{joint}'.")
            joint = self.joints[joint]
        coords = JOINT_COORDINATES.get(joint.kind, {})
        if coordinate not in coords:
            raise ValueError(f"driver '{name}': a {joint.kind} joint has no coordinate "
                             f"'{coordinate}' to drive (it has {sorted(coords) or 'none'}).")
        kind, axis = coords[coordinate]
        f = time_value(f"driver '{name}'", "function", function)
        self._new_element(name)
        d = Driver(name, kind, joint.marker_i, joint.marker_j, axis, f)
        self.drivers[name] = d
        return d

    def add_motion(self, name, marker_i, marker_j, *, x=None, y=None, z=None, angle_z=None):
        """Prescribe the motion of marker j relative to marker i: its origin's coordinates along
        the axes of marker i (m) and/or the rotation angle of x_j about z_i (rad). Each given
        coordinate adds one driving constraint named ``<name>.x`` etc."""
        mi = self._marker(marker_i, f"motion '{name}'")
        mj = self._marker(marker_j, f"motion '{name}'")
        out = []
        for axis, (label, f) in enumerate((("x", x), ("y", y), ("z", z))):
            if f is not None:
                full = f"{name}.{label}"
                self._new_element(full)
                d = Driver(full, "distance", mi, mj, axis,
                           time_value(f"motion '{name}'", label, f))
                self.drivers[full] = d
                out.append(d)
        if angle_z is not None:
            full = f"{name}.angle_z"
            self._new_element(full)
            d = Driver(full, "angle", mi, mj, 2, time_value(f"motion '{name}'", "angle_z", angle_z))
            self.drivers[full] = d
            out.append(d)
        if not out:
            raise ValueError(f"motion '{name}': give at least one of x, y, z, angle_z.")
        return out

    # ----------------------------------------------------------------- force elements
    def _add_force(self, family, name, markers, params):
        ms = tuple(self._marker(m, f"{family} '{name}'") for m in markers)
        if len(ms) == 2 and ms[0].body is ms[1].body:
            raise ValueError(f"{family} '{name}': both markers are on body '{ms[0].body.name}'.")
        self._new_element(name)
        from .forces import FAMILIES

        FAMILIES[family].check(name, params)
        el = ForceElement(name, family, ms, params)
        self.forces[name] = el
        return el

    def add_spring_damper(self, name, marker_i, marker_j, *, stiffness=0.0, damping=0.0,
                          free_length, preload=0.0, force_table=None, damping_table=None):
        """Point-to-point spring–damper. Tension force along the line i→j:
        F = k (l − l0) + c l̇ + F0 + F_table(l − l0) + F_c,table(l̇) [N], with optional tables
        given as (x, F) pairs, interpolated linearly and extrapolated with the end slopes."""
        return self._add_force("spring_damper", name, (marker_i, marker_j), dict(
            stiffness=stiffness, damping=damping, free_length=free_length, preload=preload,
            force_table=force_table, damping_table=damping_table))

    def add_bushing(self, name, marker_i, marker_j, *, stiffness, damping, preload=None,
                    tables=None):
        """Frame-to-frame bushing: the wrench on body J in marker i axes is
        −(K x + D ẋ + W0 + F_tab(x)) with x = (translation of marker j in marker i axes,
        rotation vector of R_ij). ``stiffness``/``damping`` are 6×6 matrices or 6 diagonal
        values (N/m, N m/rad, N s/m, N m s/rad); see ``fmbs.forces.trailing_arm_matrix`` for
        GEARBODIES D4.2 §5.3. ``tables`` maps components ('x', 'y', 'z', 'rx', 'ry', 'rz') to
        nonlinear characteristics (x, F) added to the linear part."""
        return self._add_force("bushing", name, (marker_i, marker_j), dict(
            stiffness=stiffness, damping=damping, preload=preload, tables=tables))

    def add_bump_stop(self, name, marker_i, marker_j, *, axis, clearance, stiffness,
                      damping=0.0, two_sided=True, force_table=None):
        """Stop acting along ``axis`` ('x', 'y', 'z') of marker i when marker j's origin moves
        more than ``clearance`` [m] from marker i's origin (GEARBODIES D4.2 §5.1: 12.5 mm lateral
        secondary clearance). Contact force k·δ + c·δ̇ (never pulling), δ the penetration."""
        return self._add_force("bump_stop", name, (marker_i, marker_j), dict(
            axis=axis, clearance=clearance, stiffness=stiffness, damping=damping,
            two_sided=two_sided, force_table=force_table))

    def add_bilinear_damper(self, name, marker_i, marker_j, *, damping_low, damping_high,
                            knee_velocity, rebound=None):
        """Point-to-point damper with two slopes (GEARBODIES D4.2 Fig. 20): c_low up to the knee
        velocity, c_high beyond. ``rebound`` = (c_low, c_high, knee) for extension if it differs
        from compression."""
        return self._add_force("bilinear_damper", name, (marker_i, marker_j), dict(
            damping_low=damping_low, damping_high=damping_high, knee_velocity=knee_velocity,
            rebound=rebound))

    def add_tyre(self, name, road_marker, wheel_marker, *, radius, stiffness, damping=0.0,
                 road=0.0, profile=None, contact_length=0.0, tangential_stiffness=(0.0, 0.0),
                 tangential_damping=(0.0, 0.0)):
        """Point-contact radial tyre (fmbs/forces/tyre.py): the wheel centre ``wheel_marker``
        over the road frame ``road_marker`` (z the road normal, x the travel direction).
        Radial force k δ + c δ̇ ≥ 0 with δ = ``radius`` − (z − h) [m], k [N/m], c [N s/m];
        the road height h = ``road`` (a number, time function or input) + ``profile`` (x, h)
        [m], the profile enveloped over ``contact_length`` [m]; ``tangential_stiffness`` and
        ``tangential_damping`` (x, y) hold the contact patch of a standing tyre on a time road."""
        return self._add_force("tyre", name, (road_marker, wheel_marker), dict(
            radius=radius, stiffness=stiffness, damping=damping, road=road, profile=profile,
            contact_length=contact_length, tangential_stiffness=tangential_stiffness,
            tangential_damping=tangential_damping))

    def add_force(self, name, marker, *, force=(0.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0),
                  frame="world"):
        """Applied force [N] at the marker origin and torque [N m]; each component a number or a
        time function; ``frame`` "world" or "marker" (follows the marker's axes)."""
        return self._add_force("applied", name, (marker,), dict(force=force, torque=torque,
                                                                frame=frame))

    def add_user_force(self, name, marker_i, marker_j, function, params=(), *, joint=None,
                       outputs=None, inputs=(), describing_function=None):
        """Frame-to-frame force from a numba-compiled function
        ``function(t, x, xd, lam, params, w) -> None`` with x, xd the relative displacement and
        velocity as for the bushing, ``lam`` the multipliers of ``joint`` (its reaction; empty
        if no joint is given), ``params`` the given parameters followed by (u, u̇, ü) of each
        of ``inputs`` (inputs of the model or their names, ``add_input``), writing into ``w``
        (zeroed) the 6-vector wrench on body J in marker i axes (forces/user.py).
        ``outputs``: an optional ``fmbs.forces.user.UserOutputs``, derived channels of the
        element evaluated at the output points only. ``describing_function``: an optional
        Python callable ``(params, x, amplitude, kind) -> params``, the parameters of the
        element quasi-linearized at ``amplitude`` ("sine" or "gauss" ``kind``) about its
        coordinates x, for harmonic balance (``fmbs.linear.linearize(describing=...)``; e.g.
        wheelrail/quasilinear.py)."""
        if describing_function is not None and not callable(describing_function):
            raise TypeError(f"user force '{name}': `describing_function` must be callable, got "
                            f"{type(describing_function).__name__}.")
        if joint is not None and not isinstance(joint, (str, Joint)):
            raise TypeError(f"user force '{name}': `joint` must be a joint or its name.")
        jname = joint.name if isinstance(joint, Joint) else joint
        if isinstance(inputs, (str, timefn.Input)) or not isinstance(inputs, (tuple, list)):
            raise TypeError(f"user force '{name}': `inputs` must be a tuple of inputs or input "
                            f"names, got {type(inputs).__name__}.")
        resolved = []
        for u in inputs:
            if isinstance(u, timefn.Input):
                if self.inputs.get(u.name) is not u:
                    raise ValueError(f"user force '{name}': input '{u.name}' is not an input "
                                     f"of model '{self.name}'.")
                resolved.append(u)
            elif isinstance(u, str):
                try:
                    resolved.append(self.input(u))
                except ValueError as exc:
                    raise ValueError(f"user force '{name}': {exc}") from None
            else:
                raise TypeError(f"user force '{name}': `inputs` entries must be inputs or "
                                f"input names, got {type(u).__name__}.")
        return self._add_force("user", name, (marker_i, marker_j), dict(
            function=function, params=params, joint=jname, outputs=outputs,
            inputs=tuple(resolved), describing_function=describing_function))

    def add_joint_friction(self, name, joint, *, law="coulomb", mu_d, mu_s=None,
                           v_transition=1e-4, v_stribeck=None, viscous=0.0, radius=0.0,
                           axial_radius=0.0, preload=0.0, max_stiction_deformation=None):
        """Friction in ``joint`` from its reaction (fmbs/forces/friction.py; Arczewski & Frączek
        §2): ``law`` "coulomb", "stribeck", "simplified" (regularised stiction) or
        "coulomb_stiction", "stribeck_stiction" (stiction as a constraint that events switch
        on and off, fmbs/switching.py) or "microslip" (elastic static friction up to
        ``max_stiction_deformation`` [m], then Stribeck sliding; these three on prismatic and
        revolute joints); μ_d, μ_s, the regularising speed
        ``v_transition`` [m/s], ``v_stribeck`` [m/s], ``viscous`` [N s/m or N m s/rad],
        ``radius`` (pin or ball radius of revolute/spherical joints, friction arm of the tilting
        moments of prismatic joints) [m], ``axial_radius`` (thrust face of revolute joints,
        torque radius of cylindrical joints) [m], ``preload`` [N]. ``mu_s`` belongs to the
        laws with a static peak (not "coulomb"), ``v_stribeck`` to those with a Stribeck drop
        (not "coulomb", "coulomb_stiction"); given elsewhere they are refused. The holding
        force of a stiction constraint is the channel ``force/<name>/holding_force``."""
        from .forces.friction import CONSTRAINT_LAWS, SWITCHED_LAWS, joint_friction, pack_parameters

        if isinstance(joint, str):
            if joint not in self.joints:
                raise ValueError(f"joint friction '{name}': unknown joint '{joint}'.")
            joint = self.joints[joint]
        params = pack_parameters(name, joint.kind, law, mu_d=mu_d, mu_s=mu_s,
                                 v_transition=v_transition, v_stribeck=v_stribeck,
                                 viscous=viscous, radius=radius, axial_radius=axial_radius,
                                 preload=preload,
                                 max_stiction_deformation=max_stiction_deformation)
        element = self.add_user_force(name, joint.marker_i, joint.marker_j, joint_friction,
                                      params, joint=joint)
        if law in SWITCHED_LAWS:
            self.stiction[name] = (joint.name, law in CONSTRAINT_LAWS)
        return element

    # ----------------------------------------------------------------- inputs
    def add_input(self, name, values):
        """Add an input u(t) of the model and return it (an ``fmbs.timefn.Input``): ``values``
        a number, an fmbs.timefn function or a table (t, u) of samples (a not-a-knot cubic
        spline through them, held at the end values outside). Pass it wherever a time
        function is taken: a component of ``add_force`` (force [N], torque [N m]), the
        function of a driver or motion (rig motions: u, u̇, ü); ``System.input_names`` lists
        the inputs, and a linearization (fmbs/linear) gives the B matrix of them."""
        if not isinstance(name, str) or not name or "/" in name or "." in name:
            raise ValueError(f"input name must be a non-empty string without '/' or '.', got "
                             f"{name!r}.")
        if name in self.inputs:
            raise ValueError(f"duplicate input name '{name}'.")
        u = timefn.input_function(name, values)
        self.inputs[name] = u
        return u

    def input(self, name):
        """The input ``name`` (``add_input``)."""
        if name not in self.inputs:
            close = difflib.get_close_matches(str(name), list(self.inputs), n=3)
            hint = f" Did you mean {close}?" if close else ""
            raise ValueError(f"model '{self.name}' has no input {name!r} (inputs: "
                             f"{list(self.inputs)}).{hint}")
        return self.inputs[name]

    # ----------------------------------------------------------------- finalize
    def finalize(self, *, assemble=True, keep=(), tol=1e-10, move_tol=1e-6):
        """Check the model and compile it to a ``System``.

        ``keep`` lists bodies whose initial pose and velocity the assembly must keep exactly
        (the independent coordinates); the others are moved as little as possible to satisfy the
        joints and drivers at t = 0 to ``tol`` (relative to the model's size). Every body moved
        by more than ``move_tol`` (m for its frame origin, rad for its rotation) is listed in
        ``system.assembly_moves`` as (name, translation [m], rotation [deg]) and in an
        ``fmbs.assembly.AssemblyWarning`` (see assembly.py).
        """
        for label, x in (("tol", tol), ("move_tol", move_tol)):
            real(f"model '{self.name}' finalize", label, x, positive=True)
        warmup.start()  # on a cold kernel cache: the solver's kernels on a second core
        return build_system(self, assemble=assemble, keep=keep, tol=tol, move_tol=move_tol)
