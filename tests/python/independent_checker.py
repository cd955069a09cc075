"""An independent checker of a plan's trajectory.csv and plan.json.

It recomputes attitude, body rates, inputs and rotor speeds from the CSV's flat outputs
with numpy alone — the attitude from CONVENTIONS.md's construction, the body rates and
angular acceleration by central differences of that construction along the flat
outputs' Taylor expansion, the rotor speeds by solving eq. (1) written out — and never
calls the planner or the flatness code under test.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np

E3 = np.array([0.0, 0.0, 1.0])


def attitude(acc: np.ndarray, yaw: np.ndarray, g: float) -> np.ndarray:
    """R = [x_B y_B z_B] for (N, 3) accelerations and (N,) yaws: z_B along a + g e3,
    y_C = (-sin psi, cos psi, 0), x_B = normalize(y_C x z_B), y_B = z_B x x_B."""
    z = acc + g * E3
    z = z / np.linalg.norm(z, axis=1, keepdims=True)
    y_c = np.stack([-np.sin(yaw), np.cos(yaw), np.zeros_like(yaw)], axis=1)
    x = np.cross(y_c, z)
    x = x / np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=2)


def vee(m: np.ndarray) -> np.ndarray:
    return 0.5 * np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]], axis=1)


@dataclass
class Recomputed:
    R: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray
    thrust: np.ndarray
    torque: np.ndarray
    rotor_speeds: np.ndarray


def recompute(csv: Dict[str, np.ndarray], vehicle: dict, h: float = 1e-4) -> Recomputed:
    """State and inputs from the CSV's flat outputs, independently of the library."""
    g, m = vehicle["gravity"], vehicle["mass"]
    J = np.asarray(vehicle["inertia"], dtype=float)
    acc = np.stack([csv["ax"], csv["ay"], csv["az"]], axis=1)
    jerk = np.stack([csv["jx"], csv["jy"], csv["jz"]], axis=1)
    snap = np.stack([csv["sx"], csv["sy"], csv["sz"]], axis=1)
    yaw, yaw_rate, yaw_acc = csv["yaw"], csv["yaw_rate"], csv["yaw_acc"]

    def at(dt: float) -> np.ndarray:  # R along the local Taylor expansion of the flat outputs
        return attitude(acc + jerk * dt + 0.5 * snap * dt * dt, yaw + yaw_rate * dt + 0.5 * yaw_acc * dt * dt, g)

    R, Rp, Rm = at(0.0), at(h), at(-h)
    Rt = np.transpose(R, (0, 2, 1))
    omega = vee(Rt @ (Rp - Rm) / (2 * h))
    omega_dot = vee(Rt @ (Rp - 2 * R + Rm) / (h * h))
    thrust = m * np.linalg.norm(acc + g * E3, axis=1)
    torque = omega_dot @ J.T + np.cross(omega, omega @ J.T)
    kf, km, l = vehicle["k_f"], vehicle["k_m"], vehicle["arm_length"]
    A = np.array([[kf, kf, kf, kf], [0, kf * l, 0, -kf * l], [-kf * l, 0, kf * l, 0], [km, -km, km, -km]])
    squared = np.linalg.solve(A, np.column_stack([thrust, torque]).T).T
    return Recomputed(R, omega, omega_dot, thrust, torque, np.sign(squared) * np.sqrt(np.abs(squared)))


def quaternion_to_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1),
    ], axis=1)


def gripper_offset(gripper: dict) -> np.ndarray:
    a, b, rho = gripper["alpha"], gripper["beta"], gripper["rho"]
    return rho * np.array([math.sin(b) * math.cos(a), math.sin(b) * math.sin(a), math.cos(b)])


@dataclass
class CheckReport:
    failures: List[str] = field(default_factory=list)
    numbers: Dict[str, float] = field(default_factory=dict)

    def require(self, ok: bool, message: str) -> None:
        if not ok:
            self.failures.append(message)


def _vec(csv: Dict[str, np.ndarray], names: str, i) -> np.ndarray:
    return np.array([csv[n][i] for n in names.split()])


def _wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


def check_task(csv: Dict[str, np.ndarray], entry: dict, vehicle: dict, gripper: dict, start: dict, goal: dict,
               target: dict, action: str = "grasp", report: "CheckReport | None" = None) -> CheckReport:
    """The properties of one plan (one task of a mission): ``csv`` holds its rows from its
    start to its end, ``entry`` its plan.json fields (t_grasp, grasp_duration, transfers,
    total_time, candidates), ``start`` and ``goal`` its boundary states (``start.time`` its
    start time), ``target`` its target block; ``action`` grasp closes, release opens."""
    r = CheckReport() if report is None else report
    t, phase = csv["t"], csv["phase"]
    x = recompute(csv, vehicle)
    tol_boundary = 1e-6

    # Boundary states.
    for row, name, state in ((0, "start", start), (-1, "goal", goal)):
        for key, cols in (("position", "x y z"), ("velocity", "vx vy vz"), ("acceleration", "ax ay az"),
                          ("jerk", "jx jy jz")):
            want = np.asarray(state.get(key, [0.0, 0.0, 0.0]), dtype=float)
            err = float(np.max(np.abs(_vec(csv, cols, row) - want)))
            r.require(err <= tol_boundary, f"{name} {key} off by {err:.3g}")
        r.require(abs(_wrap(csv["yaw"][row] - state["yaw"])) <= tol_boundary, f"{name} yaw off")
        r.require(abs(csv["yaw_rate"][row] - state.get("yaw_rate", 0.0)) <= tol_boundary, f"{name} yaw_rate off")
    r.require(abs(t[0] - start.get("time", 0.0)) <= 1e-9, "first row is not the start time")

    # Phases in order, grasp long enough.
    order = {"transfer_in": 0, "grasp": 1, "transfer_out": 2}
    codes = np.array([order[p] for p in phase])
    r.require(bool(np.all(np.diff(codes) >= 0)), "phases out of order")
    grasp = phase == "grasp"
    t_g = float(t[grasp][0])
    t_g_end = float(t[codes == 2][0])
    r.numbers["grasp_duration"] = t_g_end - t_g
    r.require(t_g_end - t_g >= gripper["grasp_time_min"] - 1e-9, "grasp phase shorter than T_g^min")

    # Grasp constraint (eq. 5-6) over the grasp phase, from the recomputed attitude.
    p_t, v_t = np.asarray(target["position"], float), np.asarray(target["velocity"], float)
    ref = t_g if target.get("timing", "free") == "free" else target.get("time", 0.0)
    rg = gripper_offset(gripper)
    pos = np.stack([csv["x"], csv["y"], csv["z"]], axis=1)
    vel = np.stack([csv["vx"], csv["vy"], csv["vz"]], axis=1)
    idx = np.where(grasp)[0]
    idx = np.append(idx, idx[-1] + 1)  # the end of the grasp belongs to the next row
    o_g = pos[idx] + np.einsum("nij,j->ni", x.R[idx], rg)
    v_g = vel[idx] + np.einsum("nij,nj->ni", x.R[idx], np.cross(x.omega[idx], rg))
    o_t = p_t + np.outer(t[idx] - ref, v_t)
    r.numbers["grasp_position_error"] = float(np.max(np.linalg.norm(o_g - o_t, axis=1)))
    r.numbers["grasp_velocity_error"] = float(np.max(np.linalg.norm(v_g - v_t, axis=1)))
    r.require(r.numbers["grasp_position_error"] <= 1e-4, f"grasp position error {r.numbers['grasp_position_error']:.3g} m")
    r.require(r.numbers["grasp_velocity_error"] <= 1e-4, f"grasp velocity error {r.numbers['grasp_velocity_error']:.3g} m/s")
    if target.get("timing") == "fixed":
        lo, hi = target.get("window", [-math.inf, math.inf])
        lo = -math.inf if lo is None else lo
        hi = math.inf if hi is None else hi
        r.require(t_g >= lo - 1e-9 and t_g_end <= hi + 1e-9, "grasp outside the target window")

    # Rotor speeds within bounds (0.5 % excess allowed).
    w = x.rotor_speeds
    wmin, wmax = vehicle["rotor_speed_min"], vehicle["rotor_speed_max"]
    r.numbers["rotor_min"], r.numbers["rotor_max"] = float(w.min()), float(w.max())
    r.require(w.max() <= wmax * 1.005, f"rotor speed {w.max():.1f} > w_max {wmax}")
    r.require(w.min() >= wmin * 0.995, f"rotor speed {w.min():.1f} < w_min {wmin}")

    # The CSV's own columns agree with the recomputation (one source of truth).
    R_csv = quaternion_to_matrix(np.stack([csv["qw"], csv["qx"], csv["qy"], csv["qz"]], axis=1))
    r.require(float(np.max(np.abs(R_csv - x.R))) <= 1e-9, "quaternion columns disagree with the flat outputs")
    omega_csv = np.stack([csv["p"], csv["q"], csv["r"]], axis=1)
    r.require(float(np.max(np.abs(omega_csv - x.omega))) <= 1e-5, "body-rate columns disagree")
    r.require(float(np.max(np.abs(csv["thrust"] - x.thrust))) <= 1e-9 * max(1.0, x.thrust.max()), "thrust column disagrees")
    w_csv = np.stack([csv["w1"], csv["w2"], csv["w3"], csv["w4"]], axis=1)
    r.require(float(np.max(np.abs(w_csv - w) / wmax)) <= 1e-4, "rotor-speed columns disagree")
    o_g_all = pos + np.einsum("nij,j->ni", x.R, rg)
    g_csv = np.stack([csv["gripper_x"], csv["gripper_y"], csv["gripper_z"]], axis=1)
    r.require(float(np.max(np.abs(g_csv - o_g_all))) <= 1e-9, "gripper columns disagree")
    known = ~np.isnan(csv["target_x"])
    r.require(bool(np.all(known[grasp])), "target columns empty during the grasp")
    closure = csv["gripper_closure"]
    # A grasp closes (0 -> 1), a release opens (1 -> 0), each monotonically.
    steps = np.diff(closure) if action == "grasp" else -np.diff(closure)
    r.require(bool(np.all((closure >= 0) & (closure <= 1)) and np.all(steps >= -1e-12)),
              "gripper closure not monotone in [0, 1]")

    # plan.json agrees with the CSV.
    r.require(abs(entry["total_time"] - (t[-1] - t[0])) <= 1e-9, "plan.json total_time != CSV duration")
    r.require(abs(entry["t_grasp"] - t_g) <= 1e-9, "plan.json t_grasp != first grasp row")
    r.require(abs(entry["grasp_duration"] - (t_g_end - t_g)) <= 1e-9, "plan.json grasp_duration != CSV")
    r.require(abs(entry["transfer_in_time"] - (t_g - t[0])) <= 1e-9, "plan.json transfer_in_time != CSV")
    r.require(abs(entry["transfer_out_time"] - (t[-1] - t_g_end)) <= 1e-9, "plan.json transfer_out_time != CSV")
    best = min(c["total_time"] for c in entry["candidates"] if c["status"] == "ok")
    r.require(abs(best - entry["total_time"]) <= 1e-9, "plan.json is not the best candidate")
    return r


def check_rotor_range(csv: Dict[str, np.ndarray], plan: dict, r: CheckReport) -> None:
    """plan.json's rotor_speed_range is the CSV's."""
    w_csv = np.stack([csv["w1"], csv["w2"], csv["w3"], csv["w4"]], axis=1)
    r.require(abs(plan["rotor_speed_range"][0] - w_csv.min()) <= 1e-9 and abs(plan["rotor_speed_range"][1] - w_csv.max()) <= 1e-9,
              "plan.json rotor_speed_range != CSV")


def check_plan(csv: Dict[str, np.ndarray], plan: dict, scenario: dict) -> CheckReport:
    """Every property of the planner issue's checker; returns the failures (empty = pass)."""
    r = CheckReport()
    r.require(plan["status"] == "ok", "plan.json status is not ok")
    check_task(csv, plan, plan["vehicle"], plan["gripper"], scenario["start"], scenario["goal"], scenario["target"],
               report=r)
    check_rotor_range(csv, plan, r)
    check_envelope(csv, plan, scenario, r)
    return r


#: The documented default of limits.ground_clearance (m), restated here on purpose: the
#: checker must not ask the library which limits apply.
DEFAULT_GROUND_CLEARANCE = 0.2


def scenario_limits(scenario: dict) -> dict:
    """The limits a scenario asks for, from its own ``limits:`` block over the documented
    defaults (ground 0, clearance 0.2 m, everything else off), without the library."""
    block = scenario.get("limits", {}) or {}
    inf = math.inf
    lim = {"ground": 0.0, "ground_clearance": DEFAULT_GROUND_CLEARANCE, "geofence_min": [-inf] * 3,
           "geofence_max": [inf] * 3, "max_speed": inf, "max_tilt": inf, "max_horizontal_acceleration": inf,
           "max_vertical_acceleration_up": inf, "max_vertical_acceleration_down": inf, "max_body_rate": inf,
           "max_jerk": inf}
    for key in ("ground", "ground_clearance", "max_speed", "max_tilt", "max_horizontal_acceleration",
                "max_body_rate", "max_jerk"):
        if block.get(key) is not None:
            lim[key] = float(block[key])
    vertical = block.get("max_vertical_acceleration")
    if isinstance(vertical, dict):
        for side in ("up", "down"):
            if vertical.get(side) is not None:
                lim[f"max_vertical_acceleration_{side}"] = float(vertical[side])
    elif vertical is not None:
        lim["max_vertical_acceleration_up"] = lim["max_vertical_acceleration_down"] = float(vertical)
    fence = block.get("geofence") or {}
    for side, off in (("min", -inf), ("max", inf)):
        if fence.get(side) is not None:
            lim[f"geofence_{side}"] = [off if x is None else float(x) for x in fence[side]]
    approach = block.get("approach") or {}
    lim["approach_duration"] = float(approach.get("duration", 0.0))
    for key in ("max_acceleration", "max_jerk"):
        lim[f"approach_{key}"] = inf if approach.get(key) is None else float(approach[key])
    return lim


def approach_peaks(csv: Dict[str, np.ndarray], t_grasp: float, duration: float) -> Dict[str, float]:
    """|r''| and |r'''| of the CSV's transfer-in rows over [t_grasp - duration, t_grasp]."""
    rows = (csv["phase"] == "transfer_in") & (csv["t"] >= t_grasp - duration - 1e-9)
    acc = np.stack([csv["ax"], csv["ay"], csv["az"]], axis=1)[rows]
    jerk = np.stack([csv["jx"], csv["jy"], csv["jz"]], axis=1)[rows]
    return {"approach_max_acceleration": float(np.max(np.linalg.norm(acc, axis=1))),
            "approach_max_jerk": float(np.max(np.linalg.norm(jerk, axis=1)))}


def envelope_peaks(csv: Dict[str, np.ndarray], vehicle: dict, gripper: dict, limits: dict) -> Dict[str, float]:
    """The plan's peaks from the CSV's flat outputs (attitude and body rates recomputed)."""
    x = recompute(csv, vehicle)
    pos = np.stack([csv["x"], csv["y"], csv["z"]], axis=1)
    vel = np.stack([csv["vx"], csv["vy"], csv["vz"]], axis=1)
    acc = np.stack([csv["ax"], csv["ay"], csv["az"]], axis=1)
    jerk = np.stack([csv["jx"], csv["jy"], csv["jz"]], axis=1)
    o_g = pos + np.einsum("nij,j->ni", x.R, gripper_offset(gripper))
    outside_closure = csv["phase"] != "grasp"
    lo, hi = np.asarray(limits["geofence_min"]), np.asarray(limits["geofence_max"])
    margins = np.minimum(pos - lo, hi - pos)
    return {
        "min_body_height": float(np.min(pos[:, 2]) - limits["ground"]),
        "min_gripper_height": float(np.min(o_g[outside_closure, 2]) - limits["ground"]),
        "min_geofence_margin": float(np.min(margins)),
        "max_speed": float(np.max(np.linalg.norm(vel, axis=1))),
        "max_tilt": float(np.max(np.arccos(np.clip(x.R[:, 2, 2], -1.0, 1.0)))),
        "max_horizontal_acceleration": float(np.max(np.linalg.norm(acc[:, :2], axis=1))),
        "max_vertical_acceleration_up": float(np.max(acc[:, 2])),
        "max_vertical_acceleration_down": float(np.max(-acc[:, 2])),
        "max_body_rate": float(np.max(np.linalg.norm(x.omega, axis=1))),
        "max_jerk": float(np.max(np.linalg.norm(jerk, axis=1))),
    }


def check_envelope(csv: Dict[str, np.ndarray], plan: dict, scenario: dict, r: CheckReport) -> None:
    """Every limit holds on the CSV (0.5 % of a rate bound, 1 mm for positions), and
    plan.json's limits and peaks agree with the scenario and the CSV."""
    lim = scenario_limits(scenario)
    peaks = envelope_peaks(csv, plan["vehicle"], plan["gripper"], lim)
    r.numbers.update({f"envelope_{k}": v for k, v in peaks.items()})
    mm = 1e-3
    r.require(peaks["min_body_height"] >= lim["ground_clearance"] - mm,
              f"vehicle {peaks['min_body_height']:.4f} m above ground < clearance {lim['ground_clearance']}")
    r.require(peaks["min_gripper_height"] >= -mm, f"gripper {peaks['min_gripper_height']:.4f} m below the ground")
    if math.isfinite(peaks["min_geofence_margin"]):
        r.require(peaks["min_geofence_margin"] >= -mm, f"outside the geofence by {-peaks['min_geofence_margin']:.4f} m")
    for key in ("max_speed", "max_tilt", "max_horizontal_acceleration", "max_vertical_acceleration_up",
                "max_vertical_acceleration_down", "max_body_rate", "max_jerk"):
        if math.isfinite(lim[key]):
            r.require(peaks[key] <= 1.005 * lim[key], f"{key} {peaks[key]:.4g} > limit {lim[key]:.4g}")
    if lim["approach_duration"] > 0.0 and "t_grasp" in plan:  # the calm approach (single grasps)
        calm = approach_peaks(csv, plan["t_grasp"], lim["approach_duration"])
        r.numbers.update(calm)
        for key, value in calm.items():
            if math.isfinite(lim[key]):
                r.require(value <= 1.005 * lim[key], f"{key} {value:.4g} > limit {lim[key]:.4g}")
    # plan.json: the limits used are the scenario's, and its peaks bracket the CSV's
    # (exact extrema: never better than the samples, and close to them).
    doc = plan.get("limits", {})
    r.require(abs(doc.get("ground", math.nan) - lim["ground"]) <= 1e-12, "plan.json limits.ground != scenario")
    r.require(abs(doc.get("ground_clearance", math.nan) - lim["ground_clearance"]) <= 1e-12,
              "plan.json limits.ground_clearance != scenario")
    env = plan.get("envelope")
    r.require(isinstance(env, dict), "plan.json has no envelope")
    if not isinstance(env, dict):
        return
    for key in ("min_body_height", "min_gripper_height"):
        r.require(env[key] <= peaks[key] + 1e-9 and env[key] >= peaks[key] - 0.01, f"plan.json envelope {key} off")
    for key in ("max_speed", "max_tilt", "max_horizontal_acceleration", "max_jerk"):
        r.require(env[key] >= peaks[key] - 1e-6 * max(1.0, peaks[key]) and env[key] <= 1.01 * peaks[key] + 1e-6,
                  f"plan.json envelope {key} {env[key]:.6g} vs CSV {peaks[key]:.6g}")
