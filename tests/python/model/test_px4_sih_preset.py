"""The px4_sih_quadx preset against PX4 SIH's own force model (sih.cpp: T = SIH_T_MAX sum(u),
yaw torque SIH_Q_MAX (...), u in [MPC_THR_MIN, 1]), with SIH's default parameters."""
import math

import pytest

from aerograsp.planning import vehicle_from_dict
from aerograsp.scenario import parse_scenario

SIH_T_MAX, SIH_Q_MAX, SIH_MASS, SIH_L_ROLL, MPC_THR_MIN = 5.0, 0.1, 1.0, 0.2, 0.12


@pytest.fixture(scope="module")
def vehicle():
    scenario = parse_scenario({
        "vehicle": {"preset": "px4_sih_quadx"},
        "gripper": {"alpha": 0.785, "beta": 2.6, "rho": 0.35, "grasp_time_min": 0.5},
        "start": {"position": [0, 2, 3], "yaw": 0.0}, "goal": {"position": [0, -2, 3], "yaw": 0.0},
        "target": {"position": [0, 0, 0.478], "velocity": [0, 1, 0]}})
    return scenario.vehicle


@pytest.mark.parametrize("u", [MPC_THR_MIN, 0.49, 1.0])
def test_rotor_thrust_and_yaw_torque_are_sihs(vehicle, u):
    w = vehicle["rotor_speed_max"] * math.sqrt(u)  # the preset's map u -> w
    assert vehicle["k_f"] * w ** 2 == pytest.approx(SIH_T_MAX * u, rel=1e-12)
    assert vehicle["k_m"] * w ** 2 == pytest.approx(SIH_Q_MAX * u, rel=1e-12)


def test_rotor_speed_range_is_mpc_thrust_range(vehicle):
    assert (vehicle["rotor_speed_min"] / vehicle["rotor_speed_max"]) ** 2 == pytest.approx(MPC_THR_MIN, rel=1e-12)


def test_rigid_body_and_gravity(vehicle):
    assert vehicle["mass"] == SIH_MASS and vehicle["arm_length"] == SIH_L_ROLL
    assert [vehicle["inertia"][i][i] for i in range(3)] == [0.025, 0.025, 0.030]
    # WGS84 normal gravity (Somigliana) at SIH_LOC_LAT0 = 47.397743 deg
    s2 = math.sin(math.radians(47.397743)) ** 2
    g = 9.7803253359 * (1 + 0.00193185265241 * s2) / math.sqrt(1 - 0.00669437999013 * s2)
    assert vehicle["gravity"] == pytest.approx(g, abs=1e-4)


def test_the_core_accepts_it(vehicle):
    params = vehicle_from_dict(vehicle)
    assert params.thrust_to_weight() == pytest.approx(4 * SIH_T_MAX / (SIH_MASS * vehicle["gravity"]), rel=1e-9)
