#include <catch2/catch.hpp>

#include <memory>

#include "aerograsp/errors.hpp"
#include "aerograsp/maneuvers/horizontal_maneuver.hpp"
#include "aerograsp/maneuvers/vertical_maneuver.hpp"
#include "test_support.hpp"

using namespace aerograsp;

namespace {

GripperParams random_gripper(std::mt19937& rng, double beta_lo, double beta_hi) {
    GripperParams g;
    g.alpha = test::uniform(rng, -M_PI, M_PI);
    g.beta = test::uniform(rng, beta_lo, beta_hi);
    g.rho = test::uniform(rng, 0.15, 0.6);
    g.grasp_time_min = test::uniform(rng, 0.2, 0.8);
    return g;
}

TargetMotion random_target(std::mt19937& rng) {
    TargetMotion m;
    m.position = {test::uniform(rng, -3, 3), test::uniform(rng, -3, 3), test::uniform(rng, 0, 2)};
    m.velocity = {test::uniform(rng, -1.5, 1.5), test::uniform(rng, -1.5, 1.5), test::uniform(rng, -0.5, 0.5)};
    return m;
}

// The grasp constraint (eq. 5-6) checked through the general flatness map: the attitude and
// body rates come from the maneuver's flat outputs, not from the maneuver itself.
void require_grasp_constraint(const GraspManeuver& m) {
    const int n = 50;
    for (int i = 0; i <= n; ++i) {
        const double t = m.start_time() + m.duration() * i / n;
        const FullState x = flat_to_full_state(m.flat_state(t), m.vehicle());
        const Eigen::Vector3d r_t = m.target_position(t);
        const Eigen::Vector3d gp = m.gripper().position_world(x.position, x.attitude);
        const Eigen::Vector3d gv = m.gripper().velocity_world(x.velocity, x.attitude, x.omega);
        REQUIRE((gp - r_t).norm() <= 1e-6);
        REQUIRE((gv - m.target().velocity).norm() <= 1e-6);
    }
}

// Closed forms (12) / (15) against the general flatness map, to 1e-6 relative.
void require_closed_forms_match_flatness(const GraspManeuver& m) {
    for (int i = 0; i <= 20; ++i) {
        const double t = m.start_time() + m.duration() * i / 20;
        const FullState x = flat_to_full_state(m.flat_state(t), m.vehicle());
        const ManeuverInputs in = m.closed_form_inputs(t);
        REQUIRE(std::abs(in.thrust - x.thrust) <= 1e-6 * std::abs(x.thrust));
        for (int k = 0; k < 4; ++k)
            REQUIRE(std::abs(in.rotor_speeds[k] - x.rotor_speeds[k]) <= 1e-6 * std::abs(x.rotor_speeds[k]));
        REQUIRE((m.attitude(t) - x.attitude).norm() <= 1e-9);
        REQUIRE((m.body_rates(t) - x.omega).norm() <= 1e-8);
    }
}

}  // namespace

TEST_CASE("Class I: grasp constraint and closed forms over a randomized sweep", "[maneuver][class1]") {
    std::mt19937 rng(2012);
    VehicleParams v = default_vehicle();
    int cases = 0;
    while (cases < 300) {
        const GripperParams g = random_gripper(rng, 0.2, M_PI - 0.05);
        const Eigen::Vector2d iv = HorizontalCircularManeuver::admissible_xi_interval(g.beta);
        // Stay a little inside the open end, where Omega and the tilt blow up.
        const double xi = test::uniform(rng, iv[0] + 0.02 * (iv[1] - iv[0]), iv[1]);
        const int sign = cases % 2 ? 1 : -1;
        v.inertia = Eigen::Vector3d(test::uniform(rng, 0.008, 0.02), test::uniform(rng, 0.008, 0.02),
                                    test::uniform(rng, 0.015, 0.03))
                        .asDiagonal();
        const HorizontalCircularManeuver m(v, g, test::uniform(rng, -M_PI, M_PI), xi, sign,
                                           g.grasp_time_min * test::uniform(rng, 1.0, 2.0),
                                           test::uniform(rng, 0.0, 5.0), random_target(rng));
        require_grasp_constraint(m);
        require_closed_forms_match_flatness(m);
        REQUIRE((sign > 0 ? m.omega() >= 0.0 : m.omega() <= 0.0));
        ++cases;
    }
}

TEST_CASE("Class I: eq. (12) of the paper for a symmetric quadrotor", "[maneuver][class1]") {
    const VehicleParams v = default_vehicle();  // J_xx = J_yy
    GripperParams g;
    g.alpha = 0.4;
    const double xi = M_PI - g.beta - 0.25;
    const HorizontalCircularManeuver m(v, g, 0.3, xi, 1, 0.6, 0.0, TargetMotion{});
    const double W2 = m.omega() * m.omega();
    const double base = -v.mass * v.gravity / (4 * v.k_f * std::cos(xi + g.beta));
    const double k = W2 / 4 * std::sin(2 * xi + 2 * g.beta) * (v.inertia(0, 0) - v.inertia(2, 2)) / (v.k_f * v.arm_length);
    const Eigen::Vector4d paper(base - k * std::cos(g.alpha), base - k * std::sin(g.alpha),
                                base + k * std::cos(g.alpha), base + k * std::sin(g.alpha));
    const Eigen::Vector4d w = m.closed_form_inputs(0.1).rotor_speeds;
    for (int i = 0; i < 4; ++i) REQUIRE(w[i] * w[i] == Approx(paper[i]).epsilon(1e-9));
    REQUIRE(W2 == Approx(-v.gravity * std::tan(xi + g.beta) / (g.rho * std::sin(xi))));
}

TEST_CASE("Class I special cases", "[maneuver][class1]") {
    const VehicleParams v = default_vehicle();
    GripperParams g;
    SECTION("xi_g = pi - beta is a hover: Omega = 0 and hover thrust") {
        const HorizontalCircularManeuver m(v, g, 1.0, M_PI - g.beta, 1, 0.5, 0.0, TargetMotion{});
        REQUIRE(m.omega() == 0.0);
        REQUIRE(m.closed_form_inputs(0.2).thrust == Approx(v.mass * v.gravity));
        for (int i = 0; i < 4; ++i) REQUIRE(m.closed_form_inputs(0.2).rotor_speeds[i] == Approx(v.hover_rotor_speed()));
    }
    SECTION("xi_g outside eq. (16) is rejected") {
        REQUIRE_THROWS_AS(HorizontalCircularManeuver(v, g, 0.0, M_PI - g.beta + 0.01, 1, 0.5, 0.0, TargetMotion{}),
                          InvalidParameter);
        REQUIRE_THROWS_AS(HorizontalCircularManeuver(v, g, 0.0, 0.0, 1, 0.5, 0.0, TargetMotion{}), InvalidParameter);
        g.beta = 1.0;  // gripper above the rotor plane: lower end pi/2 - beta is excluded
        REQUIRE_THROWS_AS(HorizontalCircularManeuver(v, g, 0.0, M_PI / 2 - 1.0, 1, 0.5, 0.0, TargetMotion{}),
                          InvalidParameter);
    }
    SECTION("beta = pi admits only hovering") {
        g.beta = M_PI;
        const Eigen::Vector2d iv = HorizontalCircularManeuver::admissible_xi_interval(g.beta);
        REQUIRE(iv[0] == 0.0);
        REQUIRE(iv[1] == 0.0);
        const HorizontalCircularManeuver m(v, g, 0.5, 0.0, -1, 0.5, 0.0, TargetMotion{});
        REQUIRE(m.omega() == 0.0);
        REQUIRE(m.closed_form_inputs(0.0).thrust == Approx(v.mass * v.gravity));
        require_grasp_constraint(m);
        REQUIRE_THROWS_AS(HorizontalCircularManeuver(v, g, 0.5, 0.1, 1, 0.5, 0.0, TargetMotion{}), InvalidParameter);
    }
    SECTION("a duration below T_g^min is rejected, naming the field") {
        try {
            HorizontalCircularManeuver(v, g, 0.0, M_PI - g.beta, 1, 0.1, 0.0, TargetMotion{});
            FAIL("no exception");
        } catch (const InvalidParameter& e) {
            REQUIRE(e.field() == "duration");
        }
    }
}

TEST_CASE("Class II: grasp constraint and closed forms over a randomized sweep", "[maneuver][class2]") {
    std::mt19937 rng(1966);
    VehicleParams v = default_vehicle();
    int cases = 0, draws = 0;
    while (cases < 200) {
        ++draws;
        REQUIRE(draws < 20000);
        GripperParams g = random_gripper(rng, 1.75, M_PI);
        const double xi = M_PI - g.beta + test::uniform(rng, -0.4, 0.4);
        const double xid = test::uniform(rng, -1.0, 1.0);
        const double T = g.grasp_time_min;
        if (VerticalCircularManeuver::max_admissible_duration(v, g, xi, xid, false, T) < T) continue;
        v.inertia << test::uniform(rng, 0.008, 0.02), 0.0005, 0.0, 0.0005, test::uniform(rng, 0.008, 0.02), 0.0,
            0.0, 0.0, test::uniform(rng, 0.015, 0.03);
        const VerticalCircularManeuver m(v, g, test::uniform(rng, -M_PI, M_PI), xi, xid, T,
                                         test::uniform(rng, 0.0, 5.0), random_target(rng));
        require_grasp_constraint(m);
        require_closed_forms_match_flatness(m);
        ++cases;
    }
}

TEST_CASE("Class II: xi(t) obeys eq. (13)", "[maneuver][class2]") {
    const VehicleParams v = default_vehicle();
    GripperParams g;
    const VerticalCircularManeuver m(v, g, 0.3, M_PI - g.beta - 0.1, -0.1, 0.5, 1.0, TargetMotion{});
    const double h = 1e-4;
    for (double t = 1.05; t < 1.45; t += 0.05) {
        const auto d = m.xi_derivatives(t);
        const double fd2 = (m.xi_derivatives(t + h)[0] - 2 * d[0] + m.xi_derivatives(t - h)[0]) / (h * h);
        REQUIRE(fd2 == Approx(d[2]).margin(1e-5));
        REQUIRE(g.rho * (d[1] * d[1] * std::sin(g.beta) + d[2] * std::cos(g.beta)) - v.gravity * std::sin(d[0] + g.beta) ==
                Approx(0.0).margin(1e-12));
    }
}

TEST_CASE("Class II: eq. (15) with the azimuth alpha for a symmetric quadrotor", "[maneuver][class2]") {
    // The paper prints (14)-(15) with beta where the derivation gives alpha: the torque
    // axis of a rotation in the gripper's vertical plane is (sin a, -cos a, 0) in B.
    const VehicleParams v = default_vehicle();
    GripperParams g;
    g.alpha = 0.5;
    const VerticalCircularManeuver m(v, g, 0.0, M_PI - g.beta - 0.1, 0.2, 0.5, 0.0, TargetMotion{});
    for (double t = 0.0; t <= 0.5; t += 0.1) {
        const auto d = m.xi_derivatives(t);
        const ManeuverInputs in = m.closed_form_inputs(t);
        const double u1 = v.mass * g.rho * (d[1] * d[1] * std::cos(g.beta) - d[2] * std::sin(g.beta)) -
                          v.mass * v.gravity * std::cos(d[0] + g.beta);
        const double j = d[2] * v.inertia(0, 0) / (2 * v.k_f * v.arm_length);
        const Eigen::Vector4d paper(u1 / (4 * v.k_f) + j * std::cos(g.alpha), u1 / (4 * v.k_f) + j * std::sin(g.alpha),
                                    u1 / (4 * v.k_f) - j * std::cos(g.alpha), u1 / (4 * v.k_f) - j * std::sin(g.alpha));
        REQUIRE(in.thrust == Approx(u1));
        for (int i = 0; i < 4; ++i) REQUIRE(in.rotor_speeds[i] * std::abs(in.rotor_speeds[i]) == Approx(paper[i]).epsilon(1e-9));
    }
}

TEST_CASE("Class II: hovering start stays hovering and the longest admissible duration is the bound", "[maneuver][class2]") {
    const VehicleParams v = default_vehicle();
    GripperParams g;
    const VerticalCircularManeuver hover(v, g, 0.0, M_PI - g.beta, 0.0, 0.5, 0.0, TargetMotion{});
    REQUIRE(hover.closed_form_inputs(0.5).thrust == Approx(v.mass * v.gravity));
    REQUIRE(hover.xi_derivatives(0.5)[1] == Approx(0.0).margin(1e-12));

    const double xi = M_PI - g.beta - 0.1, xid = -0.1;
    const double T = VerticalCircularManeuver::max_admissible_duration(v, g, xi, xid, true, 10.0);
    REQUIRE(T > 0.0);
    REQUIRE(T < 10.0);
    const VerticalCircularManeuver inside(v, g, 0.0, xi, xid, std::max(T * 0.999, g.grasp_time_min), 0.0, TargetMotion{});
    if (T * 0.999 >= g.grasp_time_min) REQUIRE(inside.respects_rotor_bounds());
    // Just past the returned duration a bound is crossed (thrust or a rotor speed).
    const double Tthrust = VerticalCircularManeuver::max_admissible_duration(v, g, xi, xid, false, 10.0);
    REQUIRE(Tthrust >= T);
    if (Tthrust > T * 1.01) {
        const VerticalCircularManeuver past(v, g, 0.0, xi, xid, std::max(T * 1.01, g.grasp_time_min), 0.0, TargetMotion{});
        REQUIRE_FALSE(past.respects_rotor_bounds());
    }
    REQUIRE_THROWS_AS(VerticalCircularManeuver(v, g, 0.0, xi, xid, Tthrust + 0.1, 0.0, TargetMotion{}), InvalidParameter);
    // The rejection names how long the thrust stays positive: the instant the admissible-
    // duration scan finds too (a separate integration from the start, on its own grid).
    for (const double xid_start : {xid, 2.0}) {  // 2 rad/s: eq. (13) blows up in finite time
        const double until = VerticalCircularManeuver::max_admissible_duration(v, g, xi, xid_start, false, 10.0);
        try {
            VerticalCircularManeuver(v, g, 0.0, xi, xid_start, std::max(until, g.grasp_time_min) + 0.1, 0.0,
                                     TargetMotion{});
            FAIL("a maneuver past its thrust loss was accepted");
        } catch (const InvalidParameter& e) {
            const std::string message = e.what();
            const std::string key = "stays positive for ";
            REQUIRE(message.find(key) != std::string::npos);
            CHECK(std::stod(message.substr(message.find(key) + key.size())) == Approx(until).epsilon(1e-5));
        }
    }
    g.beta = M_PI / 2;
    REQUIRE_THROWS_AS(VerticalCircularManeuver(v, g, 0.0, 0.5, 0.0, 0.5, 0.0, TargetMotion{}), InvalidParameter);
}
