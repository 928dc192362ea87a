"""The output channels of the wheelset contact element: wheel loads Q, lateral forces Y, Y/Q,
creep forces and creepages, contact geometry, recorded with the other channels of a run.

They plug into fmbs through its user-force output hook (``fmbs.forces.user.UserOutputs``):
``wheel_channels`` evaluates the element (``contact.evaluate_at``, the same function as its
force) at the output points only, never in the residual. ``add_contact`` adds an elastic
contact element with them; ``contact.add_rigid_contact`` adds them to its elements. A channel
of a per-wheel quantity has one component per wheel of the element, ``("left", "right")``, or
the one wheel of a single-wheel element (flexible track, rigid contact).
"""

import numpy as np
from numba import njit

from fmbs.forces.user import UserOutputs

from .contact import (
    N_OUT,
    NORMAL_MODES,
    WHEELS,
    evaluate_at,
    nadal_limit,
    pack_table,
    wheel_gap,
    wheelset_contact,
    with_inputs,
)
from .quasilinear import describing_function

Y_OVER_Q, NADAL = N_OUT, N_OUT + 1  # derived per-wheel quantities after contact.OUTPUT_NAMES
CONSTRAINT = NORMAL_MODES["constraint"]  # header p[15] of a rigid contact
#: per-wheel channels: (suffix, unit, column of contact.evaluate_at's outputs, description)
WHEEL_CHANNELS = (
    ("wheel_load", "N", 13, "Q: force of the rail on the wheel along the track's z axis "
     "(normal to the track plane), all contacts of the wheel"),
    ("lateral_force", "N", 12, "Y: force of the rail on the wheel along the track's y axis "
     "(to the left), all contacts of the wheel"),
    ("y_over_q", "1", Y_OVER_Q, "Y/Q with Y positive towards the track centre (-Y on the "
     "left wheel, +Y on the right), the flange-climbing ratio of Nadal; 0 while the wheel is "
     "lifted (Q = 0)"),
    ("nadal_limit", "1", NADAL, "Nadal's limit (tan δ − μ)/(1 + μ tan δ) of Y/Q at the "
     "contact angle δ of the wheel's main contact"),
    ("normal_force", "N", 0, "normal force N of the rail on the wheel, sum over its contacts"),
    ("second_normal_force", "N", 14, "normal force of the wheel's second contact (tread and "
     "flange at once; 0 without one)"),
    ("longitudinal_creep_force", "N", 1, "creep force along the rail on the wheel, sum over "
     "its contacts"),
    ("lateral_creep_force", "N", 2, "creep force along the lateral tangent of the contact "
     "plane on the wheel, sum over its contacts"),
    ("longitudinal_creepage", "1", 3, "longitudinal creepage ν_x of the main contact (Kalker)"),
    ("lateral_creepage", "1", 4, "lateral creepage ν_y of the main contact (Kalker)"),
    ("spin_creepage", "1/m", 5, "spin creepage φ of the main contact (Kalker)"),
    ("contact_angle", "rad", 6, "contact angle δ of the main contact"),
    ("rolling_radius", "m", 7, "rolling radius r of the main contact"),
    ("contact_position", "m", 8, "lateral position e of the main contact point from the "
     "wheelset centre, track y axis"),
    ("penetration", "m", 9, "Hertz approach of the main contact (0 for a rigid contact)"),
)
#: per-element channels: (suffix, unit, component of x, description)
ELEMENT_CHANNELS = (
    ("lateral_displacement", "m", 1, "lateral displacement y of the wheelset centre from the "
     "track marker, track y axis"),
    ("angle_of_attack", "rad", 5, "yaw of the wheelset relative to the track (rotation "
     "vector component about the track's z axis)"),
)
_COLUMNS = np.array([c[2] for c in WHEEL_CHANNELS], dtype=np.int64)
_X_COMPONENTS = np.array([c[2] for c in ELEMENT_CHANNELS], dtype=np.int64)
_nadal_jit = njit(cache=True)(nadal_limit)


@njit(cache=True)
def y_over_q(Y, Q, side):
    """Y/Q of wheel ``side`` (0 left, 1 right) with Y positive towards the track centre; 0
    while the wheel is lifted (Q ≤ 0)."""
    if Q <= 0.0:
        return 0.0
    return (-Y if side == 0 else Y) / Q


@njit(cache=True)
def wheel_channels(t, x, xd, lam, params, out):
    """The fmbs output function of the contact element (``UserOutputs``): the values of
    WHEEL_CHANNELS for each wheel of the element, then ELEMENT_CHANNELS, into ``out``."""
    o = np.empty((2, N_OUT))
    w = np.empty(6)
    N_rigid = -lam[0] if params[15] == CONSTRAINT and lam.size > 0 else 0.0
    evaluate_at(t, x, xd, params, w, o, N_rigid)
    per_wheel = np.empty((2, N_OUT + 2))
    for side in range(2):  # an element loop: a slice assignment compiles numba's shape checks
        for k in range(N_OUT):
            per_wheel[side, k] = o[side, k]
    for side in range(2):
        per_wheel[side, Y_OVER_Q] = y_over_q(o[side, 12], o[side, 13], side)
        per_wheel[side, NADAL] = _nadal_jit(o[side, 6], params[6])
    only = int(params[12])  # 0 both wheels, 1 left, 2 right
    k = 0
    for c in range(_COLUMNS.size):
        for side in range(2):
            if only == 0 or side == only - 1:
                out[k] = per_wheel[side, _COLUMNS[c]]
                k += 1
    for c in range(_X_COMPONENTS.size):
        out[k] = x[_X_COMPONENTS[c]]
        k += 1


def outputs(params):
    """The ``UserOutputs`` of a contact element with parameters ``params`` (``contact.pack``):
    per-wheel channels with the element's wheels as components."""
    only = int(np.asarray(params, float)[12])
    sides = [side for side, code in WHEELS.items() if side != "both"]
    wheels = tuple(sides) if only == WHEELS["both"] else (sides[only - 1],)
    return UserOutputs(wheel_channels, tuple(
        [(suffix, unit, wheels, text) for suffix, unit, _, text in WHEEL_CHANNELS]
        + [(suffix, unit, (), text) for suffix, unit, _, text in ELEMENT_CHANNELS]))


def add_contact(model, name, track_marker, wheelset_marker, params, *, rail_inputs=None):
    """The elastic wheelset contact element ``name`` (``contact.wheelset_contact`` with
    ``params``) between the track marker and the wheelset-centre marker, with its output
    channels (module docstring); returns the force element. ``rail_inputs``: four inputs of
    the model (or their names) that give the rail irregularities z_left, z_right, y_left,
    y_right [m] under this wheelset (``contact.with_inputs``): a linearization then has them
    and their rates as inputs (fmbs.linear)."""
    inputs = ()
    if rail_inputs is not None:
        if isinstance(rail_inputs, str) or len(rail_inputs) != 4:
            raise ValueError(f"contact '{name}': `rail_inputs` must name 4 inputs (z_left, "
                             f"z_right, y_left, y_right), got {rail_inputs!r}.")
        params, inputs = with_inputs(params), tuple(rail_inputs)
    return model.add_user_force(name, track_marker, wheelset_marker, wheelset_contact,
                                params=params, outputs=outputs(params), inputs=inputs,
                                describing_function=describing_function)


def add_rigid_contact(model, name, track_marker, wheelset_marker, table=None, *, params=None,
                      **kwargs):
    """Rigid (constraint) normal contact of a wheelset: per wheel a unilateral fmbs user
    constraint ``{name}_{side}_normal`` on ``wheel_gap`` (the normal force is its multiplier;
    the wheel lifts when that falls to zero and lands with a plastic impact,
    fmbs/switching.py) and a creep force element ``{name}_{side}`` (``normal="constraint"``)
    fed by the multiplier; ``track_marker`` may be {"left": m, "right": m} (a rail body under
    each wheel, flexible track). The parameters come from a ``ContactTable`` (``pack_table`` with
    ``kwargs``, e.g. ``mu``; no damping) or ready-made ``params={"left": p, "right": p}``
    (``pack(..., wheels=side, normal="constraint")``). The force elements record the output
    channels of wheelrail/contact_channels.py. Returns the force element names."""
    if (table is None) == (params is None):
        raise ValueError(f"rigid contact '{name}': give either `table` or `params`.")
    names = []
    markers = (track_marker if isinstance(track_marker, dict)
               else {"left": track_marker, "right": track_marker})
    if set(markers) != {"left", "right"}:
        raise ValueError(f"rigid contact '{name}': `track_marker` must be a marker or "
                         f"{{'left': marker, 'right': marker}}, got keys {sorted(markers)}.")
    for side in ("left", "right"):
        track_marker = markers[side]
        if table is not None:
            p = pack_table(table, damping=0.0, wheels=side, normal="constraint", **kwargs)
        else:
            p = np.asarray(params[side], float)
            if p[15] != NORMAL_MODES["constraint"] or p[12] != WHEELS[side]:
                raise ValueError(f"rigid contact '{name}': params['{side}'] must be packed "
                                 f"with wheels='{side}', normal='constraint'.")
        cname = f"{name}_{side}_normal"
        model.add_user_constraint(cname, track_marker, wheelset_marker, wheel_gap, p,
                                  unilateral=True)
        model.add_user_force(f"{name}_{side}", track_marker, wheelset_marker,
                             wheelset_contact, p, joint=cname, outputs=outputs(p))
        names.append(f"{name}_{side}")
    return names
