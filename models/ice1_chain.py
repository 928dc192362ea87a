"""The main job: the ICE-1 coach with the flexible carbody (models/ice1_coach.py,
``carbody="flexible"``, models/carbody_fe.py) from model to damage, as issue 16's "the main job
becomes the chain": model → static balance (the coach starts in it: preloads and the carbody's
static deflection) → run → stresses at the hot spots (modal stresses, method D of Arczewski &
Frączek §3) → damage and life in km (examples/durability_ice1.toml)::

    fmbs run models/ice1_chain.py && fmbs durability examples/durability_ice1.toml

The run: adaptation 1 (bearings) at 300 km/h on the straight start of scenario 3 of GEARBODIES
D4.2 Table 6 (ERRI B176 low-level irregularities faded in over the first 30 m), T_END seconds,
output every 2 ms (20 points per cycle of the 9.5 Hz bending mode, so that rainflow sees its
peaks), the continuous law of the second contact point (``CONTACT_MODEL``). Time (a quiet
two-core machine, an empty kernel cache, README "Set-up"): ``fmbs run`` 91 s, of which the run
7.2 s (1738 steps, 80 rejected, 24 Jacobians, with ice1_coach.SIMULATION's options and the
moving track frames); ``fmbs durability`` (both conditions of the example) 17 s: 1 min 48 s
against issue 16's 2-minute target; warm, ``fmbs run`` 9 s (the run 1.1 s) and ``fmbs
durability`` 11 s. Result: worst
location node 15 y−z− (a sole-bar fibre), 7.7e-11 per km of service, life 1.3e10 km
(multi-Hertz law: 5.2e-11 per km); the time run's damage is within 0.13 % of a run at rtol
1e-7, atol 1e-9 (84 050 steps; with the track frames as driven bodies).
"""

import numpy as np

from models import ice1_coach as coach

T_END = 1.0   # [s] 83 m at 300 km/h
#: the wheel–rail contact (ice1_coach.CONTACT_MODELS): the continuous law of the second
#: contact point, as the scenario runs of validation/ice1_coach.py (the multi-Hertz law drops
#: a second point's load at once where that point vanishes: a 51 kN jump on this tread)
CONTACT_MODEL = "roll-continuous"


def build_model(t_end=None):
    """The flexible coach of scenario 3 (bearings, the sleeper track), its track frames laid out
    for ``t_end`` [s] (default T_END)."""
    return coach.build_model("bearings", scenario_number=3, carbody="flexible",
                             t_end=T_END if t_end is None else t_end,
                             contact_model=CONTACT_MODEL)


def stress_bodies():
    """{"car_body": BodyStress} for ``fmbs durability`` (ice1_coach.stress_bodies)."""
    return coach.stress_bodies()


SIMULATION = dict(coach.SIMULATION, t_end=T_END, dt_out=0.002,
                  plot=[["body/car_body/modal_coordinates:eta1"],
                        ["force/primary_11l/wrench:fz", "force/primary_11r/wrench:fz"],
                        "force/contact_11/lateral_displacement"])


#: the covariance condition's defaults: GEARBODIES D4.2 Table 6 class 3 (300 km/h), ERRI B176
LINEAR_SPEED_KMH = 300.0
LINEAR_LEVEL = "low"
#: [m] the shortest rail wavelength the Lyapunov route's transport delays follow exactly
#: (2π V / 1.2 m = 291 rad/s, 46 Hz, at 200 km/h: Padé orders 12 and 52 for the 2.5 m and
#: 16.5 m steps between the wheelsets). With 3 m (the runs' band, ice1_coach.irregular_rails)
#: the stresses' m4 from the covariance is 1.3 % off its PSD (exact delays), and fmbs
#: durability refuses it; below 1.2 m the 16.5 m step needs more than 60 orders.
LINEAR_WAVELENGTH = 1.2
#: fixed-point tolerance of the harmonic balance (relative RMS of the contacts' lateral motion)
LINEAR_TOL = 1e-3


def rail_excitation(speed_kmh=LINEAR_SPEED_KMH, level=LINEAR_LEVEL):
    """ERRI B176 rails (vertical level, alignment, cross level, gauge; ``level`` "low" or
    "high") under the four wheelsets of a coach built with ``rails="inputs"``, each wheelset
    delayed by its distance behind the leading one, at ``speed_kmh`` [km/h]."""
    from fmbs.linear import spectra
    from fmbs.linear.excitation import rail_excitation as excite
    from wheelrail import irregularities as irr

    psds = {c: spectra.rational_psd(irr.erri_b176(c, level)) for c in irr.COMPONENTS}
    offsets = coach.wheelset_offsets()
    wheelsets = [(offsets[0][1] - x, dict(zip(coach.RAIL_NAMES, coach.rail_inputs(name))))
                 for name, x in offsets]
    return excite(psds, wheelsets, speed_kmh / 3.6, shortest_wavelength=LINEAR_WAVELENGTH)


def linear_condition(speed_kmh=LINEAR_SPEED_KMH, level=LINEAR_LEVEL):
    """(LinearSystem, Excitation) of the covariance condition of ``fmbs durability``: the
    flexible coach (adaptation 1, the sleeper track) in steady motion on straight track at
    ``speed_kmh`` [km/h] (``ice1_coach.stability_build``: the drawbar holds the speed),
    linearized with the rails as inputs and the carbody's load outputs
    (fmbs.stress.linear_loads.body_load_outputs), each wheel–rail contact by the Gaussian
    describing function of its geometry at the RMS of the wheelset's lateral displacement
    relative to the rails (the harmonic balance of Dietz et al. §4, fmbs.linear.statistical),
    under :func:`rail_excitation` (the Padé delays of the Lyapunov route accurate to its
    bandwidth)."""
    from fmbs.linear.statistical import statistical_linearization
    from fmbs.linear.steady import steady_state
    from fmbs.stress.linear_loads import body_load_outputs

    if not (isinstance(speed_kmh, (int, float)) and np.isfinite(speed_kmh) and speed_kmh > 0):
        raise ValueError(f"linear_condition: `speed_kmh` must be positive [km/h], got "
                         f"{speed_kmh!r}.")
    V = speed_kmh / 3.6
    build = coach.stability_build("bearings", track="flexible", carbody="flexible")
    s = build(V, "inputs", 1.0).finalize()
    steady = steady_state(s, s.q0, s.v0)
    ex = rail_excitation(speed_kmh, level)
    amplitudes = {f"contact_{n}": {f"force/contact_{n}/lateral_displacement": 1.0,
                                   f"y_left_{n}": -0.5, f"y_right_{n}": -0.5}
                  for n, _ in coach.wheelset_offsets()}
    sl = statistical_linearization(
        s, steady.q, steady.v, ex, amplitudes, outputs=body_load_outputs("car_body"),
        tol=LINEAR_TOL)
    return sl.linear, ex
