"""The figure of a plan alone (``aerograsp plan --figure``): ``fig_plan.png`` (matplotlib, Agg).

Four panels: a side view and a top view of the body O_B and the gripper point O_G with the
target where its motion is known, the position against time, and the four rotor speeds
against their bounds (and against the narrower band a rotor-speed margin leaves). Grasp
(and release) intervals are shaded on the time plots and drawn thick on the views.
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np

from .. import _core
from . import fit_equal_view
from ..scenario import Scenario

AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")
ROTOR_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple")
GRASP_COLOR = "tab:red"
FONT_SIZE = 9
#: m between two rows: farther, the target of the next task (not the same target moving).
TARGET_JUMP = 0.2


def _grasp_intervals(t: np.ndarray, phase: np.ndarray) -> List[Tuple[int, int]]:
    """(first, last) row indices of every run of grasp-phase rows."""
    grasp = int(_core.Phase.grasp.value)
    in_grasp = np.asarray(phase) == grasp
    edges = np.flatnonzero(np.diff(np.concatenate([[0], in_grasp.astype(int), [0]])))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def _view(ax, s: Dict[str, np.ndarray], h: int, v: int, title: str, legend: bool) -> None:
    body, gripper = s["flat"][:, 0:3], s["gripper"]
    ax.plot(body[:, h], body[:, v], color="0.45", linewidth=1.2, label="O_B (body)")
    ax.plot(gripper[:, h], gripper[:, v], color="tab:orange", linewidth=1.2, label="O_G (gripper)")
    known = np.asarray(s["target_known"], bool)
    target = np.where(known[:, None], s["target"], np.nan)
    # A mission's next task has another target: break the line there rather than join them.
    jumps = np.flatnonzero(np.linalg.norm(np.diff(s["target"], axis=0), axis=1) > TARGET_JUMP) + 1
    target[jumps] = np.nan
    for k, (a, b) in enumerate(_grasp_intervals(s["time"], s["phase"])):
        ax.plot(gripper[a:b + 1, h], gripper[a:b + 1, v], color=GRASP_COLOR, linewidth=4.0, alpha=0.6,
                label="O_G during the grasp" if k == 0 else None)
        ax.plot(gripper[a, h], gripper[a, v], "o", color=GRASP_COLOR, fillstyle="none", markersize=9,
                label="grasp starts" if k == 0 else None)
    ax.plot(target[:, h], target[:, v], color="k", linestyle="--", linewidth=1.3, zorder=4,
            label="target O_T (where known)")
    ax.plot(body[0, h], body[0, v], "^", color="0.2", markersize=7, label="start")
    ax.plot(body[-1, h], body[-1, v], "s", color="0.2", markersize=7, label="goal")
    # The views span the vehicle and its gripper, not the target's whole (possibly long) path.
    fit_equal_view(ax, np.vstack([body, gripper]), h, v)
    ax.set_xlabel(f"{'xyz'[h]} [m]")
    ax.set_ylabel(f"{'xyz'[v]} [m]")
    ax.set_title(title, fontsize=FONT_SIZE + 1)
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(fontsize=FONT_SIZE - 1, loc="best", framealpha=0.9)


def _shade_grasps(ax, s: Dict[str, np.ndarray]) -> None:
    t = s["time"]
    for k, (a, b) in enumerate(_grasp_intervals(t, s["phase"])):
        ax.axvspan(t[a], t[b], color=GRASP_COLOR, alpha=0.15, label="grasp (or release)" if k == 0 else None)


def _positions(ax, s: Dict[str, np.ndarray]) -> None:
    t = s["time"]
    for j in range(3):
        ax.plot(t, s["flat"][:, j], color=AXIS_COLORS[j], linewidth=1.4, label=f"O_B {'xyz'[j]}")
        ax.plot(t, s["gripper"][:, j], color=AXIS_COLORS[j], linewidth=1.0, linestyle=":", label=f"O_G {'xyz'[j]}")
    _shade_grasps(ax, s)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position [m]")
    ax.set_title("body and gripper position", fontsize=FONT_SIZE + 1)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=FONT_SIZE - 1, ncol=2, loc="best")


def _rotor_speeds(ax, s: Dict[str, np.ndarray], scenario: Scenario) -> None:
    t = s["time"]
    w_min, w_max = scenario.vehicle["rotor_speed_min"], scenario.vehicle["rotor_speed_max"]
    for i in range(4):
        ax.plot(t, s["rotor_speeds"][:, i], color=ROTOR_COLORS[i], linewidth=1.1, label=f"w{i + 1}")
    for bound in (w_min, w_max):
        ax.axhline(bound, color="k", linewidth=1.4)
    ax.text(t[0], w_max, " rotor_speed_max", va="bottom", fontsize=FONT_SIZE - 1)
    ax.text(t[0], w_min, " rotor_speed_min", va="bottom", fontsize=FONT_SIZE - 1)
    margin = scenario.planner.rotor_speed_margin
    if margin > 0.0:
        span = margin * (w_max - w_min)
        ax.axhspan(w_min, w_min + span, color="0.85", zorder=0)
        ax.axhspan(w_max - span, w_max, color="0.85", zorder=0, label=f"margin {margin:g} (kept free)")
    _shade_grasps(ax, s)
    ax.set_ylim(w_min - 0.25 * (w_max - w_min), w_max + 0.08 * (w_max - w_min))  # room for the legend
    ax.set_xlabel("t [s]")
    ax.set_ylabel("rotor speed [rad/s]")
    ax.set_title("rotor speeds against their bounds", fontsize=FONT_SIZE + 1)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=FONT_SIZE - 1, ncol=5, loc="lower center", framealpha=0.9)


def side_axis(samples: Dict[str, np.ndarray]) -> int:
    """The horizontal axis (0 = x, 1 = y) along which the body travels most."""
    return int(np.argmax(np.ptp(samples["flat"][:, 0:2], axis=0)))


def write_plan_figure(path: "str | Path", samples: Dict[str, np.ndarray], scenario: Scenario, title: str) -> Path:
    """Draw the plan's samples (:func:`aerograsp.planning.sample` or
    :func:`aerograsp.mission.sample_mission`) into ``path``; returns it."""
    import matplotlib

    matplotlib.use("Agg")  # files only: no display needed (and none on a server)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    _view(axes[0, 0], samples, side_axis(samples), 2, "side view", legend=True)
    _view(axes[0, 1], samples, 0, 1, "top view", legend=False)
    _positions(axes[1, 0], samples)
    _rotor_speeds(axes[1, 1], samples, scenario)
    fig.suptitle(title, fontsize=FONT_SIZE + 3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


__all__ = ["write_plan_figure", "side_axis"]
