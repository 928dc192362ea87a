"""Palmgren–Miner linear damage accumulation and the lives that follow from it.

Damage of one block (one pass of the load collective): ``D = Σ n_i / N_i`` (the SUV-frame
chapter, eq. (4.4)–(4.6); Miner 1945, Palmgren 1924); failure at ``D = 1``. ``N_i`` comes
from an :class:`~fatigue.sn_curve.SNCurve`; its lower branch selects the Miner variant
(Haibach, *Betriebsfestigkeit*, 3rd ed. 2006, §3.2):

- ``"original"``   — no damage below the knee (k_2 = inf; a load exactly at ``SD`` counts
  with ``N = ND``);
- ``"elementary"`` — Basquin continued below the knee with k_1;
- ``"haibach"``    — continued with k_2 = 2 k_1 − 1;
- ``None``         — the curve as defined (e.g. Eurocode m = 5 with its cut-off).

The loads are passed by name, ``amplitude=`` or ``range_=``, and converted to the quantity
of the curve, so a range cannot be taken for an amplitude (or the reverse) unnoticed.

Lives: blocks to failure ``1/D``; hours ``T_block/(3600 D)``; fatigue mileage ``v·t/D``
(the SUV-frame chapter, eq. (4.7) ``D_i = v × t × n_i`` with ``n_i = 1/D`` blocks to
failure, v the speed, t the block duration in s; its Table 4.4: D = 8.40·10⁻⁶ per 20 s at
36 km/h = 10 m/s gives 2.38·10⁴ km). The speed is given as ``speed_m_s=`` or ``speed_kmh=``.
"""

import numpy as np

from ._checks import as_counts, as_nonnegative, positive_scalar, same_shape
from .sn_curve import SNCurve

MINER_RULES = (None, "original", "elementary", "haibach")


def curve_for_rule(curve, rule):
    """The curve a Miner variant ``rule`` (:data:`MINER_RULES`) counts on: ``curve`` itself
    (None), without damage below the knee ("original"), Basquin continued ("elementary") or
    Haibach's continuation ("haibach")."""
    if rule is None:
        return curve
    if rule == "original":
        return curve.miner_original()
    if rule == "elementary":
        return curve.miner_elementary()
    if rule == "haibach":
        return curve.miner_haibach()
    raise ValueError(f"`rule` must be one of {MINER_RULES}, got {rule!r}.")


def miner_damage(curve, *, count, amplitude=None, range_=None, rule=None):
    """Palmgren–Miner damage ``D = Σ count_i / N(S_i)`` of one block.

    The loads are given by name, as ``amplitude=`` or as ``range_=`` (exactly one), and are
    converted to the quantity the curve is defined on (``curve.quantity``; amplitude =
    range/2): Eurocode 3 and IIW curves are defined on ranges, so ``range_=result.range``
    of :func:`~fatigue.rainflow.rainflow` goes in as it is, and ``amplitude=`` is doubled.

    Parameters
    ----------
    curve : SNCurve
    count : array_like
        Cycles per load, finite and >= 0; same shape as the loads.
    amplitude, range_ : array_like
        Load amplitudes or ranges (mean-stress corrected if needed), finite and >= 0, in the
        unit of ``curve.SD``.
    rule : {None, "original", "elementary", "haibach"}
        Miner variant, see the module docstring. None uses `curve` as given.

    Returns
    -------
    float
        Damage per block (dimensionless).

    Examples
    --------
    >>> from fatigue import eurocode3_detail
    >>> c = eurocode3_detail(71.0)  # N = 2e6 at the range 71 MPa
    >>> round(miner_damage(c, range_=[71.0], count=[1e6]), 12)
    0.5
    >>> round(miner_damage(c, amplitude=[35.5], count=[1e6]), 12)
    0.5
    """
    if not isinstance(curve, SNCurve):
        raise TypeError(f"`curve` must be an SNCurve, got {type(curve).__name__}.")
    if (amplitude is None) == (range_ is None):
        raise TypeError("miner_damage needs the loads as exactly one of `amplitude=` or "
                        "`range_=` (range = 2 amplitude); the curve is defined on "
                        f"{curve.quantity}s.")
    name = "amplitude" if range_ is None else "range_"
    load = as_nonnegative(amplitude if range_ is None else range_, name)
    c = as_counts(count)
    same_shape([load, c], [name, "count"])
    sn = curve_for_rule(curve, rule)
    given = "amplitude" if range_ is None else "range"
    if given == sn.quantity:
        S = load
    else:
        S = 2.0 * load if sn.quantity == "range" else 0.5 * load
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


def speed_in_m_s(speed_m_s=None, speed_kmh=None):
    """The vehicle speed in m/s from exactly one of `speed_m_s` or `speed_kmh` (1 km/h = 1/3.6
    m/s); the unit is in the argument's name so that a speed cannot be read in the wrong one."""
    if (speed_m_s is None) == (speed_kmh is None):
        raise TypeError("Give the speed as exactly one of `speed_m_s=` (m/s) or `speed_kmh=` "
                        "(km/h).")
    if speed_m_s is not None:
        return positive_scalar(speed_m_s, "speed_m_s")
    return positive_scalar(speed_kmh, "speed_kmh") / 3.6


def fatigue_mileage(damage, *, block_duration, speed_m_s=None, speed_kmh=None):
    """Fatigue mileage in km, the SUV-frame chapter, eq. (4.7): ``v·t/D``.

    `block_duration` ``t`` in s; the speed ``v`` as exactly one of `speed_m_s` (m/s) or
    `speed_kmh` (km/h). Example (the chapter's Table 4.4): ``D = 8.40·10⁻⁶`` per 20 s block
    at ``speed_kmh=36`` (10 m/s) gives 2.38·10⁴ km.
    """
    v = speed_in_m_s(speed_m_s, speed_kmh)
    T = positive_scalar(block_duration, "block_duration")
    return life_blocks(damage) * v * T / 1000.0
