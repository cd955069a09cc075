"""Transfer trajectories and Algorithm 2 from Python, checked by an independent numpy
rotor-speed computation at 1 kHz: attitude from the CONVENTIONS.md construction, body rates
and angular accelerations by finite differences of R(t) (from the exact local Taylor
expansion of the sampled flat outputs), torques by eq. (3), rotor speeds by solving eq. (1)."""
import math

import numpy as np
import pytest

import aerograsp as ag
from independent_checker import attitude as attitudes

G_E3 = np.array([0.0, 0.0, 1.0])


def vee_skew(m):
    s = 0.5 * (m - np.transpose(m, (0, 2, 1)))
    return np.stack([s[:, 2, 1], s[:, 0, 2], s[:, 1, 0]], axis=1)


def rotor_speeds(samples, vehicle):
    """(N, 4) signed rotor speeds from the sampled flat outputs, independent of the library."""
    g, h = vehicle.gravity, 1e-4
    a, j, s = samples["acceleration"], samples["jerk"], samples["snap"]
    psi, dpsi, ddpsi = samples["yaw"], samples["yaw_rate"], samples["yaw_acc"]

    def R(tau):
        return attitudes(a + tau * j + 0.5 * tau**2 * s, psi + tau * dpsi + 0.5 * tau**2 * ddpsi, g)

    Rm, R0, Rp = R(-h), R(0.0), R(h)
    R0t = np.transpose(R0, (0, 2, 1))
    omega = vee_skew(R0t @ ((Rp - Rm) / (2 * h)))
    omega_dot = vee_skew(R0t @ ((Rp - 2 * R0 + Rm) / h**2))
    J = np.asarray(vehicle.inertia)
    torque = omega_dot @ J.T + np.cross(omega, omega @ J.T)
    thrust = vehicle.mass * np.linalg.norm(a + g * G_E3, axis=1)
    kf, l, km = vehicle.k_f, vehicle.arm_length, vehicle.k_m
    A = np.array([[kf, kf, kf, kf], [0, kf * l, 0, -kf * l], [-kf * l, 0, kf * l, 0], [km, -km, km, -km]])
    squared = np.linalg.solve(A, np.column_stack([thrust, torque]).T).T
    return np.sign(squared) * np.sqrt(np.abs(squared))


def violation_1khz(trajectory, vehicle):
    T = trajectory.duration
    times = np.append(np.arange(0.0, T, 1e-3), T)
    w = rotor_speeds(trajectory.sample(times), vehicle)
    return max((w.max() - vehicle.rotor_speed_max) / vehicle.rotor_speed_max,
               (vehicle.rotor_speed_min - w.min()) / vehicle.rotor_speed_min)


def hover(x, y, z, yaw):
    return ag.FlatState(position=[x, y, z], yaw=yaw)


def maneuver_start():
    return ag.FlatState(position=[1.0, 1.0, 2.0], velocity=[1.0, 1.0, 0.0], acceleration=[2.0, 0.0, 0.0],
                        yaw_rate=0.5)


def moving_tilted():
    return ag.FlatState(position=[-1.0, 0.0, 2.0], velocity=[2.0, 0.0, 0.0], acceleration=[3.0, -1.0, 0.0],
                        jerk=[0.0, 1.0, 0.5], yaw=0.4, yaw_rate=-0.3)


def assert_boundary(expected, got, tol=1e-6):
    for name in ("position", "velocity", "acceleration", "jerk"):
        np.testing.assert_allclose(getattr(got, name), getattr(expected, name), atol=tol, rtol=0)
    assert abs(math.remainder(got.yaw - expected.yaw, 2 * math.pi)) < tol
    assert abs(got.yaw_rate - expected.yaw_rate) < tol


def test_independent_model_agrees_with_library():
    v = ag.default_vehicle()
    tr = ag.TransferTrajectory(hover(0, 0, 2, 0.3), maneuver_start(), 1.7)
    times = np.linspace(0.0, 1.7, 97)
    ours = rotor_speeds(tr.sample(times), v)
    lib = np.array([ag.flat_to_rotor_speeds(tr.evaluate(t), v) for t in times])
    np.testing.assert_allclose(ours, lib, atol=1e-3)


@pytest.mark.parametrize("start,goal", [
    (hover(0, 4, 3, -3 * math.pi / 4), hover(0, -4, 3, -3 * math.pi / 4)),
    (hover(0, 0, 2, 0.0), maneuver_start()),
    (moving_tilted(), maneuver_start()),
    (maneuver_start(), moving_tilted()),
])
def test_plan_transfer_is_feasible_minimal_and_meets_the_boundary(start, goal):
    v = ag.default_vehicle()
    r = ag.plan_transfer(start, goal, v)
    assert r.feasible and r.status == ag.TransferStatus.feasible and r.reason == ""
    tr = r.trajectory
    assert tr.duration == pytest.approx(r.duration)
    assert_boundary(start, tr.evaluate(0.0))
    assert_boundary(goal, tr.evaluate(r.duration))
    assert violation_1khz(tr, v) <= 0.005
    assert v.rotor_speed_min <= r.rotor_speed_min <= r.rotor_speed_max <= v.rotor_speed_max
    assert violation_1khz(ag.TransferTrajectory(start, goal, 0.99 * r.duration), v) > 0.0


def test_seeded_random_boundary_states():
    rng = np.random.default_rng(5)
    v = ag.default_vehicle()
    solved = 0
    for _ in range(10):
        states = [ag.FlatState(position=rng.uniform(-3, 3, 3) + [0, 0, 3], velocity=rng.uniform(-1.5, 1.5, 3),
                               acceleration=rng.uniform(-2, 2, 3), jerk=rng.uniform(-1, 1, 3),
                               yaw=rng.uniform(-math.pi, math.pi), yaw_rate=rng.uniform(-0.5, 0.5))
                  for _ in range(2)]
        r = ag.plan_transfer(states[0], states[1], v)
        if not r.feasible:
            assert r.reason and r.trajectory is None
            continue
        solved += 1
        assert_boundary(states[0], r.trajectory.evaluate(0.0))
        assert_boundary(states[1], r.trajectory.evaluate(r.duration))
        assert violation_1khz(r.trajectory, v) <= 0.005
    assert solved >= 8


def test_unproducible_boundary_state_is_infeasible_with_reason():
    v = ag.default_vehicle()
    climbing = ag.FlatState(position=[0, 0, 2], acceleration=[0, 0, 15.0])
    r = ag.plan_transfer(climbing, hover(3, 0, 2, 0), v)
    assert not r.feasible and r.status == ag.TransferStatus.infeasible
    assert r.trajectory is None
    assert "start state violates rotor bounds" in r.reason and "> w_max" in r.reason


def test_no_feasible_duration_in_range():
    o = ag.TransferOptions()
    o.duration_max = 1.0
    r = ag.plan_transfer(hover(0, 4, 3, 0), hover(0, -4, 3, 0), ag.default_vehicle(), o)
    assert not r.feasible
    assert "no feasible duration in [0.05, 1] s" in r.reason


def test_extra_control_points_are_never_slower():
    v = ag.default_vehicle()
    a, b = hover(0, 4, 3, -3 * math.pi / 4), hover(0, -4, 3, -3 * math.pi / 4)
    minimal = ag.plan_transfer(a, b, v)
    o = ag.TransferOptions()
    o.extra_position_control_points = 1
    o.max_shape_evaluations = 40
    r = ag.plan_transfer(a, b, v, o)
    assert r.feasible and r.duration <= minimal.duration
    assert violation_1khz(r.trajectory, v) <= 0.005
    assert_boundary(b, r.trajectory.evaluate(r.duration))


def test_gradient_shape_search_is_certified_and_monotone_in_freedom():
    v = ag.default_vehicle()
    a, b = hover(0, 4, 3, -3 * math.pi / 4), hover(0, -4, 3, -3 * math.pi / 4)
    previous = ag.plan_transfer(a, b, v).duration
    for extra in (1, 2, 3):
        o = ag.TransferOptions()
        o.extra_position_control_points = extra
        o.shape_search = ag.TransferShapeSearch.gradient
        r = ag.plan_transfer(a, b, v, o)
        assert r.feasible and r.duration <= previous
        previous = r.duration
        assert violation_1khz(r.trajectory, v) <= 0.005
        assert_boundary(b, r.trajectory.evaluate(r.duration))


def test_sample_matches_evaluate_and_rejects_bad_times():
    tr = ag.TransferTrajectory(hover(0, 0, 2, 3.0), hover(1, 0, 2, -3.0), 2.0)
    times = np.array([0.0, 0.3, 1.0, 2.0])
    s = tr.sample(times)
    for i, t in enumerate(times):
        f = tr.evaluate(t)
        np.testing.assert_allclose(s["position"][i], f.position, atol=1e-12)
        np.testing.assert_allclose(s["snap"][i], f.snap, atol=1e-9)
        assert s["yaw_acc"][i] == pytest.approx(f.yaw_acc)
    # The goal yaw -3 is unwrapped to -3 + 2 pi, the short way round from 3.
    assert tr.goal_state().yaw == pytest.approx(-3.0 + 2 * math.pi)
    with pytest.raises(ValueError):
        tr.evaluate(2.5)
    with pytest.raises(ValueError):
        tr.sample(np.array([0.0, -1.0]))
    with pytest.raises(ValueError):
        tr.sample(np.zeros((2, 2)))


def test_bspline_against_numpy_properties():
    rng = np.random.default_rng(3)
    P = rng.normal(size=(2, 7))
    c = ag.BSpline(3, 2.0, P)
    np.testing.assert_allclose(c.evaluate(0.0), P[:, 0], atol=1e-14)
    np.testing.assert_allclose(c.evaluate(2.0), P[:, -1], atol=1e-13)
    for t in rng.uniform(0, 2, 20):
        row = c.basis.basis_row(t, 0)
        assert row.sum() == pytest.approx(1.0, abs=1e-13)
        np.testing.assert_allclose(c.evaluate(t), P @ row, atol=1e-12)
        h = 1e-6
        fd = (c.evaluate(min(t + h, 2.0)) - c.evaluate(max(t - h, 0.0))) / (min(t + h, 2.0) - max(t - h, 0.0))
        np.testing.assert_allclose(c.evaluate(t, 1), fd, atol=1e-5)
    pp = c.to_piecewise()
    assert pp.num_pieces == 4
    np.testing.assert_allclose(pp.evaluate(1.3, 2), c.evaluate(1.3, 2), atol=1e-10)
