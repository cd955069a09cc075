"""The Python suite, grouped by the layer each test exercises (model/, planning/, simulation/,
mavlink/, sitl/, docs/).

The independent checkers (independent_checker.py, mission_checker.py) stay here, beside this
file: they are shared by tests of several layers and are imported by their module names, so
this directory goes on sys.path before any test module is collected.
"""
from __future__ import annotations

import sys
from pathlib import Path

_CHECKERS = str(Path(__file__).resolve().parent)
if _CHECKERS not in sys.path:
    sys.path.insert(0, _CHECKERS)
