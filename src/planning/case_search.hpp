// Internal to the planner (not installed): the search over one maneuver case's parameters.
#pragma once

#include <chrono>

#include "aerograsp/planning/planner.hpp"
#include "planning/candidate_evaluation.hpp"

namespace aerograsp::detail {

/// Best evaluation of one case and its outcome.
struct CaseSearch {
    CandidateOutcome outcome;
    Evaluation best;
    bool out_of_time = false;  ///< the deadline cut the search short
};

/// Algorithm 1 for one case: a local derivative-free search from the initial guess, then
/// the optional global stage of options.global_strategy, then the winners' transfers
/// re-solved with extra control points (options.polish_extra_control_points). The best
/// feasible evaluation seen anywhere is kept, so the result is never worse than the guess
/// nor than the local search alone. At `deadline` (PlannerOptions::time_budget_s) every
/// search stops at its next evaluation and the best so far is returned.
CaseSearch optimize_case(const GraspProblem& p, ManeuverKind kind, const PlannerOptions& o, int case_index,
                         std::chrono::steady_clock::time_point deadline);

}  // namespace aerograsp::detail
