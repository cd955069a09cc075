"""fly's attitude loop moves the centre's reference so that the gripper keeps the plan's path
at the attitude the drag feed-forward asks for (``AttitudeLoop.gripper_shift``).

The expected gripper point is computed here independently: the drag force from the SITL's
model written out (rotor drag -k_l sqrt(T / T_hover) v_b, bluff body -k_q v_b |v_b|), the
attitude from the thrust direction and the heading by CONVENTIONS.md's cross products, and the plan's own
gripper column (trajectory.csv ``gripper_*``) as the point the gripper must be at.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from aerograsp import cli
from aerograsp.io.plan_files import load_plan_dir
from aerograsp.mavlink.flight.attitude_loop import AttitudeLoop, LoopGains
from aerograsp.mavlink.flight.corrections.drag import DragModel
from aerograsp.mavlink.flight.grasp import grasp_reference
from aerograsp.mavlink.flight.corrections.start_correction import StartCorrection
from aerograsp.mavlink.setpoints.trajectory import PlanTrajectory

ROOT = Path(__file__).resolve().parents[3]
DRAG = DragModel(linear=0.728, quadratic=0.102)


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    out = tmp_path_factory.mktemp("loop") / "paper_a"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_robust.yaml"), "-o", str(out), "-q"]) == 0
    return load_plan_dir(out)


def attitude(thrust_w: np.ndarray, yaw: float) -> np.ndarray:
    """R = [x_B y_B z_B] with z_B along the thrust, Z-Y-X yaw (CONVENTIONS.md: x_B = y_C x z_B)."""
    z = thrust_w / np.linalg.norm(thrust_w)
    x = np.cross([-np.sin(yaw), np.cos(yaw), 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def drag_force(v_w: np.ndarray, r: np.ndarray, ratio: float) -> np.ndarray:
    v_b = r.T @ v_w
    return r @ (-DRAG.linear * np.sqrt(ratio) * v_b - DRAG.quadratic * v_b * np.abs(v_b))


def loop_for(plan, mass: float, offset) -> AttitudeLoop:
    g = float(plan.vehicle["gravity"])
    return AttitudeLoop(PlanTrajectory(plan), mass, g, 2.5 * mass * g, 0.7, DRAG, gripper_offset=offset)


def test_the_shifted_centre_puts_the_gripper_on_the_plans_gripper_path_at_the_drag_attitude(plan):
    mass = float(plan.vehicle["mass"])
    window = PlanTrajectory(plan).grasp_window()
    offset = grasp_reference(plan, window).offset_body
    loop = loop_for(plan, mass, offset)
    cols, times = plan.columns, plan.times
    g = np.array([0.0, 0.0, float(plan.vehicle["gravity"])])
    checked = 0
    for i in range(0, len(times), 25):
        t = float(times[i])
        if not plan.summary["t_start"] <= t <= plan.summary["t_end"]:
            continue
        p = np.array([cols[k][i] for k in ("x", "y", "z")])
        v = np.array([cols[k][i] for k in ("vx", "vy", "vz")])
        a = np.array([cols[k][i] for k in ("ax", "ay", "az")])
        yaw = float(cols["yaw"][i])
        gripper = np.array([cols[k][i] for k in ("gripper_x", "gripper_y", "gripper_z")])
        r_plan = attitude(a + g, yaw)
        assert np.allclose(p + r_plan @ offset, gripper, atol=1e-6)  # the plan's gripper is p + R r_G
        ratio = np.linalg.norm(a + g) / g[2]
        r_drag = attitude(a + g - drag_force(v, r_plan, ratio) / mass, yaw)
        shift, _ = loop.gripper_shift(t)
        assert np.allclose(p - shift + r_drag @ offset, gripper, atol=1e-6), t
        checked += 1
    assert checked >= 20


def test_the_shift_is_the_swing_the_drag_tilt_gives_and_its_rate_the_derivative(plan):
    mass = float(plan.vehicle["mass"])
    offset = grasp_reference(plan, PlanTrajectory(plan).grasp_window()).offset_body
    loop = loop_for(plan, mass, offset)
    t_mid = 0.5 * (plan.summary["t_start"] + plan.summary["t_end"])
    fast = [loop.gripper_shift(t)[0] for t in (t_mid - 0.05, t_mid + 0.05)]
    _, rate = loop.gripper_shift(t_mid)
    assert np.allclose(rate, (fast[1] - fast[0]) / 0.1, atol=2e-3)
    assert max(np.linalg.norm(loop.gripper_shift(t)[0]) for t in np.linspace(t_mid - 1, t_mid + 1, 9)) > 1e-3


@pytest.mark.parametrize("what", ["no gripper", "no drag"])
def test_without_a_gripper_or_drag_nothing_moves(plan, what):
    mass = float(plan.vehicle["mass"])
    offset = grasp_reference(plan, PlanTrajectory(plan).grasp_window()).offset_body
    loop = loop_for(plan, mass, None if what == "no gripper" else offset)
    if what == "no drag":
        loop.drag = DragModel()
    t_mid = 0.5 * (plan.summary["t_start"] + plan.summary["t_end"])
    shift, rate = loop.gripper_shift(t_mid)
    assert not shift.any() and not rate.any()


def test_with_the_start_correction_a_vehicle_at_the_measured_offset_gets_no_feedback(plan):
    # the correction starts at the measured state: a vehicle there is exactly on the corrected
    # reference, so the command is the plan's own (no drag, so the velocity does not enter
    # elsewhere); checked against the command for a vehicle exactly on the plan, no correction
    traj = PlanTrajectory(plan)
    mass, g = float(plan.vehicle["mass"]), float(plan.vehicle["gravity"])
    t0 = traj.start_time
    start = traj.world(np.array([t0]))
    offset, velocity_offset = np.array([0.3, -0.25, 0.1]), np.array([0.2, 0.1, -0.15])
    correction = StartCorrection.between(t0, traj.grasp_window()[0], offset, velocity_offset)
    r_now = np.eye(3)
    now = replace(LoopGains(), lead=0.0)  # the feed-forward at t0, where c'' = 0
    plain = AttitudeLoop(traj, mass, g, 2.5 * mass * g, 0.7, gains=now)
    corrected = AttitudeLoop(traj, mass, g, 2.5 * mass * g, 0.7, gains=now, correction=correction)
    want = plain.command(t0, start.position[0], start.velocity[0], r_now)
    got = corrected.command(t0, start.position[0] + offset, start.velocity[0] + velocity_offset, r_now)
    np.testing.assert_allclose(got.attitude, want.attitude, atol=1e-9)
    assert got.thrust_ratio == pytest.approx(want.thrust_ratio, abs=1e-9)
    # the same vehicle without the correction is pushed back towards the plan
    kicked = plain.command(t0, start.position[0] + offset, start.velocity[0] + velocity_offset, r_now)
    assert np.degrees(np.arccos(np.clip(kicked.attitude[:, 2] @ want.attitude[:, 2], -1, 1))) > 5.0


def test_the_start_correction_adds_its_acceleration_to_the_feed_forward(plan):
    # a vehicle on the corrected reference mid-transfer: the thrust is m (a_plan + c'' + g e3)
    traj = PlanTrajectory(plan)
    mass, g = float(plan.vehicle["mass"]), float(plan.vehicle["gravity"])
    t0, t1 = traj.start_time, traj.grasp_window()[0]
    correction = StartCorrection.between(t0, t1, [0.4, 0.0, 0.0], [0.0, 0.3, 0.0])
    loop = AttitudeLoop(traj, mass, g, 2.5 * mass * g, 1.2, correction=correction,
                        gains=replace(LoopGains(), lead=0.0, ki=(0.0, 0.0, 0.0)))
    t = t0 + 0.3 * (t1 - t0)
    w = traj.world(np.array([t]))
    c, dc, ddc = correction.at(t)
    cmd = loop.command(t, w.position[0] + c, w.velocity[0] + dc, np.eye(3))
    f = mass * (w.acceleration[0] + ddc + np.array([0.0, 0.0, g]))
    assert np.linalg.norm(ddc) > 0.05
    assert cmd.thrust_ratio * 2.5 * mass * g == pytest.approx(np.linalg.norm(f), rel=1e-9)
    np.testing.assert_allclose(cmd.attitude[:, 2], f / np.linalg.norm(f), atol=1e-9)


def loop_args(**kw):
    import argparse
    return argparse.Namespace(**{"loop_lead": None, "loop_gains": None, **kw})


def test_loop_options_each_autopilots_lead_and_horizontal_and_vertical_gains():
    from aerograsp.mavlink.autopilot.profiles import ARDUPILOT, PX4
    from aerograsp.mavlink.flight.fly import loop_gains_from

    assert loop_gains_from(loop_args(), ARDUPILOT, LoopGains()) == LoopGains()  # ArduPilot: the loop's own
    px4 = loop_gains_from(loop_args(), PX4, LoopGains())
    assert px4.lead == pytest.approx(0.12)
    assert (px4.kp, px4.kd, px4.ki) == ((8, 8, 30), (6, 6, 11), (3, 3, 10))  # PX4's horizontal, the loop's vertical
    assert loop_gains_from(loop_args(loop_lead=0.05), PX4, LoopGains()).lead == pytest.approx(0.05)
    both = loop_gains_from(loop_args(loop_gains="10,7,1,30,11,10"), PX4, LoopGains())
    assert (both.kp, both.kd, both.ki) == ((10, 10, 30), (7, 7, 11), (1, 1, 10))
    every = loop_gains_from(loop_args(loop_gains="5,4,0"), ARDUPILOT, LoopGains())
    assert (every.kp, every.kd, every.ki) == ((5, 5, 5), (4, 4, 4), (0, 0, 0))


@pytest.mark.parametrize("kw, field", [
    ({"loop_gains": "1,2"}, "--loop-gains"), ({"loop_gains": "1,2,3,4"}, "--loop-gains"),
    ({"loop_gains": "6,6,1,0,11,10"}, "--loop-gains"), ({"loop_gains": "a,b,c"}, "--loop-gains"),
    ({"loop_lead": 0.7}, "--loop-lead"), ({"loop_lead": float("nan")}, "--loop-lead"),
])
def test_bad_loop_options_are_typed_errors_naming_the_option(kw, field):
    import aerograsp
    from aerograsp.mavlink.autopilot.profiles import PX4
    from aerograsp.mavlink.flight.fly import loop_gains_from

    with pytest.raises(aerograsp.InvalidParameterError) as info:
        loop_gains_from(loop_args(**kw), PX4, LoopGains())
    assert info.value.field == field
