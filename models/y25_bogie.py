"""A Y25-like bimodal bogie (Arczewski & Frączek §4.2, Figs. 4 and 6): two wheelsets, the frame
on the primary springs, a swing bolster on hangers, the lower adapter on a spherical pivot and
two side friction blocks between adapter and bolster, on a track frame per wheelset.

Parts (Fig. 6: 1 lower adapter, 3 bogie frame, 4 wheelsets, 6 swing bolster):

- primary suspension: one bushing per axlebox (nested coil springs read as one linear spring
  at the loaded stage; the Lenoir friction damper as an equivalent viscous damper);
- swing bolster: a bushing to the frame, stiff except laterally, where the two pairs of
  hangers give the pendulum stiffness k_y = W / l (W the weight the hangers carry, l their
  length: a pendulum's restoring force W sin(y/l));
- lower adapter on the bolster by a spherical joint (the pivot, "spherical joints" of §4.2);
  the car body ends are locked to it by the train (models/bimodal_train.py);
- side friction blocks 10, 11 of Fig. 4 at y = ±``side_block_half_gauge``: a block body on a
  prismatic joint along x on the bolster, pressed by a preloaded vertical spring to the
  adapter (its reaction is the block's normal force N) and tied to the adapter along x by a
  stiff bushing. The friction of the prismatic joint (``Model.add_joint_friction``, one of
  the laws of fmbs/forces/friction.py) is the longitudinal side-block force of Fig. 10: the
  adapter's yaw and roll relative to the bolster slide the blocks along x.

Data (``PARAMETERS``; public Y25 facts from the brief and VALIDATION.md: axle load 20–22.5 t,
wheel base 1.8 m, wheels 920 mm, Lenoir damper; the rest "assumed", typical of the class):

- masses: wheelset 1200 kg (920 mm freight wheelset with its axleboxes), frame 1500 kg,
  bolster 400 kg, adapter 500 kg (a light frame with locks, §4.2), side block 20 kg
  (assumed; a Y25 bogie weighs about 4.4 t in all);
- primary: k_z = 1.0e6 N/m per axlebox (between the tare and the loaded stage of the nested
  springs, §4.2), k_x = 4e6, k_y = 1.5e6 N/m (the pedestal guides' and links' stiffness,
  assumed), Lenoir as 1.5e4 N s/m vertical and 2e4 N s/m lateral, longitudinal (assumed);
  axlebox springs at ±1.0 m (≈ the UIC 2.0 m spacing);
- swing bolster: hangers l = 0.35 m (assumed), longitudinal and vertical 2e7 and 5e7 N/m, all
  rotations 1e7 N m/rad (stiff: the hangers guide the bolster), damping 1 % of these in s;
- side blocks: at ±0.85 m (the UIC side bearer spacing 1.7 m), spring 1e6 N/m with a 3 kN
  preload per block (a lightly preloaded constant-contact side bearer, so that the bogies'
  yaw on the alignment of validation/bimodal_train.py, ±1.1–1.6 kN on the blocks, exceeds
  μ N in some phases: §4.2's blocks "receive the load due to rolling"; assumed),
  longitudinal tie 5e6 N/m, 1e3 N s/m (assumed); μ_d = 0.3, μ_s = 0.4 (steel on steel,
  dry, assumed: the paper gives no values; those of validation/friction_side_block.py);
- heights above rail: frame CoG 0.55 m, bolster 0.75 m, pivot and side blocks 0.85 m, adapter
  CoG 0.95 m (assumed).
"""

import numpy as np

from wheelrail import contact, contact_channels
from wheelrail.track_frame import add_track_frame

G = 9.81
PARAMETERS = dict(
    m_wheelset=1200.0, I_wheelset=(700.0, 80.0, 700.0),
    m_frame=1500.0, I_frame=(600.0, 800.0, 1300.0),
    m_bolster=400.0, I_bolster=(150.0, 10.0, 150.0),
    m_adapter=500.0, I_adapter=(200.0, 50.0, 220.0),
    m_block=20.0, I_block=(0.1, 0.1, 0.1),
    wheelbase_half=0.9, r0=0.46, primary_half_gauge=1.0,
    primary_c=(4.0e6, 1.5e6, 1.0e6), primary_d=(2.0e4, 2.0e4, 1.5e4),
    hanger_length=0.35, bolster_c=(2e7, 0.0, 5e7, 1e7, 1e7, 1e7),
    bolster_d=(2e5, 2e4, 5e5, 1e5, 1e5, 1e5),
    side_block_half_gauge=0.85, side_block_c=1.0e6, side_block_preload=3.0e3,
    side_block_tie=(5e6, 1e3),
    z_frame=0.55, z_bolster=0.75, z_pivot=0.85, z_adapter=0.95, mu_rail=0.36,
)
#: the side-block friction laws (fmbs/forces/friction.py) and their parameters: Coulomb with
#: a narrow zone and μ_s = μ_d (Fig. 10's first variant), Coulomb + stiction as a constraint
#: (Fig. 1b), regularised Stribeck (Fig. 1c), the simplified law with its peak at the paper's
#: 1e-5 m/s (Fig. 1d, Fig. 10's second variant), microslip (Fig. 2, Δ_max = 0.1 mm, assumed)
LAWS = {
    "coulomb": dict(law="coulomb", mu_d=0.3, v_transition=1e-4),
    "coulomb_stiction": dict(law="coulomb_stiction", mu_d=0.3, mu_s=0.4),
    "stribeck": dict(law="stribeck", mu_d=0.3, mu_s=0.4, v_transition=1e-4, v_stribeck=1e-3),
    "simplified": dict(law="simplified", mu_d=0.3, mu_s=0.4, v_transition=1e-5,
                       v_stribeck=1e-3),
    "microslip": dict(law="microslip", mu_d=0.3, mu_s=0.4, v_stribeck=1e-3,
                      max_stiction_deformation=1e-4),
}


def static_loads(p, load):
    """Static vertical loads [N] of a bogie carrying ``load`` [N] on its adapter (the car
    bodies' shares): (on the bolster, per axlebox spring, per wheel)."""
    on_bolster = load + (p["m_adapter"] + 2 * p["m_block"]) * G
    primary = (on_bolster + (p["m_bolster"] + p["m_frame"]) * G) / 4
    return on_bolster, primary, primary + p["m_wheelset"] * G / 2


def add_bogie(m, k, x, V, *, load, friction, track, t_run, table, rails, p=PARAMETERS,
              grid=(10, 20)):
    """Bogie ``k`` centred at the track coordinate ``x`` [m] (straight start: x is the world
    x) running at ``V`` [m/s], carrying ``load`` [N] on its adapter; ``friction`` the keyword
    arguments of ``Model.add_joint_friction`` for both side blocks; ``track`` a
    wheelrail.track.Track laid out for ``t_run`` [s] (a track frame per wheelset), or None:
    straight track along the world x, the contact on the ground marker ``track`` at the
    rolling radius (no track frames: their drivers' spline knots would end the segments of
    the switched friction laws, fmbs/switching.py); ``table`` the contact table; ``rails`` an
    IrregularityProfile or None; ``grid`` FASTSIM's (rows, columns). Returns the adapter body
    (marker ``top`` at its CoG)."""
    from models.ice1_coach import static_contact

    if not (np.isfinite(load) and load > 0):
        raise ValueError(f"bogie {k}: `load` must be a positive weight [N], got {load!r}.")
    on_bolster, primary, wheel = static_loads(p, load)
    if track is None and "track" not in m.ground.markers:
        m.ground.add_marker("track", (0, 0, p["r0"]))
    zb, zp, za, zf = p["z_bolster"], p["z_pivot"], p["z_adapter"], p["z_frame"]
    frame = m.add_body(f"frame_{k}", mass=p["m_frame"], inertia=p["I_frame"],
                       position=(x, 0, zf), velocity=(V, 0, 0))
    bolster = m.add_body(f"bolster_{k}", mass=p["m_bolster"], inertia=p["I_bolster"],
                         position=(x, 0, zb), velocity=(V, 0, 0))
    kb = list(p["bolster_c"])
    kb[1] = (on_bolster + p["m_bolster"] * G) / p["hanger_length"]  # pendulum W / l
    m.add_bushing(f"swing_bolster_{k}", frame.add_marker("bolster", (0, 0, zb - zf)),
                  bolster.add_marker("hangers"), stiffness=kb, damping=p["bolster_d"],
                  preload=(0, 0, -(on_bolster + p["m_bolster"] * G), 0, 0, 0))
    adapter = m.add_body(f"adapter_{k}", mass=p["m_adapter"], inertia=p["I_adapter"],
                         position=(x, 0, za), velocity=(V, 0, 0))
    m.add_spherical(f"pivot_{k}", bolster.add_marker("pivot", (0, 0, zp - zb)),
                    adapter.add_marker("pivot", (0, 0, zp - za)))
    adapter.add_marker("top")
    b, N0 = p["side_block_half_gauge"], p["side_block_preload"]
    for side, y in (("l", b), ("r", -b)):
        name = f"side_block_{k}{side}"
        blk = m.add_body(name, mass=p["m_block"], inertia=p["I_block"], position=(x, y, zp),
                         velocity=(V, 0, 0))
        m.add_prismatic(f"slide_{k}{side}",
                        bolster.add_marker(f"seat_{side}", (0, y, zp - zb), z_axis=(1, 0, 0),
                                           x_axis=(0, 0, 1)),
                        blk.add_marker("slide", z_axis=(1, 0, 0), x_axis=(0, 0, 1)))
        m.add_bushing(f"block_spring_{k}{side}", adapter.add_marker(f"block_{side}",
                                                                    (0, y, zp - za)),
                      blk.add_marker("spring"),
                      stiffness=(p["side_block_tie"][0], 0, p["side_block_c"], 0, 0, 0),
                      damping=(p["side_block_tie"][1], 0, 1e3, 0, 0, 0),
                      preload=(0, 0, N0, 0, 0, 0))
        m.add_joint_friction(f"friction_{k}{side}", f"slide_{k}{side}", **friction)
    sink, r_roll = static_contact(table, wheel)
    z_static = float(np.interp(0.0, table.y, table.z))
    for j, dxw in ((1, p["wheelbase_half"]), (2, -p["wheelbase_half"])):
        name = f"{k}{j}"
        if track is None:   # straight track along the world x: the rails at rest
            marker, motion = m.ground.marker("track"), None
        else:
            tf, motion = add_track_frame(m, track, V, s0=x + dxw, t_end=t_run + 0.5,
                                         height=p["r0"], name=f"track_{name}")
            marker = tf.marker("contact")
        ws = m.add_body(f"wheelset_{name}", mass=p["m_wheelset"], inertia=p["I_wheelset"],
                        spin_axis="y", position=(x + dxw, 0, p["r0"] + z_static - sink),
                        velocity=(V, 0, 0), angular_velocity=(0, V / r_roll, 0))
        params = contact.pack_table(table, mu=p["mu_rail"], damping=1e5, irregularities=rails,
                                    track_frame=motion, grid=grid)
        contact_channels.add_contact(m, f"contact_{name}", marker, ws.add_marker("c"), params)
        z_axle = float(ws.position[2])
        for side, y in (("l", p["primary_half_gauge"]), ("r", -p["primary_half_gauge"])):
            m.add_bushing(f"primary_{name}{side}",
                          frame.add_marker(f"seat_{j}{side}", (dxw, y, z_axle - zf)),
                          ws.add_marker(f"box_{side}", (0, y, 0)),
                          stiffness=(*p["primary_c"], 0, 0, 0),
                          damping=(*p["primary_d"], 0, 0, 0),
                          preload=(0, 0, primary, 0, 0, 0))
    return adapter
