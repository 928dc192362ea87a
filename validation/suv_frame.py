"""The SUV ladder frame through the chain against the SUV-frame chapter (issue 17):
``python -m validation.suv_frame [--json] [--quick]``, plots in out/validation/suv_frame/.

1. Modes: the free–free modes of models/suv_frame.py's shell frame, MAC-sorted by type
   (suv_frame.classify), against Table 4.1 (calculated column).
2. Vehicle: the frame as a Craig–Bampton body in the vehicle of suv_frame.build, at its static
   equilibrium, on one class D road realisation (suv_frame.road_profiles, left/right coherent)
   at 10 m/s: ``fmbs.simulate`` for T0 + T s, the first T0 = 2 s dropped (the 1 s fade-in and
   the body modes' decay), BodyLoads over the T = 20 s of the chapter's record.
3. Hot spots: ``screen_time`` (range of the signed von Mises stress, method D) over every
   shell node and surface; the N_CANDIDATES first go on.
4. Stress at each candidate, three ways: method C (inertia relief: the quasi-static unit-load
   method with every interface load of the frame), "C16" (method C with only the 16 load
   components of Table 4.3, the chapter's input) and method D (modal, Arczewski & Frączek §3,
   the N_MODES kept modes). σ is the normal stress on the direction of the largest variance
   of σ_D(t) (a critical plane over ``directions()``), its static part included (Goodman
   needs the mean).
5. Fatigue: S–N from R_m = 440 MPa (fatigue.sn_curve_from_tensile_strength, Juvinall's
   estimate), s_logN = 0.1 and 99 % survival (the chapter §4.4.1–4.4.2), continued below the
   knee with its slope (elementary Miner, so that the spectral closed forms apply: Dirlik
   needs one slope); Goodman (MeanStressCorrection("goodman", R_m = 440)); rainflow (ASTM
   E1049) and Miner per location; the ten worst by the damage of RANK_METHOD = C; mileage of
   eq. 4.7, D_i = v t n_i with n_i = 1/damage of the t = 20 s block.
6. Spectral, for methods C and D: ``linearize`` at the equilibrium with the body-load outputs,
   the covariance of the road input (suv_frame.road_excitation, frequency route, order 2) of
   σ = B y (``stress_statespace``; Dietz et al., eq. 7), Dirlik's damage with the Goodman
   factor (1 − σ_m/R_m)^−k of the static mean (exact for a single-slope curve at a constant
   mean); against the time domain's damage of the same σ (``spectral_vs_time_damage``) and
   the variance of the run's σ against the covariance's (``variance_time_vs_covariance``).

Measured (full run, 20 s, mesh 0.07 m, 30 modes; docs/suv_frame.md has the table): modes
23.36, 29.01, 34.68, 49.08 Hz (Table 4.1 within 0.2 %); worst damage per block 3.09e-12 by
method C against Table 4.4's 8.40e-6 (mileage 6.5e10 km against 2.38e4 km; the stress factor
that closes the gap is 6.4, k = 8.01); Dirlik over rainflow, median 0.85 (C, 0.70–1.97) and
0.89 (D, 0.78–1.59) over the ten worst; the variance of the run's σ over the covariance's
0.93–1.01; C against D: dynamic RMS ratio 1.13, difference 48 % (D keeps 30 modes, not the
static shapes at the load patches; with all 112: 1.003 and 2.8 %, static 0.24 MPa, quick
run); C16 has 6 % of D's dynamic stress at these
locations. Wall time 128 s (simulate 93 s); quick run (2 s of road) 38 s of stages
(simulate 19 s) plus the imports.

The suite (tests/validation/test_suv_frame.py) asserts the modes (1 %), the road's variance
and coherence, the static tyre loads, the S–N curve, eq. 4.7 and the critical-plane weights;
the run above is measured here, not asserted (its 2 min exceed the suite's budget). The
mileages are reported beside Table 4.4: the frame's geometry, the body mounts and the stress
concentrations of the chapter's 126 239-element model are unknown (docs/suv_frame.md).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import fatigue
import fmbs
from fmbs.linear.covariance import covariance
from fmbs.linear.linearize import linearize
from fmbs.stress.correction import MeanStressCorrection
from fmbs.stress.frequency_domain import spectral_fatigue, stress_statespace
from fmbs.stress.hotspots import screen_time
from fmbs.stress.linear_loads import body_load_outputs, body_load_statespace
from fmbs.stress.loads import BodyLoads
from fmbs.stress.recovery import BodyStress
from fmbs.stress.stress_matrix import StressMatrix
from fmbs.stress.time_domain import cycle_fatigue
from models import suv_frame as sf

OUT = Path("out/validation/suv_frame")
T0 = 2.0                 # [s] transient dropped
DT_OUT = 0.005           # [s] output step (10 samples per period at 20 Hz)
N_CANDIDATES = 100
RANK_METHOD = "C"        # the quasi-static unit-load method with every interface load
N_WORST = 10
PA_TO_MPA = 1e-6
R_M_MPA = sf.R_M * PA_TO_MPA
SURVIVAL = 0.99
S_LOGN = 0.1
#: Table 4.4 (fatigue mileage [1e4 km] of the ten worst nodes)
PAPER_WORST_DAMAGE = 8.40e-6  # Table 4.4, node 104501, per 20 s block
PAPER_MILEAGE = (2.38, 3.55, 8.79, 13.35, 13.37, 14.09, 56.88, 273.80, 450.80, 623.20)
FULL = {"mesh_size": sf.MESH_SIZE, "duration": sf.DURATION}
QUICK = {"mesh_size": sf.MESH_SIZE, "duration": 2.0}
SIM_TOLERANCES = {"rtol": 1e-4, "atol": 1e-6, "max_order": 2}


def sn_curve():
    """SAPH440 at 99 % survival, amplitude [MPa], elementary Miner (module docstring)."""
    c = fatigue.sn_curve_from_tensile_strength(R_M_MPA, s_logN=S_LOGN).at_survival(SURVIVAL)
    return c.with_lower_branch(c.k_1)


def mileage_1e4km(damage, duration):
    """Fatigue mileage [1e4 km] of eq. 4.7, D_i = v t n_i: the distance v t of one block of
    ``duration`` [s] at SPEED times the n_i = 1/``damage`` blocks to failure."""
    d = np.asarray(damage, float)
    with np.errstate(divide="ignore"):
        return np.where(d > 0.0, sf.SPEED * float(duration) / np.where(d > 0, d, 1.0) / 1e7,
                        np.inf)


def directions(n=12):
    """Unit vectors on a half sphere (n polar × 2n azimuthal steps): the critical planes."""
    out = [(0.0, 0.0, 1.0)]
    for th in np.linspace(np.pi / (2 * n), np.pi / 2, n):
        for ph in np.linspace(0.0, np.pi, 2 * n, endpoint=False):
            out.append((np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)))
    return np.array(out)


def normal_weights(d):
    """Weights w (n_d, 6) of the Voigt components (fmbs.fe.stress.VOIGT: xx yy zz xy yz xz)
    in the normal stress dᵀσd."""
    x, y, z = d.T
    return np.column_stack([x * x, y * y, z * z, 2 * x * y, 2 * y * z, 2 * x * z])


def modes(mesh_size):
    frame = sf.frame_fe(mesh_size=mesh_size)
    t0 = time.perf_counter()
    f, types, macs = sf.free_free_modes(frame, n=10)
    by_type = sf.mac_sorted(f, types, macs)
    return frame, {"fmbs": [by_type[t][0] for t, _, _ in sf.PAPER_MODES],
                   "paper": [c for _, c, _ in sf.PAPER_MODES],
                   "types": [t for t, _, _ in sf.PAPER_MODES],
                   "mac": [by_type[t][1] for t, _, _ in sf.PAPER_MODES],
                   "all_hz": [float(v) for v in f], "all_types": list(types),
                   "frame_mass_kg": frame.mass, "n_dofs": frame.model.n_dofs,
                   "eigensolution_s": time.perf_counter() - t0}


def time_run(frame, data, duration, seed=0):
    """(System of the run, System without road, static q, BodyLoads over [T0, T0 +
    duration], the run, its wall time)."""
    base = sf.build(frame=frame, data=data).model.finalize()
    q_eq = fmbs.static_equilibrium(base).q
    veh = sf.build(frame=frame, data=data, inputs=sf.road_profiles(T0 + duration, seed))
    system = veh.model.finalize()
    t0 = time.perf_counter()
    res = fmbs.simulate(system, T0 + duration, q0=q_eq, dt_out=DT_OUT, **SIM_TOLERANCES)
    wall = time.perf_counter() - t0
    keep = res.t >= T0 - 1e-9
    loads = BodyLoads.from_results(system, res, "frame", times=res.t[keep])
    return system, base, q_eq, loads, res, wall


def stress_matrices(bs, locations, columns):
    """{method: (n_loc, 6, n_y) [MPa per unit y]} of D, C and C16 (module docstring)."""
    keep16 = {f"{mk}.{c}" for mk, c in sf.LOAD_COMPONENTS}
    out = {}
    for method in ("D", "C"):
        S = bs.stress_load_matrix(method, locations)
        B = np.zeros((S.matrix.shape[0], len(columns)))
        idx = {c: k for k, c in enumerate(S.columns)}
        for j, c in enumerate(columns):
            if c in idx:
                B[:, j] = S.matrix[:, idx[c]]
        out[method] = B.reshape(len(locations), len(S.components), -1) * PA_TO_MPA
    wrench = np.array([("." in c) for c in columns])
    C16 = out["C"].copy()
    C16[:, :, wrench & ~np.isin(columns, sorted(keep16))] = 0.0
    out["C16"] = C16
    return out


def fatigue_of(sigma, curve, goodman):
    """Damage of one block of the history ``sigma`` [MPa] (rainflow, Goodman, Miner)."""
    return cycle_fatigue(sigma, curve, goodman).damage


def run(quick=False, seed=0, plots=True):
    cfg = QUICK if quick else FULL
    T = cfg["duration"]
    times = {}
    t0 = time.perf_counter()
    frame, mode_out = modes(cfg["mesh_size"])
    times["modes"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    data = sf.flexible_data(frame, stresses=True)
    times["craig_bampton"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    system, base, q_eq, loads, res, wall = time_run(frame, data, T, seed)
    times["simulate"] = wall
    times["vehicle_total"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    scr = screen_time(data, loads, criterion="range", measure="signed_von_mises")
    cand = scr.locations(N_CANDIDATES)
    bs = BodyStress(frame.model, data, sf.marker_nodes())
    columns = loads.columns()
    y = loads.vector(columns)
    y0 = BodyLoads.at(system, 0.0, q_eq, np.zeros(system.nv), body="frame").vector(columns)[0]
    Bs = stress_matrices(bs, cand, columns)
    W = normal_weights(directions())
    sig = {m: np.einsum("lcy,ty->tlc", B, y) for m, B in Bs.items()}  # (n_t, n_loc, 6)
    var = np.einsum("dc,tlc->tld", W, sig["D"] - sig["D"].mean(axis=0)).var(axis=0)
    best = np.argmax(var, axis=1)  # the critical direction of each location
    w = W[best]  # (n_loc, 6)
    s_dd = {m: np.einsum("lc,tlc->tl", w, s) for m, s in sig.items()}
    curve = sn_curve()
    goodman = MeanStressCorrection("goodman", R_m=R_M_MPA)
    dmg = {m: np.array([fatigue_of(s[:, j], curve, goodman) for j in range(len(cand))])
           for m, s in s_dd.items()}
    times["stress_and_rainflow"] = time.perf_counter() - t0
    order = np.argsort(-dmg[RANK_METHOD])[:N_WORST]
    t0 = time.perf_counter()
    lin = linearize(base, q_eq, np.zeros(base.nv), outputs=body_load_outputs("frame"))
    ss = body_load_statespace(lin, "frame")
    cols = [c for c in columns if c in ss.outputs]
    names = [f"worst{r + 1}" for r in range(len(order))]
    k = curve.k_1
    d_spec, var_ratio, mean_static = {}, {}, {}
    for m in ("C", "D"):
        Bm = np.einsum("lc,lcy->ly", w, Bs[m])[order]  # σ_dd per unit y
        Bw = StressMatrix(Bm[:, [columns.index(c) for c in cols]], cols, names, ["sdd"])
        cov = covariance(stress_statespace(ss, Bw), sf.road_excitation(), "frequency",
                         order=2)
        spec = spectral_fatigue(cov, curve, MeanStressCorrection("none"), duration=T)
        mean_static[m] = Bm @ y0
        factor = (1.0 / (1.0 - mean_static[m] / R_M_MPA)) ** k  # Goodman at the static mean
        d_spec[m] = np.array([spec[f"{n}.sdd"].damage["dirlik"] for n in names]) * factor
        var_ratio[m] = [float(s_dd[m][:, i].var() / spec[f"{n}.sdd"].m["m0"])
                        for i, n in zip(order, names)]
    times["spectral"] = time.perf_counter() - t0
    mileage = {m: mileage_1e4km(d[order], T).tolist() for m, d in dmg.items()}
    for m in d_spec:
        mileage[f"spectral_{m}"] = mileage_1e4km(d_spec[m], T).tolist()
    ratio = {m: [float(d / dmg[m][i]) for d, i in zip(d_spec[m], order)] for m in d_spec}
    dyn = {m: v[:, order] - v[:, order].mean(axis=0) for m, v in s_dd.items()}
    rms_d = np.sqrt(np.mean(dyn["D"] ** 2))
    versus = {m: {"dynamic_rms_difference": float(np.sqrt(np.mean((dyn[m] - dyn["D"]) ** 2))
                                                  / rms_d),
                  "rms_ratio": float(np.sqrt(np.mean(dyn[m] ** 2)) / rms_d),
                  "static_difference_mpa": float(np.abs(s_dd[m][:, order].mean(axis=0)
                                                        - s_dd["D"][:, order].mean(axis=0))
                                                 .max())}
              for m in ("C", "C16")}
    worst_damage = float(dmg[RANK_METHOD][order[0]])
    # damage ∝ σ^k: the stress factor that would give Table 4.4's worst damage (8.40e-6)
    factor_needed = float((PAPER_WORST_DAMAGE / worst_damage) ** (1.0 / k))
    worst = [{"node": int(cand[i].node), "layer": cand[i].layer,
              "nearest_interface": _nearest(frame, cand[i].node),
              "static_mpa": float(mean_static[RANK_METHOD][r]),
              "rms_mpa": float(s_dd["D"][:, i].std())} for r, i in enumerate(order)]
    out = {"modes_hz": mode_out,
           "mileage_1e4km": {"fmbs": mileage[RANK_METHOD], "paper": list(PAPER_MILEAGE),
                             "method": RANK_METHOD, "by_method": mileage},
           "spectral_vs_time_damage": {m: {"dirlik_over_rainflow": r,
                                           "median": float(np.median(r))}
                                       for m, r in ratio.items()},
           "quasi_static_vs_modal": versus,
           "variance_time_vs_covariance": var_ratio,
           "worst_damage_per_block": {"fmbs": worst_damage, "paper": PAPER_WORST_DAMAGE},
           "stress_factor_for_paper_worst": factor_needed,
           "worst_locations": worst,
           "sn_curve": {"k": float(curve.k_1), "ND": float(curve.ND), "SD_mpa": float(curve.SD)},
           "duration_s": T, "mesh_size_m": cfg["mesh_size"], "n_modes": data.n_modes,
           "times_s": times}
    if plots:
        _plots(res, s_dd, order, mode_out, out)
    return out


def _nearest(frame, node):
    """The interface point nearest to FE node ``node`` and its distance [m]."""
    mesh = frame.model.mesh
    xyz = mesh.nodes[int(np.flatnonzero(mesh.node_ids == node)[0])]
    name = min(frame.points, key=lambda k: np.linalg.norm(np.array(frame.points[k]) - xyz))
    return name, float(np.linalg.norm(np.array(frame.points[name]) - xyz))


def _plots(res, s_dd, order, mode_out, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    OUT.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(2, 1, figsize=(8, 6))
    ax[0].plot(res.t, res.channel("force/spring_fl/force"), label="front left spring")
    ax[0].plot(res.t, res.channel("force/tyre_fl/force")[:, 2], label="front left tyre F_z")
    ax[0].set_ylabel("N")
    ax[0].legend()
    i = order[0]
    for m in ("D", "C", "C16"):
        ax[1].plot(np.arange(s_dd[m].shape[0]) * DT_OUT + T0, s_dd[m][:, i], label=m)
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("σ at the worst location [MPa]")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(OUT / "histories.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4))
    k = np.arange(1, N_WORST + 1)
    ax.semilogy(k, out["mileage_1e4km"]["paper"], "ks-", label="Table 4.4")
    for m, v in out["mileage_1e4km"]["by_method"].items():
        ax.semilogy(k[:len(v)], v, "o-", label=f"fmbs {m}")
    ax.set_xlabel("rank")
    ax.set_ylabel("fatigue mileage [1e4 km]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(OUT / "mileage.png", dpi=110)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--quick", action="store_true", help="coarse mesh, 2 s of road")
    a = p.parse_args(argv)
    out = run(quick=a.quick)
    if a.json:
        print(json.dumps(out, indent=1))
    else:
        for key in ("modes_hz", "mileage_1e4km", "spectral_vs_time_damage",
                    "quasi_static_vs_modal", "variance_time_vs_covariance",
                    "stress_factor_for_paper_worst", "times_s"):
            print(f"{key}: {out[key]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
