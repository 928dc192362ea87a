"""The ICE-1 coach (models/ice1_coach.py) through the operating scenarios of GEARBODIES D4.2
§4.1, against the paper's results of §6: the elastomer loads of Tables 7–10, the journal-bearing
ratio F_ax/F_N against the EN 12082 test ratio (§6.1) and the EN 13913 test programmes (§3.2.2)
derived from the simulated loads.

Each (adaptation, scenario) is a separate run, streamed to
``out/validation/ice1_coach/<adaptation>_s<k>.h5`` (a temporary file renamed when the run has
finished, so a failed run leaves a good file untouched) and reused unless ``--rerun`` or its
key (model code, parameters, settings: ``case_key``) has changed;
``--short`` runs ``scenario(k, short=True)`` (curves cut to a quarter), ``--track rigid``
the elastic contact on rigid rails (the default is the model's sleeper track). The
statistics skip the first T_SKIP seconds (the start from the static state on perfect rails).

- Tables 7/8 (trailing-arm bushing, front/rear bogie) and 9/10 (elastomeric primary spring):
  per scenario the min of the minima, max of the time averages and max of the maxima over the
  bogie's four axleboxes, from the wrench on the arm (body J) in the frame's marker axes
  (fmbs: x forward, y left, z up). Axes: Table 7's note says "x: longitudinal, y: vertical, z:
  lateral", and its Fy (±80 N) and Mz (±1 N m, the bushing's free rotation about the lateral
  axis, §6.2) fit it, so BUSHING_AXES maps paper (x, y, z) = fmbs (x, z, −y), the right-handed
  reading. Table 9/10 print the same note, but their Fz holds the static load of ≈ −52 kN
  (§6.2.3: 52 250 N), so there z is vertical: SPRING_AXES is the identity (the compressive
  spring load on the arm is −z).
- Bearings (adaptation 1): per axlebox the axial force = the lateral component of the primary
  bushing's wrench on the wheelset, the radial force F_N = hypot(longitudinal, vertical); the
  peak of |F_ax|/F_N per scenario and wheelset beside the paper's 0.65 (tightest curves, §6.1)
  and the EN 12082 test value F_an/F_rn from the coach's masses (fatigue.en12082_test_loads;
  D4.2: 0.22).
- EN 13913 (fatigue.staircase_levels, fatigue.programming_blocks): F_q is the time average
  weighted by the Table-6 track shares, F_d the largest deviation from it over the runs (the
  box with the largest F_q + F_d); the blocks count the peaks between zero crossings of the
  load less its run mean, in 8 equal blocks (fatigue.block_edges), per 1000 km of the Table-6
  mix.
- Critical speeds: read from validation/ice1_stability.py's cache if it exists.

    python -m validation.ice1_coach [--json] [--short] [--rerun] [--track flexible|rigid]
        [--available] [--case bearings:1 ...] [--contact-model roll-continuous]
"""

import argparse
import hashlib
import importlib.util
import json
import os
from pathlib import Path

import numpy as np

import fatigue
import fmbs
from models import ice1_coach
from validation.code_key import model_digests
from wheelrail import contact, contact_validity

OUT = Path("out/validation/ice1_coach")
WHEELSETS = ("11", "12", "21", "22")
STABILITY_CACHE = Path("out/validation/ice1_stability/result.json")
DT_OUT = 0.005        # [s] output interval (200 Hz: the primary-spring loads reach ~30 Hz)
TOLERANCES = {k: ice1_coach.SIMULATION[k] for k in ("rtol", "atol", "atol_v", "keep_jacobian",
                                                    "ndf", "jacobian_rate", "jacobian_max_age")}
T_SKIP = 0.5          # [s] left out of the statistics (start from the static state)
#: the coach's contact model of the runs (models/ice1_coach.build_model's ``contact_model``):
#: the roll table with the continuous law of the second point (wheelrail/roll_table.py).
#: With each point its full depth ("roll") the bearing coach's scenario-1 run crawled from
#: 0.9 s on (a 51 kN jump where a second tread point vanished, 14 steps per second); with it
#: the run finishes in 61 000 steps, and scenario 3's loads are those of "roll" within 7 % in
#: 55 % of the steps (docs/ice1_coach.md). The stability keeps "roll" (its linearization at
#: the centred wheel, where the continuous law has one point, not two).
CONTACT_MODEL = "roll-continuous"
SCENARIOS = (1, 2, 3)
STATS = ("min_of_mins", "max_of_aves", "max_of_maxs")
COMPONENTS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: paper component -> (column of the fmbs wrench fx fy fz mx my mz, sign); module docstring
BUSHING_AXES = {"Fx": (0, 1), "Fy": (2, 1), "Fz": (1, -1), "Mx": (3, 1), "My": (5, 1),
                "Mz": (4, -1)}
SPRING_AXES = {c: (i, 1) for i, c in enumerate(COMPONENTS)}
#: table -> (fmbs element prefix, bogie, axes)
TABLES = {"7": ("arm_bushing", 1, BUSHING_AXES), "8": ("arm_bushing", 2, BUSHING_AXES),
          "9": ("primary", 1, SPRING_AXES), "10": ("primary", 2, SPRING_AXES)}
#: the paper's peak F_ax/F_N on the tightest curves and its EN 12082 test value (D4.2 §6.1)
PAPER_RATIO_PEAK, PAPER_TEST_RATIO = 0.65, 0.22

#: GEARBODIES D4.2 Tables 7–10 (§6.2.1, §6.2.2): table -> scenario -> statistic ->
#: (Fx, Fy, Fz [N], Mx, My, Mz [N m]), in the paper's axes (module docstring)
PAPER = {
    "7": {1: {"min_of_mins": (-10916, -60, -13500, -2144, -2060, -1),
              "max_of_aves": (7474, 9, -5741, -27, 562, 0),
              "max_of_maxs": (13178, 80, 2222, 3534, 1804, 1)},
          2: {"min_of_mins": (-13423, -40, -20260, -3835, -2959, -1),
              "max_of_aves": (4768, 1, -4273, -70, 631, 0),
              "max_of_maxs": (8197, 38, 6620, 4333, 3412, 1)},
          3: {"min_of_mins": (-10798, -58, -17316, -6479, -3273, -1),
              "max_of_aves": (4811, 1, -5211, -33, 558, 0),
              "max_of_maxs": (9156, 38, 5731, 6151, 3618, 1)}},
    "8": {1: {"min_of_mins": (-10100, -60, -14192, -1951, -1885, -1),
              "max_of_aves": (7489, 12, -4981, -27, 562, 0),
              "max_of_maxs": (14973, 74, 1412, 1722, 1856, 1)},
          2: {"min_of_mins": (-10572, -43, -19824, -4872, -4079, -1),
              "max_of_aves": (5374, 2, -4592, -66, 618, 0),
              "max_of_maxs": (10534, 56, 8311, 4278, 2629, 1)},
          3: {"min_of_mins": (-10139, -45, -18139, -6655, -3570, -1),
              "max_of_aves": (5044, 1, -5308, -33, 551, 0),
              "max_of_maxs": (8763, 42, 6253, 5766, 2714, 1)}},
    "9": {1: {"min_of_mins": (-9110, -20790, -56309, -4404, -2991, -45),
              "max_of_aves": (4793, 3807, -52158, 1771, 1583, -4),
              "max_of_maxs": (8995, 12649, -49045, 7181, 2964, 10)},
          2: {"min_of_mins": (-11482, -8951, -57898, -2084, -3790, -20),
              "max_of_aves": (5910, -2067, -51959, 863, 1939, 3),
              "max_of_maxs": (9754, 6228, -46914, 3036, 3237, 23)},
          3: {"min_of_mins": (-10197, -12968, -56472, -1886, -3373, -28),
              "max_of_aves": (5186, -1064, -52362, 371, 1694, 1),
              "max_of_maxs": (8066, 5522, -48508, 4421, 2669, 14)}},
    "10": {1: {"min_of_mins": (-10508, -15017, -55669, -3986, -3513, -16),
               "max_of_aves": (5283, 2208, -52239, 1146, 1748, 7),
               "max_of_maxs": (9871, 11509, -49628, 5172, 3292, 40)},
           2: {"min_of_mins": (-7536, -7884, -58178, -1779, -2458, -26),
               "max_of_aves": (5603, -1346, -51959, 1125, 1833, 5),
               "max_of_maxs": (12599, 5164, -46967, 2791, 4191, 38)},
           3: {"min_of_mins": (-7690, -7738, -56505, -2087, -2553, -17),
               "max_of_aves": (5083, -1020, -52371, 398, 1658, 1),
               "max_of_maxs": (10432, 6070, -48936, 2688, 3466, 23)}},
}

DIFFERENCES = (
    "Geometry (pivot and axlebox positions, arm length, CoG heights), the bolster mass and the "
    "Fig. 20 damper slopes are not published: models/ice1_coach.py's docstring lists the "
    "assumed values; the static split and the moment arms of every load follow from them.",
    "The paper's UM elements: the axes and sign conventions of its bushing and spring "
    "elements are not defined beyond Table 7's note; the mapping used is in the module "
    "docstring. The elastomeric spring of Fig. 19 (items 1-3) has translational rates only, "
    "so its moments Mx, My, Mz are zero here, while UM's spring element carries kN m "
    "(Tables 9/10: its geometry and rotational rates are not given).",
    "The trailing-arm bushing's coupling terms H of the §5.3 matrix are unpublished "
    "(H = 0 here); the 5000 N prestress of §6.2.3 is applied as in the paper.",
    "Scenario 1 runs at a constant 80 km/h (traction and braking of the paper's 0-80 km/h "
    "are not simulated); the track layouts are built from the text (Figs. 9-11 carry no "
    "numbers), with cant for 0.654 m/s² and ERRI B176 low-level irregularities of our own "
    "seed, so single peaks (min of mins, max of maxs) are not comparable sample by sample.",
    "Track: the default run has the paper's pads of 44/18 kN/mm and 400/100 kN s/m under "
    "each rail, a sleeper per wheelset (track='flexible'); on rigid rails (track='rigid') "
    "the wheelsets bounce on the lightly damped Hertz contact and lift off.",
)


# ---------------------------------------------------------------- runs

def case_path(adaptation, k, *, short=False, track="flexible", out=OUT,
              contact_model=CONTACT_MODEL):
    """File of the run of ``adaptation`` in scenario ``k`` (another contact model than the
    default "roll" in the name: ``bearings_s1_roll-continuous.h5``)."""
    tag = ("_short" if short else "") + ("" if track == "flexible" else f"_{track}")
    tag += "" if contact_model == "roll" else f"_{contact_model}"
    return Path(out) / f"{adaptation}_s{k}{tag}.h5"


def case_key(adaptation, k, *, short=False, track="flexible", contact_model=CONTACT_MODEL):
    """The key of a case's run: the case, ice1_coach.PARAMETERS and SIMULATION, the code of
    models/ice1_coach.py and of the wheel–rail package (the contact element and its tables;
    validation/code_key.py), and the settings here (SHA-256, 16 hex digits)."""
    settings = (adaptation, k, short, track, sorted((n, repr(v)) for n, v in
                                                    ice1_coach.PARAMETERS.items()),
                sorted((n, repr(v)) for n, v in TOLERANCES.items()), DT_OUT,
                model_digests(ice1_coach))
    if contact_model != "roll":
        settings += (contact_model,)
    return hashlib.sha256(repr(settings).encode()).hexdigest()[:16]


def run_case(adaptation, k, *, short=False, track="flexible", rerun=False, out=OUT,
             contact_model=CONTACT_MODEL):
    """Run (or reuse) one case; returns the path of its finished results file. A finished
    run is reused only while its key (:func:`case_key`, in ``<file>.key``) is the current
    one: a changed model or setting reruns it (the old file stays until the new one has
    finished). A run stopped by SIGTERM or Ctrl-C leaves ``<file>.part.interrupted.h5`` and
    its key in ``<file>.part.key`` (:func:`interrupted_path`)."""
    if contact_model not in ice1_coach.CONTACT_MODELS:
        raise ValueError(f"`contact_model` must be one of {ice1_coach.CONTACT_MODELS}, got "
                         f"{contact_model!r}.")
    path = case_path(adaptation, k, short=short, track=track, out=out,
                     contact_model=contact_model)
    key = case_key(adaptation, k, short=short, track=track, contact_model=contact_model)
    key_file = path.with_suffix(".key")
    if (path.exists() and not rerun and key_file.exists()
            and key_file.read_text().strip() == key):
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    sc = ice1_coach.scenario(k, short=short)
    system = ice1_coach.build_model(adaptation, scenario_number=k, track=track,
                                    short=short, contact_model=contact_model).finalize()
    tmp = path.with_suffix(".part.h5")
    # the run ends where a wheel leaves the validity of its contact tables, in roll
    # (contact_validity.validity_event) or laterally (contact.table_limit_event); a finished
    # run that stays within them is the same without the events, so they are not in the key
    events = [contact_validity.validity_event(system, f"contact_{w}") for w in WHEELSETS]
    events += [contact.table_limit_event(system, f"contact_{w}") for w in WHEELSETS]
    part_key = tmp.with_suffix(".key")
    part_key.write_text(key + "\n")
    fmbs.simulate(system, sc.t_end, formulation="ggl", dt_out=DT_OUT, out=tmp, events=events,
                  **TOLERANCES)
    os.replace(tmp, path)
    key_file.write_text(key + "\n")
    part_key.unlink()
    return path


def interrupted_path(path):
    """(the interrupted run's file, its key file) of the case file ``path``."""
    return path.with_suffix(".part.interrupted.h5"), path.with_suffix(".part.key")


def box_names(bogie):
    """The four axleboxes (wheelset + side) of bogie 1 (front) or 2 (rear)."""
    return [f"{bogie}{j}{s}" for j in (1, 2) for s in ("l", "r")]


def wrench(res, element):
    """(N, 6) wrench fx fy fz [N] mx my mz [N m] of bushing ``element`` on its body J."""
    return np.asarray(res.channel(f"force/{element}/wrench"), dtype=float)


def paper_components(w, axes):
    """The paper's components (dict name -> (N,)) of an fmbs wrench under ``axes``."""
    return {c: s * w[:, i] for c, (i, s) in axes.items()}


def table_statistics(histories):
    """min of minima, max of averages, max of maxima over a list of (N,) histories."""
    h = [np.asarray(x, dtype=float) for x in histories]
    if not h or any(x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)) for x in h):
        raise ValueError("`histories` must be non-empty finite 1-D arrays, one per axlebox.")
    return {"min_of_mins": float(min(x.min() for x in h)),
            "max_of_aves": float(max(x.mean() for x in h)),
            "max_of_maxs": float(max(x.max() for x in h))}


def _window(res, t_skip=T_SKIP):
    t = np.asarray(res.t)
    keep = t >= t[0] + t_skip
    if keep.sum() < 2:
        raise ValueError(f"the run ends at t = {t[-1]:.3f} s, before T_SKIP = {t_skip} s.")
    return keep


def element_table(res, table, t_skip=T_SKIP):
    """{component: {statistic: value}} of ``table`` ("7"–"10") for one run."""
    element, bogie, axes = TABLES[table]
    keep = _window(res, t_skip)
    per_box = [paper_components(wrench(res, f"{element}_{b}")[keep], axes)
               for b in box_names(bogie)]
    return {c: table_statistics([p[c] for p in per_box]) for c in COMPONENTS}


def tables_json(runs):
    """The Tables 7–10 comparison {table: {"scenario_k": {comp: {stat: [fmbs, paper]}}}} of the
    elastomer runs ``{k: Results}``."""
    out = {}
    for table in TABLES:
        out[table] = {}
        for k, res in sorted(runs.items()):
            ours = element_table(res, table)
            paper = PAPER[table][k]
            out[table][f"scenario_{k}"] = {
                c: {s: [ours[c][s], float(paper[s][i])] for s in STATS}
                for i, c in enumerate(COMPONENTS)}
    return out


# ---------------------------------------------------------------- bearings (§6.1)

def bearing_forces(res, box):
    """(axial, radial) [N] on the journal bearing of axlebox ``box`` (e.g. "11l"): the primary
    bushing's wrench on the wheelset, lateral and hypot(longitudinal, vertical)."""
    w = wrench(res, f"primary_{box}")
    return w[:, 1], np.hypot(w[:, 0], w[:, 2])


def test_ratio(p=ice1_coach.PARAMETERS):
    """EN 12082 test loads (fatigue.en12082_test_loads) from the coach's Fig. 13 masses."""
    m = fatigue.vehicle_mass(m_carbody=p["m_body"], m_bogie_frame=p["m_frame"],
                             m_wheelset=p["m_wheelset"], n_bogies=2, n_wheelsets=4)
    return fatigue.en12082_test_loads(m_total=m, m_wheelset=p["m_wheelset"], n_wheelsets=4,
                                      g=ice1_coach.G)


def ratio_peaks(res, test, t_skip=T_SKIP):
    """{wheelset: {"peak", "box", "t_s", "exceedance_fraction"}}: the larger |F_ax|/F_N
    of its two bearings (fatigue.compare_ratio_history against ``test``)."""
    keep = _window(res, t_skip)
    t = np.asarray(res.t)[keep]
    out = {}
    for ws in ("11", "12", "21", "22"):
        best = None
        for side in ("l", "r"):
            fa, fn = bearing_forces(res, ws + side)
            c = fatigue.compare_ratio_history(fa[keep], fn[keep], test_ratio=test,
                                              absolute=True)
            if best is None or c.peak > best[0].peak:
                best = (c, ws + side)
        c, box = best
        out[f"wheelset_{ws}"] = {"peak": c.peak, "box": box, "t_s": float(t[c.peak_index]),
                                 "exceedance_fraction": c.exceedance_fraction}
    return out


# ---------------------------------------------------------------- EN 13913 (§3.2.2)

def en13913(runs, shares, speeds, *, elements=("primary", "arm_bushing"),
            components=("Fx", "Fy", "Fz"), t_skip=T_SKIP):
    """Staircase levels and programming blocks of each element's force components from the
    elastomer runs ``{k: Results}``, with the Table-6 ``shares`` and ``speeds`` [m/s] per k."""
    w = np.array([shares[k] for k in sorted(runs)])
    w = w / w.sum()
    out = {}
    for element in elements:
        axes = BUSHING_AXES if element == "arm_bushing" else SPRING_AXES
        hist = {k: {b: paper_components(wrench(res, f"{element}_{b}")[_window(res, t_skip)],
                                        axes)
                    for b in box_names(1) + box_names(2)} for k, res in runs.items()}
        boxes = box_names(1) + box_names(2)
        for c in components:
            best = None
            for b in boxes:
                fq = float(w @ [hist[k][b][c].mean() for k in sorted(runs)])
                fd = float(max(np.abs(hist[k][b][c] - fq).max() for k in runs))
                if best is None or abs(fq) + fd > abs(best[0]) + best[1]:
                    best = (fq, fd, b)
            fq, fd, b = best
            stair = fatigue.staircase_levels(F_q=abs(fq), F_d=fd)
            centred = {k: {bb: hist[k][bb][c] - hist[k][bb][c].mean() for bb in boxes}
                       for k in runs}
            peaks = np.concatenate([fatigue.peak_count(x)[0] for k in runs
                                    for x in centred[k].values()])
            edges = fatigue.block_edges(peaks)
            per_1000km = np.zeros(edges.size - 1)
            for i, k in enumerate(sorted(runs)):
                n = sum(fatigue.programming_blocks(x, edges=edges).count
                        for x in centred[k].values()) / len(boxes)
                dist = speeds[k] * (runs[k].t[-1] - runs[k].t[0] - t_skip)
                per_1000km += w[i] * n / dist * 1e6
            out[f"{element}:{c}"] = {
                "box": b, "F_q": fq, "F_d": fd, "levels": stair["levels"].tolist(),
                "cycles": stair["cycles"].tolist(), "block_edges": edges.tolist(),
                "peaks_per_1000km": per_1000km.tolist()}
    return out


# ---------------------------------------------------------------- run checks

#: lateral wheelset displacement beyond which the run has left the contact table (±12 mm of
#: models/ice1_coach.contact_table): the loads are not those of a vehicle on the track
Y_TABLE = 0.012


def ended_early(res, t_end):
    """None for a run that reached ``t_end`` [s], else where and why it ended: the wheelset
    whose contact left the validity of the table contact (wheelrail/contact_validity.py, the
    terminal events of :func:`run_case`, in WHEELSETS order)."""
    if res.t[-1] >= t_end - 1e-9:
        return None
    reasons = [f"rolled more than {1e3 * ice1_coach.ROLL_RANGE:g} mrad from its two-point "
               f"roll, beyond the roll table (wheelrail/contact_validity.py)",
               f"moved more than {1e3 * Y_TABLE:g} mm laterally, beyond the contact table"]
    fired = [(w, reasons[k // len(WHEELSETS)]) for k, (w, times) in
             enumerate(zip(2 * WHEELSETS, res.info.get("events") or [])) if len(times)]
    return {"t_s": float(res.t[-1]), "t_end_s": float(t_end),
            "wheelset": fired[0][0] if fired else None,
            "reason": f"wheelset {fired[0][0]} {fired[0][1]}" if fired else
                      res.info.get("message", "")}


def run_check(res, t_skip=T_SKIP):
    """Whether a run stayed on the track: the largest |lateral displacement| [mm] of the four
    wheelsets and the share of samples with a wheel load of zero (lifted wheel)."""
    keep = _window(res, t_skip)
    y = max(float(np.abs(res.channel(f"force/contact_{w}/lateral_displacement")[keep]).max())
            for w in WHEELSETS)
    lift = max(float(np.mean(np.any(res.channel(f"force/contact_{w}/wheel_load")[keep] <= 0.0,
                                    axis=-1))) for w in WHEELSETS)
    return {"max_lateral_displacement_mm": 1e3 * y, "wheel_lift_fraction": lift,
            "on_track": bool(y <= Y_TABLE and lift == 0.0)}


# ---------------------------------------------------------------- critical speeds, rtf

def critical_speeds(cache=STABILITY_CACHE):
    """The critical speeds of validation/ice1_stability.py's cache, or None with a note."""
    keys = ("critical_speed_nonlinear_kmh", "critical_speed_linear_kmh")
    if importlib.util.find_spec("validation.ice1_stability") is None:
        return dict.fromkeys(keys), "validation/ice1_stability.py is not on this branch"
    if not Path(cache).is_file():
        return dict.fromkeys(keys), f"no cached result at {cache} (python -m " \
                                    "validation.ice1_stability makes it)"
    data = json.loads(Path(cache).read_text())
    return {k: data.get(k) for k in keys}, f"from {cache}"


def run_speed(res):
    """{"sim_s", "wall_s", "rtf", "steps"} of a finished run (its info["stats"])."""
    st = res.info.get("stats", {})
    sim = float(res.t[-1] - res.t[0])
    wall = st.get("wall_s")
    return {"sim_s": sim, "wall_s": wall, "rtf": None if wall is None else wall / sim,
            "steps": st.get("n_steps")}


# ---------------------------------------------------------------- plots

def plot_runs(elastomer_runs, bearing_runs, out=OUT):
    """PNGs: front-bogie bushing and spring loads per scenario (as Figs. 28, 30) and the
    bearing forces and |F_ax|/F_N (as Figs. 25-27). Returns the paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    paths = []
    for k, res in sorted(elastomer_runs.items()):
        for table, label in (("7", "trailing-arm bushing"), ("9", "primary spring")):
            element, bogie, axes = TABLES[table]
            fig, axs = plt.subplots(2, 3, figsize=(13, 6), sharex=True)
            for b in box_names(bogie):
                comp = paper_components(wrench(res, f"{element}_{b}"), axes)
                for ax, c in zip(axs.flat, COMPONENTS):
                    ax.plot(res.t, comp[c], lw=0.6, label=b)
                    ax.set_title(f"{c} [{'N' if c[0] == 'F' else 'N m'}]")
            axs[0, 0].legend(fontsize=7)
            for ax in axs[1]:
                ax.set_xlabel("t [s]")
            fig.suptitle(f"scenario {k}: {label}, front bogie (paper axes, Table {table})")
            fig.tight_layout()
            paths.append(Path(out) / f"{element}_front_s{k}.png")
            fig.savefig(paths[-1], dpi=90)
            plt.close(fig)
    for k, res in sorted(bearing_runs.items()):
        fig, axs = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
        for ws in ("11", "12", "21", "22"):
            for side in ("l", "r"):
                fa, fn = bearing_forces(res, ws + side)
                axs[0].plot(res.t, fa, lw=0.6, label=ws + side)
                axs[1].plot(res.t, fn, lw=0.6)
                axs[2].plot(res.t, np.abs(fa) / fn, lw=0.6)
        axs[2].axhline(PAPER_RATIO_PEAK, color="k", ls="--", lw=0.8, label="paper peak 0.65")
        axs[2].axhline(test_ratio().ratio, color="r", ls=":", lw=0.8, label="EN 12082 test")
        axs[0].set_ylabel("F_ax [N]")
        axs[1].set_ylabel("F_N [N]")
        axs[2].set_ylabel("|F_ax|/F_N")
        axs[2].set_xlabel("t [s]")
        axs[0].legend(fontsize=7, ncol=4)
        axs[2].legend(fontsize=7)
        fig.suptitle(f"scenario {k}: journal-bearing forces (adaptation 1)")
        fig.tight_layout()
        paths.append(Path(out) / f"bearings_s{k}.png")
        fig.savefig(paths[-1], dpi=90)
        plt.close(fig)
    return paths


# ---------------------------------------------------------------- report

def load_cases(*, short=False, rerun=False, track="flexible", out=OUT, available=False,
               contact_model=CONTACT_MODEL):
    """({adaptation: {scenario: Results}}, stale case names, partial case names): every case
    run or reused (:func:`run_case`), or with ``available`` the files as they are, none run:
    the names of those whose key is not the current one, and the interrupted runs of the
    current key used where no current finished run exists (their first part of the
    scenario)."""
    runs = {a: {} for a in ice1_coach.ADAPTATIONS}
    stale, partial = [], []
    for a in ice1_coach.ADAPTATIONS:
        for k in SCENARIOS:
            path = case_path(a, k, short=short, track=track, out=out,
                             contact_model=contact_model)
            if available:   # the files as they are, none run; a file of another key is named
                key = case_key(a, k, short=short, track=track, contact_model=contact_model)

                def current(key_file):
                    return key_file.exists() and key_file.read_text().strip() == key

                cut, cut_key = interrupted_path(path)
                if not current(path.with_suffix(".key")) and cut.exists() and current(cut_key):
                    partial.append(f"{a}_s{k}")
                    runs[a][k] = fmbs.Results.load(cut)
                    continue
                if not path.exists():
                    continue
                if not current(path.with_suffix(".key")):
                    stale.append(f"{a}_s{k}")
                runs[a][k] = fmbs.Results.load(path)
                continue
            runs[a][k] = fmbs.Results.load(run_case(a, k, short=short, track=track,
                                                    rerun=rerun, out=out,
                                                    contact_model=contact_model))
    return runs, stale, partial


def run(*, short=False, rerun=False, track="flexible", out=OUT, plots=True, available=False,
        contact_model=CONTACT_MODEL):
    """Every case (run or reused; ``available``: only the finished files, none run) and the
    comparison as a JSON-ready dict."""
    runs, stale, partial = load_cases(short=short, rerun=rerun, track=track, out=out,
                                      available=available, contact_model=contact_model)
    scen = {k: ice1_coach.scenario(k, short=short) for k in SCENARIOS}
    # an interrupted run is valid up to its end: its part of the scenario stays in the tables
    cut = {f"{a}_s{k}": {"t_s": float(runs[a][k].t[-1]), "t_end_s": float(scen[k].t_end)}
           for a in runs for k in runs[a] if f"{a}_s{k}" in partial}
    ended = {f"{a}_s{k}": ended_early(runs[a][k], scen[k].t_end) for a in runs
             for k in sorted(runs[a]) if f"{a}_s{k}" not in cut
             and ended_early(runs[a][k], scen[k].t_end)}
    for case in ended:
        a, k = case.rsplit("_s", 1)
        del runs[a][int(k)]  # a part of a scenario is no scenario: left out of the tables
    test = test_ratio()
    crit, note = critical_speeds()
    el = runs["elastomers"]
    r = {"tables": tables_json(el),
         "fax_fn_peak": {
             **{f"scenario_{k}": ratio_peaks(res, test.ratio)
                for k, res in sorted(runs["bearings"].items())},
             "paper_peak": PAPER_RATIO_PEAK, "paper_test_ratio": PAPER_TEST_RATIO,
             "en12082_test_ratio": test.ratio, "en12082_F_rn_N": test.F_rn,
             "en12082_F_an_N": test.F_an},
         "en13913": en13913(el, {k: scen[k].share for k in el},
                            {k: scen[k].speed for k in el}) if el else None,
         **crit, "critical_speed_note": note,
         "rtf": {a: run_speed(runs[a][3]) for a in ice1_coach.ADAPTATIONS if 3 in runs[a]},
         "track": track, "short": short, "contact_model": contact_model, "t_skip_s": T_SKIP,
         "cases": {a: sorted(runs[a]) for a in runs}, "ended_early": ended,
         "stale_cases": stale, "partial_cases": cut,
         "run_checks": {f"{a}_s{k}": run_check(res) for a in runs
                        for k, res in sorted(runs[a].items())},
         "differences": list(DIFFERENCES)}
    if plots:
        r["plots"] = [str(p) for p in plot_runs(el, runs["bearings"], out)]
    return r


def _print(r):
    print(f"ICE-1 coach, GEARBODIES D4.2 §6 (track {r['track']}, short={r['short']}, first "
          f"{r['t_skip_s']} s skipped)")
    for case, c in r["run_checks"].items():
        if not c["on_track"]:
            print(f"WARNING {case}: off the track (max |y| {c['max_lateral_displacement_mm']:.1f}"
                  f" mm, wheel lifted in {100 * c['wheel_lift_fraction']:.2g} % of the samples)"
                  ": its loads are not comparable with the paper's")
    for case in r["stale_cases"]:
        print(f"STALE {case}: its run is of another model or setting (key); rerun it with "
              f"--case {case.replace('_s', ':')}")
    for case, e in r["ended_early"].items():
        print(f"ENDED {case} at {e['t_s']:.3f} of {e['t_end_s']:.1f} s: {e['reason']}; left "
              "out of the tables")
    for case, e in r["partial_cases"].items():
        print(f"PARTIAL {case}: interrupted at {e['t_s']:.2f} of {e['t_end_s']:.1f} s; its "
              "figures are those of that first part of the scenario")
    for table, sc in r["tables"].items():
        element, bogie, _ = TABLES[table]
        print(f"\nTable {table}: {element}, {'front' if bogie == 1 else 'rear'} bogie — "
              "fmbs / paper")
        for name, comps in sc.items():
            print(f"  {name}")
            for s in STATS:
                print(f"    {s:12s}" + "".join(
                    f" {c} {comps[c][s][0]:8.0f}/{comps[c][s][1]:<7.0f}" for c in COMPONENTS))
    f = r["fax_fn_peak"]
    print(f"\n|F_ax|/F_N peaks (paper {f['paper_peak']} on the tightest curves; EN 12082 test "
          f"{f['en12082_test_ratio']:.3f}, paper {f['paper_test_ratio']}; F_rn "
          f"{f['en12082_F_rn_N']:.0f} N, F_an {f['en12082_F_an_N']:.0f} N)")
    for k in SCENARIOS:
        if f"scenario_{k}" not in f:
            continue
        row = f[f"scenario_{k}"]
        print(f"  scenario {k}: " + ", ".join(
            f"{ws[-2:]} {v['peak']:.3f} ({v['box']}, t {v['t_s']:.1f} s)" for ws, v in
            row.items()))
    print("\nEN 13913 (levels a, b, c [N] for N1..N3 = 6e6, 2e6, 2e6 cycles; peaks per "
          "1000 km per block)")
    for key, e in (r["en13913"] or {}).items():
        print(f"  {key:16s} box {e['box']}: F_q {e['F_q']:8.0f}  F_d {e['F_d']:7.0f}  levels "
              + " ".join(f"{x:.0f}" for x in e["levels"]))
        print(f"  {'':16s} blocks up to " + " ".join(f"{x:.0f}" for x in e["block_edges"][1:])
              + " N: " + " ".join(f"{x:.0f}" for x in e["peaks_per_1000km"]))
    print(f"\ncritical speeds: nonlinear {r['critical_speed_nonlinear_kmh']}, linear "
          f"{r['critical_speed_linear_kmh']} km/h ({r['critical_speed_note']})")
    for a, s in r["rtf"].items():
        print(f"scenario-3 run, {a}: {s['sim_s']:.2f} s simulated in {s['wall_s']:.1f} s wall "
              f"(rtf {s['rtf']:.1f}, {s['steps']} steps)")
    print("\nDifferences from the paper:")
    for d in r["differences"]:
        print(f"- {d}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--short", action="store_true", help="scenario(k, short=True)")
    p.add_argument("--rerun", action="store_true", help="rerun finished cases")
    p.add_argument("--track", choices=ice1_coach.TRACKS, default="flexible")
    p.add_argument("--available", action="store_true",
                   help="report the finished files as they are (stale ones named), run none")
    p.add_argument("--case", action="append", default=[], metavar="ADAPTATION:K",
                   help="only run these cases (e.g. bearings:1), no report")
    p.add_argument("--contact-model", choices=ice1_coach.CONTACT_MODELS, default=CONTACT_MODEL,
                   help="the coach's contact model (models/ice1_coach.build_model)")
    a = p.parse_args(argv)
    if a.case:
        for c in a.case:
            adaptation, k = c.split(":")
            print(run_case(adaptation, int(k), short=a.short, track=a.track, rerun=a.rerun,
                           contact_model=a.contact_model))
        return
    r = run(short=a.short, rerun=a.rerun, track=a.track, available=a.available,
            contact_model=a.contact_model)
    if a.json:
        print(json.dumps(r, indent=1))
    else:
        _print(r)


if __name__ == "__main__":
    main()
