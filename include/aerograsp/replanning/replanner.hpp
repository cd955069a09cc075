// Online re-planning of a grasp whose target motion is only estimated while flying.
//
// The replanner holds the plan being flown. replan(t, estimate) solves Problem 1 again from
// the current plan's REFERENCE flat state at t to the same goal, for the target the
// estimate predicts, warm-started from the current plan's maneuver parameters, and keeps
// whichever of the current and the new plan is better (the policy below).
//
// Why from the reference and not from the measured vehicle state: the new plan then meets
// the old one at t in position, velocity, acceleration and jerk (and yaw, yaw rate), so the
// reference the controller tracks, and hence its commanded thrust direction and body rates,
// stay continuous across the switch (only the snap and the yaw acceleration, which enter the
// feed-forward angular acceleration, jump). The tracking error is left to the controller,
// whose integral and feedback are built for it. Planning from the measured state would
// instead inject the sensor noise and the tracking error into the reference at every
// re-plan (a jump of the reference and of its feed-forward at 50 Hz), and it would need the
// acceleration and jerk, which are not measured.
//
// The target: an estimate (p, v) at time t_e predicts O_T(t) = p + v (t - t_e). The planner's
// free timing would put the target at p when the grasp starts, which ignores that the target
// moves during the remaining transfer; the re-plan therefore uses fixed timing with
// reference_time = t_e and the window [t, inf), so that the grasp starts where the target
// will be at the grasp start t_g: p + v (t_g - t_e), whatever transfer time the search picks.
//
// Policy of one replan(t, estimate):
//  1. Once the grasp has started (t >= t_g - freeze_time) the maneuver is committed: no
//     re-plan (Committed).
//  2. The current plan still grasps the estimated target ("consistent") when the target it
//     plans for stays within position_tolerance of the estimate's prediction over the whole
//     closure [t_g, t_g + T_g^min] (both move at constant velocity, so the larger of the
//     two end-point distances) and their velocities differ by at most velocity_tolerance.
//  3. Re-plan: the same maneuver kind only (a switch of class mid-flight would throw away
//     the warm start), initial guess = the current parameters, max_evaluations objective
//     evaluations, cut short at the wall-clock deadline (the best plan found by then is
//     judged as any other; ReplanOutcome::deadline_reached says so).
//  4. An infeasible re-plan keeps the current plan (Infeasible). A consistent current
//     plan is replaced only by a plan ending at least min_improvement earlier (otherwise
//     NotFaster); an inconsistent one by any feasible plan (Adopted), since continuing it
//     would miss the estimated target.
//
// Latency and blending (for a real vehicle, issue 14): a re-plan called at t is planned
// from the flown reference at t + latency (the solve time: on a vehicle the plan computed
// at t can only be flown once it exists) and takes over from then on, blended into the
// flown reference over blend_time (ReferenceBlend), so that the reference the controller
// tracks stays continuous up to the snap instead of the jerk. Without the blend, the snap,
// hence the feed-forward angular acceleration, jumps at every adopted re-plan, which
// lagging rotors cannot follow. A re-plan whose blend would not be over by the grasp
// start is not made (Committed): the grasp is flown on one plan.
#pragma once

#include <limits>
#include <optional>
#include <string>

#include "aerograsp/planning/plan.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/replanning/reference_blend.hpp"
#include "aerograsp/replanning/target_estimator.hpp"

namespace aerograsp {

/// Settings of the replanner (SI units).
struct ReplannerOptions {
    /// Settings of every re-plan (transfer options, rotor-speed margin, local algorithm,
    /// tolerances). Its maneuvers, initial_guess and max_evaluations are replaced by the
    /// replanner's (the current kind, the current parameters, max_evaluations below), its
    /// global stage and richer-transfer polish are turned off (a re-plan is a local
    /// refinement on a millisecond budget); its progress callback, if any, is still called.
    PlannerOptions planner;
    int max_evaluations = 8;         ///< objective evaluations per re-plan, >= 1
    /// s of wall-clock time after which a re-plan stops with the best plan it has found
    /// (PlannerOptions::time_budget_s), > 0. Checked after every objective evaluation, so
    /// one evaluation may overrun it; the first (the current parameters) is always made.
    double deadline = 0.01;
    double position_tolerance = 0.005;  ///< m, > 0: see "consistent" above
    double velocity_tolerance = 0.02;   ///< m/s, > 0
    double min_improvement = 1e-3;      ///< s, >= 0
    double freeze_time = 0.0;           ///< s, >= 0: no re-plan this close to the grasp start
    /// s, >= 0: a re-plan called at t plans from the reference at t + latency and is flown
    /// from then on (the solve time of a re-plan on the vehicle; 0: instantly).
    double latency = 0.0;
    /// s, >= 0: window over which an adopted plan is blended into the flown reference (see
    /// ReferenceBlend; 0: the new plan replaces the reference at once, continuous up to jerk).
    double blend_time = 0.1;
    /// rad/s^2, > 0 (inf, the default: no limit): a new plan whose feed-forward angular
    /// acceleration |omega'| exceeds this somewhere between its start and its grasp start
    /// (sampled at 200 Hz) is not adopted unless the current plan's is larger still over the
    /// same span (TooAggressive). For a vehicle whose rotors lag: late re-plans squeeze the
    /// attitude change before the grasp into a short time, lagging rotors cannot produce
    /// the torque that takes, and the gripper, on its arm, turns the attitude-rate error
    /// into a velocity error (15 rad/s^2 suits 20 ms of lag on paper example (a),
    /// docs/robustness.md). An ideal vehicle flies those late corrections, and they are
    /// what makes its grasps precise: there a limit costs precision.
    double max_angular_acceleration = std::numeric_limits<double>::infinity();
    /// Where the transfer searches of a re-plan start, in [0, 1): their duration_min is this
    /// fraction of the current plan's shorter remaining transfer (never below
    /// planner.transfer.duration_min). Algorithm 2 scans durations upwards from duration_min
    /// and a re-plan's transfers are close to the current ones, so a scan from 0.05 s spends
    /// most of its steps on durations far too short (measured: tools/bench/bench_replan.cpp). A
    /// transfer shorter than this floor is not found (the floor is returned instead, still
    /// feasible). 0 keeps planner.transfer.duration_min.
    double scan_start_fraction = 0.5;
    /// Throws InvalidParameter ("replanner.<name>") on a bad value (and validates planner).
    void validate() const;
};

/// What one replan call decided.
enum class ReplanDecision {
    Adopted,          ///< the new plan replaced the current one
    NotFaster,        ///< the current plan still grasps and the new one does not end earlier
    Infeasible,       ///< no feasible plan was found: the current plan is kept
    Committed,        ///< the grasp has started (or is within freeze_time): no re-plan
    TooAggressive,    ///< the new plan's angular acceleration exceeds max_angular_acceleration
};
std::string to_string(ReplanDecision decision);

/// Outcome of one replan call.
struct ReplanOutcome {
    ReplanDecision decision = ReplanDecision::Committed;
    double time = 0.0;            ///< s, the re-plan time t
    std::string reason;           ///< why the re-plan was infeasible (empty otherwise)
    double solve_time_s = 0.0;    ///< s of wall-clock time spent (0 when Committed)
    int evaluations = 0;          ///< objective evaluations spent
    bool deadline_reached = false;  ///< the deadline cut the search short (see deadline)
    /// m: largest |O_T the current plan grasps - the estimate's prediction| over the current
    /// plan's closure [t_g, t_g + T_g^min], before the decision (what continuing the current
    /// plan would miss the estimated target by).
    double predicted_miss = 0.0;
    double predicted_velocity_miss = 0.0;  ///< m/s, likewise for the velocity
    double end_time = 0.0;        ///< s, end of the plan held after the call
    double grasp_start_time = 0.0;  ///< s, t_g of the plan held after the call
};

/// The online re-planner (policy in the header comment).
class Replanner {
public:
    /// `problem` is the original request (its goal, vehicle, gripper and action are kept);
    /// `initial` a feasible result of plan_grasp for it, flown from its start. Throws
    /// InvalidParameter ("initial") when it is infeasible, and on bad options.
    Replanner(const GraspProblem& problem, const PlanResult& initial, const ReplannerOptions& options = {});

    /// One re-plan at t (s, t + latency in [plan().start_time(), plan().end_time()]) for the target
    /// `estimate` (any estimate time: it is extrapolated at its velocity). Throws
    /// InvalidParameter ("t", "estimate") on out-of-range or non-finite input.
    ReplanOutcome replan(double t, const TargetEstimate& estimate);

    /// The problem replan(t, estimate) solves: the flown reference at t + latency as start,
    /// the estimated target in fixed timing from then on.
    GraspProblem replanning_problem(double t, const TargetEstimate& estimate) const;

    /// The reference to fly at t (s, not before the last replan call: older plans are
    /// forgotten once their blend is over): the adopted plans blended (ReferenceBlend), each
    /// evaluated within its own [start, end].
    FlatState reference(double t) const { return blend_.at(t); }

    /// The plan adopted last (what the reference becomes once its blend is over).
    const GraspPlan& plan() const { return *plan_; }
    ManeuverKind kind() const { return kind_; }
    const ManeuverParameters& parameters() const { return parameters_; }
    const GraspProblem& problem() const { return problem_; }
    const ReplannerOptions& options() const { return options_; }
    int adopted_count() const { return adopted_; }  ///< plans adopted since construction

private:
    PlannerOptions replan_options(double t) const;

    GraspProblem problem_;
    ReplannerOptions options_;
    std::optional<GraspPlan> plan_;  // always set; optional because GraspPlan has no default
    ReferenceBlend blend_;
    ManeuverKind kind_;
    ManeuverParameters parameters_;
    int adopted_ = 0;
};

}  // namespace aerograsp
