"""Harmonic and statistical linearization of the wheel–rail contact element (Dietz et al., §4).

The contact element reads its geometry from a table over the wheelset's lateral displacement
y (contact.pack): per wheel the rolling radius r, contact angle δ, contact position e,
curvatures and Kalker's coefficients, and the wheelset's height and roll. Quasi-linearized at
an amplitude, the kinematic columns (r, δ, e of each wheel and the roll) become the straight
line through f(ȳ) with the slope of their describing function,

    sine:  N_f = (1/(π A)) ∫₀^{2π} f(ȳ + A sin θ) sin θ dθ,
    gauss: N_f = E[f(ȳ + σ ξ) ξ] / σ  (= E[f'], ξ standard normal; Stein's lemma),

so that the rolling-radius difference becomes 2 λ_e y with the harmonic equivalent conicity
λ_e (``conicity.conicity_harmonic`` gives the same number from Δr), the contact-angle
difference its ε-parameter and the roll its roll parameter. The contact-patch columns
(curvatures, Kalker's coefficients), the height and the second-contact (flange) block keep
their table values, and the rest of the element (Hertz, FASTSIM) stays as it is, as in the
railway practice of quasi-linearizing the contact geometry. Measured on S1002/UIC60 1:40 at
10 m/s and 3 mm (validation/wheelset_hunting.py): the kinematic mode at 1.23 Hz against the
nonlinear limit cycle's 1.20 Hz (validation/klingel.py); quasi-linearizing every column
instead (products of functions that jump at the two-point contact) gave 1.47 Hz.
Gelb & Vander Velde (1968), ch. 2 and 3, for the two describing functions.
"""

import numpy as np

from .contact import HEADER, N_POINT, N_WHEEL, NORMAL_MODES

#: columns of a table row that are quasi-linearized: r, δ, e of both wheels and the roll
KINEMATIC_COLUMNS = np.array([0, 1, 2, N_WHEEL, N_WHEEL + 1, N_WHEEL + 2, 2 * N_WHEEL + 1])
#: samples of the sine quadrature (the table interpolant is piecewise linear: O(1/n²))
N_SINE = 1024
#: standard-normal abscissae of the Gaussian quadrature (trapezoid on ±8)
_XI = np.linspace(-8.0, 8.0, 4001)
_PHI = np.exp(-0.5 * _XI ** 2) / np.sqrt(2.0 * np.pi)
KINDS = ("sine", "gauss")
#: a Gaussian amplitude σ must keep ȳ ± GAUSS_REACH σ on the table; beyond, the table is
#: clamped, as the element clamps it (tail mass 0.27 %)
GAUSS_REACH = 3.0


def describing_gains(y, f, y_bar, amplitude, kind):
    """Slopes N (n_columns,) of the describing functions of the columns f (n, n_columns),
    linear in y between the samples ``y`` (clamped outside), about ``y_bar`` [m] at the
    amplitude (sine) or standard deviation (gauss) ``amplitude`` [m]."""
    if kind not in KINDS:
        raise ValueError(f"contact describing function: `kind` must be one of {KINDS}, got "
                         f"{kind!r}.")
    if not np.isfinite(amplitude) or amplitude <= 0:
        raise ValueError(f"contact describing function: the amplitude must be positive [m], "
                         f"got {amplitude!r}.")
    if kind == "sine":
        theta = 2.0 * np.pi * (np.arange(N_SINE) + 0.5) / N_SINE
        s = np.sin(theta)
        yk = y_bar + amplitude * s
        weights = 2.0 * s / (N_SINE * amplitude)
    else:
        yk = y_bar + amplitude * _XI
        weights = _XI * _PHI * (_XI[1] - _XI[0]) / amplitude
    reach = amplitude * (1.0 if kind == "sine" else GAUSS_REACH)
    if y_bar - reach < y[0] or y_bar + reach > y[-1]:
        what = "the amplitude" if kind == "sine" else f"{GAUSS_REACH:g} σ"
        raise ValueError(f"contact describing function: ȳ ± {what} leaves the contact table "
                         f"(y in [{y[0]:.4g}, {y[-1]:.4g}] m); use a smaller amplitude or a "
                         f"wider table.")
    values = np.column_stack([np.interp(yk, y, f[:, k]) for k in range(f.shape[1])])
    return weights @ values


def describing_function(params, x, amplitude, kind="sine"):
    """The parameters of the contact element ``params`` (contact.pack) quasi-linearized at
    the lateral amplitude (sine) or standard deviation (gauss) ``amplitude`` [m] of the
    wheelset about its lateral displacement x[1] [m] (module docstring): the describing-function
    hook of ``Model.add_user_force`` that contact_channels.add_contact registers."""
    p = np.array(params, dtype=float)
    if p[15] != NORMAL_MODES["elastic"]:
        raise ValueError("contact describing function: only the elastic contact is "
                         "quasi-linearized; the rigid contact's normal force is a constraint "
                         "reaction.")
    n = int(p[0])
    y = p[1] + p[2] * np.arange(n)
    table = p[HEADER:HEADER + n * N_POINT].reshape(n, N_POINT)
    f = table[:, KINEMATIC_COLUMNS]
    y_bar = float(x[1])
    gains = describing_gains(y, f, y_bar, amplitude, kind)
    at_bar = np.array([np.interp(y_bar, y, f[:, k]) for k in range(f.shape[1])])
    table[:, KINEMATIC_COLUMNS] = at_bar + np.outer(y - y_bar, gains)
    p[21] = 0.0  # a roll table (off the two-point pose) is not quasi-linearized: the lateral one
    return p
