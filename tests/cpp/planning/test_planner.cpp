#include <catch2/catch.hpp>

#include "aerograsp/errors.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/model/sampling.hpp"
#include "independent_checker.hpp"
#include "test_support.hpp"

using namespace aerograsp;

namespace {

using test::paper_example_a;

PlannerOptions quick_options() {
    PlannerOptions o;
    o.max_evaluations = 60;
    o.global_time_budget_s = 1e9;  // the evaluation budget alone ends the global stage: no wall clock
    return o;
}

void require_flat_close(const FlatState& a, const FlatState& b, double tol) {
    REQUIRE((a.position - b.position).norm() <= tol);
    REQUIRE((a.velocity - b.velocity).norm() <= tol);
    REQUIRE((a.acceleration - b.acceleration).norm() <= tol);
    REQUIRE((a.jerk - b.jerk).norm() <= tol);
    REQUIRE(std::abs(std::remainder(a.yaw - b.yaw, 2 * M_PI)) <= tol);
    REQUIRE(std::abs(a.yaw_rate - b.yaw_rate) <= tol);
}

// Every property a plan must have, checked on the plan itself at 1 kHz.
void require_valid_plan(const GraspProblem& p, const GraspPlan& plan) {
    require_flat_close(plan.flat_state(plan.start_time()), p.start, 1e-6);
    require_flat_close(plan.flat_state(plan.end_time()), p.goal, 1e-6);
    REQUIRE(plan.grasp_duration() >= p.gripper.grasp_time_min - 1e-12);
    // C^3 across the phase boundaries, and continuous yaw.
    for (const double tb : {plan.grasp_start_time(), plan.grasp_end_time()})
        require_flat_close(plan.flat_state(tb - 1e-9), plan.flat_state(tb), 1e-6);
    const PlanSamples s = sample_plan(plan, p.vehicle, p.gripper, 1000.0);
    REQUIRE(s.rotor_speeds.maxCoeff() <= p.vehicle.rotor_speed_max * 1.005);
    REQUIRE(s.rotor_speeds.minCoeff() >= p.vehicle.rotor_speed_min * 0.995);
    for (Eigen::Index i = 0; i < s.time.size(); ++i) {
        const double t = s.time[i];
        if (t < plan.grasp_start_time() || t > plan.grasp_end_time()) continue;
        const FullState x = flat_to_full_state(plan.flat_state(t), p.vehicle);
        const Eigen::Vector3d target = *plan.target_position(t);
        REQUIRE((p.gripper.position_world(x.position, x.attitude) - target).norm() <= 1e-6);
        REQUIRE((p.gripper.velocity_world(x.velocity, x.attitude, x.omega) - p.target.velocity).norm() <= 1e-6);
    }
}

}  // namespace

TEST_CASE("planner: paper example (a) gives a valid plan, never slower than the guess", "[planner]") {
    const GraspProblem p = paper_example_a();
    const PlanResult r = plan_grasp(p, quick_options());
    REQUIRE(r.feasible);
    REQUIRE(r.candidates.size() == 3);
    require_valid_plan(p, *r.plan);
    for (const CandidateOutcome& c : r.candidates) {
        REQUIRE(c.feasible);
        REQUIRE(c.initial_guess_feasible);
        REQUIRE(c.total_time <= c.initial_guess_total_time + 1e-12);
        REQUIRE(c.total_time >= r.plan->total_time() - 1e-12);
    }
    // The guess alone, evaluated without optimization, is the reference it must beat.
    const PlanResult guess = evaluate_candidate(p, ManeuverKind::Vertical,
                                                ManeuverGuess{}.resolve(p.gripper));
    REQUIRE(guess.feasible);
    REQUIRE(r.plan->total_time() <= guess.plan->total_time() + 1e-12);
}

TEST_CASE("planner: non-hovering boundary states on both sides", "[planner]") {
    GraspProblem p = paper_example_a();
    p.start.velocity = {0.8, -1.0, 0.2};
    p.start.acceleration = {1.0, 0.5, -0.5};
    p.start.jerk = {0.3, 0.0, 0.2};
    p.start.yaw_rate = 0.3;
    p.goal.velocity = {-0.5, -1.5, 0.0};
    p.goal.acceleration = {0.0, -1.0, 0.5};
    p.goal.yaw_rate = -0.2;
    p.start_time = 1.5;
    const PlanResult r = plan_grasp(p, quick_options());
    REQUIRE(r.feasible);
    REQUIRE(r.plan->start_time() == 1.5);
    require_valid_plan(p, *r.plan);
}

TEST_CASE("planner: fixed timing meets the target where and when it is", "[planner]") {
    GraspProblem p = paper_example_a();
    p.target.timing = TargetTiming::Fixed;
    p.target.reference_time = 0.0;
    p.target.position = {0, -3, 0.478};  // O_T(t) = (0, -3 + t, 0.478)
    p.target.window_start = 3.5;
    p.target.window_end = 8.0;
    const PlanResult r = plan_grasp(p, quick_options());
    REQUIRE(r.feasible);
    const GraspPlan& plan = *r.plan;
    REQUIRE(plan.grasp_start_time() >= 3.5 - 1e-9);
    REQUIRE(plan.grasp_end_time() <= 8.0 + 1e-9);
    require_valid_plan(p, plan);
    for (double t = plan.grasp_start_time(); t <= plan.grasp_end_time(); t += 0.05) {
        const FullState x = flat_to_full_state(plan.flat_state(t), p.vehicle);
        const Eigen::Vector3d expected = p.target.position + p.target.velocity * t;
        REQUIRE((p.gripper.position_world(x.position, x.attitude) - expected).norm() <= 1e-6);
    }
}

TEST_CASE("planner: infeasible requests are results with a reason", "[planner]") {
    GraspProblem p = paper_example_a();
    PlannerOptions o = quick_options();
    o.max_evaluations = 5;
    SECTION("goal needs more thrust than the rotors give") {
        p.goal.acceleration = {0, 0, 25.0};
        const PlanResult r = plan_grasp(p, o);
        REQUIRE_FALSE(r.feasible);
        REQUIRE_FALSE(r.plan.has_value());
        REQUIRE(r.reason.find("transfer out") != std::string::npos);
    }
    SECTION("the target window closes before the vehicle can get there") {
        p.target.timing = TargetTiming::Fixed;
        p.target.window_start = 0.0;
        p.target.window_end = 0.8;
        const PlanResult r = plan_grasp(p, o);
        REQUIRE_FALSE(r.feasible);
        REQUIRE(r.reason.find("window") != std::string::npos);
    }
}

TEST_CASE("planner: bad input is an InvalidParameter naming the field", "[planner]") {
    GraspProblem p = paper_example_a();
    p.start.position.x() = std::nan("");
    try {
        plan_grasp(p);
        FAIL("no exception");
    } catch (const InvalidParameter& e) {
        REQUIRE(e.field() == "start.position");
    }
    p = paper_example_a();
    PlannerOptions o;
    o.maneuvers.clear();
    REQUIRE_THROWS_AS(plan_grasp(p, o), InvalidParameter);
}

TEST_CASE("planner: the global stage is never worse than the local search from the guess", "[planner][global]") {
    std::vector<GraspProblem> problems{paper_example_a()};
    std::mt19937 rng(42);
    for (int i = 0; i < 3; ++i) {
        GraspProblem p = paper_example_a();
        p.start.position += Eigen::Vector3d(test::uniform(rng, -2, 2), test::uniform(rng, -1, 1), test::uniform(rng, -1, 1));
        p.goal.position += Eigen::Vector3d(test::uniform(rng, -2, 2), test::uniform(rng, -1, 1), test::uniform(rng, -1, 1));
        p.start.yaw = test::uniform(rng, -M_PI, M_PI);
        p.target.velocity = Eigen::Vector3d(test::uniform(rng, -1, 1), test::uniform(rng, -1, 1), 0.0);
        problems.push_back(p);
    }
    for (std::size_t i = 0; i < problems.size(); ++i) {
        const GraspProblem& p = problems[i];
        PlannerOptions local = quick_options();
        local.global_strategy = GlobalStrategy::None;
        local.polish_extra_control_points = i % 2 ? 1 : 0;  // with and without richer transfers
        const PlanResult reference = plan_grasp(p, local);
        REQUIRE(reference.feasible);
        for (const GlobalStrategy g : {GlobalStrategy::Multistart, GlobalStrategy::DirectL}) {
            PlannerOptions o = local;
            o.global_strategy = g;
            o.global_max_evaluations = 80;
            const PlanResult r = plan_grasp(p, o);
            REQUIRE(r.feasible);
            REQUIRE(r.plan->total_time() <= reference.plan->total_time() + 1e-12);
            require_valid_plan(p, *r.plan);
        }
    }
}

TEST_CASE("planner: richer transfers are never slower than the minimal splines", "[planner][global]") {
    const GraspProblem p = paper_example_a();
    PlannerOptions minimal = quick_options();
    minimal.global_strategy = GlobalStrategy::None;
    minimal.polish_extra_control_points = 0;
    const PlanResult a = plan_grasp(p, minimal);
    PlannerOptions richer = minimal;
    richer.polish_extra_control_points = 2;
    const PlanResult b = plan_grasp(p, richer);
    REQUIRE(b.feasible);
    REQUIRE(b.plan->total_time() <= a.plan->total_time() + 1e-12);
    REQUIRE(b.plan->transfer_in().position_spline().num_control_points() >= 8);
    require_valid_plan(p, *b.plan);
    // The plan is a deterministic function of (problem, options, case, parameters).
    const PlanResult rebuilt = evaluate_candidate(p, b.kind, b.parameters, richer);
    REQUIRE(rebuilt.feasible);
    REQUIRE(rebuilt.plan->total_time() == Approx(b.plan->total_time()).epsilon(1e-12));
}

TEST_CASE("planner: the default polished transfers are certified and continuous (independent 1 kHz check)",
          "[planner][shape]") {
    for (const bool second : {false, true}) {
        const GraspProblem p = second ? test::paper_example_b() : paper_example_a();
        const PlanResult r = plan_grasp(p, quick_options());  // gradient shape search, 2 extra points
        REQUIRE(r.feasible);
        for (const TransferTrajectory* t : {&r.plan->transfer_in(), &r.plan->transfer_out()}) {
            INFO("example " << (second ? "b" : "a") << ", " << t->position_spline().num_control_points()
                            << " position control points");
            // Splines rebuilt from the control points by Cox-de Boor, rotor speeds from eq. (1)-(3)
            // written out again (independent_checker.hpp), at 1 kHz and both sides of every knot.
            const independent::TransferCheck c = independent::check_transfer(*t, p.vehicle);
            CHECK(c.state_mismatch < 1e-8);
            CHECK(c.worst_violation <= 0.005);
            CHECK(test::worst_break_jump(t->position_polynomial(), 3) < 1e-8);  // position to jerk
            CHECK(test::worst_break_jump(t->yaw_polynomial(), 1) < 1e-8);       // yaw and its rate
        }
    }
}

TEST_CASE("planner: the transfer out of a plan is minimal (1 % shorter violates the rotor bounds)", "[planner]") {
    // The reference is the independent checker (Cox-de Boor splines, its own rotor speeds),
    // not the planner's feasibility check: the returned transfer is within the bounds, and
    // the same boundary states 1 % faster are not. Minimal splines only (no polish), so
    // that the shorter transfer is the same family the planner searched.
    for (const GraspProblem& p : {paper_example_a(), test::paper_example_b()}) {
        PlannerOptions o = quick_options();
        o.polish_extra_control_points = 0;
        const PlanResult r = plan_grasp(p, o);
        REQUIRE(r.feasible);
        const TransferTrajectory& out = r.plan->transfer_out();
        REQUIRE(out.position_spline().num_control_points() == kMinPositionControlPoints);
        REQUIRE(out.yaw_spline().num_control_points() == kMinYawControlPoints);
        CHECK(independent::check_transfer(out, p.vehicle).worst_violation <= 1e-6);
        const TransferTrajectory shorter(out.start_state(), out.goal_state(), 0.99 * out.duration());
        CHECK(independent::check_transfer(shorter, p.vehicle).worst_violation > 0.0);
    }
}

TEST_CASE("planner: with fixed timing the whole grasp lies inside the target window", "[planner]") {
    // Windows that end part-way through the earliest grasp the wide window allows: the grasp
    // cannot start earlier (that plan is minimum-time), so each such window is infeasible,
    // naming the window, or (were a shorter grasp found) planned with the grasp inside it;
    // never may the grasp run past the window's end.
    GraspProblem p = paper_example_a();
    p.target.timing = TargetTiming::Fixed;
    p.target.reference_time = 0.0;
    p.target.position = {0, -3, 0.478};
    p.target.window_start = 0.0;
    p.target.window_end = 30.0;
    const PlanResult wide = plan_grasp(p, quick_options());
    REQUIRE(wide.feasible);
    const double start = wide.plan->grasp_start_time(), end = wide.plan->grasp_end_time();
    for (const double fraction : {0.25, 0.5, 0.75, 0.99}) {
        p.target.window_end = start + fraction * (end - start);
        const PlanResult r = plan_grasp(p, quick_options());
        INFO("window end " << p.target.window_end << " s: " << r.reason);
        if (r.feasible) {
            CHECK(r.plan->grasp_start_time() >= p.target.window_start - 1e-9);
            CHECK(r.plan->grasp_end_time() <= p.target.window_end + 1e-9);
        } else {
            CHECK(r.reason.find("inside its window") != std::string::npos);
        }
    }
}

TEST_CASE("planner: snap-continuous transfers leave no step of the angular acceleration at the junctions",
          "[planner][shape][snap_continuous]") {
    // omega_dot just left and right of where a transfer meets the maneuver, from the plan's
    // sampled flat outputs by the independent finite differences of R (independent_checker):
    // the default plan steps there (the transfer ends at jerk), the snap-continuous one does not.
    const GraspProblem p = paper_example_a();
    const auto steps = [&](const GraspPlan& plan) {
        const double eps = 1e-7;  // s
        const auto step = [&](double t) {
            return (independent::body_rates(plan.flat_state(t + eps), p.vehicle).omega_dot -
                    independent::body_rates(plan.flat_state(t - eps), p.vehicle).omega_dot)
                .norm();
        };
        return std::max(step(plan.grasp_start_time()), step(plan.grasp_end_time()));
    };
    PlannerOptions o = quick_options();
    const PlanResult plain = plan_grasp(p, o);
    o.transfer.snap_continuous_ends = true;
    const PlanResult smooth = plan_grasp(p, o);
    REQUIRE(plain.feasible);
    REQUIRE(smooth.feasible);
    CHECK(steps(*plain.plan) > 1.0);  // rad/s^2: the default's step (about 7, docs/transfers.md)
    CHECK(steps(*smooth.plan) < 1e-2);
    for (const TransferTrajectory* t : {&smooth.plan->transfer_in(), &smooth.plan->transfer_out()}) {
        CHECK(t->position_spline().degree() == 5);
        const independent::TransferCheck c = independent::check_transfer(*t, p.vehicle);
        CHECK(c.state_mismatch < 1e-8);
        CHECK(c.worst_violation <= 0.005);  // certified
        CHECK(test::worst_break_jump(t->position_polynomial(), 4) < 1e-8);  // position to snap
        CHECK(test::worst_break_jump(t->yaw_polynomial(), 2) < 1e-8);       // yaw to yaw_acc
    }
}
