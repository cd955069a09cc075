"""Online re-planning from Python (issue 6, item 3): the target filter against numpy's own
least-squares fit, the continuity of a re-planned reference, the rotor bounds of re-planned
plans re-derived by the independent checker, and the closed loop on paper example (a)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import aerograsp as ag
from independent_checker import recompute

MARGIN = 0.1  # rotor range kept for feedback, as in the closed-loop settings of the README


def paper_example_a() -> ag.GraspProblem:
    p = ag.GraspProblem()
    p.start.position = [0, 4, 3]
    p.start.yaw = -3 * math.pi / 4
    p.goal.position = [0, -4, 3]
    p.goal.yaw = -3 * math.pi / 4
    p.target.position = [0, 0, 0.478]
    p.target.velocity = [0, 1, 0]
    return p


def planner_options() -> ag.PlannerOptions:
    o = ag.PlannerOptions()
    o.rotor_speed_margin = MARGIN
    o.max_evaluations = 80
    o.global_strategy = ag.GlobalStrategy.none  # the local search the re-plans use: short tests
    o.polish_extra_control_points = 0
    return o


def replanner_options() -> ag.ReplannerOptions:
    o = ag.ReplannerOptions()
    o.planner = planner_options()
    o.deadline = 1e9  # judge plans, not the machine's speed: never reached, no wall-clock dependence
    return o


@pytest.fixture(scope="module")
def initial():
    r = ag.plan_grasp(paper_example_a(), planner_options())
    assert r.feasible
    return r


def run_filter(options, seed, velocity, n=101, dt=0.02, sigma=0.01):
    rng = np.random.default_rng(seed)
    p0 = np.array([1.0, -2.0, 0.5])
    t = dt * np.arange(n)
    z = p0 + np.outer(t, velocity) + rng.normal(0.0, sigma, (n, 3))
    f = ag.TargetEstimator(options, 0.0, p0, np.asarray(velocity) + 0.5)
    for ti, zi in zip(t, z):
        f.predict(ti - f.time())
        f.update(zi)
    slope = np.polyfit(t, z, 1)[0]  # numpy's least-squares line per axis
    return f.velocity(), slope


def test_filter_without_process_noise_is_the_least_squares_fit():
    o = ag.TargetEstimatorOptions()
    o.process_noise = 1e-12
    o.initial_position_std = 1e3
    o.initial_velocity_std = 1e3
    o.maneuver_threshold = math.inf
    for seed in range(3):
        v, slope = run_filter(o, seed, [0.3, 1.0, -0.2])
        np.testing.assert_allclose(v, slope, atol=1e-6)


def test_default_filter_converges_within_a_few_least_squares_errors():
    v_true = np.array([0.0, 1.0, 0.0])
    f_err, ls_err = [], []
    for seed in range(20):
        v, slope = run_filter(ag.TargetEstimatorOptions(), seed, v_true)
        f_err.append(np.linalg.norm(v - v_true))
        ls_err.append(np.linalg.norm(slope - v_true))
    assert max(f_err) < 0.1
    assert np.sqrt(np.mean(np.square(f_err))) < 4 * np.sqrt(np.mean(np.square(ls_err)))


def test_filter_errors_are_typed_and_name_the_field():
    o = ag.TargetEstimatorOptions()
    o.process_noise = -1.0
    with pytest.raises(ag.InvalidParameterError) as e:
        ag.TargetEstimator(o, 0.0, [0, 0, 0], [0, 0, 0])
    assert e.value.field == "estimator.process_noise"
    f = ag.TargetEstimator(ag.TargetEstimatorOptions(), 0.0, [0, 0, 0], [0, 0, 0])
    with pytest.raises(ag.InvalidParameterError) as e:
        f.update([0.0, math.nan, 0.0])
    assert e.value.field == "measurement"


def flat_vector(s: ag.FlatState) -> np.ndarray:
    return np.concatenate([s.position, s.velocity, s.acceleration, s.jerk, [s.yaw, s.yaw_rate]])


def test_replanned_reference_is_continuous_up_to_jerk(initial):
    plan = initial.plan
    replanner = ag.Replanner(paper_example_a(), initial, replanner_options())
    t = plan.start_time + 0.5 * plan.transfer_in_duration
    e = ag.TargetEstimate()
    e.time = t
    e.velocity = [0.3, 1.0, 0.0]
    e.position = plan.maneuver().target().position - np.array([0, 1, 0]) * (plan.grasp_start_time - t)
    before = flat_vector(replanner.plan().flat_state(t))
    out = replanner.replan(t, e)
    assert out.decision == ag.ReplanDecision.adopted
    np.testing.assert_allclose(flat_vector(replanner.plan().flat_state(t)), before, atol=1e-6, rtol=0)
    new = replanner.plan()
    np.testing.assert_allclose(new.maneuver().target().position, e.position_at(new.grasp_start_time), atol=1e-9)


def vehicle_dict(v: ag.VehicleParams) -> dict:
    return {"gravity": v.gravity, "mass": v.mass, "inertia": np.asarray(v.inertia), "k_f": v.k_f, "k_m": v.k_m,
            "arm_length": v.arm_length}


def independent_rotor_range(plan: ag.GraspPlan, vehicle: ag.VehicleParams, gripper: ag.GripperParams):
    """Rotor speeds at 1 kHz re-derived by the independent checker from the flat outputs alone."""
    s = ag.sample_plan(plan, vehicle, gripper, 1000.0)
    flat, yaw = s["flat"], s["yaw"]
    csv = {"ax": flat[:, 6], "ay": flat[:, 7], "az": flat[:, 8], "jx": flat[:, 9], "jy": flat[:, 10],
           "jz": flat[:, 11], "sx": flat[:, 12], "sy": flat[:, 13], "sz": flat[:, 14], "yaw": yaw[:, 0],
           "yaw_rate": yaw[:, 1], "yaw_acc": yaw[:, 2]}
    w = recompute(csv, vehicle_dict(vehicle)).rotor_speeds
    return w.min(), w.max()


def test_replanned_plans_keep_the_rotor_bounds_by_the_independent_checker(initial):
    p = paper_example_a()
    v = p.vehicle
    span = v.rotor_speed_max - v.rotor_speed_min
    lo, hi = v.rotor_speed_min + MARGIN * span, v.rotor_speed_max - MARGIN * span
    replanner = ag.Replanner(p, initial, replanner_options())
    adopted = 0
    for i, dv in enumerate([[0.2, 0, 0], [0, 0, -0.2], [-0.15, 0.15, 0]]):
        current = replanner.plan()
        t = current.start_time + 0.2 * (i + 1)
        target = current.maneuver().target()
        e = ag.TargetEstimate()
        e.time = t
        e.position = target.position - target.velocity * (current.grasp_start_time - t)
        e.velocity = target.velocity + np.array(dv)
        if replanner.replan(t, e).decision != ag.ReplanDecision.adopted:
            continue
        adopted += 1
        w_min, w_max = independent_rotor_range(replanner.plan(), v, p.gripper)
        assert w_min >= lo - 0.5 and w_max <= hi + 0.5, (w_min, w_max, lo, hi)  # 0.5 rad/s: finite differences
    assert adopted >= 2


def closed_loop(initial, truth, replanning=True) -> ag.ReplanningSimulationResult:
    o = ag.ReplanningSimulationOptions()
    o.replanner = replanner_options()
    o.seed = 5
    o.replanning = replanning
    return ag.simulate_with_replanning(paper_example_a(), initial, truth, o)


def recorded_grasp_error(s: ag.ReplanningSimulationResult, closure: float) -> float:
    """|O_G - O_T| over the closure of the plan flown, from the record's own columns."""
    rec = s.record
    tg = s.final_plan.grasp_start_time
    inside = (rec["time"] >= tg) & (rec["time"] <= tg + closure)
    assert inside.sum() >= 50
    return float(np.linalg.norm(rec["gripper"][inside] - rec["target"][inside], axis=1).max())


@pytest.mark.parametrize("dv", [[0.5, 0, 0], [0, -0.5, 0], [0, 0, 0.5], [-0.3536, 0.3536, 0]])
def test_closed_loop_grasps_a_target_whose_velocity_was_misjudged(initial, dv):
    truth = ag.target_truth_from_plan(initial.plan, np.array([0, 1, 0]) + np.array(dv))
    s = closed_loop(initial, truth)
    assert s.success
    assert recorded_grasp_error(s, paper_example_a().gripper.grasp_time_min) <= 0.02
    assert s.max_reference_jump <= 1e-6
    assert all(np.isfinite(a).all() for a in s.record.values())


def test_closed_loop_grasps_after_a_velocity_change_at_one_second(initial):
    truth = ag.target_truth_from_plan(initial.plan, [0, 1, 0])
    truth.change_time = initial.plan.start_time + 1.0
    truth.velocity_change = [0.0, -0.3536, 0.3536]
    s = closed_loop(initial, truth)
    assert s.success
    assert recorded_grasp_error(s, paper_example_a().gripper.grasp_time_min) <= 0.02
    # The filter's velocity at the grasp is the new one.
    rec = s.record
    i = int(np.searchsorted(rec["time"], s.final_plan.grasp_start_time))
    assert np.linalg.norm(rec["estimated_velocity"][i] - truth.velocity_at(rec["time"][i])) < 0.02


def test_without_replanning_the_same_error_misses(initial):
    truth = ag.target_truth_from_plan(initial.plan, [0.5, 1, 0])
    s = closed_loop(initial, truth, replanning=False)
    assert not s.success
    assert s.grasp.max_position_error > 0.5
    assert len(s.replans) == 0
