"""The columns a contact element tabulates for each contact point: from a point's rolling
radius, contact angle, lateral position and profile curvatures to the Hertz ellipse and
Kalker's coefficients (shared by the lateral table of ``wheelrail.contact.pack_table`` and the
roll table of ``wheelrail.roll_table``).

Per point, the 8 input columns (r, δ, e, A, B, C11, C22, C23) [m, rad, m, 1/m, 1/m, -, -, -]
with A = 1/(2 r) in the rolling direction (straight rail) and B = ½ (transverse curvature
sum) clamped to ``MIN_TRANSVERSE_CURVATURE``/2, Kalker's coefficients for the a/b of the Hertz
ellipse (which depends on A/B only, Johnson 1985, §4.2) at Poisson's ratio ν
(wheelrail/kalker.py); then ``with_hertz`` appends the ellipse's semi-axes a, b [m] and its
stiffness K [N/m^1.5] at N = 1 N.
"""

import numpy as np

from .hertz import effective_modulus, hertz_ellipse, hertz_ellipse_jit
from .kalker import coefficient_grid, creep_coefficients, creep_coefficients_jit

#: Smallest transverse curvature sum used for Hertz [1/m]: conformal contacts (the S1002 flange
#: root on the rail's gauge corner) have a near-zero or negative sum, where the Hertz ellipse
#: degenerates; it is clamped to a 10 m radius.
MIN_TRANSVERSE_CURVATURE = 0.05

NO_SECOND_CONTACT = 1.0   # gap [m] stored where a wheel has no second contact
N_INPUT = 8            # r, δ, e, A, B, C11, C22, C23
N_WHEEL = N_INPUT + 3  # ... and the Hertz a, b, stiffness at N = 1 N


def point_columns(r, delta, e, kw, kr, *, E, nu, compiled=False):
    """(k, N_INPUT) columns of k contact points from their rolling radius r [m], contact angle
    δ [rad], lateral position e relative to the wheelset centre [m] and the transverse
    curvatures of wheel kw and rail kr [1/m] (NaN rows where a point is absent stay NaN).
    ``compiled``: Kalker's coefficients interpolated linearly on the 513-point grid of
    ``kalker.coefficient_grid`` (relative difference about 1e-5, 300× faster; for the 10^4
    rows of a roll table) instead of from Kalker's table directly."""
    r, delta, e, kw, kr = (np.asarray(v, float).ravel() for v in (r, delta, e, kw, kr))
    E_star = effective_modulus(E, nu)
    A = 0.5 / r
    B = 0.5 * np.maximum(kw - kr, MIN_TRANSVERSE_CURVATURE)
    C = np.full((r.size, 3), np.nan)
    grid = coefficient_grid(nu) if compiled else None
    for k in range(r.size):
        if not np.isfinite(A[k] + B[k]):
            continue
        if compiled:
            a, b = hertz_ellipse_jit(A[k], B[k], 1.0, E_star)[:2]
            C[k] = creep_coefficients_jit(a / b, *grid)[:3]
        else:
            h = hertz_ellipse(A[k], B[k], 1.0, E_star)
            C[k] = creep_coefficients(h.a / h.b, nu)[:3]
    return np.column_stack([r, delta, e, A, B, C])


def with_hertz(wheel, E_star):
    """The (k, N_INPUT) columns of a wheel with the Hertz solution at N = 1 N of each row's
    curvature sums A, B appended: semi-axes a, b [m] and stiffness K [N/m^1.5] (N = K δ^1.5;
    Johnson 1985, §4.2, `hertz.hertz_ellipse_jit`), which scale as N^(1/3); tabulated once
    instead of solved for the elliptic integrals at every contact evaluation (zeros where A,
    B do not form an ellipse, as the solver gives)."""
    hz = np.zeros((wheel.shape[0], 3))
    for k in range(wheel.shape[0]):
        a1, b1, _, _, K, _ = hertz_ellipse_jit(wheel[k, 3], wheel[k, 4], 1.0, E_star)
        hz[k] = a1, b1, K
    return np.column_stack([wheel, hz])
