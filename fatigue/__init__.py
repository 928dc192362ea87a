"""Standalone fatigue tools on NumPy arrays (no dependency on fmbs or wheelrail)."""

from .rainflow import (
    RESIDUE_OPTIONS,
    CycleRecorder,
    RainflowCounter,
    RainflowResult,
    RangeHistogramRecorder,
    rainflow,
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
]
