"""User constraints: one scalar equation Φ(t, x) = 0 of the relative frame coordinates.

``function(t, x, params, out)`` receives x (6), marker j relative to marker i in marker i
axes as for the bushing (forces/bushing.py: translation, rotation vector), and writes into
``out`` (8, zeroed) Φ, its gradient ∂Φ/∂x (6) and ∂Φ/∂t. Like user forces it must be
``numba.njit``-compiled; finalize() compiles it as a C callback, so the rows are evaluated in
the one compiled residual.

Velocity and acceleration forms (system.py's G, Φ_t, γ). With x_t = A_iᵀ d (d = p_j − p_i)
and x_r the rotation vector of A_iᵀ A_j, whose rate is ẋ_r = J_l(x_r)⁻¹ w_r with w_r the
relative angular velocity in marker i axes:

    Φ̇ = u·(ḋ − ω_i × d) + c·(ω_j − ω_i) + Φ_t,   u = A_i ∂Φ/∂x_t,  c = A_i J_l⁻ᵀ ∂Φ/∂x_r,

i.e. a DOT2 row along u plus an angular row along c, both taken as fixed in marker i
(joints/primitives.py). γ holds their velocity products (Haug 1989, §9.2) plus −ẋᵀ(∂²Φ/∂x²)ẋ
from a central second difference of Φ along ẋ; it leaves out the rate of J_l⁻ᵀ (second order
in the relative rotation) and ∂²Φ/∂x∂t, ∂²Φ/∂t². G and Φ_t are exact, so the GGL form is
exact; γ enters the index-1 form and the consistent accelerations.
"""

import numpy as np
from numba import njit, types

from .. import callbacks
from ..flexible.kernels import left_jacobian
from ..forces.bushing import relative_frame_coordinates
from ..kernel_linalg import solve

_VEC = types.float64[::1]
SIGNATURE = types.void(types.float64, _VEC, _VEC, _VEC)
N_OUT = 8
SECOND_DIFFERENCE_STEP = 1e-4  # [m, rad] displacement along ẋ of the second difference


def c_callback(function):
    """The C callback of a jitted user-constraint function."""
    return callbacks.c_callback(function, SIGNATURE)


constraint_at = callbacks.function_at(SIGNATURE)


@njit(cache=True)
def user_row_terms(fun, t, i, j, params, P, A, V, W):
    """(Φ, Φ_t, u, c, γ_H) of a user row: see the module docstring (u, c world vectors)."""
    x = np.empty(6)
    xd = np.empty(6)
    relative_frame_coordinates(i, j, P, A, V, W, x, xd)
    out = np.zeros(N_OUT)
    fun(t, x, params, out)
    Jl, _ = left_jacobian(x[3:6].copy())
    h = solve(Jl.T, out[4:7])
    u = np.zeros(3)
    c = np.zeros(3)
    for k in range(3):
        for m in range(3):
            u[k] += A[i, k, m] * out[1 + m]
            c[k] += A[i, k, m] * h[m]
    # element loops: an array-to-array slice assignment compiles numba's shape-mismatch
    # error path, which formats its message (4 s of the first compilation)
    xdot = np.empty(6)
    w = solve(Jl, xd[3:6])
    for k in range(3):
        xdot[k] = xd[k]
        xdot[3 + k] = w[k]
    speed = np.sqrt(np.sum(xdot * xdot))
    gamma_h = 0.0
    if speed > 0.0:
        eps = SECOND_DIFFERENCE_STEP / speed
        tmp = np.zeros(N_OUT)
        fun(t, x + eps * xdot, params, tmp)
        plus = tmp[0]
        tmp[:] = 0.0
        fun(t, x - eps * xdot, params, tmp)
        gamma_h = -(plus - 2.0 * out[0] + tmp[0]) / (eps * eps)
    return out[0], out[7], u, c, gamma_h
