"""Palmgren–Miner linear damage accumulation and the lives that follow from it.

Damage of one block (one pass of the load collective): ``D = Σ n_i / N_i`` (seed 004
eq. (4.4)–(4.6); Miner 1945, Palmgren 1924); failure at ``D = 1``. ``N_i`` comes from an
:class:`~fatigue.sn_curve.SNCurve`; its lower branch selects the Miner variant
(Haibach, *Betriebsfestigkeit*, 3rd ed. 2006, §3.2):

- ``"original"``   — no damage below the knee (k_2 = inf);
- ``"elementary"`` — Basquin continued below the knee with k_1;
- ``"haibach"``    — continued with k_2 = 2 k_1 − 1;
- ``None``         — the curve as defined (e.g. Eurocode m = 5 with its cut-off).

Lives: blocks to failure ``1/D``; hours ``T_block/(3600 D)``; fatigue mileage
``v·t/D`` (seed 004 eq. (4.7) ``D_i = v × t × n_i`` with ``n_i = 1/D`` blocks to failure,
v the speed in m/s, t the block duration in s; Table 4.4: D = 8.40·10⁻⁶ per 20 s at 10 m/s
gives 2.38·10⁴ km).
"""

import numpy as np

from ._checks import as_counts, as_nonnegative, positive_scalar, same_shape

MINER_RULES = (None, "original", "elementary", "haibach")


def _curve_for_rule(curve, rule):
    if rule is None:
        return curve
    if rule == "original":
        return curve.miner_original()
    if rule == "elementary":
        return curve.miner_elementary()
    if rule == "haibach":
        return curve.miner_haibach()
    raise ValueError(f"`rule` must be one of {MINER_RULES}, got {rule!r}.")


def miner_damage(curve, amplitude, count, *, rule=None):
    """Palmgren–Miner damage ``D = Σ count_i / N(amplitude_i)`` of one block.

    Parameters
    ----------
    curve : SNCurve
    amplitude : array_like
        Load amplitudes (mean-stress corrected if needed), unit of ``curve.SD``. If the curve
        is defined on ranges (``curve.quantity == "range"``, e.g. Eurocode) they are doubled.
    count : array_like
        Cycles per amplitude, finite and >= 0; same shape as `amplitude`.
    rule : {None, "original", "elementary", "haibach"}
        Miner variant, see the module docstring. None uses `curve` as given.

    Returns
    -------
    float
        Damage per block (dimensionless).
    """
    a = as_nonnegative(amplitude, "amplitude")
    c = as_counts(count)
    same_shape([a, c], ["amplitude", "count"])
    sn = _curve_for_rule(curve, rule)
    S = 2.0 * a if sn.quantity == "range" else a
    N = sn.cycles(S)
    return float(np.sum(np.where(c > 0.0, c / N, 0.0)))


def _damage(damage):
    D = float(damage)
    if not (np.isfinite(D) and D >= 0.0):
        raise ValueError(f"`damage` must be finite and >= 0, got {damage!r}.")
    return D


def life_blocks(damage):
    """Blocks to failure ``1/D`` (inf for D = 0)."""
    D = _damage(damage)
    return np.inf if D == 0.0 else 1.0 / D


def life_hours(damage, block_duration):
    """Hours to failure, `block_duration` in s: ``T/(3600 D)``."""
    T = positive_scalar(block_duration, "block_duration")
    return life_blocks(damage) * T / 3600.0


def fatigue_mileage(damage, speed, block_duration):
    """Fatigue mileage in km, seed 004 eq. (4.7): ``v·t/D`` with v in m/s and t in s."""
    v = positive_scalar(speed, "speed")
    T = positive_scalar(block_duration, "block_duration")
    return life_blocks(damage) * v * T / 1000.0
