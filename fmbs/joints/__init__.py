"""Joints as primitive constraint rows (primitives.py), the library of joint kinds built from
them (library.py) and user constraints Φ(t, x) = 0 (user.py)."""
