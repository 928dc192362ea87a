"""Fatigue in the frequency domain (Dietz et al., §2–3): the stresses of a linear system as
its outputs (C_σ = B C_y, D_σ = B D_y) or their covariances P(σ) = B P(y) Bᵀ (eq. 7, for y,
ẏ and ÿ alike), the spectral moments λ0, λ2, λ4 (eq. 12) → the damage per second by the
narrow band (Rayleigh), Dirlik and Tovo–Benasciutti formulas and by the Kowalewski class
matrix (eq. 11–16) with the mean-stress transformation (eq. 10, ψ = 0.7 in the paper).

Narrow band, Dirlik and TB integrate their amplitude densities over the S–N curve as given
(knee, lower branch, cut-off, after the Miner ``rule``: fatigue.damage_intensity_sn), as the
rainflow count of the time route does, with the dynamic stress about zero mean; the
Kowalewski matrix uses the curve as given and the static mean. (The closed forms of
fatigue.spectral continue Basquin's line below the knee: on a curve with k_2 > k_1 they
count the many small cycles of a vehicle's stresses far too high.) Dirlik and TB need m1
(and m0.75, m1.5), which only the PSD gives: it is integrated on a frequency grid and
checked against the covariance's m0, m2, m4 (grid too coarse → ValueError).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import fatigue
from fmbs.linear.covariance import Covariance
from fmbs.linear.statespace import StateSpace

from .correction import MeanStressCorrection
from .stress_matrix import as_stress_matrix

__all__ = ["SpectralFatigue", "spectral_fatigue", "stress_covariance", "stress_statespace"]

SPECTRAL_METHODS = ("narrow_band", "dirlik", "tovo_benasciutti")
GRID_RTOL = 0.01  # PSD moments on the grid vs the covariance's: 1 % (the grid's quadrature)
N_AMPLITUDE, AMPLITUDE_REACH = 200, 8.0  # Kowalewski classes: 0 … 8 s0 (exp(−32) beyond)
N_MEAN, MEAN_REACH = 49, 6.0  # and the static mean ± 6 s0 ν


def _rows_of(what, names, wanted):
    pos = {s: k for k, s in enumerate(names)}
    missing = [c for c in wanted if c not in pos]
    if missing:
        raise ValueError(f"{what} lacks the output(s) {missing[:8]} that the stress matrix "
                         f"needs ({len(missing)} missing; its outputs: {list(names)[:8]} …).")
    return np.array([pos[c] for c in wanted], dtype=np.int64)


def stress_statespace(ss, source, unit="MPa") -> StateSpace:
    """The StateSpace whose outputs are the stresses ``"<location>.<component>"``:
    C_σ = B C_y, D_σ = B D_y with y the outputs of ``ss`` named by B's columns."""
    if not isinstance(ss, StateSpace):
        raise TypeError(f"stress_statespace: `ss` must be a StateSpace, got {type(ss).__name__}.")
    S = as_stress_matrix(source)
    i = _rows_of("stress_statespace: the StateSpace", ss.outputs, S.columns)
    return StateSpace(ss.A, ss.B, S.matrix @ ss.C[i], S.matrix @ ss.D[i], ss.states, ss.inputs,
                      S.rows, [unit] * len(S.rows))


def stress_covariance(cov, source, unit="MPa") -> Covariance:
    """P(σ^(k)) = B P(y^(k)) Bᵀ for every derivative k of ``cov`` (Dietz et al., eq. 7), a
    Covariance of the outputs ``"<location>.<component>"`` whose PSD is B S_yy Bᵀ."""
    if not isinstance(cov, Covariance):
        raise TypeError(f"stress_covariance: `cov` must be a fmbs.linear Covariance, got "
                        f"{type(cov).__name__}.")
    S = as_stress_matrix(source)
    i = _rows_of("stress_covariance: the covariance", cov.outputs, S.columns)
    B = S.matrix
    P = np.einsum("ij,kjl,ml->kim", B, cov.P[:, i][:, :, i], B)

    def psd(omega):
        return B @ cov.output_psd(omega)[:, i][:, :, i] @ B.T

    return Covariance(S.rows, [unit] * len(S.rows), P, cov.method,
                      {**cov.info, "stress_matrix": True}, psd)


@dataclass(frozen=True)
class SpectralFatigue:
    """One stress's spectral fatigue over ``duration`` [s]: Hz-convention moments ``m``
    (m0 … m4), the rates of eq. 13–16, the damage per second ``intensity`` and per block
    ``damage`` by method, and the Kowalewski matrix (cycles per amplitude × mean class)."""

    name: str
    duration: float
    m: dict
    rates: fatigue.CrossingRates
    intensity: dict
    damage: dict
    kowalewski: np.ndarray
    amplitude_edges: np.ndarray
    mean_edges: np.ndarray


def _grid(m0, m2, m4):
    """Log grid from 1e-3 ν0 to 100 ν_p [Hz], 2000 points per decade."""
    lo, hi = 1e-3 * np.sqrt(m2 / m0), 100.0 * np.sqrt(m4 / m2)
    return np.geomspace(lo, hi, int(2000 * np.log10(hi / lo)) + 1)


def _psd_moments(cov, name, f, m_cov):
    h = cov.spectral_handover(name, f)
    got = fatigue.spectral_moments(h["f"], h["S"], (0, 0.75, 1, 1.5, 2, 4))
    for j, key in ((0, "m0"), (4, "m2"), (5, "m4")):
        if abs(got[j] - m_cov[key]) > GRID_RTOL * m_cov[key]:
            raise ValueError(f"spectral fatigue of '{name}': the PSD on the frequency grid "
                             f"({h['f'][0]:.3g}–{h['f'][-1]:.3g} Hz, {h['f'].size} points) gives "
                             f"{key} = {got[j]:.6g}, the covariance {m_cov[key]:.6g} (more than "
                             f"{GRID_RTOL:.0%} apart): give a finer or wider `f`.")
    return dict(zip(("m075", "m1", "m15"), got[[1, 2, 3]]))


def kowalewski_damage(m0, m2, m4, curve, correction, duration, mean=0.0, rule=None):
    """(damage, matrix, amplitude edges, mean edges) of the Kowalewski matrix (Dietz et al.,
    eq. 11) over ``duration`` [s]: class centres → ``correction`` → Miner on ``curve``."""
    rates = fatigue.crossing_rates(m0, m2, m4)
    s0 = np.sqrt(m0)
    ae = np.append(np.linspace(0.0, AMPLITUDE_REACH * s0, N_AMPLITUDE + 1), np.inf)
    sd = s0 * float(rates.nu)
    if sd > 0.0:
        me = np.concatenate([[-np.inf], mean + np.linspace(-MEAN_REACH, MEAN_REACH, N_MEAN + 1)
                             * sd, [np.inf]])
    else:
        me = np.array([mean - 1.0, mean + 1.0])
    K = fatigue.kowalewski_matrix(m0, m2, m4, ae, me, mean=mean, duration=duration)
    a_c = np.append(0.5 * (ae[:-2] + ae[1:-1]), ae[-2])  # the open class at its lower edge
    fin = me[np.isfinite(me)]
    m_c = np.concatenate([[fin[0]], 0.5 * (fin[:-1] + fin[1:]), [fin[-1]]]) if sd > 0.0 \
        else np.array([mean])
    A, M = np.meshgrid(a_c, m_c, indexing="ij")
    eq = correction.apply(A.ravel(), M.ravel())
    D = fatigue.miner_damage(curve, amplitude=eq, count=K.ravel(), rule=rule)
    return D, K, ae, me


def spectral_fatigue(cov_sigma, curve, correction, *, duration, outputs=None, f=None,
                     mean=None, rule=None) -> dict:
    """{output: SpectralFatigue} of the stresses of ``cov_sigma`` (a Covariance of order 2,
    e.g. from :func:`stress_covariance`) over ``duration`` [s]; ``correction`` (a
    MeanStressCorrection, ψ = fatigue.PSI_FREQUENCY_DOMAIN in Dietz et al.) and ``mean``
    ({output: static stress}, default 0) enter the Kowalewski damage; ``f`` [Hz] the grid of
    the PSD for Dirlik and TB (default: a log grid around the covariance's rates)."""
    if not isinstance(cov_sigma, Covariance):
        raise TypeError(f"spectral_fatigue: `cov_sigma` must be a Covariance, got "
                        f"{type(cov_sigma).__name__}.")
    if cov_sigma.P.shape[0] < 3:
        raise ValueError(f"spectral_fatigue: the covariance has no derivative terms (order "
                         f"{cov_sigma.P.shape[0] - 1}); λ2 and λ4 (Dietz et al., eq. 12–14) "
                         "need the covariances of the first and second time derivatives: "
                         "compute it with fmbs.linear.covariance(..., order=2).")
    if not isinstance(correction, MeanStressCorrection):
        raise TypeError("spectral_fatigue: `correction` must be a MeanStressCorrection.")
    T = float(duration)
    if not (np.isfinite(T) and T > 0.0):
        raise ValueError(f"spectral_fatigue: `duration` [s] must be positive, got {duration!r}.")
    names = list(cov_sigma.outputs) if outputs is None else list(outputs)
    mean = {} if mean is None else dict(mean)
    sn = fatigue.curve_for_rule(curve, rule)
    out = {}
    for name in names:
        lam = cov_sigma.moments(name)
        m = {"m0": lam[0], "m2": lam[1] / (2 * np.pi) ** 2, "m4": lam[2] / (2 * np.pi) ** 4}
        rates = fatigue.crossing_rates(m["m0"], m["m2"], m["m4"])
        m.update(_psd_moments(cov_sigma, name, _grid(m["m0"], m["m2"], m["m4"])
                              if f is None else f, m))
        d = {method: fatigue.damage_intensity_sn(sn, method, m["m0"], m["m2"], m["m4"],
                                                 m1=m["m1"], m075=m["m075"], m15=m["m15"])
             for method in ("narrow_band", "dirlik", "tovo_benasciutti")}
        Dk, K, ae, me = kowalewski_damage(m["m0"], m["m2"], m["m4"], curve, correction, T,
                                          float(mean.get(name, 0.0)), rule)
        d["kowalewski"] = Dk / T
        out[name] = SpectralFatigue(name, T, {key: float(v) for key, v in m.items()}, rates, d,
                                    {key: v * T for key, v in d.items()}, K, ae, me)
    return out
