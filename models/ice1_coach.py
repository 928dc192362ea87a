"""The ICE-1 trailer coach with MD 530 bogies on track (GEARBODIES D4.2 §4–6): carbody, two
bolsters, two bogie frames and four wheelsets, in the two adaptations of the paper.

- ``adaptation="bearings"`` (§5.2, the SIMPACK model of the journal-bearing loads): the primary
  suspension of Fig. 13 as one bushing per axlebox (c = 5.2e7, 3.5e6, 1e6 N/m; d = 300, 300,
  1.2e4 N s/m); the secondary springs of Fig. 13 between frame and bolster with the lateral
  spring acting beyond the clearance, plus the two changes of §5.2: the coil springs' shear
  stiffness of 25 000 N/m (longitudinal and lateral, per spring) and secondary longitudinal
  dampers of 260 000 N s/m. ``p=dict(PARAMETERS, coil_shear=0.0, longitudinal_damping=500.0)``
  gives the base model of Fig. 14 (the paper's Fig. 14 against Fig. 17).
- ``adaptation="elastomers"`` (§5.3, the Universal Mechanism model of the elastomer loads): each
  axlebox on a trailing arm (Fig. 18), a revolute about the axle, linked to the frame by the
  6×6 trailing-arm bushing of Fig. 19 (items 12–17) at its pivot and by the elastomeric primary
  spring (items 1–3) above the axle, with the bilinear vertical damper of Fig. 20 beside it;
  both preloaded by the 5000 N longitudinal prestress of §6.2.3 (equal and opposite). The
  secondary suspension is that of Fig. 19 (= Fig. 13) with both §5.2 changes, properties of
  the coach, not of the adaptation: the coil springs' shear stiffness and the yaw damping of
  data set A (the 260 000 N s/m longitudinal dampers). The reading of Fig. 19 is under "Data
  choices"; ``dict(PARAMETERS, **FIG19_AS_PRINTED)`` runs Fig. 19 as printed.

Bolster and pivot (Fig. 13, items 8 and 10): each bolster sits on the carbody on a revolute
about the vertical (the centre pivot) with the rotational spring–damper c_p = 35e6 N m/rad,
d_p = 4e6 N m s/rad; the secondary springs and dampers act between bogie frame and bolster, so
the yaw damping of the bogie is d_p in series with the longitudinal dampers (§5.2).

Wheel–rail (§5.2, §5.3.3): S1002 on UIC60 1:40 at 1435 mm, FASTSIM 10 × 20 with the second
(flange) contact of the table, friction 0.4 (assumed: dry rail). Each wheelset runs on its own
track frame (``wheelrail.track_frame``), so curves, transitions and cant hold for all four.
``track="flexible"`` (the paper's model): a sleeper under each wheelset (300 kg, lateral,
vertical and roll) on the pads of §5.3.3 under each rail (44/18 kN/mm, 400/100 kN s/m), the
elastic Hertz contact between sleeper and wheelset; ``track="rigid"``: the elastic Hertz
contact on rigid rails, whose wheelsets bounce on the lightly damped contact (about 140 Hz,
3 % damping) and lift off on the irregularities.

Data choices (GEARBODIES D4.2 gives masses, inertias and rates, not geometry; values marked
"assumed" are typical of the vehicle class):

- Secondary lateral clearance: §5.1 says 12.5 mm "per deviation to one side", §5.2 "a clearance
  of 25 mm": one free play of ±12.5 mm (25 mm from stop to stop) reads both, and is used.
- Carbody roll inertia: Fig. 13's I_xx = 718 234 kg m² is a radius of gyration of 4.66 m, more
  than the body is wide (3.02 m) or high (3.84 m). A thin-walled box of 3.0 × 3.5 m carrying the
  whole mass has k = 1.88 m (I = 1.17e5 kg m²); with floor and underfloor equipment low in the
  section k is nearer 1.5 m. The value is read as a misplaced decimal point: I_xx = 71 823 kg m²
  (k = 1.47 m) is used; ``carbody_roll_inertia=718234.0`` runs the seed's value.
- Bolster mass: not in the paper; 2250 kg makes the static primary-spring load of adaptation 2
  the 52 250 N of §6.2.3 (with trailing arms of 60 kg, assumed).
- Geometry: bogie pivots 19 m apart (VALIDATION facts: a common assumption), wheelbase 2.5 m
  (all Minden-Deutz bogies), wheel radius 0.46 m (0.920 m new), axlebox springs at ±1.0 m,
  secondary springs and longitudinal dampers at ±1.23 m (assumed), CoG heights above rail:
  frame 0.6 m, bolster 0.85 m, carbody 1.8 m (assumed); trailing arm 0.45 m long, its pivot
  towards the bogie centre (assumed).
- Trailing-arm bushing: Fig. 19 gives no H, so the coupling terms of the §5.3 matrix are left
  out (H = 0); the rotation about the lateral axis has no stiffness and 10 N m s/rad.
- Reading of Fig. 19 (adaptation 2). Stiffnesses as printed, SI: Tables 7 and 9 show the
  bushing and the primary spring sharing the longitudinal and lateral forces at about 10–20
  kN each, which needs rates of one order (5e6 and 3.5e6 N/m), not a rigid bushing (N/mm).
  At the axlebox this gives k_x = 5e6 + 3.5e6 = 8.5e6 N/m (adaptation 1: 5.2e7), k_y =
  8.5e6 N/m (3.5e6), and a wheelset yaw stiffness in the frame of 2 b² k_x + 2 L² k_y,arm +
  2 k_rot,z = 1.92e7 N m/rad (b = 1.0 m, L = 0.45 m; adaptation 1: 2 b² 5.2e7 = 1.04e8), a
  fifth. Damping: §6.2.3 says "the damping is simulated only in the vertical direction via
  the bi-linear damper" (no hysteresis in Fig. 34), so the spring's d_xx, d_yy of Fig. 19
  are not used. The bushing's C^tArm = 1e6 N s/m read as a viscous damper is a loss factor
  c ω / k = 7.5 at the 6 Hz of the hunting, where an elastomer has 0.05–0.2; with it the
  bushing is a damper that ties each wheelset's lateral and yaw motion to the frame and the
  coach hunts from 160 km/h whatever its yaw damping (176 km/h with the dampers of §5.2;
  validation/ice1_stability.py). It is read as the bushing of a rubber of loss factor 0.1
  (ARM_LOSS_FACTOR), matched at 6 Hz: 1.3e4 N s/m, 265 N m s/rad. Rotational rates as
  printed, N m/rad (1e5 N m/deg would add 1.1e7 N m/rad of yaw stiffness, ζ +0.008 at
  360 km/h: not decisive). The yaw damping of §5.2 is kept (the UM model's 500 N s/m of
  Fig. 19 item 5 is data set B's, which §5.2 finds too low for the coach).
- Bilinear damper (Fig. 20 has no numbers): 1e4 N s/m (Fig. 19 item 3) up to 0.1 m/s, 2.5e3
  N s/m beyond (assumed, as the rig demo).

Carbody (``carbody=``): "rigid" (Fig. 13's mass and inertias, I_xx as chosen above) or
"flexible": the beam FE carbody of models/carbody_fe.py (26.4 m equivalent box girder, first
vertical bending 9.5 Hz free–free, lateral bending 11.4 Hz, torsion 19.9 Hz), with the same
mass, centre of mass and inertias (the same I_xx = 71 823 kg m²), Craig–Bampton reduced on
the two pivots, 6 modes with 2 % modal damping, starting in its static deflection on the
pivots; ``stress_bodies()`` gives its BodyStress (method D) for ``fmbs durability``
(models/ice1_chain.py, examples/durability_ice1.toml).

The paper counts 70 DoF for its UM model; ``degrees_of_freedom(system)`` counts this one's
(bodies' coordinates less joints, drivers and contact constraints).

``build_model(adaptation, scenario=..., ...)``; ``scenario(k)`` gives the track, speed and
duration of the operating scenarios of Table 6 (§4.1), ``stability_build(adaptation)`` the
``build(speed, irregularities, t_end)`` of ``wheelrail.stability``.

    fmbs run models/ice1_coach.py --t-end 4
"""

import functools
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

import fmbs
from models import carbody_fe
from wheelrail import (
    contact,
    contact_channels,
    geometry,
    hertz,
    irregularities,
    profiles,
    roll_table,
    table_columns,
)
from wheelrail.track import Curve, Straight, Track, TrackFlexibility, Transition
from wheelrail.track_frame import add_track_frame

G = 9.81
ADAPTATIONS = ("bearings", "elastomers")
TRACKS = ("flexible", "rigid")
CARBODIES = ("rigid", "flexible")
#: the rail irregularities under a wheelset, as the contact element takes them [m]
RAIL_NAMES = ("z_left", "z_right", "y_left", "y_right")

#: loss factor tan δ of the trailing-arm bushing's elastomer (natural rubber of suspension
#: parts: 0.05–0.2; assumed) and the frequency [Hz] at which its hysteresis is matched by a
#: viscous damper (the coach's hunting near its critical speed, 6 Hz)
ARM_LOSS_FACTOR, ARM_DAMPING_FREQUENCY = 0.1, 6.0


def _loss_damping(stiffness, eta=ARM_LOSS_FACTOR, f=ARM_DAMPING_FREQUENCY):
    """Viscous damping [N s/m or N m s/rad] with the loss factor ``eta`` of an elastomer of
    ``stiffness`` at ``f`` [Hz]: c = η k / (2π f) (the dissipation per cycle of a hysteretic
    element, c ω = η k)."""
    return tuple(float(eta * k / (2 * np.pi * f)) for k in stiffness)


PARAMETERS = dict(
    # GEARBODIES D4.2 Fig. 13 (masses [kg], inertias [kg m²] about the CoG)
    m_wheelset=1850.0, I_wheelset=(960.0, 85.0, 960.0),
    m_frame=2380.0, I_frame=(1924.0, 1080.0, 2970.0),
    m_body=33106.0, I_body=(71823.0, 1779000.0, 1779000.0),  # I_xx: see the docstring
    I_bolster_zz=400.0,
    # Fig. 13: primary per axlebox, secondary per spring [N/m, N s/m]
    primary_c=(5.2e7, 3.5e6, 1.0e6), primary_d=(300.0, 300.0, 1.2e4),
    secondary_c=(6.0e5, 3.5e5, 3.5e5), secondary_d=(500.0, 2.0e4, 2.0e4),
    pivot_c=35e6, pivot_d=4e6,                # item 10 [N m/rad, N m s/rad]
    lateral_clearance=0.0125,                 # §5.1/§5.2: ±12.5 mm
    # §5.2 (both adaptations: properties of the coach, module docstring)
    coil_shear=25000.0, longitudinal_damping=260000.0,
    # Fig. 19 (adaptation 2): elastomeric primary spring (no damping but the vertical damper,
    # §6.2.3), trailing-arm bushing (damping from the elastomer's loss factor: the docstring)
    elastomer_c=(3.5e6, 3.5e6, 1.0e6), elastomer_d=(0.0, 0.0, 0.0),
    arm_c=(5e6, 5e6, 5e6, 1e5, 0.0, 1e5),
    arm_d=(*_loss_damping((5e6, 5e6, 5e6, 1e5)), 10.0, *_loss_damping((1e5,))),
    damper_low=1e4, damper_high=2.5e3, damper_knee=0.1,   # Fig. 20 (slopes assumed)
    prestress=5000.0,                          # §6.2.3 [N]
    # assumed
    m_bolster=2250.0, I_bolster=(400.0, 100.0, 400.0),
    m_arm=60.0, I_arm=(1.0, 2.0, 2.0), arm_length=0.45,
    bogie_half_distance=9.5, wheelbase_half=1.25, primary_half_gauge=1.0,
    secondary_half_gauge=1.23, r0=0.46, z_frame=0.6, z_bolster=0.85, z_secondary=0.75,
    z_body=1.8, z_pivot=0.95, mu=0.4,
    # the sleeper of the flexible track: a B70 concrete sleeper (about 280 kg, 2.6 m long:
    # roll inertia m L²/12) with its share of rail; the pads at the rails, ±0.75 m (assumed)
    m_sleeper=300.0, I_sleeper=(170.0, 30.0, 170.0), rail_offset=0.75,
)
#: Fig. 19 read as printed (the former default, a plausible alternative): the bushing's
#: C^tArm = 1e6 N s/m and 1e5 N m s/rad as viscous dampers, the primary spring's d_xx = d_yy
#: = 6e4 N s/m, the secondary longitudinal dampers of Fig. 19 (item 5: 500 N s/m);
#: ``dict(PARAMETERS, **FIG19_AS_PRINTED)``
FIG19_AS_PRINTED = dict(arm_d=(1e6, 1e6, 1e6, 1e5, 10.0, 1e5), elastomer_d=(6e4, 6e4, 0.0),
                        longitudinal_damping=500.0)
#: Velocity tolerances (fmbs.simulate's atol_v, m/s and rad/s): 1e-5 for the vehicle; 1e-3 for
#: the sleepers, whose modes of about 550 Hz on the Hertz contacts (ζ ≈ 0.5) set the step with
#: 1e-5 while their nm vibrations are no output. Measured over 1 s at 300 km/h (scenario 3)
#: against runs at rtol 1e-7, atol 1e-9 (errors as RMS of σ / largest of the range, the worst
#: channel; with the track frames still driven bodies, then at 1e-3 too): bearings 2257 steps
#: instead of 5794 with 1e-5 for all, primary-spring forces 1.0 / 1.0 % (1e-5 for all:
#: 0.8 / 1.3 %), wheel loads 5.2 % RMS (4.1 %); elastomers 4372 instead of 5975, trailing-arm
#: bushing forces 0.4 / 0.9 % (0.2 / 0.3 %). The trailing arms' pitch velocities then set the
#: step; 1e-4 rad/s for them halves it again but turned the half-sine run at 392 km/h from
#: σ = −0.29 to +1.28 1/s (validation/ice1_stability.py), so they keep 1e-5. One atol for q
#: and v: 2.2 times the steps again (docs/ice1_coach.md, "Speed").
ATOL_V = {"*": 1e-5, "*sleeper_*": 1e-3}
#: The integrator: GGL, rtol 1e-5, atol 1e-7 and ATOL_V; the numerical differentiation
#: formulas (ndf: 26 % fewer steps than BDF here at the same errors against the tight runs);
#: the Jacobian kept over changes of h and renewed when Newton contracts slower than 0.5 or
#: after 400 steps (the contacts' Jacobian stays good that long: 260 instead of 740 Jacobians
#: over 10 s at 300 km/h, the same steps; docs/ice1_coach.md, "Speed").
SIMULATION = dict(t_end=4.0, formulation="ggl", rtol=1e-5, atol=1e-7, atol_v=ATOL_V, dt_out=0.01,
                  keep_jacobian=True, ndf=True, jacobian_rate=0.5, jacobian_max_age=400,
                  plot=["force/contact_11/lateral_displacement",
                        ["force/primary_11l/wrench:fz", "force/primary_11r/wrench:fz"],
                        ["force/primary_11l/wrench:fy", "force/primary_11r/wrench:fy"]])

#: the uncompensated lateral acceleration the cant is set for [m/s²]: a cant deficiency of
#: 100 mm over the 1.5 m cant base (EN 13803's recommended limit for ballasted track)
LATERAL_ACCELERATION = 0.654
MAX_CANT = 0.160          # [m] EN 13803's recommended maximum on ballasted track
CANT_RATE = 0.050         # [m/s] of the vehicle in a transition (assumed)
#: roll offsets of the roll table [rad]: the finished scenario runs stay within about ±5 mrad of
#: the two-point roll; scenario 2 and the half-sine test at 440 km/h left ±10 mrad (a wheel
#: lifted by 15 mm has rolled by 20 mrad); a run that leaves ±20 mrad ends
#: (contact_validity.validity_event). 0.5 mrad spacing.
ROLL_RANGE = 0.020
ROLL_POINTS = 81
CONTACT_MODELS = ("roll", "roll-continuous", "table")
#: contact model -> the roll table's law of the second point (wheelrail/roll_table.py)
SECOND_POINT = {"roll": "multi-hertz", "roll-continuous": "continuous"}
START = 25.0              # track coordinate of the car centre at t = 0 [m]
FADE_IN = 30.0            # irregularities faded in over the first metres [m]


def wheelset_offsets(p=PARAMETERS):
    """(name, x [m] ahead of the car centre) of the four wheelsets, leading first."""
    a, b = p["bogie_half_distance"], p["wheelbase_half"]
    return (("11", a + b), ("12", a - b), ("21", -a + b), ("22", -a - b))


def wheelset_geometry():
    """S1002 wheels on UIC60 1:40 rails at 1435 mm gauge."""
    return geometry.WheelsetGeometry(profiles.s1002(), profiles.uic60_1in40(), gauge=1.435)


def contact_table():
    """Contact table of S1002 on UIC60 1:40 at 1435 mm gauge (0.1 mm grid, ±12 mm)."""
    return geometry.contact_table(wheelset_geometry(), y_max=0.012, n=241)


@functools.lru_cache(maxsize=2)
def contact_roll_table(table):
    """The roll table (wheelrail/roll_table.py: each wheel's contact off the two-point pose,
    ±20 mrad of roll on 81 points) on the lateral grid of ``table``; built once per table
    (about 6 s)."""
    return roll_table.roll_table(wheelset_geometry(), table, roll_range=ROLL_RANGE,
                                 n_roll=ROLL_POINTS)


# ---------------------------------------------------------------- operating scenarios (§4.1)

@dataclass(frozen=True)
class Scenario:
    """One operating scenario of Table 6: the track, the speed V [m/s], the simulated time
    [s] (the car centre from START to the end of the last section), its Table-6 class and
    share of the track length, and the seed of its irregularities."""

    number: int
    track: Track
    speed: float
    t_end: float
    radii: tuple
    share: float
    seed: int


def cant_for(radius, speed):
    """Cant [m] that leaves LATERAL_ACCELERATION uncompensated at ``speed`` [m/s] on
    ``radius`` [m] (a_q = V²/R − g u/1.5, EN 13803), between 0 and MAX_CANT."""
    u = (speed**2 / abs(radius) - LATERAL_ACCELERATION) * 1.5 / G
    return float(np.clip(u, 0.0, MAX_CANT))


def _curve(radius, speed, length, lead=60.0):
    """Transition in, curve of ``length``, transition out, straight ``lead`` [m]; the cant
    raises the outer rail (u > 0 for a left curve, R > 0; wheelrail.track)."""
    u = cant_for(radius, speed) * np.sign(radius)
    ramp = max(30.0, abs(u) * speed / CANT_RATE)
    return [Transition(ramp, radius_end=radius, cant_end=u), Curve(length, radius, cant=u),
            Transition(ramp, radius_start=radius, cant_start=u), Straight(lead)]


def scenario(k, *, short=False):
    """Scenario ``k`` (1–3) of Table 6 (§4.1; the track figures carry no numbers, so the
    layout is built from the text):

    1. R < 1500 m, 0–80 km/h (depot, stations): left 300 m and right 800 m curves at a constant
       80 km/h, the top of the class (constant speed: traction and braking are not simulated);
    2. 1500 ≤ R < 4500 m at 200 km/h: a left curve of 2000 m;
    3. R ≥ 4500 m at 300 km/h: a left curve of 5000 m.

    Cant from ``cant_for``, transitions at CANT_RATE, ERRI B176 low-level irregularities
    (3–70 m, faded in over FADE_IN). ``short``: the curves cut to a few seconds (tests)."""
    f = 0.25 if short else 1.0
    if k == 1:
        V = 80 / 3.6
        sections = [Straight(START + 30.0), *_curve(300.0, V, 80 * f, 30.0),
                    *_curve(-800.0, V, 80 * f, 40.0)]
        radii, share = (300.0, -800.0), 0.0081
    elif k == 2:
        V = 200 / 3.6
        sections = [Straight(START + 40.0), *_curve(2000.0, V, 300 * f)]
        radii, share = (2000.0,), 0.2387
    elif k == 3:
        V = 300 / 3.6
        sections = [Straight(START + 40.0), *_curve(5000.0, V, 400 * f)]
        radii, share = (5000.0,), 0.7532
    else:
        raise ValueError(f"scenario must be 1, 2 or 3 (Table 6 of GEARBODIES D4.2), got {k!r}.")
    # the run ends when the car centre is 15 m before the end of the sections; the track
    # goes on for the leading wheelset and the track frames' 0.5 s margin
    t_end = (Track(sections).length - START - 15.0) / V
    track = Track([*sections, Straight(0.6 * V + 15.0)])
    return Scenario(k, track, V, t_end, radii, share, seed=100 + k)


def irregular_rails(length, seed, level="low", start=START + 12.0):
    """ERRI B176 rail irregularities (3–70 m) over ``length`` [m]: zero up to ``start`` [m]
    (ahead of the leading wheelset at t = 0, so the run starts on perfect rails in static
    contact), faded in over the next FADE_IN metres."""
    W_min, W_max = irregularities.band_from_wavelengths(3.0, 70.0)
    psds = {c: irregularities.erri_b176(c, level) for c in irregularities.COMPONENTS}
    irr = irregularities.synthesize_rails(psds, length, 0.25, W_min, W_max, seed=seed)
    ramp = np.clip((irr.s - start) / FADE_IN, 0.0, 1.0)
    return replace(irr, values=irr.values * (ramp * ramp * (3 - 2 * ramp))[:, None])


# ---------------------------------------------------------------- the vehicle

def _static_loads(p, adaptation):
    """Static vertical loads [N]: per secondary spring, per axlebox spring (primary), per
    wheel. A trailing arm hangs half on its pivot and half on the axle, so its pivot
    bushing's half goes through the frame into the springs."""
    half_arm = p["m_arm"] * G / 2 if adaptation == "elastomers" else 0.0
    secondary = (p["m_body"] / 2 + p["m_bolster"]) * G / 2
    primary = (p["m_body"] / 2 + p["m_bolster"] + p["m_frame"]) * G / 4 + half_arm
    wheel = primary + half_arm + p["m_wheelset"] * G / 2
    return secondary, primary, wheel


def _check(adaptation, track, carbody="rigid", contact_model="roll"):
    if adaptation not in ADAPTATIONS:
        raise ValueError(f"`adaptation` must be one of {ADAPTATIONS} (GEARBODIES D4.2 §5.2, "
                         f"§5.3), got {adaptation!r}.")
    if track not in TRACKS:
        raise ValueError(f"`track` must be one of {TRACKS}, got {track!r}.")
    if carbody not in CARBODIES:
        raise ValueError(f"`carbody` must be one of {CARBODIES}, got {carbody!r}.")
    if contact_model not in CONTACT_MODELS:
        raise ValueError(f"`contact_model` must be one of {CONTACT_MODELS}, got "
                         f"{contact_model!r}.")


def build_model(adaptation="bearings", *, scenario_number=3, track="flexible", t_end=None,
                speed=None, rails=None, track_geometry=None, p=PARAMETERS, table=None,
                short=False, start=START, carbody="rigid", model=None, contact_model="roll"):
    """The coach running along a track at constant speed.

    By default the track, speed and irregularities are those of ``scenario(scenario_number)``
    (``short`` for the tests' cut curves); ``track_geometry`` (a Track), ``speed`` [m/s] and
    ``rails`` (an IrregularityProfile along the track coordinate, None for perfect rails, or
    "inputs": the rails of each wheelset as four model inputs, :func:`rail_inputs`, zero in
    a run, the excitation of a linearization) override them. The car centre starts at the
    track coordinate ``start`` [m] on the first (straight) section; ``t_end`` [s] lays out
    the track frames (default: the scenario's).
    ``carbody``: "rigid" or "flexible" (:func:`carbody_data`, the model is then named
    ``ice1_coach_<adaptation>_flexible``). ``model``: add the coach to this model (or a view
    of one that prefixes the names, models/ice1_train.py) instead of a new one.
    ``contact_model``: "roll", each wheel's contact exact off the two-point pose from the roll
    table (:func:`contact_roll_table`, wheelrail/roll_table.py), each point its full depth;
    "roll-continuous", the same with the second point's depth shared where the two
    interpenetrations connect (``roll_table.effective_depths``: no force jump where a point
    vanishes, but one point, not two, at the centred wheel's near-conformal tread: the
    start is pressed by :func:`static_approach`);
    or "table", the lateral table's first-order distance (wheelrail/contact.py); with
    ``rails="inputs"`` (a linearization about the centred run) the lateral table is used
    either way."""
    _check(adaptation, track, carbody, contact_model)
    sc = scenario(scenario_number, short=short)
    tr = sc.track if track_geometry is None else track_geometry
    V = sc.speed if speed is None else float(speed)
    if not (np.isfinite(V) and V > 0):
        raise ValueError(f"`speed` must be positive [m/s], got {speed!r}.")
    t_run = sc.t_end if t_end is None else float(t_end)
    if isinstance(rails, str) and rails != "inputs":
        raise ValueError(f"`rails` must be an IrregularityProfile, None or 'inputs', got "
                         f"{rails!r}.")
    if rails is None and track_geometry is None and speed is None:
        rails = irregular_rails(tr.length, sc.seed)
    tab = contact_table() if table is None else table
    rtab = (contact_roll_table(tab) if contact_model in SECOND_POINT and rails != "inputs"
            else None)
    law = SECOND_POINT.get(contact_model, "multi-hertz")
    suffix = "_flexible" if carbody == "flexible" else ""
    m = fmbs.Model(f"ice1_coach_{adaptation}{suffix}", gravity=(0, 0, -G)) if model is None \
        else model
    body = _carbody(m, carbody, p, start, V)
    for k, xb in ((1, p["bogie_half_distance"]), (2, -p["bogie_half_distance"])):
        _bogie(m, body, k, start + xb, xb, V, p, adaptation, track, tr, t_run, tab, rtab, law,
               rails)
    return m


def carbody_data(p=PARAMETERS):
    """FlexibleBodyData of the flexible carbody (models/carbody_fe.py): the beam FE carbody
    with this coach's mass and inertias (I_xx as chosen in the module docstring), Craig–Bampton
    reduced on the two pivots, first vertical bending 9.5 Hz free–free, 2 % modal damping."""
    return carbody_fe.flexible_data(p["m_body"], tuple(p["I_body"]), p["bogie_half_distance"],
                                    p["z_pivot"] - p["z_body"])


def _carbody(m, carbody, p, start, V):
    """The carbody: a rigid body, or the flexible one of :func:`carbody_data` starting in its
    static deflection on the pivots (carbody_fe.static_eta)."""
    if carbody == "rigid":
        return m.add_body("car_body", mass=p["m_body"], inertia=p["I_body"],
                          position=(start, 0, p["z_body"]), velocity=(V, 0, 0))
    data = carbody_data(p)
    return m.add_flexible_body("car_body", data, position=(start, 0, p["z_body"]),
                               velocity=(V, 0, 0),
                               eta=carbody_fe.static_eta(data, p["m_body"] * G))


def _pivot_marker(body, k, xb, z):
    """(carbody marker of pivot ``k`` at (xb, 0, z) [m] from the carbody's CoG, offset [m]
    of the pivot and orientation of the bolster's pivot marker): on the flexible carbody the
    pivot node is displaced and turned by the static deflection; the bogie moves along x
    under it (a load off its pivot would pitch the bolster) and the bolster's marker is
    raised and turned with it, so that the joint is assembled with the bolster level."""
    if not hasattr(body, "data"):
        return body.add_marker(f"pivot_{k}", (xb, 0, z)), np.zeros(3), None
    node = carbody_fe.PIVOT_IDS[k - 1]
    shift, turn = carbody_fe.pivot_pose(body.data, body.eta, node)
    return body.add_marker(f"pivot_{k}", node=node), shift, turn


def stress_bodies(p=PARAMETERS):
    """{"car_body": fmbs.stress.BodyStress} of the flexible carbody (modal stresses, method D
    of Arczewski & Frączek §3) with its two pivot markers, for ``fmbs durability``."""
    from fmbs.stress.recovery import BodyStress

    c = carbody_fe.carbody(p["m_body"], tuple(p["I_body"]), p["bogie_half_distance"],
                           p["z_pivot"] - p["z_body"])
    return {"car_body": BodyStress(c.fe_model, carbody_data(p),
                                   {f"pivot_{k}": n for k, n in c.pivots.items()})}


def _bogie(m, body, k, x, xb, V, p, adaptation, track, tr, t_run, tab, rtab, law, rails):
    """Bolster, frame, two wheelsets of bogie ``k`` (1 front, 2 rear) centred at x [m]."""
    secondary, primary, _ = _static_loads(p, adaptation)
    zp = p["z_pivot"]
    on_body, shift, turn = _pivot_marker(body, k, xb, zp - p["z_body"])
    x += shift[0]   # the bogie under its pivot (a flexible carbody's deflection moves it)
    bolster = m.add_body(f"bolster_{k}", mass=p["m_bolster"], inertia=p["I_bolster"],
                         position=(x, 0, p["z_bolster"]), velocity=(V, 0, 0))
    m.add_revolute(f"pivot_{k}", on_body,
                   bolster.add_marker("pivot", (0, shift[1], zp - p["z_bolster"] + shift[2]),
                                      turn))
    m.add_bushing(f"pivot_damper_{k}", body.marker(f"pivot_{k}"), bolster.marker("pivot"),
                  stiffness=(0, 0, 0, 0, 0, p["pivot_c"]),
                  damping=(0, 0, 0, 0, 0, p["pivot_d"]))
    frame = m.add_body(f"frame_{k}", mass=p["m_frame"], inertia=p["I_frame"],
                       position=(x, 0, p["z_frame"]), velocity=(V, 0, 0))
    shear = p["coil_shear"]
    cx, _, cz = p["secondary_c"]
    dx = p["longitudinal_damping"]   # §5.2, both adaptations (module docstring)
    zs = p["z_secondary"]
    for side, y in (("l", p["secondary_half_gauge"]), ("r", -p["secondary_half_gauge"])):
        m.add_bushing(f"secondary_{k}{side}",
                      frame.add_marker(f"secondary_{side}", (0, y, zs - p["z_frame"])),
                      bolster.add_marker(f"secondary_{side}", (0, y, zs - p["z_bolster"])),
                      stiffness=(cx + shear, shear, cz, 0, 0, 0),
                      damping=(dx, p["secondary_d"][1], p["secondary_d"][2], 0, 0, 0),
                      preload=(0, 0, -secondary, 0, 0, 0))
    # the lateral secondary spring of both sides acts beyond the clearance (§5.1)
    m.add_bump_stop(f"lateral_spring_{k}", frame.add_marker("lateral", (0, 0, zs - p["z_frame"])),
                    bolster.add_marker("lateral", (0, 0, zs - p["z_bolster"])), axis="y",
                    clearance=p["lateral_clearance"], stiffness=2 * p["secondary_c"][1])
    for j, dxw in ((1, p["wheelbase_half"]), (2, -p["wheelbase_half"])):
        name = f"{k}{j}"
        ws = _wheelset(m, name, x + dxw, V, p, adaptation, track, tr, t_run, tab, rtab, law,
                       rails)
        z_axle = float(ws.position[2])
        for side, y in (("l", p["primary_half_gauge"]), ("r", -p["primary_half_gauge"])):
            if adaptation == "bearings":
                box = ws.add_marker(f"box_{side}", (0, y, 0))
                seat = frame.add_marker(f"seat_{j}{side}", (dxw, y, z_axle - p["z_frame"]))
                m.add_bushing(f"primary_{name}{side}", seat, box,
                              stiffness=(*p["primary_c"], 0, 0, 0),
                              damping=(*p["primary_d"], 0, 0, 0),
                              preload=(0, 0, primary, 0, 0, 0))
            else:
                _trailing_arm(m, frame, ws, name, side, x + dxw, dxw, y, V, p, primary,
                              z_axle)


def _trailing_arm(m, frame, ws, name, side, x, dxw, y, V, p, primary, z_axle):
    """The trailing arm of axlebox ``name``/``side`` (§5.3, Fig. 18): a revolute about the
    axle, the 6×6 bushing at its pivot towards the bogie centre and the elastomeric spring and
    bilinear damper above the axle, both to the frame."""
    L = p["arm_length"] * (-np.sign(dxw))   # the pivot lies towards the bogie centre
    arm = m.add_body(f"arm_{name}{side}", mass=p["m_arm"], inertia=p["I_arm"],
                     position=(x + L / 2, y, z_axle), velocity=(V, 0, 0))
    m.add_revolute(f"axlebox_{name}{side}", ws.add_marker(f"axle_{side}", (0, y, 0),
                                                          z_axis=(0, 1, 0)),
                   arm.add_marker("axle", (-L / 2, 0, 0), z_axis=(0, 1, 0)))
    zr = z_axle - p["z_frame"]
    pre = p["prestress"]
    # the arm carries the wheel's load on the spring at its axle end: the pivot none
    m.add_bushing(f"arm_bushing_{name}{side}",
                  frame.add_marker(f"arm_pivot_{name[1]}{side}", (dxw + L, y, zr)),
                  arm.add_marker("pivot", (L / 2, 0, 0)), stiffness=p["arm_c"],
                  damping=p["arm_d"],
                  preload=(-pre * np.sign(L), 0, -p["m_arm"] * G / 2, 0, 0, 0))
    # the spring acts at the axlebox, in line with the pivot, so the prestress pair has
    # no moment on the arm
    m.add_bushing(f"primary_{name}{side}",
                  frame.add_marker(f"seat_{name[1]}{side}", (dxw, y, zr)),
                  arm.add_marker("spring", (-L / 2, 0, 0)),
                  stiffness=(*p["elastomer_c"], 0, 0, 0), damping=(*p["elastomer_d"], 0, 0, 0),
                  preload=(pre * np.sign(L), 0, primary, 0, 0, 0))
    m.add_bilinear_damper(f"primary_damper_{name}{side}", arm.add_marker("damper", (-L / 2, 0, 0)),
                          frame.add_marker(f"damper_{name[1]}{side}", (dxw, y, zr + 0.35)),
                          damping_low=p["damper_low"], damping_high=p["damper_high"],
                          knee_velocity=p["damper_knee"])


def _wheelset(m, name, x, V, p, adaptation, track, tr, t_run, tab, rtab, law, rails):
    """Wheelset ``name`` at the track coordinate x [m] on its own track frame, in elastic
    contact with rigid rails (``track="rigid"``) or with a sleeper on the track bed
    (``track="flexible"``)."""
    r0 = p["r0"]
    frame, motion = add_track_frame(m, tr, V, s0=x, t_end=t_run + 0.5, height=r0,
                                    name=f"track_{name}")
    z_static = float(np.interp(0.0, tab.y, tab.z))
    _, _, wheel = _static_loads(p, adaptation)
    # in static contact: pressed by the Hertz approach of the static wheel load (on the
    # sleeper lowered by its bed's static deflection); rolling without creep
    sink, r_roll = static_contact(tab, wheel)
    if rtab is not None and law != "multi-hertz":
        sink = static_approach(tab, rtab, law, wheel)
    track_marker = frame.marker("contact")
    if track == "flexible":
        track_marker, bed = _sleeper(m, name, frame, x, V, p, wheel)
        sink += bed
    ws = m.add_body(f"wheelset_{name}", mass=p["m_wheelset"], inertia=p["I_wheelset"],
                    spin_axis="y", position=(x, 0, r0 + z_static - sink),
                    velocity=(V, 0, 0), angular_velocity=(0, V / r_roll, 0))
    c = ws.add_marker("c")
    if isinstance(rails, str):   # "inputs" (build_model checks): zero inputs, linearizable
        names = rail_inputs(name)
        for n in names:
            m.add_input(n, 0.0)
        params = contact.pack_table(tab, mu=p["mu"], damping=1e5, track_frame=motion)
        contact_channels.add_contact(m, f"contact_{name}", track_marker, c, params,
                                     rail_inputs=names)
        return ws
    params = contact.pack_table(tab, mu=p["mu"], damping=1e5, irregularities=rails,
                                track_frame=motion, roll_table=rtab,
                                second_point=law if rtab is not None else "multi-hertz")
    contact_channels.add_contact(m, f"contact_{name}", track_marker, c, params)
    return ws


def rail_inputs(name):
    """The names of the model inputs z_left, z_right, y_left, y_right [m] of the rails under
    wheelset ``name`` ("11" … "22") of a model built with ``rails="inputs"``."""
    return tuple(f"{n}_{name}" for n in RAIL_NAMES)


def _sleeper(m, name, frame, x, V, p, wheel):
    """The track under wheelset ``name``: a sleeper (lateral, vertical, roll on a planar joint
    in the track frame's cross-section) on the two rails' pads of GEARBODIES D4.2 §5.3.3
    (``TrackFlexibility``, in parallel at ±``rail_offset``), preloaded by the axle load.
    Returns (its contact marker at the rolling radius above the centre line, the bed's
    static deflection [m])."""
    pads = TrackFlexibility()
    k_v, c_v, a = 2 * pads.k_vertical, 2 * pads.c_vertical, p["rail_offset"]
    load = 2 * wheel + p["m_sleeper"] * G
    sl = m.add_body(f"sleeper_{name}", mass=p["m_sleeper"], inertia=p["I_sleeper"],
                    position=(x, 0, -load / k_v), velocity=(V, 0, 0))
    m.add_planar(f"sleeper_guide_{name}",
                 frame.add_marker("sleeper_plane", z_axis=(1, 0, 0), x_axis=(0, 1, 0)),
                 sl.add_marker("plane", z_axis=(1, 0, 0), x_axis=(0, 1, 0)))
    m.add_bushing(f"track_bed_{name}", frame.add_marker("sleeper_seat"), sl.add_marker("bed"),
                  stiffness=(0, 2 * pads.k_lateral, k_v, k_v * a * a, 0, 0),
                  damping=(0, 2 * pads.c_lateral, c_v, c_v * a * a, 0, 0))
    return sl.add_marker("contact", (0, 0, p["r0"])), load / k_v


def static_contact(tab, wheel_load, E=2.1e11, nu=0.28):
    """(vertical approach [m], rolling radius [m]) of a wheel centred on the track (y = 0 of
    the contact table) under ``wheel_load`` [N]: the Hertz springs (wheelrail.hertz) of its
    first contact and, where the table has one (S1002 on UIC60 1:40 has a second 11 mm away,
    8 µm apart), its second contact, in parallel; the radius is the contacts' mean weighted
    by their normal forces (near-zero net longitudinal creep force at the start)."""
    i = int(np.argmin(np.abs(tab.y)))
    E_star = hertz.effective_modulus(E, nu)
    springs = []
    for tag, gap in (("", 0.0), ("2", tab.gap2_left[i])):
        if not np.isfinite(gap):
            continue
        r = getattr(tab, f"r{tag}_left")[i]
        B = 0.5 * max(getattr(tab, f"kw{tag}_left")[i] - getattr(tab, f"kr{tag}_left")[i],
                      table_columns.MIN_TRANSVERSE_CURVATURE)
        c = np.cos(getattr(tab, f"delta{tag}_left")[i])
        springs.append((hertz.hertz_stiffness(0.5 / r, B, E_star), gap, c, r))

    def loads(d):
        return np.array([K * max(d * c - g, 0.0) ** 1.5 for K, g, c, _ in springs])

    d = brentq(lambda d: loads(d) @ [c for _, _, c, _ in springs] - wheel_load, 0.0, 1e-3,
               xtol=1e-12)
    N = loads(d)
    return float(d), float(N @ [r for *_, r in springs] / N.sum())


def static_approach(tab, rtab, law, wheel_load, E=2.1e11, nu=0.28):
    """Vertical approach [m] of the centred wheelset (y = 0, its two-point roll) on the roll
    table ``rtab`` with the second point's ``law`` (wheelrail/roll_table.py) under
    ``wheel_load`` [N] per wheel: where the element's vertical force at rest is twice the
    load (Brent's root). With "continuous" the near-conformal tread of S1002/UIC60 1:40
    counts as one point, so the approach is 58 µm where :func:`static_contact`'s two points
    give 46 µm."""
    p = contact.pack_table(tab, mu=0.4, damping=0.0, E=E, nu=nu, creep="linear",
                           roll_table=rtab, second_point=law)
    z0, phi0 = float(np.interp(0.0, tab.y, tab.z)), float(np.interp(0.0, tab.y, tab.roll))
    w, out = np.zeros(6), np.zeros((2, contact.N_OUT))

    def excess(d):
        contact.evaluate(np.array([0.0, 0.0, z0 - d, phi0, 0.0, 0.0]), np.zeros(9), p, w, out)
        return w[2] - 2.0 * wheel_load

    return float(brentq(excess, 0.0, 1e-3, xtol=1e-12))


def degrees_of_freedom(system):
    """Degrees of freedom of ``system``: 6 per body (with the spins) less the constraint rows
    of joints, drivers and rigid contacts."""
    return int(system.nv - system.n_constraints)


# ---------------------------------------------------------------- stability (§5.2, §5.3.4)

#: track coordinate [m] where the half-sine deviation of ``stability_build`` starts: 3.5 m
#: ahead of the leading wheelset (at 21.5 m with the trailing one at 0)
DEVIATION_START = 25.0
#: longitudinal stiffness [N/m] and damping [N s/m] of the drawbar of ``stability_build``
#: (assumed: the coupler to the train; the coach's 52 t then have a 0.7 Hz surge mode with
#: ζ ≈ 0.2; the rolling resistance, ~30 N, stretches it by ~30 µm)
DRAWBAR = (1e6, 1e5)


def stability_build(adaptation, p=PARAMETERS, track="rigid", carbody="rigid"):
    """The ``build(speed, irregularities, t_end)`` of ``wheelrail.stability`` for the coach
    in ``adaptation`` with the parameters ``p``: straight track, the ``IrregularityProfile``
    given as the rails (None: perfect rails), the trailing wheelset at track coordinate 0
    (so every wheelset has passed a deviation that ends at s once the trailing track frame
    has: ``run_over_deviation(build, V, start=DEVIATION_START)``); "inputs" as the rails:
    the rails as model inputs (:func:`build_model`), for a linearization. ``carbody`` as in
    :func:`build_model`."""
    _check(adaptation, track, carbody)
    table = contact_table()
    # the trailing wheelset at s = 0 (1 cm on: a flexible carbody's static deflection moves
    # the bogies' pivots by a fraction of a mm along x)
    start = p["bogie_half_distance"] + p["wheelbase_half"] + (0.01 if carbody != "rigid" else 0)

    def build(speed, irregularities, t_end):
        V = float(speed)
        if not (np.isfinite(V) and V > 0):
            raise ValueError(f"stability_build: `speed` must be positive [m/s], got {speed!r}.")
        length = 2 * start + V * (float(t_end) + 1.0) + 10.0
        m = build_model(adaptation, track=track, t_end=t_end, speed=V, rails=irregularities,
                        track_geometry=Track([Straight(length)]), p=p, table=table,
                        start=start, carbody=carbody)
        # the drawbar: holds the car body at the leading track frame's speed against the
        # rolling resistance, so that a steady motion exists (longitudinal only); on the
        # flexible carbody it pulls at the front pivot (a node), above the leading bogie
        if carbody == "rigid":
            lead = m.body("track_11").add_marker("drawbar", (-start, 0.0, p["z_body"]))
            car = m.body("car_body").add_marker("drawbar")
        else:
            lead = m.body("track_11").add_marker(
                "drawbar", (-p["wheelbase_half"], 0.0, p["z_pivot"] - p["r0"]))
            car = m.body("car_body").marker("pivot_1")
        m.add_bushing("drawbar", lead, car, stiffness=(DRAWBAR[0], 0, 0, 0, 0, 0),
                      damping=(DRAWBAR[1], 0, 0, 0, 0, 0))
        return m

    return build
