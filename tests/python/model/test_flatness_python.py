"""The flatness map from Python: vectorised against scalar, and against independent numpy
computations of the thrust, the attitude (CONVENTIONS.md construction), eq. (1) and eq. (3)."""
import math

import numpy as np
import pytest

import aerograsp as ag
from independent_checker import attitude as independent_attitude

E3 = np.array([0.0, 0.0, 1.0])


def random_flat_samples(rng, n):
    """Flat states well away from the singular set (thrust >= ~0.5 g, moderate tilt)."""
    return dict(
        positions=rng.uniform(-5.0, 5.0, (n, 3)),
        velocities=rng.uniform(-2.0, 2.0, (n, 3)),
        accelerations=rng.uniform(-3.0, 3.0, (n, 3)),
        jerks=rng.uniform(-5.0, 5.0, (n, 3)),
        snaps=rng.uniform(-10.0, 10.0, (n, 3)),
        yaws=rng.uniform(-math.pi, math.pi, n),
        yaw_rates=rng.uniform(-1.0, 1.0, n),
        yaw_accs=rng.uniform(-2.0, 2.0, n),
    )


def flat_state(samples, i):
    return ag.FlatState(
        position=samples["positions"][i],
        velocity=samples["velocities"][i],
        acceleration=samples["accelerations"][i],
        jerk=samples["jerks"][i],
        snap=samples["snaps"][i],
        yaw=samples["yaws"][i],
        yaw_rate=samples["yaw_rates"][i],
        yaw_acc=samples["yaw_accs"][i],
    )


@pytest.fixture(scope="module")
def vehicle():
    v = ag.default_vehicle()
    # a full (non-diagonal) inertia, so that eq. (3) is exercised with products of inertia
    v.inertia = [[0.012, 0.0004, -0.0003], [0.0004, 0.013, 0.0002], [-0.0003, 0.0002, 0.022]]
    v.validate()
    return v


def test_hover_gives_four_equal_rotor_speeds():
    v = ag.default_vehicle()
    expected = math.sqrt(v.mass * v.gravity / (4.0 * v.k_f))
    assert v.hover_rotor_speed() == pytest.approx(expected, rel=1e-12)
    for yaw in [0.0, 0.7, -2.35619449, math.pi]:
        x = ag.flat_to_full_state(ag.FlatState(position=[0.0, 4.0, 3.0], yaw=yaw), v)
        np.testing.assert_allclose(x.rotor_speeds, np.full(4, expected), rtol=1e-12)
        assert x.thrust == pytest.approx(v.mass * v.gravity, rel=1e-12)
        np.testing.assert_allclose(x.torque, 0.0, atol=1e-12)
        np.testing.assert_allclose(x.omega, 0.0, atol=1e-12)
        c, s = math.cos(yaw), math.sin(yaw)
        np.testing.assert_allclose(x.attitude, [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], atol=1e-12)
        np.testing.assert_allclose(ag.flat_to_rotor_speeds(ag.FlatState(yaw=yaw), v), expected, rtol=1e-12)


def test_vectorised_matches_scalar(vehicle):
    rng = np.random.default_rng(20240601)
    samples = random_flat_samples(rng, 200)
    out = ag.flat_to_full_states(**samples, vehicle=vehicle)
    assert out["attitude"].shape == (200, 3, 3)
    assert out["omega"].shape == out["omega_dot"].shape == out["torque"].shape == (200, 3)
    assert out["thrust"].shape == out["thrust_rate"].shape == (200,)
    assert out["rotor_speeds"].shape == (200, 4)
    # Against an independent construction (z_B along a + g e3, x_B = y_C x z_B normalized),
    # not only against the scalar call of the same library code.
    np.testing.assert_allclose(out["attitude"], independent_attitude(samples["accelerations"], samples["yaws"],
                                                                     vehicle.gravity), atol=1e-12)
    np.testing.assert_allclose(out["thrust"], vehicle.mass * np.linalg.norm(
        samples["accelerations"] + [0.0, 0.0, vehicle.gravity], axis=1), rtol=1e-12)
    for i in range(200):
        x = ag.flat_to_full_state(flat_state(samples, i), vehicle)
        np.testing.assert_array_equal(out["attitude"][i], x.attitude)
        np.testing.assert_array_equal(out["omega"][i], x.omega)
        np.testing.assert_array_equal(out["omega_dot"][i], x.omega_dot)
        np.testing.assert_array_equal(out["torque"][i], x.torque)
        np.testing.assert_array_equal(out["rotor_speeds"][i], x.rotor_speeds)
        assert out["thrust"][i] == x.thrust
        assert out["thrust_rate"][i] == x.thrust_rate


def test_vectorised_matches_independent_numpy(vehicle):
    rng = np.random.default_rng(7)
    samples = random_flat_samples(rng, 300)
    out = ag.flat_to_full_states(**samples, vehicle=vehicle)
    v = vehicle

    # thrust and thrust direction, eq. (2): m (a + g e3) = u1 z_B
    f = samples["accelerations"] + v.gravity * E3
    thrust = v.mass * np.linalg.norm(f, axis=1)
    np.testing.assert_allclose(out["thrust"], thrust, rtol=1e-12)
    z_b = f / np.linalg.norm(f, axis=1, keepdims=True)
    R = out["attitude"]
    np.testing.assert_allclose(R[:, :, 2], z_b, atol=1e-12)

    # x_B = normalize(y_C x z_B), y_B = z_B x x_B (CONVENTIONS.md); R is a rotation
    psi = samples["yaws"]
    y_c = np.stack([-np.sin(psi), np.cos(psi), np.zeros_like(psi)], axis=1)
    x_b = np.cross(y_c, z_b)
    x_b /= np.linalg.norm(x_b, axis=1, keepdims=True)
    np.testing.assert_allclose(R[:, :, 0], x_b, atol=1e-12)
    np.testing.assert_allclose(R[:, :, 1], np.cross(z_b, x_b), atol=1e-12)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    # Z-Y-X yaw of the attitude is the flat yaw
    yaw_back = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    np.testing.assert_allclose(np.angle(np.exp(1j * (yaw_back - psi))), 0.0, atol=1e-10)

    # eq. (3): tau = J omega_dot + omega x J omega
    J = v.inertia
    w, wd = out["omega"], out["omega_dot"]
    tau = wd @ J.T + np.cross(w, w @ J.T)
    np.testing.assert_allclose(out["torque"], tau, atol=1e-10)

    # eq. (1) written out rotor by rotor, on the squared (signed) rotor speeds
    s = np.sign(out["rotor_speeds"]) * out["rotor_speeds"] ** 2
    kf, km, arm = v.k_f, v.k_m, v.arm_length
    np.testing.assert_allclose(kf * s.sum(axis=1), out["thrust"], rtol=1e-10)
    np.testing.assert_allclose(kf * arm * (s[:, 1] - s[:, 3]), out["torque"][:, 0], atol=1e-10)
    np.testing.assert_allclose(kf * arm * (s[:, 2] - s[:, 0]), out["torque"][:, 1], atol=1e-10)
    np.testing.assert_allclose(km * (s[:, 0] - s[:, 1] + s[:, 2] - s[:, 3]), out["torque"][:, 2], atol=1e-10)


def test_rates_are_time_derivatives_along_a_trajectory(vehicle):
    """omega, omega_dot and thrust_rate agree with central differences of the map itself."""
    # r(t) = (A sin wt, B cos 2wt, C sin 3wt), psi(t) = p0 + p1 sin wt: smooth and non-trivial
    A, B, C, w = 1.2, 0.8, 0.3, 1.3

    def flat(t):
        t = np.asarray(t, dtype=float)
        k = np.array([w, 2 * w, 3 * w])
        amp = np.array([A, B, C])
        phase = np.array([0.0, math.pi / 2, 0.0])  # cos = sin(. + pi/2)
        arg = np.outer(t, k) + phase
        derivs = [amp * k**n * np.sin(arg + n * math.pi / 2) for n in range(5)]
        yaw = 0.4 + 0.6 * np.sin(w * t)
        return dict(
            positions=derivs[0],
            velocities=derivs[1],
            accelerations=derivs[2],
            jerks=derivs[3],
            snaps=derivs[4],
            yaws=yaw,
            yaw_rates=0.6 * w * np.cos(w * t),
            yaw_accs=-0.6 * w * w * np.sin(w * t),
        )

    t = np.linspace(0.0, 4.0, 41)
    h = 1e-5
    mid = ag.flat_to_full_states(**flat(t), vehicle=vehicle)
    plus = ag.flat_to_full_states(**flat(t + h), vehicle=vehicle)
    minus = ag.flat_to_full_states(**flat(t - h), vehicle=vehicle)

    R = mid["attitude"]
    dR = (plus["attitude"] - minus["attitude"]) / (2 * h)
    omega_hat = np.einsum("nji,njk->nik", R, dR)  # R^T dR/dt = [omega]x
    omega_fd = np.stack([omega_hat[:, 2, 1], omega_hat[:, 0, 2], omega_hat[:, 1, 0]], axis=1)
    np.testing.assert_allclose(mid["omega"], omega_fd, atol=1e-6)
    np.testing.assert_allclose(mid["omega_dot"], (plus["omega"] - minus["omega"]) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(mid["thrust_rate"], (plus["thrust"] - minus["thrust"]) / (2 * h), atol=1e-5)


def test_accepts_lists_and_empty_input():
    v = ag.default_vehicle()
    one = ag.flat_to_full_states(
        [[0, 0, 1]], [[0, 0, 0]], [[1, 0, 0]], [[0, 0, 0]], [[0, 0, 0]], [0.5], [0], [0], v
    )
    x = ag.flat_to_full_state(ag.FlatState(position=[0, 0, 1], acceleration=[1, 0, 0], yaw=0.5), v)
    np.testing.assert_array_equal(one["rotor_speeds"][0], x.rotor_speeds)
    empty = ag.flat_to_full_states(
        np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)),
        np.zeros(0), np.zeros(0), np.zeros(0), v,
    )
    assert empty["attitude"].shape == (0, 3, 3)
    assert empty["rotor_speeds"].shape == (0, 4)


def test_boundary_round_trip():
    v = ag.default_vehicle()
    sigma = ag.FlatState(
        position=[0.1, -0.2, 3.0], velocity=[0.5, 0.2, -0.1], acceleration=[1.0, -0.5, 0.3],
        jerk=[0.4, 0.2, -0.3], yaw=0.8, yaw_rate=0.3,
    )
    x = ag.flat_to_full_state(sigma, v)
    back = ag.flat_state_from_boundary(ag.boundary_from_full_state(x), v)
    for name in ["position", "velocity", "acceleration", "jerk"]:
        np.testing.assert_allclose(getattr(back, name), getattr(sigma, name), atol=1e-9)
    assert back.yaw == pytest.approx(sigma.yaw, abs=1e-9)
    assert back.yaw_rate == pytest.approx(sigma.yaw_rate, abs=1e-9)


def test_maneuver_flat_states_match_scalar():
    v, g = ag.default_vehicle(), ag.GripperParams()
    target = ag.TargetMotion(position=[0.0, 0.0, 0.478], velocity=[0.0, 1.0, 0.0])
    lower, upper = ag.HorizontalCircularManeuver.admissible_xi_interval(g.beta)
    maneuvers = [
        ag.HorizontalCircularManeuver(v, g, 1.0, 0.5 * (lower + upper), 1, 0.8, 2.0, target),
        ag.VerticalCircularManeuver(v, g, 1.0, math.pi - g.beta, 0.0, 0.5, 2.0, target),
    ]
    for m in maneuvers:
        times = np.linspace(m.start_time(), m.end_time(), 17)
        out = m.flat_states(times)
        assert out["position"].shape == (17, 3) and out["yaw"].shape == (17,)
        for i, t in enumerate(times):
            f = m.flat_state(t)
            for name in ["position", "velocity", "acceleration", "jerk", "snap"]:
                np.testing.assert_array_equal(out[name][i], getattr(f, name))
            assert (out["yaw"][i], out["yaw_rate"][i], out["yaw_acc"][i]) == (f.yaw, f.yaw_rate, f.yaw_acc)
        # the body stays at distance rho from the moving target
        o_t = target.position + np.outer(times - m.start_time(), target.velocity)
        np.testing.assert_allclose(np.linalg.norm(out["position"] - o_t, axis=1), g.rho, rtol=1e-9)
