#include <catch2/catch.hpp>

#include <array>
#include <limits>
#include <random>

#include <boost/numeric/odeint.hpp>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/flatness.hpp"
#include "model/attitude_jet.hpp"  // internal: the two-lane map
#include "test_support.hpp"

using namespace aerograsp;

TEST_CASE("hover: identity-like attitude, equal rotor speeds", "[flatness]") {
    const VehicleParams v = default_vehicle();
    FlatState s;
    s.position = {1, 2, 3};
    s.yaw = 0.7;
    const FullState x = flat_to_full_state(s, v);
    REQUIRE(x.thrust == Approx(v.mass * v.gravity));
    REQUIRE((x.attitude.col(2) - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
    REQUIRE(std::atan2(x.attitude(1, 0), x.attitude(0, 0)) == Approx(0.7));
    REQUIRE(x.omega.norm() < 1e-12);
    for (int i = 0; i < 4; ++i) REQUIRE(x.rotor_speeds[i] == Approx(v.hover_rotor_speed()));
}

TEST_CASE("attitude follows thrust and the Z-Y-X yaw convention", "[flatness]") {
    const VehicleParams v = default_vehicle();
    const test::SineTrajectory traj;
    for (double t = 0.0; t < 3.0; t += 0.1) {
        const FlatState s = traj(t);
        const FullState x = flat_to_full_state(s, v);
        const Eigen::Vector3d thrust = s.acceleration + v.gravity * Eigen::Vector3d::UnitZ();
        REQUIRE((x.attitude.col(2) - thrust.normalized()).norm() < 1e-12);
        REQUIRE(x.thrust == Approx(v.mass * thrust.norm()));
        REQUIRE(std::remainder(std::atan2(x.attitude(1, 0), x.attitude(0, 0)) - s.yaw, 2 * M_PI) ==
                Approx(0.0).margin(1e-12));
        REQUIRE((x.attitude.transpose() * x.attitude - Eigen::Matrix3d::Identity()).norm() < 1e-12);
        REQUIRE(x.attitude.determinant() == Approx(1.0));
    }
}

TEST_CASE("body rates and their derivative match finite differences of R", "[flatness]") {
    const VehicleParams v = default_vehicle();
    const test::SineTrajectory traj;
    const double h = 1e-5;
    for (double t = 0.2; t < 2.5; t += 0.37) {
        const FullState x = flat_to_full_state(traj(t), v);
        const FullState xp = flat_to_full_state(traj(t + h), v), xm = flat_to_full_state(traj(t - h), v);
        const Eigen::Matrix3d dR = (xp.attitude - xm.attitude) / (2 * h);
        const Eigen::Matrix3d W = x.attitude.transpose() * dR;  // [omega]x
        REQUIRE((Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)) - x.omega).norm() < 1e-7);
        REQUIRE(((xp.omega - xm.omega) / (2 * h) - x.omega_dot).norm() < 1e-5);
        REQUIRE((xp.thrust - xm.thrust) / (2 * h) == Approx(x.thrust_rate).margin(1e-5));
    }
}

namespace {

// Full state of eq. (2)-(3) as a flat array for Boost.Odeint: r, v, R (column-major), omega.
using SimState = std::array<double, 18>;

SimState pack(const Eigen::Vector3d& r, const Eigen::Vector3d& vel, const Eigen::Matrix3d& R,
              const Eigen::Vector3d& w) {
    SimState s;
    for (int i = 0; i < 3; ++i) s[i] = r[i], s[3 + i] = vel[i], s[15 + i] = w[i];
    for (int i = 0; i < 9; ++i) s[6 + i] = R(i);
    return s;
}

}  // namespace

TEST_CASE("flatness round trip: integrating eq. (2)-(3) with the flat inputs reproduces the flat trajectory",
          "[flatness]") {
    VehicleParams v = default_vehicle();
    v.inertia << 0.012, 0.001, -0.0005, 0.001, 0.014, 0.0003, -0.0005, 0.0003, 0.022;  // general inertia
    const test::SineTrajectory traj;
    const FullState x0 = flat_to_full_state(traj(0.0), v);
    SimState s = pack(x0.position, x0.velocity, x0.attitude, x0.omega);
    // The integrator sees only thrust and torque from the flatness map; translational and
    // rotational dynamics are written here from eq. (2)-(3) directly.
    auto rhs = [&](const SimState& x, SimState& dx, double t) {
        const FullState in = flat_to_full_state(traj(t), v);
        Eigen::Map<const Eigen::Matrix3d> R(&x[6]);
        const Eigen::Vector3d w(x[15], x[16], x[17]);
        const Eigen::Vector3d acc = in.thrust / v.mass * R.col(2) - v.gravity * Eigen::Vector3d::UnitZ();
        Eigen::Matrix3d W;
        W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
        const Eigen::Matrix3d dR = R * W;
        const Eigen::Vector3d dw = v.inertia.inverse() * (in.torque - w.cross(v.inertia * w));
        for (int i = 0; i < 3; ++i) dx[i] = x[3 + i], dx[3 + i] = acc[i], dx[15 + i] = dw[i];
        for (int i = 0; i < 9; ++i) dx[6 + i] = dR(i);
    };
    boost::numeric::odeint::runge_kutta4<SimState> rk4;
    const double dt = 1e-3;
    for (int k = 0; k < 1000; ++k) rk4.do_step(rhs, s, k * dt, dt);
    const FlatState expected = traj(1.0);
    REQUIRE((Eigen::Vector3d(s[0], s[1], s[2]) - expected.position).norm() <= 1e-5);
    Eigen::Map<const Eigen::Matrix3d> R(&s[6]);
    REQUIRE(std::remainder(std::atan2(R(1, 0), R(0, 0)) - expected.yaw, 2 * M_PI) == Approx(0.0).margin(1e-5));
}

TEST_CASE("boundary inverse map round trip", "[flatness]") {
    const VehicleParams v = default_vehicle();
    const test::SineTrajectory traj;
    for (double t = 0.0; t < 2.0; t += 0.25) {
        const FlatState s = traj(t);
        const FlatState back = flat_state_from_boundary(boundary_from_full_state(flat_to_full_state(s, v)), v);
        REQUIRE((back.position - s.position).norm() < 1e-12);
        REQUIRE((back.velocity - s.velocity).norm() < 1e-12);
        REQUIRE((back.acceleration - s.acceleration).norm() < 1e-10);
        REQUIRE((back.jerk - s.jerk).norm() < 1e-9);
        REQUIRE(std::remainder(back.yaw - s.yaw, 2 * M_PI) == Approx(0.0).margin(1e-12));
        REQUIRE(back.yaw_rate == Approx(s.yaw_rate).margin(1e-10));
    }
}

TEST_CASE("singular flat states raise instead of returning NaN", "[flatness]") {
    const VehicleParams v = default_vehicle();
    FlatState s;
    s.acceleration = {0, 0, -v.gravity};  // free fall: no thrust direction
    REQUIRE_THROWS_AS(flat_to_full_state(s, v), SingularConfiguration);
    s.acceleration = {0, 5.0, -v.gravity};  // thrust exactly along y_C(psi = 0)
    REQUIRE_THROWS_AS(flat_to_full_state(s, v), SingularConfiguration);
    BoundaryState b;
    b.thrust = 0.0;
    REQUIRE_THROWS_AS(flat_state_from_boundary(b, v), SingularConfiguration);
    b.thrust = 5.0;
    b.attitude(0, 0) = 2.0;
    REQUIRE_THROWS_AS(flat_state_from_boundary(b, v), InvalidParameter);
}

TEST_CASE("two-lane flatness map: each lane is the scalar map bit for bit, singular lanes raise", "[flatness]") {
    // The checks and the shape search evaluate two points per pass of the map; that must not
    // change a single result, also with an inertia that couples the axes.
    VehicleParams v = default_vehicle();
    v.inertia(0, 1) = v.inertia(1, 0) = 1e-3;
    v.inertia(0, 2) = v.inertia(2, 0) = -7e-4;
    std::mt19937 rng(41);
    for (int i = 0; i < 2000; ++i) {
        FlatState a = test::random_flat_state(rng, 3.0, 8.0, 30.0, 0.0, 5.0);
        FlatState b = test::random_flat_state(rng, 3.0, 8.0, 30.0, 0.0, 5.0);
        a.snap = test::random_matrix(rng, 3, 1, 200.0);
        b.snap = test::random_matrix(rng, 3, 1, 200.0);
        a.yaw_acc = test::uniform(rng, -20.0, 20.0);
        b.yaw_acc = test::uniform(rng, -20.0, 20.0);
        Eigen::Vector4d wa, wb;
        detail::flat_to_rotor_speeds_pair(a, b, v, wa, wb);
        const Eigen::Vector4d sa = flat_to_rotor_speeds(a, v), sb = flat_to_rotor_speeds(b, v);
        for (int rotor = 0; rotor < 4; ++rotor) {
            REQUIRE(wa(rotor) == sa(rotor));  // exact: the same IEEE operations in the same order
            REQUIRE(wb(rotor) == sb(rotor));
        }
    }
    FlatState fine, falling;
    falling.acceleration = {0, 0, -v.gravity};
    Eigen::Vector4d wa, wb;
    REQUIRE_THROWS_AS(detail::flat_to_rotor_speeds_pair(fine, falling, v, wa, wb), SingularConfiguration);
    REQUIRE_THROWS_AS(detail::flat_to_rotor_speeds_pair(falling, fine, v, wa, wb), SingularConfiguration);
    FlatState undefined;  // a NaN in one lane raises as the scalar map does, never passes as NaN
    undefined.acceleration.x() = std::numeric_limits<double>::quiet_NaN();
    REQUIRE_THROWS_AS(flat_to_rotor_speeds(undefined, v), SingularConfiguration);
    REQUIRE_THROWS_AS(detail::flat_to_rotor_speeds_pair(fine, undefined, v, wa, wb), SingularConfiguration);
    REQUIRE_THROWS_AS(detail::flat_to_rotor_speeds_pair(undefined, fine, v, wa, wb), SingularConfiguration);
}
