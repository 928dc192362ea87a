"""Standalone fatigue tools on NumPy arrays (no dependency on fmbs or wheelrail).

Modules: ``rainflow``/``turning_points`` (cycle counting), ``classification`` (range–mean and
from–to matrices, load spectrum), ``mean_stress`` (amplitude transformation, Goodman, Gerber,
Morrow, SWT, FKM), ``sn_curve`` (Basquin/Haibach, Eurocode 3, IIW, estimate from R_m,
survival scaling), ``damage`` (Palmgren–Miner, lives, fatigue mileage), ``hotspots``
(ranking table of locations by damage, reserve factor), ``damage_values`` (Dietz, Netter &
Sachau, DLR, eq. (17)–(20): equivalent harmonic amplitude, damage value, correlation,
combined damage value; mix of operational conditions), ``spectral`` (spectral moments,
crossing rates, narrow-band/Dirlik/Tovo–Benasciutti/Zhao–Baker damage intensity, Kowalewski
class matrix), ``spectral_sn`` (the same densities on an S–N curve with its knee, lower
branch and cut-off), ``standards`` (GEARBODIES D4.2, §3: EN 12082 axlebox test loads, speed and
Table-1 program, simulated F_ax/F_N against the test ratio; EN 13913 staircase levels and
programming blocks by peak counting between zero crossings). ``plots`` (matplotlib; not
imported here: ``from fatigue import plots``).

Names of quantities (pyLife-like; Greek letters spelled out):

- ``range``/``range_``: cycle range ``|S_to − S_from|``; ``mean``: ``(S_from + S_to)/2``;
  ``amplitude``: range/2; ``from_``, ``to``: start and reversal value; ``count``: cycles
  (1.0 full, 0.5 half); ``S``: load in the quantity of an S–N curve; ``N``: cycles to failure.
- ``k_1``, ``k_2``: S–N slopes above/below the knee; ``ND``, ``SD``: knee cycles and load;
  ``N_L``, ``S_L``: cut-off; ``s_logN``: standard deviation of log10 N; ``survival``: P_S.
- ``R_m``: tensile strength (MPa); ``sigma_f``: fatigue strength coefficient; ``psi``: ψ of
  the amplitude transformation; ``M``: FKM mean-stress sensitivity; ``a_M``, ``b_M``.
- ``damage``: Miner damage per block; ``speed_m_s`` or ``speed_kmh``, ``block_duration`` (s).
"""

from .classification import (
    class_edges,
    cumulative_frequency,
    from_to_matrix,
    from_to_values,
    range_mean_matrix,
)
from .damage import (
    MINER_RULES,
    curve_for_rule,
    fatigue_mileage,
    life_blocks,
    life_hours,
    miner_damage,
)
from .damage_values import (
    K_EQUIVALENT,
    N_REF,
    NU_EXPONENT,
    SHAPE_EXPONENT,
    amplitude_limit_from_sn_curve,
    combined_damage_value,
    correlation_coefficient,
    correlation_from_covariance,
    correlation_matrix,
    damage_value,
    equivalent_harmonic_amplitude,
    mix_collectives,
    operational_mix,
    smith_stress_limit,
    spectrum_shape,
)
from .hotspots import HotSpotTable, hotspot_table
from .mean_stress import (
    FKM_STEEL_A_M,
    FKM_STEEL_B_M,
    PSI_FREQUENCY_DOMAIN,
    PSI_TIME_DOMAIN,
    amplitude_mean_from_to,
    amplitude_transformation,
    fkm_equivalent_amplitude,
    fkm_mean_stress_factor,
    fkm_mean_stress_sensitivity,
    gerber,
    goodman,
    morrow,
    smith_watson_topper,
)
from .rainflow import (
    RESIDUE_OPTIONS,
    CycleRecorder,
    RainflowCounter,
    RainflowResult,
    RangeHistogramRecorder,
    rainflow,
)
from .sn_curve import (
    UTS_ESTIMATES,
    SNCurve,
    eurocode3_detail,
    iiw_fat,
    sn_curve_from_tensile_strength,
)
from .spectral import (
    DAMAGE_METHODS,
    CrossingRates,
    bandwidth_parameter,
    basquin_constants,
    crossing_rates,
    damage_dirlik,
    damage_intensity,
    damage_narrow_band,
    damage_tovo_benasciutti,
    damage_zhao_baker,
    kowalewski_matrix,
    moments_from_covariances,
    spectral_moments,
)
from .spectral_sn import SN_METHODS, amplitude_density, damage_intensity_sn
from .standards import (
    EN12082_AXIAL_SPEED_FRACTION,
    EN12082_SAFETY_FACTOR,
    EN12082_TABLE1,
    EN13913_N_BLOCKS,
    EN13913_STAIRCASE_CYCLES,
    EN13913_STAIRCASE_FACTORS,
    EN12082Loads,
    ProgrammingBlocks,
    RatioComparison,
    block_edges,
    compare_ratio_history,
    en12082_axial_load_active,
    en12082_test_loads,
    en12082_test_speed,
    en12082_track_program,
    peak_count,
    programming_blocks,
    staircase_levels,
    vehicle_mass,
)
from .turning_points import turning_points

__all__ = [
    "RESIDUE_OPTIONS",
    "CycleRecorder",
    "RainflowCounter",
    "RainflowResult",
    "RangeHistogramRecorder",
    "rainflow",
    "turning_points",
    "class_edges",
    "cumulative_frequency",
    "from_to_matrix",
    "from_to_values",
    "range_mean_matrix",
    "MINER_RULES",
    "curve_for_rule",
    "fatigue_mileage",
    "life_blocks",
    "life_hours",
    "miner_damage",
    "HotSpotTable",
    "hotspot_table",
    "K_EQUIVALENT",
    "N_REF",
    "NU_EXPONENT",
    "SHAPE_EXPONENT",
    "amplitude_limit_from_sn_curve",
    "combined_damage_value",
    "correlation_coefficient",
    "correlation_from_covariance",
    "correlation_matrix",
    "damage_value",
    "equivalent_harmonic_amplitude",
    "mix_collectives",
    "operational_mix",
    "smith_stress_limit",
    "spectrum_shape",
    "FKM_STEEL_A_M",
    "FKM_STEEL_B_M",
    "PSI_FREQUENCY_DOMAIN",
    "PSI_TIME_DOMAIN",
    "amplitude_mean_from_to",
    "amplitude_transformation",
    "fkm_equivalent_amplitude",
    "fkm_mean_stress_factor",
    "fkm_mean_stress_sensitivity",
    "gerber",
    "goodman",
    "morrow",
    "smith_watson_topper",
    "UTS_ESTIMATES",
    "SNCurve",
    "eurocode3_detail",
    "iiw_fat",
    "sn_curve_from_tensile_strength",
    "DAMAGE_METHODS",
    "CrossingRates",
    "bandwidth_parameter",
    "basquin_constants",
    "crossing_rates",
    "damage_dirlik",
    "damage_intensity",
    "damage_narrow_band",
    "damage_tovo_benasciutti",
    "damage_zhao_baker",
    "kowalewski_matrix",
    "moments_from_covariances",
    "spectral_moments",
    "SN_METHODS",
    "amplitude_density",
    "damage_intensity_sn",
    "EN12082_AXIAL_SPEED_FRACTION",
    "EN12082_SAFETY_FACTOR",
    "EN12082_TABLE1",
    "EN13913_N_BLOCKS",
    "EN13913_STAIRCASE_CYCLES",
    "EN13913_STAIRCASE_FACTORS",
    "EN12082Loads",
    "ProgrammingBlocks",
    "RatioComparison",
    "block_edges",
    "compare_ratio_history",
    "en12082_axial_load_active",
    "en12082_test_loads",
    "en12082_test_speed",
    "en12082_track_program",
    "peak_count",
    "programming_blocks",
    "staircase_levels",
    "vehicle_mass",
]
