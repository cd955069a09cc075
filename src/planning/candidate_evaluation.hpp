// Internal to the planner (not installed): one evaluation of Algorithm 1's loop body for
// fixed maneuver parameters, and the assembly of the returned plan.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "aerograsp/maneuvers/maneuver.hpp"
#include "aerograsp/planning/plan.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/transfer/transfer.hpp"

namespace aerograsp::detail {

// Objective value of an infeasible candidate: far above any plan's duration, growing
// with the violation so that a derivative-free search still sees a slope towards feasibility.
constexpr double kInfeasibleCost = 1e4;

bool is_horizontal(ManeuverKind kind);

/// The maneuver of `kind` with parameters q, starting at start_time on the target motion.
std::shared_ptr<GraspManeuver> make_maneuver(const GraspProblem& p, ManeuverKind kind, const ManeuverParameters& q,
                                             double start_time, const TargetMotion& target);

/// s with its position moved by `offset` and its yaw by `yaw_offset`.
FlatState shifted(FlatState s, const Eigen::Vector3d& offset, double yaw_offset = 0.0);
/// `o` for a transfer that ends where a closure begins: with an envelope, its approach is checked
/// (TransferEnvelope::approach, FlightLimits::approach_duration).
TransferOptions into_closure(TransferOptions o);

// One evaluation of Algorithm 1's loop body for fixed maneuver parameters.
struct Evaluation {
    bool feasible = false;
    double cost = kInfeasibleCost;  // T_i + T_g + T_f, or the penalty
    std::string reason;
    double transfer_in_duration = 0.0;
    // The maneuver is rebuilt at its real start time only for the returned plan: its
    // flat states depend on the time since t_g alone, so evaluations use t_g = 0.
    ManeuverKind kind = ManeuverKind::HorizontalCCW;
    ManeuverParameters parameters;
    TargetMotion target;  // at t_g
    std::optional<TransferTrajectory> transfer_in, transfer_out;
    TransferShape transfer_out_shape;
};

/// Algorithm 1's loop body: maneuver, both transfers (Algorithm 2) and the cost T_i + T_g + T_f.
class CandidateEvaluator {
public:
    CandidateEvaluator(const GraspProblem& problem, ManeuverKind kind, const TransferOptions& transfer);
    /// Never throws for parameters outside a maneuver's admissible set: that is an infeasible
    /// evaluation with its reason.
    Evaluation operator()(const ManeuverParameters& q) const;

private:
    Evaluation evaluate_free(const ManeuverParameters& q) const;
    Evaluation evaluate_fixed(const ManeuverParameters& q) const;
    Evaluation assemble(const ManeuverParameters& q, const TargetMotion& target, const GraspManeuver& m,
                        TransferTrajectory&& in, TransferTrajectory&& out, const TransferShape& out_shape,
                        double transfer_in_duration) const;

    const GraspProblem& p_;
    ManeuverKind kind_;
    TransferOptions transfer_;
};

/// Richer transfers (PlannerOptions::polish_extra_control_points): the search runs on the
/// paper's minimal splines, too slow otherwise for its inner loop; one re-solve of a winner
/// with extra control points optimized together with T is cheap. Returns the polished
/// evaluation of q when polishing is on and it is feasible, else nullopt.
std::optional<Evaluation> polished_evaluation(const GraspProblem& p, ManeuverKind kind, const ManeuverParameters& q,
                                              const PlannerOptions& options);

/// Whether a feasible evaluation made under other (looser) limits is inside p's flight
/// envelope: its transfers checked as Algorithm 2 certifies them (dense, refined extrema),
/// its closure as the evaluation checks it.
bool inside_envelope(const GraspProblem& p, const Evaluation& e, const TransferOptions& transfer);

/// The GraspPlan of a feasible evaluation, with the maneuver at its real start time.
GraspPlan build_plan(const GraspProblem& p, Evaluation& e);

}  // namespace aerograsp::detail
