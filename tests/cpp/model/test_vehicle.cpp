#include <catch2/catch.hpp>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/gripper.hpp"
#include "aerograsp/model/vehicle.hpp"
#include "test_support.hpp"

using namespace aerograsp;

TEST_CASE("allocation matches eq. (1) written out rotor by rotor", "[vehicle]") {
    const VehicleParams v = default_vehicle();
    std::mt19937 rng(7);
    for (int k = 0; k < 100; ++k) {
        const Eigen::Vector4d w(test::uniform(rng, 150, 900), test::uniform(rng, 150, 900),
                                test::uniform(rng, 150, 900), test::uniform(rng, 150, 900));
        const Eigen::Vector4d s = w.cwiseProduct(w);
        const Eigen::Vector4d expected(v.k_f * s.sum(), v.k_f * v.arm_length * (s[1] - s[3]),
                                       v.k_f * v.arm_length * (s[2] - s[0]), v.k_m * (s[0] - s[1] + s[2] - s[3]));
        const Eigen::Vector4d u = wrench_from_rotor_speeds(v, w);
        REQUIRE((u - expected).cwiseAbs().maxCoeff() < 1e-12);
        const Eigen::Vector4d back = rotor_speeds_from_wrench(v, u[0], u.tail<3>());
        REQUIRE((back - w).cwiseAbs().maxCoeff() < 1e-9);
        REQUIRE((allocation_matrix(v) * s - expected).cwiseAbs().maxCoeff() < 1e-12);
    }
}

TEST_CASE("default vehicle hovers with margin", "[vehicle]") {
    const VehicleParams v = default_vehicle();
    REQUIRE_NOTHROW(v.validate());
    REQUIRE(v.thrust_to_weight() >= 1.8);
    const double w = v.hover_rotor_speed();
    REQUIRE(4.0 * v.k_f * w * w == Approx(v.mass * v.gravity).epsilon(1e-12));
    REQUIRE(w > v.rotor_speed_min);
    REQUIRE(w < v.rotor_speed_max);
}

namespace {
std::string field_of(const VehicleParams& v) {
    try {
        v.validate();
    } catch (const InvalidParameter& e) {
        return e.field();
    }
    return "";
}
}  // namespace

TEST_CASE("invalid vehicle parameters name their field", "[vehicle]") {
    VehicleParams v = default_vehicle();
    v.mass = std::nan("");
    CHECK(field_of(v) == "vehicle.mass");
    v = default_vehicle();
    v.mass = -1.0;
    CHECK(field_of(v) == "vehicle.mass");
    v = default_vehicle();
    v.inertia(0, 0) = -0.01;
    CHECK(field_of(v) == "vehicle.inertia");
    v = default_vehicle();
    v.inertia(0, 1) = 0.001;  // not symmetric
    CHECK(field_of(v) == "vehicle.inertia");
    v = default_vehicle();
    v.rotor_speed_min = 900.0;
    CHECK(field_of(v) == "vehicle.rotor_speed_min");
    v = default_vehicle();
    v.mass = 3.0;  // weight above full thrust
    CHECK(field_of(v) == "vehicle.mass");
    v = default_vehicle();
    v.k_m = 0.0;
    CHECK(field_of(v) == "vehicle.k_m");
}

TEST_CASE("gripper geometry and validation", "[gripper]") {
    GripperParams g;
    g.alpha = 0.3;
    g.beta = 2.0;
    g.rho = 0.4;
    const Eigen::Vector3d r = g.offset_body();
    REQUIRE(r.norm() == Approx(0.4));
    REQUIRE(std::acos(r.z() / r.norm()) == Approx(2.0));
    REQUIRE(std::atan2(r.y(), r.x()) == Approx(0.3));
    // Eq. (4): velocity of O_G is the derivative of its position for a rotating body.
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Eigen::Vector3d w(0.3, -0.2, 0.5), v(1, 2, 3);
    const double h = 1e-6;
    const Eigen::Matrix3d Rh = R * Eigen::AngleAxisd(w.norm() * h, w.normalized()).toRotationMatrix();
    const Eigen::Vector3d fd = (g.position_world(v * h, Rh) - g.position_world(Eigen::Vector3d::Zero(), R)) / h;
    REQUIRE((fd - g.velocity_world(v, R, w)).norm() < 1e-5);

    g.rho = 0.0;
    REQUIRE_THROWS_AS(g.validate(), InvalidParameter);
    g.rho = 0.4;
    g.beta = 3.5;
    REQUIRE_THROWS_AS(g.validate(), InvalidParameter);
    g.beta = 2.0;
    g.grasp_time_min = -1.0;
    REQUIRE_THROWS_AS(g.validate(), InvalidParameter);
}
