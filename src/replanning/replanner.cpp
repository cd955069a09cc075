#include "aerograsp/replanning/replanner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

using Clock = std::chrono::steady_clock;

void require_positive(double value, const std::string& field) {
    require_finite(value, field);
    if (!(value > 0.0)) throw InvalidParameter(field, "must be > 0");
}

void require_nonnegative(double value, const std::string& field) {
    require_finite(value, field);
    if (value < 0.0) throw InvalidParameter(field, "must be >= 0");
}

void require_finite_estimate(const TargetEstimate& e) {
    require_finite(e.time, "estimate.time");
    for (int i = 0; i < 3; ++i) {
        require_finite(e.position[i], "estimate.position");
        require_finite(e.velocity[i], "estimate.velocity");
    }
}

// Largest |omega'| of the plan's feed-forward over [from, to], sampled at 200 Hz (and at to).
double peak_angular_acceleration(const GraspPlan& plan, const VehicleParams& v, double from, double to) {
    double peak = 0.0;
    from = std::max(from, plan.start_time());
    to = std::min(to, plan.end_time());
    for (double t = from;; t = std::min(t + 0.005, to)) {
        try {
            peak = std::max(peak, flat_to_full_state(plan.flat_state(t), v).omega_dot.norm());
        } catch (const SingularConfiguration&) {  // free fall: no attitude to accelerate
        }
        if (t >= to) break;
    }
    return peak;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

std::string to_string(ReplanDecision decision) {
    switch (decision) {
        case ReplanDecision::Adopted: return "adopted";
        case ReplanDecision::NotFaster: return "not_faster";
        case ReplanDecision::Infeasible: return "infeasible";
        case ReplanDecision::Committed: return "committed";
        case ReplanDecision::TooAggressive: return "too_aggressive";
    }
    return "unknown";
}

void ReplannerOptions::validate() const {
    planner.validate();
    if (max_evaluations < 1) throw InvalidParameter("replanner.max_evaluations", "must be >= 1");
    require_positive(deadline, "replanner.deadline");
    require_positive(position_tolerance, "replanner.position_tolerance");
    require_positive(velocity_tolerance, "replanner.velocity_tolerance");
    require_nonnegative(min_improvement, "replanner.min_improvement");
    require_nonnegative(freeze_time, "replanner.freeze_time");
    require_nonnegative(latency, "replanner.latency");
    require_nonnegative(blend_time, "replanner.blend_time");
    if (std::isnan(max_angular_acceleration) || !(max_angular_acceleration > 0.0))
        throw InvalidParameter("replanner.max_angular_acceleration", "must be > 0 (inf: no limit)");
    require_nonnegative(scan_start_fraction, "replanner.scan_start_fraction");
    if (!(scan_start_fraction < 1.0)) throw InvalidParameter("replanner.scan_start_fraction", "must be < 1");
}

Replanner::Replanner(const GraspProblem& problem, const PlanResult& initial, const ReplannerOptions& options)
    : problem_(problem),
      options_(options),
      plan_(initial.plan),
      blend_(initial.plan ? *initial.plan : throw InvalidParameter("initial", "must be a feasible plan"),
             options.blend_time),
      kind_(initial.kind),
      parameters_(initial.parameters) {
    problem_.validate();
    options_.validate();
    if (!initial.feasible) throw InvalidParameter("initial", "must be a feasible plan");
}

GraspProblem Replanner::replanning_problem(double t, const TargetEstimate& estimate) const {
    GraspProblem p = problem_;
    const double start = t + options_.latency;
    p.start = blend_.at(start);
    p.start_time = start;
    p.target.timing = TargetTiming::Fixed;
    p.target.position = estimate.position;
    p.target.velocity = estimate.velocity;
    p.target.reference_time = estimate.time;
    p.target.window_start = start;
    p.target.window_end = std::numeric_limits<double>::infinity();
    return p;
}

PlannerOptions Replanner::replan_options(double t) const {
    PlannerOptions o = options_.planner;
    const double remaining =
        std::min(plan_->grasp_start_time() - t - options_.latency, plan_->transfer_out_duration());
    const double floor = std::min(options_.scan_start_fraction * remaining, 0.5 * o.transfer.duration_max);
    o.transfer.duration_min = std::max(o.transfer.duration_min, floor);
    o.maneuvers = {kind_};
    o.initial_guess.zeta_g = parameters_.zeta_g;
    o.initial_guess.xi_g = parameters_.xi_g;
    o.initial_guess.xi_dot_g = parameters_.xi_dot_g;
    o.initial_guess.grasp_duration = parameters_.grasp_duration;
    o.max_evaluations = options_.max_evaluations;
    // A re-plan is a local refinement of a plan that was good a moment ago: the global
    // stage and the richer-transfer polish would each cost tens of milliseconds or more.
    o.global_strategy = GlobalStrategy::None;
    o.polish_extra_control_points = 0;
    o.time_budget_s = options_.deadline;  // at the deadline: the best plan found by then
    return o;
}

ReplanOutcome Replanner::replan(double t, const TargetEstimate& estimate) {
    require_finite(t, "t");
    require_finite_estimate(estimate);
    const double start = t + options_.latency;
    if (start < plan_->start_time() || start > plan_->end_time())
        throw InvalidParameter("t", "t + latency must lie in the current plan's [start_time, end_time]");

    ReplanOutcome out;
    out.time = t;
    const GraspPlan& current = *plan_;
    const TargetMotion& planned = current.maneuver().target();  // O_T at t_g of the current plan
    const Eigen::Vector3d miss_at_start = estimate.position_at(current.grasp_start_time()) - planned.position;
    const Eigen::Vector3d velocity_miss = estimate.velocity - planned.velocity;
    const double closure = problem_.gripper.grasp_time_min;
    out.predicted_miss = std::max(miss_at_start.norm(), (miss_at_start + closure * velocity_miss).norm());
    out.predicted_velocity_miss = velocity_miss.norm();
    auto finish = [&](ReplanDecision d) {
        out.decision = d;
        out.end_time = plan_->end_time();
        out.grasp_start_time = plan_->grasp_start_time();
        return out;
    };
    // The blend of a plan adopted now must be over before the grasp starts.
    if (start + options_.blend_time >= current.grasp_start_time() - options_.freeze_time)
        return finish(ReplanDecision::Committed);

    const Clock::time_point t0 = Clock::now();
    const GraspProblem problem = replanning_problem(t, estimate);
    PlanResult result;
    try {
        result = plan_grasp(problem, replan_options(t));
    } catch (const InvalidParameter& e) {  // an estimate outside the envelope (a target below the ground)
        result.reason = e.what();
    }
    out.solve_time_s = seconds_since(t0);
    out.deadline_reached = result.time_budget_spent;
    out.evaluations = result.candidates.empty() ? 0 : result.candidates.front().evaluations;
    if (!result.feasible) {
        out.reason = result.reason;
        return finish(ReplanDecision::Infeasible);
    }
    const bool consistent = out.predicted_miss <= options_.position_tolerance &&
                            out.predicted_velocity_miss <= options_.velocity_tolerance;
    if (consistent && result.plan->end_time() > current.end_time() - options_.min_improvement)
        return finish(ReplanDecision::NotFaster);
    if (std::isfinite(options_.max_angular_acceleration)) {
        const GraspPlan& candidate = *result.plan;
        const double peak =
            peak_angular_acceleration(candidate, problem_.vehicle, start, candidate.grasp_start_time());
        if (peak > options_.max_angular_acceleration &&
            peak > peak_angular_acceleration(current, problem_.vehicle, start, current.grasp_start_time()))
            return finish(ReplanDecision::TooAggressive);
    }
    plan_ = std::move(*result.plan);
    blend_.forget_before(t);
    blend_.adopt(*plan_, start);
    parameters_ = result.parameters;
    ++adopted_;
    return finish(ReplanDecision::Adopted);
}

}  // namespace aerograsp
