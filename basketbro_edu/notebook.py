"""Switches that let the same notebook cells run in full in class and quickly under test.

``running_as_notebook`` is False when the notebooks are executed by the test suite (the root
``conftest.py`` sets ``BASKETBRO_UNDER_TEST=1`` before any kernel starts, and kernels inherit it), so
heavy sweeps use small grids there and full grids in class.
"""

import os

running_as_notebook = os.environ.get("BASKETBRO_UNDER_TEST", "") != "1"


def grid(full: int, quick: int) -> int:
    """The number of points for a sweep: ``full`` in class, ``quick`` under test."""
    return full if running_as_notebook else quick
