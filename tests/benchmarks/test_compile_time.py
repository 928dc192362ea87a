"""benchmarks/compile_time.py: its cases are checked before a subprocess is started (the cold
runs themselves take minutes: ``python -m benchmarks.compile_time``)."""

import pytest

from benchmarks import compile_time


def test_unknown_case_is_rejected():
    with pytest.raises(ValueError, match="case must be one of"):
        compile_time.run_case("chian")


def test_cases_name_the_models_of_the_docstring():
    for case in compile_time.CASES:
        assert f"``{case}``" in compile_time.__doc__
