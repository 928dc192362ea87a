"""The wheelset demo of ``wheelset_on_track.py`` on flexible track with rigid wheel contact.

Under each wheel a rail body (50 kg, assumed) moves with the track frame on the rail pads of
GEARBODIES D4.2 §5.3.3: 44 kN/mm and 400 kN s/m vertically, 18 kN/mm and 100 kN s/m laterally
(``wheelrail.track.TrackFlexibility``), guided by a planar joint in the track's cross-section
with a roll spring (assumed); its contact marker lies on the track centre line, where the
contact element expects the track frame. The wheels touch the rails through rigid
(constraint) contacts, one per wheel (``wheelrail.contact_channels.add_rigid_contact``): the
normal force is a multiplier, and a wheel lifts when it falls to zero. With the elastic Hertz
contact instead, the light rail bodies on the stiff contact made a first version of this
model about 40 times slower (4.4e5 steps for 2 s against 1.1e4 then). The 3 s run now takes
1.0e4 steps (15 s; 2.0e4 steps and 24 s with the C¹ rail interpolation used before).

    fmbs run models/wheelset_on_flexible_track.py [--t-end T]

The plot shows the wheelset's lateral displacement on the track, the wheel loads, Y/Q of each
wheel and the rails' deflections on their pads (channels of the contact elements
``contact_left``, ``contact_right``, wheelrail/contact_channels.py, and of the pads).
"""

import numpy as np

from models.wheelset_on_track import MU, R0, V, add_wheelset, demo_track
from wheelrail import contact_channels
from wheelrail.track import TrackFlexibility

RAIL_MASS = 50.0          # per rail body [kg] (assumed)
RAIL_INERTIA = (1.0, 1.0, 1.0)
RAIL_OFFSET = 0.75        # lateral position of a rail body, under its wheel's contact [m]
RAIL_ROLL = (1e6, 1e3)    # roll stiffness [N m/rad] and damping [N m s/rad] of a rail on
#                           its pads (assumed: two fastening rows 0.15 m apart, 44 kN/mm)
SIMULATION = dict(t_end=3.0, formulation="ggl", rtol=1e-5, atol=1e-7, dt_out=0.005,
                  plot=["force/contact_left/lateral_displacement",
                        ["force/contact_left/wheel_load", "force/contact_right/wheel_load"],
                        ["force/contact_left/y_over_q", "force/contact_right/y_over_q"],
                        ["force/pad_left/displacement:z", "force/pad_right/displacement:z"]])


def build_model(t_end=SIMULATION["t_end"]):
    m, tr, table, irr, frame, motion = demo_track("wheelset_on_flexible_track", t_end)
    c = add_wheelset(m, frame, tr, float(np.interp(0.0, table.y, table.z)))  # on the rails
    tp = tr(0.0)
    R = tp.R_WT[0]
    pads = TrackFlexibility()
    cm = frame.marker("contact")
    tops = {}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        under = np.array([0.0, sign * RAIL_OFFSET, 0.0])  # the rail body under its wheel
        rail = m.add_body(f"rail_{side}", mass=RAIL_MASS, inertia=RAIL_INERTIA,
                          position=tp.p_WT[0] + R @ (np.array([0.0, 0.0, R0]) + under),
                          orientation=R, velocity=R @ np.array([V, 0.0, 0.0]))
        seat = cm.position + under
        m.add_planar(f"guide_{side}",
                     frame.add_marker(f"section_{side}", position=seat, z_axis=(1, 0, 0),
                                      x_axis=(0, 1, 0)),
                     rail.add_marker("section", z_axis=(1, 0, 0), x_axis=(0, 1, 0)))
        m.add_bushing(f"pad_{side}", frame.add_marker(f"seat_{side}", position=seat),
                      rail.add_marker("bed"),
                      stiffness=(0.0, pads.k_lateral, pads.k_vertical, RAIL_ROLL[0], 0.0, 0.0),
                      damping=(0.0, pads.c_lateral, pads.c_vertical, RAIL_ROLL[1], 0.0, 0.0))
        # the contact element's track marker sits on the track centre line (wheelrail.contact)
        tops[side] = rail.add_marker("centre", position=-under)
    contact_channels.add_rigid_contact(m, "contact", tops, c, table, mu=MU,
                                       irregularities=irr, track_frame=motion)
    return m
