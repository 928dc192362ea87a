"""benchmarks/coach_rtf.py without the 10 s run: the profile of stage seconds as shares of the
wall time, and the argument checks."""

import pytest

from benchmarks import coach_rtf


def test_profile_is_shares_of_the_wall_time():
    shares = coach_rtf.profile({"LU": 4.6, "residual (steps)": 1.9, "rest": 3.5}, 10.0)
    assert shares == {"LU": 0.46, "residual (steps)": 0.19, "rest": 0.35}
    assert sum(shares.values()) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="wall_s"):
        coach_rtf.profile({"LU": 1.0}, 0.0)


def test_component_names_are_grouped_over_wheelsets_and_sleepers():
    assert coach_rtf._group("v[sleeper_12.vz]") == "v[sleeper_*.vz]"
    assert coach_rtf._group("mu_norm[wheelset_21]") == "mu_norm[wheelset_*]"
    assert coach_rtf._group("lambda[track_11_plane.z]") == "lambda[track_11_plane.z]"


@pytest.mark.parametrize("argv", [["--repeat", "0"], ["--t-end", "-1"], ["--windows", "0"]])
def test_bad_arguments_stop_before_the_run(argv):
    with pytest.raises(SystemExit):
        coach_rtf.main(argv)
