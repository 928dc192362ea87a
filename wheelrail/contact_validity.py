"""Where the contact table's first-order geometry holds: the tangential offset of each wheel's
contact point from its tabulated place, and an event that ends a run beyond it.

The elastic contact (wheelrail/contact.py) takes each wheel's contact point, angle δ and
penetration from the contact table at the wheelset's lateral displacement y, the penetration
as the first-order distance from the two-point contact pose (z0(y), φ0(y)). A deviation
(Δz, Δφ) = (z − z0 − z_rail, φ − φ0) from that pose moves the wheel's material point at the
contact, ρ = (0, e, −r), by δρ = (0, r Δφ, Δz + e Δφ) (a roll Δφ moves ρ by Δφ e_x × ρ). Its
part along the normal n = (0, −s sin δ, cos δ) is the penetration; its part along the common
tangent of the profiles, t = (0, cos δ, s sin δ),

    d_t = r Δφ cos δ + s (Δz + e Δφ) sin δ        (s = +1 left wheel, −1 right),

slides the contact point along the profiles, which the first-order distance ignores: there the
profiles' curvature and other parts of the profiles (the tread under a flange contact) decide
the contact. Measured against the exact contact search of wheelrail/geometry.py on S1002 /
UIC60 1:40 (1 333 poses at 12 lateral displacements; tests/wheelrail/test_contact_validity.py
pins the ends), the first-order penetration is off by at most 1 µm while |d_t| < 0.1 mm, at
most 0.4 mm (median 1 µm) while |d_t| < 1 mm, up to 3.6 mm (median 48 µm) at 2–5 mm and by
3.4 mm in the median beyond 10 mm. At the flange (δ ≈ 65–72°) the two wheels' first-order
distances nearly lose their dependence on one combination of Δz and Δφ (a rotation about the
point where the two contact normals cross): a roll of 10 mrad there raises the model's
penetration by 0.5 mm where the exact search finds the wheel 10 mm deep in its rail, so the
model lets the wheelset sink into the rail against almost no force. The ICE-1 coach did, in
the 300 m curve of scenario 1 (validation/ice1_coach.py, docs/ice1_coach.md): |d_t| stayed
below 1.3 mm for 3.26 s, then grew to 33 mm in 35 ms and the run broke down.

An element with a roll table (wheelrail/roll_table.py) takes each wheel's gap from the contact
search off the two-point pose and holds up to the table's roll range: its event is that range
(`roll_offsets`), and `run_offsets` reports the largest roll offset as well.
"""

import numpy as np

import fmbs
from fmbs.forces.bushing import relative_frame_coordinates

from .contact import (
    N_WHEEL,
    _element,
    _input_offsets,
    _look,
    _rail_offsets,
    _section,
    wheelset_velocities,
)
from .roll_table import roll_offset_range

#: |d_t| [m] beyond which `validity_event` ends a run. The coach's finished runs of
#: validation/ice1_coach.py (ERRI irregularities, curves down to 1500 m) reach 2.3 mm (the
#: rails' cross-level tilts the wheelset against the table's pose), the locomotive's switch
#: passage of validation/locomotive_switch.py (quick variant) 1.0 mm; a wheel lifted by h on
#: the other's contact has |d_t| ≈ 0.36 h (r / 2b + sin δ), so 3 mm is a lift of about 8 mm.
OFFSET_LIMIT = 3e-3


def tangential_offsets(params, t, x, xd=None):
    """Tangential offsets d_t [m] (left, right) of the wheels' contact points from their
    tabulated places (module docstring) for the element parameters ``params`` at time t [s]
    and the relative coordinates x (6) of the wheelset marker in the track marker; NaN for a
    wheel the element does not have. The rails' offsets come from the element's irregularity
    profile; an element with its rails as inputs (`contact.with_inputs`) is taken on
    unshifted rails."""
    p = np.ascontiguousarray(params, dtype=float)
    xd = np.zeros(9) if xd is None else np.asarray(xd, float)
    x = np.asarray(x, float)
    rigid = p[15] == 1.0
    _, _, s_track = wheelset_velocities(p, t, x, xd)
    rail = np.zeros(8)
    _rail_offsets(p, s_track, rail)
    if p[20] > 0 and int(p[20]) + 12 <= p.size:
        _input_offsets(p, 1.0, rail)
    sec = _section(p, s_track)
    y_mean = x[1] - 0.5 * (rail[2] + rail[3])
    z0 = _look(p, y_mean, 2 * N_WHEEL, sec, rigid)
    phi0 = _look(p, y_mean, 2 * N_WHEEL + 1, sec, rigid)
    only = int(p[12])
    out = np.full(2, np.nan)
    for side in range(2):
        if only != 0 and side != only - 1:
            continue
        s = 1.0 if side == 0 else -1.0
        yr = x[1] - rail[2 + side]
        o = side * N_WHEEL
        r = _look(p, yr, o, sec, rigid)
        delta = _look(p, yr, o + 1, sec, rigid)
        e = _look(p, yr, o + 2, sec, rigid)
        dz = x[2] - z0 - rail[side]
        dphi = x[3] - phi0
        out[side] = r * dphi * np.cos(delta) + s * (dz + e * dphi) * np.sin(delta)
    return out


def roll_offsets(params, t, x):
    """Roll offsets Δφ [rad] (left, right) of a roll-table element's wheels from their
    two-point rolls (wheelrail/roll_table.py) at time t [s] and the relative coordinates x (6)
    of the wheelset marker in the track marker; NaN for a wheel the element does not have."""
    p = np.ascontiguousarray(params, dtype=float)
    x = np.asarray(x, float)
    _, _, s_track = wheelset_velocities(p, t, x, np.zeros(9))
    rail = np.zeros(8)
    _rail_offsets(p, s_track, rail)
    if p[20] > 0 and int(p[20]) + 12 <= p.size:
        _input_offsets(p, 1.0, rail)
    sec = _section(p, s_track)
    only = int(p[12])
    out = np.full(2, np.nan)
    for side in range(2):
        if only == 0 or side == only - 1:
            out[side] = x[3] - _look(p, x[1] - rail[2 + side], 2 * N_WHEEL + 1, sec, False)
    return out


def validity_event(system, element, limit=OFFSET_LIMIT):
    """A terminal ``fmbs.Event`` for ``simulate(..., events=[...])`` that ends the run where
    the contact element ``element`` no longer describes its wheels on the rails. With the
    lateral table only: when a wheel has its contact point more than ``limit`` [m] from its
    tabulated place along the profiles (`tangential_offsets`); the event value is ``limit``
    minus the largest |d_t| [m]. With a roll table (wheelrail/roll_table.py), exact off the
    two-point pose: when a wheel's roll offset leaves the table (`roll_offsets`); the value is
    the table's range minus the largest |Δφ| [rad]."""
    if not (np.isfinite(limit) and limit > 0):
        raise ValueError(f"`limit` must be a positive length [m], got {limit!r}.")
    _, _, p, mi, mj = _element(system, element)
    p = np.ascontiguousarray(p, dtype=float)
    x = np.zeros(6)
    xd = np.zeros(9)
    o = int(p[21])
    reach = min(-roll_offset_range(p, o)[0], roll_offset_range(p, o)[1]) if o > 0 else 0.0

    def margin(t, q, v, lam):
        system._kinematics(q, v, t)
        relative_frame_coordinates(mi, mj, system._mP, system._mA, system._mV, system._mW, x, xd)
        if o > 0:
            return reach - float(np.nanmax(np.abs(roll_offsets(p, t, x))))
        d = tangential_offsets(p, t, x, xd)
        return limit - float(np.nanmax(np.abs(d)))

    return fmbs.Event(margin, terminal=True, direction=-1)


def run_offsets(system, results, elements=None):
    """The largest |d_t| [m] over a run (`tangential_offsets` at every output point of
    ``results``, a run of ``system``) of each elastic contact element named in ``elements``
    (default: every user force of ``wheelset_contact`` in the system): {element: {"max_m",
    "t_s", "wheel"}} (and "max_roll_rad", the largest |Δφ|, for an element with a roll
    table), to check a run that had no `validity_event` against OFFSET_LIMIT."""
    from .contact import wheelset_contact

    names = [n for f in system.families if f.family == "user"
             for n, i in zip(f.names, f.fun_idx) if f.functions[i] is wheelset_contact
             ] if elements is None else list(elements)
    x = np.zeros(6)
    xd = np.zeros(9)
    out = {}
    for name in names:
        _, _, p, mi, mj = _element(system, name)
        p = np.ascontiguousarray(p, dtype=float)
        worst = (0.0, float(results.t[0]), None)
        roll = 0.0
        for i, t in enumerate(results.t):
            system._kinematics(results.q[i], results.v[i], t)
            relative_frame_coordinates(mi, mj, system._mP, system._mA, system._mV, system._mW,
                                       x, xd)
            d = np.abs(tangential_offsets(p, t, x, xd))
            k = int(np.nanargmax(d))
            if d[k] > worst[0]:
                worst = (float(d[k]), float(t), ("left", "right")[k])
            if p[21] > 0:
                roll = max(roll, float(np.nanmax(np.abs(roll_offsets(p, t, x)))))
        out[name] = {"max_m": worst[0], "t_s": worst[1], "wheel": worst[2]}
        if p[21] > 0:
            out[name]["max_roll_rad"] = roll
    return out
