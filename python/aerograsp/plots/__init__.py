"""Figures of a closed-loop simulation, after the paper's Fig. 6-8 (matplotlib, Agg backend).

(a) O_G and target position, (b) robot position, (c) O_G and target velocity, (d) robot
orientation (roll, pitch, yaw of the Z-Y-X Euler angles), (e) a stroboscopic side view and
(f) a top view with the vehicle and its gripper arm drawn every ``STROBE_PERIOD`` s. Every
time plot marks each grasp (or release) interval with two vertical dashed lines and
carries the gripper state as a magenta dashed line on a right-hand axis (0 open, 1 closed).
The views span the vehicle and its gripper; a carrier's path beyond them is clipped.
In a mission every carrier's path is drawn dashed; O_G is drawn solid.
The ground plane (limits.ground) is drawn brown: a line in the position plots, a hatched
band in the side view.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Tuple

import numpy as np

from .. import _core
from ..mission import MissionPlan

#: Seconds between two stroboscopic snapshots of the vehicle.
STROBE_PERIOD = 0.25
AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")
CLOSURE_STYLE = {"color": "magenta", "linestyle": "--", "linewidth": 1.2}
INTERVAL_STYLE = {"color": "tab:blue", "linestyle": "--", "linewidth": 0.9}
CARRIER_DASHES = ((6, 3), (2, 2), (8, 2, 2, 2), (4, 4))
GROUND_STYLE = {"color": "saddlebrown", "linestyle": "-", "linewidth": 1.2}
#: The strobed vehicle: its colour outside and during a grasp or release (far apart in hue and
#: lightness, so that they stay apart in print and for colour-blind readers).
VEHICLE_COLOR = "tab:blue"
GRASP_VEHICLE_COLOR = "tab:red"
LEGEND_SIZE = 8
#: m around the vehicle's and the gripper's own extent in the views: a target's longer path is clipped.
VIEW_MARGIN = 0.5


@dataclass
class Carrier:
    """A target (carrier) moving at constant velocity: O_T(t) = position + velocity (t - time)."""

    position: np.ndarray
    velocity: np.ndarray
    time: float
    tasks: List[int]   # the tasks whose target it is
    label: str = ""

    def at(self, t: np.ndarray) -> np.ndarray:
        """O_T at the times ``t`` (N,), (N, 3)."""
        return self.position + np.outer(t - self.time, self.velocity)

    def same_motion(self, other: "Carrier") -> bool:
        """True when both move alike (the same carrier serving two tasks)."""
        return bool(np.allclose(self.velocity, other.velocity, atol=1e-9)
                    and np.allclose(self.at(np.array([other.time]))[0], other.position, atol=1e-6))


@dataclass
class Flight:
    """What the figures draw, derived from a simulation record and the plans flown."""

    t: np.ndarray
    position: np.ndarray
    reference_position: np.ndarray
    rotation: np.ndarray          # (N, 3, 3) W_R_B
    gripper: np.ndarray
    gripper_velocity: np.ndarray
    target_velocity: np.ndarray   # the current task's carrier velocity, (N, 3)
    euler: np.ndarray             # roll, pitch, yaw (yaw unwrapped), (N, 3)
    closure: np.ndarray
    intervals: List[Tuple[float, float, str]]  # grasp phase of each task: start, end, action
    carriers: List[Carrier]
    arm_length: float
    ground: float = 0.0           # m, height of the ground plane (limits.ground)


def rotation_matrices(q: np.ndarray) -> np.ndarray:
    """W_R_B of unit quaternions (N, 4) wxyz."""
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1),
    ], axis=1)


def euler_zyx(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (Z-Y-X, the yaw of docs/conventions.md) of rotation matrices (N, 3, 3); yaw unwrapped."""
    roll = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    pitch = -np.arcsin(np.clip(R[:, 2, 0], -1.0, 1.0))
    yaw = np.unwrap(np.arctan2(R[:, 1, 0], R[:, 0, 0]))
    return np.stack([roll, pitch, yaw], axis=1)


def _carriers(mission: MissionPlan) -> Tuple[List[Carrier], List[int]]:
    """The distinct carriers (tasks sharing a motion share a carrier) and each task's carrier."""
    carriers: List[Carrier] = []
    of_task: List[int] = []
    for k, plan in enumerate(mission.plans):
        target = plan.maneuver().target()  # O_T at the grasp start, constant velocity
        c = Carrier(np.asarray(target.position, float), np.asarray(target.velocity, float), plan.grasp_start_time, [k])
        same = [i for i, d in enumerate(carriers) if d.same_motion(c)]
        if same:
            carriers[same[0]].tasks.append(k)
        else:
            carriers.append(c)
        of_task.append(same[0] if same else len(carriers) - 1)
    for i, c in enumerate(carriers):
        tasks = ", ".join(str(k) for k in c.tasks)
        c.label = (f"carrier {'ABCDEFGHIJ'[i % 10]} (task{'s' if len(c.tasks) > 1 else ''} {tasks})"
                   if len(mission.plans) > 1 else "target")
    return carriers, of_task


def flight_from_record(record: Dict[str, np.ndarray], mission: MissionPlan, gripper: _core.GripperParams,
                       vehicle: _core.VehicleParams, ground: float = 0.0) -> Flight:
    """Derive the plotted quantities: attitude, Euler angles and the velocity of O_G
    (v + R (omega x r_G), from the true state), the carriers and the grasp intervals;
    ``ground`` (m) is the ground plane's height that the figures mark."""
    R = rotation_matrices(np.asarray(record["quaternion"], float))
    r_g = np.asarray(gripper.offset_body(), float)
    omega = np.asarray(record["omega"], float)
    v_g = np.asarray(record["velocity"], float) + np.einsum("nij,nj->ni", R, np.cross(omega, r_g))
    carriers, of_task = _carriers(mission)
    task = np.asarray(record["task"], int)
    return Flight(
        t=np.asarray(record["time"], float), position=np.asarray(record["position"], float),
        reference_position=np.asarray(record["reference_position"], float), rotation=R,
        gripper=np.asarray(record["gripper"], float), gripper_velocity=v_g,
        target_velocity=np.array([carriers[of_task[k]].velocity for k in task]),
        euler=euler_zyx(R), closure=np.asarray(record["closure"], float),
        intervals=[(p.grasp_start_time, p.grasp_end_time, "release" if t.action == "release" else "grasp")
                   for p, t in zip(mission.plans, mission.tasks)],
        carriers=carriers, arm_length=float(vehicle.arm_length), ground=float(ground))


def _decorate_time_plot(ax, f: Flight, ylabel: str) -> None:
    for start, end, _ in f.intervals:
        ax.axvline(start, **INTERVAL_STYLE)
        ax.axvline(end, **INTERVAL_STYLE)
    twin = ax.twinx()
    twin.plot(f.t, f.closure, label="gripper closure", **CLOSURE_STYLE)
    twin.set_ylim(-0.05, 1.05)
    twin.set_yticks([0.0, 1.0], ["open", "closed"])
    twin.tick_params(axis="y", colors="magenta", labelsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.set_xlim(f.t[0], f.t[-1])
    ax.grid(True, alpha=0.3)


def _carrier_lines(ax, f: Flight, values: Callable[[Carrier], np.ndarray]) -> None:
    # Components keep their axis colour; the dash pattern tells the carriers apart, so the
    # legend gets one black entry per carrier rather than three.
    for i, c in enumerate(f.carriers):
        y = values(c)
        dashes = CARRIER_DASHES[i % len(CARRIER_DASHES)]
        for j in range(3):
            ax.plot(f.t, y[:, j], color=AXIS_COLORS[j], dashes=dashes, linewidth=1.0)
        ax.plot([], [], color="k", dashes=dashes, linewidth=1.0, label=f"{c.label} (dashed)")


def _ground_line(ax, f: Flight) -> None:
    ax.axhline(f.ground, label="ground (z)", **GROUND_STYLE)


def draw_gripper_position(ax, f: Flight) -> None:
    """(a) O_G (solid) and the targets (dashed), x, y, z against time."""
    for j in range(3):
        ax.plot(f.t, f.gripper[:, j], color=AXIS_COLORS[j], linewidth=1.5, label=f"O_G {'xyz'[j]}")
    _carrier_lines(ax, f, lambda c: c.at(f.t))
    _ground_line(ax, f)
    ax.set_title("gripper O_G and target position")
    ax.legend(fontsize=LEGEND_SIZE, ncol=2, loc="best")
    _decorate_time_plot(ax, f, "position [m]")


def draw_robot_position(ax, f: Flight) -> None:
    """(b) O_B, true (solid) and commanded (dotted)."""
    for j in range(3):
        ax.plot(f.t, f.position[:, j], color=AXIS_COLORS[j], linewidth=1.5, label=f"{'xyz'[j]}")
        ax.plot(f.t, f.reference_position[:, j], color=AXIS_COLORS[j], linestyle=":", linewidth=1.0,
                label=f"{'xyz'[j]} commanded")
    _ground_line(ax, f)
    ax.set_title("robot position")
    ax.legend(fontsize=LEGEND_SIZE, ncol=2, loc="best")
    _decorate_time_plot(ax, f, "position [m]")


def draw_gripper_velocity(ax, f: Flight) -> None:
    """(c) velocity of O_G (solid) and of the current task's target (dashed)."""
    for j in range(3):
        ax.plot(f.t, f.gripper_velocity[:, j], color=AXIS_COLORS[j], linewidth=1.5, label=f"O_G v{'xyz'[j]}")
        ax.plot(f.t, f.target_velocity[:, j], color=AXIS_COLORS[j], linestyle="--", linewidth=1.0,
                label=f"target v{'xyz'[j]}")
    ax.set_title("gripper O_G and target velocity")
    ax.legend(fontsize=LEGEND_SIZE, ncol=2, loc="best")
    _decorate_time_plot(ax, f, "velocity [m/s]")


def draw_orientation(ax, f: Flight) -> None:
    """(d) roll, pitch and yaw (Z-Y-X Euler angles, yaw unwrapped)."""
    for j, name in enumerate(("roll", "pitch", "yaw")):
        ax.plot(f.t, f.euler[:, j], color=AXIS_COLORS[j], linewidth=1.5, label=name)
    ax.set_title("robot orientation")
    ax.legend(fontsize=LEGEND_SIZE, loc="best")
    _decorate_time_plot(ax, f, "angle [rad]")


def _strobe_rows(f: Flight) -> np.ndarray:
    marks = np.arange(f.t[0], f.t[-1] + 1e-9, STROBE_PERIOD)
    return np.unique(np.clip(np.searchsorted(f.t, marks), 0, len(f.t) - 1))


def _draw_view(ax, f: Flight, axes: Tuple[int, int], title: str) -> None:
    h, v = axes
    ax.plot(f.position[:, h], f.position[:, v], color="0.6", linewidth=0.8, label="O_B path")
    ax.plot(f.gripper[:, h], f.gripper[:, v], color="tab:orange", linewidth=1.2, label="O_G path")
    for i, c in enumerate(f.carriers):
        p = c.at(f.t)
        ax.plot(p[:, h], p[:, v], color="k", dashes=CARRIER_DASHES[i % len(CARRIER_DASHES)], linewidth=1.0,
                label=c.label)
    in_grasp = np.zeros(len(f.t), bool)
    for start, end, _ in f.intervals:
        in_grasp |= (f.t >= start) & (f.t <= end)
    for action in ("grasp", "release"):  # where O_G meets its target when each closure starts
        rows = [int(np.searchsorted(f.t, start)) for start, _, a in f.intervals if a == action]
        rows = [min(i, len(f.t) - 1) for i in rows]
        if rows:
            ax.plot(f.gripper[rows, h], f.gripper[rows, v], "o" if action == "grasp" else "s", color="tab:red",
                    markersize=5, fillstyle="none", label=f"{action} start", zorder=5)
    for i in _strobe_rows(f):
        R, p = f.rotation[i], f.position[i]
        color, width = (GRASP_VEHICLE_COLOR, 2.2) if in_grasp[i] else (VEHICLE_COLOR, 1.2)
        for axis in (0, 1):  # the two rotor arms: rotors 1-3 along x_B, 2-4 along y_B
            ends = np.stack([p + f.arm_length * R[:, axis], p - f.arm_length * R[:, axis]])
            ax.plot(ends[:, h], ends[:, v], color=color, linewidth=width)
        ax.plot([p[h], f.gripper[i, h]], [p[v], f.gripper[i, v]], color="magenta", linewidth=1.0)
    if v == 2:  # a side view: the ground plane as a hatched band below z = ground
        ax.axhline(f.ground, label="ground", **GROUND_STYLE)
        ax.axhspan(f.ground - 0.3, f.ground, facecolor="none", edgecolor="saddlebrown", hatch="//", linewidth=0.0)
    ax.plot([], [], color=VEHICLE_COLOR, linewidth=1.2, label=f"vehicle every {STROBE_PERIOD:g} s")
    ax.plot([], [], color=GRASP_VEHICLE_COLOR, linewidth=2.2, label="vehicle during a grasp/release")
    ax.plot([], [], color="magenta", linewidth=1.0, label="gripper arm")
    fit_equal_view(ax, np.vstack([f.position, f.gripper]), h, v)
    ax.set_xlabel(f"{'xyz'[h]} [m]")
    ax.set_ylabel(f"{'xyz'[v]} [m]")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=LEGEND_SIZE, loc="best")
    ax.grid(True, alpha=0.3)


def fit_equal_view(ax, points: np.ndarray, h: int, v: int) -> None:
    """Equal scales on axes h, v spanning `points` (N x 3: the vehicle and its gripper, not a
    carrier's whole path) with a margin, neither axis narrower than a third of the other, so
    that a straight flight does not shrink the view to a sliver."""
    lo, hi = points.min(axis=0) - VIEW_MARGIN, points.max(axis=0) + VIEW_MARGIN
    span = max(hi[h] - lo[h], hi[v] - lo[v]) / 3.0
    for axis in (h, v):
        grow = max(span - (hi[axis] - lo[axis]), 0.0) / 2.0
        lo[axis], hi[axis] = lo[axis] - grow, hi[axis] + grow
    ax.set_xlim(lo[h], hi[h])
    ax.set_ylim(lo[v], hi[v])
    ax.set_aspect("equal", adjustable="box")


def side_axis(f: Flight) -> int:
    """The horizontal axis (0 = x, 1 = y) along which the vehicle travels most: the side view's abscissa."""
    extent = np.ptp(f.position[:, :2], axis=0)
    return int(np.argmax(extent))


def draw_side_view(ax, f: Flight) -> None:
    """(e) stroboscopic side view: the travel direction (x or y) against z."""
    _draw_view(ax, f, (side_axis(f), 2), "side view")


def draw_top_view(ax, f: Flight) -> None:
    """(f) stroboscopic top view, x against y."""
    _draw_view(ax, f, (0, 1), "top view")


#: File name and drawing function of every figure, in the paper's order (a)-(f).
PANELS: Tuple[Tuple[str, Callable], ...] = (
    ("gripper_position", draw_gripper_position),
    ("robot_position", draw_robot_position),
    ("gripper_velocity", draw_gripper_velocity),
    ("orientation", draw_orientation),
    ("side_view", draw_side_view),
    ("top_view", draw_top_view),
)


def write_figures(outdir: "str | Path", flight: Flight) -> List[Path]:
    """One PNG per panel (``fig_<panel>.png``) and ``fig_overview.png`` with all six; the paths."""
    import matplotlib

    matplotlib.use("Agg")  # files only: no display needed (and none on a server)
    import matplotlib.pyplot as plt

    outdir = Path(outdir)
    written: List[Path] = []
    for name, draw in PANELS:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        draw(ax, flight)
        fig.tight_layout()
        written.append(outdir / f"fig_{name}.png")
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)
    fig, axes = plt.subplots(3, 2, figsize=(13, 13))
    for ax, (_, draw) in zip(axes.flat, PANELS):
        draw(ax, flight)
    fig.tight_layout()
    written.append(outdir / "fig_overview.png")
    fig.savefig(written[-1], dpi=90)
    plt.close(fig)
    return written


__all__ = ["Flight", "Carrier", "flight_from_record", "write_figures", "euler_zyx", "rotation_matrices",
           "STROBE_PERIOD", "PANELS"]
