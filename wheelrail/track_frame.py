"""A track frame: a moving reference frame that follows a `Track` centre line at constant speed.

The wheelset contact element (wheelrail/contact.py) acts between a track marker i and the
wheelset centre. On straight track marker i can sit on the ground; on curved and canted track it
sits on the *track frame* built here, which runs along the centre line at speed V, so that the
element's contact table (a function of the lateral displacement relative to the track) stays
valid through curves, transitions and cant.

The frame is an ``fmbs`` moving frame (``Model.add_frame``: no unknowns): its origin x(t), y(t),
z(t) = p_WT(s0 + V t) and its axes Rz(psi) Rx(phi) = R_WT of wheelrail/track.py, the heading
psi(s0 + V t) and the cant angle phi(s0 + V t) each a cubic spline (``fmbs.timefn.tabulated``)
sampled every ``ds`` of track, so it turns about the centre line as the track does.

Its marker ``contact`` at ``height`` (the nominal rolling radius) above the centre line along the
canted normal is marker i of the contact element, with the axes of the track frame T (x tangent,
y left, z normal to the track plane). ``FrameMotion`` carries the frame's speed and track
curvature and cant for ``contact.pack(..., track_frame=...)``: the element then forms its
creepages from the wheel velocity relative to the rails at rest in the world.
"""

from dataclasses import dataclass

import numpy as np

from fmbs import timefn

__all__ = ["FrameMotion", "add_track_frame", "frame_motion", "TRACK_SAMPLING"]

TRACK_SAMPLING = 0.25
"""Default track length [m] between the spline samples of the drivers: the spline of a
clothoid's position then errs by < 1e-7 m, of its heading by < 1e-6 rad (kappa' < 1e-4 1/m²)."""
KINK_REFINEMENT = 32
"""Knot refinement near section ends (``_sample_times``): the 1 m rounding of a cant-ramp kink
(phi' 0 → 7e-4 rad/m) then errs by < 5e-7 rad instead of 1.4e-5 rad."""


@dataclass(frozen=True)
class FrameMotion:
    """Motion of a track frame for the contact element: speed ``V`` [m/s], start ``s0`` [m],
    ``height`` [m] of marker i above the centre line, and on a uniform grid ``s`` [m] the
    curvature ``kappa`` [1/m], cant angle ``phi`` [rad] and its slope ``dphi`` [rad/m]."""

    V: float
    s0: float
    height: float
    s: np.ndarray
    kappa: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray


def _track_range(track, V, s0, t_end):
    if not np.isfinite(V) or V < 0:
        raise ValueError(f"`V` must be finite and non-negative, got {V!r}.")
    if not np.isfinite(t_end) or t_end <= 0:
        raise ValueError(f"`t_end` must be finite and positive, got {t_end!r}.")
    s1 = s0 + V * t_end
    if s0 < 0 or s1 > track.length + 1e-9:
        raise ValueError(f"the frame runs over s in [{s0}, {s1}] m, outside the track "
                         f"[0, {track.length}] m: shorten `t_end` or change `s0`.")
    return s1


def frame_motion(track, V, *, s0=0.0, t_end, height, ds=TRACK_SAMPLING):
    """``FrameMotion`` of a frame run over ``track`` from ``s0`` at speed ``V`` up to ``t_end``
    [s], marker i at ``height`` [m] above the centre line, sampled every ``ds`` [m]."""
    s1 = _track_range(track, V, s0, t_end)
    if not ds > 0:
        raise ValueError(f"`ds` must be positive, got {ds!r}.")
    n = max(2, int(np.ceil((s1 - s0) / ds)) + 1)
    s = np.linspace(s0, max(s1, s0 + ds), n)  # V = 0: a short grid, clamped to the track
    tp = track(np.clip(s, 0.0, track.length))
    return FrameMotion(float(V), float(s0), float(height), s, tp.kappa, tp.phi, tp.dphi)


def _sample_times(track, V, s0, t_end, ds):
    """Spline knots in time: every ``ds`` of track, and every ds/``KINK_REFINEMENT`` within
    2 ds of a section end, where curvature or cant rate may have a kink that the C² spline
    rounds off over a few knots (error ~ knot spacing × jump of the slope)."""
    n = max(8, int(np.ceil(V * t_end / ds)) + 1)
    t = [np.linspace(0.0, t_end, n)]
    if V > 0:
        ends = np.cumsum([sec.length for sec in track.sections])[:-1]
        h = ds / KINK_REFINEMENT
        local = np.arange(-2 * KINK_REFINEMENT, 2 * KINK_REFINEMENT + 1) * h
        for sb in ends:
            t.append((sb + local - s0) / V)
    t = np.unique(np.concatenate(t))
    t = t[(t >= 0.0) & (t <= t_end)]
    keep = np.concatenate([[True], np.diff(t) > 1e-9 * max(t_end, 1.0)])
    return t[keep]


def add_track_frame(model, track, V, *, t_end, height, s0=0.0, name="track_frame",
                    ds=TRACK_SAMPLING):
    """Add a track frame running along ``track`` from ``s0`` [m] at speed ``V`` [m/s] for
    ``t_end`` [s] to ``model``. Its splines hold the end pose after ``t_end``, a velocity jump
    the integrator cannot pass: give ``t_end`` a margin beyond the simulated time.

    Returns ``(frame, motion)``: the moving frame (its origin on the centre line, axes R_WT)
    with the marker ``contact`` at ``height`` [m] above the centre line (marker i of the
    contact element; put the suspension there too), and the ``FrameMotion`` to pass to
    ``contact.pack(..., track_frame=motion)``. The splines sample the track every ``ds`` [m]
    (at least 8 samples in time), ``KINK_REFINEMENT`` times finer near section ends.
    """
    _track_range(track, V, s0, t_end)
    if not np.isfinite(height):
        raise ValueError(f"`height` must be finite, got {height!r}.")
    if not ds > 0:
        raise ValueError(f"`ds` must be positive, got {ds!r}.")
    t = _sample_times(track, V, s0, t_end, ds)
    s = np.clip(s0 + V * t, 0.0, track.length)
    tp = track(s)
    p, psi, phi = tp.p_WT, np.unwrap(tp.psi), tp.phi
    frame = model.add_frame(name, x=timefn.tabulated(t, p[:, 0]),
                            y=timefn.tabulated(t, p[:, 1]), z=timefn.tabulated(t, p[:, 2]),
                            angle_z=timefn.tabulated(t, psi), angle_x=timefn.tabulated(t, phi))
    frame.add_marker("contact", position=(0.0, 0.0, float(height)))
    return frame, frame_motion(track, V, s0=s0, t_end=t_end, height=height, ds=ds)
