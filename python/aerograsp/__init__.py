"""aerograsp: minimum-time aerial grasping of a moving target with a quadrotor UAV.

An implementation of Spica et al., "Aerial Grasping of a Moving Target with a Quadrotor
UAV": the quadrotor model and its differential flatness, the two gripper-closure maneuver
classes (horizontal and vertical circular) and the transfer trajectories that join them.

The numerical core is C++ (``aerograsp._core``); everything it defines is re-exported here,
so ``aerograsp.VehicleParams`` is ``aerograsp._core.VehicleParams``. Conventions: SI units,
world frame W with z up and gravity ``-g e3``, yaw is the Z-Y-X Euler yaw of ``x_B``.
Vectorised functions take and return numpy arrays of float64.

Errors: every error the library raises derives from :class:`AerograspError`;
:class:`InvalidParameterError` (bad input, ``.field`` names it) and
:class:`SingularConfigurationError` are also :class:`ValueError`; :class:`InfeasibleError`
means a well-formed request that no trajectory satisfies.
"""
from . import _core
from ._core import *  # noqa: F401,F403  (the public API of the core, listed in _core.pyi)

__version__: str = _core.__version__

__all__ = sorted(name for name in dir(_core) if not name.startswith("_"))
