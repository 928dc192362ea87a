"""Joint types as lists of primitive equations (joints/primitives.py).

A joint connects marker i (the "I marker", on the base body) to marker j (on the follower body).
Axis numbers 0, 1, 2 are the x, y, z axes of a marker. The multipliers of the three DOT2 point
rows are the reaction force on body J expressed in marker i axes (with the sign of the
constraint force −Gᵀλ); joints/reactions.py turns them into output channels.

| joint        | equations                                              | n |
|--------------|--------------------------------------------------------|---|
| fixed        | point (3) + z_i⊥x_j, z_i⊥y_j, x_i⊥y_j                  | 6 |
| revolute     | point (3) + z_i⊥x_j, z_i⊥y_j (axis z)                  | 5 |
| spherical    | point (3)                                              | 3 |
| universal    | point (3) + z_i⊥z_j (cross axes z_i, z_j)              | 4 |
| cylindrical  | z_i⊥x_j, z_i⊥y_j + x_i·d = 0, y_i·d = 0 (axis z)       | 4 |
| prismatic    | cylindrical + x_i⊥y_j                                  | 5 |
| planar       | z_i⊥x_j, z_i⊥y_j, z_i·d = 0 (plane x_i–y_i)            | 3 |

Drivers (rheonomic constraints, one row each): ``angle`` (rotation of x_j about z_i from x_i,
f(t) in rad), ``distance`` (a_i·d = f(t) along an axis of marker i, in m).
"""

from .primitives import ANGLE, DOT1, DOT2

X, Y, Z = 0, 1, 2
_POINT = ((DOT2, X, 0, "x"), (DOT2, Y, 0, "y"), (DOT2, Z, 0, "z"))

# each row: (kind, axis of marker i, axis of marker j, equation name)
JOINT_ROWS = {
    "fixed": _POINT + ((DOT1, Z, X, "z_i.x_j"), (DOT1, Z, Y, "z_i.y_j"),
                       (DOT1, X, Y, "x_i.y_j")),
    "revolute": _POINT + ((DOT1, Z, X, "z_i.x_j"), (DOT1, Z, Y, "z_i.y_j")),
    "spherical": _POINT,
    "universal": _POINT + ((DOT1, Z, Z, "z_i.z_j"),),
    "cylindrical": ((DOT1, Z, X, "z_i.x_j"), (DOT1, Z, Y, "z_i.y_j"), (DOT2, X, 0, "x"),
                    (DOT2, Y, 0, "y")),
    "prismatic": ((DOT1, Z, X, "z_i.x_j"), (DOT1, Z, Y, "z_i.y_j"), (DOT2, X, 0, "x"),
                  (DOT2, Y, 0, "y"), (DOT1, X, Y, "x_i.y_j")),
    "planar": ((DOT1, Z, X, "z_i.x_j"), (DOT1, Z, Y, "z_i.y_j"), (DOT2, Z, 0, "z")),
}

DRIVER_KINDS = {"angle": ANGLE, "distance": DOT2}

# The joint's free coordinates (for drivers and outputs): name -> (driver kind, axis)
JOINT_COORDINATES = {
    "revolute": {"angle": ("angle", Z)},
    "cylindrical": {"angle": ("angle", Z), "distance": ("distance", Z)},
    "prismatic": {"distance": ("distance", Z)},
}
