"""External position sources for the autopilot's estimator: motion capture, or its SITL stand-in.

Grasps like the paper's are flown in the lab with motion capture, not GNSS: the mocap system's
pose is sent to the autopilot, whose estimator fuses it as *external vision*. ``aerograsp fly
--external-position SOURCE`` does that for the flight:

* an :class:`ExternalPositionSource` turns the telemetry it is shown (:meth:`~ExternalPositionSource.on_message`)
  into :class:`ExternalFix` es (position, velocity and attitude of the body in the vehicle's local
  NED frame) - a real mocap feed would implement the same interface from its own socket;
* :func:`odometry_message` puts a fix on the wire as MAVLink ODOMETRY (frame MAV_FRAME_LOCAL_NED,
  child frame MAV_FRAME_BODY_FRD, ``estimator_type`` VISION: PX4 hands MOCAP-typed odometry to
  a topic EKF2 does not read), with the source's declared noise as its pose covariance;
* the autopilot's parameter table for it (PX4: :func:`~aerograsp.mavlink.autopilot.px4.external_position_needs`)
  makes the estimator use it instead of GNSS, and is restored with the other parameters.

:class:`SitlTruthSource` (``--external-position sitl-truth``) is the one source here: **a
motion-capture stand-in for SITL only**. It forwards the simulator's own ground truth
(HIL_STATE_QUATERNION on PX4 SIH, SIM_STATE on ArduPilot), mapped into the local frame with
the estimator's origin (:class:`~aerograsp.mavlink.flight.truth.LocalTruth`), plus white
Gaussian noise of a declared standard deviation (mocap systems are good to a few mm). A
vehicle that sends no ground truth gives it nothing to forward: its estimator then has no
position, and the flight stops at ``waiting for LOCAL_POSITION_NED``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ... import _core
from ..transport.attitude import FRD, quaternion_ned_to_r
from ..transport.dialect import mavlink
from ..transport.frames import W_TO_NED
from .truth import LocalTruth, SimStateOfHil

#: ``--external-position`` choices.
SOURCES = ("sitl-truth",)
#: The default declared noise of the stand-in, m (1 sigma per axis; a lab mocap system: ~1-5 mm).
DEFAULT_NOISE = 0.005


@dataclass(frozen=True)
class ExternalFix:
    """One external measurement: position (m) and velocity (m/s) in local NED, attitude
    quaternion (w, x, y, z) of the FRD body in NED."""

    position_ned: np.ndarray
    velocity_ned: np.ndarray
    quaternion: Tuple[float, float, float, float]


class ExternalPositionSource:
    """What ``aerograsp fly`` needs of an external position source (motion capture or a stand-in).

    ``name``: as given to ``--external-position``; ``noise``: the declared 1-sigma position
    noise per axis, m (sent as the fix's covariance, and the estimator's noise floor);
    ``delay``: the declared latency from measurement to arrival at the autopilot, s.
    """

    name = "external"

    def __init__(self, noise: float, delay: float, velocity_noise: Optional[float] = None) -> None:
        if velocity_noise is not None and not (math.isfinite(velocity_noise) and 0.0 <= velocity_noise <= 1.0):
            raise _core.InvalidParameterError(f"--external-velocity-noise: must be in [0, 1] m/s, got {velocity_noise!r}",
                                              "--external-velocity-noise")
        if not (math.isfinite(noise) and 0.0 <= noise <= 1.0):
            raise _core.InvalidParameterError(f"--external-position-noise: must be in [0, 1] m, got {noise!r}",
                                              "--external-position-noise")
        if not (math.isfinite(delay) and 0.0 <= delay <= 0.3):
            raise _core.InvalidParameterError(f"--external-position-delay: must be in [0, 0.3] s, got {delay!r}",
                                              "--external-position-delay")
        self.noise = float(noise)
        self.delay = float(delay)
        #: The declared 1-sigma velocity noise per axis, m/s; None: the fixes' velocity is not
        #: offered to the estimator (it differentiates the positions itself).
        self.velocity_noise = None if velocity_noise is None else float(velocity_noise)
        self.sent = 0

    def on_message(self, msg: object) -> Optional[ExternalFix]:
        """A fix to forward now, from telemetry message ``msg`` (None: nothing to send)."""
        raise NotImplementedError

    def describe(self) -> dict:
        """What flight.json reports about the source."""
        return {"source": self.name, "noise_m": self.noise, "velocity_noise_m_s": self.velocity_noise,
                "delay_s": self.delay, "fixes_sent": self.sent}


class SitlTruthSource(ExternalPositionSource):
    """SITL only, a motion-capture stand-in: the simulator's ground truth plus declared noise.

    ``truth`` maps the simulator's message into the local NED frame (it learns the origin from
    GPS_GLOBAL_ORIGIN, which the flight passes on); ``seed`` makes the added noise repeatable.
    """

    name = "sitl-truth"

    def __init__(self, truth: LocalTruth, noise: float = DEFAULT_NOISE, delay: float = 0.015,
                 seed: Optional[int] = None, velocity_noise: Optional[float] = None) -> None:
        super().__init__(noise, delay, velocity_noise)
        self.truth = truth
        self._rng = np.random.default_rng(seed)

    def on_message(self, msg: object) -> Optional[ExternalFix]:
        kind = msg.get_type()
        if kind == "HIL_STATE_QUATERNION":
            msg = SimStateOfHil(msg)
        elif kind != "SIM_STATE":
            return None
        p = self.truth.position_ned(msg)
        if p is None:  # the origin is not known yet
            return None
        if self.noise > 0.0:
            p = p + self._rng.normal(0.0, self.noise, 3)
        v = LocalTruth.velocity_ned(msg)
        if self.velocity_noise:
            v = v + self._rng.normal(0.0, self.velocity_noise, 3)
        return ExternalFix(p, v, LocalTruth.quaternion(msg))


def odometry_message(fix: ExternalFix, time_usec: int, noise: float, down_offset: float = 0.0,
                     velocity_noise: Optional[float] = None) -> "mavlink.MAVLink_odometry_message":
    """MAVLink ODOMETRY of ``fix``: pose in MAV_FRAME_LOCAL_NED (``down_offset`` m added to z:
    the vertical datum the estimator expects), velocity in MAV_FRAME_BODY_FRD (as PX4
    requires), pose covariance ``noise``^2 on position (attitude unknown: NaN), velocity
    covariance ``velocity_noise``^2 (None: NaN, the velocity is not offered)."""
    values = np.concatenate([fix.position_ned, fix.velocity_ned, fix.quaternion, [down_offset]])
    if not np.all(np.isfinite(values)):
        raise ValueError("external position fix is not finite")  # never put a NaN on the wire
    r_ned_frd = W_TO_NED @ quaternion_ned_to_r(fix.quaternion) @ FRD  # the body FRD in NED
    v_body = r_ned_frd.T @ fix.velocity_ned
    var = max(noise, 1e-3) ** 2
    pose_cov = [math.nan] * 21  # upper triangle, row-major: x x, x y, ..., x yaw, y y, ...
    pose_cov[0], pose_cov[6], pose_cov[11] = var, var, var
    velocity_cov = [math.nan] * 21
    if velocity_noise is not None:
        v_var = max(velocity_noise, 1e-3) ** 2
        velocity_cov[0], velocity_cov[6], velocity_cov[11] = v_var, v_var, v_var
    x, y, z = (float(c) for c in fix.position_ned + np.array([0.0, 0.0, down_offset]))
    return mavlink.MAVLink_odometry_message(
        int(time_usec), mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_BODY_FRD, x, y, z,
        [float(c) for c in fix.quaternion], float(v_body[0]), float(v_body[1]), float(v_body[2]),
        math.nan, math.nan, math.nan, pose_cov, velocity_cov, 0, mavlink.MAV_ESTIMATOR_TYPE_VISION, 100)


def make_source(name: Optional[str], truth: LocalTruth, noise: float, delay: float,
                seed: Optional[int] = None, velocity_noise: Optional[float] = None) -> Optional[ExternalPositionSource]:
    """The source of ``--external-position NAME`` (None when not given)."""
    if name is None:
        return None
    if name == "sitl-truth":
        return SitlTruthSource(truth, noise, delay, seed, velocity_noise)
    raise _core.InvalidParameterError(f"--external-position: must be one of {', '.join(SOURCES)}, got {name!r}",
                                      "--external-position")


__all__ = ["ExternalFix", "ExternalPositionSource", "SitlTruthSource", "odometry_message", "make_source",
           "SOURCES", "DEFAULT_NOISE"]
