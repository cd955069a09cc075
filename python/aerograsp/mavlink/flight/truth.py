"""A simulator's ground truth in the vehicle's local frame: SIM_STATE (PX4: HIL_STATE_QUATERNION) against GPS_GLOBAL_ORIGIN.

ArduPilot's SITL sends SIM_STATE (id 108) on request: the simulated vehicle's true attitude
(quaternion of the FRD body in NED), latitude / longitude (``lat_int``/``lon_int``, 1e-7
deg), altitude (m AMSL) and NED velocity. LOCAL_POSITION_NED is relative to the EKF origin,
which GPS_GLOBAL_ORIGIN reports (1e-7 deg, mm AMSL); the truth is mapped into the same
local NED frame with ArduPilot's own flat-earth scaling (``Location::get_distance_NE``:
0.011131884502145034 m per 1e-7 deg of latitude, times cos(latitude) for longitude), so the
two can be compared directly. SIM_STATE has no timestamp: a sample is stamped with the
stream clock when it arrives (it is sent with the telemetry of the same loop).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

#: m per 1e-7 degree of latitude (ArduPilot's LOCATION_SCALING_FACTOR).
LOCATION_SCALING = 0.011131884502145034


class LocalTruth:
    """Maps SIM_STATE into local NED once the EKF origin is known."""

    def __init__(self) -> None:
        self.origin: Optional[tuple] = None  # (lat 1e-7 deg, lon 1e-7 deg, alt m)

    def set_origin(self, latitude_e7: int, longitude_e7: int, altitude_mm: int) -> None:
        """From GPS_GLOBAL_ORIGIN."""
        self.origin = (int(latitude_e7), int(longitude_e7), altitude_mm / 1000.0)

    def position_ned(self, sim_state: object) -> Optional[np.ndarray]:
        """The true position in local NED, m (None until the origin is known)."""
        if self.origin is None:
            return None
        lat0, lon0, alt0 = self.origin
        lat, lon = int(sim_state.lat_int), int(sim_state.lon_int)
        if lat == 0 and lon == 0:  # older SITLs only fill the float fields
            lat, lon = int(round(sim_state.lat * 1e7)), int(round(sim_state.lon * 1e7))
        north = (lat - lat0) * LOCATION_SCALING
        east = (lon - lon0) * LOCATION_SCALING * math.cos(math.radians(lat0 * 1e-7))
        return np.array([north, east, -(float(sim_state.alt) - alt0)])

    @staticmethod
    def velocity_ned(sim_state: object) -> np.ndarray:
        """The true NED velocity, m/s."""
        return np.array([sim_state.vn, sim_state.ve, sim_state.vd], dtype=float)

    @staticmethod
    def quaternion(sim_state: object) -> "tuple[float, float, float, float]":
        """The true attitude (w, x, y, z) of the FRD body in NED."""
        return (sim_state.q1, sim_state.q2, sim_state.q3, sim_state.q4)




class SimStateOfHil:
    """PX4's SIH ground truth, HIL_STATE_QUATERNION (id 115), in SIM_STATE's fields, so that
    :class:`LocalTruth` and the flight's truth rows take it unchanged.

    HIL_STATE_QUATERNION carries lat/lon in 1e-7 deg, alt in mm AMSL, NED velocity in cm/s,
    the FRD body's attitude quaternion (w, x, y, z) in NED and the body rates (rad/s); its time
    field is 0 on PX4's SITL, so, as SIM_STATE, a sample is stamped when it arrives. PX4's
    LOCAL_POSITION_NED is relative to its EKF origin, which GPS_GLOBAL_ORIGIN reports as on
    ArduPilot; over the tens of metres of a flight, ArduPilot's flat-earth scaling and PX4's
    azimuthal-equidistant projection differ by far less than a millimetre.
    """

    def __init__(self, msg: object) -> None:
        self.lat_int, self.lon_int = int(msg.lat), int(msg.lon)
        self.lat, self.lon = msg.lat * 1e-7, msg.lon * 1e-7
        self.alt = msg.alt / 1000.0
        self.vn, self.ve, self.vd = msg.vx / 100.0, msg.vy / 100.0, msg.vz / 100.0
        self.q1, self.q2, self.q3, self.q4 = (float(q) for q in msg.attitude_quaternion)
        self.xgyro, self.ygyro, self.zgyro = msg.rollspeed, msg.pitchspeed, msg.yawspeed


__all__ = ["LocalTruth", "SimStateOfHil", "LOCATION_SCALING"]
