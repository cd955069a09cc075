// Saturation-aware allocation (allocation.hpp) and the closed loop at the rotor limits.
#include <catch2/catch.hpp>

#include <random>

#include "aerograsp/errors.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/simulation/allocation.hpp"
#include "aerograsp/simulation/simulation.hpp"
#include "test_support.hpp"

using namespace aerograsp;

namespace {

// The wrench of squared rotor speeds s, from eq. (1) written out (not the library's matrix).
Eigen::Vector4d wrench_of_squared(const VehicleParams& v, const Eigen::Vector4d& s) {
    const double kf = v.k_f, l = v.arm_length, km = v.k_m;
    return {kf * s.sum(), kf * l * (s[1] - s[3]), kf * l * (s[2] - s[0]), km * (s[0] - s[1] + s[2] - s[3])};
}

// Largest |r - r_d| over the recorded rows (an independent reading of the record).
double recorded_tracking_error(const SimulationResult& s) {
    return (s.record.position - s.record.reference_position).rowwise().norm().maxCoeff();
}

}  // namespace

TEST_CASE("allocation: a producible wrench is produced exactly", "[allocation]") {
    const VehicleParams v = default_vehicle();
    const Allocation a = allocate_wrench(v, v.mass * v.gravity, Eigen::Vector3d(0.05, -0.03, 0.004));
    REQUIRE_FALSE(a.saturated);
    const Eigen::Vector4d u = wrench_of_squared(v, a.rotor_speeds.cwiseProduct(a.rotor_speeds));
    CHECK(u[0] == Approx(v.mass * v.gravity).epsilon(1e-12));
    CHECK(u[1] == Approx(0.05).epsilon(1e-12));
    CHECK(u[2] == Approx(-0.03).epsilon(1e-12));
    CHECK(u[3] == Approx(0.004).epsilon(1e-12));
}

TEST_CASE("allocation: at the limits roll/pitch is kept, then thrust, and yaw gives way first", "[allocation]") {
    const VehicleParams v = default_vehicle();
    const double lo = v.rotor_speed_min * v.rotor_speed_min, hi = v.rotor_speed_max * v.rotor_speed_max;
    const double max_thrust = 4.0 * v.k_f * hi, min_thrust = 4.0 * v.k_f * lo;
    std::mt19937 rng(14);
    int thrust_cut = 0, yaw_cut = 0, attitude_cut = 0;
    for (int i = 0; i < 2000; ++i) {
        const double thrust = test::uniform(rng, 0.5 * min_thrust, 1.1 * max_thrust);
        const Eigen::Vector3d torque(test::uniform(rng, -1.5, 1.5), test::uniform(rng, -1.5, 1.5),
                                     test::uniform(rng, -0.3, 0.3));
        const Allocation a = allocate_wrench(v, thrust, torque);
        const Eigen::Vector4d s = a.rotor_speeds.cwiseProduct(a.rotor_speeds);
        REQUIRE(s.minCoeff() >= lo * (1 - 1e-12));
        REQUIRE(s.maxCoeff() <= hi * (1 + 1e-12));
        const Eigen::Vector4d u = wrench_of_squared(v, s);
        // Roll/pitch alone spans (in squared speeds) |tau_x| / (k_f l) or |tau_y| / (k_f l)
        // between opposite rotors; when that fits in [lo, hi] it is produced exactly.
        const double spread = std::max(std::abs(torque.x()), std::abs(torque.y())) / (v.k_f * v.arm_length);
        if (spread <= hi - lo) {
            REQUIRE_FALSE(a.attitude_limited);
            CHECK(u[1] == Approx(torque.x()).margin(1e-9));
            CHECK(u[2] == Approx(torque.y()).margin(1e-9));
        } else {
            REQUIRE(a.attitude_limited);
            ++attitude_cut;
            // Scaled, never turned: the same direction in the roll/pitch plane.
            CHECK(std::abs(u[1] * torque.y() - u[2] * torque.x()) < 1e-9);
        }
        // Yaw is only ever reduced in magnitude, never reversed.
        CHECK(u[3] * torque.z() >= -1e-12);
        CHECK(std::abs(u[3]) <= std::abs(torque.z()) + 1e-12);
        if (!a.thrust_limited) CHECK(u[0] == Approx(thrust).epsilon(1e-9));
        thrust_cut += a.thrust_limited;
        yaw_cut += a.yaw_limited && !a.thrust_limited;
        // Nothing is given up when the wrench was producible.
        if (!a.saturated) CHECK((u - Eigen::Vector4d(thrust, torque.x(), torque.y(), torque.z())).norm() < 1e-9);
    }
    // The draws reach every branch.
    CHECK(thrust_cut > 100);
    CHECK(yaw_cut > 20);
    CHECK(attitude_cut > 20);
}

TEST_CASE("allocation: clamping distorts roll/pitch where the priorities keep it", "[allocation]") {
    const VehicleParams v = default_vehicle();
    const double thrust = 0.98 * 4.0 * v.k_f * v.rotor_speed_max * v.rotor_speed_max;  // near full thrust
    const Eigen::Vector3d torque(0.4, 0.0, 0.0);
    const Eigen::Vector4d kept = wrench_of_squared(v, allocate_wrench(v, thrust, torque).rotor_speeds.array().square());
    const Eigen::Vector4d clamped =
        wrench_of_squared(v, allocate_wrench(v, thrust, torque, AllocationMode::Clamp).rotor_speeds.array().square());
    CHECK(kept[1] == Approx(0.4).epsilon(1e-9));
    CHECK(clamped[1] < 0.75 * 0.4);
    CHECK(kept[0] < thrust);  // paid for with collective thrust
}

TEST_CASE("allocation: bad input names its field", "[allocation]") {
    const VehicleParams v = default_vehicle();
    CHECK_THROWS_AS(allocate_wrench(v, std::nan(""), Eigen::Vector3d::Zero()), InvalidParameter);
    CHECK_THROWS_AS(allocation_mode_from_string("mix", "allocation"), InvalidParameter);
}

// Issue 14, item 1: the minimum-time plans (rotor margin 0, default planner) under 20 ms
// motor lag stay within 0.3 m of the plan (with per-rotor clamping, (b) flew 1.8 m and
// 13 m off it), with 5 % mass error either way and sensor noise.
TEST_CASE("closed loop: minimum-time plans under motor lag and mass error do not diverge", "[simulation][allocation]") {
    for (const bool second : {false, true}) {
        const GraspProblem p = second ? test::paper_example_b() : test::paper_example_a();
        const PlanResult r = plan_grasp(p, PlannerOptions{});
        REQUIRE(r.feasible);
        for (const double mass_scale : {1.0, 1.05, 0.95}) {
            SimulationOptions o;
            o.model.motor_time_constant = 0.02;
            o.model.mass_scale = mass_scale;
            o.sensor_noise = mass_scale != 1.0;
            o.seed = 3;
            const SimulationResult s = simulate_plan(*r.plan, p.vehicle, p.gripper, o);
            INFO("example " << (second ? "b" : "a") << ", mass x" << mass_scale << ": tracking error "
                            << s.max_tracking_error << " m, saturated " << s.saturation_time << " s");
            CHECK(s.max_tracking_error <= 0.3);
            CHECK(recorded_tracking_error(s) <= 0.3);
            // Near the grasp, too: the gripper is at most a few centimetres off the target.
            CHECK(s.grasps[0].max_position_error <= 0.1);
        }
    }
}
