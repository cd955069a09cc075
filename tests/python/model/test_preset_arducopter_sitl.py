"""The arducopter_sitl preset against the SITL's own model constants (model-source/SIM_Frame.h
defaults, recomputed here) and the flight-measured hover fraction, and as a scenario preset."""
from __future__ import annotations

import math

import numpy as np
import pytest

import aerograsp as ag
from aerograsp.scenario import parse_scenario

MASS, DIAGONAL, HOVER_FRACTION_MEASURED = 3.0, 0.35, 0.3864  # SIM_Frame.h; tools/sitl/identify_arducopter_sitl.py


def test_the_preset_is_the_sitl_frame_in_the_papers_model():
    v = ag.vehicle_preset("arducopter_sitl").vehicle
    assert v.mass == MASS and v.arm_length == DIAGONAL  # motors at diagonal_size from the centre
    ring = MASS * (DIAGONAL / 2) ** 2  # SIM_Frame::init without moment_inertia
    assert np.allclose(np.diag(v.inertia), [ring / 4, ring / 4, ring / 2]) and np.allclose(v.inertia, np.diag(np.diag(v.inertia)))
    full = 4 * v.k_f * v.rotor_speed_max ** 2
    assert MASS * v.gravity / full == pytest.approx(HOVER_FRACTION_MEASURED, rel=1e-3)
    assert v.rotor_speed_min ** 2 / v.rotor_speed_max ** 2 == pytest.approx(0.1, rel=0.01)  # 10 % thrust per rotor
    # yaw torque 0.05 d c T at the hover command c solving (1 - e) c + e c^2 = hover fraction
    e = 0.65
    c = (-(1 - e) + math.sqrt((1 - e) ** 2 + 4 * e * HOVER_FRACTION_MEASURED)) / (2 * e)
    assert v.k_m / v.k_f == pytest.approx(0.05 * DIAGONAL * c, rel=2e-3)


def test_the_preset_carries_the_configured_autopilots_envelope_into_a_scenario():
    limits = ag.vehicle_preset("arducopter_sitl").limits
    assert limits.max_tilt == pytest.approx(math.radians(35.0))
    assert math.degrees(limits.max_tilt) + 10.0 <= 80.0  # ANGLE_MAX (<= 8000 cdeg) with fly's 10 deg margin
    doc = {"vehicle": {"preset": "arducopter_sitl"},
           "gripper": {"alpha": 0.785, "beta": 2.6, "rho": 0.35, "grasp_time_min": 0.5},
           "start": {"position": [0, 4, 3], "yaw": 0.0}, "goal": {"position": [0, -4, 3], "yaw": 0.0},
           "target": {"position": [0, 0, 0.478], "velocity": [0, 1, 0]}}
    scenario = parse_scenario(doc)
    assert scenario.vehicle["mass"] == MASS
    assert scenario.limits["max_tilt"] == pytest.approx(limits.max_tilt)
