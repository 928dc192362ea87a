"""Andrews' squeezer in minimal coordinates (the Test Set's 27-unknown index-1 DAE) through
fmbs's BDF, side by side with CasADi's IDAS (SUNDIALS) on the same equations
(validation/andrews_minimal.py), same tolerances, same error test (all components).

    python -m benchmarks.andrews_vs_idas [--json] [--repeat 3]

Columns: ``fmbs`` is the compiled BDF (`solve_dae_jit`) with the jitted residual and the
finite-difference iteration matrix; ``fmbs+J`` the same with the analytic iteration matrix
`jac_andrews` below (IDAS gets its exact Jacobian from CasADi); ``fmbs_py`` `solve_dae`, the
same BDF calling the jitted residual as a Python function (through a C callback). Wall times
are the best of ``repeat`` runs of the integration alone: model set-up and numba compilation
are excluded (a warm-up call first), IDAS's integrator object is built before timing.
``ratio`` is fmbs / IDAS.
"""

import argparse
import json
import math
import time

import numpy as np
from numba import njit

from fmbs.integrate import solve_dae, solve_dae_jit
from validation import andrews_minimal as am

TOLERANCES = (1e-6, 1e-8, 1e-10)

# Constraint terms g_k = sum_t C_t trig_t(phi_t) + const, phi_t a sum of angles (below).
# Angle combinations (rows) over q = (beta, Theta, gamma, Phi, delta, Omega, epsilon):
_ALPHA = np.array([
    [1, 0, 0, 0, 0, 0, 0],      # 0: beta
    [1, 1, 0, 0, 0, 0, 0],      # 1: beta + Theta
    [0, 0, 1, 0, 0, 0, 0],      # 2: gamma
    [0, 0, 0, 1, 1, 0, 0],      # 3: Phi + delta
    [0, 0, 0, 0, 1, 0, 0],      # 4: delta
    [0, 0, 0, 0, 0, 1, 1],      # 5: Omega + epsilon
    [0, 0, 0, 0, 0, 0, 1],      # 6: epsilon
], dtype=np.float64)
# Per constraint k (am.constraints): 4 terms (angle index, is_sin, length name, sign).
_TERMS = (
    ((0, 0, "rr", 1), (1, 0, "d", -1), (2, 1, "ss", -1), (0, 0, "", 0)),
    ((0, 1, "rr", 1), (1, 1, "d", -1), (2, 0, "ss", 1), (0, 0, "", 0)),
    ((0, 0, "rr", 1), (1, 0, "d", -1), (3, 1, "e", -1), (4, 0, "zt", -1)),
    ((0, 1, "rr", 1), (1, 1, "d", -1), (3, 0, "e", 1), (4, 1, "zt", -1)),
    ((0, 0, "rr", 1), (1, 0, "d", -1), (5, 0, "zf", -1), (6, 1, "u", -1)),
    ((0, 1, "rr", 1), (1, 1, "d", -1), (5, 1, "zf", -1), (6, 0, "u", 1)),
)
_IDX = {name: k for k, name in enumerate(am.PARAM_NAMES)}
_TERM_ANGLE = np.array([[t[0] for t in row] for row in _TERMS], dtype=np.int64)
_TERM_SIN = np.array([[t[1] for t in row] for row in _TERMS], dtype=np.int64)
_TERM_PARAM = np.array([[_IDX[t[2]] if t[2] else 0 for t in row] for row in _TERMS],
                       dtype=np.int64)
_TERM_SIGN = np.array([[t[3] for t in row] for row in _TERMS], dtype=np.float64)


@njit(cache=True)
def jac_andrews(t, y, yp, cj, pv, J):
    """Iteration matrix ``dF/dy + cj dF/dyp`` of `am.residual_jit` (filled into zeroed J).

    With ``F = [q' - v; v' - w; M(q) w - f(q, v) + G(q)^T lam; G(q) w + gqq(q, v)]``. The
    constraints are sums of terms ``T = c trig(phi)``, ``phi = alpha . q``, so
    ``G[k, i] = sum T' alpha_i``, ``d2 g_k / dq_i dq_m = -sum T alpha_i alpha_m`` and
    ``gqq_k = -sum T (alpha . v)^2`` (``T'`` the derivative of the term in ``phi``).
    """
    m2, m4, m6 = pv[1], pv[3], pv[5]
    xb, yb, xc, yc = pv[16], pv[17], pv[18], pv[19]
    c0, l0 = pv[20], pv[21]
    da, e, ea, rr = pv[24], pv[25], pv[26], pv[27]
    sc, sd = pv[32], pv[33]
    u, zf, zt, fa = pv[36], pv[39], pv[40], pv[41]
    r4 = e - ea
    r6 = zf - fa
    q = y[0:7]
    v = y[7:14]
    w = y[14:21]
    lam = y[21:27]
    th, ga, ph, om = q[1], q[2], q[3], q[5]
    bep, thp, php, dep, omp, epp = v[0], v[1], v[3], v[4], v[5], v[6]
    sth, cth = math.sin(th), math.cos(th)
    sph, cph = math.sin(ph), math.cos(ph)
    som, com = math.sin(om), math.cos(om)
    sga, cga = math.sin(ga), math.cos(ga)

    # kinematic rows
    for i in range(14):
        J[i, i] = cj
        J[i, 7 + i] = -1.0

    # --- rows 14..20: M w - f + G^T lam
    # M(q) w
    M00 = pv[0] * pv[28] ** 2 + pv[7] + m2 * (rr * rr - 2.0 * rr * da * cth + da * da) + pv[8]
    M01 = m2 * (da * da - rr * da * cth) + pv[8]
    M11 = m2 * da * da + pv[8]
    M22 = pv[2] * (pv[30] ** 2 + pv[31] ** 2) + pv[9]
    M33 = m4 * r4 * r4 + pv[10]
    M34 = m4 * (r4 * r4 + zt * r4 * sph) + pv[10]
    M44 = (m4 * (zt * zt + 2.0 * zt * r4 * sph + r4 * r4) + pv[10]
           + pv[4] * (pv[34] ** 2 + pv[35] ** 2) + pv[11])
    M55 = m6 * r6 * r6 + pv[12]
    M56 = m6 * (r6 * r6 - u * r6 * som) + pv[12]
    M66 = (m6 * (r6 * r6 - 2.0 * u * r6 * som + u * u) + pv[12]
           + pv[6] * (pv[37] ** 2 + pv[38] ** 2) + pv[13])
    Mw = ((0, 0, M00), (0, 1, M01), (1, 0, M01), (1, 1, M11), (2, 2, M22), (3, 3, M33),
          (3, 4, M34), (4, 3, M34), (4, 4, M44), (5, 5, M55), (5, 6, M56), (6, 5, M56),
          (6, 6, M66))
    for entry in Mw:
        J[14 + entry[0], 14 + entry[1]] = entry[2]
    # d(M w)/dq
    a = m2 * rr * da * sth
    J[14, 1] += 2.0 * a * w[0] + a * w[1]
    J[15, 1] += a * w[0]
    b = m4 * zt * r4 * cph
    J[17, 3] += b * w[4]
    J[18, 3] += b * w[3] + 2.0 * b * w[4]
    c = -m6 * u * r6 * com
    J[19, 5] += c * w[6]
    J[20, 5] += c * w[5] + 2.0 * c * w[6]
    # -df/dq, -df/dv
    k2 = m2 * da * rr
    J[14, 1] += k2 * thp * (thp + 2.0 * bep) * cth
    J[14, 7] += 2.0 * k2 * thp * sth
    J[14, 8] += k2 * (2.0 * thp + 2.0 * bep) * sth
    J[15, 1] -= k2 * bep * bep * cth
    J[15, 7] -= 2.0 * k2 * bep * sth
    xd = xb + sd * cga + sc * sga
    yd = yb + sd * sga - sc * cga
    dx, dy = xd - xc, yd - yc
    a1 = -sd * sga + sc * cga          # d xd / d gamma
    b1 = sd * cga + sc * sga           # d yd / d gamma
    length = math.sqrt(dx * dx + dy * dy)
    fs = -c0 * (length - l0) / length
    s_ = dx * a1 + dy * b1
    dfs = -c0 * l0 / (length * length) * (s_ / length)
    J[16, 2] -= dfs * s_ + fs * (a1 * a1 + b1 * b1 - dx * b1 + dy * a1)
    k4 = m4 * zt * r4
    J[17, 3] -= -k4 * dep * dep * sph
    J[17, 11] -= 2.0 * k4 * dep * cph
    J[18, 3] -= k4 * php * (php + 2.0 * dep) * sph
    J[18, 10] -= -k4 * (2.0 * php + 2.0 * dep) * cph
    J[18, 11] -= -2.0 * k4 * php * cph
    k6 = m6 * u * r6
    J[19, 5] -= k6 * epp * epp * som
    J[19, 13] -= -2.0 * k6 * epp * com
    J[20, 5] -= -k6 * omp * (omp + 2.0 * epp) * som
    J[20, 12] -= k6 * (2.0 * omp + 2.0 * epp) * com
    J[20, 13] -= 2.0 * k6 * omp * com

    # --- constraint terms: G^T lam (rows 14..20), G w + gqq (rows 21..26)
    phi = np.zeros(7)
    phid = np.zeros(7)
    for r in range(7):
        for i in range(7):
            phi[r] += _ALPHA[r, i] * q[i]
            phid[r] += _ALPHA[r, i] * v[i]
    for k in range(6):
        for m in range(4):
            sign = _TERM_SIGN[k, m]
            if sign == 0.0:
                continue
            r = _TERM_ANGLE[k, m]
            coef = sign * pv[_TERM_PARAM[k, m]]
            if _TERM_SIN[k, m]:
                T, Td = coef * math.sin(phi[r]), coef * math.cos(phi[r])
            else:
                T, Td = coef * math.cos(phi[r]), -coef * math.sin(phi[r])
            aw = 0.0
            for j in range(7):
                aw += _ALPHA[r, j] * w[j]
            for i in range(7):
                ai = _ALPHA[r, i]
                if ai == 0.0:
                    continue
                G_ki = Td * ai
                J[14 + i, 21 + k] += G_ki             # d(G^T lam)/d lam
                J[21 + k, 14 + i] += G_ki             # d(G w)/dw
                # d(G^T lam)_i/dq_m = lam_k d2g_k/dq_i dq_m; d(G w)_k/dq_i likewise
                for mm in range(7):
                    J[14 + i, mm] += -lam[k] * T * ai * _ALPHA[r, mm]
                J[21 + k, i] += -T * ai * aw
                # gqq_k = -sum T (alpha . v)^2
                J[21 + k, i] += -Td * ai * phid[r] * phid[r]
                J[21 + k, 7 + i] += -2.0 * T * phid[r] * ai


def run_fmbs(tol, p, repeat=1, jit=True, jac=None):
    y0, yp0 = am.initial_values(p)
    pv = am.parameter_vector(p)
    if jit:
        def solve():
            return solve_dae_jit(am.residual_jit, (0.0, am.T_END), y0, yp0, args=pv,
                                 jac=jac, rtol=tol, atol=tol)
    else:
        def fun(t, y, yp):
            out = np.empty(27)
            am.residual_jit(t, y, yp, pv, out)
            return out

        def solve():
            return solve_dae(fun, (0.0, am.T_END), y0, yp0, rtol=tol, atol=tol)
    solve()  # compile (and warm up)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        sol = solve()
        best = min(best, time.perf_counter() - t0)
    q = sol.y[-1, :7]
    return {"scd": am.scd(q, p["q_ref"]), "wall_s": best, "steps": sol.stats["n_steps"],
            "nfev": sol.stats["nfev"], "njev": sol.stats["njev"], "status": sol.status}


def run(tolerances=TOLERANCES, repeat=3):
    p = am.load_parameters()
    out = {}
    for tol in tolerances:
        f = run_fmbs(tol, p, repeat)
        fj = run_fmbs(tol, p, repeat, jac=jac_andrews)
        fp = run_fmbs(tol, p, repeat, jit=False)
        idas = min((am.run_idas(tol, tol, p) for _ in range(repeat)), key=lambda r: r["wall_s"])
        out[f"{tol:.0e}"] = {
            "fmbs": f,
            "fmbs_jac": fj,
            "fmbs_py": fp,
            "idas": {"scd": idas["scd"], "wall_s": idas["wall_s"],
                     "steps": idas["stats"].get("nsteps"), "nfev": idas["stats"].get("nfevals")},
            "wall_ratio": f["wall_s"] / idas["wall_s"],
            "wall_ratio_jac": fj["wall_s"] / idas["wall_s"],
        }
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    out = run(repeat=args.repeat)
    cols = ("fmbs", "fmbs_jac", "fmbs_py", "idas")
    if args.json:
        print(json.dumps({k: {**{c: {"scd": v[c]["scd"], "wall_s": v[c]["wall_s"]} for c in cols},
                              "wall_ratio": v["wall_ratio"],
                              "wall_ratio_jac": v["wall_ratio_jac"]}
                          for k, v in out.items()}, indent=1))
        return
    head = {"fmbs": "fmbs (jit, FD J)", "fmbs_jac": "fmbs+J (jit)", "fmbs_py": "fmbs_py",
            "idas": "IDAS"}
    print(f"{'':>7s} | " + " | ".join(f"{head[c]:^29s}" for c in cols) + " |   ratio")
    print(f"{'tol':>7s} | " + " | ".join(f"{'scd':>5s} {'steps':>5s} {'nfev':>6s} {'wall ms':>8s}"
                                          for _ in cols) + " | fmbs  +J")
    for tol, v in out.items():
        cells = [f"{v[c]['scd']:5.2f} {v[c]['steps']:5d} {v[c]['nfev']:6d} "
                 f"{v[c]['wall_s'] * 1e3:8.2f}" for c in cols]
        print(f"{tol:>7s} | " + " | ".join(cells)
              + f" | {v['wall_ratio']:.2f}  {v['wall_ratio_jac']:.2f}")


if __name__ == "__main__":
    main()
