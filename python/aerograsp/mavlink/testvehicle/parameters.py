"""The test vehicle's parameters: ArduCopter's (or PX4's) defaults for what ``aerograsp fly`` reads and sets.

The test vehicle's controller ignores them (it follows position setpoints with the core's
SE(3) controller, so fly's ``--control attitude`` is not for it); they exist so that the parameter machinery of ``fly`` (read, refuse, set with
confirmation, restore) is exercised without a real flight stack. A parameter named in
``refused`` answers every PARAM_SET with its unchanged value, as ArduPilot does for a write
it does not take (a read-only or out-of-range value).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, FrozenSet

#: ArduCopter 4.7 defaults (the values the ArduCopter SITL of ../shared/sitl/ardupilot reports).
ARDUCOPTER_DEFAULTS: Dict[str, float] = {
    "ANGLE_MAX": 3000.0, "ATC_INPUT_TC": 0.15, "ATC_ANGLE_BOOST": 1.0, "GUID_OPTIONS": 0.0,
    "WPNAV_SPEED": 1000.0, "WPNAV_SPEED_UP": 250.0, "WPNAV_SPEED_DN": 150.0, "WPNAV_ACCEL": 250.0,
    "WPNAV_ACCEL_Z": 100.0, "PSC_JERK_XY": 5.0, "PSC_JERK_Z": 5.0, "MOT_THST_HOVER": 0.39,
    "GUID_TIMEOUT": 3.0,
}

#: What ArduPilot's SITL adds (``--sitl-sensor-lags``): the simulated receiver's and barometer's
#: lags and noise (SIM_*) and the EKF's own, at their defaults (../shared/sitl/ardupilot reports these).
ARDUPILOT_SITL_SENSOR_LAGS: Dict[str, float] = {
    "SIM_GPS1_LAG_MS": 100.0, "SIM_BARO_DELAY": 0.0, "GPS1_DELAY_MS": 0.0, "EK3_HGT_DELAY": 60.0,
    "SIM_GPS1_VERR_X": 0.0, "SIM_GPS1_VERR_Y": 0.0, "SIM_GPS1_ACC": 0.3, "SIM_BARO_RND": 0.0,
    "EK3_VELNE_M_NSE": 0.3, "EK3_POSNE_M_NSE": 0.5, "EK3_ALT_M_NSE": 2.0,
}

#: PX4 1.17 defaults (the values the PX4 SIH SITL of ../shared/sitl/px4 reports), for the px4 flavour.
PX4_DEFAULTS: Dict[str, float] = {
    "MPC_TILTMAX_AIR": 45.0, "MPC_XY_VEL_MAX": 12.0, "MPC_Z_VEL_MAX_UP": 3.0, "MPC_Z_VEL_MAX_DN": 1.5,
    "MPC_XY_P": 0.95, "MPC_Z_P": 1.0, "MPC_XY_VEL_P_ACC": 1.8, "MPC_XY_VEL_I_ACC": 0.4, "MPC_XY_VEL_D_ACC": 0.2,
    "MPC_Z_VEL_P_ACC": 4.0, "MPC_Z_VEL_I_ACC": 2.0, "MPC_THR_HOVER": 0.5,
    "MC_ROLL_P": 4.0, "MC_PITCH_P": 4.0, "MC_ROLLRATE_MAX": 220.0, "MC_PITCHRATE_MAX": 220.0,
    "EKF2_ACC_NOISE": 0.35, "EKF2_GYR_NOISE": 0.015,
}


#: What PX4's SIH SITL adds for its simulated sensors (``--sitl-sensor-lags`` on the px4 flavour):
#: the switches that say the GNSS receiver and barometer are simulated, and EKF2's lags and
#: noise for them, at their defaults (../shared/sitl/px4 reports these).
PX4_SITL_SENSORS: Dict[str, float] = {
    "SENS_EN_GPSSIM": 1.0, "SENS_EN_BAROSIM": 1.0, "EKF2_GPS_DELAY": 0.0, "EKF2_BARO_DELAY": 0.0,
    "EKF2_NOAID_NOISE": 10.0, "EKF2_BARO_NOISE": 3.5,
}


@dataclass
class ParameterStore:
    """name -> value; ``refused``: names whose writes are not taken."""

    values: Dict[str, float] = field(default_factory=lambda: dict(ARDUCOPTER_DEFAULTS))
    refused: FrozenSet[str] = frozenset()

    def set(self, name: str, value: float) -> "float | None":
        """Apply a PARAM_SET; the value now held (None: no such parameter, no answer)."""
        if name not in self.values:
            return None
        if name not in self.refused:
            self.values[name] = float(value)
        return self.values[name]


__all__ = ["ParameterStore", "ARDUCOPTER_DEFAULTS", "ARDUPILOT_SITL_SENSOR_LAGS", "PX4_DEFAULTS", "PX4_SITL_SENSORS"]
