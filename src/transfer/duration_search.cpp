// The minimum duration of one transfer shape (see duration_search.hpp).
#include "transfer/duration_search.hpp"
#include "transfer/rotor_acceleration.hpp"
#include "model/attitude_jet.hpp"

#include "aerograsp/model/approach_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aerograsp::detail {

EnvelopeOptions envelope_options(const TransferOptions& o, int samples_per_piece, bool exact) {
    EnvelopeOptions eo;
    eo.samples_per_piece = samples_per_piece;
    eo.refine_band = o.feasibility.refine_band;
    eo.refine_time_tolerance = exact ? o.feasibility.refine_time_tolerance
                                     : std::max(o.feasibility.refine_time_tolerance, 1e-4);
    eo.stop_at_first_violation = true;
    return eo;
}

bool within_envelope(const TransferTrajectory& trajectory, const VehicleParams& v, const TransferOptions& o,
                     int* evaluations, const TransferEnds* ends) {
    if (std::isfinite(o.max_end_angular_acceleration_jump)) {
        if (!ends) throw std::logic_error("within_envelope: the end jump bound needs the boundary states");
        if (evaluations) *evaluations += 4;
        if (!(end_angular_acceleration_jump(trajectory.position_polynomial(), trajectory.yaw_polynomial(), ends->start,
                                            ends->goal_at(trajectory.duration()), v) <=
              o.max_end_angular_acceleration_jump))
            return false;
    }
    if (std::isfinite(o.max_rotor_acceleration)) {
        const RotorAccelerationReport a = check_rotor_acceleration(
            trajectory.position_polynomial(), trajectory.yaw_polynomial(), v, o.max_rotor_acceleration,
            o.feasibility.samples_per_piece, o.feasibility.refine_time_tolerance, true, true);
        if (evaluations) *evaluations += a.evaluations;
        if (!a.feasible) return false;
    }
    if (!o.envelope) return true;
    const EnvelopeOptions eo = envelope_options(o, o.feasibility.samples_per_piece, true);
    if (o.envelope->approach) {
        const EnvelopeReport a = check_approach(trajectory.position_polynomial(), o.envelope->limits, eo);
        if (evaluations) *evaluations += a.evaluations;
        if (!a.feasible) return false;
    }
    const EnvelopeReport r = check_flight_envelope(trajectory.position_polynomial(), trajectory.yaw_polynomial(), v,
                                                   o.envelope->limits, o.envelope->gripper_offset, eo);
    if (evaluations) *evaluations += r.evaluations;
    return r.feasible;
}

// The envelope half of a full check (issue 10), run first: it is cheaper than the rotor
// speeds' (no snap, mostly polynomials), and a trajectory outside it needs no rotor check.
// On a violation `report` becomes the failed check (max_violation: the envelope's).
bool DurationSearch::outside_envelope(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                      const EnvelopeOptions& eo, FeasibilityReport* report) {
    envelope_failed_ = false;
    if (std::isfinite(o_.max_end_angular_acceleration_jump)) {  // the step at the junctions
        counters_.rotor_speeds += 4;
        const double jump =
            end_angular_acceleration_jump(position, yaw, ev_.ends().start, ev_.ends().goal_at(position.end_time()), v_);
        if (!(jump <= o_.max_end_angular_acceleration_jump)) {
            *report = FeasibilityReport{};
            report->max_violation = std::isfinite(jump) ? (jump - o_.max_end_angular_acceleration_jump) /
                                                              o_.max_end_angular_acceleration_jump
                                                        : 1.0;
            report->stopped_early = true;
            envelope_failed_ = true;
            envelope_binding_ = "transfer.max_end_angular_acceleration_jump";
            return true;
        }
    }
    if (std::isfinite(o_.max_rotor_acceleration)) {  // the polish's motor-lag bound, as an envelope limit
        const RotorAccelerationReport a =
            check_rotor_acceleration(position, yaw, v_, o_.max_rotor_acceleration, eo.samples_per_piece,
                                     eo.refine_time_tolerance, false, true);
        counters_.rotor_speeds += a.evaluations;
        if (!a.feasible) {
            *report = FeasibilityReport{};
            report->max_violation = (a.peak - o_.max_rotor_acceleration) / o_.max_rotor_acceleration;
            report->evaluations = 0;
            report->stopped_early = true;
            envelope_failed_ = true;
            envelope_binding_ = "transfer.max_rotor_acceleration";
            return true;
        }
    }
    if (!o_.envelope) return false;
    if (o_.envelope->approach) {  // the calm approach: the last seconds before the closure
        const EnvelopeReport a = check_approach(position, o_.envelope->limits, eo);
        if (!a.feasible) return envelope_violated(a, approach_limit_name(a.binding), report);
        counters_.rotor_speeds += a.evaluations;
    }
    const EnvelopeReport e = check_flight_envelope(position, yaw, v_, o_.envelope->limits, o_.envelope->gripper_offset, eo);
    if (e.feasible) {
        counters_.rotor_speeds += e.evaluations;
        return false;
    }
    return envelope_violated(e, e.binding_limit(), report);
}

// A failed envelope (or approach) check as the full check's report.
bool DurationSearch::envelope_violated(const EnvelopeReport& e, std::string binding, FeasibilityReport* report) {
    *report = FeasibilityReport{};
    report->max_violation = e.max_violation;
    report->evaluations = e.evaluations;
    report->stopped_early = true;
    envelope_failed_ = true;
    envelope_binding_ = std::move(binding);
    return true;
}

FeasibilityReport DurationSearch::check(double T) {
    ev_.set_duration(T);
    FeasibilityReport outside;
    if (outside_envelope(ev_.position(), ev_.yaw(), envelope_fast_, &outside)) return counted(outside, T);
    return counted(check_rotor_speeds(ev_.position(), ev_.yaw(), v_, fast_, hint_ >= 0.0 ? hint_ * T : -1.0), T);
}

// Every full check of duration T: counted, and where it failed is where the next one
// looks first.
FeasibilityReport DurationSearch::counted(FeasibilityReport r, double T) {
    ++counters_.durations;
    counters_.rotor_speeds += r.evaluations;
    if (r.max_violation > 0.0 && !envelope_failed_) hint_ = r.worst(v_).time / T;
    return r;
}

// A full check of the refined candidate: the certification itself when certify_ is set.
FeasibilityReport DurationSearch::confirm(double T) {
    if (!certify_) return check(T);
    ev_.set_duration(T);
    auto [position, yaw] = ev_.splines();
    TransferTrajectory trajectory(std::move(position), std::move(yaw));
    FeasibilityReport outside;
    if (outside_envelope(trajectory.position_polynomial(), trajectory.yaw_polynomial(), envelope_exact_, &outside))
        return counted(outside, T);
    const FeasibilityReport r = counted(trajectory.check_rotor_speeds(v_, exact_), T);
    if (r.feasible) {
        certified_.emplace(std::move(trajectory));
        certified_report_ = r;
    }
    return r;
}

// At most this many extrema are tracked: each costs a few evaluations per refinement step.
constexpr size_t kMaxTracked = 8;

// Follows the extrema of a full check from now on: its worst point (a failed check stops
// there), or both sides' extrema (a completed check has them).
void DurationSearch::track(const FeasibilityReport& r, double T, bool both_sides) {
    const auto add = [&](const RotorSpeedExtremum& e, bool upper) {
        if (e.rotor < 0 || tracked_.size() >= kMaxTracked) return;
        TrackedExtremum k{e, upper, 0.0};
        k.at.time = e.time / T;
        k.value = side_value(e, upper);
        tracked_.push_back(k);
    };
    if (both_sides) {
        add(r.highest, true);
        add(r.lowest, false);
    } else {
        const RotorSpeedExtremum& worst = r.worst(v_);
        add(worst, &worst == &r.highest);
    }
}

// The constraints of eq. (17) in squared rotor speeds, normalized by the bound:
// c_up = (w_hi|w_hi| - w_max^2) / w_max^2 and c_lo = (w_min^2 - w_lo|w_lo|) / w_min^2. The
// squared speeds are affine in thrust and torques, so these are much closer to linear in T
// than the speeds themselves (sqrt is infinitely steep where a rotor speed crosses 0), and
// splitting the sides keeps each constraint smooth where the binding side switches.
double signed_square(double w) { return w * std::abs(w); }

double DurationSearch::side_value(const RotorSpeedExtremum& e, bool upper) const {
    const double b = upper ? v_.rotor_speed_max : v_.rotor_speed_min;
    return upper ? (signed_square(e.speed) - b * b) / (b * b) : (b * b - signed_square(e.speed)) / (b * b);
}

// Each tracked extremum is followed to its local extremum at this T (parabolic steps within
// one sample spacing of the full checks around where it was): a few evaluations instead of
// a full check. A violation found this way is real, so it proves T infeasible; the absence
// of one only makes T a candidate, which a full check must confirm.
SideValues DurationSearch::local_values(double T) {
    constexpr double kSpacing = 1e-3;  // of the piece, for the parabolic steps (feasibility.hpp)
    // An extremum whose last value was this far inside its bound (squared speeds 10 %
    // below w_max^2 or above w_min^2) is not the active constraint; following it exactly
    // would only cost evaluations. Should it become active, its value rises past this and
    // it is followed again; should it be missed, the confirming full check finds it.
    constexpr double kInactive = -0.1;
    if (T == local_T_) return local_;  // SLSQP asks again for the point it stands on
    ev_.set_duration(T);
    ++counters_.durations;
    SideValues c;
    c.upper = c.lower = -std::numeric_limits<double>::infinity();
    // The extrema far from their bound (where they were is good enough) take one evaluation
    // each, all of them before the loop (two per pass of the flatness map).
    RotorSpeedExtremum far_at[kMaxTracked];
    size_t num_far = 0;
    for (const TrackedExtremum& k : tracked_)
        if (k.value < kInactive) far_at[num_far++] = k.at;
    fill_speeds(far_at, num_far, T);
    counters_.rotor_speeds += static_cast<int>(num_far);
    for (size_t i = 0, j = 0; i < tracked_.size(); ++i) {
        TrackedExtremum& k = tracked_[i];
        RotorSpeedExtremum near = k.at;
        near.time *= T;
        if (k.value < kInactive) {
            near.speed = far_at[j++].speed;
        } else {
            near = local_rotor_speed_extremum(ev_.position(), ev_.yaw(), v_, near, k.upper,
                                              1.0 / fast_.samples_per_piece, kSpacing, &counters_.rotor_speeds);
        }
        k.at = near;
        k.at.time /= T;
        const double value = k.value = side_value(k.at, k.upper);
        double& side = k.upper ? c.upper : c.lower;
        if (value > side) {
            side = value;
            (k.upper ? c.upper_index : c.lower_index) = static_cast<int>(i);
        }
    }
    if (c.upper_index < 0) c.upper = -1.0;  // nothing tracked on that side: inactive
    if (c.lower_index < 0) c.lower = -1.0;
    local_T_ = T;
    local_ = c;
    return c;
}

// Danskin: the derivative of c(T) = max_s c(s, T) is the partial derivative at the
// maximizer s* (normalized time, on the same pieces: the knots sit at fixed s). Forward
// difference, one refilled trajectory for both sides.
void DurationSearch::local_slopes(double T, const SideValues& c, double* grad) {
    const double h = 1e-6 * T;
    ev_.set_duration(T + h);
    const int index[2] = {c.upper_index, c.lower_index};
    const double value[2] = {c.upper, c.lower};
    grad[0] = grad[1] = 0.0;
    RotorSpeedExtremum moved[2];
    int side_of[2];
    size_t n = 0;
    for (int side = 0; side < 2; ++side)
        if (index[side] >= 0) {
            side_of[n] = side;
            moved[n++] = tracked_[index[side]].at;
        }
    fill_speeds(moved, n, T + h);  // both sides: one pass of the flatness map
    for (size_t i = 0; i < n; ++i) {
        const int side = side_of[i];
        grad[side] = (side_value(moved[i], side == 0) - value[side]) / h;
        ++counters_.rotor_speeds;
    }
}

// Each point's speed: its rotor's at its pieces and time * scale (the points' times are
// normalized), two points per pass of the flatness map, the last alone when n is odd.
void DurationSearch::fill_speeds(RotorSpeedExtremum* points, size_t n, double scale) const {
    for (size_t j = 0; j < n; j += 2) {
        RotorSpeedExtremum& a = points[j];
        if (j + 1 == n) {
            a.speed = rotor_speeds_on_pieces(ev_.position(), a.position_piece, ev_.yaw(), a.yaw_piece, a.time * scale,
                                             v_)(a.rotor);
            break;
        }
        RotorSpeedExtremum& b = points[j + 1];
        Eigen::Vector4d wa, wb;
        rotor_speeds_on_pieces_pair(ev_.position(), a.position_piece, b.position_piece, ev_.yaw(), a.yaw_piece,
                                    b.yaw_piece, a.time * scale, b.time * scale, v_, wa, wb);
        a.speed = wa(a.rotor);
        b.speed = wb(b.rotor);
    }
}

namespace {
// A candidate must clear its bound by a little more than the tracked extrema's own
// error (parabolic steps, against the certification's Brent to 1e-6 of a piece), or
// the confirming check would find the same extremum a hair over the bound.
constexpr double kCandidateMargin = 1e-6;
bool clears(const SideValues& c) { return c.upper < -kCandidateMargin && c.lower < -kCandidateMargin; }
// The larger side: > 0 violated, < -kCandidateMargin a candidate.
double larger_side(const SideValues& c) { return std::max(c.upper, c.lower); }
}  // namespace

SideValues DurationSearch::classify(double T) {
    const SideValues c = local_values(T);
    if (c.violated()) {
        if (T > infeasible_ && T < candidate_) infeasible_ = T;  // above the candidate: not monotonic there
    } else if (T > infeasible_ && clears(c))
        candidate_ = std::min(candidate_, T);
    return c;
}

void DurationSearch::constraints(unsigned, double* result, unsigned, const double* x, double* grad, void* data) {
    auto* self = static_cast<DurationSearch*>(data);
    const double T = x[0];
    const SideValues c = self->classify(T);
    result[0] = c.upper;
    result[1] = c.lower;
    if (grad) self->local_slopes(T, c, grad);
}

double DurationSearch::objective(unsigned, const double* x, double* grad, void*) {
    if (grad) grad[0] = 1.0;
    return x[0];
}

// Where each side's constraint, interpolated linearly between the ends of the bracket,
// crosses zero; the later crossing (both sides must hold) starts SLSQP near the root
// instead of at the far end of the bracket.
double DurationSearch::secant_start() {
    const double lo = infeasible_, hi = candidate_;
    const SideValues a = local_values(lo);  // lo is proven infeasible already
    const SideValues b = classify(hi);
    double start = lo;
    const double sides[2][2] = {{a.upper, b.upper}, {a.lower, b.lower}};
    for (const auto& side : sides)
        if (side[0] > 0.0 && side[1] <= 0.0) start = std::max(start, lo + (hi - lo) * side[0] / (side[0] - side[1]));
    return std::clamp(start, infeasible_, candidate_);
}

// min T s.t. c_up(T) <= 0, c_lo(T) <= 0 on [infeasible_, candidate_] (eq. 17). SLSQP
// with the Danskin slopes takes Newton steps on the active constraint.
void DurationSearch::run_slsqp() {
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, 1);
    nlopt_set_lower_bounds1(opt, infeasible_);
    nlopt_set_upper_bounds1(opt, candidate_);
    nlopt_set_min_objective(opt, &DurationSearch::objective, nullptr);
    const double tolerances[2] = {0.0, 0.0};
    nlopt_add_inequality_mconstraint(opt, 2, &DurationSearch::constraints, this, tolerances);
    nlopt_set_xtol_rel(opt, 0.25 * o_.duration_tolerance);
    nlopt_set_maxeval(opt, o_.max_refine_evaluations);
    double x = secant_start(), f = 0.0;
    nlopt_optimize(opt, &x, &f);  // any status: the bracket [infeasible_, candidate_] is what counts
    nlopt_destroy(opt);
}

// The minimum T in [lo, hi], hi known feasible, lo known infeasible. The expensive part,
// full checks, is kept to the end: SLSQP and a bisection safeguard run on the tracked
// extrema alone (every violation they find is real, so the lower end stays proven), and
// a full check then confirms the candidate. If it finds a violation elsewhere, that
// extremum is tracked too and the bracket shrinks from above. Only T that passed a full
// check are returned, so the result is as trustworthy as a search of full checks.
constexpr int kMaxConfirmations = 4;

// Bisects [infeasible_, candidate_] on the tracked extrema to the tolerance.
void DurationSearch::bisect() {
    const double tol = o_.duration_tolerance;
    while (candidate_ - infeasible_ > tol * candidate_) {
        const double mid = 0.5 * (infeasible_ + candidate_);
        classify(mid);
        // Neither verdict (feasible, but within the candidate margin): mid is the
        // boundary to within that margin, and counts as the lower end.
        if (infeasible_ < mid && mid < candidate_) infeasible_ = mid;
    }
}

// The refinement's inner part: SLSQP on the tracked extrema in [infeasible_, candidate_], then
// a probe just above the infeasible end and a bisection, until the bracket is within the
// tolerance (candidate_ is then the smallest T the tracked extrema call feasible).
void DurationSearch::narrow() {
    const double tol = o_.duration_tolerance;
    run_slsqp();
    // SLSQP's Newton steps usually end just on the infeasible side of the boundary:
    // probe just above it, then bisect what remains (a kink, or a stop at maxeval).
    if (candidate_ - infeasible_ > tol * candidate_) {
        const double probe = infeasible_ * (1.0 + 0.1 * tol);
        classify(probe);
    }
    bisect();
}

// As narrow, by regula falsi (the Illinois variant) on the larger side of the tracked extrema,
// which is close to linear in T (squared speeds): no slopes, and no SLSQP line searches. Each
// secant point is pulled a quarter of the tolerance past its estimate towards the end that
// has not moved, so that the bracket closes from both sides. `at_lo`, `at_hi`: the larger
// side at the bracket's ends (> 0, < 0).
void DurationSearch::narrow_secant(double at_lo, double at_hi) {
    constexpr int kMaxSecants = 8;
    const double tol = o_.duration_tolerance;
    int side = 0;  // which end moved last: -1 the lower, +1 the upper
    for (int k = 0; k < kMaxSecants && at_lo > 0.0 && at_hi < 0.0 && candidate_ - infeasible_ > tol * candidate_; ++k) {
        const double lo = infeasible_, hi = candidate_;
        double T = lo + (hi - lo) * at_lo / (at_lo - at_hi);
        T += (side < 0 ? 0.25 : side > 0 ? -0.25 : 0.0) * tol * T;
        T = std::clamp(T, lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo));
        const double value = larger_side(classify(T));
        if (infeasible_ == T) {
            at_lo = value;
            if (side < 0) at_hi *= 0.5;  // the same end twice: Illinois halves the other's value
            side = -1;
        } else if (candidate_ == T) {
            at_hi = value;
            if (side > 0) at_lo *= 0.5;
            side = 1;
        } else {
            break;  // within the margin, or not monotonic there: bisection decides
        }
    }
    bisect();
}

double DurationSearch::refine(double lo, double hi) {
    const double tol = o_.duration_tolerance;
    best_ = hi;
    infeasible_ = lo;
    for (int round = 0; round < kMaxConfirmations && best_ - infeasible_ > tol * best_; ++round) {
        candidate_ = best_;
        narrow();
        if (!(candidate_ < best_)) break;
        const FeasibilityReport r = confirm(candidate_);
        if (r.feasible) {
            best_ = candidate_;
            break;
        }
        infeasible_ = candidate_;
        if (envelope_failed_) break;  // not a rotor extremum to follow: full checks close the bracket
        track(r, candidate_, false);  // the violation the tracked extrema did not see
    }
    while (best_ - infeasible_ > tol * best_) {  // full checks, should the rounds run out
        const double mid = 0.5 * (infeasible_ + best_);
        (check(mid).feasible ? best_ : infeasible_) = mid;
    }
    return best_;
}

// Whether any trajectory of duration T between the ends could keep the rotors within
// w_max: the specific thrust |a + g e3| is then at most a_max = 4 k_f w_max^2 / m, so the
// double integrals of a from either end are bounded by a_max T^2 / 2, and the change of
// velocity by a_max T. A T that fails this is infeasible for every trajectory, so the scan
// skips it without a check (and finds the same bracket).
bool DurationSearch::reachable(double T) const {
    const TransferEnds& e = ev_.ends();
    const double a_max = 4.0 * v_.k_f * v_.rotor_speed_max * v_.rotor_speed_max / v_.mass;
    const Eigen::Vector3d g = v_.gravity * Eigen::Vector3d::UnitZ();
    const FlatState goal = e.goal_at(T);
    const double reach = 0.5 * a_max * T * T;
    // r(T) = r0 + v0 T + int (T - t) a dt and r(0) = r(T) - v(T) T + int t a dt.
    return (goal.velocity - e.start.velocity + g * T).norm() <= a_max * T &&
           (goal.position - e.start.position - e.start.velocity * T + 0.5 * g * T * T).norm() <= reach &&
           (e.start.position - goal.position + goal.velocity * T + 0.5 * g * T * T).norm() <= reach;
}

MinimumDuration DurationSearch::minimum() {
    MinimumDuration out;
    double previous = -1.0;
    FeasibilityReport failed;
    for (int k = 0;; ++k) {
        const double T = std::min(o_.duration_min * std::pow(o_.grid_ratio, k), o_.duration_max);
        ++out.scanned;
        if (T < o_.duration_max && !reachable(T)) {  // provably infeasible: no check, nothing to track
            previous = T;
            failed = FeasibilityReport{};
            continue;
        }
        const FeasibilityReport r = check(T);
        out.least_violation = std::min(out.least_violation, r.max_violation);
        if (r.feasible) return finish(out, previous, failed, T, r);
        out.binding = envelope_failed_ ? envelope_binding_ : "rotor speeds";
        if (T >= o_.duration_max) return out;
        previous = T;
        failed = r;
    }
}

MinimumDuration DurationSearch::minimum_near(double reference) {
    MinimumDuration out;
    const double ratio = std::sqrt(o_.grid_ratio);  // the minimum is expected close by
    double T = std::clamp(reference, o_.duration_min, o_.duration_max);
    FeasibilityReport r = check(T);
    ++out.scanned;
    out.least_violation = std::min(out.least_violation, r.max_violation);
    if (r.feasible) {  // step down to the first infeasible T
        for (;;) {
            if (T <= o_.duration_min) return finish(out, -1.0, r, T, r);
            const double lower = std::max(T / ratio, o_.duration_min);
            FeasibilityReport below = check(lower);
            ++out.scanned;
            if (!below.feasible) return finish(out, lower, below, T, r);
            T = lower;
            r = below;
        }
    }
    for (;;) {  // step up to the first feasible T
        if (T >= o_.duration_max) return out;
        const double upper = std::min(T * ratio, o_.duration_max);
        FeasibilityReport above = check(upper);
        ++out.scanned;
        out.least_violation = std::min(out.least_violation, above.max_violation);
        if (!above.feasible) out.binding = envelope_failed_ ? envelope_binding_ : "rotor speeds";
        if (above.feasible) return finish(out, T, r, upper, above);
        T = upper;
        r = above;
    }
}

// A seeded search's extrema: at most this many of the seed (the most active first), leaving
// room for those its confirming checks add (kMaxTracked in all; 2 or 6 measured: 10 % fewer or
// 12 % more of Subplex's evaluations, transfers a little longer or the same on average); the
// bracket's first step (nearby shapes' minima differ by a few percent, where minimum_near steps
// by sqrt(grid_ratio)) and how many steps it takes before the full scan takes over.
constexpr size_t kMaxSeeded = 4;
constexpr double kSeededStep = 1.02;  // the first step; each next one squares the ratio
constexpr int kMaxSeededSteps = 6;
// A seeded search returns its tracked extrema's boundary unconfirmed (a lower bound) when it is
// this far above the reference: the shape is then not the best, and its value only orders
// Subplex's simplex. Closer calls get the full check: returning every bound at or above the
// reference (1.0) let optimistic values mislead the simplex (100 random pairs: 75 of 100
// transfers longer than main's, by up to 6 %); at 1.01, 38 longer and 47 shorter, geometric
// mean 0.9995 (docs/transfers.md, sixth pass).
constexpr double kUnconfirmedAbove = 1.01;

// From T, which the tracked extrema prove infeasible (larger side `at`), up in growing steps
// (2 %, 4 %, 8 %, 17 %, ...: a shape far worse than the reference is bracketed in a few, and its
// value, far above the reference, is returned unconfirmed) to the first T they call feasible: the
// bracket [infeasible_, candidate_] and its larger sides. False when none is found.
bool DurationSearch::tracked_step_up(double T, double at, double* at_lo, double* at_hi) {
    double ratio = kSeededStep;
    for (int k = 0; k < kMaxSeededSteps; ++k, ratio *= ratio) {
        const double upper = T * ratio;
        if (upper > o_.duration_max) return false;
        const SideValues c = local_values(upper);
        if (!c.violated()) {
            if (!clears(c)) return false;  // on the boundary within the margin: the full scan decides
            infeasible_ = T;
            candidate_ = upper;
            *at_lo = at;
            *at_hi = larger_side(c);
            return true;
        }
        T = upper;
        at = larger_side(c);
    }
    return false;
}

// The bracket from `reference` by the tracked extrema alone: down from a T they call feasible
// to the first they prove infeasible, or up from one they prove infeasible (tracked_step_up).
bool DurationSearch::tracked_bracket(double reference, double* at_lo, double* at_hi) {
    double T = std::clamp(reference, o_.duration_min, o_.duration_max);
    const SideValues first = local_values(T);
    if (first.violated()) return tracked_step_up(T, larger_side(first), at_lo, at_hi);
    if (!clears(first)) return false;
    double at = larger_side(first);
    double ratio = kSeededStep;
    for (int k = 0; k < kMaxSeededSteps; ++k, ratio *= ratio) {
        const double lower = T / ratio;
        if (lower < o_.duration_min) return false;
        const SideValues c = local_values(lower);
        if (c.violated()) {
            infeasible_ = lower;
            candidate_ = T;
            *at_lo = larger_side(c);
            *at_hi = at;
            return true;
        }
        if (!clears(c)) return false;
        T = lower;
        at = larger_side(c);
    }
    return false;
}

MinimumDuration DurationSearch::minimum_near_tracked(double reference, const std::vector<TrackedExtremum>& seed) {
    std::vector<TrackedExtremum> order(seed);
    std::stable_sort(order.begin(), order.end(),
                     [](const TrackedExtremum& a, const TrackedExtremum& b) { return a.value > b.value; });
    tracked_.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(std::min(order.size(), kMaxSeeded)));
    local_T_ = -1.0;
    double at_lo = 0.0, at_hi = 0.0;
    if (!tracked_.empty() && tracked_bracket(reference, &at_lo, &at_hi)) {
        for (int round = 0; round < kMaxConfirmations; ++round) {
            narrow_secant(at_lo, at_hi);
            if (candidate_ >= kUnconfirmedAbove * reference) {  // a lower bound clearly above the reference
                MinimumDuration out;
                out.found = true;
                out.proven = false;
                out.duration = candidate_;
                return out;
            }
            const FeasibilityReport r = confirm(candidate_);
            if (r.feasible) {  // proven: a full check passes here, a real violation within tol below
                MinimumDuration out;
                out.found = true;
                out.duration = best_ = candidate_;
                if (certified_ && certified_->duration() == out.duration) {
                    out.certified = std::move(certified_);
                    out.certified_report = certified_report_;
                }
                return out;
            }
            if (envelope_failed_) break;  // not a rotor extremum to follow
            track(r, candidate_, false);  // the violation the tracked extrema did not see
            local_T_ = -1.0;
            const double failed = candidate_;
            if (!tracked_step_up(failed, larger_side(local_values(failed)), &at_lo, &at_hi)) break;
        }
    }
    // Not bracketed, or the confirmations ran out: the search of an unseeded shape.
    tracked_.clear();
    local_T_ = -1.0;
    return minimum_near(reference);
}

// The bracket [lo, hi] found (lo < 0: hi is the lower end of the range), refined.
MinimumDuration& DurationSearch::finish(MinimumDuration& out, double lo, const FeasibilityReport& failed, double hi,
                                        const FeasibilityReport& passed) {
    out.found = true;
    if (lo > 0.0) {
        track(failed, lo, false);
        track(passed, hi, true);
    }
    out.duration = lo < 0.0 ? hi : refine(lo, hi);
    if (certified_ && certified_->duration() == out.duration) {
        out.certified = std::move(certified_);
        out.certified_report = certified_report_;
    }
    return out;
}

}  // namespace aerograsp::detail
