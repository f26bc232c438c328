"""sabp: smart active Brownian particles navigating a rotating barrier (A2C, A*, sorting)."""

import os

# One BLAS thread per process: every job of the workflow is single-threaded (Snakemake runs
# one job per core), and a threaded BLAS on busy cores is several times slower for the
# policy's small matrices. Only effective when sabp is imported before numpy.
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def _numba_cache_dir() -> str:
    """A numba cache folder per version of the kernel sources.

    numba keys a cached function by its own file only, while the training episode inlines
    code from physics.py, policy.py and fastmath.py: an edit of one of those would leave a
    stale compiled episode. Keying the folder by all of them keeps the cache honest.
    """
    import hashlib

    here = os.path.dirname(os.path.abspath(__file__))
    digest = hashlib.sha256()
    for name in sorted(os.listdir(here)):
        if name.endswith(".py"):
            with open(os.path.join(here, name), "rb") as fh:
                digest.update(name.encode() + fh.read())
    base = os.path.join(here, "__pycache__")
    if not os.access(here, os.W_OK):
        base = os.path.join(os.path.expanduser("~"), ".cache", "sabp")
    return os.path.join(base, f"numba-{digest.hexdigest()[:16]}")


os.environ.setdefault("NUMBA_CACHE_DIR", _numba_cache_dir())

from importlib.metadata import PackageNotFoundError, version  # noqa: E402

try:
    __version__ = version("sabp")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"
