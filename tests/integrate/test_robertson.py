"""Robertson's chemical kinetics as an index-1 DAE (conservation law as the third equation).

References: E. Hairer, G. Wanner, "Solving ODEs II", 2nd ed., Sec. IV.1 and VI.1
(values at t = 40); values at t = 4e10 computed with scipy's Radau at
rtol 1e-12, atol (1e-22, 1e-24, 1e-14) (108037 evaluations; rtol 1e-10 gives the
same 9 digits).
"""

import numpy as np
import pytest

from fmbs.integrate import solve_dae

Y_40 = np.array([0.7158270687, 9.185534764e-6, 0.2841637457])
Y_4E10 = np.array([5.20834518e-08, 2.08333818e-13, 9.99999948e-01])
Y0 = np.array([1.0, 0.0, 0.0])
YP0 = np.array([-0.04, 0.04, 0.0])


def fun_robertson(t, y, yp):
    y1, y2, y3 = y
    return np.array([yp[0] + 0.04 * y1 - 1e4 * y2 * y3,
                     yp[1] - 0.04 * y1 + 1e4 * y2 * y3 + 3e7 * y2 * y2,
                     y1 + y2 + y3 - 1.0])


def jac_robertson(t, y, yp, cj):
    y1, y2, y3 = y
    return np.array([[0.04 + cj, -1e4 * y3, -1e4 * y2],
                     [-0.04, 1e4 * y3 + 6e7 * y2 + cj, 1e4 * y2],
                     [1.0, 1.0, 1.0]])


@pytest.mark.parametrize("use_jac", [True, False], ids=["jac", "fd"])
def test_robertson_t40(use_jac):
    # rtol 1e-6, atol 1e-10: relative error of every component < 1e-4 (measured
    # 3.6e-7 with jac and fd). Cost measured: 155 steps, 222 / 319 residuals
    # (finite differences included), 30 Jacobians.
    res = solve_dae(fun_robertson, (0.0, 40.0), Y0, YP0, rtol=1e-6, atol=1e-10,
                    jac=jac_robertson if use_jac else None)
    assert res.success, res.message
    rel = np.abs(res.y[-1] - Y_40) / Y_40
    assert rel.max() < 1e-4
    assert abs(res.y[-1].sum() - 1.0) < 1e-12
    assert res.stats["n_steps"] < 300
    assert res.stats["nfev"] < 700
    assert res.stats["njev"] < 60


@pytest.mark.parametrize("use_jac", [True, False], ids=["jac", "fd"])
def test_robertson_long_time(use_jac):
    # To t = 4e10 (11 decades). y1, y2 are then far below atol = 1e-10 x 1e3, so
    # their relative accuracy is about atol / y1 = 2e-3: bound 1e-2 (measured 1.0e-3
    # / 1.7e-3 with jac / fd). Cost measured: 635 steps, 930 / 1242 residuals,
    # 91 Jacobians; bounds about 2x.
    res = solve_dae(fun_robertson, (0.0, 4e10), Y0, YP0, rtol=1e-6, atol=1e-10,
                    jac=jac_robertson if use_jac else None)
    assert res.success, res.message
    rel = np.abs(res.y[-1] - Y_4E10) / Y_4E10
    assert rel.max() < 1e-2
    assert np.all(res.y[:, 1] > -1e-10)      # no negative concentration beyond atol
    assert res.stats["n_steps"] < 1200
    assert res.stats["nfev"] < 2500
    assert res.stats["njev"] < 200
