"""Session settings of the test suite: single-threaded BLAS.

The suite runs in two worker processes (pytest-xdist, pyproject.toml), each beside fmbs's
warm-up process, which compiles the solver's kernels in the background (fmbs/warmup.py). BLAS
threads that compete with them cost more than they give for the suite's small matrices. Set
here before numpy is imported; a value in the environment wins.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
