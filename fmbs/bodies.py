"""Kernels of the bodies' absolute coordinates (system.py, module docstring): unpack q and v,
gravity and gyroscopic forces, and the kinematic rates q' = H(q) v (Newton–Euler
equations in body-fixed axes; Magnus, *Kreisel*, 1971, §3.3 for the carrier frame of
rotors)."""

from numba import njit

from .rotations import quaternion_rate_matrix, rotation_matrix
from .vec3 import matvec, row3


@njit(cache=True)
def body_kinematics(q, v, w_mask, r, R, vel, w_B, w_C):
    """Unpack q, v of all bodies into r (nb×3), R (nb×3×3), vel (nb×3), the angular velocity
    w_B (nb×3) and that of the frame the markers are fixed in, w_C = w_B·w_mask (the spin
    removed for rotors)."""
    nb = r.shape[0]
    for b in range(nb):  # element loops: array assignments would compile numba's shape checks
        Rb = rotation_matrix(q[7 * b + 3:7 * b + 7])
        for k in range(3):
            r[b, k] = q[7 * b + k]
            vel[b, k] = v[6 * b + k]
            w_B[b, k] = v[6 * b + 3 + k]
            w_C[b, k] = w_B[b, k] * w_mask[b, k]
            for c in range(3):
                R[b, k, c] = Rb[k, c]


@njit(cache=True)
def inertial_forces(mass, J, gravity, w_B, w_C, f):
    """Gravity m g and gyroscopic torque −w_C×(J w_B) of every body into f (nb×6)."""
    for b in range(mass.size):
        for k in range(3):
            f[b, k] += mass[b] * gravity[k]
        Jw = matvec(J, b, row3(w_B, b))
        w = row3(w_C, b)
        f[b, 3] -= w[1] * Jw[2] - w[2] * Jw[1]
        f[b, 4] -= w[2] * Jw[0] - w[0] * Jw[2]
        f[b, 5] -= w[0] * Jw[1] - w[1] * Jw[0]


@njit(cache=True)
def kinematic_rates(q, v, w_mask, spin_body, spin_axis, out):
    """out = H(q) v: ṙ = v, ė = ½ L(e) w_C for every body, φ̇ = ω_a for every rotor."""
    nb = w_mask.shape[0]
    for b in range(nb):
        for k in range(3):
            out[7 * b + k] = v[6 * b + k]
        L = quaternion_rate_matrix(q[7 * b + 3:7 * b + 7])
        w0 = v[6 * b + 3] * w_mask[b, 0]
        w1 = v[6 * b + 4] * w_mask[b, 1]
        w2 = v[6 * b + 5] * w_mask[b, 2]
        for k in range(4):
            out[7 * b + 3 + k] = 0.5 * (L[k, 0] * w0 + L[k, 1] * w1 + L[k, 2] * w2)
    for i in range(spin_body.size):
        out[7 * nb + i] = v[6 * spin_body[i] + 3 + spin_axis[i]]
