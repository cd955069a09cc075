#include "aerograsp/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <sstream>

#include <nlopt.hpp>

#include "aerograsp/errors.hpp"
#include "aerograsp/horizontal_maneuver.hpp"
#include "aerograsp/vertical_maneuver.hpp"

namespace aerograsp {
namespace {

// Objective value of an infeasible candidate: far above any plan's duration, growing
// with the violation so that a derivative-free search still sees a slope towards feasibility.
constexpr double kInfeasibleCost = 1e4;

std::string format_seconds(double t) {
    std::ostringstream s;
    s << t << " s";
    return s.str();
}

void require_finite_vector(const Eigen::Vector3d& v, const std::string& field) {
    for (int i = 0; i < 3; ++i) require_finite(v[i], field);
}

void require_finite_flat(const FlatState& s, const std::string& name) {
    require_finite_vector(s.position, name + ".position");
    require_finite_vector(s.velocity, name + ".velocity");
    require_finite_vector(s.acceleration, name + ".acceleration");
    require_finite_vector(s.jerk, name + ".jerk");
    require_finite(s.yaw, name + ".yaw");
    require_finite(s.yaw_rate, name + ".yaw_rate");
}

bool is_horizontal(ManeuverKind kind) { return kind != ManeuverKind::Vertical; }

std::shared_ptr<GraspManeuver> make_maneuver(const GraspProblem& p, ManeuverKind kind, const ManeuverParameters& q,
                                             double start_time, const TargetMotion& target) {
    if (is_horizontal(kind)) {
        const int sign = kind == ManeuverKind::HorizontalCW ? -1 : 1;
        return std::make_shared<HorizontalCircularManeuver>(p.vehicle, p.gripper, q.zeta_g, q.xi_g, sign,
                                                            q.grasp_duration, start_time, target);
    }
    return std::make_shared<VerticalCircularManeuver>(p.vehicle, p.gripper, q.zeta_g, q.xi_g, q.xi_dot_g,
                                                      q.grasp_duration, start_time, target);
}

FlatState shifted(FlatState s, const Eigen::Vector3d& offset, double yaw_offset = 0.0) {
    s.position += offset;
    s.yaw += yaw_offset;
    return s;
}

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

Evaluation infeasible(std::string reason, double violation) {
    Evaluation e;
    e.reason = std::move(reason);
    e.cost = kInfeasibleCost * (1.0 + std::min(std::max(violation, 0.0), 10.0));
    return e;
}

// Rotor-speed violation of a maneuver, normalized as in feasibility.hpp.
double maneuver_violation(const GraspManeuver& m) {
    const Eigen::Vector2d r = m.rotor_speed_range();
    const VehicleParams& v = m.vehicle();
    return std::max((r[1] - v.rotor_speed_max) / v.rotor_speed_max, (v.rotor_speed_min - r[0]) / v.rotor_speed_min);
}

// Fixed timing: the smallest transfer-in duration T in [lo, hi] whose fixed-duration
// transfer to the maneuver start (which moves with the target, so depends on T) passes
// Constraint 2. Geometric scan for the first feasible T, then bisection against the
// last infeasible one; the result is certified by an exact check.
struct FixedTimingLeg {
    bool found = false;
    double duration = 0.0;
    double violation = 0.0;
};

FixedTimingLeg fixed_time_transfer(const GraspProblem& p, const FlatState& start_at_reference, double lo, double hi,
                                   const TransferOptions& options) {
    FeasibilityOptions fast = options.feasibility;
    fast.stop_at_first_violation = true;
    fast.exact_range = false;
    const Eigen::Vector3d v = p.target.velocity;
    auto violation_at = [&](double T, const FeasibilityOptions& o) {
        const double t_g = p.start_time + T;
        const FlatState goal = shifted(start_at_reference, v * (t_g - p.target.reference_time));
        return TransferTrajectory(p.start, goal, T).check_rotor_speeds(p.vehicle, o).max_violation;
    };
    FixedTimingLeg leg;
    leg.violation = std::numeric_limits<double>::infinity();
    double previous = -1.0;
    for (double T = lo; T <= hi * (1.0 + 1e-12); T = (T >= hi ? hi * 2.0 : std::min(T * options.grid_ratio, hi))) {
        const double violation = violation_at(T, fast);
        leg.violation = std::min(leg.violation, violation);
        if (violation <= 0.0) {
            double bad = previous, good = T;
            while (bad > 0.0 && good - bad > options.duration_tolerance * good) {
                const double mid = 0.5 * (bad + good);
                (violation_at(mid, fast) <= 0.0 ? good : bad) = mid;
            }
            // Certify with the exact check, stepping up within the bracket if needed.
            for (int k = 0; k < 20 && good <= hi; ++k, good *= 1.0 + options.duration_tolerance) {
                if (violation_at(good, options.feasibility) <= 0.0) {
                    leg.found = true;
                    leg.duration = good;
                    return leg;
                }
            }
        }
        previous = T;
        if (T >= hi) break;
    }
    return leg;
}

class CandidateEvaluator {
public:
    CandidateEvaluator(const GraspProblem& problem, ManeuverKind kind, const TransferOptions& transfer)
        : p_(problem), kind_(kind), transfer_(transfer) {}

    Evaluation operator()(const ManeuverParameters& q) const {
        try {
            return p_.target.timing == TargetTiming::Free ? evaluate_free(q) : evaluate_fixed(q);
        } catch (const Error& e) {  // a maneuver outside its admissible set, a singular state
            return infeasible(std::string("maneuver: ") + e.what(), 1.0);
        }
    }

private:
    Evaluation evaluate_free(const ManeuverParameters& q) const {
        const TargetMotion target{p_.target.position, p_.target.velocity};
        const std::shared_ptr<GraspManeuver> m = make_maneuver(p_, kind_, q, 0.0, target);
        if (const double mv = maneuver_violation(*m); mv > 0.0)
            return infeasible("maneuver: rotor speeds leave [w_min, w_max] during the grasp", mv);
        TransferResult in = plan_transfer(p_.start, m->start_flat_state(), p_.vehicle, transfer_);
        if (!in.feasible()) return infeasible("transfer in: " + in.reason, 1.0);
        TransferResult out = plan_transfer(m->end_flat_state(), p_.goal, p_.vehicle, transfer_);
        if (!out.feasible()) return infeasible("transfer out: " + out.reason, 1.0);
        return assemble(q, target, *m, std::move(*in.trajectory), std::move(*out.trajectory), out.shape, in.duration);
    }

    Evaluation evaluate_fixed(const ManeuverParameters& q) const {
        const TargetSpec& tg = p_.target;
        const TargetMotion at_reference{tg.position, tg.velocity};
        const std::shared_ptr<GraspManeuver> m0 = make_maneuver(p_, kind_, q, 0.0, at_reference);
        if (const double mv = maneuver_violation(*m0); mv > 0.0)
            return infeasible("maneuver: rotor speeds leave [w_min, w_max] during the grasp", mv);
        const double lo = std::max(tg.window_start - p_.start_time, transfer_.duration_min);
        const double hi = std::min(tg.window_end - q.grasp_duration - p_.start_time, transfer_.duration_max);
        if (lo > hi)
            return infeasible("timing: the grasp of " + format_seconds(q.grasp_duration) +
                                  " does not fit in the target window after the start",
                              (lo - hi) / std::max(q.grasp_duration, 1e-3));
        const FixedTimingLeg leg = fixed_time_transfer(p_, m0->start_flat_state(), lo, hi, transfer_);
        if (!leg.found)
            return infeasible("transfer in: no duration reaches the target inside its window within the rotor bounds",
                              leg.violation);
        const Eigen::Vector3d shift = tg.velocity * (p_.start_time + leg.duration - tg.reference_time);
        const TargetMotion target{tg.position + shift, tg.velocity};
        TransferTrajectory in(p_.start, shifted(m0->start_flat_state(), shift), leg.duration);
        TransferResult out = plan_transfer(shifted(m0->end_flat_state(), shift), p_.goal, p_.vehicle, transfer_);
        if (!out.feasible()) return infeasible("transfer out: " + out.reason, 1.0);
        return assemble(q, target, *m0, std::move(in), std::move(*out.trajectory), out.shape, leg.duration);
    }

    Evaluation assemble(const ManeuverParameters& q, const TargetMotion& target, const GraspManeuver& m,
                        TransferTrajectory&& in, TransferTrajectory&& out, const TransferShape& out_shape,
                        double transfer_in_duration) const {
        Evaluation e;
        e.feasible = true;
        e.transfer_in_duration = transfer_in_duration;
        e.cost = transfer_in_duration + m.duration() + out.duration();
        e.kind = kind_;
        e.parameters = q;
        e.target = target;
        e.transfer_in.emplace(std::move(in));
        e.transfer_out.emplace(std::move(out));
        e.transfer_out_shape = out_shape;
        return e;
    }

    const GraspProblem& p_;
    ManeuverKind kind_;
    TransferOptions transfer_;
};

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

struct CaseSearch {
    CandidateOutcome outcome;
    Evaluation best;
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

// Algorithm 1 for one case: a derivative-free NLopt search (the objective is piecewise
// smooth and each transfer time is itself the result of a search) from the guess, keeping
// the best feasible evaluation seen, so the result is never worse than the guess.
CaseSearch optimize_case(const GraspProblem& p, ManeuverKind kind, const PlannerOptions& o, int case_index) {
    const ManeuverParameters guess = o.initial_guess.resolve(p.gripper);
    const CaseVariables vars(p, kind, guess, o.max_grasp_duration_factor);
    const CandidateEvaluator evaluate(p, kind, o.transfer);

    CaseSearch s;
    s.outcome.kind = kind;
    const ManeuverParameters start = vars.parameters(vars.initial().data());
    s.best = evaluate(start);
    s.outcome.parameters = start;
    s.outcome.evaluations = 1;
    s.outcome.initial_guess_feasible = s.best.feasible;
    if (s.best.feasible) s.outcome.initial_guess_total_time = s.best.cost;
    const std::string guess_reason = s.best.reason;

    struct Context {
        const CaseVariables* vars;
        const CandidateEvaluator* evaluate;
        CaseSearch* search;
        const PlannerOptions* options;
        int case_index;
        std::exception_ptr error;
        nlopt::opt* opt;
    };
    nlopt::opt opt(nlopt_algorithm(o.local_algorithm), static_cast<unsigned>(vars.size()));
    Context ctx{&vars, &evaluate, &s, &o, case_index, nullptr, &opt};
    auto objective = [](unsigned, const double* x, double*, void* data) -> double {
        auto* c = static_cast<Context*>(data);
        const ManeuverParameters q = c->vars->parameters(x);
        Evaluation e = (*c->evaluate)(q);
        const double cost = e.cost;
        ++c->search->outcome.evaluations;
        if (e.feasible && (!c->search->best.feasible || e.cost < c->search->best.cost)) {
            c->search->best = std::move(e);
            c->search->outcome.parameters = q;
        }
        if (c->options->progress) {
            try {
                c->options->progress({c->search->outcome.kind, c->case_index,
                                      static_cast<int>(c->options->maneuvers.size()), c->search->outcome.evaluations,
                                      c->options->max_evaluations,
                                      c->search->best.feasible ? c->search->best.cost
                                                               : std::numeric_limits<double>::infinity()});
            } catch (...) {  // e.g. KeyboardInterrupt from Python: stop and rethrow after NLopt
                c->error = std::current_exception();
                c->opt->force_stop();
            }
        }
        return cost;
    };
    opt.set_lower_bounds(vars.lower());
    opt.set_upper_bounds(vars.upper());
    opt.set_initial_step(vars.steps());
    opt.set_min_objective(objective, &ctx);
    opt.set_maxeval(std::max(o.max_evaluations - 1, 1));
    opt.set_xtol_rel(o.relative_tolerance);
    opt.set_ftol_abs(o.relative_tolerance * 1e-2);
    std::vector<double> x = vars.initial();
    double f = 0.0;
    try {
        opt.optimize(x, f);
    } catch (const nlopt::forced_stop&) {
    } catch (const nlopt::roundoff_limited&) {  // the best point so far is still valid
    }
    if (ctx.error) std::rethrow_exception(ctx.error);

    s.outcome.feasible = s.best.feasible;
    if (s.best.feasible) {
        s.outcome.total_time = s.best.cost;
    } else {
        s.outcome.reason = guess_reason.empty() ? "no feasible parameters found" : guess_reason;
    }
    return s;
}

GraspPlan build_plan(const GraspProblem& p, Evaluation& e) {
    std::optional<KnownTargetMotion> known;
    if (p.target.timing == TargetTiming::Fixed)
        known = KnownTargetMotion{p.target.position, p.target.velocity, p.target.reference_time,
                                  p.target.window_start, p.target.window_end};
    const std::shared_ptr<GraspManeuver> m =
        make_maneuver(p, e.kind, e.parameters, p.start_time + e.transfer_in_duration, e.target);
    // The transfer in may have unwrapped the maneuver's start yaw by 2 pi k: the transfer
    // out then leaves from the maneuver's end yaw shifted by the same amount.
    const double yaw_offset = e.transfer_in->goal_state().yaw - m->start_flat_state().yaw;
    TransferTrajectory out(shifted(m->end_flat_state(), Eigen::Vector3d::Zero(), yaw_offset), p.goal,
                           e.transfer_out->duration(), e.transfer_out_shape);
    return GraspPlan(p.start_time, std::move(*e.transfer_in), m, std::move(out), p.action, known);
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
    for (std::size_t i = 0; i < options.maneuvers.size(); ++i) {
        CaseSearch s = optimize_case(problem, options.maneuvers[i], options, static_cast<int>(i));
        result.candidates.push_back(s.outcome);
        if (s.best.feasible && (!best || s.best.cost < best->cost)) {
            best = std::move(s.best);
            result.kind = s.outcome.kind;
            result.parameters = s.outcome.parameters;
        }
    }
    if (best) {
        result.feasible = true;
        result.plan = build_plan(problem, *best);
    } else {
        std::ostringstream reason;
        reason << "no maneuver case is feasible";
        for (const CandidateOutcome& c : result.candidates) reason << "; " << to_string(c.kind) << ": " << c.reason;
        result.reason = reason.str();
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
    Evaluation e = CandidateEvaluator(problem, kind, options.transfer)(parameters);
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
        result.plan = build_plan(problem, e);
    } else {
        c.reason = result.reason = e.reason;
    }
    result.candidates.push_back(c);
    result.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace aerograsp
