#include "aerograsp/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "aerograsp/errors.hpp"
#include "planning/candidate_evaluation.hpp"
#include "planning/case_search.hpp"

namespace aerograsp {
namespace {

using detail::Evaluation;

void require_finite_vector(const Eigen::Vector3d& v, const std::string& field) {
    for (int i = 0; i < 3; ++i) require_finite(v[i], field);
}

// O_B inside the position envelope: above ground + clearance and inside the geofence.
void require_inside_envelope(const Eigen::Vector3d& r, const FlightLimits& limits, const std::string& field) {
    std::ostringstream why;
    if (r.z() < limits.lowest_body_height())
        why << "z = " << r.z() << " m is below ground + ground_clearance = " << limits.lowest_body_height()
            << " m (limits.ground_clearance)";
    else if ((r.array() < limits.geofence_min.array()).any() || (r.array() > limits.geofence_max.array()).any())
        why << "(" << r.transpose() << ") m is outside the geofence (limits.geofence)";
    if (!why.str().empty()) throw InvalidParameter(field, why.str());
}

void require_finite_flat(const FlatState& s, const std::string& name) {
    require_finite_vector(s.position, name + ".position");
    require_finite_vector(s.velocity, name + ".velocity");
    require_finite_vector(s.acceleration, name + ".acceleration");
    require_finite_vector(s.jerk, name + ".jerk");
    require_finite(s.yaw, name + ".yaw");
    require_finite(s.yaw_rate, name + ".yaw_rate");
}

/// The cases that failed for the same reason, that reason once ("a, b: why"), in the order tried.
std::string grouped_case_reasons(const std::vector<CandidateOutcome>& candidates) {
    std::vector<std::pair<std::string, std::string>> groups;  // (reason, case names)
    for (const CandidateOutcome& c : candidates) {
        auto same = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == c.reason; });
        if (same == groups.end())
            groups.emplace_back(c.reason, to_string(c.kind));
        else
            same->second += ", " + to_string(c.kind);
    }
    std::ostringstream out;
    for (std::size_t i = 0; i < groups.size(); ++i) out << (i ? "; " : "") << groups[i].second << ": " << groups[i].first;
    return out.str();
}

/// Why no case is feasible. When every case fails in a transfer, the target's speed is the
/// usual culprit (the vehicle must match it at the grasp), so the message says how long full
/// horizontal thrust takes to reach it: a user can tell a typo (1000 m/s) from a real limit.
std::string infeasibility_reason(const GraspProblem& problem, const std::vector<CandidateOutcome>& candidates) {
    std::ostringstream reason;
    const bool shared = candidates.size() > 1 && std::all_of(candidates.begin(), candidates.end(), [&](const auto& c) {
        return c.reason == candidates.front().reason;
    });
    if (shared)
        reason << "no maneuver case is feasible (every case): " << candidates.front().reason;
    else
        reason << "no maneuver case is feasible (" << grouped_case_reasons(candidates) << ")";
    const bool all_in_transfers = std::all_of(candidates.begin(), candidates.end(), [](const CandidateOutcome& c) {
        return c.reason.rfind("transfer", 0) == 0;
    });
    const VehicleParams& v = problem.vehicle;
    const double max_specific_thrust = 4.0 * v.k_f * v.rotor_speed_max * v.rotor_speed_max / v.mass;  // m/s^2
    if (all_in_transfers && max_specific_thrust > v.gravity) {
        const double horizontal = std::sqrt(max_specific_thrust * max_specific_thrust - v.gravity * v.gravity);
        const double speed = problem.target.velocity.norm();
        const double change = (problem.target.velocity - problem.start.velocity).norm();
        reason.setf(std::ios::fixed);
        reason.precision(speed < 10.0 ? 2 : 1);
        reason << "; the vehicle must match the target's speed at the grasp: the target moves at " << speed
               << " m/s (target.velocity), and at its largest horizontal acceleration, ";
        reason.precision(1);
        reason << horizontal << " m/s^2, the vehicle needs at least " << change / horizontal
               << " s to change its velocity by that much from the start";
    }
    return reason.str();
}

}  // namespace

std::string to_string(LocalAlgorithm algorithm) {
    switch (algorithm) {
        case LocalAlgorithm::Bobyqa: return "bobyqa";
        case LocalAlgorithm::Cobyla: return "cobyla";
        case LocalAlgorithm::Subplex: return "subplex";
        case LocalAlgorithm::NelderMead: return "nelder_mead";
    }
    return "unknown";
}

LocalAlgorithm local_algorithm_from_string(const std::string& name) {
    for (LocalAlgorithm a : {LocalAlgorithm::Bobyqa, LocalAlgorithm::Cobyla, LocalAlgorithm::Subplex,
                             LocalAlgorithm::NelderMead})
        if (to_string(a) == name) return a;
    throw InvalidParameter("planner.local_algorithm",
                           "unknown algorithm '" + name + "' (expected bobyqa, cobyla, subplex or nelder_mead)");
}

std::string to_string(GlobalStrategy strategy) {
    switch (strategy) {
        case GlobalStrategy::None: return "none";
        case GlobalStrategy::Multistart: return "multistart";
        case GlobalStrategy::DirectL: return "direct_l";
    }
    return "unknown";
}

GlobalStrategy global_strategy_from_string(const std::string& name) {
    for (GlobalStrategy g : {GlobalStrategy::None, GlobalStrategy::Multistart, GlobalStrategy::DirectL})
        if (to_string(g) == name) return g;
    throw InvalidParameter("planner.global_strategy",
                           "unknown strategy '" + name + "' (expected none, multistart or direct_l)");
}

ManeuverParameters ManeuverGuess::resolve(const GripperParams& gripper) const {
    ManeuverParameters q;
    q.zeta_g = zeta_g.value_or(M_PI / 2.0);
    q.xi_g = xi_g.value_or(M_PI - gripper.beta);
    q.xi_dot_g = xi_dot_g.value_or(0.0);
    q.grasp_duration = grasp_duration.value_or(gripper.grasp_time_min);
    require_finite(q.zeta_g, "planner.initial_guess.zeta_g");
    require_finite(q.xi_g, "planner.initial_guess.xi_g");
    require_finite(q.xi_dot_g, "planner.initial_guess.xi_dot_g");
    require_finite(q.grasp_duration, "planner.initial_guess.grasp_duration");
    return q;
}

void GraspProblem::validate() const {
    vehicle.validate();
    gripper.validate();
    require_finite_flat(start, "start");
    require_finite(start_time, "start.time");
    require_finite_flat(goal, "goal");
    require_finite_vector(target.position, "target.position");
    require_finite_vector(target.velocity, "target.velocity");
    if (target.timing == TargetTiming::Fixed) {
        require_finite(target.reference_time, "target.time");
        if (std::isnan(target.window_start) || std::isnan(target.window_end) ||
            !(target.window_start < target.window_end))
            throw InvalidParameter("target.window", "must be [start, end] with start < end");
    }
    limits.validate();
    require_inside_envelope(start.position, limits, "start.position");
    require_inside_envelope(goal.position, limits, "goal.position");
    // The gripper is at the target during the closure: a target path below the ground
    // where it may be grasped is bad input. Linear in time, so its ends decide; an end at
    // infinity is checked by the closure maneuvers themselves (they see the target height).
    // Times since the target's reference: free timing, the grasp start and T_g^min later;
    // fixed timing, the finite ends of the window (the reference when both are infinite).
    std::vector<double> times;
    if (target.timing == TargetTiming::Free) times = {0.0, gripper.grasp_time_min};
    else {
        for (double t : {target.window_start, target.window_end})
            if (std::isfinite(t)) times.push_back(t - target.reference_time);
        if (times.empty()) times.push_back(0.0);
    }
    // A target may rest on the ground (kTargetOnGroundTolerance).
    for (double t : times) {
        const double z = target.position.z() + target.velocity.z() * t;
        if (z < limits.ground - kTargetOnGroundTolerance) {
            std::ostringstream why;
            why << "the target is below the ground (limits.ground = " << limits.ground << " m) where it may be "
                << "grasped: z = " << z << " m, " << t << " s after its reference";
            throw InvalidParameter("target.position", why.str());
        }
    }
}

void PlannerOptions::validate() const {
    if (maneuvers.empty()) throw InvalidParameter("planner.maneuvers", "must list at least one maneuver");
    if (max_evaluations < 1) throw InvalidParameter("planner.max_evaluations", "must be >= 1");
    require_finite(relative_tolerance, "planner.relative_tolerance");
    if (!(relative_tolerance > 0.0)) throw InvalidParameter("planner.relative_tolerance", "must be > 0");
    require_finite(rotor_speed_margin, "planner.rotor_speed_margin");
    if (!(rotor_speed_margin >= 0.0 && rotor_speed_margin <= 0.45))
        throw InvalidParameter("planner.rotor_speed_margin", "must be in [0, 0.45]");
    require_finite(max_grasp_duration_factor, "planner.max_grasp_duration_factor");
    if (!(max_grasp_duration_factor >= 1.0))
        throw InvalidParameter("planner.max_grasp_duration_factor", "must be >= 1");
    if (std::isnan(polish_max_rotor_acceleration) || !(polish_max_rotor_acceleration > 0.0))
        throw InvalidParameter("planner.polish_max_rotor_acceleration", "must be > 0 rad/s^2 (inf: off)");
    if (std::isnan(polish_max_end_angular_acceleration_jump) || !(polish_max_end_angular_acceleration_jump > 0.0))
        throw InvalidParameter("planner.polish_max_end_angular_acceleration_jump", "must be > 0 rad/s^2 (inf: off)");
    if (polish_bounded_extra_control_points < 0 || polish_bounded_extra_control_points > 8)
        throw InvalidParameter("planner.polish_bounded_extra_control_points", "must be in [0, 8]");
    if (polish_extra_control_points < 0 || polish_extra_control_points > 8)
        throw InvalidParameter("planner.polish_extra_control_points", "must be in [0, 8]");
    if (polish_extra_yaw_control_points < 0 || polish_extra_yaw_control_points > 8)
        throw InvalidParameter("planner.polish_extra_yaw_control_points", "must be in [0, 8]");
    if (global_max_evaluations < 1) throw InvalidParameter("planner.global_max_evaluations", "must be >= 1");
    require_finite(global_time_budget_s, "planner.global_time_budget_s");
    if (!(global_time_budget_s > 0.0)) throw InvalidParameter("planner.global_time_budget_s", "must be > 0");
    if (!(time_budget_s > 0.0)) throw InvalidParameter("planner.time_budget_s", "must be > 0 (infinity: none)");
    if (global_samples < 1) throw InvalidParameter("planner.global_samples", "must be >= 1");
    if (global_starts < 1) throw InvalidParameter("planner.global_starts", "must be >= 1");
    transfer.validate();
}

namespace {

// The problem as the planner sees it: rotor bounds narrowed by the margin.
GraspProblem with_rotor_margin(const GraspProblem& p, double margin) {
    GraspProblem narrowed = p;
    const double span = p.vehicle.rotor_speed_max - p.vehicle.rotor_speed_min;
    narrowed.vehicle.rotor_speed_min += margin * span;
    narrowed.vehicle.rotor_speed_max -= margin * span;
    try {
        narrowed.vehicle.validate();
    } catch (const InvalidParameter& e) {
        throw InvalidParameter("planner.rotor_speed_margin",
                               std::string("leaves rotor bounds the vehicle cannot hover with (") + e.what() + ")");
    }
    return narrowed;
}

}  // namespace

PlanResult plan_grasp(const GraspProblem& original, const PlannerOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    original.validate();
    options.validate();
    const GraspProblem problem = with_rotor_margin(original, options.rotor_speed_margin);
    PlanResult result;
    std::optional<Evaluation> best;
    const auto deadline = options.time_budget_s < 1e9  // beyond that (infinity included): no deadline
                              ? t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                         std::chrono::duration<double>(options.time_budget_s))
                              : std::chrono::steady_clock::time_point::max();
    for (std::size_t i = 0; i < options.maneuvers.size(); ++i) {
        detail::CaseSearch s =
            detail::optimize_case(problem, options.maneuvers[i], options, static_cast<int>(i), deadline);
        result.candidates.push_back(s.outcome);
        result.time_budget_spent = result.time_budget_spent || s.out_of_time;
        if (s.best.feasible && (!best || s.best.cost < best->cost)) {
            best = std::move(s.best);
            result.kind = s.outcome.kind;
            result.parameters = s.outcome.parameters;
        }
    }
    if (best) {
        result.feasible = true;
        result.plan = detail::build_plan(problem, *best);
    } else {
        result.reason = infeasibility_reason(problem, result.candidates);
    }
    result.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

PlanResult evaluate_candidate(const GraspProblem& original, ManeuverKind kind, const ManeuverParameters& parameters,
                              const PlannerOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    original.validate();
    options.validate();
    const GraspProblem problem = with_rotor_margin(original, options.rotor_speed_margin);
    Evaluation e = detail::CandidateEvaluator(problem, kind, options.transfer)(parameters);
    if (e.feasible) {  // polished as optimize_case polishes its winners
        std::optional<Evaluation> polished = detail::polished_evaluation(problem, kind, parameters, options);
        if (polished && polished->cost < e.cost) e = std::move(*polished);
    }
    PlanResult result;
    result.kind = kind;
    result.parameters = parameters;
    CandidateOutcome c;
    c.kind = kind;
    c.parameters = parameters;
    c.evaluations = 1;
    c.feasible = c.initial_guess_feasible = e.feasible;
    if (e.feasible) {
        c.total_time = c.initial_guess_total_time = e.cost;
        result.feasible = true;
        result.plan = detail::build_plan(problem, e);
    } else {
        c.reason = result.reason = e.reason;
    }
    result.candidates.push_back(c);
    result.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace aerograsp
