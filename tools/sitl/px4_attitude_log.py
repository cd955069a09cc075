#!/usr/bin/env python3
"""What PX4's own log says about a `fly --control attitude` flight on SIH (docs/flying-px4.md, section 12).

    python3 tools/sitl/px4_attitude_log.py PX4_RUN_DIR [PX4_RUN_DIR ...]     # needs pyulog (PyPI)

For the newest ``.ulg`` under each PX4_RUN_DIR/log (a PX4 started with ``start.sh -d
PX4_RUN_DIR``), over the stretch where OFFBOARD flew attitude targets (vehicle_control_mode:
offboard on, position control off), it prints

* the attitude lag: the shift of the thrust axis (vehicle_attitude) against the one sent
  (vehicle_attitude_setpoint) that brings them closest, and their RMS angle unshifted and shifted;
* the thrust mapping: the motors' total thrust (actuator_motors summed, times SIH_T_MAX) over
  the normalised thrust sent (its median ratio is the full thrust PX4 applies, N);
* SIH's physics against our model: the truth's acceleration (vehicle_local_position_groundtruth)
  minus (motor thrust along the true attitude - SIH_KDV v) / SIH_MASS - g, averaged over 0.3 s,
  RMS per axis (NED);
* EKF2's velocity against its own position's rate: over 1 s windows, (p(t + 1) - p(t) - the
  integral of v) / 1 s, RMS and largest per axis (NED).
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import List

import numpy as np

GRAVITY = 9.8084  # m/s^2, what SIH applies at its default latitude (docs/flying-px4.md)


def _axis_down(q: np.ndarray) -> np.ndarray:
    """Body z (FRD, down) in NED of quaternions (w, x, y, z) as rows."""
    w, x, y, z = q.T
    out = np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], 1)
    return out / np.linalg.norm(out, axis=1)[:, None]


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    kernel = np.ones(n) / n
    return np.stack([np.convolve(x[:, i], kernel, "same") for i in range(x.shape[1])], 1)


def analyse(run_dir: Path) -> str:
    from pyulog import ULog  # only this tool needs it

    ulg = sorted(run_dir.glob("log/*/*.ulg"))[-1]
    log = ULog(str(ulg))

    def data(name: str) -> dict:
        return log.get_dataset(name).data
    params = log.initial_parameters
    mass, t_max, kdv = params.get("SIH_MASS", 1.0), params.get("SIH_T_MAX", 5.0), params.get("SIH_KDV", 1.0)
    mode = data("vehicle_control_mode")
    on = (mode["flag_control_offboard_enabled"] == 1) & (mode["flag_control_position_enabled"] == 0)
    if not on.any():
        return f"{run_dir}: no attitude-target stretch in {ulg.name}"
    t0, t1 = mode["timestamp"][on].min() / 1e6 + 0.3, mode["timestamp"][on].max() / 1e6 - 0.1
    grid = np.arange(t0, t1, 0.01)

    def at(d: dict, cols) -> np.ndarray:
        return np.stack([np.interp(grid, d["timestamp"] / 1e6, d[c]) for c in cols], 1)
    sp, att = data("vehicle_attitude_setpoint"), data("vehicle_attitude")
    z_sent = _axis_down(np.stack([sp[f"q_d[{i}]"] for i in range(4)], 1))
    z_att = _axis_down(at(att, [f"q[{i}]" for i in range(4)]))
    lags = np.arange(0.0, 0.3, 0.01)
    angle = []
    for lag in lags:
        z = np.stack([np.interp(grid - lag, sp["timestamp"] / 1e6, z_sent[:, i]) for i in range(3)], 1)
        angle.append(np.degrees(np.sqrt(np.mean(np.arccos(np.clip((z * z_att).sum(1), -1, 1)) ** 2))))
    best = int(np.argmin(angle))
    lines = [f"{run_dir}: attitude-target stretch {t1 - t0:.1f} s",
             f"  attitude lag {lags[best]:.2f} s (thrust axes {angle[best]:.2f} deg RMS apart shifted, "
             f"{angle[0]:.2f} deg unshifted)"]
    motors = data("actuator_motors")
    thrust = t_max * sum(np.interp(grid, motors["timestamp"] / 1e6, motors[f"control[{i}]"]) for i in range(4))
    sent = np.interp(grid, sp["timestamp"] / 1e6, -sp["thrust_body[2]"])
    lines.append(f"  full thrust applied: {np.median(thrust / sent):.2f} N per unit of thrust sent "
                 f"(motors {thrust.mean():.2f} N on average)")
    truth = data("vehicle_local_position_groundtruth")
    v_true = at(truth, ("vx", "vy", "vz"))
    a_true = _moving_average(np.gradient(v_true, grid, axis=0), 20)
    z_true = _axis_down(at(data("vehicle_attitude_groundtruth"), [f"q[{i}]" for i in range(4)]))
    residual = _moving_average(a_true - ((-thrust[:, None] * z_true - kdv * v_true) / mass
                                         + np.array([0.0, 0.0, GRAVITY])), 30)[40:-40]
    lines.append(f"  SIH against the model (0.3 s averages): residual RMS N, E, D "
                 f"{np.sqrt((residual ** 2).mean(0)).round(3)} m/s^2")
    lp = data("vehicle_local_position")
    t = lp["timestamp"] / 1e6
    keep = (t > t0) & (t < t1)
    t, p = t[keep], np.stack([lp[c][keep] for c in "xyz"], 1)
    v = np.stack([lp["v" + c][keep] for c in "xyz"], 1)
    n = int(np.searchsorted(t, t[0] + 1.0))
    gap = np.array([(p[i + n] - p[i] - np.trapezoid(v[i:i + n + 1], t[i:i + n + 1], axis=0)) / (t[i + n] - t[i])
                    for i in range(len(t) - n)])
    lines.append(f"  EKF2 velocity against its position's rate (1 s windows): RMS N, E, D "
                 f"{np.sqrt((gap ** 2).mean(0)).round(3)}, largest {np.abs(gap).max(0).round(3)} m/s")
    return "\n".join(lines)


def main(argv: List[str]) -> int:
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    for run_dir in argv:
        print(analyse(Path(run_dir)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
