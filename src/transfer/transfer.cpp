// Transfer trajectories and their minimum duration (Algorithm 2); see transfer.hpp.
#include "aerograsp/transfer/transfer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlopt.h>

#include "aerograsp/errors.hpp"
#include "transfer/duration_search.hpp"
#include "transfer/shape_search.hpp"
#include "transfer/transfer_evaluator.hpp"

namespace aerograsp {
namespace {

using detail::Counters;
using detail::DurationSearch;
using detail::MinimumDuration;
using detail::TransferEnds;
using detail::TransferEvaluator;

constexpr double kTwoPi = 6.283185307179586;

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
    char buffer[256];
    std::snprintf(buffer, sizeof buffer, fmt, a, b, c);
    return buffer;
}

void require_finite_state(const FlatState& s, const std::string& name) {
    const auto check = [&](const Eigen::Vector3d& x, const char* field) {
        for (int i = 0; i < 3; ++i) require_finite(x(i), name + "." + field);
    };
    check(s.position, "position");
    check(s.velocity, "velocity");
    check(s.acceleration, "acceleration");
    check(s.jerk, "jerk");
    require_finite(s.yaw, name + ".yaw");
    require_finite(s.yaw_rate, name + ".yaw_rate");
}

// ------------------------------------------------------------------------------------------
// Extra control points: minimize the minimum duration over the free-point offsets.
struct ShapeProblem {
    TransferEvaluator* ev;
    const VehicleParams* v;
    const TransferOptions* o;
    Counters* counters;
    double reference_duration;  // the minimal spline's minimum T
    double best_duration;
    std::vector<double> best_x;
    // Whether each objective's duration search starts from the extrema the last one tracked
    // (DurationSearch::minimum_near_tracked), and those extrema.
    bool seeded = false;
    std::vector<detail::TrackedExtremum> seed = {};
};

double shape_objective(unsigned n, const double* x, double*, void* data) {
    auto* p = static_cast<ShapeProblem*>(data);
    p->ev->set_offsets(x);
    DurationSearch search(*p->ev, *p->v, *p->o, *p->counters);
    // Started from the best minimum so far: nearby shapes have nearby minima, and the
    // scan from duration_min would repeat the same infeasible short durations each time.
    const double reference = std::isfinite(p->best_duration) ? p->best_duration : p->reference_duration;
    const bool seeded = p->seeded && !p->seed.empty();
    const MinimumDuration m = seeded ? search.minimum_near_tracked(reference, p->seed) : search.minimum_near(reference);
    if (p->seeded && m.found) p->seed = search.tracked();
    // No feasible T: a value above every feasible one keeps the simplex away.
    const double value = m.found ? m.duration : 2.0 * p->o->duration_max;
    // Only a proven minimum becomes the best (an unconfirmed one lies above the best already).
    if (m.found && m.proven && value < p->best_duration) {
        p->best_duration = value;
        p->best_x.assign(x, x + n);
    }
    return value;
}

// Offsets of the free points (the extra position points' and `extra_yaw` yaw points'): Subplex
// for at most `evaluations` objective values, from zero offsets or from `initial`'s position
// offsets (its yaw offsets: zero) at reference_T; returns the best shape found and its
// minimum duration (+inf when none is feasible).
std::pair<TransferShape, double> optimize_shape(const TransferEnds& ends, double reference_T, const VehicleParams& v,
                                                const TransferOptions& o, Counters& counters, int extra_yaw,
                                                int evaluations, const TransferShape* initial = nullptr) {
    TransferShape shape = minimal_transfer_shape(o.snap_continuous_ends);
    shape.position_control_points += o.extra_position_control_points;
    shape.yaw_control_points += extra_yaw;
    shape.position_offsets = Eigen::Matrix3Xd::Zero(3, o.extra_position_control_points);
    shape.yaw_offsets = Eigen::VectorXd::Zero(extra_yaw);
    if (initial && initial->position_offsets.cols() == o.extra_position_control_points)
        shape.position_breaks = initial->position_breaks;  // Subplex keeps those knots
    TransferEvaluator ev(ends, shape);

    const FlatState& start = ends.start;
    const FlatState goal = ends.goal_at(reference_T);
    const unsigned n = static_cast<unsigned>(3 * o.extra_position_control_points + extra_yaw);
    // Initial steps: a few percent of how far the vehicle travels, and of the turn.
    const double T = reference_T;
    const double travel = (goal.position - start.position).norm() + (start.velocity.norm() + goal.velocity.norm()) * T +
                          0.5 * (start.acceleration.norm() + goal.acceleration.norm()) * T * T;
    const double turn = std::abs(goal.yaw - start.yaw) + (std::abs(start.yaw_rate) + std::abs(goal.yaw_rate)) * T;
    std::vector<double> x(n, 0.0), step(n);
    for (unsigned i = 0; i < n; ++i)
        step[i] = i < 3u * o.extra_position_control_points ? 0.05 * travel + 0.01 : 0.05 * turn + 0.01;
    if (initial && initial->position_offsets.cols() == o.extra_position_control_points) {
        for (int j = 0; j < o.extra_position_control_points; ++j)
            for (int d = 0; d < 3; ++d) x[static_cast<size_t>(3 * j + d)] = initial->position_offsets(d, j);
    }

    ShapeProblem problem{&ev, &v, &o, &counters, reference_T, std::numeric_limits<double>::infinity(), {}};
    // From a given shape (the default polish's local search around the gradient's) each
    // objective's duration search starts from the extrema of the one before.
    problem.seeded = initial != nullptr;
    nlopt_opt opt = nlopt_create(NLOPT_LN_SBPLX, n);
    nlopt_set_min_objective(opt, &shape_objective, &problem);
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_ftol_rel(opt, 0.1 * o.duration_tolerance);
    nlopt_set_maxeval(opt, evaluations);
    double f = 0.0;
    nlopt_optimize(opt, x.data(), &f);
    nlopt_destroy(opt);

    if (!problem.best_x.empty()) {
        const double* b = problem.best_x.data();
        for (int j = 0; j < o.extra_position_control_points; ++j)
            for (int d = 0; d < 3; ++d) shape.position_offsets(d, j) = *b++;
        for (int j = 0; j < extra_yaw; ++j) shape.yaw_offsets(j) = *b++;
    }
    return {shape, problem.best_duration};
}

// A certified trajectory becomes the feasible result.
void accept(TransferTrajectory trajectory, const FeasibilityReport& r, const TransferShape& shape,
            TransferResult& result) {
    result.status = TransferStatus::Feasible;
    result.duration = trajectory.duration();
    result.trajectory.emplace(std::move(trajectory));
    result.shape = shape;
    result.rotor_speed_min = r.rotor_speed_min();
    result.rotor_speed_max = r.rotor_speed_max();
    result.max_violation = r.max_violation;
}

// The returned trajectory itself is checked with exact extrema; if round-off or a
// marginal refinement point makes it fail, T grows by multiples of the tolerance.
bool certify(const TransferEnds& ends, const TransferShape& shape, double T, const VehicleParams& v,
             const TransferOptions& o, Counters& counters, TransferResult& result, int attempts = 12) {
    FeasibilityOptions exact = o.feasibility;
    exact.stop_at_first_violation = false;
    exact.exact_range = true;
    for (int i = 0; i < attempts; ++i) {
        const double trial = std::min(T * (1.0 + (i == 0 ? 0.0 : o.duration_tolerance * std::pow(2.0, i - 1))),
                                      o.duration_max);
        TransferTrajectory trajectory(ends.start, ends.goal_at(trial), trial, shape);
        const FeasibilityReport r = trajectory.check_rotor_speeds(v, exact);
        ++counters.durations;
        counters.rotor_speeds += r.evaluations;
        if (r.feasible && detail::within_envelope(trajectory, v, o, &counters.rotor_speeds, &ends)) {
            accept(std::move(trajectory), r, shape, result);
            return true;
        }
    }
    return false;
}

}  // namespace

// ------------------------------------------------------------------------------------------
double unwrap_yaw_near(double yaw, double reference) {
    return reference + std::remainder(yaw - reference, kTwoPi);
}

TransferShape minimal_transfer_shape(bool snap_continuous_ends) {
    TransferShape shape;
    shape.snap_continuous_ends = snap_continuous_ends;
    shape.position_control_points = shape.min_position_control_points();
    shape.yaw_control_points = shape.min_yaw_control_points();
    return shape;
}

void TransferShape::validate() const {
    const std::string ends = snap_continuous_ends ? " with snap-continuous ends" : "";
    if (position_control_points < min_position_control_points())
        throw InvalidParameter("shape.position_control_points",
                               "must be >= " + std::to_string(min_position_control_points()) + ends);
    if (yaw_control_points < min_yaw_control_points())
        throw InvalidParameter("shape.yaw_control_points", "must be >= " + std::to_string(min_yaw_control_points()) + ends);
    if (position_offsets.size() != 0 && position_offsets.cols() != free_position_points())
        throw InvalidParameter("shape.position_offsets",
                               "need one column per free control point (m_r - " +
                                   std::to_string(min_position_control_points()) + ")");
    if (yaw_offsets.size() != 0 && yaw_offsets.size() != free_yaw_points())
        throw InvalidParameter("shape.yaw_offsets", "need one entry per free control point (m_psi - " +
                                                        std::to_string(min_yaw_control_points()) + ")");
    if (!position_offsets.allFinite() || !yaw_offsets.allFinite())
        throw InvalidParameter("shape", "offsets must be finite");
    if (position_breaks.size() != 0) {
        if (position_breaks.size() != position_control_points - position_degree() - 1)
            throw InvalidParameter("shape.position_breaks", "need m_r - " + std::to_string(position_degree() + 1) +
                                                                " interior knots (or none: uniform)");
        for (int i = 0; i < position_breaks.size(); ++i)
            if (!std::isfinite(position_breaks(i)) || !(position_breaks(i) > (i == 0 ? 0.0 : position_breaks(i - 1))) ||
                !(position_breaks(i) < 1.0))
                throw InvalidParameter("shape.position_breaks", "must increase strictly within (0, 1)");
    }
}

namespace {

// The splines of the interpolating transfer (the public constructor's work).
std::pair<BSpline, BSpline> interpolating_splines(const FlatState& start, const FlatState& goal, double duration,
                                                  const TransferShape& shape) {
    require_finite_state(start, "start");
    require_finite_state(goal, "goal");
    if (!std::isfinite(duration) || !(duration > 0.0)) throw InvalidParameter("duration", "must be finite and > 0 s");
    shape.validate();
    FlatState unwrapped = goal;
    unwrapped.yaw = unwrap_yaw_near(goal.yaw, start.yaw);
    TransferEvaluator ev(TransferEnds{start, unwrapped}, shape);
    ev.set_duration(duration);
    return ev.splines();
}

}  // namespace

TransferTrajectory::TransferTrajectory(const FlatState& start, const FlatState& goal, double duration,
                                       const TransferShape& shape)
    : TransferTrajectory(interpolating_splines(start, goal, duration, shape)) {}

TransferTrajectory::TransferTrajectory(std::pair<BSpline, BSpline> splines)
    : TransferTrajectory(std::move(splines.first), std::move(splines.second)) {}

TransferTrajectory::TransferTrajectory(BSpline position, BSpline yaw)
    : position_(std::move(position)), yaw_(std::move(yaw)),
      position_pp_(position_.to_piecewise()), yaw_pp_(yaw_.to_piecewise()) {
    if (position_.dimension() != 3) throw InvalidParameter("position", "spline must have dimension 3");
    if (yaw_.dimension() != 1) throw InvalidParameter("yaw", "spline must have dimension 1");
    if (position_.duration() != yaw_.duration())
        throw InvalidParameter("yaw", "spline must have the duration of the position spline");
}

FlatState TransferTrajectory::evaluate(double t) const {
    constexpr double kTolerance = 1e-9;  // s
    if (!(t >= -kTolerance && t <= duration() + kTolerance))
        throw InvalidParameter("t", format("time %.9g s outside [0, %.9g] s", t, duration()));
    const double tc = std::clamp(t, 0.0, duration());
    // A break shared by both splines is computed as, e.g., 3T/6 in one and T/2 in the
    // other, an ulp apart: t on it would take the position piece on one side and the yaw
    // piece on the other, a state that neither side has (snap and yaw_acc jump there).
    // Breaks within round-off of t count as passed in both splines (the check in
    // feasibility.cpp merges such breaks the same way), so every quantity is the right
    // limit; past the last break, piece_index clamps to the last piece.
    constexpr double kBreakRoundOff = 1e-12;  // relative to T
    const double probe = tc + kBreakRoundOff * duration();
    return flat_state_on_pieces(position_pp_, position_pp_.piece_index(probe), yaw_pp_, yaw_pp_.piece_index(probe),
                                tc);
}

FeasibilityReport TransferTrajectory::check_rotor_speeds(const VehicleParams& vehicle,
                                                         const FeasibilityOptions& options) const {
    return aerograsp::check_rotor_speeds(position_pp_, yaw_pp_, vehicle, options);
}

void TransferOptions::validate() const {
    if (extra_position_control_points < 0 || extra_position_control_points > 32)
        throw InvalidParameter("transfer.extra_position_control_points", "must be in [0, 32]");
    if (extra_yaw_control_points < 0 || extra_yaw_control_points > 32)
        throw InvalidParameter("transfer.extra_yaw_control_points", "must be in [0, 32]");
    if (!std::isfinite(duration_min) || !(duration_min > 0.0))
        throw InvalidParameter("transfer.duration_min", "must be finite and > 0 s");
    if (!std::isfinite(duration_max) || !(duration_max > duration_min))
        throw InvalidParameter("transfer.duration_max", "must be finite and > duration_min");
    if (!std::isfinite(grid_ratio) || !(grid_ratio > 1.0) || grid_ratio > 10.0)
        throw InvalidParameter("transfer.grid_ratio", "must be in (1, 10]");
    if (!(duration_tolerance >= 1e-9 && duration_tolerance <= 0.1))
        throw InvalidParameter("transfer.duration_tolerance", "must be in [1e-9, 0.1]");
    if (max_refine_evaluations < 1) throw InvalidParameter("transfer.max_refine_evaluations", "must be >= 1");
    if (max_shape_evaluations < 1) throw InvalidParameter("transfer.max_shape_evaluations", "must be >= 1");
    if (search_samples_per_piece < 2 || search_samples_per_piece > 512)
        throw InvalidParameter("transfer.search_samples_per_piece", "must be in [2, 512]");
    if (bounded_extra_position_control_points < 0 || bounded_extra_position_control_points > 32)
        throw InvalidParameter("transfer.bounded_extra_position_control_points", "must be in [0, 32]");
    if (std::isnan(max_end_angular_acceleration_jump) || !(max_end_angular_acceleration_jump > 0.0))
        throw InvalidParameter("transfer.max_end_angular_acceleration_jump", "must be > 0 rad/s^2 (inf: off)");
    if (std::isnan(max_rotor_acceleration) || !(max_rotor_acceleration > 0.0))
        throw InvalidParameter("transfer.max_rotor_acceleration", "must be > 0 rad/s^2 (inf: off)");
    if (envelope) envelope->limits.validate();
    feasibility.validate();
}

std::string boundary_state_infeasibility(const FlatState& state, const VehicleParams& v, const std::string& name) {
    const Eigen::Vector3d specific = state.acceleration + v.gravity * Eigen::Vector3d::UnitZ();
    const double thrust = v.mass * specific.norm();
    // With zero torque all four rotors share the thrust equally; any torque the state
    // needs can be provided by the spline's snap and yaw_acc, so only the thrust binds.
    const double w = std::sqrt(thrust / (4.0 * v.k_f));
    if (w > v.rotor_speed_max)
        return name + format(" state violates rotor bounds: thrust %.4g N needs %.1f rad/s on every rotor > w_max = %.1f rad/s",
                             thrust, w, v.rotor_speed_max);
    if (w < v.rotor_speed_min)
        return name + format(" state violates rotor bounds: thrust %.4g N needs %.1f rad/s on every rotor < w_min = %.1f rad/s",
                             thrust, w, v.rotor_speed_min);
    try {
        attitude_from_thrust_direction_and_yaw(specific.normalized(), state.yaw);
    } catch (const SingularConfiguration& e) {
        return name + " state is singular: " + e.what();
    }
    return {};
}

namespace {

// With snap-continuous ends the transfer starts and ends with the state's own snap and yaw_acc,
// hence its torque: the state's rotor speeds themselves must be within the bounds.
std::string snap_continuous_infeasibility(const FlatState& state, const VehicleParams& v, const std::string& name) {
    Eigen::Vector4d w;
    try {
        w = flat_to_rotor_speeds(state, v);
    } catch (const SingularConfiguration& e) {
        return name + " state is singular: " + e.what();
    }
    if (!w.allFinite() || w.maxCoeff() > v.rotor_speed_max || w.minCoeff() < v.rotor_speed_min)
        return name + format(" state violates rotor bounds with its snap and yaw_acc (snap-continuous ends): "
                             "rotor speeds %.1f to %.1f rad/s outside [%.1f, ",
                             w.minCoeff(), w.maxCoeff(), v.rotor_speed_min) +
               format("%.1f] rad/s", v.rotor_speed_max);
    return {};
}

// Steps 2-4 of plan_transfer (transfer.hpp) for any TransferEnds: the minimal spline's
// certified minimum duration.
TransferResult solve_minimal(const TransferEnds& ends, const VehicleParams& vehicle, const TransferOptions& options) {
    TransferResult result;
    result.reason = boundary_state_infeasibility(ends.start, vehicle, "start");
    if (result.reason.empty()) result.reason = boundary_state_infeasibility(ends.goal, vehicle, "goal");
    if (!result.reason.empty()) return result;

    if (options.snap_continuous_ends) {  // the ends' torques are fixed too: their rotor speeds
        result.reason = snap_continuous_infeasibility(ends.start, vehicle, "start");
        if (result.reason.empty()) result.reason = snap_continuous_infeasibility(ends.goal, vehicle, "goal");
        if (!result.reason.empty()) return result;
    }

    Counters counters;
    TransferShape shape = minimal_transfer_shape(options.snap_continuous_ends);  // 8 and 4 (10 and 6) points
    TransferEvaluator ev(ends, shape);
    MinimumDuration minimal = DurationSearch(ev, vehicle, options, counters, 0, true).minimum();
    const auto finish = [&](TransferResult& r) -> TransferResult& {
        r.duration_evaluations = counters.durations;
        r.rotor_speed_evaluations = counters.rotor_speeds;
        return r;
    };
    const auto not_found = [&](const MinimumDuration& m) -> TransferResult& {
        result = TransferResult{};
        result.reason = format("no feasible duration in [%g, %g] s (scanned %.0f durations on a geometric grid)",
                               options.duration_min, options.duration_max, m.scanned);
        result.max_violation = m.least_violation;
        result.binding = m.binding.empty() ? "rotor speeds" : m.binding;
        if (result.binding != "rotor speeds") result.reason += "; binding limit: " + result.binding;
        return finish(result);
    };
    if (!minimal.found) return not_found(minimal);
    if (minimal.certified) {
        accept(std::move(*minimal.certified), minimal.certified_report, shape, result);
        return finish(result);
    }
    if (certify(ends, shape, minimal.duration, vehicle, options, counters, result, 1)) return finish(result);
    // The search's sparser checks missed a violation the certification found (a narrow
    // dip of one rotor): search again at the certification's density, then certify.
    MinimumDuration dense =
        DurationSearch(ev, vehicle, options, counters, options.feasibility.samples_per_piece, true).minimum();
    result = TransferResult{};
    if (dense.certified) {
        accept(std::move(*dense.certified), dense.certified_report, shape, result);
        return finish(result);
    }
    if (!dense.found) return not_found(dense);
    if (certify(ends, shape, dense.duration, vehicle, options, counters, result)) return finish(result);
    result = TransferResult{};
    result.reason = format("no certified feasible duration near T = %.6g s (the final exact check failed)",
                           dense.duration);
    return finish(result);
}

// The work counters a stage continues from, and their hand-back to the result.
Counters counters_of(const TransferResult& r) { return Counters{r.duration_evaluations, r.rotor_speed_evaluations}; }
void store(const Counters& c, TransferResult& r) {
    r.duration_evaluations = c.durations;
    r.rotor_speed_evaluations = c.rotor_speeds;
}

// Subplex (step 5): the free points of all extra position and `extra_yaw` yaw points at once,
// from zero offsets or from `from`'s shape; the certified result replaces `result` only when
// shorter.
void subplex_stage(const TransferEnds& ends, const VehicleParams& vehicle, const TransferOptions& options,
                   int extra_yaw, int evaluations, TransferResult& result, const TransferResult* from = nullptr) {
    Counters counters = counters_of(result);
    const double T = result.duration;
    auto [extra_shape, extra_T] =
        from ? optimize_shape(ends, from->duration, vehicle, options, counters, extra_yaw, evaluations, &from->shape)
             : optimize_shape(ends, T, vehicle, options, counters, extra_yaw, evaluations);
    TransferResult richer;
    if (extra_T < T && certify(ends, extra_shape, extra_T, vehicle, options, counters, richer) && richer.duration < T)
        result = std::move(richer);
    store(counters, result);
}

// One gradient solve per start (with the interior knots free when `free_knots`); a certified
// trajectory replaces `result` only when strictly shorter.
void gradient_starts(const TransferEnds& ends, const VehicleParams& vehicle, const TransferOptions& options,
                     std::initializer_list<std::pair<const TransferShape*, double>> starts, Counters& counters,
                     TransferResult& result, bool free_knots = false) {
    for (const auto& [start, duration] : starts) {
        std::optional<detail::ShapedTransfer> richer =
            detail::gradient_shape_search(ends, *start, duration, vehicle, options, counters, free_knots);
        if (richer && richer->trajectory.duration() < result.duration)
            accept(std::move(richer->trajectory), richer->report, richer->shape, result);
    }
}

// The gradient search's position levels (step 5), yaw minimal: from the certified minimal
// spline in `result`, m_r = 9, 10, ..., 8 + extra in turn, each warm-started from the best so far.
// `seed` (snap-continuous ends: the paper's minimal transfer, which ignores the boundary snap) is
// one more start of the first level, fitted to its points; when no snap-continuous minimal spline
// is feasible (`result` infeasible) it is the only one.
void gradient_position_levels(const TransferEnds& ends, const VehicleParams& vehicle, const TransferOptions& options,
                              TransferResult& result, const TransferResult* seed = nullptr) {
    Counters counters = counters_of(result);
    const TransferResult unsolved = result;
    if (!result.feasible()) {
        if (!seed) return;
        result.duration = std::numeric_limits<double>::infinity();  // any certified level is shorter
    }
    const double minimal_duration = unsolved.feasible() ? result.duration : seed->duration;
    for (int level = 1; level <= options.extra_position_control_points; ++level) {
        TransferShape counts = minimal_transfer_shape(options.snap_continuous_ends);
        counts.position_control_points += level;
        // Two starts: the best trajectory so far (the warm start that makes more points never
        // longer), and from the second level on the level's reference points (zero offsets:
        // the minimal spline as this knot vector fits it), whose basin the warm start often
        // does not reach (at the first level the two nearly coincide).
        if (result.feasible()) {
            const TransferShape warm = detail::fitted_shape(ends, *result.trajectory, counts);
            gradient_starts(ends, vehicle, options, {{&warm, result.duration}}, counters, result);
        }
        if (level == 1 && seed) {
            const TransferShape from_seed = detail::fitted_shape(ends, *seed->trajectory, counts);
            gradient_starts(ends, vehicle, options, {{&from_seed, seed->duration}}, counters, result);
        }
        if (level > 1) {
            TransferShape plain = counts;
            plain.position_offsets = Eigen::Matrix3Xd::Zero(3, counts.free_position_points());
            gradient_starts(ends, vehicle, options, {{&plain, minimal_duration}}, counters, result);
        }
    }
    if (!result.feasible()) result = unsolved;  // no level found a certified transfer either
    store(counters, result);
}

// Snap-continuous ends with extra position points and the gradient search: the paper's minimal
// transfer of the same ends (it ends at jerk and yaw rate), the seed of gradient_position_levels.
// The snap-continuous minimal spline is often far slower, and with a boundary snap that it can
// only meet by swinging wide (a maneuver's end) no duration of it is feasible at all, while a
// richer snap-continuous shape fitted to the paper's transfer is. Empty otherwise, and when a
// boundary state itself rules every transfer out.
std::optional<TransferResult> snap_continuous_seed(const TransferEnds& ends, const VehicleParams& vehicle,
                                                   const TransferOptions& options, const TransferResult& minimal) {
    if (!options.snap_continuous_ends || options.extra_position_control_points <= 0 ||
        options.shape_search == TransferShapeSearch::Subplex)
        return std::nullopt;
    if (!minimal.feasible() && (!snap_continuous_infeasibility(ends.start, vehicle, "start").empty() ||
                                !snap_continuous_infeasibility(ends.goal, vehicle, "goal").empty() ||
                                !boundary_state_infeasibility(ends.start, vehicle, "start").empty() ||
                                !boundary_state_infeasibility(ends.goal, vehicle, "goal").empty()))
        return std::nullopt;
    TransferOptions paper = options;
    paper.snap_continuous_ends = false;
    TransferResult seed = solve_minimal(ends, vehicle, paper);
    if (!seed.feasible()) return std::nullopt;
    return seed;
}

// The knot level (step 5, TransferOptions::free_knots): the best trajectory so far with its
// position spline's interior knots freed, warm-started from it on its own knots (so the start is
// the trajectory itself). Only a strictly shorter certified trajectory replaces `result`.
void gradient_knot_level(const TransferEnds& ends, const VehicleParams& vehicle, const TransferOptions& options,
                         TransferResult& result) {
    if (!options.free_knots || options.extra_position_control_points <= 0) return;
    Counters counters = counters_of(result);
    TransferShape counts = minimal_transfer_shape(result.shape.snap_continuous_ends);
    counts.position_control_points = result.shape.position_control_points;
    counts.yaw_control_points = result.shape.yaw_control_points;
    counts.position_breaks = result.shape.position_breaks;
    // Two starts, as the position levels: the best trajectory so far on its own knots (so the
    // start is the trajectory itself), and the level's reference points (zero offsets: the
    // minimal spline as uniform knots fit it) at the best duration so far. The second finds
    // the far shorter shapes: from a converged uniform-knot shape SLSQP rarely moves the knots
    // (reference set, b2k: median 1.539 with the first start alone, 1.395 with both).
    const TransferShape warm = detail::fitted_shape(ends, *result.trajectory, counts);
    TransferShape plain = counts;
    plain.position_offsets = Eigen::Matrix3Xd::Zero(3, counts.free_position_points());
    plain.yaw_offsets = Eigen::VectorXd::Zero(counts.free_yaw_points());
    const double duration = result.duration;
    gradient_starts(ends, vehicle, options, {{&warm, duration}, {&plain, duration}}, counters, result, true);
    store(counters, result);
}

// The yaw level (step 5, last): the extra yaw points added to the best trajectory so far,
// warm-started from it (its position points unchanged; with 2 extra yaw points the knots of
// the minimal yaw spline are among the new ones, so the start is the trajectory itself) and
// optimized by the gradient search with the position points. Only a strictly shorter
// certified trajectory replaces `result`: the extra yaw points never lengthen a transfer.
void gradient_yaw_level(const TransferEnds& ends, const VehicleParams& vehicle, const TransferOptions& options,
                        TransferResult& result) {
    if (options.extra_yaw_control_points <= 0) return;
    Counters counters = counters_of(result);
    TransferShape counts = minimal_transfer_shape(result.shape.snap_continuous_ends);
    counts.position_control_points = result.shape.position_control_points;
    counts.position_breaks = result.shape.position_breaks;
    counts.yaw_control_points += options.extra_yaw_control_points;
    const TransferShape warm = detail::fitted_shape(ends, *result.trajectory, counts);
    gradient_starts(ends, vehicle, options, {{&warm, result.duration}}, counters, result);
    store(counters, result);
}

TransferResult solve_transfer(const TransferEnds& ends, const VehicleParams& vehicle, const TransferOptions& options);

// The bounded levels (TransferOptions::bounded_extra_position_control_points): the search of
// the other options without the rotor-acceleration bound, then one gradient level per bounded
// point, warm-started from the best so far, whose transfers keep the bound; then the yaw level
// (bounded too). Each replaces the best only when strictly shorter.
TransferResult solve_with_bounded_levels(const TransferEnds& ends, const VehicleParams& vehicle,
                                         const TransferOptions& options) {
    TransferOptions unbounded = options;
    unbounded.bounded_extra_position_control_points = 0;
    unbounded.max_rotor_acceleration = std::numeric_limits<double>::infinity();
    unbounded.max_end_angular_acceleration_jump = std::numeric_limits<double>::infinity();
    unbounded.extra_yaw_control_points = 0;
    TransferResult result = solve_transfer(ends, vehicle, unbounded);
    if (!result.feasible()) return result;
    Counters counters = counters_of(result);
    for (int level = 1; level <= options.bounded_extra_position_control_points; ++level) {
        TransferShape counts = minimal_transfer_shape(options.snap_continuous_ends);
        counts.position_control_points += options.extra_position_control_points + level;
        const TransferShape warm = detail::fitted_shape(ends, *result.trajectory, counts);
        gradient_starts(ends, vehicle, options, {{&warm, result.duration}}, counters, result);
    }
    store(counters, result);
    gradient_yaw_level(ends, vehicle, options, result);
    return result;
}

// Steps 2-5 of plan_transfer (transfer.hpp), for any TransferEnds.
TransferResult solve_transfer(const TransferEnds& ends, const VehicleParams& vehicle, const TransferOptions& options) {
    if (options.bounded_extra_position_control_points > 0) return solve_with_bounded_levels(ends, vehicle, options);
    TransferResult result = solve_minimal(ends, vehicle, options);
    const bool richer = options.extra_position_control_points > 0 || options.extra_yaw_control_points > 0;
    if (!richer) return result;
    std::optional<TransferResult> seed = snap_continuous_seed(ends, vehicle, options, result);
    if (!result.feasible() && !seed) return result;
    if (seed) {  // its work is part of this transfer's
        result.duration_evaluations += seed->duration_evaluations;
        result.rotor_speed_evaluations += seed->rotor_speed_evaluations;
    }
    const TransferResult* from = seed ? &*seed : nullptr;
    switch (options.shape_search) {
        case TransferShapeSearch::Subplex:
            subplex_stage(ends, vehicle, options, options.extra_yaw_control_points, options.max_shape_evaluations,
                          result);
            return result;
        case TransferShapeSearch::Gradient:
            gradient_position_levels(ends, vehicle, options, result, from);
            if (!result.feasible()) return result;
            gradient_knot_level(ends, vehicle, options, result);
            gradient_yaw_level(ends, vehicle, options, result);
            return result;
        case TransferShapeSearch::Both:
            break;
    }
    // Both: the gradient levels, then Subplex over the same free points, the shorter kept
    // (the gradient's on a tie), the work of both counted; then the yaw level on the winner.
    TransferResult gradient = result;
    gradient_position_levels(ends, vehicle, options, gradient, from);
    if (!gradient.feasible()) return gradient;
    gradient_knot_level(ends, vehicle, options, gradient);
    if (options.extra_position_control_points > 0) {
        // No feasible minimal spline (snap-continuous ends): Subplex improves on the gradient's.
        if (!result.feasible()) result = gradient;
        store(counters_of(gradient), result);  // Subplex's work is counted after the gradient's
        // Subplex from the gradient's shape, a local search around it, when only the rotor
        // speeds (and the ground or geofence) bind: it then shortens most transfers further, in
        // half the evaluations (docs/transfers.md). With motion limits of the envelope, which
        // the gradient's grid does not hold, its shape is a poor start: from zero offsets, the
        // minimal spline, as Subplex alone.
        const bool motion_limits = (options.envelope && options.envelope->limits.limits_motion()) ||
                                   std::isfinite(options.max_rotor_acceleration) ||
                                   std::isfinite(options.max_end_angular_acceleration_jump);
        const bool full = gradient.shape.free_position_points() == options.extra_position_control_points;
        if (full && !motion_limits)
            subplex_stage(ends, vehicle, options, 0, std::max(1, options.max_shape_evaluations / 2), result,
                          &gradient);
        else
            subplex_stage(ends, vehicle, options, 0, options.max_shape_evaluations, result);
        if (!(result.duration < gradient.duration)) {
            const Counters total = counters_of(result);
            result = std::move(gradient);
            store(total, result);
        }
    } else {
        result = std::move(gradient);
    }
    gradient_yaw_level(ends, vehicle, options, result);
    return result;
}

TransferEnds validated_ends(const FlatState& start, const FlatState& goal, const Eigen::Vector3d& goal_drift,
                            const VehicleParams& vehicle, const TransferOptions& options) {
    options.validate();
    vehicle.validate();
    require_finite_state(start, "start");
    require_finite_state(goal, "goal");
    for (int i = 0; i < 3; ++i) require_finite(goal_drift(i), "goal_drift");
    TransferEnds ends{start, goal, goal_drift};
    ends.goal.yaw = unwrap_yaw_near(goal.yaw, start.yaw);
    return ends;
}

}  // namespace

TransferResult plan_transfer(const FlatState& start, const FlatState& goal, const VehicleParams& vehicle,
                             const TransferOptions& options) {
    return solve_transfer(validated_ends(start, goal, Eigen::Vector3d::Zero(), vehicle, options), vehicle, options);
}

TransferResult plan_transfer_to_drifting_goal(const FlatState& start, const FlatState& goal,
                                              const Eigen::Vector3d& goal_drift, const VehicleParams& vehicle,
                                              const TransferOptions& options) {
    return solve_transfer(validated_ends(start, goal, goal_drift, vehicle, options), vehicle, options);
}

}  // namespace aerograsp
