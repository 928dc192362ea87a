"""The two routes of the main job on one condition: time domain against covariance for the
flexible ICE-1 coach (models/ice1_chain.py: adaptation 1, the sleeper track, the beam FE
carbody) on straight track at 200 km/h over ERRI B176 low-level rails.

- **Time:** ``ice1_coach.build_model`` on a straight track at SPEED_KMH, the rails synthesized
  from the ERRI spectra over the runs' band (3–70 m, ``ice1_coach.irregular_rails``), T_END
  seconds; σ(t) by modal stress recovery (method D of Arczewski & Frączek, §3) at the
  locations, statistics after T_SKIP (the irregularities faded in). The RMS of a record of a
  lightly damped response (the 9.5 Hz bending at 2 %) scatters: its 1-σ error is estimated
  from the variances of N_SEGMENTS segments.
- **Covariance:** ``ice1_chain.linear_condition(200)`` (steady motion, the contacts by the
  Gaussian describing function at the RMS of their lateral motion: the harmonic balance of
  Dietz et al. §4) → the carbody's loads → σ = B y (the same B) → Lyapunov covariance of
  order 2 (Dietz et al., eq. 6–7). The RMS over all wavelengths, and over the run's band
  (V/70 … V/3 Hz), the PSD integrated there.
- **Damage per km:** rainflow on the S–N curve of examples/durability_ice1.toml (EN 1993-1-9
  detail 71, range, k 3 / 5) against Dirlik on the same curve (fatigue.damage_intensity_sn,
  the curve as given), from the covariance's PSD in the run's band and over all of it.
- **Locations:** the N_LOCATIONS hot spots of largest σ range in the time run
  (fmbs.stress.hotspots.screen_time), σ_xx (beam fibres).

    python -m validation.ice1_routes [--json] [--rerun] [--t-end T]

The time run is cached in OUT under the key of its settings.

Measured (10 s run, 8.5 s of record, the main job's contact law, ice1_chain.CONTACT_MODEL =
"roll-continuous", and integrator options, ice1_coach.SIMULATION: 11 524 steps, 9 s wall
beside another process; 14 093 and 19 s with the track frames as driven bodies and BDF; the
covariance 6 s; the six hot spots are sole-bar and cantrail fibres at nodes 13–15):

- σ_xx RMS: time 1.09–1.18 MPa (±0.10–0.14 MPa, 1 σ of the record), covariance in the
  run's band 1.02–1.06 MPa, over all wavelengths 1 % more: the covariance is 0.89–0.95
  (median 0.92) of the time run, within the record's scatter. What remains is the
  linearization: the Gaussian describing function holds each contact at one equivalent
  conicity, where the run sees the two-point contact of S1002 on UIC60 1:40 near the centre
  (a stiffer coupling at small amplitudes, validation/ice1_stability.py).
- Damage per km (range curve, slopes 3 and 5): rainflow 6.3–8.8e-11, Dirlik in the band
  4.3–5.2e-11 (0.57–0.75 of rainflow, median 0.66), over all wavelengths 4.8–5.7e-11: the
  RMS ratio to the power 4–5, as the lower branch's slope 5 makes it.
- The time run used the multi-Hertz law of the roll table (build_model's default) before:
  49 016 steps with ATOL_V and 90 591 with 1e-5 m/s for all velocities, which agreed to
  0.1 % in RMS and 0.5 % in rainflow damage; ratios 0.89 and 0.55–0.59, rainflow
  7.6–9.5e-11 at nodes 14–17. The version before those (54 249 steps) gave 0.88–0.92 and
  0.58–0.90.
- Before the spectral route integrated the curve as given (fatigue.damage_intensity_sn),
  Dirlik continued the slope 3 below the knee: the main job's covariance condition (this
  condition) gave 7.0e-9 per km; on the curve as given it gives 5.6e-11, beside the 300 km/h
  time run's 3.8e-11 (examples/durability_ice1.toml): the factor of 140 between the routes
  was the S–N curve alone.
"""

import argparse
import hashlib
import json
import os
import time
from pathlib import Path

import numpy as np

import fatigue
import fmbs
from fmbs.stress import MeanStressCorrection
from models import ice1_chain
from models import ice1_coach as coach

OUT = Path("out/validation/ice1_routes")
SPEED_KMH = 200.0
T_END = 10.0          # [s] 556 m
T_SKIP = 1.5          # [s] the car centre 83 m in: every wheelset past the fade-in
N_SEGMENTS = 4
N_LOCATIONS = 6
SEED = 202
BAND_M = (3.0, 70.0)  # [m] the wavelengths of ice1_coach.irregular_rails
#: the S–N curve of examples/durability_ice1.toml (EN 1993-1-9 detail 71, on ranges) [MPa]
CURVE = fatigue.SNCurve(k_1=3.0, ND=5e6, SD=52.3, k_2=5.0, quantity="range")
CORRECTION = MeanStressCorrection("none")
DT_OUT = 0.002


def _track_length(t_end, V):
    return coach.START + V * t_end + 0.6 * V + 40.0


def time_model(t_end=T_END):
    """The coach on straight track at SPEED_KMH over the ERRI rails (module docstring)."""
    from wheelrail.track import Straight, Track

    V = SPEED_KMH / 3.6
    L = _track_length(t_end, V)
    return coach.build_model("bearings", carbody="flexible", track="flexible",
                             track_geometry=Track([Straight(L)]), speed=V,
                             rails=coach.irregular_rails(L, SEED), t_end=t_end,
                             contact_model=ice1_chain.CONTACT_MODEL)


def _key(t_end):
    settings = (SPEED_KMH, t_end, SEED, DT_OUT, ice1_chain.CONTACT_MODEL,
                sorted((k, repr(v)) for k, v in coach.SIMULATION.items()),
                Path(coach.__file__).read_bytes(), sorted((k, repr(v)) for k, v in
                                                          coach.PARAMETERS.items()))
    return hashlib.sha256(repr(settings).encode()).hexdigest()[:16]


def time_run(t_end=T_END, rerun=False):
    """(System, Results) of the time run, reused from OUT while its key holds; a new run
    replaces the old file only when it has finished."""
    system = time_model(t_end).finalize()
    path = OUT / f"time_{SPEED_KMH:.0f}kmh.h5"
    key_file = path.with_suffix(".key")
    key = _key(t_end)
    if not (path.exists() and not rerun and key_file.exists()
            and key_file.read_text().strip() == key):
        OUT.mkdir(parents=True, exist_ok=True)
        opts = {k: v for k, v in coach.SIMULATION.items()
                if k in ("formulation", "rtol", "atol", "atol_v", "keep_jacobian", "ndf",
                         "jacobian_rate", "jacobian_max_age")}
        tmp = path.with_suffix(".part.h5")
        fmbs.simulate(system, t_end, dt_out=DT_OUT, out=tmp, **opts)
        os.replace(tmp, path)
        key_file.write_text(key + "\n")
    return system, fmbs.Results.load(path)


def stress_matrix(bs, locations):
    """The method-D StressMatrix [MPa] of σ_xx at ``locations``."""
    from fmbs.stress.stress_matrix import StressMatrix

    M = bs.stress_load_matrix("D", locations, ["xx"])
    labels = [loc.label() for loc in locations]
    return StressMatrix(M.matrix * 1e-6, M.columns, labels, M.components, M.offset * 1e-6)


def segment_rms(x, n=N_SEGMENTS):
    """(RMS of ``x`` about its mean, 1-σ error of it from the scatter of ``n`` segments)."""
    x = np.asarray(x, float) - np.mean(x)
    var = np.array([np.var(s) for s in np.array_split(x, n)])
    rms = float(np.sqrt(np.mean(x**2)))
    return rms, float(np.std(var, ddof=1) / np.sqrt(n) / (2.0 * rms))


def band_psd(cov, name, f_lo, f_hi, n=4001):
    """(f [Hz], one-sided S [unit²/Hz]) of output ``name`` of ``cov`` on [f_lo, f_hi]."""
    f = np.geomspace(f_lo, f_hi, n)
    k = cov.outputs.index(name)
    return f, 2.0 * np.pi * cov.output_psd(2.0 * np.pi * f)[:, k, k].real


def run(t_end=T_END, rerun=False):
    """Every figure of the module docstring."""
    from fmbs.linear.covariance import covariance
    from fmbs.stress import BodyLoads, location_fatigue, spectral_fatigue
    from fmbs.stress.frequency_domain import stress_statespace
    from fmbs.stress.hotspots import screen_time
    from fmbs.stress.linear_loads import body_load_statespace
    from fmbs.stress.stress_matrix import stress_history

    V = SPEED_KMH / 3.6
    t0 = time.perf_counter()
    system, res = time_run(t_end, rerun)
    t_time = time.perf_counter() - t0
    bs = coach.stress_bodies()["car_body"]
    loads = BodyLoads.from_results(system, res, "car_body")
    keep = loads.t >= T_SKIP
    locs = screen_time(bs.data, loads.modal[keep], criterion="range").locations(N_LOCATIONS)
    S = stress_matrix(bs, locs)
    sig = stress_history(S, loads)[keep, :, 0]
    T_rec = float(loads.t[keep][-1] - loads.t[keep][0])
    km = V * T_rec / 1000.0

    t1 = time.perf_counter()
    lin, ex = ice1_chain.linear_condition(SPEED_KMH)
    cov = covariance(stress_statespace(body_load_statespace(lin, "car_body"), S, "MPa"), ex,
                     "lyapunov", order=2)
    full = spectral_fatigue(cov, CURVE, CORRECTION, duration=1.0)
    t_cov = time.perf_counter() - t1
    f_lo, f_hi = V / BAND_M[1], V / BAND_M[0]
    out = {}
    for i, label in enumerate(S.locations):
        name = f"{label}.xx"
        rms, err = segment_rms(sig[:, i])
        f, Sf = band_psd(cov, name, f_lo, f_hi)
        m0, m075, m1, m15, m2, m4 = fatigue.spectral_moments(f, Sf, (0, 0.75, 1, 1.5, 2, 4))
        d_band = fatigue.damage_intensity_sn(CURVE, "dirlik", m0, m2, m4, m1=m1)
        D_time = location_fatigue(sig[:, i:i + 1], ["xx"], CURVE, CORRECTION,
                                  location=label).damage
        out[label] = {
            "rms_MPa": {"time": rms, "time_error": err, "covariance_band": float(np.sqrt(m0)),
                        "covariance_all": float(cov.rms[cov.outputs.index(name)])},
            "damage_per_km": {"time_rainflow": D_time / km,
                              "covariance_band_dirlik": d_band / (V / 1000.0),
                              "covariance_all_dirlik":
                                  full[name].intensity["dirlik"] / (V / 1000.0)}}
    ratio_rms = [v["rms_MPa"]["covariance_band"] / v["rms_MPa"]["time"] for v in out.values()]
    ratio_d = [v["damage_per_km"]["covariance_band_dirlik"] / v["damage_per_km"]["time_rainflow"]
               for v in out.values() if v["damage_per_km"]["time_rainflow"] > 0.0]
    return {"speed_kmh": SPEED_KMH, "record_s": T_rec, "band_hz": [f_lo, f_hi],
            "locations": out,
            "rms_ratio_band_over_time": {"min": min(ratio_rms), "median": float(
                np.median(ratio_rms)), "max": max(ratio_rms)},
            "damage_ratio_band_over_time": ({"min": min(ratio_d), "median": float(
                np.median(ratio_d)), "max": max(ratio_d)} if ratio_d else None),
            "wall_s": {"time_run_or_cache": t_time, "covariance": t_cov}}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m validation.ice1_routes",
                                description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--rerun", action="store_true", help="rerun the cached time run")
    p.add_argument("--t-end", type=float, default=T_END, help="simulated time [s]")
    a = p.parse_args(argv)
    if not a.t_end > T_SKIP + 1.0:
        p.error(f"--t-end must exceed {T_SKIP + 1.0} s (the statistics start at {T_SKIP} s)")
    r = run(a.t_end, a.rerun)
    if a.json:
        print(json.dumps(r, indent=1))
        return
    print(f"ICE-1 coach at {SPEED_KMH:.0f} km/h, straight, ERRI low: {r['record_s']:.1f} s "
          f"of run against the covariance (band {r['band_hz'][0]:.2f}-{r['band_hz'][1]:.1f} Hz)")
    print(f"{'location':28s} {'RMS time':>14s} {'cov band':>9s} {'cov all':>9s}   "
          f"{'D/km time':>10s} {'cov band':>10s} {'cov all':>10s}")
    for label, v in r["locations"].items():
        s, d = v["rms_MPa"], v["damage_per_km"]
        print(f"{label:28s} {s['time']:7.3f}±{s['time_error']:5.3f} "
              f"{s['covariance_band']:9.3f} {s['covariance_all']:9.3f}   "
              f"{d['time_rainflow']:10.3g} {d['covariance_band_dirlik']:10.3g} "
              f"{d['covariance_all_dirlik']:10.3g}")


if __name__ == "__main__":
    main()
