"""The README's tour: every ```python block runs as shown (each on its own, in a scratch
folder), and what it prints is what the text says it is."""

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def test_the_tour_has_its_eight_snippets():
    assert len(BLOCKS) == 8


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_readme_snippet_runs_as_shown(k, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    namespace = {"__name__": f"readme_{k}"}
    with contextlib.redirect_stdout(out):
        exec(compile(BLOCKS[k], f"README.md block {k}", "exec"), namespace)
    printed = out.getvalue().strip()
    assert printed, "each snippet prints its result"
    if k == 0:  # the pendulum: the spring and gravity balance, the pin reaction is finite
        assert (tmp_path / "pendulum.h5").is_file() and (tmp_path / "pendulum.png").is_file()
        assert np.all(np.isfinite(namespace["res"].channel("joint/pin/force")))
        assert namespace["eq"].force_residual < 1e-6
    if k == 1:  # the slider: eigenvalues −c/(2m) ± i √(k/m − (c/2m)²), exact to round-off
        lam = np.sort_complex(np.linalg.eigvals(namespace["lin"].A))
        np.testing.assert_allclose(lam, [-1.0 - 1j * np.sqrt(399.0), -1.0 + 1j * np.sqrt(399.0)],
                                   rtol=1e-10)
        # white force of one-sided G [N²/Hz]: σx² = G/(4 k c) (VALIDATION.md: π S0/(k c) with
        # the two-sided S0 = G/(4π) per rad/s); the Lyapunov route is exact to round-off
        assert namespace["cov"].rms[0] == pytest.approx(np.sqrt(1.0 / (4 * 800.0 * 4.0)),
                                                       rel=1e-8)
    if k == 3:  # the wheelset carries its weight: Q_left + Q_right ≈ m g within 5 %
        Q = namespace["res"].channel("force/contact/wheel_load")[-1]
        assert Q.sum() == pytest.approx(1500.0 * 9.81, rel=0.05)
    if k == 4:  # 100 cycles of 80 MPa amplitude: D = 100 (80/50)^5 / 1e6
        assert float(printed) == pytest.approx(100 * (80 / 50) ** 5 / 1e6, rel=0.02)
    if k == 6:  # three cases run once, the second run skips them; one result file each
        assert namespace["first"].finished == 3 and namespace["first"].failed == 0
        assert namespace["again"].skipped == 3 and namespace["again"].lost == 0
        assert len(list((tmp_path / "out" / "chain_study").glob("*.h5"))) == 3
        assert all(np.isfinite(r["value"]) for r in namespace["rows"])
    if k == 7:  # the shaker: the steady amplitude is X |T(r, ζ)| (transient e^(−4 · 3) gone)
        amplitude, reference = (float(v) for v in printed.split())
        assert amplitude == pytest.approx(reference, rel=2e-3)
        assert reference == pytest.approx(0.00265, rel=2e-3)
    if k == 5:  # at the first bending, inertia relief misses the modal inertia: C ≪ D
        # (validation.stress_recovery_beam at 9 Hz in steady state: C/reference = 0.05)
        lines = dict(line.split()[:2] for line in printed.splitlines()[:2])
        C, D = float(lines["C"]), float(lines["D"])
        assert 10.0 < D < 50.0 and C < 0.2 * D
        assert 0.0 < float(printed.splitlines()[-1]) < 1.0
