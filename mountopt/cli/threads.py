"""One BLAS thread for the command line's small matrices, unless the user chose otherwise.

The models are 6 to a few dozen coordinates: OpenBLAS threads on such matrices only contend
(measured on ``solve problems/lathe-select.toml``: 3.06 s of CPU with the default threads,
1.93 s with one; ``analyze problems/lathe.toml`` 1.07 → 0.93 s; benchmarks/README.md). The
thread count is read when the BLAS library loads, so it is set in the environment before numpy
is first imported (the CLI imports it lazily), and only where the user has not set it; worker
processes of ``sweep --workers`` inherit it.
"""

from __future__ import annotations

import os
import sys

__all__ = ["BLAS_THREAD_VARIABLES", "pin_blas_threads"]

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def pin_blas_threads() -> bool:
    """Set each BLAS thread variable to 1 unless it is set; True if that can take effect
    (numpy not yet imported in this process)."""
    if "numpy" in sys.modules:
        return False  # the library is loaded: the environment no longer matters here
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
    return True
