"""sabp: smart active Brownian particles navigating a rotating barrier (A2C, A*, sorting)."""

import os

# One BLAS thread per process: every job of the workflow is single-threaded (Snakemake runs
# one job per core), and a threaded BLAS on busy cores is several times slower for the
# policy's small matrices. Only effective when sabp is imported before numpy.
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from importlib.metadata import PackageNotFoundError, version  # noqa: E402

try:
    __version__ = version("sabp")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"
