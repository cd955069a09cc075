// Online re-planning (issue 6, item 3): the target estimator, the replanner and the
// closed-loop simulation with re-planning.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <functional>
#include <string>
#include <random>
#include <vector>

#include "aerograsp/errors.hpp"
#include "aerograsp/replanning/replanner.hpp"
#include "aerograsp/replanning/replanning_simulation.hpp"
#include "aerograsp/replanning/target_estimator.hpp"
#include "test_support.hpp"

using namespace aerograsp;

namespace {

using test::paper_example_a;  // default vehicle and gripper
using test::closed_loop_planner;
using test::initial_plan_a;

ReplannerOptions replanner_options() {
    ReplannerOptions o;
    o.planner = closed_loop_planner();
    o.deadline = 1e9;  // the tests judge plans, not speed: never reached, no wall-clock dependence
    return o;
}

// Batch least squares of p(t) = p0 + v t per axis over all measurements (normal
// equations of the 2-parameter line, written out): independent of the filter.
Eigen::Vector3d least_squares_velocity(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& z) {
    const double n = static_cast<double>(t.size());
    double st = 0.0, stt = 0.0;
    Eigen::Vector3d sz = Eigen::Vector3d::Zero(), stz = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < t.size(); ++i) {
        st += t[i];
        stt += t[i] * t[i];
        sz += z[i];
        stz += t[i] * z[i];
    }
    return (n * stz - st * sz) / (n * stt - st * st);
}

struct EstimatorRun {
    Eigen::Vector3d filter_velocity, least_squares_velocity;
    double velocity_std;  // sqrt of the filter's own vx variance
};

// 2 s of 50 Hz measurements (sigma 1 cm) of a target at constant velocity, the filter
// starting 0.5 m/s wrong.
EstimatorRun run_estimator(const TargetEstimatorOptions& options, unsigned seed, const Eigen::Vector3d& velocity) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.01);
    const Eigen::Vector3d p0(1.0, -2.0, 0.5);
    TargetEstimator f(options, 0.0, p0, velocity + Eigen::Vector3d(0.5, -0.5, 0.5));
    std::vector<double> ts;
    std::vector<Eigen::Vector3d> zs;
    for (int k = 0; k <= 100; ++k) {
        const double t = 0.02 * k;
        const Eigen::Vector3d z = p0 + velocity * t + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        f.predict(t - f.time());
        f.update(z);
        ts.push_back(t);
        zs.push_back(z);
    }
    return {f.velocity(), least_squares_velocity(ts, zs), std::sqrt(f.covariance()(3, 3))};
}

std::string field_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InvalidParameter& e) {
        return e.field();
    }
    return "";
}

// Independent rotor-speed check: the plan's flat outputs every 1 ms through the flatness
// map, against the rotor band the planner was asked to respect.
void require_rotor_bounds_at_1khz(const GraspPlan& plan, const VehicleParams& v, double margin) {
    const double span = v.rotor_speed_max - v.rotor_speed_min;
    const double lo = v.rotor_speed_min + margin * span, hi = v.rotor_speed_max - margin * span;
    const long n = static_cast<long>(std::floor(plan.total_time() / 1e-3));
    double lowest = 1e300, highest = -1e300;
    for (long k = 0; k <= n; ++k) {
        const Eigen::Vector4d w = flat_to_rotor_speeds(plan.flat_state(plan.start_time() + 1e-3 * k), v);
        lowest = std::min(lowest, w.minCoeff());
        highest = std::max(highest, w.maxCoeff());
    }
    INFO("rotor speeds in [" << lowest << ", " << highest << "], band [" << lo << ", " << hi << "]");
    REQUIRE(lowest >= lo - 1e-6 * hi);
    REQUIRE(highest <= hi + 1e-6 * hi);
}

}  // namespace

TEST_CASE("estimator: with q -> 0 it is the least-squares line fit", "[replanning][estimator]") {
    TargetEstimatorOptions o;
    o.process_noise = 1e-12;        // the constant-velocity model exactly
    o.initial_position_std = 1e3;   // and a prior too weak to matter
    o.initial_velocity_std = 1e3;
    o.maneuver_threshold = INFINITY;  // the plain Kalman filter
    for (unsigned seed = 1; seed <= 5; ++seed) {
        const EstimatorRun r = run_estimator(o, seed, {0.3, 1.0, -0.2});
        REQUIRE((r.filter_velocity - r.least_squares_velocity).norm() < 1e-6);
    }
}

TEST_CASE("estimator: converges to a constant velocity within the least-squares error", "[replanning][estimator]") {
    const Eigen::Vector3d v(0.0, 1.0, 0.0);
    double filter_sq = 0.0, ls_sq = 0.0, std_sum = 0.0;
    const int runs = 40;
    for (unsigned seed = 1; seed <= runs; ++seed) {
        const EstimatorRun r = run_estimator(TargetEstimatorOptions{}, seed, v);
        filter_sq += (r.filter_velocity - v).squaredNorm() / 3.0;
        ls_sq += (r.least_squares_velocity - v).squaredNorm() / 3.0;
        std_sum += r.velocity_std;
        REQUIRE((r.filter_velocity - v).norm() < 0.1);  // from 0.87 m/s wrong at the start
    }
    const double filter_rms = std::sqrt(filter_sq / runs), ls_rms = std::sqrt(ls_sq / runs);
    INFO("velocity rms error: filter " << filter_rms << " m/s, least squares " << ls_rms << " m/s, filter std "
                                       << std_sum / runs);
    // The default q lets the filter follow velocity changes, so it averages over a shorter
    // window than the 2 s batch fit: a bounded loss against the optimum, ...
    REQUIRE(filter_rms < 4.0 * ls_rms);
    REQUIRE(filter_rms < 0.03);
    // ... and its own covariance describes its error (within a factor 2 either way).
    REQUIRE(filter_rms < 2.0 * std_sum / runs);
    REQUIRE(filter_rms > 0.5 * std_sum / runs);
}

TEST_CASE("estimator: a velocity change is detected and followed while noise alone rarely triggers", "[replanning][estimator]") {
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.01);
    const Eigen::Vector3d v0(0, 1, 0), dv(0.35, 0.0, -0.35);
    TargetEstimator f(TargetEstimatorOptions{}, 0.0, {0, 0, 0.5}, v0);
    auto truth = [&](double t) {
        const Eigen::Vector3d p0(0, 0, 0.5);
        return t < 60.0 ? Eigen::Vector3d(p0 + v0 * t) : Eigen::Vector3d(p0 + v0 * 60.0 + (v0 + dv) * (t - 60.0));
    };
    int k = 0;
    for (; 0.02 * k < 60.0; ++k) {  // 60 s, 3000 measurements at constant velocity
        f.predict(0.02 * k - f.time());
        f.update(truth(0.02 * k) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    INFO("false alarms in 3000 measurements: " << f.maneuvers_detected());
    REQUIRE(f.maneuvers_detected() <= 1);
    REQUIRE((f.velocity() - v0).norm() < 0.01);
    const int before = f.maneuvers_detected();
    double detected_after = -1.0;
    for (; 0.02 * k < 61.0; ++k) {  // the change at 60 s, then 1 s of measurements
        f.predict(0.02 * k - f.time());
        f.update(truth(0.02 * k) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
        if (detected_after < 0.0 && f.maneuvers_detected() > before) detected_after = 0.02 * k - 60.0;
    }
    INFO("detected " << detected_after << " s after the change; velocity error after 1 s "
                     << (f.velocity() - v0 - dv).norm() << " m/s");
    REQUIRE(detected_after >= 0.0);
    REQUIRE(detected_after <= 0.2);
    REQUIRE((f.velocity() - v0 - dv).norm() < 0.02);
}

TEST_CASE("estimator: bad options and inputs are typed errors naming the field", "[replanning][estimator]") {
    TargetEstimatorOptions o;
    o.process_noise = 0.0;
    CHECK(field_of([&] { o.validate(); }) == "estimator.process_noise");
    o = TargetEstimatorOptions{};
    o.measurement_noise = std::nan("");
    CHECK(field_of([&] { TargetEstimator(o, 0.0, {0, 0, 0}, {0, 0, 0}); }) == "estimator.measurement_noise");
    TargetEstimator f(TargetEstimatorOptions{}, 0.0, {0, 0, 0}, {0, 0, 0});
    CHECK(field_of([&] { f.predict(-0.1); }) == "dt");
    CHECK(field_of([&] { f.update({0, std::nan(""), 0}); }) == "measurement");
    CHECK(field_of([&] { TargetEstimator(TargetEstimatorOptions{}, 0.0, {0, 0, INFINITY}, {0, 0, 0}); }) ==
          "estimator.position");
    CHECK(field_of([&] { (void)f.estimate_at(-1.0); }) == "t");
    o = TargetEstimatorOptions{};
    o.maneuver_threshold = 2.0;
    CHECK(field_of([&] { o.validate(); }) == "estimator.maneuver_threshold");
    o = TargetEstimatorOptions{};
    o.maneuver_window = 0;
    CHECK(field_of([&] { o.validate(); }) == "estimator.maneuver_window");
    // A huge outlier and a long prediction stay finite.
    f.update({1e12, -1e12, 1e12});
    f.predict(1e6);
    REQUIRE(f.position().allFinite());
    REQUIRE(f.velocity().allFinite());
    REQUIRE(f.covariance().allFinite());
}

TEST_CASE("replanner: the new reference continues the old one up to jerk", "[replanning]") {
    const GraspProblem p = paper_example_a();
    const PlanResult& r0 = initial_plan_a();
    REQUIRE(r0.feasible);
    Replanner replanner(p, r0, replanner_options());
    const double t = r0.plan->start_time() + 0.5 * r0.plan->transfer_in_duration();
    const FlatState before = replanner.plan().flat_state(t);
    TargetEstimate e;
    e.time = t;
    e.position = r0.plan->maneuver().target().position - Eigen::Vector3d(0, 1, 0) * (r0.plan->grasp_start_time() - t);
    e.velocity = Eigen::Vector3d(0.3, 1.0, 0.0);  // 0.3 m/s wrong along x
    const ReplanOutcome out = replanner.replan(t, e);
    REQUIRE(out.decision == ReplanDecision::Adopted);
    const FlatState after = replanner.plan().flat_state(t);
    REQUIRE((after.position - before.position).norm() <= 1e-6);
    REQUIRE((after.velocity - before.velocity).norm() <= 1e-6);
    REQUIRE((after.acceleration - before.acceleration).norm() <= 1e-6);
    REQUIRE((after.jerk - before.jerk).norm() <= 1e-6);
    REQUIRE(std::abs(after.yaw - before.yaw) <= 1e-6);
    REQUIRE(std::abs(after.yaw_rate - before.yaw_rate) <= 1e-6);
    // The grasp meets the target where the estimate puts it at the new grasp start.
    const GraspPlan& plan = replanner.plan();
    REQUIRE((plan.maneuver().target().position - e.position_at(plan.grasp_start_time())).norm() < 1e-9);
    REQUIRE((plan.maneuver().target().velocity - e.velocity).norm() < 1e-12);
    REQUIRE(plan.start_time() == Approx(t).margin(1e-12));
}

TEST_CASE("replanner: warm-started re-plans keep the rotor bounds (1 kHz check)", "[replanning]") {
    const GraspProblem p = paper_example_a();
    const PlanResult& r0 = initial_plan_a();
    const double margin = closed_loop_planner().rotor_speed_margin;
    require_rotor_bounds_at_1khz(*r0.plan, p.vehicle, margin);
    Replanner replanner(p, r0, replanner_options());
    // A sequence of re-plans 0.2 s apart, each for a target estimate wrong in a new way
    // (relative to the plan being flown): every plan adopted is checked.
    const Eigen::Vector3d errors[] = {{0.2, 0, 0}, {0, -0.2, 0}, {0, 0, 0.2}, {-0.15, 0.15, 0}, {0.1, 0.1, -0.1}};
    int adopted = 0;
    for (int i = 0; i < 5; ++i) {
        const GraspPlan& current = replanner.plan();
        const double t = r0.plan->start_time() + 0.2 * (i + 1);
        TargetEstimate e;
        e.time = t;
        e.position = current.maneuver().target().position -
                     current.maneuver().target().velocity * (current.grasp_start_time() - t);
        e.velocity = current.maneuver().target().velocity + errors[i];
        const ReplanOutcome out = replanner.replan(t, e);
        INFO("re-plan " << i << ": " << to_string(out.decision) << " " << out.reason);
        REQUIRE_FALSE(out.deadline_reached);
        if (out.decision != ReplanDecision::Adopted) continue;
        ++adopted;
        require_rotor_bounds_at_1khz(replanner.plan(), p.vehicle, margin);
    }
    REQUIRE(adopted >= 4);
    REQUIRE(replanner.adopted_count() == adopted);
}

TEST_CASE("replanner: keeps a plan that still grasps unless faster, and commits at the grasp", "[replanning]") {
    const GraspProblem p = paper_example_a();
    const PlanResult& r0 = initial_plan_a();
    Replanner replanner(p, r0, replanner_options());
    const GraspPlan& plan = *r0.plan;
    // The estimate the plan was made for: continuing it grasps, so only a faster plan replaces it.
    TargetEstimate exact;
    exact.time = plan.start_time();
    exact.position = plan.maneuver().target().position - p.target.velocity * (plan.grasp_start_time() - exact.time);
    exact.velocity = p.target.velocity;
    const double t = plan.start_time() + 0.4 * plan.transfer_in_duration();
    const ReplanOutcome out = replanner.replan(t, exact);
    REQUIRE(out.predicted_miss < 1e-9);
    INFO("replan reason: " << out.reason);
    // With the ground limit (issue 10) the minimal transfer from mid-flight may find no
    // duration that stays above the ground: the re-plan is then infeasible, and the plan
    // that still grasps is kept just the same.
    REQUIRE((out.decision == ReplanDecision::NotFaster || out.decision == ReplanDecision::Adopted ||
             out.decision == ReplanDecision::Infeasible));
    REQUIRE(replanner.plan().end_time() <= plan.end_time() + 1e-12);
    if (out.decision != ReplanDecision::Adopted) REQUIRE(replanner.plan().end_time() == plan.end_time());

    // Once the grasp has started the maneuver is committed.
    const double end_before = replanner.plan().end_time();
    TargetEstimate wrong = exact;
    wrong.velocity += Eigen::Vector3d(0.5, 0, 0);
    const ReplanOutcome late = replanner.replan(replanner.plan().grasp_start_time() + 0.01, wrong);
    REQUIRE(late.decision == ReplanDecision::Committed);
    REQUIRE(replanner.plan().end_time() == end_before);

    CHECK(field_of([&] { replanner.replan(std::nan(""), exact); }) == "t");
    CHECK(field_of([&] { replanner.replan(plan.start_time() - 1.0, exact); }) == "t");
    wrong.velocity.x() = INFINITY;
    CHECK(field_of([&] { replanner.replan(t, wrong); }) == "estimate.velocity");
    ReplannerOptions bad = replanner_options();
    bad.max_evaluations = 0;
    CHECK(field_of([&] { Replanner(p, r0, bad); }) == "replanner.max_evaluations");
    PlanResult infeasible;
    CHECK(field_of([&] { Replanner(p, infeasible, replanner_options()); }) == "initial");
}

TEST_CASE("replanner: at the deadline the best plan found so far is judged", "[replanning]") {
    const GraspProblem p = paper_example_a();
    const PlanResult& r0 = initial_plan_a();
    ReplannerOptions o = replanner_options();
    o.deadline = 1e-9;  // spent by the first evaluation: the current parameters, re-evaluated
    Replanner replanner(p, r0, o);
    const double t = r0.plan->start_time() + 0.5 * r0.plan->transfer_in_duration();
    TargetEstimate e;  // the target is elsewhere: the current plan would miss it
    e.time = t;
    e.position = {0.2, -1.0, 0.5};
    e.velocity = {0.5, 1.0, 0.0};
    const ReplanOutcome out = replanner.replan(t, e);
    REQUIRE(out.deadline_reached);
    REQUIRE(out.evaluations == 1);
    // That one evaluation is the current maneuver re-timed for the estimate; if it is
    // feasible it is adopted (continuing would miss), and it grasps the estimated target.
    REQUIRE(out.predicted_miss > o.position_tolerance);
    if (out.decision == ReplanDecision::Adopted) {
        const GraspPlan& adopted = replanner.plan();
        const double tg = adopted.grasp_start_time();
        CHECK((adopted.maneuver().target().position - e.position_at(tg)).norm() < 1e-9);
        CHECK(replanner.parameters().zeta_g == r0.parameters.zeta_g);
    } else {
        CHECK(out.decision == ReplanDecision::Infeasible);
        CHECK(replanner.plan().end_time() == r0.plan->end_time());
    }
    // The planner's own budget: spent at once, the initial guess's plan is returned.
    PlannerOptions po;
    po.maneuvers = {ManeuverKind::Vertical};
    po.time_budget_s = 1e-9;
    const PlanResult cut = plan_grasp(p, po);
    CHECK(cut.time_budget_spent);
    REQUIRE(cut.candidates.size() == 1);
    CHECK(cut.candidates[0].evaluations == 1);
    po.time_budget_s = std::numeric_limits<double>::infinity();  // the default: no budget
    po.global_strategy = GlobalStrategy::None;
    po.polish_extra_control_points = 0;
    const PlanResult full = plan_grasp(p, po);
    CHECK_FALSE(full.time_budget_spent);
    CHECK(full.candidates[0].evaluations > 1);
    po.time_budget_s = 0.0;
    CHECK(field_of([&] { plan_grasp(p, po); }) == "planner.time_budget_s");
}

namespace {

ReplanningSimulationOptions closed_loop_options() {
    ReplanningSimulationOptions o;
    o.replanner = replanner_options();
    o.seed = 11;
    return o;
}

ReplanningSimulationResult fly(const TargetTruth& truth, bool replanning = true) {
    ReplanningSimulationOptions o = closed_loop_options();
    o.replanning = replanning;
    // The sinking directions below (-z at 0.5 m/s) take the target from 0.478 m under z = 0
    // before the grasp: these flights happen over a ground 5 m lower (a pit), so that every
    // direction is a target the gripper may reach (issue 10's ground limit).
    GraspProblem problem = paper_example_a();
    problem.limits.ground = -5.0;
    return simulate_with_replanning(problem, initial_plan_a(), truth, o);
}

// Independent judge from the record alone: |O_G - O_T| over the closure of the plan flown.
double recorded_grasp_error(const ReplanningSimulationResult& s, double closure_time) {
    double worst = 0.0;
    const double tg = s.final_plan->grasp_start_time();
    for (Eigen::Index i = 0; i < s.record.time.size(); ++i)
        if (s.record.time[i] >= tg && s.record.time[i] <= tg + closure_time)
            worst = std::max(worst, (s.record.gripper.row(i) - s.record.target.row(i)).norm());
    return worst;
}

const Eigen::Vector3d kDirections[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},  {0, -1, 0}, {0, 0, 1},
                                       {0, 0, -1}, {1, 1, 0}, {-1, -1, 0}, {1, -1, 1}};

}  // namespace

TEST_CASE("closed loop: without re-planning a 0.5 m/s velocity error misses", "[replanning][simulation]") {
    const PlanResult& r0 = initial_plan_a();
    const TargetTruth truth = target_truth_from_plan(*r0.plan, paper_example_a().target.velocity + Eigen::Vector3d(0.5, 0, 0));
    const ReplanningSimulationResult s = fly(truth, false);
    REQUIRE_FALSE(s.success);
    REQUIRE(s.grasp.max_position_error > 0.5);
    REQUIRE(s.replans.empty());
}

TEST_CASE("closed loop: re-planning grasps when the true velocity is 0.5 m/s off", "[replanning][simulation]") {
    const GraspProblem p = paper_example_a();
    const PlanResult& r0 = initial_plan_a();
    for (const Eigen::Vector3d& d : kDirections) {
        const Eigen::Vector3d dv = 0.5 * d.normalized();
        const ReplanningSimulationResult s = fly(target_truth_from_plan(*r0.plan, p.target.velocity + dv));
        INFO("dv " << dv.transpose() << ": grasp error " << s.grasp.max_position_error << " m, "
                   << s.grasp.max_velocity_error << " m/s, " << s.replans.size() << " re-plans");
        REQUIRE(s.success);
        REQUIRE(recorded_grasp_error(s, p.gripper.grasp_time_min) <= 0.02);
        REQUIRE(s.max_reference_jump <= 1e-6);
        REQUIRE(s.replans.size() >= 50);  // >= 50 Hz over the transfer in
    }
}

TEST_CASE("closed loop: re-planning grasps when the velocity changes by 0.5 m/s at 1 s", "[replanning][simulation]") {
    const GraspProblem p = paper_example_a();
    const PlanResult& r0 = initial_plan_a();
    for (const Eigen::Vector3d& d : kDirections) {
        TargetTruth truth = target_truth_from_plan(*r0.plan, p.target.velocity);
        truth.change_time = r0.plan->start_time() + 1.0;
        truth.velocity_change = 0.5 * d.normalized();
        const ReplanningSimulationResult s = fly(truth);
        INFO("dv " << truth.velocity_change.transpose() << " at 1 s: grasp error " << s.grasp.max_position_error
                   << " m, " << s.grasp.max_velocity_error << " m/s");
        REQUIRE(s.success);
        REQUIRE(recorded_grasp_error(s, p.gripper.grasp_time_min) <= 0.02);
        REQUIRE(s.max_reference_jump <= 1e-6);
    }
}

TEST_CASE("closed-loop re-planning options are validated by name", "[replanning][simulation]") {
    ReplanningSimulationOptions o;
    o.measurement_rate = 0.0;
    CHECK(field_of([&] { o.validate(); }) == "replanning.measurement_rate");
    o = ReplanningSimulationOptions{};
    o.replan_rate = 1e4;
    CHECK(field_of([&] { o.validate(); }) == "replanning.replan_rate");
    o = ReplanningSimulationOptions{};
    o.measurement_noise = -1.0;
    CHECK(field_of([&] { o.validate(); }) == "replanning.measurement_noise");
    o = ReplanningSimulationOptions{};
    o.estimator.initial_velocity_std = 0.0;
    CHECK(field_of([&] { o.validate(); }) == "estimator.initial_velocity_std");
    TargetTruth truth;
    truth.change_time = std::nan("");
    CHECK(field_of([&] { truth.validate(); }) == "truth.change_time");
}
