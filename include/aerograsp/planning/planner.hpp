// The compound planner of Algorithm 1: for each maneuver case, optimize the maneuver
// parameters (zeta_g, xi_g, T_g and, for Class II, xi_dot_g) so that T_i + T_g + T_f is
// minimal, each transfer being a minimum-time Algorithm 2 solve; return the best case.
#pragma once

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "aerograsp/model/flight_limits.hpp"
#include "aerograsp/model/gripper.hpp"
#include "aerograsp/maneuvers/maneuver.hpp"
#include "aerograsp/planning/plan.hpp"
#include "aerograsp/transfer/transfer.hpp"
#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// How the target's motion is tied to time.
enum class TargetTiming {
    Free,   ///< rendezvous wherever the UAV meets the state (position, velocity): the paper's Sec. V
    Fixed,  ///< O_T(t) = position + velocity (t - reference_time), and the grasp lies in the window
};

/// The target as a scenario describes it.
struct TargetSpec {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m: at the grasp start (free) or at reference_time (fixed)
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, constant during the grasp
    TargetTiming timing = TargetTiming::Free;
    double reference_time = 0.0;  ///< s, fixed timing only
    double window_start = -std::numeric_limits<double>::infinity();  ///< s, fixed timing only
    double window_end = std::numeric_limits<double>::infinity();     ///< s, fixed timing only
};

/// Problem 1: from `start` at `start_time` to `goal`, grasping the target on the way.
struct GraspProblem {
    VehicleParams vehicle;
    GripperParams gripper;
    FlatState start;          ///< r..r''' and psi, psi' are used (snap, psi'' are ignored)
    double start_time = 0.0;  ///< s
    FlatState goal;
    TargetSpec target;
    GripperAction action = GripperAction::Grasp;
    /// The flight envelope every part of the plan stays inside (transfers and closure). It
    /// lives in the problem, not in the planner options, because it describes the vehicle
    /// and its environment, like `vehicle`: the ground at z = 0 by default.
    FlightLimits limits;
    /// Throws InvalidParameter naming the field on any non-finite or inconsistent value,
    /// on invalid limits, and ("start.position", "goal.position", "target.position") on a
    /// start or goal outside the position envelope or a target below the ground.
    void validate() const;
};

/// Parameters of one gripper-closure maneuver (Sec. III).
struct ManeuverParameters {
    double zeta_g = 0.0;          ///< rad, azimuth of O_B around O_T at t_g
    double xi_g = 0.0;            ///< rad, zenith distance at t_g
    double xi_dot_g = 0.0;        ///< rad/s, Class II only (0 for Class I)
    double grasp_duration = 0.0;  ///< s, T_g >= T_g^min
};

/// Initial guess of the optimization; unset entries take the paper's hovering guess
/// zeta_g = pi/2, xi_g = pi - beta, xi_dot_g = 0, T_g = T_g^min.
struct ManeuverGuess {
    std::optional<double> zeta_g, xi_g, xi_dot_g, grasp_duration;
    ManeuverParameters resolve(const GripperParams& gripper) const;
};

/// Progress of a running plan, for progress bars.
struct PlannerProgress {
    ManeuverKind kind = ManeuverKind::HorizontalCCW;  ///< case being optimized
    int case_index = 0;          ///< 0-based index in PlannerOptions::maneuvers
    int case_count = 0;
    int evaluations = 0;         ///< objective evaluations so far in this case
    int max_evaluations = 0;
    double best_total_time = std::numeric_limits<double>::infinity();  ///< s, +inf while nothing feasible was found
};

/// Derivative-free NLopt algorithm of the per-case search (the objective is piecewise
/// smooth: each transfer time is itself the result of a search).
enum class LocalAlgorithm {
    Bobyqa,      ///< NLopt LN_BOBYQA: quadratic trust-region models (the default: fewest evaluations)
    Cobyla,      ///< NLopt LN_COBYLA: linear models
    Subplex,     ///< NLopt LN_SBPLX: Nelder-Mead on subspaces
    NelderMead,  ///< NLopt LN_NELDERMEAD
};
std::string to_string(LocalAlgorithm algorithm);
LocalAlgorithm local_algorithm_from_string(const std::string& name);

/// Global stage run per case after the local search from the initial guess (issue 6):
/// the paper's gradient search gets stuck in local minima (its Sec. V).
enum class GlobalStrategy {
    None,        ///< local search from the initial guess only (the paper's Algorithm 1)
    Multistart,  ///< seeded Latin-hypercube samples of the box, local searches from the best
    DirectL,     ///< NLopt GN_DIRECT_L over the box, then a local search from its best point
};
std::string to_string(GlobalStrategy strategy);
GlobalStrategy global_strategy_from_string(const std::string& name);

struct PlannerOptions {
    std::vector<ManeuverKind> maneuvers{ManeuverKind::HorizontalCCW, ManeuverKind::HorizontalCW,
                                        ManeuverKind::Vertical};
    ManeuverGuess initial_guess;
    TransferOptions transfer;        ///< Algorithm 2 settings for both transfers
    LocalAlgorithm local_algorithm = LocalAlgorithm::Bobyqa;
    int max_evaluations = 300;       ///< objective evaluations per case
    double relative_tolerance = 1e-3;  ///< on the parameters and the total time
    double max_grasp_duration_factor = 4.0;  ///< T_g is searched in [T_g^min, factor T_g^min]
    /// DIRECT-L by default: on both paper examples and seeded random problems it shortened
    /// the plan most often (docs/planning.md, "Global stage"); None reproduces the paper.
    GlobalStrategy global_strategy = GlobalStrategy::DirectL;
    /// Objective evaluations of the global stage per case (deterministic budget) ...
    int global_max_evaluations = 240;
    /// ... and its wall-clock cap per case, s (whichever ends the stage first). The default
    /// is a safety net only, so that by default a plan does not depend on machine load.
    double global_time_budget_s = 10.0;
    /// Wall-clock budget of the whole solve, s (> 0; infinity, or >= 1e9: none). When spent, the
    /// searches stop at their next objective evaluation (remaining cases keep their initial
    /// guess, the polish is skipped) and the best plan found by then is returned. It makes
    /// a plan depend on the machine's speed and load: for real-time re-planning, not for
    /// reproducible plans.
    double time_budget_s = std::numeric_limits<double>::infinity();
    int global_samples = 48;   ///< Multistart: Latin-hypercube samples per case
    int global_starts = 3;     ///< Multistart: local searches from the best samples
    unsigned seed = 1;         ///< of the Multistart samples
    /// Richer transfers (issue 6): after the search, both transfers of the best plan are
    /// solved again with this many extra position control points, optimized together with
    /// T (TransferOptions::extra_position_control_points, by transfer.shape_search); kept
    /// only when shorter. 0: off (the paper's minimal splines). 2 with the gradient search
    /// keeps the closed-loop tests' tracking margins; 3-8 give shorter plans (paper (a)
    /// 4.31 s with 3, 3.96 s with 8, against 4.63 s) that the simulated vehicle with a 20 ms
    /// motor lag tracks less well (docs/transfers.md).
    int polish_extra_control_points = 2;
    /// Extra yaw control points of the same polish (TransferOptions::extra_yaw_control_points),
    /// added last to the polished transfer and kept only when shorter; used only when
    /// polish_extra_control_points > 0, so 0 there still means the paper's minimal splines.
    /// In [0, 8]. 0 by default: 2 shortened the reference set's transfers by about 0.3 % for
    /// a third more solve time (docs/transfers.md).
    int polish_extra_yaw_control_points = 0;
    /// rad/s^2, > 0 (+inf: off): every rotor's |dw_i/dt| within the smooth pieces of the
    /// polish's bounded levels (polish_bounded_extra_control_points), or of every polished
    /// transfer when there are none (TransferOptions::max_rotor_acceleration), so that a
    /// motor with a time constant tau lags them by at most about tau times it. The minimal
    /// splines of the case search are not bound by it (the paper's configuration, with the
    /// polish off, is unchanged).
    double polish_max_rotor_acceleration = std::numeric_limits<double>::infinity();
    /// Further position control points of the polish, in [0, 8], after its
    /// polish_extra_control_points: gradient levels whose transfers keep
    /// polish_max_rotor_acceleration, each kept only when shorter
    /// (TransferOptions::bounded_extra_position_control_points).
    int polish_bounded_extra_control_points = 0;
    /// rad/s^2, > 0 (+inf: off): the polished transfers' jump of the body angular acceleration
    /// where they meet the maneuver and the start or goal (TransferOptions::
    /// max_end_angular_acceleration_jump; on the same transfers as polish_max_rotor_acceleration).
    double polish_max_end_angular_acceleration_jump = std::numeric_limits<double>::infinity();
    /// Fraction of the rotor-speed range [w_min, w_max] kept free for feedback: the plan
    /// uses only [w_min + m (w_max - w_min), w_max - m (w_max - w_min)]. 0 (the paper's
    /// problem) gives the fastest plan; a tracking controller facing model errors needs
    /// some authority left (docs/simulation.md). In [0, 0.45].
    double rotor_speed_margin = 0.0;
    /// Called after every objective evaluation (may be empty). Exceptions propagate.
    std::function<void(const PlannerProgress&)> progress;
    void validate() const;
};

/// Outcome of one maneuver case.
struct CandidateOutcome {
    ManeuverKind kind = ManeuverKind::HorizontalCCW;
    bool feasible = false;
    std::string reason;                ///< why no feasible plan was found (empty when feasible)
    double total_time = 0.0;           ///< s, best T_i + T_g + T_f (0 when infeasible)
    double initial_guess_total_time = 0.0;  ///< s, the initial guess's (0 when it is infeasible)
    bool initial_guess_feasible = false;
    ManeuverParameters parameters;     ///< of the best plan (the initial guess when infeasible)
    int evaluations = 0;
};

/// Result of plan_grasp.
struct PlanResult {
    bool feasible = false;
    std::string reason;                 ///< why no case was feasible (empty when feasible)
    std::optional<GraspPlan> plan;      ///< the best plan, when feasible
    ManeuverKind kind = ManeuverKind::HorizontalCCW;  ///< its case
    ManeuverParameters parameters;      ///< its maneuver parameters
    std::vector<CandidateOutcome> candidates;  ///< one per case tried, in order
    double solve_time_s = 0.0;          ///< wall-clock time of the whole solve
    bool time_budget_spent = false;     ///< the search was cut short by options.time_budget_s
};

/// Algorithm 1 over the cases of `options.maneuvers`. Never returns a plan violating the
/// rotor bounds or the grasp timing as feasible, and never one slower than the initial
/// guess's plan. Throws InvalidParameter on bad input; infeasibility is a result, not an
/// exception.
PlanResult plan_grasp(const GraspProblem& problem, const PlannerOptions& options = {});

/// Evaluates one candidate: the plan of `kind` with `parameters` exactly (no
/// optimization), with the transfer settings and rotor-speed margin of `options`. The
/// plan is a deterministic function of these, so a plan is rebuilt exactly from its
/// problem, options, kind and parameters. Infeasible (with the reason) when a transfer,
/// the maneuver's rotor bounds or the timing fail.
PlanResult evaluate_candidate(const GraspProblem& problem, ManeuverKind kind, const ManeuverParameters& parameters,
                              const PlannerOptions& options = {});

}  // namespace aerograsp
