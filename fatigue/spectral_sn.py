"""Spectral fatigue damage on the S–N curve as given: knee, lower branch and cut-off.

The closed forms of :mod:`fatigue.spectral` integrate a Basquin line ``N S_a^k = C`` continued
below the knee. A curve with a lower branch (slope ``k_2``, e.g. Eurocode 3's 5, Haibach's
``2 k_1 − 1``), a fatigue limit or a cut-off ``N_L`` gives far less damage from the small
cycles, and a rainflow count on that curve (:func:`fatigue.miner_damage`) uses it: the two
routes of a durability chain then disagree by the curve alone. Here the damage intensity is
the integral of the method's amplitude density over the curve as it is,

    ``d = Σ_j ν_j ∫₀^∞ p_j(S_a) / N(S_a) dS_a``

(``N`` of :meth:`SNCurve.cycles`, on ranges ``2 S_a`` for a range curve; 1/N = 0 below a
fatigue limit or the cut-off), with each method's densities ``p_j`` and cycle rates ``ν_j``
in ``Z = S_a/√m0`` (moments in the Hz convention of :mod:`fatigue.spectral`):

- narrow band (Miles 1954): Rayleigh ``Z e^(−Z²/2)`` at ``ν_0 = √(m2/m0)``;
- Dirlik (1985): ``G1/Q e^(−Z/Q) + G2 Z/R² e^(−Z²/(2R²)) + G3 Z e^(−Z²/2)`` at
  ``ν_p = √(m4/m2)``, the coefficients of :func:`fatigue.damage_dirlik`;
- Tovo–Benasciutti (α_0.75; Benasciutti & Tovo 2006): ``b`` × the narrow band plus
  ``(1 − b)`` × the range-counting density, Rayleigh of scale ``α_2`` at ``ν_p``, whose
  Basquin integral ``α_2^(k−1) d_NB`` is the closed form's second term;
- Zhao–Baker (1992): ``w a b Z^(b−1) e^(−a Z^b) + (1 − w) Z e^(−Z²/2)`` at ``ν_p``.

On a single line (``k_2 = k_1``, no cut-off) each equals its closed form (tests: to 1e-8).
The integral is adaptive quadrature (scipy.integrate.quad) split at the knee and the cut-off.
"""

import numpy as np
from scipy.integrate import quad
from scipy.special import gamma

from ._checks import positive_scalar
from .sn_curve import SNCurve
from .spectral import _alpha2, bandwidth_parameter

__all__ = ["SN_METHODS", "amplitude_density", "damage_intensity_sn"]

SN_METHODS = ("narrow_band", "dirlik", "tovo_benasciutti", "zhao_baker")
QUAD_EPSREL = 1e-10


def _rayleigh(scale):
    return lambda z: z / scale**2 * np.exp(-0.5 * (z / scale) ** 2)


def amplitude_density(method, m0, m2, m4, *, m1=None, m075=None, m15=None):
    """[(ν_j [1/s], p_j)] of ``method``: the cycle rates and amplitude densities p_j(Z) in
    Z = S_a/√m0 (module docstring) of a Gaussian process with Hz-convention moments ``m0``
    [unit²], ``m2`` [unit² Hz²], ``m4`` [unit² Hz⁴]; Dirlik needs ``m1``, Tovo–Benasciutti
    ``m075`` and ``m15``. Each p_j integrates to its weight (the weights sum to 1)."""
    if method not in SN_METHODS:
        raise ValueError(f"`method` must be one of {SN_METHODS}, got {method!r}.")
    m0, m2, m4 = (positive_scalar(m, n) for m, n in ((m0, "m0"), (m2, "m2"), (m4, "m4")))
    a2 = float(_alpha2(m0, m2, m4))
    nu_0, nu_p = np.sqrt(m2 / m0), np.sqrt(m4 / m2)
    if method == "narrow_band" or a2 >= 1.0 - 1e-12:
        return [(nu_0, _rayleigh(1.0))]
    if method == "dirlik":
        if m1 is None:
            raise ValueError("`m1` is required for the Dirlik density.")
        xm = positive_scalar(m1, "m1") / m0 * np.sqrt(m2 / m4)
        G1 = 2.0 * (xm - a2**2) / (1.0 + a2**2)
        R = (a2 - xm - G1**2) / (1.0 - a2 - G1 + G1**2)
        G2 = (1.0 - a2 - G1 + G1**2) / (1.0 - R)
        G3 = 1.0 - G1 - G2
        Q = 1.25 * (a2 - G3 - G2 * R) / G1
        second = _rayleigh(abs(R)) if R != 0.0 else (lambda z: 0.0 * z)
        return [(nu_p, lambda z: (G1 / Q * np.exp(-z / Q) + G2 * second(z)
                                  + G3 * _rayleigh(1.0)(z)))]
    if method == "tovo_benasciutti":
        if m075 is None or m15 is None:
            raise ValueError("`m075` and `m15` are required for the Tovo–Benasciutti density.")
        a075 = float(bandwidth_parameter(m0, m075, m15))
        b = (a075**2 - a2**2) / (1.0 - a2**2)
        return [(nu_0 * b, _rayleigh(1.0)), (nu_p * (1.0 - b), _rayleigh(a2))]
    a = 8.0 - 7.0 * a2
    bw = 1.1 if a2 < 0.9 else 1.1 + 9.0 * (a2 - 0.9)
    w = (1.0 - a2) / (1.0 - np.sqrt(2.0 / np.pi) * gamma(1.0 + 1.0 / bw) * a ** (-1.0 / bw))
    return [(nu_p, lambda z: (w * a * bw * z ** (bw - 1.0) * np.exp(-a * z**bw)
                              + (1.0 - w) * _rayleigh(1.0)(z)))]


def damage_intensity_sn(curve, method, m0, m2, m4, *, m1=None, m075=None, m15=None):
    """Damage per second [1/s] of a stationary Gaussian stress with Hz-convention moments
    ``m0`` … ``m4`` (unit of ``curve.SD``) on ``curve`` (a :class:`SNCurve`, as given: knee,
    ``k_2``, cut-off) by ``method`` (:data:`SN_METHODS`), the mean stress not corrected
    (module docstring)."""
    if not isinstance(curve, SNCurve):
        raise TypeError(f"`curve` must be an SNCurve, got {type(curve).__name__}.")
    parts = amplitude_density(method, m0, m2, m4, m1=m1, m075=m075, m15=m15)
    s0 = np.sqrt(float(m0))
    to_S = 2.0 * s0 if curve.quantity == "range" else s0     # S (curve quantity) per unit Z
    z_knee, z_cut = curve.SD / to_S, curve.S_L / to_S

    def inverse_n(z):   # 1/N(S) of SNCurve.cycles, 0 below a fatigue limit or the cut-off
        S = z * to_S
        if S >= curve.SD:
            return (S / curve.SD) ** curve.k_1 / curve.ND
        if np.isinf(curve.k_2) or S < curve.S_L:
            return 0.0
        return (S / curve.SD) ** curve.k_2 / curve.ND

    d = 0.0
    for nu, p in parts:
        upper = quad(lambda z: p(z) * inverse_n(z), z_knee, np.inf, epsrel=QUAD_EPSREL,
                     limit=200)[0]
        lower = (quad(lambda z: p(z) * inverse_n(z), z_cut, z_knee, epsrel=QUAD_EPSREL,
                      limit=200)[0] if z_knee > z_cut and not np.isinf(curve.k_2) else 0.0)
        d += nu * (upper + lower)
    return float(d)
