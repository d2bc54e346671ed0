"""Suite-wide settings."""

from __future__ import annotations

import os


def pytest_configure(config) -> None:
    # Under pytest-xdist each worker is a process of its own: the compiled kernels' threads
    # (numba's, one per core by default) would be four on the two cores of a two-worker run.
    # The tests that compare thread counts set their own.
    if os.environ.get("PYTEST_XDIST_WORKER"):
        try:
            import numba
        except ImportError:
            return
        numba.set_num_threads(1)
