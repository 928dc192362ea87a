"""Critical speeds of the ICE-1 coach (models/ice1_coach.py) against GEARBODIES D4.2 §5.2 and
§5.3.4: nonlinear by the half-sine test, linear by root locus, and the effect of the two
adaptation-1 changes (the paper's Fig. 14 against Fig. 17).

- Half-sine test (§5.3.4, adaptation 2, "elastomers"): the coach runs over a half-sine lateral
  deviation of both rails, 20 m wavelength and 15 mm amplitude (wheelrail.stability), at
  100 m/s (stable in the paper) and 109 m/s (unstable); the growth rate σ [1/s] of the angle
  of attack of each wheelset after the deviation decides (σ < 0: stable; a run whose
  wheelset leaves the contact table, FLANGE_CLIMB, has climbed the flange and is unstable).
  The nonlinear critical speed is bisected between a stable and an unstable speed to
  ``NONLINEAR_TOL`` and interpolated in σ. Fig. 24 (angle of attack of the four wheelsets at
  the two speeds) as a PNG.
- Linear critical speed: the steady running on perfect track linearized at the speeds of
  ``GRID`` (wheelrail.stability.steady_linearization), the roots tracked by MAC
  (fmbs.linear.stability.root_locus), the first crossing of an oscillatory mode's damping
  ratio to negative bisected to ``LINEAR_TOL``. Only oscillatory modes count: the paper's
  criterion (§5.3.4) is "undamped oscillations of any of the wheelsets or undamped yaw
  oscillations of the carbody"; the base model (no coil shear) has a real divergent root,
  the lateral drift of the carbody inside the free secondary clearance, which the stops
  bound and which is no hunting.
- Adaptation 1 (§5.2, "bearings"): the base model (coil shear 0, longitudinal dampers
  500 N s/m), each change alone, and the adapted model (25 000 N/m, 260 000 N s/m).

Measured (S1002/UIC60 1:40, linearized at y = 0; figures in result.json):

- Adaptation 1, linear: base 337 km/h (bogie lateral hunting, 6.5 Hz), coil shear alone
  339 km/h, longitudinal dampers alone 377 km/h, both 379 km/h (bogie hunting, 4.9 Hz; this
  version's runs, which linearize the roll table's contact: 336, 337, 375, 377 before). The
  paper's pattern (Fig. 14: "in the range of" 300 km/h; Fig. 17: higher) holds, and the
  dampers make the difference: the bogie's yaw damping (§5.2) is d_p = 4e6 N m s/rad in
  series with 2 a² d_x, a = 1.23 m: 1.5 kN m s/rad with d_x = 500 N s/m, 657 kN m s/rad with
  260 kN s/m; 25 kN/m of coil shear beside the 0.35 MN/m beyond the clearance barely counts.
- Adaptation 2, linear (the readings of Fig. 19: models/ice1_coach.py, "Data choices"):
  the default ("elastomers": bushing damping of a rubber of loss factor 0.1, the primary
  spring undamped but vertically as §6.2.3 says, the §5.2 yaw dampers) 429 km/h (bogie
  lateral hunting, frames and wheelsets, 6.7 Hz), above the paper's 360 (stable) – 392
  (unstable) km/h, which are nonlinear. Fig. 19 as printed ("elastomers_fig19": the
  bushing's C^tArm = 1e6 N s/m viscous, d_xx = d_yy = 6e4 N s/m in the spring, the 500 N
  s/m secondary dampers of item 5) 160 km/h (rear bogie hunting, 2.9 Hz); with the §5.2
  dampers only 176 km/h ("elastomers_fig19_dampers"): the viscous bushing (c ω/k = 7.5 at
  6 Hz, no elastomer) ties the wheelsets' lateral and yaw motion to the frames and no yaw
  damping saves it. The default without the §5.2 dampers ("elastomers_no_dampers") 289 km/h:
  the soft guidance (yaw stiffness of the wheelset in the frame 1.92e7 N m/rad against
  1.04e8 in adaptation 1) needs the yaw damping of the bogie, as adaptation 1 does less.
- Adaptation 2, half-sine: the 15 mm, 20 m deviation at 100 m/s moves the rails 15 mm sideways in
  50 ms (14.8 m/s²) and drives the leading wheelset onto its flange. With each wheel's contact
  from the roll table (wheelrail/roll_table.py, exact off the two-point pose) the coach recovers
  at 360 km/h (σ = −0.31 1/s) and at 392 km/h (σ = −0.31 1/s), and the bisection finds the
  nonlinear critical speed at 406 km/h (398 and 404 stable, σ = −0.25 and −0.31; 410, 416 and
  440 km/h unstable, +0.45, +0.34, +1.07; 5.8 Hz; 86 s of wall time for the eight runs,
  summed, beside another process on the second core, with the coach's integrator options
  (with NDF and the default Jacobian renewal the run at 404 km/h was unstable, +1.89, and
  the bracket 398–404 km/h: near the critical speed one run's verdict follows small changes
  of the integration); with the ±20 mrad table, which the multi-Hertz law of the
  second point keeps: the continuous law linearizes differently at the centred wheel,
  wheelrail/roll_table.py). The paper: stable at 360, unstable at 392 km/h. The contact's
  first-order distance of the lateral table, used before, let the leading wheelset sink into the
  rail at its flange during the deviation from 216 km/h on; a run that rolls a wheelset beyond the
  roll table still ends (`nonlinear_critical` then narrows the speeds between the last stable run
  and the lowest such one).
- Conicity: the linearization at y = 0 sees the local slope of the table, λ0 = 0.111
  (S1002 on UIC60 1:40 has two-point contact within ±0.2 mm of the centre); the 15 mm
  deviation drives the wheelsets to amplitudes where the harmonic conicity is 0.37 (1 mm),
  0.23 (2 mm), 0.19 (3 mm) (wheelrail/conicity.py): the nonlinear runs see a stiffer
  kinematic coupling than the linear model, one reason for a subcritical Hopf bifurcation
  (the nonlinear critical speed below the linear one; Polach, "On non-linear methods of
  bogie stability assessment using computer simulations", 2006: the amplitude-dependent
  equivalent conicity and the two critical speeds).
- The decision of a run is the sign of σ (wheelrail.stability.decay): a run that settles on
  a small limit cycle has σ near 0, so close to the nonlinear critical speed the sign (and
  the interpolated speed) is uncertain by about the bracket NONLINEAR_TOL.

Results go to out/validation/ice1_stability/result.json; the linear results of each case
(linear.json) and every half-sine run (runs.json) are cached there and reused unless
``--rerun``; the PNGs go there too.

    python -m validation.ice1_stability [--json] [--rerun] [--nonlinear-adaptation-1]
"""

import argparse
import hashlib
import json
import time
from pathlib import Path

import numpy as np

import fmbs
from fmbs.linear.modes import modes
from fmbs.linear.stability import root_locus
from fmbs.linear.statespace import StateSpace
from models import ice1_coach
from validation.code_key import model_digests
from wheelrail import conicity, contact, contact_validity
from wheelrail.stability import (
    ANGLE_OF_ATTACK,
    OUTPUT_STEP,
    _deviation_end,
    alignment_deviation,
    decay,
    steady_linearization,
)

OUT = Path("out/validation/ice1_stability")
#: the cases: (adaptation, changes to ice1_coach.PARAMETERS)
CASES = {
    "elastomers": ("elastomers", {}),
    "adapted": ("bearings", {}),
    "base": ("bearings", dict(coil_shear=0.0, longitudinal_damping=500.0)),
    "coil_shear_only": ("bearings", dict(longitudinal_damping=500.0)),
    "damping_only": ("bearings", dict(coil_shear=0.0)),
    # adaptation 2: Fig. 19 as printed (the former default), and each of its two changes
    "elastomers_fig19": ("elastomers", ice1_coach.FIG19_AS_PRINTED),
    "elastomers_fig19_dampers": ("elastomers", dict(ice1_coach.FIG19_AS_PRINTED,
                                                    longitudinal_damping=260000.0)),
    "elastomers_no_dampers": ("elastomers", dict(longitudinal_damping=500.0)),
}
#: speeds of the root locus [m/s] (72–540 km/h)
GRID = np.arange(20.0, 151.0, 10.0)
#: tolerances of the bisections [m/s]
LINEAR_TOL, NONLINEAR_TOL = 0.5, 2.0
#: speeds of the paper's half-sine runs (§5.3.4, Fig. 24) [m/s]
PAPER_SPEEDS = (100.0, 109.0)
#: track run after the deviation's end [m]: of the paper's two runs (≥ 5 hunting cycles) and
#: of the bisection's (≥ 3 cycles at 3 Hz above 40 m/s; the runs take ~10 min each on the
#: shared machine)
RUN_AFTER, BISECTION_RUN_AFTER = 80.0, 50.0
#: integration of the half-sine runs (the coach's own settings, models/ice1_coach.py, on the
#: rigid track: its velocity tolerances but the sleepers')
SIMULATION = dict(formulation="ggl", rtol=1e-5, atol=1e-7, keep_jacobian=True, ndf=True,
                  jacobian_rate=ice1_coach.SIMULATION["jacobian_rate"],
                  jacobian_max_age=ice1_coach.SIMULATION["jacobian_max_age"],
                  atol_v={k: v for k, v in ice1_coach.ATOL_V.items() if "sleeper" not in k})
#: wheelset lateral displacement on the track [m] past which a run has climbed the flange:
#: the end of the contact table (ice1_coach.contact_table), where the contact angle of
#: S1002 on UIC60 1:40 is down to 39° from its 70° at 6.4 mm; such a run counts as unstable
FLANGE_CLIMB = 0.012
#: first bracket [km/h] of the nonlinear bisection per case: the paper's unstable speed (which
#: the roll-table contact runs stable) and the linear critical speed's neighbourhood; each end
#: is run and checked (lowered or raised until it holds), so it sets the cost, not the result
NONLINEAR_BRACKET_KMH = {"elastomers": (392.0, 440.0)}
#: a root with a damped frequency below this [Hz] is real (not an oscillation)
MIN_FREQUENCY = 1e-3
#: the paper: stable at 360 km/h, unstable at 392 km/h (§5.3.4); base critical speed "in the
#: range of" the 300 km/h of scenario 3 (§5.2, Fig. 14)
PAPER = {"stable_kmh": 360.0, "unstable_kmh": 392.0, "base_kmh": 300.0}


def _build(case):
    adaptation, changes = CASES[case]
    return ice1_coach.stability_build(adaptation, dict(ice1_coach.PARAMETERS, **changes))


def fingerprint(case):
    """The key of ``case``'s cached results: its adaptation and parameters
    (ice1_coach.PARAMETERS with its changes), the code of models/ice1_coach.py and of the
    wheel–rail package (validation/code_key.py) and the settings of the runs here; a cached
    result with another fingerprint is recomputed."""
    adaptation, changes = CASES[case]
    p = dict(ice1_coach.PARAMETERS, **changes)
    settings = (adaptation, sorted((k, repr(v)) for k, v in p.items()),
                model_digests(ice1_coach), list(GRID), LINEAR_TOL, sorted(SIMULATION.items()),
                OUTPUT_STEP, ice1_coach.DEVIATION_START)
    return hashlib.sha256(repr(settings).encode()).hexdigest()[:16]


# ---------------------------------------------------------------- linear

def _least_oscillatory(damping, frequency):
    """(ζ, column) of the least damped oscillatory root (Im λ > 0) of each row."""
    z = np.where(frequency > MIN_FREQUENCY, damping, np.inf)
    k = np.argmin(z, axis=-1)
    return np.take_along_axis(z, k[..., None], -1)[..., 0], k


def _margin(build, V):
    """(ζ, frequency [Hz], description) of the least damped oscillatory mode at V [m/s]."""
    md = modes(steady_linearization(build, V))
    z = np.where((md.frequency > MIN_FREQUENCY) & (np.asarray(md.kind) != "zero"),
                 md.damping, np.inf)
    k = int(np.argmin(z))
    return float(z[k]), float(md.frequency[k]), md.describe(k)


def _unit_rows(maps):
    """The rows of ``maps`` (nv × n) that are the unit vectors e_0 … e_{n−1}: the system's
    coordinates that are the states (the null-space basis is the identity on them)."""
    rows = []
    for j in range(maps.shape[1]):
        unit = np.flatnonzero(np.isclose(maps[:, j], 1.0)
                              & np.isclose(np.abs(maps).sum(axis=1), 1.0))
        rows.append(int(unit[0]))
    return np.array(rows)


def in_states_of(lin, ref):
    """``lin`` (a LinearSystem) in the states of ``ref`` (one of the same System at another
    speed), a StateSpace with n_position and kinetic: the coordinate partitioning
    (fmbs.linear.linearize.null_space) may pick other independent coordinates at another
    point, so x_ref = T x with T the rows of lin's position and velocity maps at ref's state
    coordinates, A_ref = T A T⁻¹, T_b,ref = T_v⁻ᵀ T_b T_v⁻¹ (a similarity: the eigenvalues
    are kept)."""
    if list(lin.states) == list(ref.states):
        return lin
    n_p = ref.n_position
    Tp = lin.position_map[_unit_rows(ref.position_map)]
    Tv = lin.velocity_map[_unit_rows(ref.velocity_map)]
    T = np.block([[Tp, np.zeros((n_p, Tv.shape[1]))], [np.zeros((Tv.shape[0], Tp.shape[1])), Tv]])
    A = T @ lin.A @ np.linalg.inv(T)
    n = A.shape[0]
    Tv_inv = np.linalg.inv(Tv)
    ss = StateSpace(A, np.zeros((n, 0)), np.eye(n), np.zeros((n, 0)), list(ref.states), [],
                    list(ref.states))
    ss.n_position = n_p
    ss.kinetic = {b: Tv_inv.T @ K @ Tv_inv for b, K in lin.kinetic.items()}
    return ss


def linear_part(case, png=None):
    """Root locus over GRID and the linear critical speed [m/s] of ``case``."""
    build = _build(case)
    t0 = time.perf_counter()
    ref = steady_linearization(build, GRID[0])
    rl = root_locus(lambda V: in_states_of(steady_linearization(build, V), ref), GRID,
                    parameter="speed")
    if png is not None:
        from matplotlib.figure import Figure

        from fmbs.files import replaced_atomically

        fig = Figure(figsize=(11.0, 4.5))
        axes = fig.subplots(1, 2)
        rl.plot(axes=axes, unit="m/s")
        axes[0].set_xlim(-40.0, 15.0)   # the hunting and carbody modes
        axes[0].set_ylim(0.0, 12.0)
        fig.tight_layout()
        png.parent.mkdir(parents=True, exist_ok=True)
        with replaced_atomically(png) as tmp:
            fig.savefig(tmp, format="png")
    zeta, col = _least_oscillatory(rl.damping, rl.frequency)
    out = {"speeds_kmh": [float(3.6 * v) for v in GRID],
           "least_damping": [float(z) for z in zeta],
           "least_frequency_hz": [float(rl.frequency[i, c]) for i, c in enumerate(col)]}
    unstable = np.flatnonzero(zeta < 0)
    if unstable.size == 0:
        out.update(critical_speed_kmh=None, mode=f"stable up to {3.6 * GRID[-1]:.0f} km/h")
    elif unstable[0] == 0:
        raise ValueError(f"ice1_stability: case '{case}' is already unstable at "
                         f"{GRID[0]:g} m/s: lower GRID.")
    else:
        i = unstable[0]
        lo, hi, z_lo, z_hi = GRID[i - 1], GRID[i], zeta[i - 1], zeta[i]
        desc = rl.labels[col[i]] if rl.labels else ""
        f_hi = rl.frequency[i, col[i]]
        while hi - lo > LINEAR_TOL:
            mid = 0.5 * (lo + hi)
            z, f, d = _margin(build, mid)
            if z < 0:
                hi, z_hi, f_hi, desc = mid, z, f, d
            else:
                lo, z_lo = mid, z
        v = lo + (hi - lo) * z_lo / (z_lo - z_hi)
        out.update(critical_speed_kmh=float(3.6 * v), bracket_kmh=[3.6 * lo, 3.6 * hi],
                   frequency_hz=float(f_hi), mode=desc)
    out["wall_s"] = time.perf_counter() - t0
    out["fingerprint"] = fingerprint(case)
    return out


# ---------------------------------------------------------------- nonlinear

def half_sine(case, V, runs, *, rerun=False, keep_trace=False, distance=RUN_AFTER):
    """The run of ``case`` over the deviation and ``distance`` [m] beyond it at V [m/s]:
    {"stable", "rate", "channel", "frequency_hz", "wall_s"} (+ "t", "psi" when
    ``keep_trace``), from ``runs`` (the cache) unless ``rerun``."""
    key = f"{case}@{V:.3f}" + ("" if distance == RUN_AFTER else f"/{distance:g}m")
    fp = fingerprint(case)
    if (key in runs and not rerun and runs[key].get("fingerprint") == fp
            and "contact_valid" in runs[key] and (not keep_trace or "t" in runs[key])):
        return runs[key]
    dev = alignment_deviation(ice1_coach.DEVIATION_START)
    end = _deviation_end(dev)
    t_end = (end + distance) / V
    t0 = time.perf_counter()
    system = _build(case)(V, dev, t_end).finalize()
    contacts = [n for f in system.families if f.family == "user" for n in f.names
                if n.startswith("contact_")]
    # the run ends where a wheel rolls beyond the roll table (no verdict) or a wheelset runs
    # off the lateral table (past the flange: a flange climb, unstable)
    events = [contact_validity.validity_event(system, n) for n in contacts]
    events += [contact.table_limit_event(system, n) for n in contacts]
    res = fmbs.simulate(system, t_end, dt_out=OUTPUT_STEP / V, events=events, **SIMULATION)
    times = res.info.get("events") or [[]] * len(events)
    fired = [n for n, t in zip(contacts, times) if len(t)]
    off = [n for n, t in zip(contacts, times[len(contacts):]) if len(t)]
    if fired or off:   # ended early: no decay to measure
        climb = not fired   # off the lateral table: past the flange, unstable
        which = fired[0] if fired else off[0]
        out = {"speed_m_s": V, "stable": False if climb else None, "contact_valid": climb,
               "flange_climb": True if climb else None, "ended_at_s": float(res.t[-1]),
               "wheelset_contact": which, "max_lateral_m": FLANGE_CLIMB if climb else None,
               "rate": None, "channel": None, "frequency_hz": None,
               "wall_s": time.perf_counter() - t0, "fingerprint": fp}
        if keep_trace:
            out["t"] = [float(x) for x in res.t]
            out["psi"] = {c: [float(x) for x in res.channel(c)] for c in res.names()
                          if c.endswith(ANGLE_OF_ATTACK)}
            out["t_deviation_end"] = end / V
        runs[key] = out
        _save(runs, OUT / "runs.json")
        what = "ran off the contact table (flange climb)" if climb else \
            "rolled beyond its roll table"
        print(f"  {case} at {V:.2f} m/s: {which} {what} at {res.t[-1]:.3f} s (deviation "
              f"ends at {end / V:.3f} s)", flush=True)
        return out
    names = [c for c in res.names() if c.endswith(ANGLE_OF_ATTACK)]
    decays = {c: decay(res.t, res.channel(c), end / V) for c in names}
    worst = max(decays, key=lambda c: decays[c].rate)
    after = res.t > end / V   # the rails back on the track centre line for every wheelset
    lateral = max(float(np.abs(res.channel(c)[after]).max()) for c in res.names()
                  if c.endswith("/lateral_displacement"))
    climb = lateral > FLANGE_CLIMB
    out = {"speed_m_s": V, "stable": bool(decays[worst].rate < 0 and not climb),
           "flange_climb": bool(climb), "contact_valid": True, "max_lateral_m": lateral,
           "rate": float(decays[worst].rate), "channel": worst,
           "frequency_hz": float(decays[worst].frequency),
           "rates": {c: float(d.rate) for c, d in decays.items()},
           "wall_s": time.perf_counter() - t0, "fingerprint": fp}
    if keep_trace:
        out["t"] = [float(x) for x in res.t]
        out["psi"] = {c: [float(x) for x in res.channel(c)] for c in names}
        out["t_deviation_end"] = end / V
    runs[key] = out
    _save(runs, OUT / "runs.json")
    print(f"  {case} at {V:.2f} m/s: σ = {out['rate']:+.3g}/s ({worst}), max lateral "
          f"{1e3 * lateral:.1f} mm{' (flange climb)' if climb else ''}, "
          f"{out['wall_s']:.0f} s wall", flush=True)
    return out


def nonlinear_critical(case, v_low, v_high, runs, rerun=False):
    """The nonlinear critical speed [m/s] of ``case`` from the guesses ``v_low`` (lowered by
    ×0.85 until stable) and ``v_high`` (raised by ×1.15 until not stable) [m/s], bisected to
    NONLINEAR_TOL and interpolated in σ (runs of BISECTION_RUN_AFTER beyond the deviation).
    A run that rolls a wheelset beyond its roll table has no verdict: the bisection then
    narrows the speeds between the last stable run and the lowest such one, and reports both
    when no unstable run lies between them."""
    def at(v):
        return half_sine(case, v, runs, rerun=rerun, distance=BISECTION_RUN_AFTER)

    return _bisect(case, at, v_low, v_high)


def _bisect(case, at, v_low, v_high):
    """`nonlinear_critical`'s search for ``case`` with ``at(v)`` the half-sine run at v [m/s]."""
    lo = at(v_low)
    while not lo["stable"]:
        if lo["speed_m_s"] * 0.85 < GRID[0]:
            raise ValueError(f"ice1_stability: '{case}' not stable after the deviation down to "
                             f"{lo['speed_m_s']:.1f} m/s.")
        lo = at(0.85 * lo["speed_m_s"])
    hi = at(max(v_high, 1.05 * lo["speed_m_s"]))
    while hi["stable"]:
        if hi["speed_m_s"] > GRID[-1]:
            return {"critical_speed_kmh": None,
                    "note": f"stable at {3.6 * hi['speed_m_s']:.0f} km/h"}
        lo, hi = hi, at(1.15 * hi["speed_m_s"])
    while hi["speed_m_s"] - lo["speed_m_s"] > NONLINEAR_TOL:
        mid = at(0.5 * (lo["speed_m_s"] + hi["speed_m_s"]))
        if mid["stable"]:
            lo = mid
        else:
            hi = mid
    a, b = lo["speed_m_s"], hi["speed_m_s"]
    if hi["stable"] is None:
        return {"critical_speed_kmh": None, "stable_up_to_kmh": 3.6 * a,
                "beyond_roll_table_kmh": 3.6 * b,
                "note": f"stable up to {3.6 * a:.0f} km/h; at {3.6 * b:.0f} km/h "
                        f"{hi['wheelset_contact']} rolls beyond its roll table at "
                        f"{hi['ended_at_s']:.3f} s (wheelrail/contact_validity.py)"}
    # interpolated in σ; the middle of the bracket when the unstable run climbed the flange
    v = (a + b) / 2 if hi["rate"] is None else a + (b - a) * lo["rate"] / (lo["rate"] - hi["rate"])
    return {"critical_speed_kmh": float(3.6 * v), "bracket_kmh": [3.6 * a, 3.6 * b],
            "channel": hi["channel"], "frequency_hz": hi["frequency_hz"]}


def plot_fig24(traces, path):
    """Fig. 24: the angle of attack of the four wheelsets over time at each speed."""
    from matplotlib.figure import Figure

    from fmbs.files import replaced_atomically

    fig = Figure(figsize=(10.0, 6.5))
    axes = fig.subplots(len(traces), 1, sharex=False)
    for ax, (label, r) in zip(np.atleast_1d(axes), traces.items()):
        for c, psi in r["psi"].items():
            ax.plot(r["t"], 1e3 * np.asarray(psi), lw=0.9, label=c.split("/")[-2])
        ax.axvline(r["t_deviation_end"], color="k", lw=0.6, ls="--")
        ax.set_ylabel("angle of attack ψ [mrad]")
        state = {True: "stable", False: "unstable", None: "beyond the roll table"}[r["stable"]]
        rate = "σ —" if r["rate"] is None else f"σ = {r['rate']:+.3g} 1/s"
        ax.set_title(f"{label}: {rate} ({state})", fontsize="small", loc="left")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small", loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("t [s] (dashed: the trailing wheelset leaves the "
                                       "deviation)")
    fig.tight_layout()
    with replaced_atomically(path) as tmp:
        fig.savefig(tmp, format="png")


# ---------------------------------------------------------------- the table's conicity

def kinematic_reference(V):
    """Klingel's frequency [Hz] at V [m/s] of the wheelset alone and of the rigid bogie of
    wheelbase 2a (L_b = L_w √(1 + (a/e0)²), Wickens; the primary suspension stiff against
    the creep forces), with the local equivalent conicity λ0 = Δr'(0)/2 of the contact table
    (the slope over the table points at ±0.1 mm, the one the linearization at y = 0 sees: the
    two-point contact of S1002 on UIC60 1:40 jumps beyond ±0.2 mm) and e0 = half the
    contact-point distance at y = 0; and λ0, e0."""
    tab = ice1_coach.contact_table()
    i = int(np.argmin(np.abs(tab.y)))
    lam0 = float(0.5 * (tab.delta_r[i + 1] - tab.delta_r[i - 1]) / (tab.y[i + 1] - tab.y[i - 1]))
    e0 = float(0.5 * (tab.yt_left[i] - tab.yt_right[i]))
    r0 = ice1_coach.PARAMETERS["r0"]
    a = ice1_coach.PARAMETERS["wheelbase_half"]
    L_w = float(conicity.klingel_wavelength(lam0, e0, r0))
    L_b = L_w * np.sqrt(1 + (a / e0) ** 2)
    return {"conicity_local": lam0, "e0": e0, "wheelset_hz": V / L_w, "bogie_hz": V / L_b}


# ---------------------------------------------------------------- the whole

def _save(data, path):
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    tmp.replace(path)


def _result(linear, figs, nonlinear):
    """The JSON of ``run`` from the linear results, the paper's half-sine runs and the
    nonlinear critical speeds."""
    a1 = {case: {"linear_kmh": linear[case]["critical_speed_kmh"],
                 "nonlinear_kmh": nonlinear.get(case, {}).get("critical_speed_kmh"),
                 "mode": linear[case]["mode"]} for case in CASES
          if CASES[case][0] == "bearings" and case in linear}
    a2 = {case: {"linear_kmh": linear[case]["critical_speed_kmh"],
                 "nonlinear_kmh": nonlinear.get(case, {}).get("critical_speed_kmh"),
                 "mode": linear[case]["mode"]} for case in CASES
          if CASES[case][0] == "elastomers" and case in linear}
    lin_e = linear["elastomers"]
    ref = kinematic_reference(lin_e["bracket_kmh"][1] / 3.6) if lin_e.get("bracket_kmh") else {}
    return {
        "critical_speed_nonlinear_kmh": nonlinear["elastomers"]["critical_speed_kmh"],
        "critical_speed_linear_kmh": lin_e["critical_speed_kmh"],
        "half_sine": {k: {"stable": r["stable"], "rate": r["rate"], "channel": r["channel"],
                          "frequency_hz": r["frequency_hz"], "flange_climb": r["flange_climb"],
                          "contact_valid": r["contact_valid"],
                          "max_lateral_m": r["max_lateral_m"]} for k, r in figs.items()},
        "adaptation_1": a1,
        "adaptation_2": a2,
        "linear": linear,
        "nonlinear": nonlinear,
        "kinematic_reference": ref,
        "paper": PAPER,
    }


def run(rerun=False, nonlinear_adaptation_1=False):
    """Every figure of the module docstring, written to OUT/result.json; the linear results
    (OUT/linear.json) and the half-sine runs (OUT/runs.json) are reused unless ``rerun``."""
    path = OUT / "result.json"
    runs_path = OUT / "runs.json"
    runs = json.loads(runs_path.read_text()) if runs_path.exists() and not rerun else {}
    linear_path = OUT / "linear.json"
    linear = (json.loads(linear_path.read_text()) if linear_path.exists() and not rerun
              else {})
    linear = {c: v for c, v in linear.items() if c in CASES}
    t0 = time.perf_counter()

    def linear_case(case):
        if linear.get(case, {}).get("fingerprint") != fingerprint(case):
            png = OUT / f"root_locus_{case}.png" if case in ("elastomers", "adapted") else None
            linear[case] = linear_part(case, png)
            _save(linear, linear_path)
            print(f"linear {case}: {linear[case]['critical_speed_kmh']} km/h, "
                  f"{linear[case]['mode']}", flush=True)

    # the paper's adaptation first (its linear case, the half-sine runs and the bisection),
    # the result saved after each further case: a long run reports what it has
    linear_case("elastomers")
    figs = {f"{3.6 * V:.0f}": half_sine("elastomers", V, runs, rerun=rerun, keep_trace=True)
            for V in PAPER_SPEEDS}
    plot_fig24({f"{k} km/h": v for k, v in figs.items()}, OUT / "fig24_angle_of_attack.png")
    cases = ("elastomers", "base", "adapted") if nonlinear_adaptation_1 else ("elastomers",)
    nonlinear = {c: {"critical_speed_kmh": None, "note": "bisection pending"} for c in cases}
    for case in cases:
        linear_case(case)
        # a subcritical Hopf bifurcation: the nonlinear critical speed at or below the linear
        v_lin = (linear[case]["critical_speed_kmh"] or 3.6 * GRID[-1]) / 3.6
        lo, hi = NONLINEAR_BRACKET_KMH.get(case, (0.8 * 3.6 * v_lin, 1.05 * 3.6 * v_lin))
        nonlinear[case] = nonlinear_critical(case, lo / 3.6, hi / 3.6, runs, rerun)
        _save(_result(linear, figs, nonlinear), path)
    for case in CASES:
        linear_case(case)
        result = _result(linear, figs, nonlinear)
        _save(result, path)
    result["wall_s"] = time.perf_counter() - t0
    _save(result, path)
    return result


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--rerun", action="store_true", help="ignore the cached results")
    p.add_argument("--nonlinear-adaptation-1", action="store_true",
                   help="also bisect the nonlinear critical speed of the base and adapted "
                        "adaptation-1 models (~10 half-sine runs near 100 m/s)")
    a = p.parse_args(argv)
    r = run(a.rerun, a.nonlinear_adaptation_1)
    if a.json:
        print(json.dumps({k: v for k, v in r.items() if k != "linear"}, indent=1))
        return
    print("ICE-1 coach, adaptation 2 (elastomers), GEARBODIES D4.2 §5.3.4")
    for k, h in r["half_sine"].items():
        paper = "stable" if float(k) < PAPER["unstable_kmh"] else "unstable"
        state = {True: "stable", False: "unstable", None: "beyond the roll table"}[h["stable"]]
        rate = "σ —" if h["rate"] is None else f"σ = {h['rate']:+.3g}/s"
        climb = ", flange climb" if h["flange_climb"] else ""
        print(f"  half-sine at {k} km/h: {rate}, {state}{climb} (paper: {paper})")
    def kmh(v):
        return "—" if v is None else f"{v:.1f}"

    print(f"  nonlinear critical speed {kmh(r['critical_speed_nonlinear_kmh'])} km/h (paper: "
          f"{PAPER['stable_kmh']:.0f}–{PAPER['unstable_kmh']:.0f})")
    le = r["linear"]["elastomers"]
    print(f"  linear critical speed {kmh(r['critical_speed_linear_kmh'])} km/h: {le['mode']}")
    print("adaptation 2 readings (module docstring)")
    for case, v in r["adaptation_2"].items():
        print(f"  {case:24s} linear {kmh(v['linear_kmh'])} km/h, nonlinear "
              f"{kmh(v['nonlinear_kmh'])} km/h: {v['mode']}")
    print("adaptation 1 (bearings), §5.2 (paper: base near 300 km/h, higher adapted)")
    for case, v in r["adaptation_1"].items():
        print(f"  {case:16s} linear {kmh(v['linear_kmh'])} km/h, nonlinear "
              f"{kmh(v['nonlinear_kmh'])} km/h: {v['mode']}")


if __name__ == "__main__":
    main()
