"""Test-suite wide settings.

Set before any notebook kernel starts, so kernels inherit it: notebooks then run their short sweeps and
use the server-less meshcat backend (no process, no port).
"""

import os

os.environ["BASKETBRO_UNDER_TEST"] = "1"
os.environ.setdefault("MPLBACKEND", "Agg")

try:
    from hypothesis import settings

    settings.register_profile("basketbro", deadline=None, max_examples=200)
    settings.load_profile("basketbro")
except ImportError:  # the plain install runs doctests without hypothesis
    pass

# `python -m basketbro_edu` runs the command line on import: keep it out of doctest collection.
collect_ignore = ["basketbro_edu/__main__.py"]
