// Re-planning that survives motor lag (issue 14, item 3): the blended reference, the
// latency, the limit on the angular acceleration of adopted plans, and the closed loop with
// a heavier, lagging vehicle and noisy sensors.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "aerograsp/errors.hpp"
#include "aerograsp/replanning/reference_blend.hpp"
#include "aerograsp/replanning/replanner.hpp"
#include "aerograsp/replanning/replanning_simulation.hpp"
#include "test_support.hpp"

using namespace aerograsp;

namespace {

using test::closed_loop_planner;
using test::initial_plan_a;

ReplannerOptions replanner_options() {
    ReplannerOptions o;
    o.planner = closed_loop_planner();
    o.deadline = 10.0;  // no wall-clock dependence
    return o;
}

// An estimate 0.3 m/s off the plan's belief along x, made at t.
TargetEstimate wrong_estimate(const GraspPlan& plan, double t) {
    TargetEstimate e;
    e.time = t;
    e.position = plan.maneuver().target().position - plan.maneuver().target().velocity * (plan.grasp_start_time() - t);
    e.velocity = plan.maneuver().target().velocity + Eigen::Vector3d(0.3, 0.0, 0.0);
    return e;
}

double largest_difference(const FlatState& a, const FlatState& b) {
    return std::max({(a.position - b.position).norm(), (a.velocity - b.velocity).norm(),
                     (a.acceleration - b.acceleration).norm(), (a.jerk - b.jerk).norm(), (a.snap - b.snap).norm(),
                     std::abs(a.yaw - b.yaw), std::abs(a.yaw_rate - b.yaw_rate), std::abs(a.yaw_acc - b.yaw_acc)});
}

}  // namespace

TEST_CASE("blend: an adopted plan takes over continuously up to the snap", "[replanning][blend]") {
    const PlanResult& r0 = initial_plan_a();
    REQUIRE(r0.feasible);
    ReplannerOptions o = replanner_options();
    o.blend_time = 0.1;
    o.max_angular_acceleration = std::numeric_limits<double>::infinity();
    Replanner replanner(test::paper_example_a(), r0, o);
    const GraspPlan& first = *r0.plan;
    const double t = first.start_time() + 0.5 * first.transfer_in_duration();
    const FlatState before = replanner.reference(t);
    REQUIRE(replanner.replan(t, wrong_estimate(first, t)).decision == ReplanDecision::Adopted);
    const GraspPlan& second = replanner.plan();
    // The new plan differs from the old one in snap at t: without a blend the reference would jump there.
    REQUIRE((second.flat_state(t).snap - first.flat_state(t).snap).norm() > 1.0);
    // With the blend: continuous up to the snap at the adoption, and at the end of the window.
    constexpr double eps = 1e-9;  // the blended snap moves fast (5 w'(0) |snap difference|) but continuously
    CHECK(largest_difference(replanner.reference(t), before) < 1e-6);
    CHECK(largest_difference(replanner.reference(t + eps), first.flat_state(t + eps)) < 1e-4);
    CHECK(largest_difference(replanner.reference(t + 0.1 - eps), second.flat_state(t + 0.1 - eps)) < 1e-4);
    // After the window the reference is the new plan.
    CHECK(largest_difference(replanner.reference(t + 0.15), second.flat_state(t + 0.15)) < 1e-12);
    // Inside it, each derivative is the derivative of the one before (central differences,
    // an independent check of the blend's derivative formula).
    for (const double s : {0.01, 0.03, 0.05, 0.08}) {
        const double h = 1e-4;
        const FlatState a = replanner.reference(t + s - h), b = replanner.reference(t + s + h),
                        m = replanner.reference(t + s);
        CHECK(((b.position - a.position) / (2 * h) - m.velocity).norm() < 1e-5);
        CHECK(((b.velocity - a.velocity) / (2 * h) - m.acceleration).norm() < 1e-4);
        CHECK(((b.acceleration - a.acceleration) / (2 * h) - m.jerk).norm() < 1e-3);
        CHECK(((b.jerk - a.jerk) / (2 * h) - m.snap).norm() < 1e-1);
        CHECK(std::abs((b.yaw - a.yaw) / (2 * h) - m.yaw_rate) < 1e-5);
        CHECK(std::abs((b.yaw_rate - a.yaw_rate) / (2 * h) - m.yaw_acc) < 1e-3);
    }
}

TEST_CASE("blend: a re-plan with latency starts from the reference at t + latency", "[replanning][blend]") {
    const PlanResult& r0 = initial_plan_a();
    ReplannerOptions o = replanner_options();
    o.latency = 0.02;
    o.max_angular_acceleration = std::numeric_limits<double>::infinity();
    Replanner replanner(test::paper_example_a(), r0, o);
    const GraspPlan& first = *r0.plan;
    const double t = first.start_time() + 0.5 * first.transfer_in_duration();
    REQUIRE(replanner.replan(t, wrong_estimate(first, t)).decision == ReplanDecision::Adopted);
    CHECK(replanner.plan().start_time() == Approx(t + 0.02).margin(1e-12));
    // Until then the old plan is flown, unchanged.
    CHECK(largest_difference(replanner.reference(t + 0.01), first.flat_state(t + 0.01)) < 1e-12);
    const FlatState a = replanner.plan().flat_state(t + 0.02), b = first.flat_state(t + 0.02);
    CHECK((a.position - b.position).norm() < 1e-6);
    CHECK((a.jerk - b.jerk).norm() < 1e-6);
    // Bad values name their field.
    o.latency = -1.0;
    CHECK_THROWS_AS(Replanner(test::paper_example_a(), r0, o), InvalidParameter);
    o.latency = 0.0;
    o.blend_time = std::nan("");
    CHECK_THROWS_AS(Replanner(test::paper_example_a(), r0, o), InvalidParameter);
    o.blend_time = 0.1;
    o.max_angular_acceleration = 0.0;
    CHECK_THROWS_AS(Replanner(test::paper_example_a(), r0, o), InvalidParameter);
}

TEST_CASE("blend: a plan asking for more angular acceleration than allowed is not adopted", "[replanning][blend]") {
    const PlanResult& r0 = initial_plan_a();
    const GraspPlan& first = *r0.plan;
    const double t = first.start_time() + 0.5 * first.transfer_in_duration();
    ReplannerOptions o = replanner_options();
    o.max_angular_acceleration = std::numeric_limits<double>::infinity();
    Replanner free(test::paper_example_a(), r0, o);
    REQUIRE(free.replan(t, wrong_estimate(first, t)).decision == ReplanDecision::Adopted);
    // The peak |omega'| of the adopted plan up to its grasp, sampled finely (1 kHz).
    double peak = 0.0;
    for (double s = t; s <= free.plan().grasp_start_time(); s += 1e-3)
        peak = std::max(peak, flat_to_full_state(free.plan().flat_state(s), test::paper_example_a().vehicle).omega_dot.norm());
    double current = 0.0;
    for (double s = t; s <= first.grasp_start_time(); s += 1e-3)
        current = std::max(current, flat_to_full_state(first.flat_state(s), test::paper_example_a().vehicle).omega_dot.norm());
    REQUIRE(peak > current);  // the re-plan is the more aggressive one here
    o.max_angular_acceleration = 0.5 * (peak + current);
    Replanner limited(test::paper_example_a(), r0, o);
    const ReplanOutcome out = limited.replan(t, wrong_estimate(first, t));
    CHECK(out.decision == ReplanDecision::TooAggressive);
    CHECK(limited.plan().end_time() == first.end_time());
}

// Issue 14: with a 5 % heavier vehicle, 20 ms motor lag and sensor noise, re-planning used to
// grasp in 8 of the 90 runs of `bench_replan --closed-loop 5 --mismatch`; here two of them
// (one seed, a velocity error from the start and a change at 1 s) with the replanner of that
// benchmark: blended adoption and the angular-acceleration limit for lagging rotors.
TEST_CASE("closed loop: re-planning grasps with mass error, motor lag and sensor noise", "[replanning][simulation][blend]") {
    const GraspProblem p = test::paper_example_a();
    const PlanResult& r0 = initial_plan_a();
    for (const bool change : {false, true}) {
        ReplanningSimulationOptions o;
        o.replanner = replanner_options();
        o.simulation.model.mass_scale = 1.05;
        o.simulation.model.motor_time_constant = 0.02;
        // The lagging vehicle's settings of bench_replan --mismatch (docs/robustness.md): the
        // controller feeds the lag forward, the replanner refuses what lagging rotors cannot fly.
        o.simulation.controller.motor_time_constant = o.simulation.model.motor_time_constant;
        o.replanner.max_angular_acceleration = 25.0;
        o.simulation.sensor_noise = true;
        o.simulation.seed = 4;
        o.seed = 4;
        const Eigen::Vector3d dv(0.5, 0.0, 0.0);
        TargetTruth truth = target_truth_from_plan(*r0.plan, p.target.velocity + (change ? Eigen::Vector3d::Zero() : dv));
        if (change) {
            truth.change_time = r0.plan->start_time() + 1.0;
            truth.velocity_change = dv;
        }
        const ReplanningSimulationResult s = simulate_with_replanning(p, r0, truth, o);
        INFO((change ? "change at 1 s" : "from the start") << ": grasp error " << s.grasp.max_position_error << " m, "
                                                         << s.grasp.max_velocity_error << " m/s");
        CHECK(s.success);
        CHECK(s.max_snap_jump < 1e-6);  // the blend keeps the snap continuous at every adoption
        CHECK(s.max_reference_jump < 1e-6);
        // Judged independently from the record: |O_G - O_T| over the closure.
        double worst = 0.0;
        const double tg = s.final_plan->grasp_start_time();
        for (Eigen::Index i = 0; i < s.record.time.size(); ++i)
            if (s.record.time[i] >= tg && s.record.time[i] <= tg + p.gripper.grasp_time_min)
                worst = std::max(worst, (s.record.gripper.row(i) - s.record.target.row(i)).norm());
        CHECK(worst <= o.simulation.capture_position_tolerance);
    }
}
