#!/usr/bin/env python3
"""Optimal-control reference for minimum-time transfers (a benchmark tool, issue 12).

The planner's transfers are flat trajectories (B-splines) certified against the rotor-speed
bounds. How far from the true minimum time are they? This tool answers with a direct
multiple-shooting solve of the full rigid-body model (eq. 2-3 of the paper):

    p' = v,  v' = -g e3 + (u1 / m) R e3,  R' = R [omega]x,  J omega' = tau - omega x J omega,

with the squared rotor speeds as piecewise-constant inputs, w_min^2 <= w_i^2 <= w_max^2, and
(u1, tau) from them by eq. (1). The attitude is a quaternion in the solve; T is free,
N intervals of T/N, RK4 with substeps; CasADi builds the NLP and IPOPT solves it. Both ends are
full rigid-body states (position, velocity, attitude, body rates), so the reference may jump
the thrust at the ends where the planner's splines must meet the acceleration and jerk too:
it is a lower bound of what any flat transfer can do, up to the discretization.

Every solution is checked by an independent re-integration: the solve's inputs are integrated
with SciPy's adaptive RK45 on a rotation-matrix state (not the solve's quaternion RK4), and the
end-state errors are reported; a solution whose re-integrated end misses the goal by more than
the check tolerances is reported as not verified and left out of the ratios.

The optional `bench` extra installs CasADi (IPOPT ships inside its wheel) and SciPy:
``pip install -e '.[bench]'`` or ``pip install casadi scipy``. Neither is a dependency of
the library or of its tests.

Commands::

    python3 tools/transfers/transfer_reference.py selfcheck            # closed-form vertical bang-bang case
    python3 tools/transfers/transfer_reference.py report --random 20   # paper (a)/(b) transfers + random pairs

``report`` prints, for each pair, the reference's minimum time and the planner's certified
transfer time for each configuration (--extra, the number of extra position control points;
0 is the paper's minimal spline), and the median and max ratio planner / reference. Reference
solutions are cached (--cache) by their boundary states, so re-running after a planner change
only re-runs the planner.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

try:
    import casadi as ca
    from scipy.integrate import solve_ivp
except ImportError as error:  # the bench extra is optional
    print(f"error: {error.name} is missing: pip install '.[bench]' (casadi, scipy)", file=sys.stderr)
    sys.exit(2)

import aerograsp as ag

REPO = Path(__file__).resolve().parents[2]


# ------------------------------------------------------------------------------------------
# The model, written out here from eq. (1)-(3) rather than taken from the library, so that the
# reference does not share code with what it measures.
@dataclass
class Model:
    mass: float
    inertia: np.ndarray  # 3 x 3, kg m^2
    arm: float
    k_f: float
    k_m: float
    w_min: float
    w_max: float
    g: float

    @staticmethod
    def of(vehicle: ag.VehicleParams) -> "Model":
        return Model(vehicle.mass, np.array(vehicle.inertia, dtype=float), vehicle.arm_length, vehicle.k_f,
                     vehicle.k_m, vehicle.rotor_speed_min, vehicle.rotor_speed_max, vehicle.gravity)

    def wrench(self, u):
        """(u1, tau) from the squared rotor speeds u (eq. 1); works on numbers and CasADi symbols."""
        u1 = self.k_f * (u[0] + u[1] + u[2] + u[3])
        tau = [self.k_f * self.arm * (u[1] - u[3]), self.k_f * self.arm * (u[2] - u[0]),
               self.k_m * (u[0] - u[1] + u[2] - u[3])]
        return u1, tau


@dataclass
class RigidState:
    position: np.ndarray
    velocity: np.ndarray
    attitude: np.ndarray  # R = W_R_B
    omega: np.ndarray     # body rates in B


def rigid_state(flat: ag.FlatState, vehicle: ag.VehicleParams) -> RigidState:
    full = ag.flat_to_full_state(flat, vehicle)
    return RigidState(np.array(full.position), np.array(full.velocity), np.array(full.attitude), np.array(full.omega))


def quaternion_from_matrix(R: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix (Shepperd's method)."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


def matrix_from_quaternion(q):
    """R of a (not necessarily unit) quaternion, divided by |q|^2; numbers or CasADi symbols."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    n = w * w + x * x + y * y + z * z
    rows = [[1 - 2 * (y * y + z * z) / n, 2 * (x * y - w * z) / n, 2 * (x * z + w * y) / n],
            [2 * (x * y + w * z) / n, 1 - 2 * (x * x + z * z) / n, 2 * (y * z - w * x) / n],
            [2 * (x * z - w * y) / n, 2 * (y * z + w * x) / n, 1 - 2 * (x * x + y * y) / n]]
    return rows


def state_vector(s: RigidState) -> np.ndarray:
    return np.concatenate([s.position, s.velocity, quaternion_from_matrix(s.attitude), s.omega])


# ------------------------------------------------------------------------------------------
# The optimal-control problem.
@dataclass
class Reference:
    duration: float        # s, the solve's minimum T
    verified: bool         # the re-integration meets the goal within the tolerances
    errors: Dict[str, float]
    status: str            # IPOPT's return status
    solve_time_s: float
    inputs: np.ndarray     # N x 4 rotor speeds, rad/s
    states: Optional[np.ndarray] = None  # (N+1) x 13 node states (p, v, q = (w, x, y, z), omega)


def _dynamics(model: Model):
    x = ca.SX.sym("x", 13)
    u = ca.SX.sym("u", 4)  # squared rotor speeds
    v, q, w = x[3:6], x[6:10], x[10:13]
    u1, tau = model.wrench(u)
    R = matrix_from_quaternion(q)
    acc = ca.vertcat(u1 / model.mass * R[0][2], u1 / model.mass * R[1][2], u1 / model.mass * R[2][2] - model.g)
    qdot = 0.5 * ca.vertcat(-q[1] * w[0] - q[2] * w[1] - q[3] * w[2], q[0] * w[0] + q[2] * w[2] - q[3] * w[1],
                            q[0] * w[1] + q[3] * w[0] - q[1] * w[2], q[0] * w[2] + q[1] * w[1] - q[2] * w[0])
    J = ca.DM(model.inertia)
    wdot = ca.solve(J, ca.vertcat(*tau) - ca.cross(w, ca.mtimes(J, w)))
    return ca.Function("f", [x, u], [ca.vertcat(v, acc, qdot, wdot)])


def _rk4_step(f, substeps: int):
    x = ca.SX.sym("x", 13)
    u = ca.SX.sym("u", 4)
    h = ca.SX.sym("h")
    y, dt = x, h / substeps
    for _ in range(substeps):
        k1 = f(y, u)
        k2 = f(y + 0.5 * dt * k1, u)
        k3 = f(y + 0.5 * dt * k2, u)
        k4 = f(y + dt * k3, u)
        y = y + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("step", [x, u, h], [y])


def solve_reference(model: Model, start: RigidState, goal: RigidState, guess_T: float,
                    guess_states: Optional[np.ndarray] = None, guess_inputs: Optional[np.ndarray] = None,
                    intervals: int = 80, substeps: int = 2, tilt_max: Optional[float] = None,
                    end_thrusts: Optional[Tuple[float, float]] = None) -> Reference:
    """Minimum-time transfer from `start` to `goal` (full states) by multiple shooting.

    guess_states: (N+1) x 13 node states, guess_inputs: N x 4 rotor speeds (rad/s), e.g. the
    planner's trajectory; without them the guess is a straight line at hover.
    tilt_max (rad): optional limit of the angle between z_B and e3 at every node.
    end_thrusts (N): optional thrusts u1 held on the first and the last interval (what a flat
    transfer, which meets the boundary accelerations, starts and ends with).
    """
    N = intervals
    f = _dynamics(model)
    step = _rk4_step(f, substeps)
    scale = model.w_max ** 2  # inputs in units of w_max^2
    opti = ca.Opti()
    X = opti.variable(13, N + 1)
    U = opti.variable(4, N)
    T = opti.variable()
    x0, xg = state_vector(start), state_vector(goal)
    if np.dot(x0[6:10], xg[6:10]) < 0:  # the goal quaternion of the shorter way round
        xg[6:10] = -xg[6:10]
    opti.subject_to(X[:, 0] == x0)
    for k in range(N):
        opti.subject_to(X[:, k + 1] == step(X[:, k], scale * U[:, k], T / N))
    end = X[:, N]
    opti.subject_to(end[0:6] == xg[0:6])
    opti.subject_to(end[10:13] == xg[10:13])
    # The relative rotation goal^-1 * end is the identity: its vector part vanishes.
    qg, qe = xg[6:10], end[6:10]
    opti.subject_to(ca.vertcat(qg[0] * qe[1] - qg[1] * qe[0] - qg[2] * qe[3] + qg[3] * qe[2],
                               qg[0] * qe[2] + qg[1] * qe[3] - qg[2] * qe[0] - qg[3] * qe[1],
                               qg[0] * qe[3] - qg[1] * qe[2] + qg[2] * qe[1] - qg[3] * qe[0]) == 0)
    opti.subject_to(opti.bounded((model.w_min / model.w_max) ** 2, ca.vec(U), 1.0))
    opti.subject_to(opti.bounded(0.02, T, 30.0))
    if end_thrusts is not None:
        opti.subject_to(model.k_f * scale * ca.sum1(U[:, 0]) == end_thrusts[0])
        opti.subject_to(model.k_f * scale * ca.sum1(U[:, N - 1]) == end_thrusts[1])
    if tilt_max is not None:
        for k in range(1, N):
            q = X[6:10, k]
            opti.subject_to(1 - 2 * (q[1] ** 2 + q[2] ** 2) >= math.cos(tilt_max) * ca.sumsqr(q))
    # A tiny smoothing term picks one input among the equally fast ones on singular arcs
    # (without it IPOPT wanders); 1e-6 relative to T moves the optimum by far less than 1e-3.
    smooth = ca.sumsqr(U[:, 1:] - U[:, :-1])
    opti.minimize(T + 1e-6 * guess_T * smooth)

    opti.set_initial(T, guess_T)
    if guess_states is None:
        s = np.linspace(0.0, 1.0, N + 1)
        guess_states = np.outer(1 - s, x0) + np.outer(s, xg)
    if guess_inputs is None:
        hover = model.mass * model.g / (4 * model.k_f)
        guess_inputs = np.full((N, 4), math.sqrt(hover))
    opti.set_initial(X, guess_states.T)
    low, high = model.w_min ** 2 / scale, 1.0
    opti.set_initial(U, np.clip(guess_inputs.T ** 2 / scale, low, high))
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "max_iter": 3000, "tol": 1e-8,
                                                  "acceptable_tol": 1e-7, "sb": "yes"})
    began = time.perf_counter()
    try:
        solution = opti.solve()
        status = "Solve_Succeeded"
    except RuntimeError:
        solution = opti.debug
        status = opti.stats().get("return_status", "failed")
    elapsed = time.perf_counter() - began
    T_opt = float(solution.value(T))
    inputs = np.sqrt(np.clip(np.array(solution.value(U)).reshape(4, N).T * scale, 0.0, None))
    errors = reintegrate(model, start, goal, T_opt, inputs)
    verified = status == "Solve_Succeeded" and errors["position_m"] < 1e-3 and errors["velocity_m_s"] < 1e-3 \
        and errors["attitude_rad"] < 1e-3 and errors["omega_rad_s"] < 1e-2 and errors["rotor_excess"] <= 1e-9
    states = np.array(solution.value(X)).reshape(13, N + 1).T
    return Reference(T_opt, verified, errors, status, elapsed, inputs, states)


# ------------------------------------------------------------------------------------------
# The independent check: adaptive RK45 on (p, v, R, omega), R as a matrix.
def reintegrate(model: Model, start: RigidState, goal: RigidState, T: float, inputs: np.ndarray) -> Dict[str, float]:
    J, J_inv = model.inertia, np.linalg.inv(model.inertia)
    N = len(inputs)
    h = T / N

    def rhs(_t, y, u):
        v, R, w = y[3:6], y[6:15].reshape(3, 3), y[15:18]
        u1, tau = model.wrench(u)
        acc = u1 / model.mass * R[:, 2] - np.array([0.0, 0.0, model.g])
        W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        wdot = J_inv @ (np.array(tau) - np.cross(w, J @ w))
        return np.concatenate([v, acc, (R @ W).ravel(), wdot])

    y = np.concatenate([start.position, start.velocity, start.attitude.ravel(), start.omega])
    for k in range(N):
        u = inputs[k] ** 2
        y = solve_ivp(rhs, (0.0, h), y, args=(u,), method="RK45", rtol=1e-10, atol=1e-12).y[:, -1]
    R_end = y[6:15].reshape(3, 3)
    U, _, Vt = np.linalg.svd(R_end)  # the nearest rotation, for the angle
    relative = goal.attitude.T @ (U @ Vt)
    angle = math.acos(max(-1.0, min(1.0, (np.trace(relative) - 1.0) / 2.0)))
    excess = max(0.0, float(np.max(inputs)) / model.w_max - 1.0, 1.0 - float(np.min(inputs)) / model.w_min)
    return {"position_m": float(np.linalg.norm(y[0:3] - goal.position)),
            "velocity_m_s": float(np.linalg.norm(y[3:6] - goal.velocity)),
            "attitude_rad": angle, "omega_rad_s": float(np.linalg.norm(y[15:18] - goal.omega)),
            "rotor_excess": excess}


# ------------------------------------------------------------------------------------------
# Guesses from a planner transfer, and the planner's times.
def guess_from_transfer(trajectory, vehicle: ag.VehicleParams, N: int) -> Tuple[np.ndarray, np.ndarray]:
    T = trajectory.duration
    states, inputs = [], []
    for k in range(N + 1):
        s = rigid_state(trajectory.evaluate(min(T, k * T / N)), vehicle)
        states.append(state_vector(s))
        if k > 0 and np.dot(states[-1][6:10], states[-2][6:10]) < 0:
            states[-1][6:10] *= -1.0  # a continuous quaternion path
    for k in range(N):
        inputs.append(ag.flat_to_rotor_speeds(trajectory.evaluate((k + 0.5) * T / N), vehicle))
    return np.array(states), np.array(inputs)


def planner_transfer(start: ag.FlatState, goal: ag.FlatState, vehicle: ag.VehicleParams, extra: "int | str"):
    """The planner's certified transfer and its solve time (s, CPU). `extra`: the number of
    extra position control points, prefixed "g" for the gradient shape search, "s" for
    Subplex or "b" for both, the shorter kept (e.g. "g4"; no prefix: the default search), and
    optionally followed by "y" and the number of extra yaw control points (e.g. "b2y2"; default 0)
    and by "k" for free knot placement (e.g. "b2k", "b2y2k"), then optionally "l" and a number of
    bounded levels, "j" and their bound on the angular acceleration's jump at the ends and "r"
    and their rotor-acceleration bound, both in rad/s^2 (e.g. "b2l1j8", "b2l1r4500"; without
    "l" they bound the whole transfer, e.g. "g3j8", "g3r4500"), in that order; a "c" anywhere
    after the prefix: snap-continuous ends (TransferOptions.snap_continuous_ends, e.g. "g4c")."""
    options = ag.PlannerOptions().transfer
    text = str(extra)
    searches = {"g": ag.TransferShapeSearch.gradient, "s": ag.TransferShapeSearch.subplex,
                "b": ag.TransferShapeSearch.both}
    if text[:1] in searches:
        options.shape_search = searches[text[0]]
        text = text[1:]
    if "c" in text:  # snap-continuous ends: the transfer meets the boundary snap and yaw_acc too
        options.snap_continuous_ends = True
        text = text.replace("c", "")
    text, _, rate = text.partition("r")  # "r<A>": TransferOptions.max_rotor_acceleration A rad/s^2
    if rate:
        options.max_rotor_acceleration = float(rate)
    text, _, jump = text.partition("j")  # "j<A>": TransferOptions.max_end_angular_acceleration_jump A rad/s^2
    if jump:
        options.max_end_angular_acceleration_jump = float(jump)
    text, _, bounded = text.partition("l")  # "l<N>": N bounded levels (bounded_extra_position_control_points)
    if bounded:
        options.bounded_extra_position_control_points = int(bounded)
    if text.endswith("k"):  # free knot placement (TransferOptions.free_knots)
        options.free_knots = True
        text = text[:-1]
    position, _, yaw = text.partition("y")
    options.extra_position_control_points = int(position)
    # A "y<N>" suffix: N extra yaw control points (e.g. "b2y2"); without it, the polish's.
    options.extra_yaw_control_points = int(yaw) if yaw else 0
    began = time.process_time()
    result = ag.plan_transfer(start, goal, vehicle, options)
    return result, time.process_time() - began


def closed_form_vertical(model: Model, height: float) -> float:
    """Minimum time of a vertical rest-to-rest move by `height` (m) with the thrust along e3:
    full thrust up, then minimum thrust (bang-bang); with a = u1/m - g on each arc."""
    up = 4 * model.k_f * model.w_max ** 2 / model.mass - model.g
    down = model.g - 4 * model.k_f * model.w_min ** 2 / model.mass
    if height < 0:
        up, down, height = down, up, -height
    t1 = math.sqrt(2.0 * height * down / (up * (up + down)))
    return t1 + up * t1 / down


# ------------------------------------------------------------------------------------------
@dataclass
class Pair:
    name: str
    start: ag.FlatState
    goal: ag.FlatState
    vehicle: ag.VehicleParams
    plan_duration: Optional[float] = None  # the plan's own transfer time, when from a plan


def _flat(p, v=(0, 0, 0), a=(0, 0, 0), j=(0, 0, 0), yaw=0.0, yaw_rate=0.0) -> ag.FlatState:
    return ag.FlatState(position=np.array(p, float), velocity=np.array(v, float), acceleration=np.array(a, float),
                        jerk=np.array(j, float), yaw=float(yaw), yaw_rate=float(yaw_rate))


def example_pairs() -> List[Pair]:
    """The transfers in and out of the default plans of the shipped paper examples."""
    from aerograsp.planning import plan, problem_from_scenario
    from aerograsp.scenario import load_scenario
    pairs = []
    for name in ("paper_a", "paper_b"):
        scenario = load_scenario(REPO / "examples" / f"{name}.yaml")
        problem, _ = problem_from_scenario(scenario)
        result = plan(scenario)
        if not result.feasible:
            raise SystemExit(f"error: {name} is infeasible: {result.reason}")
        maneuver = result.plan.maneuver()
        # The transfers' own boundary states, with the snap and yaw_acc of what they meet (the
        # problem's start and goal, the maneuver's ends), which they do not match themselves:
        # the end-jump bound (TransferOptions.max_end_angular_acceleration_jump) is measured
        # against those.
        ends = {"in": (problem.start, maneuver.start_flat_state()), "out": (maneuver.end_flat_state(), problem.goal)}
        for label, transfer in (("in", result.plan.transfer_in()), ("out", result.plan.transfer_out())):
            start, goal = transfer.start_state(), transfer.goal_state()
            for state, met in ((start, ends[label][0]), (goal, ends[label][1])):
                state.snap, state.yaw_acc = met.snap, met.yaw_acc
            pairs.append(Pair(f"{name}/{label}", start, goal, problem.vehicle, transfer.duration))
    return pairs


def random_pairs(count: int, seed: int) -> List[Pair]:
    """Seeded non-hovering pairs of the default vehicle: a few metres apart, up to 2 m/s,
    accelerations up to 3 m/s^2 and jerks up to 3 m/s^3 in random directions, any yaw."""
    rng = np.random.default_rng(seed)
    vehicle = ag.default_vehicle()

    def direction():
        d = rng.normal(size=3)
        return d / np.linalg.norm(d)

    def state(center):
        return _flat(center + rng.uniform(-1, 1, 3), rng.uniform(0, 2) * direction(), rng.uniform(0, 3) * direction(),
                     rng.uniform(0, 3) * direction(), rng.uniform(-math.pi, math.pi), rng.uniform(-1, 1))

    pairs = []
    while len(pairs) < count:
        start = state(np.zeros(3))
        goal = state(rng.uniform(-4, 4, 3))
        if ag.plan_transfer(start, goal, vehicle).feasible:
            pairs.append(Pair(f"random/{len(pairs)}", start, goal, vehicle))
    return pairs


def _key(pair: Pair, intervals: int, tilt_max: Optional[float]) -> str:
    values = []
    for s in (pair.start, pair.goal):
        values += list(s.position) + list(s.velocity) + list(s.acceleration) + list(s.jerk) + [s.yaw, s.yaw_rate]
    values += [pair.vehicle.mass, pair.vehicle.rotor_speed_min, pair.vehicle.rotor_speed_max, intervals,
               -1.0 if tilt_max is None else tilt_max]
    return hashlib.sha1(json.dumps([round(float(x), 9) for x in values]).encode()).hexdigest()[:16]


def reference_of(pair: Pair, intervals: int, tilt_max: Optional[float], cache: dict) -> dict:
    key = _key(pair, intervals, tilt_max)
    if key in cache:
        return cache[key]
    model = Model.of(pair.vehicle)
    best = None
    # Two local solves, the best verified one wins: from a straight line at hover (which
    # knows nothing of the planner) and from the planner's default transfer.
    result, _ = planner_transfer(pair.start, pair.goal, pair.vehicle, ag.PlannerOptions().polish_extra_control_points)
    guesses = [(None, None)]
    if result.feasible:
        guesses.append(guess_from_transfer(result.trajectory, pair.vehicle, intervals))
    guess_T = result.duration if result.feasible else 2.0
    for states, inputs in guesses:
        ref = solve_reference(model, rigid_state(pair.start, pair.vehicle), rigid_state(pair.goal, pair.vehicle),
                              guess_T, states, inputs, intervals, tilt_max=tilt_max)
        if ref.verified and (best is None or ref.duration < best.duration):
            best = ref
    entry = {"verified": best is not None}
    if best is not None:
        entry.update(duration=best.duration, errors=best.errors, solve_time_s=best.solve_time_s)
    cache[key] = entry
    return entry


def run_selfcheck(intervals: int) -> bool:
    vehicle = ag.default_vehicle()
    model = Model.of(vehicle)
    ok = True
    print("vertical rest-to-rest moves, default vehicle (closed form: full thrust, then minimum thrust)")
    print(f"{'height m':>9} {'closed form s':>14} {'reference s':>12} {'rel. diff':>10} {'planner s (x2)':>15} "
          f"{'planner/closed':>15}  re-integration errors (m, m/s, rad, rad/s)")
    for height in (1.0, 3.0, -2.0):
        start, goal = _flat((0, 0, 0)), _flat((0, 0, height))
        exact = closed_form_vertical(model, height)
        result, _ = planner_transfer(start, goal, vehicle, ag.PlannerOptions().polish_extra_control_points)
        # From a straight line at hover (no knowledge of the answer) and without a tilt
        # limit: the solve has to find the vertical bang-bang by itself.
        ref = solve_reference(model, rigid_state(start, vehicle), rigid_state(goal, vehicle), result.duration,
                              intervals=intervals)
        diff = ref.duration / exact - 1.0
        e = ref.errors
        print(f"{height:9.2f} {exact:14.5f} {ref.duration:12.5f} {diff:10.2e} {result.duration:15.4f} "
              f"{result.duration / exact:15.3f}  {e['position_m']:.1e} {e['velocity_m_s']:.1e} "
              f"{e['attitude_rad']:.1e} {e['omega_rad_s']:.1e}")
        # The switch falls inside one of N intervals: allow 0.5 % for the discretization.
        ok = ok and ref.verified and abs(diff) < 5e-3
    print("selfcheck", "passed" if ok else "FAILED")
    return ok


def run_report(args) -> int:
    cache_path = Path(args.cache)
    cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}
    tilt = None if args.tilt_max is None else args.tilt_max
    pairs = ([] if args.no_examples else example_pairs()) + random_pairs(args.random, args.seed)
    extras = args.extra.split(",")
    rows, ratios = [], {e: [] for e in extras}
    header = f"{'pair':<14} {'ref s':>8}" + "".join(f" {e + ' s':>8} {'ratio':>6} {'ms':>6}" for e in extras)
    if any(p.plan_duration for p in pairs):
        header += f" {'plan s':>7}"
    print(header)
    for pair in pairs:
        ref = reference_of(pair, args.intervals, tilt, cache)
        cache_path.parent.mkdir(parents=True, exist_ok=True)
        cache_path.write_text(json.dumps(cache, indent=1))
        line = f"{pair.name:<14} {ref['duration'] if ref['verified'] else float('nan'):8.4f}"
        row = {"pair": pair.name, "reference_s": ref.get("duration"), "verified": ref["verified"]}
        for e in extras:
            result, elapsed = planner_transfer(pair.start, pair.goal, pair.vehicle, e)
            ratio = result.duration / ref["duration"] if ref["verified"] and result.feasible else float("nan")
            if math.isfinite(ratio):
                ratios[e].append(ratio)
            line += f" {result.duration:8.4f} {ratio:6.3f} {1e3 * elapsed:6.1f}"
            row[f"extra_{e}_s"] = result.duration
        if pair.plan_duration:
            line += f" {pair.plan_duration:7.4f}"
            row["plan_s"] = pair.plan_duration
        rows.append(row)
        print(line, flush=True)
    print()
    for e in extras:
        r = ratios[e]
        if r:
            print(f"extra {e}: planner / reference over {len(r)} verified pairs: median {statistics.median(r):.3f}, "
                  f"max {max(r):.3f}, min {min(r):.3f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows, "intervals": args.intervals, "tilt_max_rad":
                                               args.tilt_max, "seed": args.seed}, indent=1))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    check = sub.add_parser("selfcheck", help="the closed-form vertical bang-bang case")
    check.add_argument("--intervals", type=int, default=80)
    report = sub.add_parser("report", help="planner transfer time / reference, examples and random pairs")
    report.add_argument("--random", type=int, default=20, help="seeded random pairs (default 20)")
    report.add_argument("--seed", type=int, default=12)
    report.add_argument("--intervals", type=int, default=80, help="multiple-shooting intervals (default 80)")
    report.add_argument("--extra", default="0,s2,g2,g4", help="planner configurations: extra position control "
                        "points, prefixed g for the gradient shape search, s for Subplex, b for both (default 0,s2,g2,g4)")
    report.add_argument("--tilt-max", type=float, default=None, help="tilt limit of the reference (rad)")
    report.add_argument("--no-examples", action="store_true", help="random pairs only")
    report.add_argument("--cache", default=str(REPO / "build" / "transfer_reference_cache.json"))
    report.add_argument("--json", default=None, help="write the rows to this file")
    args = parser.parse_args(argv)
    if args.command == "selfcheck":
        return 0 if run_selfcheck(args.intervals) else 1
    return run_report(args)


if __name__ == "__main__":
    sys.exit(main())
