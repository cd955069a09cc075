#!/usr/bin/env python3
"""PX4's rate and attitude loops on SIH, and the gripper's velocity error over the closure, from PX4's own log.

    python3 tools/sitl/px4_rate_loop.py PLAN_DIR FLIGHT_DIR PX4_RUN_DIR [FLIGHT_DIR PX4_RUN_DIR ...]

For each flight (``aerograsp fly -o FLIGHT_DIR`` on a PX4 started with ``start.sh -d
PX4_RUN_DIR``; needs ``pyulog`` from PyPI) it reads the newest ``.ulg`` under PX4_RUN_DIR/log
and prints (docs/flying-px4.md, section 16):

* **the plant**: the truth's roll / pitch angular acceleration (vehicle_angular_velocity_groundtruth)
  fitted as ``b`` times vehicle_torque_setpoint passed through a first-order lag (the motors):
  ``b`` (rad/s^2 per unit of normalised torque) and the lag;
* **the rate loop**: the shift of the gyro (vehicle_angular_velocity) against the body-rate
  setpoint (vehicle_rates_setpoint) that brings them closest, over the plan;
* **the wobble**: the true roll / pitch rate minus its own 0.5 s moving mean, RMS, and the
  frequency where its spectrum peaks;
* **the attitude loop**: the thrust axis' lag behind vehicle_attitude_setpoint, and how much
  both move about their own 0.5 s means (deg);
* **the gripper's velocity error** over the closure window ``|v + R (omega x r_G) - v_T|``,
  split into the centre's velocity error ``v - v_plan`` (W x, y, z, RMS) and the rotation's part
  ``R (omega x r_G) - R_plan (omega_plan x r_G)`` (RMS), by the estimate and by the truth.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from px4_attitude_log import _axis_down  # noqa: E402  (tools/sitl/ is not a package)
from px4_closure_parts import FLU_TO_FRD, W_TO_NED, columns, log_offset, plan_at, quaternion_to_r  # noqa: E402

STEP = 0.004  # s, PX4's control rate on SIH (250 Hz)
MEAN_WINDOW = 0.5  # s: what moves faster than this is the wobble


def _moving_mean(x: np.ndarray, seconds: float) -> np.ndarray:
    n = max(int(round(seconds / STEP)), 1)
    return np.convolve(x, np.ones(n) / n, "same")


def _first_order(u: np.ndarray, tau: float) -> np.ndarray:
    if tau <= 0.0:
        return u
    a = STEP / (tau + STEP)
    y = np.empty_like(u)
    y[0] = u[0]
    for i in range(1, len(u)):
        y[i] = y[i - 1] + a * (u[i] - y[i - 1])
    return y


def plant_fit(grid: np.ndarray, truth_rates: dict, torque: dict, axis: int) -> Tuple[float, float, float]:
    """(b, motor lag s, residual share) of dw/dt = b lag(u) on one body axis."""
    w = np.interp(grid, truth_rates["timestamp"] / 1e6, truth_rates[f"xyz[{axis}]"])
    w_dot = np.gradient(_moving_mean(w, 5 * STEP), STEP)
    # the same smoothing on both sides: the torque's noise (the rate loop's D term) is then not
    # an error in the fitted variable
    u = _moving_mean(np.interp(grid, torque["timestamp"] / 1e6, torque[f"xyz[{axis}]"]), 5 * STEP)
    best = (np.inf, 0.0, 0.0)
    for tau in np.arange(0.0, 0.101, 0.01):
        y = _first_order(u, tau)
        b = float(np.dot(y, w_dot) / np.dot(y, y))
        residual = float(np.sqrt(np.mean((w_dot - b * y) ** 2)))
        best = min(best, (residual, b, tau))
    return best[1], best[2], best[0] / float(np.sqrt(np.mean(w_dot ** 2)))


def best_lag(grid: np.ndarray, follower: np.ndarray, leader_t: np.ndarray, leader: np.ndarray,
             lags: np.ndarray) -> Tuple[float, float, float]:
    """(lag s, RMS shifted, RMS unshifted) of ``follower`` (on grid, columns) against ``leader``."""
    def rms(lag: float) -> float:
        shifted = np.stack([np.interp(grid - lag, leader_t, leader[:, k]) for k in range(leader.shape[1])], 1)
        return float(np.sqrt(np.mean((shifted - follower) ** 2)))
    costs = [rms(lag) for lag in lags]
    i = int(np.argmin(costs))
    return float(lags[i]), costs[i], rms(0.0)


def wobble(grid: np.ndarray, truth_rates: dict, axis: int) -> Tuple[float, float]:
    """(RMS rad/s, peak frequency Hz) of the true body rate minus its moving mean."""
    w = np.interp(grid, truth_rates["timestamp"] / 1e6, truth_rates[f"xyz[{axis}]"])
    x = w - _moving_mean(w, MEAN_WINDOW)
    f = np.fft.rfftfreq(len(x), STEP)
    power = np.abs(np.fft.rfft(x * np.hanning(len(x)))) ** 2
    band = (f > 0.5) & (f < 30.0)
    return float(x.std()), float(f[band][np.argmax(power[band])])


def gripper_velocity_parts(plan: Dict[str, np.ndarray], window: List[float], target_velocity: np.ndarray,
                           offset: float, position: dict, attitude: dict, rates: dict, key: str) -> np.ndarray:
    """Rows over the closure: |v_G - v_T|, centre velocity error (3), rotation's part (3)."""
    def stamp(d: dict) -> np.ndarray:
        return (d[key] if key in d else d["timestamp"]) / 1e6
    rows = []
    for tp in np.arange(window[0], window[1] + 1e-9, 0.01):
        tl = tp + offset
        v = W_TO_NED @ np.array([np.interp(tl, stamp(position), position[c]) for c in ("vx", "vy", "vz")])
        q = np.array([np.interp(tl, stamp(attitude), attitude[f"q[{k}]"]) for k in range(4)])
        r = W_TO_NED @ quaternion_to_r(q / np.linalg.norm(q)) @ FLU_TO_FRD
        omega = FLU_TO_FRD @ np.array([np.interp(tl, stamp(rates), rates[f"xyz[{k}]"]) for k in range(3)])
        p_ref = plan_at(plan, tp, ["x", "y", "z"])
        q_ref = plan_at(plan, tp, ["qw", "qx", "qy", "qz"])
        r_ref = quaternion_to_r(q_ref / np.linalg.norm(q_ref))
        r_g = r_ref.T @ (plan_at(plan, tp, ["gripper_x", "gripper_y", "gripper_z"]) - p_ref)
        rotation = r @ np.cross(omega, r_g)
        rotation_ref = r_ref @ np.cross(plan_at(plan, tp, ["p", "q", "r"]), r_g)
        rows.append([np.linalg.norm(v + rotation - target_velocity),
                     *(v - plan_at(plan, tp, ["vx", "vy", "vz"])), *(rotation - rotation_ref)])
    return np.array(rows)


def analyse(plan_dir: Path, flight: Path, run_dir: Path) -> str:
    from pyulog import ULog  # only this tool needs it

    plan = columns(plan_dir / "trajectory.csv")
    plan_json = json.loads((plan_dir / "plan.json").read_text())
    window = json.loads((flight / "flight.json").read_text())["grasp_window"]
    log = ULog(str(sorted(run_dir.glob("log/*/*.ulg"))[-1]))

    def data(name: str) -> dict:
        return log.get_dataset(name).data
    lp = data("vehicle_local_position")
    offset = log_offset(flight, lp["timestamp_sample"] / 1e6, (W_TO_NED @ np.vstack([lp["x"], lp["y"], lp["z"]])).T)
    grid = np.arange(plan["t"][0] + offset, plan["t"][-1] + offset, STEP)
    truth_rates, gyro = data("vehicle_angular_velocity_groundtruth"), data("vehicle_angular_velocity")
    lines = [f"{flight.name} (plan {plan['t'][-1]:.2f} s, log offset {offset:.2f} s)"]
    fits = [plant_fit(grid, truth_rates, data("vehicle_torque_setpoint"), k) for k in (0, 1)]
    lines.append("  plant: " + "; ".join(f"{n} b {b:.0f} rad/s^2 per unit, motor lag {tau * 1e3:.0f} ms "
                                         f"(residual {res:.0%})" for n, (b, tau, res) in zip(("roll", "pitch"), fits)))
    sp = data("vehicle_rates_setpoint")
    g_rates = np.stack([np.interp(grid, gyro["timestamp_sample"] / 1e6, gyro[f"xyz[{k}]"]) for k in (0, 1)], 1)
    lag, shifted, unshifted = best_lag(grid, g_rates, sp["timestamp"] / 1e6, np.stack([sp["roll"], sp["pitch"]], 1),
                                       np.arange(0.0, 0.2, STEP))
    lines.append(f"  rate loop: gyro {lag * 1e3:.0f} ms behind the rate setpoint (roll, pitch: {shifted:.3f} rad/s "
                 f"RMS apart shifted, {unshifted:.3f} unshifted)")
    wob = [wobble(grid, truth_rates, k) for k in (0, 1)]
    lines.append("  wobble (true rate minus its 0.5 s mean): " +
                 "; ".join(f"{n} {rms:.3f} rad/s RMS, peak {f:.1f} Hz" for n, (rms, f) in zip(("roll", "pitch"), wob)))
    att_sp, att = data("vehicle_attitude_setpoint"), data("vehicle_attitude")
    z_sp = _axis_down(np.stack([att_sp[f"q_d[{i}]"] for i in range(4)], 1))
    z = _axis_down(np.stack([np.interp(grid, att["timestamp"] / 1e6, att[f"q[{i}]"]) for i in range(4)], 1))
    lag, shifted, unshifted = best_lag(grid, z, att_sp["timestamp"] / 1e6, z_sp, np.arange(0.0, 0.3, 0.01))
    z_sp_grid = np.stack([np.interp(grid, att_sp["timestamp"] / 1e6, z_sp[:, k]) for k in (0, 1)], 1)

    def moves(x: np.ndarray) -> str:
        return "/".join(f"{np.degrees((x[:, k] - _moving_mean(x[:, k], MEAN_WINDOW)).std()):.2f}" for k in (0, 1))
    lines.append(f"  attitude loop: thrust axis {lag * 1e3:.0f} ms behind its setpoint; about their 0.5 s means "
                 f"the setpoint moves {moves(z_sp_grid)} deg, the vehicle {moves(z[:, :2])} deg (N/E)")
    target_velocity = np.asarray(plan_json["target"]["velocity"], dtype=float)
    for name, parts in (
            ("estimate", gripper_velocity_parts(plan, window, target_velocity, offset, lp, att,
                                                gyro, "timestamp_sample")),
            ("truth", gripper_velocity_parts(plan, window, target_velocity, offset,
                                             data("vehicle_local_position_groundtruth"),
                                             data("vehicle_attitude_groundtruth"), truth_rates, "timestamp"))):
        rms = np.sqrt(np.mean(parts ** 2, axis=0))
        lines.append(f"  gripper velocity error ({name}): max {parts[:, 0].max():.3f} RMS {rms[0]:.3f} m/s | centre "
                     f"{rms[1]:.3f} {rms[2]:.3f} {rms[3]:.3f} | rotation {rms[4]:.3f} {rms[5]:.3f} {rms[6]:.3f} m/s RMS (W x y z)")
    return "\n".join(lines)


def main(argv: List[str]) -> int:
    if len(argv) < 3 or len(argv) % 2 == 0:
        print(__doc__, file=sys.stderr)
        return 2
    for flight, run in zip(argv[1::2], argv[2::2]):
        print(analyse(Path(argv[0]), Path(flight), Path(run)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
