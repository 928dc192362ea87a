"""Stationary random excitations of a StateSpace: independent processes, each a spectrum
(spectra.py) that drives named inputs with gains and transport distances.

A process z(x) (spatial, x along the track or road) or z(t) (temporal) drives input k as
u_k(t) = g_k z(t − Δx_k/V): Δx_k [m] is how far behind the leading input the wheel runs, V [m/s]
the speed. Only the differences of Δx_k within a process matter (the process is stationary).
An input ``"u"`` that the StateSpace also has as ``"u.rate"`` or ``"u.acc"`` (statespace.py)
gets them too: u̇_k = g_k ż(t − Δx_k/V), ü_k likewise. Processes are mutually independent;
correlated signals are written as sums of independent ones (``road_excitation``).
"""

from dataclasses import dataclass

import numpy as np

from .spectra import CoherentPart, Spectrum
from .statespace import ACC, RATE, derivative_of

#: the rail irregularity components (wheelrail.irregularities) and their wheel inputs with gains:
#: z_left = z_v + c/2, z_right = z_v − c/2, y_left = y_a + g/2, y_right = y_a − g/2
RAIL_COMPONENTS = {"vertical": (("z_left", 1.0), ("z_right", 1.0)),
                   "alignment": (("y_left", 1.0), ("y_right", 1.0)),
                   "cross_level": (("z_left", 0.5), ("z_right", -0.5)),
                   "gauge": (("y_left", 0.5), ("y_right", -0.5))}


@dataclass(frozen=True)
class Drive:
    """Input ``input`` = ``gain`` × the process, ``distance`` [m] behind the leading input."""

    input: str
    gain: float
    distance: float = 0.0


@dataclass(frozen=True)
class Process:
    """A stationary zero-mean Gaussian process of one-sided PSD ``spectrum`` and its drives."""

    name: str
    spectrum: Spectrum
    drives: tuple

    def __post_init__(self):
        if not isinstance(self.spectrum, Spectrum):
            raise TypeError(f"process '{self.name}': `spectrum` must be an fmbs.linear.spectra "
                            f"Spectrum, a PSD with its unit and frequency variable stated "
                            f"(e.g. RationalPSD(num=..., den=..., unit='m', per='rad/m')), got "
                            f"{type(self.spectrum).__name__}.")
        drives = []
        for d in self.drives:
            d = d if isinstance(d, Drive) else Drive(*d)
            where = f"process '{self.name}', input '{d.input}'"
            if derivative_of(d.input)[1]:
                raise ValueError(f"{where}: drive the base input '{derivative_of(d.input)[0]}'"
                                 f"; its '{RATE}' and '{ACC}' inputs follow from it.")
            for label, x in (("gain", d.gain), ("distance", d.distance)):
                if not np.isfinite(x):
                    raise ValueError(f"{where}: `{label}` must be finite, got {x!r}.")
            drives.append(Drive(str(d.input), float(d.gain), float(d.distance)))
        if not drives:
            raise ValueError(f"process '{self.name}' drives no input.")
        object.__setattr__(self, "drives", tuple(drives))

    def delays(self, speed):
        """Transport delays Δx_k/V − min [s] of the drives."""
        x = np.array([d.distance for d in self.drives])
        x = x - x.min()
        if not np.any(x > 0.0):
            return np.zeros_like(x)
        if speed is None or not np.isfinite(speed) or speed <= 0.0:
            raise ValueError(f"process '{self.name}': its drives have transport distances "
                             f"{sorted(set(x.tolist()))} m but the speed is {speed!r}: a delay "
                             f"Δx/V needs a positive finite speed [m/s] (zero speed with "
                             f"transport delays is not a stationary excitation).")
        return x / float(speed)


def process(name, spectrum, drives):
    """A ``Process``: ``drives`` maps inputs to gains ({input: gain}) or lists
    (input, gain[, distance [m]]) tuples."""
    items = list(drives.items()) if isinstance(drives, dict) else list(drives)
    return Process(str(name), spectrum, tuple(items))


@dataclass(frozen=True)
class Excitation:
    """Independent ``processes`` at ``speed`` V [m/s] (None for temporal spectra and no
    transport distances); ``bandwidth`` [rad/s]: the band of interest of the excitation, up
    to which the Lyapunov route's Padé delays are kept accurate (covariance.py; None: up to
    the system's fastest pole)."""

    processes: tuple
    speed: float = None
    bandwidth: float = None

    def __post_init__(self):
        if self.bandwidth is not None and not (
                isinstance(self.bandwidth, (int, float)) and np.isfinite(self.bandwidth)
                and self.bandwidth > 0):
            raise ValueError(f"excitation: `bandwidth` must be a positive angular frequency "
                             f"[rad/s] or None, got {self.bandwidth!r}.")
        procs = tuple(self.processes)
        names = [p.name for p in procs]
        for p in procs:
            if not isinstance(p, Process):
                raise TypeError(f"excitation: every process must be a Process, got "
                                f"{type(p).__name__}.")
            if names.count(p.name) > 1:
                raise ValueError(f"excitation: the process name '{p.name}' is used twice.")
            p.delays(self.speed)
            if p.spectrum.spatial:
                p.spectrum.scale(self.speed)  # a spatial spectrum needs V > 0
        if not procs:
            raise ValueError("excitation: no process.")
        object.__setattr__(self, "processes", procs)

    def bind(self, ss):
        """[(process, [(input index, gain, delay [s], derivative order)])] on the StateSpace
        ``ss``: each drive with its '.rate' and '.acc' inputs where ``ss`` has them."""
        out = []
        for p in self.processes:
            rows = []
            for d, tau in zip(p.drives, p.delays(self.speed)):
                if d.input not in ss.inputs:
                    raise ValueError(f"excitation: process '{p.name}' drives input "
                                     f"'{d.input}', which the state space does not have (its "
                                     f"inputs: {ss.inputs}).")
                for order, suffix in enumerate(("", RATE, ACC)):
                    if d.input + suffix in ss.inputs:
                        rows.append((int(ss.input_index(d.input + suffix)[0]), d.gain,
                                     float(tau), order))
            out.append((p, rows))
        return out


def rail_excitation(psds, wheelsets, speed, *, shortest_wavelength=None):
    """Track irregularities of the components in ``psds`` (component → Spectrum, of
    'vertical', 'alignment', 'cross_level', 'gauge'; wheelrail's ERRI B176 or FRA through
    spectra.rational_psd) on ``wheelsets``: a list of (distance [m], {wheel input:
    model input name}) with wheel inputs 'z_left', 'z_right', 'y_left', 'y_right'
    (RAIL_COMPONENTS gives the gains; a wheel input the model lacks is left out).
    ``shortest_wavelength`` [m]: the excitation's bandwidth is 2π V / λ_min (None: none)."""
    bandwidth = None
    if shortest_wavelength is not None:
        if not (isinstance(shortest_wavelength, (int, float)) and shortest_wavelength > 0
                and np.isfinite(shortest_wavelength)):
            raise ValueError(f"rail_excitation: `shortest_wavelength` must be positive [m], "
                             f"got {shortest_wavelength!r}.")
        bandwidth = 2 * np.pi * float(speed) / shortest_wavelength
    processes = []
    for comp, spec in psds.items():
        if comp not in RAIL_COMPONENTS:
            raise ValueError(f"rail_excitation: unknown component '{comp}' (one of "
                             f"{list(RAIL_COMPONENTS)}).")
        drives = []
        for k, (distance, inputs) in enumerate(wheelsets):
            unknown = set(inputs) - {w for c in RAIL_COMPONENTS.values() for w, _ in c}
            if unknown:
                raise ValueError(f"rail_excitation: wheelset {k} names unknown wheel inputs "
                                 f"{sorted(unknown)}.")
            drives += [(inputs[w], g, distance) for w, g in RAIL_COMPONENTS[comp] if w in inputs]
        if drives:
            processes.append(process(comp, spec, drives))
    return Excitation(tuple(processes), speed, bandwidth)


def road_excitation(spectrum, axles, speed, *, track_width):
    """A road of profile PSD ``spectrum`` (spatial) under ``axles``: a list of (distance [m],
    left input, right input); left and right tracks ``track_width`` [m] apart with the
    isotropic coherence of Dodds & Robson (spectra.isotropic_coherence), as two independent
    processes: the sum half (z_left = z_right = +1) and the difference half (+1, −1),
    spectra S (1 ± ρ)/2 (spectra.CoherentPart; frequency route only)."""
    halves = []
    for sign, label in ((1.0, "sum"), (-1.0, "difference")):
        part = CoherentPart(base=spectrum, sign=sign, track_width=track_width,
                            name=f"{spectrum.name} ({label} of left and right)")
        drives = []
        for distance, left, right in axles:
            drives += [(left, 1.0, distance), (right, sign, distance)]
        halves.append(process(f"road {label}", part, drives))
    return Excitation(tuple(halves), speed)
