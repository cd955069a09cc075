#include "planning/case_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <vector>

#include <nlopt.hpp>

#include "aerograsp/maneuvers/horizontal_maneuver.hpp"

namespace aerograsp::detail {
namespace {

// The optimization variables of a case and their box: zeta within half a turn of the
// guess; xi in eq. (16) for Class I (fixed at 0 when beta = pi) or within 1.2 rad of the
// hover value for Class II; xi_dot in [-3, 3] rad/s; T_g in [T_g^min, factor T_g^min].
class CaseVariables {
public:
    CaseVariables(const GraspProblem& p, ManeuverKind kind, const ManeuverParameters& guess, double factor)
        : kind_(kind), guess_(guess) {
        const double beta = p.gripper.beta, tmin = p.gripper.grasp_time_min;
        add(guess.zeta_g, guess.zeta_g - M_PI, guess.zeta_g + M_PI, 0.3, &ManeuverParameters::zeta_g);
        if (is_horizontal(kind)) {
            const Eigen::Vector2d iv = HorizontalCircularManeuver::admissible_xi_interval(beta);
            if (iv[1] > iv[0]) add(guess.xi_g, iv[0] + 1e-3 * (iv[1] - iv[0]), iv[1], 0.05, &ManeuverParameters::xi_g);
        } else {
            const double hover = M_PI - beta;
            add(guess.xi_g, std::max(hover - 1.2, -M_PI), std::min(hover + 1.2, M_PI), 0.05, &ManeuverParameters::xi_g);
            add(guess.xi_dot_g, -3.0, 3.0, 0.1, &ManeuverParameters::xi_dot_g);
        }
        add(guess.grasp_duration, tmin, factor * tmin, 0.1 * tmin, &ManeuverParameters::grasp_duration);
    }

    std::vector<double> initial() const { return x0_; }
    const std::vector<double>& lower() const { return lo_; }
    const std::vector<double>& upper() const { return hi_; }
    const std::vector<double>& steps() const { return step_; }
    std::size_t size() const { return x0_.size(); }

    ManeuverParameters parameters(const double* x) const {
        ManeuverParameters q = guess_;
        if (is_horizontal(kind_)) q.xi_dot_g = 0.0;
        for (std::size_t i = 0; i < fields_.size(); ++i) q.*fields_[i] = x[i];
        return q;
    }

    /// The variables of parameters q (inverse of parameters()), clamped into the box.
    std::vector<double> encode(const ManeuverParameters& q) const {
        std::vector<double> x(fields_.size());
        for (std::size_t i = 0; i < fields_.size(); ++i) x[i] = std::clamp(q.*fields_[i], lo_[i], hi_[i]);
        return x;
    }

private:
    void add(double value, double lo, double hi, double step, double ManeuverParameters::*field) {
        lo_.push_back(lo);
        hi_.push_back(hi);
        x0_.push_back(std::clamp(value, lo, hi));
        step_.push_back(std::min(step, 0.5 * (hi - lo)));
        fields_.push_back(field);
    }

    ManeuverKind kind_;
    ManeuverParameters guess_;
    std::vector<double> x0_, lo_, hi_, step_;
    std::vector<double ManeuverParameters::*> fields_;
};

nlopt::algorithm nlopt_algorithm(LocalAlgorithm a) {
    switch (a) {
        case LocalAlgorithm::Bobyqa: return nlopt::LN_BOBYQA;
        case LocalAlgorithm::Cobyla: return nlopt::LN_COBYLA;
        case LocalAlgorithm::Subplex: return nlopt::LN_SBPLX;
        case LocalAlgorithm::NelderMead: return nlopt::LN_NELDERMEAD;
    }
    return nlopt::LN_BOBYQA;
}

using Clock = std::chrono::steady_clock;

// How far below the ground the relaxed search of optimize_case puts it (m): beyond any
// plan's reach, and finite, as FlightLimits requires.
constexpr double kGroundOutOfReach = 1e6;

// Runs the searches of one case against one objective that counts evaluations, keeps the
// best feasible evaluation, reports progress and enforces the global stage's budgets.
class CaseOptimizer {
public:
    /// `evaluations_before`: of an earlier search of the same case, counted in the progress
    /// reports (so that a progress bar does not run backwards when a case is searched again).
    CaseOptimizer(const GraspProblem& p, ManeuverKind kind, const PlannerOptions& o, int case_index,
                  Clock::time_point deadline, int evaluations_before = 0)
        : problem_(p), o_(o), case_index_(case_index), evaluations_before_(evaluations_before), deadline_(deadline),
          guess_(o.initial_guess.resolve(p.gripper)),
          vars_(p, kind, guess_, o.max_grasp_duration_factor), evaluate_(p, kind, o.transfer) {
        search_.outcome.kind = kind;
    }

    CaseSearch run() {
        const std::vector<double> x0 = vars_.initial();
        search_.best = evaluate_(vars_.parameters(x0.data()));
        search_.outcome.parameters = vars_.parameters(x0.data());
        search_.outcome.evaluations = 1;
        search_.outcome.initial_guess_feasible = search_.best.feasible;
        if (search_.best.feasible) search_.outcome.initial_guess_total_time = search_.best.cost;
        const std::string guess_reason = search_.best.reason;

        std::vector<double> start = x0;
        int budget = std::max(o_.max_evaluations - 1, 1);
        if (!search_.best.feasible) start = restore_feasibility(x0, &budget);
        local_search(start, budget);
        // Polishing is not monotonic in the parameters, so the local stage's winner is
        // polished too: with it, the global stage can never end worse than the local one.
        const bool global = o_.global_strategy != GlobalStrategy::None;
        const std::optional<ManeuverParameters> local_best =
            global && search_.best.feasible ? std::optional<ManeuverParameters>(search_.outcome.parameters)
                                            : std::nullopt;
        run_global_stage();
        if (error_) std::rethrow_exception(error_);
        if (search_.best.feasible && !time_is_up()) {
            const ManeuverParameters global_best = search_.outcome.parameters;
            polish(global_best);
            if (local_best) polish(*local_best);
        }

        search_.outcome.feasible = search_.best.feasible;
        if (search_.best.feasible)
            search_.outcome.total_time = search_.best.cost;
        else
            search_.outcome.reason = guess_reason.empty() ? "no feasible parameters found" : guess_reason;
        return std::move(search_);
    }

private:
    // ---- the objective -----------------------------------------------------------------
    double evaluate(const double* x) {
        const ManeuverParameters q = vars_.parameters(x);
        Evaluation e = evaluate_(q);
        const double cost = e.cost;
        ++search_.outcome.evaluations;
        if (in_global_stage_) ++global_evaluations_;
        if (e.feasible && (!search_.best.feasible || e.cost < search_.best.cost)) {
            search_.best = std::move(e);
            search_.outcome.parameters = q;
        }
        report_progress();
        if (current_ && (time_is_up() || (in_global_stage_ && global_budget_spent()) ||
                         (stop_when_feasible_ && search_.best.feasible)))
            current_->force_stop();
        return cost;
    }

    // Whether the deadline has passed; when it has, the search is marked as cut short.
    bool time_is_up() {
        if (Clock::now() < deadline_) return false;
        search_.out_of_time = true;
        return true;
    }

    static double objective(unsigned, const double* x, double*, void* self) {
        return static_cast<CaseOptimizer*>(self)->evaluate(x);
    }

    void report_progress() {
        if (!o_.progress || error_) return;
        const double best = search_.best.feasible ? search_.best.cost : std::numeric_limits<double>::infinity();
        try {
            o_.progress({search_.outcome.kind, case_index_, static_cast<int>(o_.maneuvers.size()),
                         evaluations_before_ + search_.outcome.evaluations, planned_evaluations(), best});
        } catch (...) {  // e.g. KeyboardInterrupt from Python: stop and rethrow after NLopt
            error_ = std::current_exception();
            if (current_) current_->force_stop();
        }
    }

    int planned_evaluations() const {
        return o_.max_evaluations + (o_.global_strategy == GlobalStrategy::None ? 0 : o_.global_max_evaluations);
    }

    // ---- searches ------------------------------------------------------------------------
    // Runs `opt` from x; NLopt's "stopped" outcomes (forced, roundoff, limits) all leave the
    // best point recorded by the objective, which is all that counts.
    void run_nlopt(nlopt::opt& opt, std::vector<double> x) {
        if (error_ || time_is_up()) return;
        opt.set_lower_bounds(vars_.lower());
        opt.set_upper_bounds(vars_.upper());
        opt.set_min_objective(&CaseOptimizer::objective, this);
        current_ = &opt;
        double f = 0.0;
        try {
            opt.optimize(x, f);
        } catch (const nlopt::forced_stop&) {
        } catch (const nlopt::roundoff_limited&) {
        } catch (const std::invalid_argument&) {  // x on a degenerate bound: nothing to search
        }
        current_ = nullptr;
    }

    void local_search(const std::vector<double>& x0, int max_evaluations) {
        nlopt::opt opt(nlopt_algorithm(o_.local_algorithm), static_cast<unsigned>(vars_.size()));
        opt.set_initial_step(vars_.steps());
        opt.set_maxeval(std::max(max_evaluations, 1));
        opt.set_xtol_rel(o_.relative_tolerance);
        opt.set_ftol_abs(o_.relative_tolerance * 1e-2);
        run_nlopt(opt, x0);
    }

    // The feasibility phase (issue 10, item 6): from an infeasible guess, a time-minimizing
    // search sees only penalties, and a trust-region method like BOBYQA stops on their
    // plateaus. So the violation alone is minimized first (Subplex: robust on plateaus, with
    // wider steps), stopping at the first feasible point; should none be found, the paper's
    // hovering guess is tried. The time minimization then starts from the feasible point.
    // A case is infeasible only when neither finds feasible parameters.
    std::vector<double> restore_feasibility(const std::vector<double>& x0, int* budget) {
        const int before = search_.outcome.evaluations;
        {
            nlopt::opt opt(nlopt::LN_SBPLX, static_cast<unsigned>(vars_.size()));
            std::vector<double> steps = vars_.steps();
            for (double& h : steps) h *= 3.0;
            for (std::size_t i = 0; i < steps.size(); ++i)
                steps[i] = std::min(steps[i], 0.5 * (vars_.upper()[i] - vars_.lower()[i]));
            opt.set_initial_step(steps);
            opt.set_maxeval(std::max(*budget / 3, 1));
            opt.set_xtol_rel(o_.relative_tolerance);
            stop_when_feasible_ = true;
            run_nlopt(opt, x0);
            stop_when_feasible_ = false;
        }
        if (!search_.best.feasible && !time_is_up()) {
            ManeuverParameters hover = ManeuverGuess{}.resolve(problem_.gripper);
            hover.zeta_g = guess_.zeta_g;
            const std::vector<double> x = vars_.encode(hover);
            evaluate(x.data());
        }
        *budget = std::max(*budget - (search_.outcome.evaluations - before), 1);
        return search_.best.feasible ? vars_.encode(search_.outcome.parameters) : x0;
    }

    // Keeps q's polished evaluation (polished_evaluation) when it beats the best so far.
    void polish(const ManeuverParameters& q) {
        std::optional<Evaluation> e = polished_evaluation(problem_, search_.outcome.kind, q, o_);
        if (e && e->cost < search_.best.cost) {
            search_.best = std::move(*e);
            search_.outcome.parameters = q;
        }
    }

    // ---- the global stage ----------------------------------------------------------------
    bool global_budget_spent() {
        return time_is_up() || global_evaluations_ >= o_.global_max_evaluations ||
               std::chrono::duration<double>(Clock::now() - global_start_).count() >= o_.global_time_budget_s;
    }

    void run_global_stage() {
        if (o_.global_strategy == GlobalStrategy::None || error_) return;
        in_global_stage_ = true;
        global_start_ = Clock::now();
        if (o_.global_strategy == GlobalStrategy::Multistart)
            multistart();
        else
            direct_l();
        in_global_stage_ = false;
    }

    // Latin-hypercube samples of the box (one stratum per sample on every axis, strata
    // shuffled independently), seeded per case so that a plan is reproducible.
    std::vector<std::vector<double>> latin_hypercube(int n) {
        std::mt19937 rng(o_.seed + 7919u * static_cast<unsigned>(case_index_));
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<std::vector<double>> points(static_cast<std::size_t>(n), std::vector<double>(vars_.size()));
        for (std::size_t d = 0; d < vars_.size(); ++d) {
            std::vector<int> strata(static_cast<std::size_t>(n));
            std::iota(strata.begin(), strata.end(), 0);
            std::shuffle(strata.begin(), strata.end(), rng);
            const double lo = vars_.lower()[d], hi = vars_.upper()[d];
            for (int i = 0; i < n; ++i)
                points[static_cast<std::size_t>(i)][d] = lo + (hi - lo) * (strata[static_cast<std::size_t>(i)] + u(rng)) / n;
        }
        return points;
    }

    void multistart() {
        struct Sample {
            double cost;
            std::vector<double> x;
        };
        std::vector<Sample> samples;
        for (std::vector<double>& x : latin_hypercube(std::max(o_.global_samples, 1))) {
            if (global_budget_spent() || error_) return;
            const double cost = evaluate(x.data());
            samples.push_back({cost, std::move(x)});
        }
        std::sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.cost < b.cost; });
        const int starts = std::min<int>(o_.global_starts, static_cast<int>(samples.size()));
        const int remaining = o_.global_max_evaluations - global_evaluations_;
        for (int k = 0; k < starts && !global_budget_spent() && !error_; ++k) {
            if (samples[static_cast<std::size_t>(k)].cost >= kInfeasibleCost) break;  // only from feasible samples
            local_search(samples[static_cast<std::size_t>(k)].x, std::max(remaining / starts, 1));
        }
    }

    void direct_l() {
        {
            nlopt::opt opt(nlopt::GN_DIRECT_L, static_cast<unsigned>(vars_.size()));
            opt.set_maxeval(std::max(o_.global_max_evaluations * 2 / 3, 1));
            run_nlopt(opt, vars_.initial());
        }
        if (!search_.best.feasible || global_budget_spent()) return;
        local_search(vars_.encode(search_.outcome.parameters),
                     std::max(o_.global_max_evaluations - global_evaluations_, 1));
    }

    const GraspProblem& problem_;
    const PlannerOptions& o_;
    int case_index_;
    int evaluations_before_;
    Clock::time_point deadline_;
    ManeuverParameters guess_;
    CaseVariables vars_;
    CandidateEvaluator evaluate_;
    CaseSearch search_;
    nlopt::opt* current_ = nullptr;
    std::exception_ptr error_;
    bool in_global_stage_ = false;
    bool stop_when_feasible_ = false;  // the feasibility phase ends at its first feasible point
    int global_evaluations_ = 0;
    Clock::time_point global_start_;
};

// The problem with the ground lowered out of reach (no clearance): every other limit kept.
GraspProblem without_ground(const GraspProblem& p) {
    GraspProblem relaxed = p;
    relaxed.limits.ground = p.limits.ground - kGroundOutOfReach;
    relaxed.limits.ground_clearance = 0.0;
    return relaxed;
}

}  // namespace

// The ground is on in every plan but binds in few, and where it does not it still costs:
// candidates the search passes through on its way dip under it, and their penalties send
// the search a longer way round (paper (a): 120 evaluations instead of 105; issue 10,
// item 7). So each case is searched first with the ground out of reach, and its winner
// kept if it is above the ground anyway, by the same exact checks; only otherwise is the
// case searched again with the ground, exactly as it would have been from the start. A
// case the relaxed search finds infeasible is infeasible with the ground too (its limits
// only add to the relaxed ones), so it is not searched twice.
CaseSearch optimize_case(const GraspProblem& p, ManeuverKind kind, const PlannerOptions& o, int case_index,
                         Clock::time_point deadline) {
    const GraspProblem relaxed = without_ground(p);
    CaseSearch first = CaseOptimizer(relaxed, kind, o, case_index, deadline).run();
    if (!first.best.feasible || inside_envelope(p, first.best, o.transfer)) return first;
    CaseSearch second = CaseOptimizer(p, kind, o, case_index, deadline, first.outcome.evaluations).run();
    second.outcome.evaluations += first.outcome.evaluations;
    second.out_of_time = second.out_of_time || first.out_of_time;
    return second;
}

}  // namespace aerograsp::detail
