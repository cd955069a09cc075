"""fly --drag-tilt: the centre's setpoint shift that keeps the gripper on the plan's path when
the vehicle tilts further to carry drag. Checked against the planner's own gripper column
(trajectory.csv ``gripper_*``) with the tilted attitude built here from CONVENTIONS.md's rule,
not with the code under test."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from aerograsp import cli
from aerograsp.io.plan_files import load_plan_dir
from aerograsp.mavlink.flight.corrections.drag import PX4_SIH_DRAG, DragModel
from aerograsp.mavlink.flight.corrections.drag_tilt import drag_tilt_offset
from aerograsp.mavlink.flight.grasp import grasp_reference
from aerograsp.mavlink.setpoints.trajectory import PlanTrajectory

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("tilt") / "paper_a_px4"
    assert cli.main(["plan", str(ROOT / "examples" / "paper_a_px4.yaml"), "-o", str(out), "-q"]) == 0
    return out


def rows(plan_dir: Path):
    with open(plan_dir / "trajectory.csv") as f:
        return list(csv.DictReader(f))


def vec(row, *names) -> np.ndarray:
    return np.array([float(row[n]) for n in names])


def attitude(z_direction: np.ndarray, yaw: float) -> np.ndarray:
    """CONVENTIONS.md: y_C = (-sin psi, cos psi, 0), x_B = normalize(y_C x z_B), y_B = z_B x x_B."""
    z_b = z_direction / np.linalg.norm(z_direction)
    x_b = np.cross([-np.sin(yaw), np.cos(yaw), 0.0], z_b)
    x_b /= np.linalg.norm(x_b)
    return np.column_stack([x_b, np.cross(z_b, x_b), z_b])


def quaternion_to_r(w: float, x: float, y: float, z: float) -> np.ndarray:
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def setup(plan_dir: Path):
    plan = load_plan_dir(str(plan_dir))
    trajectory = PlanTrajectory(plan)
    grasp = grasp_reference(plan, trajectory.grasp_window())
    vehicle = plan.summary["vehicle"]
    return trajectory, grasp, float(vehicle["mass"]), float(vehicle["gravity"])


def test_the_gripper_of_the_shifted_tilted_vehicle_is_the_plans(plan_dir):
    trajectory, grasp, mass, gravity = setup(plan_dir)
    moving = 0
    for row in rows(plan_dir)[::25]:
        t = float(row["t"])
        p, v, a = vec(row, "x", "y", "z"), vec(row, "vx", "vy", "vz"), vec(row, "ax", "ay", "az")
        r_plan = quaternion_to_r(*vec(row, "qw", "qx", "qy", "qz"))
        gripper = vec(row, "gripper_x", "gripper_y", "gripper_z")
        r_g = r_plan.T @ (gripper - p)  # the gripper's offset in B, from the planner's columns
        # SIH's drag -1 N/(m/s) v, carried by the thrust: z_B along a + g e3 + v / m
        r_drag = attitude(a + np.array([0.0, 0.0, gravity]) + v / mass, float(row["yaw"]))
        dp, _, _ = drag_tilt_offset(trajectory, t, PX4_SIH_DRAG, grasp.offset_body, mass, gravity)
        np.testing.assert_allclose(p + dp + r_drag @ r_g, gripper, atol=2e-3)
        moving += np.linalg.norm(v) > 1.0 and np.linalg.norm(dp) > 0.01
    assert moving >= 3  # the shift is not trivially zero where the vehicle moves


def test_no_drag_no_shift(plan_dir):
    trajectory, grasp, mass, gravity = setup(plan_dir)
    for t in np.linspace(trajectory.start_time, trajectory.end_time, 13):
        for part in drag_tilt_offset(trajectory, t, DragModel(), grasp.offset_body, mass, gravity):
            np.testing.assert_allclose(part, 0.0, atol=1e-12)


def test_velocity_and_acceleration_are_the_shifts_derivatives(plan_dir):
    trajectory, grasp, mass, gravity = setup(plan_dir)
    h = 1e-3
    for t in np.linspace(0.3, trajectory.end_time - 0.3, 9):
        at = [drag_tilt_offset(trajectory, s, PX4_SIH_DRAG, grasp.offset_body, mass, gravity) for s in (t - h, t, t + h)]
        np.testing.assert_allclose(at[1][1], (at[2][0] - at[0][0]) / (2 * h), atol=2e-3)
        np.testing.assert_allclose(at[1][2], (at[2][1] - at[0][1]) / (2 * h), atol=5e-2)


def test_the_tilt_limit_asked_for_covers_the_thrust_that_carries_the_drag(plan_dir):
    from aerograsp.mavlink.flight.corrections.drag_tilt import peak_drag_tilt
    trajectory, _, mass, gravity = setup(plan_dir)
    table = rows(plan_dir)
    v = np.array([vec(r, "vx", "vy", "vz") for r in table])
    a = np.array([vec(r, "ax", "ay", "az") for r in table])

    def peak(thrust: np.ndarray) -> float:
        return float(np.max(np.arctan2(np.hypot(thrust[:, 0], thrust[:, 1]), thrust[:, 2])))
    g = np.array([0.0, 0.0, gravity])
    without, with_drag = peak(a + g), peak(a + g + v / mass)  # SIH: -1 N/(m/s) v, carried by the thrust
    assert with_drag > without + np.radians(5.0)  # the drag tilts this plan's thrust markedly further
    assert abs(peak_drag_tilt(trajectory, PX4_SIH_DRAG, mass, gravity) - with_drag) < np.radians(0.5)
    assert abs(peak_drag_tilt(trajectory, DragModel(), mass, gravity) - without) < np.radians(0.5)
