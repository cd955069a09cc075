// The flight envelope (issue 10): the check finds the true extrema, Algorithm 2 and the
// planner honour every limit. Every quantity is re-derived here from the sampled flat
// outputs with its own formulas (attitude from CONVENTIONS.md's construction, body rates by
// central differences of it), never with the library's envelope or flatness code.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "aerograsp/model/approach_check.hpp"
#include "aerograsp/model/envelope_check.hpp"
#include "aerograsp/planning/paper_examples.hpp"
#include "aerograsp/planning/plan_envelope.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/replanning/replanner.hpp"
#include "aerograsp/transfer/transfer.hpp"
#include "independent_checker.hpp"
#include "test_support.hpp"

using namespace aerograsp;
using independent::attitude_of;
using test::uniform;

namespace {


// The envelope quantities at one flat state, independently: heights, speed, tilt,
// accelerations, jerk, and the body rate from a central difference of the attitude.
struct Independent {
    double body_z, gripper_z, speed, tilt, horizontal, up, down, rate, jerk;
    Eigen::Vector3d position;
};

Independent independent_values(const FlatState& s, const VehicleParams& v, const Eigen::Vector3d& rg) {
    const double h = 1e-5;
    auto R_at = [&](double tau) {
        const Eigen::Vector3d a = s.acceleration + tau * s.jerk + 0.5 * tau * tau * s.snap;
        return attitude_of(a, s.yaw + tau * s.yaw_rate + 0.5 * tau * tau * s.yaw_acc, v.gravity);
    };
    const Eigen::Matrix3d R = R_at(0.0);
    const Eigen::Matrix3d dR = (R_at(h) - R_at(-h)) / (2 * h);
    const Eigen::Matrix3d W = R.transpose() * dR;
    const Eigen::Vector3d omega(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
    Independent q;
    q.position = s.position;
    q.body_z = s.position.z();
    q.gripper_z = (s.position + R * rg).z();
    q.speed = s.velocity.norm();
    q.tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
    q.horizontal = std::hypot(s.acceleration.x(), s.acceleration.y());
    q.up = s.acceleration.z();
    q.down = -s.acceleration.z();
    q.rate = omega.norm();
    q.jerk = s.jerk.norm();
    return q;
}

// Worst excess over each limit on a 1 kHz grid (plus the end): rates relative to their
// bound, positions in m. Returns the largest, naming it in `which`.
double worst_excess_1khz(const TransferTrajectory& tr, const VehicleParams& v, const FlightLimits& l,
                         const Eigen::Vector3d& rg, std::string* which) {
    double worst = -1e9;
    auto consider = [&](double excess, const char* name) {
        if (excess > worst) worst = excess, *which = name;
    };
    const int n = static_cast<int>(std::ceil(tr.duration() * 1000.0));
    for (int i = 0; i <= n; ++i) {
        const Independent q = independent_values(tr.evaluate(std::min(i * 1e-3, tr.duration())), v, rg);
        consider(l.ground + l.ground_clearance - q.body_z, "ground_clearance");
        consider(l.ground - q.gripper_z, "ground (gripper)");
        consider(((l.geofence_min - q.position).cwiseMax(q.position - l.geofence_max)).maxCoeff(), "geofence");
        consider(q.speed / l.max_speed - 1.0, "max_speed");
        consider(q.tilt / l.max_tilt - 1.0, "max_tilt");
        consider(q.horizontal / l.max_horizontal_acceleration - 1.0, "max_horizontal_acceleration");
        consider(q.up / l.max_vertical_acceleration_up - 1.0, "max_vertical_acceleration.up");
        consider(q.down / l.max_vertical_acceleration_down - 1.0, "max_vertical_acceleration.down");
        consider(q.rate / l.max_body_rate - 1.0, "max_body_rate");
        consider(q.jerk / l.max_jerk - 1.0, "max_jerk");
    }
    return worst;
}

// Heights 0.6-3.0 m: low enough that the ground binds.
FlatState random_state(std::mt19937& rng, double speed, double acc, double jerk) {
    return test::random_flat_state(rng, speed, acc, jerk, 0.6, 3.0);
}

// A random envelope around the states (they must lie inside it): some limits on, some off.
FlightLimits random_limits(std::mt19937& rng, int trial) {
    FlightLimits l;
    l.ground = uniform(rng, -0.3, 0.2);
    l.ground_clearance = uniform(rng, 0.0, 0.3);
    if (trial % 3 == 0) l.max_tilt = uniform(rng, 0.5, 1.0);
    if (trial % 4 == 1) l.max_speed = uniform(rng, 4.0, 8.0);
    if (trial % 5 == 2) l.max_horizontal_acceleration = uniform(rng, 6.0, 10.0);
    if (trial % 5 == 3) l.max_vertical_acceleration_up = uniform(rng, 4.0, 8.0);
    if (trial % 5 == 4) l.max_vertical_acceleration_down = uniform(rng, 4.0, 8.0);
    if (trial % 6 == 5) l.max_body_rate = uniform(rng, 3.0, 6.0);
    if (trial % 7 == 6) l.max_jerk = uniform(rng, 40.0, 80.0);
    if (trial % 4 == 2) l.geofence_min = {-6, -6, -1}, l.geofence_max = {6, 6, 4.5};
    return l;
}

}  // namespace

TEST_CASE("envelope check: its peaks are the true extrema (vs 100 kHz independent sampling)", "[envelope]") {
    std::mt19937 rng(11);
    const VehicleParams v = default_vehicle();
    const GripperParams g;
    const Eigen::Vector3d rg = g.offset_body();
    FlightLimits l;  // every quantity gets its exact peak, whether bounded or not
    l.geofence_min = {-10, -10, -10}, l.geofence_max = {10, 10, 10};
    EnvelopeOptions o;
    o.exact_peaks = true;
    for (int trial = 0; trial < 20; ++trial) {
        const FlatState a = random_state(rng, 2.0, 3.0, 3.0), b = random_state(rng, 2.0, 3.0, 3.0);
        const TransferTrajectory tr(a, b, uniform(rng, 1.0, 4.0));
        const EnvelopeReport r = check_flight_envelope(tr.position_polynomial(), tr.yaw_polynomial(), v, l, rg, o);
        double low_body = 1e9, low_gripper = 1e9, speed = 0, tilt = 0, rate = 0, jerk = 0, up = -1e9;
        const int n = static_cast<int>(tr.duration() * 100000);
        for (int i = 0; i <= n; ++i) {
            const Independent q = independent_values(tr.evaluate(tr.duration() * i / n), v, rg);
            low_body = std::min(low_body, q.body_z);
            low_gripper = std::min(low_gripper, q.gripper_z);
            speed = std::max(speed, q.speed);
            tilt = std::max(tilt, q.tilt);
            rate = std::max(rate, q.rate);
            jerk = std::max(jerk, q.jerk);
            up = std::max(up, q.up);
        }
        const auto peak = [&](EnvelopeQuantity q) { return r.peaks[static_cast<int>(q)]; };
        INFO("trial " << trial);
        CHECK(std::abs((l.lowest_body_height() - peak(EnvelopeQuantity::BodyHeight)) - low_body) < 1e-6);
        CHECK(std::abs((l.ground - peak(EnvelopeQuantity::GripperHeight)) - low_gripper) < 1e-6);
        CHECK(std::abs(peak(EnvelopeQuantity::Speed) - speed) < 1e-6 * std::max(1.0, speed));
        CHECK(std::abs(peak(EnvelopeQuantity::Tilt) - tilt) < 1e-6);
        CHECK(std::abs(peak(EnvelopeQuantity::VerticalAccelerationUp) - up) < 1e-6 * std::max(1.0, std::abs(up)));
        // Jerk is continuous at the knots only up to the round-off of the two pieces' polynomials.
        CHECK(std::abs(peak(EnvelopeQuantity::Jerk) - jerk) < 1e-4 * std::max(1.0, jerk));
        CHECK(std::abs(peak(EnvelopeQuantity::BodyRate) - rate) < 1e-4 * std::max(1.0, rate));  // finite differences
    }
}

TEST_CASE("envelope check of degree-5 (snap-continuous) transfers: what it passes stays above ground (vs 100 kHz)",
          "[envelope][snap_continuous]") {
    // Without motion limits the check clears whole pieces by the Bernstein hull of their
    // position; the snap-continuous transfers' degree 5 takes the general hull.
    std::mt19937 rng(23);
    const VehicleParams v = default_vehicle();
    const Eigen::Vector3d rg = GripperParams{}.offset_body();
    int passed = 0, refused = 0;
    for (int trial = 0; trial < 30; ++trial) {
        FlatState a = random_state(rng, 2.0, 3.0, 3.0), b = random_state(rng, 2.0, 3.0, 3.0);
        a.snap = Eigen::Vector3d(uniform(rng, -8, 8), uniform(rng, -8, 8), uniform(rng, -4, 4));
        const TransferTrajectory tr(a, b, uniform(rng, 1.0, 4.0), minimal_transfer_shape(true));
        REQUIRE(tr.position_spline().degree() == 5);
        double low_body = 1e9, low_gripper = 1e9;
        const int n = static_cast<int>(tr.duration() * 100000);
        for (int i = 0; i <= n; ++i) {
            const Independent q = independent_values(tr.evaluate(tr.duration() * i / n), v, rg);
            low_body = std::min(low_body, q.body_z);
            low_gripper = std::min(low_gripper, q.gripper_z);
        }
        FlightLimits l;
        l.ground = std::min(low_body - l.ground_clearance, low_gripper) + uniform(rng, -0.2, 0.2);
        const bool below = low_body < l.lowest_body_height() - 1e-9 || low_gripper < l.ground - 1e-9;
        const EnvelopeReport r = check_flight_envelope(tr.position_polynomial(), tr.yaw_polynomial(), v, l, rg, {});
        INFO("trial " << trial << ": ground " << l.ground << ", lowest body " << low_body << ", gripper " << low_gripper);
        if (below) {
            CHECK_FALSE(r.feasible);
            ++refused;
        } else if (r.feasible) {
            ++passed;
        }
    }
    CHECK(passed >= 5);
    CHECK(refused >= 5);
}

TEST_CASE("Algorithm 2 with an envelope: an independent 1 kHz check finds no limit exceeded", "[envelope][algorithm2]") {
    std::mt19937 rng(5);
    const VehicleParams v = default_vehicle();
    const Eigen::Vector3d rg = GripperParams{}.offset_body();
    int feasible = 0, bound_by_envelope = 0;
    for (int trial = 0; trial < 40; ++trial) {
        const FlightLimits l = random_limits(rng, trial);
        FlatState a = random_state(rng, 2.0, 2.0, 2.0), b = random_state(rng, 2.0, 2.0, 2.0);
        a.position.z() = std::max(a.position.z(), l.lowest_body_height() + 0.5);
        b.position.z() = std::max(b.position.z(), l.lowest_body_height() + 0.5);
        TransferOptions free, limited;
        limited.envelope = TransferEnvelope{l, rg};
        const TransferResult unconstrained = plan_transfer(a, b, v, free);
        const TransferResult r = plan_transfer(a, b, v, limited);
        INFO("trial " << trial << ": " << r.reason);
        if (!r.feasible()) {
            CHECK(!r.binding.empty());  // an infeasible transfer names what bound it
            continue;
        }
        ++feasible;
        std::string which;
        const double excess = worst_excess_1khz(*r.trajectory, v, l, rg, &which);
        INFO("worst: " << which << " " << excess);
        // Positions: 1 mm; rates: 0.5 % of the bound.
        CHECK(excess <= (which == "ground_clearance" || which == "ground (gripper)" || which == "geofence" ? 1e-3 : 5e-3));
        if (unconstrained.feasible()) {
            CHECK(r.duration >= unconstrained.duration * (1.0 - 2.0 * free.duration_tolerance));
            std::string w;
            if (worst_excess_1khz(*unconstrained.trajectory, v, l, rg, &w) > 0.01) ++bound_by_envelope;
        }
    }
    CHECK(feasible >= 20);
    CHECK(bound_by_envelope >= 5);  // the envelope did change what the search returned
}

TEST_CASE("planner: the issue's fast targets stay above ground or are refused naming the limit", "[envelope][planner]") {
    for (double speed : {10.0, 50.0}) {
        GraspProblem p = paper_example_a();
        p.target.velocity = {0.0, speed, 0.0};
        PlannerOptions o;
        o.global_strategy = GlobalStrategy::None;
        o.polish_extra_control_points = 0;
        o.max_evaluations = 60;
        const PlanResult r = plan_grasp(p, o);
        INFO("target at " << speed << " m/s: " << r.reason);
        if (!r.feasible) {
            CHECK(r.reason.find("limit") != std::string::npos);
            continue;
        }
        const GraspPlan& plan = *r.plan;
        const Eigen::Vector3d rg = p.gripper.offset_body();
        double low_body = 1e9, low_gripper = 1e9;
        for (double t = plan.start_time(); t <= plan.end_time(); t += 1e-3) {
            const Independent q = independent_values(plan.flat_state(t), p.vehicle, rg);
            low_body = std::min(low_body, q.body_z);
            if (plan.phase(t) != Phase::Grasp) low_gripper = std::min(low_gripper, q.gripper_z);
        }
        CHECK(low_body >= p.limits.lowest_body_height() - 1e-3);
        CHECK(low_gripper >= p.limits.ground - 1e-3);
        const PlanEnvelope e = plan_envelope(plan, p);
        CHECK(e.report.feasible);
        CHECK(std::abs(e.min_body_height - low_body) < 2e-3);  // the 1 kHz grid sees a little less
    }
}

TEST_CASE("planner: a ground that does not bind leaves the search as it is without one", "[envelope][planner]") {
    // Issue 10, item 7: the default ground must not cost the plans it does not touch. Both
    // paper examples stay far above it (checked below on a 1 kHz grid), so a search with
    // the ground 1 km down must take the same path: same evaluations, same plan.
    for (const GraspProblem& base : {paper_example_a(), paper_example_b()}) {
        PlannerOptions o;
        o.global_strategy = GlobalStrategy::None;
        o.polish_extra_control_points = 0;
        GraspProblem far = base;
        far.limits.ground = -1000.0;
        far.limits.ground_clearance = 0.0;
        const PlanResult with_ground = plan_grasp(base, o), without = plan_grasp(far, o);
        REQUIRE(with_ground.feasible);
        REQUIRE(without.feasible);
        const GraspPlan& plan = *with_ground.plan;
        double low = 1e9;
        for (double t = plan.start_time(); t <= plan.end_time(); t += 1e-3) low = std::min(low, plan.flat_state(t).position.z());
        CHECK(low >= base.limits.lowest_body_height() + 0.1);
        CHECK(with_ground.plan->total_time() == Approx(without.plan->total_time()).epsilon(1e-12));
        REQUIRE(with_ground.candidates.size() == without.candidates.size());
        for (std::size_t i = 0; i < without.candidates.size(); ++i)
            CHECK(with_ground.candidates[i].evaluations == without.candidates[i].evaluations);
    }
}

TEST_CASE("planner: a limit every case must break is said once, naming it", "[envelope][planner]") {
    GraspProblem p = paper_example_a();
    p.limits.max_speed = 0.5;  // the target moves at 1 m/s, and the gripper with it during the closure
    PlannerOptions o;
    o.global_strategy = GlobalStrategy::None;
    o.polish_extra_control_points = 0;
    o.max_evaluations = 20;
    const PlanResult r = plan_grasp(p, o);
    REQUIRE_FALSE(r.feasible);
    INFO(r.reason);
    CHECK(r.reason.find("limits.max_speed") != std::string::npos);
    CHECK(r.reason.find("(every case)") != std::string::npos);
}

TEST_CASE("planner: the search finds its way back from the paper's non-hovering vertical guess", "[envelope][planner]") {
    // Issue 10, item 6: from this guess the transfer out is infeasible at every duration,
    // and the local search used to report the case infeasible.
    const GraspProblem p = paper_example_a();
    PlannerOptions o;
    o.maneuvers = {ManeuverKind::Vertical};
    o.global_strategy = GlobalStrategy::None;
    o.polish_extra_control_points = 0;
    o.initial_guess.xi_g = M_PI - p.gripper.beta - 0.1;
    o.initial_guess.xi_dot_g = -0.1;
    const PlanResult r = plan_grasp(p, o);
    INFO(r.reason);
    REQUIRE(r.feasible);
    REQUIRE_FALSE(r.candidates.front().initial_guess_feasible);
    // An independent check of the returned plan: above the ground, gripper on the target.
    const GraspPlan& plan = *r.plan;
    const Eigen::Vector3d rg = p.gripper.offset_body();
    double low = 1e9;
    for (double t = plan.start_time(); t <= plan.end_time(); t += 1e-3) low = std::min(low, plan.flat_state(t).position.z());
    CHECK(low >= p.limits.lowest_body_height() - 1e-3);
    const double tg = plan.grasp_start_time();
    const FlatState s = plan.flat_state(tg + 0.25);
    const Eigen::Vector3d o_g = s.position + attitude_of(s.acceleration, s.yaw, p.vehicle.gravity) * rg;
    CHECK((o_g - plan.maneuver().target_position(tg + 0.25)).norm() < 1e-6);
}

TEST_CASE("re-planning honours the limits: every adopted plan stays inside them", "[envelope][replanning]") {
    GraspProblem p = paper_example_a();
    p.limits.ground_clearance = 0.5;
    p.limits.max_tilt = 1.0;
    PlannerOptions o;
    o.global_strategy = GlobalStrategy::None;
    o.polish_extra_control_points = 0;
    o.max_evaluations = 60;
    const PlanResult r0 = plan_grasp(p, o);
    REQUIRE(r0.feasible);
    ReplannerOptions ro;
    ro.planner = o;
    ro.deadline = 10.0;  // judged on plans, not speed
    Replanner replanner(p, r0, ro);
    const GraspPlan& plan = *r0.plan;
    int adopted = 0;
    for (double dv : {0.3, -0.3, 0.6}) {
        TargetEstimate e;
        e.time = plan.start_time();
        e.velocity = p.target.velocity + Eigen::Vector3d(dv, 0.0, 0.0);
        e.position = plan.maneuver().target().position - e.velocity * (plan.grasp_start_time() - e.time);
        const ReplanOutcome out = replanner.replan(plan.start_time() + 0.2 * plan.transfer_in_duration(), e);
        INFO("dv " << dv << ": " << out.reason);
        if (out.decision != ReplanDecision::Adopted) continue;
        ++adopted;
        const GraspPlan& now = replanner.plan();
        const Eigen::Vector3d rg = p.gripper.offset_body();
        for (double t = now.start_time(); t <= now.end_time(); t += 1e-3) {
            const Independent q = independent_values(now.flat_state(t), p.vehicle, rg);
            REQUIRE(q.body_z >= p.limits.lowest_body_height() - 1e-3);
            REQUIRE(q.tilt <= p.limits.max_tilt * 1.005);
        }
    }
    CHECK(adopted >= 1);
}

// The calm approach (FlightLimits::approach_*), re-derived from positions only: |r''| and
// |r'''| by central differences of the sampled position over the last approach_duration.
namespace {

struct ApproachPeaks {
    double acceleration = 0.0, jerk = 0.0;
};

ApproachPeaks approach_peaks_by_differences(const TransferTrajectory& tr, double duration, double step) {
    const double h = 1e-3;  // differences of positions: O(h^2) errors, ~1e-6 of these magnitudes
    const double T = tr.duration();
    auto p = [&](double t) { return tr.evaluate(std::clamp(t, 0.0, T)).position; };
    ApproachPeaks out;
    const double from = std::max(0.0, T - duration);
    const int n = static_cast<int>(std::ceil((T - from) / step));
    for (int i = 0; i <= n; ++i) {
        // Keep the stencils inside the trajectory (the ends are one-sided there).
        const double t = std::clamp(from + (T - from) * i / n, 2 * h, T - 2 * h);
        const Eigen::Vector3d a = (p(t + h) - 2.0 * p(t) + p(t - h)) / (h * h);
        const Eigen::Vector3d j = (p(t + 2 * h) - 2.0 * p(t + h) + 2.0 * p(t - h) - p(t - 2 * h)) / (2 * h * h * h);
        out.acceleration = std::max(out.acceleration, a.norm());
        out.jerk = std::max(out.jerk, j.norm());
    }
    return out;
}

}  // namespace

TEST_CASE("approach check: its peaks are the window's true extrema (vs differences of positions)", "[envelope][approach]") {
    std::mt19937 rng(17);
    FlightLimits l;
    l.approach_duration = 0.7;
    l.approach_max_acceleration = 1.0;
    l.approach_max_jerk = 5.0;
    EnvelopeOptions o;
    o.exact_peaks = true;
    int feasible = 0;
    for (int trial = 0; trial < 10; ++trial) {
        const FlatState a = random_state(rng, 1.0, 1.0, 1.0), b = random_state(rng, 1.0, 0.5, 1.0);
        const TransferTrajectory tr(a, b, uniform(rng, 2.0, 5.0));
        const EnvelopeReport r = check_approach(tr.position_polynomial(), l, o);
        const ApproachPeaks want = approach_peaks_by_differences(tr, l.approach_duration, 1e-4);
        INFO("trial " << trial << ": " << want.acceleration << " m/s^2, " << want.jerk << " m/s^3");
        // The jerk's differences sit 2 ms from the window's ends: its end values are 2 ms off.
        CHECK(std::abs(r.peaks[static_cast<int>(EnvelopeQuantity::HorizontalAcceleration)] - want.acceleration) <
              2e-3 * std::max(1.0, want.acceleration));
        CHECK(std::abs(r.peaks[static_cast<int>(EnvelopeQuantity::Jerk)] - want.jerk) < 2e-2 * std::max(1.0, want.jerk));
        if (want.acceleration < 0.99 * l.approach_max_acceleration && want.jerk < 0.98 * l.approach_max_jerk) {
            CHECK(r.feasible);
            ++feasible;
        }
        if (want.acceleration > 1.01 * l.approach_max_acceleration || want.jerk > 1.03 * l.approach_max_jerk)
            CHECK(!r.feasible);
    }
    CHECK(feasible >= 1);
    CHECK(feasible <= 9);  // both verdicts met
}

TEST_CASE("Algorithm 2 with an approach: its last seconds keep the bounds, the rest need not",
          "[envelope][approach][algorithm2]") {
    const VehicleParams v = default_vehicle();
    // Hover to a fast pass, as a transfer into a closure: it turns onto the goal's motion late.
    FlatState a, b;
    a.position = {0, 4, 3};
    b.position = {0, 0, 1};
    b.velocity = {0, 1.5, 0};
    b.acceleration = {0, 0, 0.2};
    TransferOptions plain, calm;
    FlightLimits l;
    plain.envelope = TransferEnvelope{l, std::nullopt};
    l.approach_duration = 1.0;
    l.approach_max_acceleration = 0.5;
    l.approach_max_jerk = 2.0;
    calm.envelope = TransferEnvelope{l, std::nullopt, true};
    calm.extra_position_control_points = plain.extra_position_control_points = 2;
    const TransferResult r0 = plan_transfer(a, b, v, plain);
    const TransferResult r = plan_transfer(a, b, v, calm);
    REQUIRE(r0.feasible());
    REQUIRE(r.feasible());
    const ApproachPeaks before = approach_peaks_by_differences(*r0.trajectory, l.approach_duration, 1e-3);
    const ApproachPeaks after = approach_peaks_by_differences(*r.trajectory, l.approach_duration, 1e-3);
    INFO("without: " << before.acceleration << " m/s^2, " << before.jerk << " m/s^3; with: " << after.acceleration
                     << ", " << after.jerk);
    CHECK(before.acceleration > 1.2 * l.approach_max_acceleration);  // the bound does bind here
    CHECK(after.acceleration <= l.approach_max_acceleration * 1.005);
    CHECK(after.jerk <= l.approach_max_jerk * 1.02);  // differences 2 ms inside the ends
    CHECK(r.duration > r0.duration);
    // Before the window the calm transfer is not bound by it.
    double earlier = 0.0;
    for (double t = 0.0; t < r.duration - l.approach_duration - 0.05; t += 1e-3)
        earlier = std::max(earlier, r.trajectory->evaluate(t).acceleration.norm());
    CHECK(earlier > 2.0 * l.approach_max_acceleration);
}

TEST_CASE("Algorithm 2 with an approach the goal itself breaks: infeasible, naming it", "[envelope][approach][algorithm2]") {
    FlatState a, b;
    a.position = {0, 2, 2};
    b.position = {0, 0, 1};
    b.acceleration = {0.8, 0, 0};  // the closure starts accelerating at 0.8 m/s^2 > 0.5
    FlightLimits l;
    l.approach_duration = 0.5;
    l.approach_max_acceleration = 0.5;
    TransferOptions o;
    o.envelope = TransferEnvelope{l, std::nullopt, true};
    const TransferResult r = plan_transfer(a, b, default_vehicle(), o);
    CHECK(!r.feasible());
    CHECK(r.binding == "limits.approach.max_acceleration");
}

TEST_CASE("planner: the approach bounds the transfer in, not the transfer out", "[envelope][approach][planner]") {
    GraspProblem p = paper_example_a();
    p.limits.approach_duration = 1.0;
    p.limits.approach_max_acceleration = 0.5;
    const PlanResult r = plan_grasp(p, PlannerOptions{});
    REQUIRE(r.feasible);
    const GraspPlan& plan = *r.plan;
    const ApproachPeaks in = approach_peaks_by_differences(plan.transfer_in(), 1.0, 1e-3);
    CHECK(in.acceleration <= 0.5 * 1.005);
    const PlanEnvelope e = plan_envelope(plan, p);
    REQUIRE(e.approach_max_acceleration.has_value());
    CHECK(std::abs(*e.approach_max_acceleration - in.acceleration) < 1e-3);
    // The transfer out leaves the closure as fast as it likes.
    double out_start = 0.0;
    for (double t = 0.0; t < 1.0; t += 1e-3)
        out_start = std::max(out_start, plan.transfer_out().evaluate(t).acceleration.norm());
    CHECK(out_start > 0.75);
}
