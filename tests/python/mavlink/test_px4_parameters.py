"""PX4's parameter table for the two control paths, and the tilt both paths must let through.

The estimator's noise (EKF2_ACC_NOISE, EKF2_GYR_NOISE) is about the estimate both paths close
their loops on, so it is asked for on both; the position controller's gains and velocity
limits only where PX4's position controller flies the plan. The thrust tilt with SIH's drag is
checked against the drag law written out here (SIH: -SIH_KDV v, linear, 1 N/(m/s) on 1 kg).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from aerograsp import cli
from aerograsp.io.plan_files import load_plan_dir
from aerograsp.mavlink.autopilot.px4 import ESTIMATOR_NOISE, TRACKING_GAINS, px4_needs
from aerograsp.mavlink.flight.drag import PRESET_DRAG
from aerograsp.mavlink.flight.drag_tilt import peak_drag_tilt
from aerograsp.mavlink.setpoints.demands import plan_demands
from aerograsp.mavlink.setpoints.trajectory import PlanTrajectory

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    out = tmp_path_factory.mktemp("px4") / "paper_a_px4"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(out), "-q"]) == 0
    return load_plan_dir(out)


@pytest.mark.parametrize("control", ["position", "attitude"])
def test_both_paths_ask_for_the_estimators_noise(plan, control):
    needs = {n.name: n for n in px4_needs(plan_demands(plan), control)}
    for name, value in ESTIMATOR_NOISE.items():
        assert needs[name].value == value
    assert "MC_ROLL_P" in needs and "MPC_TILTMAX_AIR" in needs


def test_only_the_position_path_asks_for_the_position_controllers_gains(plan):
    position = {n.name for n in px4_needs(plan_demands(plan), "position")}
    attitude = {n.name for n in px4_needs(plan_demands(plan), "attitude")}
    assert set(TRACKING_GAINS) <= position and not set(TRACKING_GAINS) & attitude
    assert "MPC_XY_VEL_MAX" in position and "MPC_XY_VEL_MAX" not in attitude


def test_the_thrust_tilt_with_sihs_drag_is_the_largest_tilt_of_a_plus_g_minus_kv(plan):
    traj = PlanTrajectory(plan)
    mass, g = float(plan.vehicle["mass"]), float(plan.vehicle["gravity"])
    drag = PRESET_DRAG["px4_sih_quadx"]
    times = np.arange(traj.start_time, traj.end_time, 0.005)
    w = traj.world(times)
    f = w.acceleration + np.array([0.0, 0.0, g]) + drag.linear * w.velocity / mass  # thrust / m, W
    expected = max(math.atan2(math.hypot(x, y), z) for x, y, z in f)
    got = peak_drag_tilt(traj, drag, mass, g)
    assert got == pytest.approx(expected, abs=math.radians(0.2))
    # the drag adds several degrees: a tilt limit from the plan's own tilt clips the transfers
    assert got > plan_demands(plan).tilt + math.radians(5.0)


class _Link:
    """What Flight's constructor touches of a VehicleLink: its profile and the message hook."""

    def __init__(self, profile) -> None:
        self.profile = profile
        self.on_message = None


@pytest.mark.parametrize("autopilot, control, with_drag", [
    ("px4", "attitude", True), ("px4", "position", True),
    ("ardupilot", "attitude", False), ("ardupilot", "position", True),
])
def test_which_paths_take_the_tilt_of_the_thrust_that_carries_the_drag(plan, autopilot, control, with_drag):
    from aerograsp.mavlink.autopilot.profiles import PROFILES
    from aerograsp.mavlink.flight.progress import FlightProgress
    from aerograsp.mavlink.flight.sequence import Flight, FlyConfig

    traj = PlanTrajectory(plan)
    config = FlyConfig(control=control, drag=PRESET_DRAG["px4_sih_quadx"])
    flight = Flight(traj, config, _Link(PROFILES[autopilot]), None, FlightProgress(quiet=True),
                    demands=plan_demands(plan))
    mass, g = float(plan.vehicle["mass"]), float(plan.vehicle["gravity"])
    expected = peak_drag_tilt(traj, config.drag, mass, g) if with_drag else plan_demands(plan).tilt
    assert flight.thrust_tilt() == pytest.approx(expected)
