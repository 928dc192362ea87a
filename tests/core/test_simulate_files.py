"""simulate(out=...): a run that does not finish never replaces a good result, and a
KeyboardInterrupt leaves a consistent file with status "interrupted" before it is re-raised.

The reference for the kept points is the same run (same Python event loop, same steps)
that is not interrupted: the rows up to the interruption must be equal to the last bit."""

import numpy as np
import pytest

import fmbs
from fmbs import Results


def raising_at(t_stop, exc):
    """A Python event function (evaluated after each step) that raises `exc` past t_stop, as a
    Ctrl-C or a broken model function would in the middle of a run."""
    def fun(t, q, v, lam):
        if t > t_stop:
            raise exc("stop here")
        return 1.0
    return fmbs.Event(fun)


def good_file(path, pendulum):
    fmbs.simulate(pendulum(), 0.1, dt_out=0.05, out=path)
    return path.read_bytes()


def test_interrupt_keeps_points_and_the_good_file(tmp_path, pendulum):
    path = tmp_path / "pendulum.h5"
    good = good_file(path, pendulum)
    # the same Python event loop, never raising within the 1 s run
    reference = fmbs.simulate(pendulum(), 1.0, dt_out=0.01, events=[raising_at(2.0, OSError)])
    with pytest.raises(KeyboardInterrupt) as err:
        fmbs.simulate(pendulum(), 1.0, dt_out=0.01, out=path,
                      events=[raising_at(0.3, KeyboardInterrupt)])
    assert isinstance(err.value, fmbs.SimulationInterrupted)
    assert err.value.path == tmp_path / "pendulum.interrupted.h5"
    assert path.read_bytes() == good
    assert {p.name for p in tmp_path.iterdir()} == {"pendulum.h5", "pendulum.interrupted.h5"}
    res = Results.load(err.value.path)
    assert res.info["status"] == "interrupted" and res.info["complete"] is True
    assert "interrupted (KeyboardInterrupt) at t = " in res.info["message"]
    n = len(res)
    assert 0.25 <= res.t[-1] <= 0.3 and n == round(res.t[-1] / 0.01) + 1
    np.testing.assert_array_equal(res.q, reference.q[:n])
    np.testing.assert_array_equal(res.channel("joint/pin/force"),
                                  reference.channel("joint/pin/force")[:n])


def test_interrupt_in_memory_carries_the_results(pendulum):
    with pytest.raises(fmbs.SimulationInterrupted) as err:
        fmbs.simulate(pendulum(), 1.0, dt_out=0.01, events=[raising_at(0.2, KeyboardInterrupt)])
    res = err.value.results
    assert err.value.path is None and res.info["status"] == "interrupted"
    assert 0.15 <= res.t[-1] <= 0.2 and len(res) == len(res.channel("system/energy"))


def test_model_error_keeps_points_as_failed_and_reraises(tmp_path, pendulum):
    path = tmp_path / "pendulum.h5"
    good = good_file(path, pendulum)
    with pytest.raises(ZeroDivisionError, match="stop here"):
        fmbs.simulate(pendulum(), 1.0, dt_out=0.01, out=path,
                      events=[raising_at(0.3, ZeroDivisionError)])
    assert path.read_bytes() == good
    res = Results.load(tmp_path / "pendulum.failed.h5")
    assert res.info["status"] == "failed"
    assert res.info["message"] == "ZeroDivisionError: stop here"
    assert 0.25 <= res.t[-1] <= 0.3


@pytest.mark.parametrize("option", [dict(rtol=0.0), dict(atol=-1.0), dict(dt_out=0.0),
                                    dict(dt_out=-0.01)])
def test_bad_option_touches_no_file(tmp_path, option, pendulum):
    """The user's four cases of issue 12: each overwrote a good 3.2 MB result with an empty
    file marked 'running'; now they are refused before any file is opened."""
    path = tmp_path / "pendulum.h5"
    good = good_file(path, pendulum)
    with pytest.raises(ValueError, match=f"`{next(iter(option))}`"):
        fmbs.simulate(pendulum(), 1.0, out=path, **option)
    assert path.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir()] == ["pendulum.h5"]
