"""Switches that let the same notebook cells run in full in class and quickly under test.

``running_as_notebook`` is False when the notebooks are executed by the test suite (the root
``conftest.py`` sets ``BASKETBRO_UNDER_TEST=1`` before any kernel starts, and kernels inherit it), so
heavy sweeps use small grids there and full grids in class.
"""

import os

from ._checks import as_count

running_as_notebook = os.environ.get("BASKETBRO_UNDER_TEST", "") != "1"


def grid(full: int, quick: int) -> int:
    """The number of points for a sweep: ``full`` in class, ``quick`` under test (whole numbers in [1, 1e6])."""
    full, quick = as_count(full, "full", "sweep points", 1, 10**6), as_count(quick, "quick", "sweep points", 1, 10**6)
    return full if running_as_notebook else quick
