#include <catch2/catch.hpp>

#include <cmath>

#include "aerograsp/errors.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/simulation/simulation.hpp"
#include "test_support.hpp"

using namespace aerograsp;

namespace {

GraspProblem paper_example(bool second) { return second ? test::paper_example_b() : test::paper_example_a(); }

GraspPlan plan_of(const GraspProblem& p, double margin) {
    PlannerOptions o;
    o.max_evaluations = 80;
    o.global_time_budget_s = 1e9;  // the evaluation budget alone ends the global stage: no wall clock
    o.rotor_speed_margin = margin;
    PlanResult r = plan_grasp(p, o);
    REQUIRE(r.feasible);
    return *r.plan;
}

// Independent judge of the recorded grasp: |O_G - O_T| from the record's own columns.
double recorded_grasp_error(const SimulationResult& s, const GraspPlan& plan, const GripperParams& g) {
    double worst = 0.0;
    for (Eigen::Index i = 0; i < s.record.time.size(); ++i) {
        const double t = s.record.time[i];
        if (t < plan.grasp_start_time() || t > plan.grasp_start_time() + g.grasp_time_min) continue;
        const Eigen::Vector3d target = plan.maneuver().target().position +
                                       plan.maneuver().target().velocity * (t - plan.grasp_start_time());
        worst = std::max(worst, (s.record.gripper.row(i).transpose() - target).norm());
    }
    return worst;
}

}  // namespace

TEST_CASE("simulator: hover holds and constant thrust matches the analytic climb", "[simulation]") {
    const VehicleParams v = default_vehicle();
    RigidBodyState x;
    x.position = {1, 2, 3};
    const Eigen::Vector4d hover = Eigen::Vector4d::Constant(v.hover_rotor_speed());
    QuadrotorSimulator sim(v, SimulatorOptions{}, x, hover);
    for (int k = 0; k < 1000; ++k) sim.step(hover, 1e-3);
    REQUIRE((sim.state().position - x.position).norm() < 1e-9);

    // 10 % more thrust on every rotor: z(t) = z0 + a t^2 / 2 with a = 0.1 g, no rotation.
    const Eigen::Vector4d climb = hover * std::sqrt(1.1);
    QuadrotorSimulator up(v, SimulatorOptions{}, x, climb);
    for (int k = 0; k < 2000; ++k) up.step(climb, 1e-3);
    REQUIRE(up.state().position.z() == Approx(3.0 + 0.5 * 0.1 * v.gravity * 4.0).epsilon(1e-9));
    REQUIRE((up.state().attitude - Eigen::Matrix3d::Identity()).norm() < 1e-12);
}

TEST_CASE("simulator: first-order motor lag", "[simulation]") {
    const VehicleParams v = default_vehicle();
    SimulatorOptions o;
    o.motor_time_constant = 0.02;
    QuadrotorSimulator sim(v, o, RigidBodyState{}, Eigen::Vector4d::Constant(400.0));
    for (int k = 0; k < 20; ++k) sim.step(Eigen::Vector4d::Constant(800.0), 1e-3);
    // After one time constant the speed has covered 1 - 1/e of the step.
    REQUIRE(sim.rotor_speeds()[0] == Approx(800.0 - 400.0 * std::exp(-1.0)).epsilon(1e-6));
}

TEST_CASE("controller alone recovers hover from a 30 degree tilt", "[simulation][controller]") {
    const VehicleParams v = default_vehicle();
    RigidBodyState x;
    x.position = {0, 0, 2};
    x.attitude = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    FlatState hover;
    hover.position = {0, 0, 2};
    const GeometricController c(v);
    QuadrotorSimulator sim(v, SimulatorOptions{}, x, Eigen::Vector4d::Constant(v.hover_rotor_speed()));
    Eigen::Vector3d integral = Eigen::Vector3d::Zero();
    double lowest = 2.0;
    for (int k = 0; k < 4000; ++k) {  // 4 s at 1 kHz
        const ControlOutput u = c.compute(sim.state(), hover, integral);
        integral = c.integrate_position_error(integral, sim.state().position - hover.position, 1e-3);
        sim.step(u.rotor_speeds, 1e-3);
        lowest = std::min(lowest, sim.state().position.z());
    }
    REQUIRE((sim.state().position - hover.position).norm() < 0.01);
    REQUIRE(std::acos(std::min(1.0, sim.state().attitude(2, 2))) < 0.01);
    REQUIRE(sim.state().omega.norm() < 0.01);
    REQUIRE(lowest > 1.8);  // it never dropped more than 20 cm while recovering
}

TEST_CASE("nominal closed loop grasps in both paper examples within 1 cm", "[simulation]") {
    for (const bool second : {false, true}) {
        const GraspProblem p = paper_example(second);
        const GraspPlan plan = plan_of(p, 0.0);
        const SimulationResult s = simulate_plan(plan, p.vehicle, p.gripper);
        REQUIRE(s.success);
        REQUIRE(s.grasps.size() == 1);
        REQUIRE(s.grasps[0].max_position_error <= 0.01);
        REQUIRE(recorded_grasp_error(s, plan, p.gripper) <= 0.01);
        REQUIRE(s.record.rotor_speeds.maxCoeff() <= p.vehicle.rotor_speed_max);
        REQUIRE(s.record.rotor_speeds.minCoeff() >= p.vehicle.rotor_speed_min);
    }
}

TEST_CASE("closed loop still grasps with 5% mass error, 20 ms motor lag and sensor noise", "[simulation]") {
    for (const bool second : {false, true}) {
        const GraspProblem p = paper_example(second);
        const GraspPlan plan = plan_of(p, 0.1);  // 10 % of the rotor range kept for feedback
        for (const double mass_scale : {1.05, 0.95}) {
            SimulationOptions o;
            o.model.mass_scale = mass_scale;
            o.model.motor_time_constant = 0.02;
            o.sensor_noise = true;
            o.seed = 7;
            const SimulationResult s = simulate_plan(plan, p.vehicle, p.gripper, o);
            INFO("example " << (second ? "b" : "a") << ", mass x" << mass_scale << ": grasp error "
                            << s.grasps[0].max_position_error << " m, " << s.grasps[0].max_velocity_error << " m/s");
            REQUIRE(s.success);
            REQUIRE(recorded_grasp_error(s, plan, p.gripper) <= o.capture_position_tolerance);
        }
    }
}

TEST_CASE("a flight that goes below the ground fails, from the first instant it is below", "[simulation][envelope]") {
    const GraspProblem p = paper_example(false);
    const GraspPlan plan = plan_of(p, 0.0);
    SimulationOptions o;
    o.record_rate = o.control_rate;  // every controller step recorded: the record sees what the judge saw
    // The record's own lowest heights, O_G outside the closures only (there it is at the target).
    const auto lowest = [&](const SimulationResult& s, double ground, double* first_below) {
        double body = 1e9, gripper = 1e9;
        *first_below = -1.0;
        for (Eigen::Index i = 0; i < s.record.time.size(); ++i) {
            const bool closure = s.record.phase[i] == static_cast<int>(Phase::Grasp);
            const double zb = s.record.position(i, 2) - ground, zg = s.record.gripper(i, 2) - ground;
            body = std::min(body, zb);
            if (!closure) gripper = std::min(gripper, zg);
            if (*first_below < 0.0 && (zb < 0.0 || (!closure && zg < 0.0))) *first_below = s.record.time[i];
        }
        return std::pair<double, double>{body, gripper};
    };
    const SimulationResult nominal = simulate_plan(plan, p.vehicle, p.gripper, o);
    double first = 0.0;
    const auto [body, gripper] = lowest(nominal, 0.0, &first);
    REQUIRE(nominal.success);
    CHECK_FALSE(nominal.ground_contact_time);
    CHECK(first < 0.0);
    CHECK(nominal.min_body_height == Approx(body).margin(1e-12));
    CHECK(nominal.min_gripper_height == Approx(gripper).margin(1e-12));

    o.ground = std::min(body, gripper) + 0.05;  // 5 cm above the flight's lowest point
    const SimulationResult grounded = simulate_plan(plan, p.vehicle, p.gripper, o);
    const auto low = lowest(grounded, o.ground, &first);
    REQUIRE(first >= 0.0);
    CHECK(grounded.grasps[0].success);  // the grasp held ...
    CHECK_FALSE(grounded.success);      // ... and the flight still failed
    REQUIRE(grounded.ground_contact_time);
    CHECK(*grounded.ground_contact_time == Approx(first).margin(1e-9));
    CHECK(grounded.min_body_height == Approx(low.first).margin(1e-12));
}

TEST_CASE("simulation options are validated by name", "[simulation]") {
    auto field_of = [](const SimulationOptions& o) {
        try {
            o.validate();
        } catch (const InvalidParameter& e) {
            return e.field();
        }
        return std::string();
    };
    SimulationOptions o;
    o.physics_rate = 100.0;
    CHECK(field_of(o) == "simulation.physics_rate");
    o = SimulationOptions{};
    o.physics_rate = 2.0 * kMaxPhysicsRate;
    CHECK(field_of(o) == "simulation.physics_rate");
    o = SimulationOptions{};
    o.physics_rate = kMaxPhysicsRate;  // the bound itself, 100 physics steps per control step
    CHECK(field_of(o).empty());
    o = SimulationOptions{};
    o.hold_time = kMaxHoldTime * 1.01;
    CHECK(field_of(o) == "simulation.hold_time");
    o = SimulationOptions{};
    o.model.motor_time_constant = -0.01;
    CHECK(field_of(o) == "simulation.motor_time_constant");
    o = SimulationOptions{};
    o.model.mass_scale = 0.0;
    CHECK(field_of(o) == "simulation.mass_scale");
    o = SimulationOptions{};
    o.noise.position = std::nan("");
    CHECK(field_of(o) == "simulation.noise.position");
    o = SimulationOptions{};
    o.capture_position_tolerance = 0.0;
    CHECK(field_of(o) == "simulation.capture_position_tolerance");
    o = SimulationOptions{};
    GeometricControllerGains g;
    g.attitude.x() = -1.0;
    o.gains = g;
    CHECK(field_of(o) == "controller.attitude");
    o = SimulationOptions{};
    o.ground = std::nan("");
    CHECK(field_of(o) == "simulation.ground");
}
