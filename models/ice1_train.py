"""A train of N ICE-1 trailer coaches (models/ice1_coach.py) coupled by draw gear and buffers,
on straight track at 200 km/h with ERRI B176 low-level irregularities (issue 18: the 10-car
train benchmark, benchmarks/train.py).

Each car is ``ice1_coach.build_model`` as it is (adaptation "bearings", rigid carbody, the
flexible track: a sleeper per wheelset on the pads of GEARBODIES D4.2 §5.3.3), added to one
model through a view that prefixes its names with ``c01_`` … (car 1 leads): 13 vehicle bodies
per car (carbody, 2 bolsters, 2 frames, 4 wheelsets, 4 sleepers) and the 8 bodies of its four
wheelsets' track frames (wheelrail.track_frame: a yaw and a canted body each, driven).

Couplers (``COUPLER``): between neighbouring carbodies one bushing, longitudinal only, at the
buffer beams 13.2 m ahead of and behind each carbody's centre (26.4 m over buffers, the ICE-1
intermediate car), at the UIC buffer height of 1.06 m above rail (UIC 527-1: 940–1065 mm;
the upper value, new vehicles). Draw gear and buffers linearized about the buffers just in
contact: 1e6 N/m (an assumed stiffness, the order of a UIC ring-spring draw gear and of one
buffer's elastomer stack in their first centimetres of stroke; the coach's ``DRAWBAR``), and
1e5 N s/m (assumed: two 52 t cars on it have a 0.99 Hz relative surge mode, ζ = 0.31, standing
in for the buffers' hysteresis). Lateral and vertical buffer forces are left out. The cars start
at the buffers' contact, so the couplers carry no force at t = 0 (the coach's preloads carry
its weight by itself).

Track: straight, long enough for the leading wheelset and the track frames' 0.5 s margin;
the irregularities (``ice1_coach.irregular_rails``, seed of scenario 2, 200 km/h) are zero up
to ``IRREGULARITY_LEAD`` ahead of the leading wheelset and faded in over the next 30 m, so every
car starts on perfect rails in static contact; car k reaches them (k − 1) × 26.4 m later (car
10 after 4.4 s at 200 km/h).

    python -m benchmarks.train --json --cars 10 --sim-s 0.2
"""

import numpy as np

import fmbs
from models import ice1_coach as coach
from wheelrail.track import Straight, Track

N_CARS = 10
SPEED = 200 / 3.6          # [m/s]
T_END = 10.0               # [s] issue 18's run
CAR_LENGTH = 26.4          # [m] over buffers (ICE-1 intermediate car)
BUFFER_HEIGHT = 1.06       # [m] above rail (UIC 527-1, upper value)
#: longitudinal stiffness [N/m] and damping [N s/m] of a car-to-car coupler (module docstring)
COUPLER = (1e6, 1e5)
SEED = 102                 # the irregularities of ice1_coach.scenario(2)
#: [m] perfect rails ahead of the leading wheelset at t = 0: 20 samples of the rails' natural
#: cubic spline (wheelrail.contact), whose ringing ahead of the fade-in decays about 0.27 per
#: sample, so the leading wheels start in the static contact (1.25 m, the coach's, moves their
#: loads by 1e-6)
IRREGULARITY_LEAD = 5.0
#: the methods of fmbs.Model whose first argument names a new body, element or input
_ADDERS = ("add_body", "add_flexible_body", "add_revolute", "add_planar", "add_bushing",
           "add_bump_stop", "add_bilinear_damper", "add_motion", "add_user_force",
           "add_user_constraint", "add_input", "add_spherical", "add_fixed", "add_frame")


class _PrefixedGround:
    """The ground of a :class:`PrefixedModel`: its markers' names prefixed."""

    def __init__(self, ground, prefix):
        self._ground, self._prefix = ground, prefix

    def add_marker(self, name, *args, **kwargs):
        return self._ground.add_marker(self._prefix + name, *args, **kwargs)

    def marker(self, name):
        return self._ground.marker(self._prefix + name)


class PrefixedModel:
    """A view of an ``fmbs.Model`` that adds ``prefix`` to the name of every body, element,
    input and ground marker added through it (and to the names looked up: ``body``, a
    driver's joint). Methods not listed raise AttributeError rather than add unprefixed."""

    def __init__(self, model, prefix):
        if not isinstance(model, fmbs.Model):
            raise TypeError(f"PrefixedModel: `model` must be an fmbs.Model, got "
                            f"{type(model).__name__}.")
        if not isinstance(prefix, str) or not prefix:
            raise ValueError(f"PrefixedModel: `prefix` must be a non-empty string, got "
                             f"{prefix!r}.")
        self._model, self.prefix = model, prefix
        self.ground = _PrefixedGround(model.ground, prefix)

    def __getattr__(self, attr):
        if attr not in _ADDERS:
            raise AttributeError(f"PrefixedModel has no {attr!r} (not prefixed: add it to "
                                 f"models/ice1_train.py's _ADDERS if it adds a named item).")
        add = getattr(self._model, attr)
        return lambda name, *args, **kwargs: add(self.prefix + name, *args, **kwargs)

    def add_joint_driver(self, name, joint, coordinate, function):
        joint = self.prefix + joint if isinstance(joint, str) else joint
        return self._model.add_joint_driver(self.prefix + name, joint, coordinate, function)

    def body(self, name):
        return self._model.body(self.prefix + name)


def car_prefix(k):
    """The name prefix of car ``k`` (1 leads): ``c01_``."""
    return f"c{k:02d}_"


def car_centres(cars, start=coach.START):
    """Track coordinates [m] of the car centres at t = 0, car 1 (leading) first; the last car
    at ``start``."""
    return start + CAR_LENGTH * np.arange(cars - 1, -1, -1, dtype=float)


def build_model(cars=N_CARS, *, t_end=T_END, speed=SPEED, table=None, irregular=True,
                p=coach.PARAMETERS):
    """The train of ``cars`` coaches (module docstring) running at ``speed`` [m/s], its track
    and track frames laid out for ``t_end`` [s]; ``table``: a contact table to reuse
    (``ice1_coach.contact_table()``); ``irregular=False``: perfect rails. The wheelsets take
    the lateral table's contact (``ice1_coach.build_model(contact_model="table")``): on
    straight track they stay near the two-point pose, and 40 roll tables would add 160 MB."""
    if isinstance(cars, bool) or not isinstance(cars, (int, np.integer)) or cars < 1:
        raise ValueError(f"`cars` must be a positive integer, got {cars!r}.")
    V = float(speed)
    if not (np.isfinite(V) and V > 0):
        raise ValueError(f"`speed` must be positive [m/s], got {speed!r}.")
    t_end = float(t_end)
    if not (np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"`t_end` must be positive [s], got {t_end!r}.")
    x = car_centres(cars)
    lead = x[0] + p["bogie_half_distance"] + p["wheelbase_half"]
    length = lead + V * (t_end + 0.5) + 15.0
    track = Track([Straight(length)])
    rails = coach.irregular_rails(length, SEED, start=lead + IRREGULARITY_LEAD) if irregular \
        else None
    tab = coach.contact_table() if table is None else table
    m = fmbs.Model(f"ice1_train_{cars}", gravity=(0, 0, -coach.G))
    for k, xc in enumerate(x, start=1):
        coach.build_model("bearings", t_end=t_end, speed=V, rails=rails, track_geometry=track,
                          p=p, table=tab, start=float(xc),
                          model=PrefixedModel(m, car_prefix(k)), contact_model="table")
    z = BUFFER_HEIGHT - p["z_body"]
    for k in range(1, cars):
        front = m.body(car_prefix(k) + "car_body").add_marker("buffer_rear",
                                                              (-CAR_LENGTH / 2, 0, z))
        rear = m.body(car_prefix(k + 1) + "car_body").add_marker("buffer_front",
                                                                 (CAR_LENGTH / 2, 0, z))
        m.add_bushing(coupler_name(k), front, rear, stiffness=(COUPLER[0], 0, 0, 0, 0, 0),
                      damping=(COUPLER[1], 0, 0, 0, 0, 0))
    return m


def coupler_name(k):
    """The coupler between cars ``k`` and ``k + 1``."""
    return f"coupler_{k:02d}_{k + 1:02d}"


def vehicle_bodies(system):
    """The names of the vehicle's bodies (the track frames' left out)."""
    return [b for b in system.body_names if "_track_" not in b]


SIMULATION = dict(coach.SIMULATION, t_end=T_END,
                  plot=[[f"force/{coupler_name(1)}/wrench:fx"],
                        ["force/c01_primary_11l/wrench:fz", "force/c01_primary_11r/wrench:fz"]])
