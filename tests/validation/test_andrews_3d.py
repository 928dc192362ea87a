"""Andrews' squeezer from 3-D bodies (validation/andrews.py) against the Test Set reference.

Measured on this code (scd = −log10 max relative angle error at t = 0.03 s): GGL 4.7 / 5.8–6.0,
index-1 4.4 / 5.9 at rtol = atol = 1e-6 / 1e-8 (the spread comes from the step sequence).
The thresholds sit 0.4–0.5 digits below, so a real loss of accuracy fails the test.
"""

import json

import pytest

from validation import andrews


@pytest.fixture(scope="module")
def figures():
    return andrews.run(tolerances=(1e-6, 1e-8))


def test_model_parameters_are_the_reference_file():
    andrews.check_parameters()


def test_redundant_equations_of_the_three_loops_are_removed(figures):
    assert figures["removed_equations"] == 9


@pytest.mark.parametrize("formulation, tol, minimum", [
    ("ggl", "1e-06", 4.2), ("ggl", "1e-08", 5.4), ("index1", "1e-06", 3.9),
    ("index1", "1e-08", 5.4)])
def test_scd(figures, formulation, tol, minimum):
    r = figures[formulation][tol]
    assert r["status"] == "finished"
    assert r["scd"] >= minimum


def test_json_output(capsys):
    andrews.main(["--json", "--tols", "1e-6"])
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"ggl", "index1"}
    assert set(out["ggl"]["1e-06"]) == {"scd", "wall_s", "steps"}
