"""A conservative spatial chain: N steel bars on spherical joints, the first pinned to ground,
released from rest in a bent horizontal configuration under gravity (issue 2's benchmark case;
the identical chain is built in Exudyn by benchmarks/chain_exudyn.py).

Bar i spans P_i → P_{i+1}, P_0 = 0, P_{i+1} = P_i + L (cos α_i, sin α_i, 0), α_i = 0.25 i rad;
each bar 0.5 × 0.05 × 0.05 m, steel 7850 kg/m³.
"""

import numpy as np

import fmbs
from fmbs.rotations import rotation_about

N_BARS = 10
LENGTH = 0.5  # m
WIDTH = 0.05  # m (square section)
DENSITY = 7850.0  # kg/m³
GRAVITY = 9.81  # m/s²
ALPHA_STEP = 0.25  # rad

SIMULATION = dict(t_end=2.0, formulation="ggl", rtol=1e-6, atol=1e-6,
                  plot=["body/bar9/position", "joint/pin0/force", "system/energy"])


def joint_points(n_bars=N_BARS, length=LENGTH, alpha_step=ALPHA_STEP):
    P = [np.zeros(3)]
    for i in range(n_bars):
        a = alpha_step * i
        P.append(P[-1] + length * np.array([np.cos(a), np.sin(a), 0.0]))
    return np.array(P)


def build_model(n_bars=N_BARS, length=LENGTH, width=WIDTH, density=DENSITY):
    m = density * length * width * width
    inertia = (m * 2 * width**2 / 12, m * (length**2 + width**2) / 12,
               m * (length**2 + width**2) / 12)
    P = joint_points(n_bars, length)
    model = fmbs.Model("spatial_chain", gravity=(0.0, 0.0, -GRAVITY))
    previous = model.ground.add_marker("pin")
    for i in range(n_bars):
        bar = model.add_body(f"bar{i}", mass=m, inertia=inertia, com=(length / 2, 0, 0),
                             position=P[i], orientation=rotation_about("z", ALPHA_STEP * i))
        model.add_spherical(f"pin{i}", previous, bar.add_marker("start"))
        previous = bar.add_marker("end", (length, 0, 0))
    return model
