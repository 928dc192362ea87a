"""Event location on the dense output, terminal events, directions, callbacks."""

import numpy as np

from fmbs.integrate import Event, solve_dae

G = 9.81
H0 = 10.0


def fun_fall(t, y, yp):
    """Free fall x'' = -g as x' = v, v' = -g; x(t) = H0 - g t^2 / 2."""
    return np.array([yp[0] - y[1], yp[1] + G])


def fun_oscillator(t, y, yp):
    """y0 = sin t, y1 = cos t."""
    return np.array([yp[0] - y[1], yp[1] + y[0]])


def test_falling_mass_crosses_height_terminal():
    # Crossing x = 5 m at t* = sqrt(2 (H0 - 5) / g). At rtol 1e-10 the solution
    # error at t* is ~1e-10 m, v ~ -9.9 m/s: |t_event - t*| < 1e-10 s (measured 4e-11).
    h_cross = 5.0
    t_star = np.sqrt(2 * (H0 - h_cross) / G)
    event = Event(lambda t, y, yp: y[0] - h_cross, terminal=True, direction=-1)
    res = solve_dae(fun_fall, (0.0, 3.0), [H0, 0.0], [0.0, -G], rtol=1e-10, atol=1e-12,
                    events=[event])
    assert res.success and res.status == "finished"
    assert "Terminal event 0" in res.message
    assert res.t_events[0].shape == (1,)
    assert abs(res.t_events[0][0] - t_star) < 1e-10
    # The root is located on the interpolant to brentq's tolerance.
    assert abs(res.y_events[0][0, 0] - h_cross) < 1e-12
    assert abs(res.yp_events[0][0, 0] + G * t_star) < 1e-8
    # Integration ends at the event, which is the last stored point.
    assert res.t[-1] == res.t_events[0][0]
    np.testing.assert_array_equal(res.y[-1], res.y_events[0][0])
    assert res.stats["n_steps"] == len(res.t) - 1


def test_event_on_derivative():
    # yp enters the event function: velocity v = yp[0] reaches -5 m/s at t = 5 / g.
    event = Event(lambda t, y, yp: yp[0] + 5.0, terminal=True)
    res = solve_dae(fun_fall, (0.0, 3.0), [H0, 0.0], [0.0, -G], rtol=1e-10, atol=1e-12,
                    events=event)
    assert abs(res.t_events[0][0] - 5.0 / G) < 1e-9


def test_direction_filters_crossings():
    # The falling mass only crosses x = 5 downwards.
    def height(t, y, yp):
        return y[0] - 5.0

    up = Event(height, direction=1)
    down = Event(height, direction=-1)
    both = Event(height)
    res = solve_dae(fun_fall, (0.0, 2.0), [H0, 0.0], [0.0, -G], rtol=1e-8, atol=1e-10,
                    events=[up, down, both])
    assert res.success and res.t[-1] == 2.0          # non-terminal: runs to the end
    assert res.t_events[0].size == 0 and res.y_events[0].shape == (0, 2)
    assert res.t_events[1].size == 1 and res.t_events[2].size == 1
    assert res.t_events[1][0] == res.t_events[2][0]


def test_repeated_crossings_and_terminal_count():
    # y0 = sin t on [0, 10]: zeros at pi, 2 pi, 3 pi (the start value 0 does not
    # count); descending at pi and 3 pi. Tolerance 1e-8 s at rtol 1e-10.
    def sine(t, y, yp):
        return y[0]

    opts = dict(rtol=1e-10, atol=1e-12)
    res = solve_dae(fun_oscillator, (0.0, 10.0), [0.0, 1.0], [1.0, 0.0],
                    events=[Event(sine), Event(sine, direction=-1), Event(sine, direction=1)],
                    **opts)
    np.testing.assert_allclose(res.t_events[0], [np.pi, 2 * np.pi, 3 * np.pi], atol=1e-8)
    np.testing.assert_allclose(res.t_events[1], [np.pi, 3 * np.pi], atol=1e-8)
    np.testing.assert_allclose(res.t_events[2], [2 * np.pi], atol=1e-8)
    # terminal=2 stops at the second occurrence.
    res2 = solve_dae(fun_oscillator, (0.0, 10.0), [0.0, 1.0], [1.0, 0.0],
                     events=Event(sine, terminal=2), **opts)
    np.testing.assert_allclose(res2.t_events[0], [np.pi, 2 * np.pi], atol=1e-8)
    assert res2.t[-1] == res2.t_events[0][-1]


def test_terminal_event_with_t_eval():
    event = Event(lambda t, y, yp: y[0] - 5.0, terminal=True)
    t_eval = np.linspace(0.0, 3.0, 31)
    res = solve_dae(fun_fall, (0.0, 3.0), [H0, 0.0], [0.0, -G], t_eval=t_eval,
                    rtol=1e-8, atol=1e-10, events=event)
    t_star = res.t_events[0][0]
    np.testing.assert_array_equal(res.t, t_eval[t_eval <= t_star])
    np.testing.assert_allclose(res.y[:, 0], H0 - 0.5 * G * res.t**2, rtol=0, atol=1e-7)


def test_callback_streams_every_point_and_can_stop():
    seen = []

    def callback(t, y, yp):
        seen.append((t, y.copy(), yp.copy()))
        return "stop" if t > 1.0 else None

    res = solve_dae(fun_oscillator, (0.0, 10.0), [0.0, 1.0], [1.0, 0.0], rtol=1e-6,
                    atol=1e-9, callback=callback)
    assert res.status == "finished" and res.success
    assert res.message == "stopped by callback"
    assert 1.0 < res.t[-1] < 10.0
    assert len(seen) == len(res.t)
    np.testing.assert_array_equal([s[0] for s in seen], res.t)
    np.testing.assert_array_equal(np.array([s[1] for s in seen]), res.y)

    # With t_eval the callback gets exactly the output points.
    t_eval = np.linspace(0.0, 2.0, 5)
    times = []
    res = solve_dae(fun_oscillator, (0.0, 2.0), [0.0, 1.0], [1.0, 0.0], t_eval=t_eval,
                    callback=lambda t, y, yp: times.append(t))
    np.testing.assert_array_equal(times, t_eval)
    assert res.message != "stopped by callback"
