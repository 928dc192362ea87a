"""The bimodal train's side-block friction with the five friction laws of fmbs (Arczewski &
Frączek §4.4, Fig. 10; Nadal's criterion, Fig. 12): models/bimodal_train.py.

The train (two rigid units, the full flexible cistern) runs at SPEED on straight track over a
periodic lateral alignment of both rails (models/bimodal_train.alignment: 4 mm, 10 m, a 1.5 Hz
yaw of the bogies under their adapters). The side blocks of the intermediate bogie 2 (Fig.
10's; the leading bogie 1 in ``--quick``, which meets the alignment first) carry the law
under test (y25_bogie.LAWS: "coulomb" regularised, "coulomb_stiction" as a switched
constraint, "stribeck", "simplified" with the paper's 1e-5 m/s, "microslip"); the other
bogies' blocks the regularised Coulomb law, so that the runs differ in the law alone.

Figures (after the start's transient, t ≥ SETTLE):

- ``side_block_force_peak_N``: the largest longitudinal side-block force of bogie 2 (either
  block; the force of the block's tie to the adapter along x, the friction force less the
  block's 20 kg of inertia), per law; ``ratio_max_min`` of these peaks;
- ``phase_ratio_max``: the largest ratio, over windows of WINDOW (those with forces above
  PHASE_FLOOR of the run's RMS), of the laws' largest to smallest RMS force (the paper:
  "several times greater tangential force on the side blocks obtained in some phases of the
  motion"), and the window;
- ``friction_over_capacity``: max |F_friction| / (μ N) per law, N from the slide's reaction,
  μ the law's peak (μ_s; μ_d for "coulomb"): ≤ 1 for a consistent law;
- ``nadal_margin``: Nadal's limit (tan δ − μ)/(1 + μ tan δ) at the flange angle δ (the
  largest contact angle of the S1002/UIC60 table) and the wheel–rail μ, less the largest
  Y/Q of the leading bogie's four wheels over all runs; the full variant adds a run into a
  300 m curve without cant (models/bimodal_train.track_layout, track frames, the Coulomb
  law: the stiction laws would restart at every spline knot of the track frames' drivers);
- ``wall_s`` per law; for the switched laws the number of switches and of restarts of the
  integration (segments).

Writes Fig. 10 (the longitudinal force on the left block over time per law) to
out/validation/bimodal_train/fig10_side_block_forces.png.

    python -m validation.bimodal_train [--json] [--quick]
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

import fmbs
from models import bimodal_train, y25_bogie
from models.ice1_coach import contact_table
from wheelrail.contact import nadal_limit

SPEED = 15.0            # [m/s] (54 km/h)
SETTLE = 0.1            # [s] of the start's transient left out of the figures
WINDOW = 0.1            # [s] of the phase ratio
#: windows whose smallest RMS force is below this share of the largest RMS over the run are
#: left out of the phase ratio (near-zero forces: a ratio of two small numbers)
PHASE_FLOOR = 0.1
#: the full run: bogie 2 (Fig. 10's) meets the alignment at 0.8 s; the quick one: the
#: leading bogie 1 (at 0.13 s), two laws, 4 fixed-interface modes, no curve run
FULL = dict(t_end=1.8, n_modes=14, laws=tuple(y25_bogie.LAWS), bogie=2, curve=1.3)
QUICK = dict(t_end=0.5, n_modes=4, laws=("coulomb", "coulomb_stiction"), bogie=1, curve=0.0)
GRID = (5, 10)          # FASTSIM grid: 4× cheaper than 10 × 20; creep forces within ~1 %
OUT = Path("out/validation/bimodal_train")


def run_law(law, t_end, n_modes, table, data, bogie, track="straight"):
    """One run with ``law`` on the side blocks of ``bogie``: the results, wall time [s]."""
    m = bimodal_train.build_model(law, t_end=t_end, n_modes=n_modes, speed=SPEED, table=table,
                                  grid=GRID, law_bogies=(bogie,), cistern=data, track=track)
    s = m.finalize()
    sim = dict(bimodal_train.SIMULATION)
    sim.pop("t_end")
    t0 = time.perf_counter()
    res = fmbs.simulate(s, t_end, max_order=bimodal_train.MAX_ORDER, **sim)
    return res, time.perf_counter() - t0


def block_force(res, block):
    """Longitudinal force [N] of the tie of side block ``block`` (the block's x)."""
    return res.channel(f"force/block_spring_{block}/wrench")[:, 0]


def friction_ratio(res, law, block):
    """max |F_friction| / (μ N) of ``block``'s friction element (see the module docstring)."""
    p = y25_bogie.LAWS[law]
    mu = p.get("mu_s", p["mu_d"])
    F = np.abs(res.channel(f"force/friction_{block}/wrench")[:, 2])
    if law in ("coulomb_stiction",):
        F = np.maximum(F, np.abs(res.channel(f"force/friction_{block}/holding_force")))
    f = res.channel(f"joint/slide_{block}/force")
    N = np.hypot(f[:, 0], f[:, 1])
    return float(np.max(F / (mu * N)))


def run(quick=False, plot=True):
    cfg = QUICK if quick else FULL
    table = contact_table()
    data = bimodal_train.cistern_data(cfg["n_modes"], full=True)
    out = {"side_block_force_peak_N": {}, "wall_s": {}, "friction_over_capacity": {},
           "switches": {}, "restarts": {}, "max_y_over_q": {}, "steps": {}}
    series = {}
    blocks = tuple(f"{cfg['bogie']}{side}" for side in "lr")
    for law in cfg["laws"]:
        res, wall = run_law(law, cfg["t_end"], cfg["n_modes"], table, data, cfg["bogie"])
        t = res.t
        keep = t >= SETTLE
        F = np.column_stack([block_force(res, b) for b in blocks])
        series[law] = (t, F)
        out["side_block_force_peak_N"][law] = float(np.abs(F[keep]).max())
        out["wall_s"][law] = wall
        out["friction_over_capacity"][law] = max(friction_ratio(res, law, b) for b in blocks)
        st = res.info["stats"]
        out["steps"][law] = int(st["n_steps"])
        if law in ("coulomb_stiction", "microslip"):
            out["switches"][law] = int(st.get("n_switches", 0))
            out["restarts"][law] = int(st.get("n_segments", 0))
        out["max_y_over_q"][law] = max_y_over_q(res, keep)
    if cfg["curve"]:   # Fig. 12: the leading bogie into the 300 m curve (``curve`` [s] run)
        res, wall = run_law("coulomb", cfg["curve"], cfg["n_modes"], table, data, 2, "curve")
        out["max_y_over_q"]["curve_coulomb"] = max_y_over_q(res, res.t >= SETTLE)
        out["wall_s"]["curve_coulomb"] = wall
    peaks = out["side_block_force_peak_N"]
    out["ratio_max_min"] = max(peaks.values()) / min(peaks.values())
    out.update(phase_ratio(series))
    delta = float(np.nanmax(np.r_[table.delta_left, table.delta2_left]))
    mu = y25_bogie.PARAMETERS["mu_rail"]
    out["nadal_limit"] = float(nadal_limit(delta, mu))
    out["flange_angle_deg"] = float(np.degrees(delta))
    out["nadal_margin"] = out["nadal_limit"] - max(out["max_y_over_q"].values())
    out["config"] = dict(cfg, speed=SPEED, grid=GRID, settle=SETTLE)
    if plot:
        out["plot"] = str(fig10(series, cfg["bogie"]))
    return out


def max_y_over_q(res, keep):
    """The largest Y/Q of the leading bogie's four wheels (Fig. 12) at the samples ``keep``."""
    yq = np.column_stack([res.channel(f"force/contact_{w}/y_over_q") for w in ("11", "12")])
    return float(yq[keep].max())


def phase_ratio(series):
    """The largest ratio over WINDOW-long windows (t ≥ SETTLE) of the laws' largest to
    smallest RMS side-block force (both blocks), and where; windows whose smallest RMS is
    below PHASE_FLOOR of the run's largest are left out."""
    t = next(iter(series.values()))[0]
    floor = PHASE_FLOOR * max(np.sqrt(np.mean(F[tt >= SETTLE] ** 2)) for tt, F in
                              series.values())
    best, at = 1.0, None
    for a in np.arange(SETTLE, t[-1] - WINDOW + 1e-9, WINDOW):
        rms = []
        for tt, F in series.values():
            sel = (tt >= a) & (tt < a + WINDOW)
            rms.append(np.sqrt(np.mean(F[sel] ** 2)))
        if min(rms) > floor and max(rms) / min(rms) > best:
            best, at = max(rms) / min(rms), float(a)
    return {"phase_ratio_max": float(best), "phase_window_s": at}


def fig10(series, bogie):
    """Fig. 10: the longitudinal force of block ``bogie``l over time per law; the PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    OUT.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for law, (t, F) in series.items():
        ax.plot(t, F[:, 0] / 1e3, label=law, lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"longitudinal side-block force, bogie {bogie} left [kN]")
    ax.set_title("Bimodal train: side-block friction per law (cf. Arczewski & Frączek Fig. 10)")
    ax.legend()
    ax.grid(alpha=0.3)
    path = OUT / "fig10_side_block_forces.png"
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args(argv)
    r = run(a.quick)
    if a.json:
        print(json.dumps(r, indent=1))
        return
    print(f"{'law':18s} {'peak [kN]':>9s} {'F/(μN)':>7s} {'max Y/Q':>8s} {'steps':>6s} "
          f"{'wall [s]':>8s}")
    for law, F in r["side_block_force_peak_N"].items():
        print(f"{law:18s} {F / 1e3:9.2f} {r['friction_over_capacity'][law]:7.3f} "
              f"{r['max_y_over_q'][law]:8.3f} {r['steps'][law]:6d} {r['wall_s'][law]:8.1f}")
    print(f"peak ratio max/min {r['ratio_max_min']:.2f}; phase ratio {r['phase_ratio_max']:.2f} "
          f"at {r['phase_window_s']} s; Nadal limit {r['nadal_limit']:.3f} "
          f"(δ = {r['flange_angle_deg']:.1f}°), margin {r['nadal_margin']:.3f}")
    print(f"switches {r['switches']}, restarts {r['restarts']}; plot {r.get('plot')}")


if __name__ == "__main__":
    main()
