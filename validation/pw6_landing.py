"""The PW-6 glider landing with the stress recovery methods A–E (issue 17; Arczewski & Frączek,
§5.5–5.6, Figs. 17a and 18a, conclusions 1–8 of the stress part).

Runs (models/pw6_glider.py, from the in-flight trim, main wheel touching at 0.19 s, 2 s,
stored every DT_OUT): the flexible glider (``N_MODES`` modes) in both DAE forms of
fmbs.formulations, "ggl" (stabilised index 2) and "index1" (acceleration level with
projection; the paper's stabilised index 1), and the rigid glider (0 modes) for method A.
Stresses (fmbs.stress.BodyStress, the paper's §5.5 definitions): A force based on the rigid
run's loads, B force based on the flexible run's loads (3-2-1 supports SUPPORTS["gear"] and,
as a second variant, SUPPORTS["wing_tail"]), C inertia relief, D modal (the CB modes' modal
stresses), E deformation based (u = Φ η on the FE model). The stress is the von Mises stress
of the surface (top or bottom) with the larger peak, averaged at the node over the quads.

Locations (the paper's nodes 1072 and 915, whose mesh we do not have): ``node_high`` the shell
node of the largest method-D peak over the window among the nodes of the wing-root region
(|x − X_WING| ≤ 0.6 m, upper half, not tied by the wing's RBE2): the fitting's edge;
``node_moderate`` the node nearest to MODERATE_POINT on the left cabin wall behind the rear
seat. Window 0.19–0.5 s (the paper's), the field at 0.36 s.

Measured (full variant: 2016 quads, 30 modes; von Mises [MPa], peak over the window):

* node_high 618 (2.34, −0.31, 0.08) m, the front lower corner of the wing fitting: A 7.76,
  B 8.96, C 8.96, D 11.98, E 11.98, D's peak at 0.238 s; node_moderate 847 (3.27, 0.32, 0) m:
  A 5.26, B 5.48, C 5.48, D 5.58, E 5.58 at 0.268 s. max_rel_diff_force_vs_modal 0.353 (A
  and B against D at the high node). At 0.36 s: high A 2.44, C 2.46, E 2.58; moderate 1.25,
  1.26, 1.20. index1 against ggl: every method within 2.7e-5 of its peak (the paper,
  conclusion 8: "did not show any significant differences"). B on the second support set
  equals B within 1e-4 (the loads balance the rigid-body inertia: the reactions are ~0).
  Walls: 6.9 s (ggl), 8.0 s (index1), 1.1 s (rigid) per 2 s run (BDF to order 5: 11.9 s
  against 13.1 s with order ≤ 2, side by side), the whole script 46 s; ``--quick`` 26 s.
* The paper's pattern, ours (high / moderate node): A, B, C close — B = C (3e-4, 1e-4), A
  13 % / 4 % from them: yes (conclusions 1, 2); A differs: yes; force methods above D, E in
  0.2–0.3 s: no / no; their maxima below D, E in 0.3–0.5 s: yes (5.9 against 7.7) / no
  (3.4 against 2.8); up to 30 % apart at the moderate location: 5.7 % there, 35 % at the
  high one; D and E above the force methods at 0.49 s: yes / yes.

Where ours differs. (1) The first phase: our D, E exceed the force methods at the first
peak by 35 % instead of lying below them. The force methods are quasi-static in the modal
inertia (conclusion 5): they follow the loads, D and E follow the structure, which lags the
loads while they rise and overshoots after; the paper's first phase (0.2–0.3 s) is its lag.
Ours is short: D lies below B only in 0.202–0.206 s (then in 0.216–0.226 s, oscillating about
B at the modes near the fitting) at the high node and in 0.202–0.230 s at the moderate one,
and above it at the peaks, because our fuselage (first mode 12.1 Hz, the pod's modes from 29
Hz) is stiff against our impact, whose main-wheel force peaks 60 ms after touchdown; the
paper's peak comes at 0.36 s, 0.17 s after its touchdown (gear data not given), so its loads
rose more slowly and its structure's lag filled the first phase.
(2) The moderate node lies in our stiffest region (the pod's side wall between the wing
fitting and the gear): 6 % instead of the paper's 30 %; the 30 % we see at the wing fitting.
(3) D and E are equal to round-off: both are the FE stresses of u = Φ η (the modal stresses
are those of the mode shapes, stress is linear in u); the paper's D and E differ by their
tools' nodal averaging. (4) B = C: a body's loads from fmbs balance its rigid-body inertia
exactly, so any determinate support gives the same stresses; the paper investigated several
supports for B because its loads did not.

    python -m validation.pw6_landing [--json] [--quick]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path

import numpy as np

import fmbs
from fmbs.stress.loads import BodyLoads
from fmbs.stress.locations import Location
from fmbs.stress.recovery import BodyStress
from models import pw6_glider as pw6

OUT = Path("out/validation/pw6_landing")
WINDOW = (0.19, 0.5)   # [s] the paper's window (§5.6)
T_FIELD = 0.36         # [s] the paper's field time (Figs. 17b, c and 18b, c)
T_LATE = 0.49          # [s] the paper: D and E well above the force methods
EARLY = (0.2, 0.3)     # [s] the paper's first phase: force methods above D, E
LATE = (0.3, 0.5)      # [s] the second phase: their maxima below D, E
DT_OUT = 0.002         # [s]
TOLERANCES = {"rtol": 1e-5, "atol": 1e-6}
FORMULATIONS = ("ggl", "index1")
MODERATE_POINT = (3.3, pw6.HALF_WIDTH, 0.0)   # [m] rear cabin wall, left, mid-height
#: the full and the quick variant: mesh, fixed-interface modes, modes kept, run length
VARIANTS = {"full": dict(mesh=None, n_fixed=pw6.N_FIXED, n_modes=pw6.N_MODES, t_end=pw6.T_END),
            "quick": dict(mesh=pw6.COARSE, n_fixed=12, n_modes=12, t_end=0.55)}
METHODS = ("A", "B", "C", "D", "E")
FORCE, MODAL = ("A", "B", "C"), ("D", "E")


def von_mises(s):
    """Von Mises stress [Pa] of Voigt stresses (..., 6) (xx, yy, zz, xy, yz, xz)."""
    xx, yy, zz, xy, yz, xz = np.moveaxis(s, -1, 0)
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2)
                   + 3.0 * (xy ** 2 + yz ** 2 + xz ** 2))


def run(variant="full", formulation="ggl", rigid=False):
    """(Glider, system, Results) of one landing run."""
    v = VARIANTS[variant]
    g = pw6.build(v["n_modes"], mesh=v["mesh"], rigid=rigid, n_fixed=v["n_fixed"])
    s = g.model.finalize()
    t0 = time.perf_counter()
    res = fmbs.simulate(s, v["t_end"], formulation=formulation, dt_out=DT_OUT,
                        **TOLERANCES)
    res.info["wall_run_s"] = time.perf_counter() - t0
    return g, s, res


def _window_times(t_end):
    hi = min(WINDOW[1], t_end)
    return np.round(np.arange(WINDOW[0], hi + 1e-9, DT_OUT), 6)


def candidate_nodes(fus):
    """Shell nodes of the wing-root region (module docstring), not tied by the wing's RBE2."""
    m = fus.model
    x = m.mesh.nodes
    ids = m.mesh.node_ids
    tied = set(m.mesh.node_ids[m.rbes[0].dependent].tolist())
    shell = set(fus.rings.ravel().tolist())
    sel = (np.abs(x[:, 0] - pw6.X_WING) <= 0.6) & (x[:, 2] > 0.05)
    return [int(n) for n in ids[sel] if int(n) in shell and int(n) not in tied]


def nearest_node(fus, point):
    x = fus.model.mesh.nodes[:fus.rings.size]
    return int(fus.rings.ravel()[np.argmin(np.linalg.norm(x - np.asarray(point), axis=1))])


def node_stress(bs, method, loads, nodes, supports=None):
    """(n_t, n_nodes) von Mises [Pa] at shell ``nodes`` (quads' node average), the larger of
    the top and bottom surfaces at each node (chosen by its peak over the times)."""
    out = []
    for layer in ("top", "bottom"):
        locs = [Location(node=n, group=0, layer=layer) for n in nodes]
        B = bs.stress_load_matrix(method, locs, supports=supports)
        out.append(von_mises(B(loads)))
    top, bottom = out
    pick = top.max(axis=0) >= bottom.max(axis=0)
    return np.where(pick[None, :], top, bottom)


def _loads(s, res, times):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return BodyLoads.from_results(s, res, pw6.BODY, times=times)


def recover(variant="full"):
    """Every run and the A–E histories at both locations; the dict of ``--json`` with the
    histories under "_histories" and the runs {"ggl", "index1", "rigid": (Glider, system,
    Results)} under "_runs"."""
    walls, runs = {}, {}
    for f in FORMULATIONS:
        runs[f] = run(variant, f)
    runs["rigid"] = run(variant, "ggl", rigid=True)
    g, s, res = runs["ggl"]
    times = _window_times(VARIANTS[variant]["t_end"])
    fus = g.fuselage
    bs = BodyStress(fus.model, g.data, pw6.marker_nodes(), supports=pw6.SUPPORTS["gear"])
    gr, sr, resr = runs["rigid"]
    bs_rigid = BodyStress(fus.model, gr.data, pw6.marker_nodes(), supports=pw6.SUPPORTS["gear"])
    loads = {f: _loads(runs[f][1], runs[f][2], times) for f in FORMULATIONS}
    loads_rigid = _loads(sr, resr, times)
    cand = candidate_nodes(fus)
    d_cand = node_stress(bs, "D", loads["ggl"], cand)
    high = cand[int(np.argmax(d_cand.max(axis=0)))]
    moderate = nearest_node(fus, MODERATE_POINT)
    nodes = [high, moderate]
    hist = {}
    for f in FORMULATIONS:
        h = {m: node_stress(bs, m, loads[f], nodes) for m in ("B", "C", "D", "E")}
        h["A"] = node_stress(bs_rigid, "A", loads_rigid, nodes)
        h["B_wing_tail"] = node_stress(bs, "B", loads[f], nodes, pw6.SUPPORTS["wing_tail"])
        hist[f] = h
    for k, (gg, ss, rr) in runs.items():
        walls[k] = rr.info["wall_run_s"]
    out = {"variant": variant, "n_quads": fus.n_quads, "n_modes": g.data.n_modes,
           "mass_kg": g.mass, "frequencies_hz": np.round(g.data.frequencies[:8], 2).tolist(),
           "node_ids": {"high": high, "moderate": moderate},
           "node_xyz": {"high": fus.model.mesh.nodes[fus.model.mesh.index([high])[0]].tolist(),
                        "moderate": fus.model.mesh.nodes[
                            fus.model.mesh.index([moderate])[0]].tolist()},
           "wall_run_s": walls}
    for j, key in enumerate(("node_high", "node_moderate")):
        h = hist["ggl"]
        peaks = {m: float(h[m][:, j].max() / 1e6) for m in METHODS}
        peaks["B_wing_tail"] = float(h["B_wing_tail"][:, j].max() / 1e6)
        peaks["t_peak_s"] = float(times[int(np.argmax(h["D"][:, j]))])
        peaks["field_0.36"] = {m: float(np.interp(T_FIELD, times, h[m][:, j]) / 1e6)
                               for m in METHODS}
        out[key] = peaks
    out["max_rel_diff_force_vs_modal"] = float(max(
        abs(out[k][m] - out[k]["D"]) / out[k]["D"] for k in ("node_high", "node_moderate")
        for m in FORCE))
    out["formulations_max_rel_diff"] = float(max(
        np.abs(hist["index1"][m] - hist["ggl"][m]).max() / hist["ggl"][m].max()
        for m in METHODS))
    out["pattern"] = pattern(times, hist["ggl"])
    out["contact"] = contact(res)
    out["_field"] = field(bs, loads["ggl"], fus)
    out["_histories"] = {"t": times, **hist}
    out["_runs"] = runs
    out["_rings"] = fus.rings
    return out


def field(bs, loads, fus, t=T_FIELD):
    """Von Mises [Pa] of methods C and E at every shell node of the quads at ``t`` (the larger
    of the two surfaces), as in the paper's Figs. 17b, c and 18b, c: {method: (n_nodes,)}."""
    out = {}
    n = fus.rings.size
    for m in ("C", "E"):
        r = bs.recover(loads, m, times=[t])
        vm = [von_mises(r.nodal_average(layer)[0][0, :n]) for layer in ("top", "bottom")]
        out[m] = np.maximum(*vm)
    return out


def pattern(t, h):
    """The paper's pattern (§5.6 and conclusions 1–4) as booleans with their figures, node 0
    the high, node 1 the moderate location."""
    def peak(m, j, span):
        sel = (t >= span[0] - 1e-9) & (t <= span[1] + 1e-9)
        return float(h[m][sel, j].max()) if sel.any() else float("nan")

    res = {}
    for j, key in enumerate(("high", "moderate")):
        pk = {m: peak(m, j, WINDOW) for m in METHODS}
        bc = abs(pk["B"] - pk["C"]) / max(pk["B"], pk["C"])
        a_rest = min(abs(pk["A"] - pk[m]) / pk[m] for m in ("B", "C"))
        early = {m: peak(m, j, EARLY) for m in METHODS}
        late = {m: peak(m, j, LATE) for m in METHODS}
        i49 = int(np.argmin(np.abs(t - T_LATE)))
        at49 = {m: float(h[m][i49, j]) for m in METHODS}
        gap = max(abs(pk[m] - pk["D"]) / pk["D"] for m in FORCE)
        res[key] = {
            "B_C_close": bool(bc < 0.1), "B_C_rel_diff": bc,
            "A_differs": bool(a_rest > bc), "A_rel_diff_to_B_C": a_rest,
            "force_over_modal_0.2_0.3": bool(min(early[m] for m in FORCE)
                                             > max(early[m] for m in MODAL)),
            "force_under_modal_0.3_0.5": bool(max(late[m] for m in ("B", "C"))
                                              < min(late[m] for m in MODAL)),
            "D_E_above_force_0.49": bool(min(at49[m] for m in MODAL)
                                         > max(at49[m] for m in FORCE)),
            "max_rel_diff_force_vs_D": gap,
            "early_MPa": {m: v / 1e6 for m, v in early.items()},
            "late_MPa": {m: v / 1e6 for m, v in late.items()},
            "at_0.49_MPa": {m: v / 1e6 for m, v in at49.items()}}
    res["moderate_gap_above_high"] = bool(res["moderate"]["max_rel_diff_force_vs_D"]
                                          > res["high"]["max_rel_diff_force_vs_D"])
    return res


def contact(res):
    """First touchdown, peak tyre forces [N] and the contact time of the main wheel [s]."""
    t = res.t
    Fm = -res.channel("force/tyre_main/force")
    Ff = -res.channel("force/tyre_front/force")
    on = Fm > 0
    return {"t_touch_s": float(t[np.argmax(on)]) if on.any() else None,
            "main_peak_N": float(Fm.max()), "t_main_peak_s": float(t[np.argmax(Fm)]),
            "front_peak_N": float(Ff.max()), "main_contact_s": float(on.sum() * DT_OUT)}


def plots(out, folder=OUT):
    """Stress trajectories per method at both locations (like Figs. 17a and 18a)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    h = out["_histories"]
    t = h["t"]
    paths = []
    for j, (key, fig_no) in enumerate((("high", "17a"), ("moderate", "18a"))):
        fig, ax = plt.subplots(figsize=(7, 4))
        for m, style in zip(METHODS, ("k:", "b-", "c--", "r-", "m--")):
            ax.plot(t, h["ggl"][m][:, j] / 1e6, style, label=m)
        ax.plot(t, h["index1"]["D"][:, j] / 1e6, "y:", label="D, index1")
        ax.axvline(T_FIELD, color="0.7", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("von Mises [MPa]")
        ax.set_title(f"PW-6 landing, node {out['node_ids'][key]} ({key} stress; cf. Fig. "
                     f"{fig_no})")
        ax.legend()
        p = folder / f"fig{fig_no}_{key}.png"
        fig.savefig(p, dpi=110, bbox_inches="tight")
        plt.close(fig)
        paths.append(str(p))
    fus_rings = out["_rings"]
    x = np.linspace(0.0, pw6.LENGTH, fus_rings.shape[0])
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    k = fus_rings.shape[1]
    ang = 360.0 * np.arange(k) / k
    X, A = np.meshgrid(x, ang, indexing="ij")
    vmax = max(v.max() for v in out["_field"].values()) / 1e6
    for ax, m in zip(axes, ("C", "E")):
        v = out["_field"][m].reshape(fus_rings.shape) / 1e6
        pc = ax.pcolormesh(X, A, v, shading="nearest", vmin=0.0, vmax=vmax, cmap="jet")
        for key, mark in (("high", "w*"), ("moderate", "wo")):
            xyz = out["node_xyz"][key]
            phi = np.degrees(np.arctan2(xyz[1], -xyz[2])) % 360.0
            ax.plot(xyz[0], phi, mark, mec="k")
        ax.set_ylabel(f"{m}: angle from bottom [°]")
    axes[-1].set_xlabel("x [m] from the nose")
    fig.colorbar(pc, ax=axes, label=f"von Mises at {T_FIELD} s [MPa]")
    axes[0].set_title("PW-6 landing: the field at 0.36 s, C and E (cf. Figs. 17b, c, 18b, c)")
    p = folder / "field_0.36s.png"
    fig.savefig(p, dpi=110, bbox_inches="tight")
    plt.close(fig)
    paths.append(str(p))
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--quick", action="store_true", help="coarse mesh, 12 modes, 0.55 s")
    args = ap.parse_args(argv)
    out = recover("quick" if args.quick else "full")
    out["plots"] = plots(out)
    for k in ("_histories", "_runs", "_field", "_rings"):
        out.pop(k)
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        for k in ("node_high", "node_moderate"):
            print(k, {m: round(out[k][m], 2) for m in METHODS}, "t_peak", out[k]["t_peak_s"])
        print("max_rel_diff_force_vs_modal", round(out["max_rel_diff_force_vs_modal"], 3))
        print("pattern", json.dumps(out["pattern"]))
    return out


if __name__ == "__main__":
    main()
