// Transfer trajectories and their minimum duration (Algorithm 2); see transfer.hpp.
#include "aerograsp/transfer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlopt.h>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

constexpr double kTwoPi = 6.283185307179586;

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
    char buffer[256];
    std::snprintf(buffer, sizeof buffer, fmt, a, b, c);
    return buffer;
}

// ------------------------------------------------------------------------------------------
// Constant matrices of one clamped spline family in normalized time s in [0, 1]: degree p,
// n control points, `c` derivative orders (0..c-1) imposed at each end.
struct SplineFamily {
    int degree, n, c;
    Eigen::MatrixXd start_inverse;   // c x c: first c points = start_inverse * start jet (in s)
    Eigen::MatrixXd end_inverse;     // c x c: last c points = end_inverse * end jet (in s)
    Eigen::MatrixXd free_reference;  // (n - 2c) x 2c: free points from both jets
    Eigen::VectorXd breaks;          // distinct knots in s
    // The monomial coefficients in s of every span, laid out as the columns of a
    // PiecewisePolynomial, straight from the jets and the free points' offsets: the
    // composition of the boundary solve and the spans' basis-to-monomial matrices, so a
    // new T costs one small product instead of a solve and a product per span.
    Eigen::MatrixXd coefficients_from_jets;     // 2c x spans (p+1)
    Eigen::MatrixXd coefficients_from_offsets;  // (n - 2c) x spans (p+1)

    SplineFamily(int degree_, int n_, int c_);
    int num_free() const { return n - 2 * c; }
    int num_spans() const { return n - degree; }
};

// Rows k = 0..c-1 of the boundary system at s = end (0 or 1), restricted to the c columns
// starting at `first`. On a clamped spline the other columns of these rows are zero.
Eigen::MatrixXd end_system(const BSplineBasis& basis, double s, int first, int c) {
    Eigen::MatrixXd m(c, c);
    for (int k = 0; k < c; ++k) m.row(k) = basis.basis_row(s, k).segment(first, c);
    return m;
}

// Reference free points: least-squares fit (on a dense grid in s) of the minimal spline
// with the same boundary jets, so that zero offsets mean "the minimal trajectory, as well
// as this knot vector can represent it".
Eigen::MatrixXd fitted_free_reference(const BSplineBasis& basis, const Eigen::MatrixXd& start_inverse,
                                      const Eigen::MatrixXd& end_inverse, int c) {
    const int degree = basis.degree(), n = basis.num_control_points(), free = n - 2 * c;
    const BSplineBasis minimal(degree, 2 * c, 1.0);
    Eigen::MatrixXd minimal_system(2 * c, 2 * c);
    minimal_system.setZero();
    minimal_system.topLeftCorner(c, c) = end_system(minimal, 0.0, 0, c);
    minimal_system.bottomRightCorner(c, c) = end_system(minimal, 1.0, c, c);
    const Eigen::MatrixXd minimal_inverse = minimal_system.inverse();  // points = inv * jets

    const int samples = 40 * n + 1;
    Eigen::MatrixXd a_free(samples, free), a_fixed(samples, 2 * c), target(samples, 2 * c);
    Eigen::MatrixXd fixed_map = Eigen::MatrixXd::Zero(2 * c, 2 * c);  // jets -> fixed points
    fixed_map.topLeftCorner(c, c) = start_inverse;
    fixed_map.bottomRightCorner(c, c) = end_inverse;
    for (int k = 0; k < samples; ++k) {
        const double s = static_cast<double>(k) / (samples - 1);
        const Eigen::RowVectorXd row = basis.basis_row(s, 0);
        a_fixed.row(k) << row.head(c), row.tail(c);
        a_free.row(k) = row.segment(c, free);
        target.row(k) = minimal.basis_row(s, 0) * minimal_inverse;
    }
    return a_free.colPivHouseholderQr().solve(target - a_fixed * fixed_map);
}

SplineFamily::SplineFamily(int degree_, int n_, int c_) : degree(degree_), n(n_), c(c_) {
    const BSplineBasis basis(degree, n, 1.0);
    // Triangular (derivative k involves k+1 points) with non-zero diagonal: invertible.
    start_inverse = end_system(basis, 0.0, 0, c).inverse();
    end_inverse = end_system(basis, 1.0, n - c, c).inverse();
    breaks = basis.knots().segment(degree, n - degree + 1);
    free_reference = num_free() > 0 ? fitted_free_reference(basis, start_inverse, end_inverse, c)
                                    : Eigen::MatrixXd(0, 2 * c);

    Eigen::MatrixXd points_from_jets = Eigen::MatrixXd::Zero(n, 2 * c);
    points_from_jets.topLeftCorner(c, c) = start_inverse;
    points_from_jets.middleRows(c, num_free()) = free_reference;
    points_from_jets.bottomRightCorner(c, c) = end_inverse;
    Eigen::MatrixXd points_from_offsets = Eigen::MatrixXd::Zero(n, num_free());
    points_from_offsets.middleRows(c, num_free()).setIdentity();
    coefficients_from_jets.resize(2 * c, num_spans() * (degree + 1));
    coefficients_from_offsets.resize(num_free(), num_spans() * (degree + 1));
    for (int j = 0; j < num_spans(); ++j) {
        const Eigen::MatrixXd monomials = basis.span_monomial_matrix(degree + j);  // span's points -> coefficients
        coefficients_from_jets.middleCols(j * (degree + 1), degree + 1) =
            (monomials * points_from_jets.middleRows(j, degree + 1)).transpose();
        coefficients_from_offsets.middleCols(j * (degree + 1), degree + 1) =
            (monomials * points_from_offsets.middleRows(j, degree + 1)).transpose();
    }
}

// The families live as long as the thread: std::map never moves its elements, so the
// references handed out stay valid. Built once per (degree, n): the "factorization".
const SplineFamily& spline_family(int degree, int n, int c) {
    thread_local std::map<std::tuple<int, int, int>, SplineFamily> cache;
    const auto key = std::make_tuple(degree, n, c);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, SplineFamily(degree, n, c)).first;
    return it->second;
}

Eigen::MatrixXd position_jet(const FlatState& s) {
    Eigen::MatrixXd jet(4, 3);
    jet << s.position.transpose(), s.velocity.transpose(), s.acceleration.transpose(), s.jerk.transpose();
    return jet;
}

Eigen::MatrixXd yaw_jet(const FlatState& s) {
    Eigen::MatrixXd jet(2, 1);
    jet << s.yaw, s.yaw_rate;
    return jet;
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

const SplineFamily& position_family(int n) { return spline_family(kTransferPositionDegree, n, 4); }
const SplineFamily& yaw_family(int n) { return spline_family(kTransferYawDegree, n, 2); }

// ------------------------------------------------------------------------------------------
// One curve of a transfer (position or yaw) for any T. The jets in normalized time scale
// as T^k (row k), so each monomial coefficient in s of each span is a polynomial of degree
// c - 1 in T, plus a constant from the free points' offsets. Those polynomials are formed
// once per boundary pair; a new T then costs a Horner step per coefficient and the
// rescaling to t (the tau^k coefficient gets T^-k), instead of products per span.
class ScaledCurve {
public:
    ScaledCurve(const SplineFamily& f, const Eigen::MatrixXd& start_jet, const Eigen::MatrixXd& end_jet,
                const Eigen::MatrixXd& offsets)
        : f_(f), start_(start_jet), end_(end_jet), offsets_(offsets) {
        const int dim = static_cast<int>(start_jet.cols()), columns = f.num_spans() * (f.degree + 1);
        powers_.resize(f.c);
        for (int k = 0; k < f.c; ++k)  // outer products: jet row k meets map rows k and c + k
            powers_[k] = start_.row(k).transpose() * f.coefficients_from_jets.row(k) +
                         end_.row(k).transpose() * f.coefficients_from_jets.row(f.c + k);
        constant_ = Eigen::MatrixXd::Zero(dim, columns);
        set_offsets(offsets);
    }

    Eigen::MatrixXd& offsets() { return offsets_; }  // dim x free; call set_offsets after a change
    void set_offsets(const Eigen::MatrixXd& offsets) {
        offsets_ = offsets;
        if (offsets_.size() > 0) constant_.noalias() = offsets_ * f_.coefficients_from_offsets;
        else constant_.setZero();
    }

    PiecewisePolynomial polynomial() const {
        return PiecewisePolynomial(f_.breaks, Eigen::MatrixXd::Zero(constant_.rows(), constant_.cols()), f_.degree);
    }

    // Monomial coefficients in t of every span of duration T, into a polynomial made by
    // polynomial() (same sizes: no allocation).
    void fill(double T, PiecewisePolynomial& pp) const {
        pp.mutable_breaks() = T * f_.breaks;
        Eigen::MatrixXd& c = pp.mutable_coefficients();
        c = powers_[f_.c - 1];
        for (int k = f_.c - 2; k >= 0; --k) c = c * T + powers_[k];
        c += constant_;
        const int order = f_.degree + 1;
        double scale = 1.0;
        for (int k = 1; k < order; ++k) {
            scale /= T;
            for (int j = 0; j < f_.num_spans(); ++j) c.col(j * order + k) *= scale;
        }
    }

    // Control points (n x dim) of duration T.
    Eigen::MatrixXd control_points(double T) const {
        const int c = f_.c;
        Eigen::MatrixXd jets(2 * c, start_.cols());  // row k = T^k d^k y / dt^k
        double scale = 1.0;
        for (int k = 0; k < c; ++k) {
            jets.row(k) = scale * start_.row(k);
            jets.row(c + k) = scale * end_.row(k);
            scale *= T;
        }
        Eigen::MatrixXd points(f_.n, jets.cols());
        points.topRows(c).noalias() = f_.start_inverse * jets.topRows(c);
        points.bottomRows(c).noalias() = f_.end_inverse * jets.bottomRows(c);
        if (f_.num_free() > 0) {
            points.middleRows(c, f_.num_free()).noalias() = f_.free_reference * jets;
            if (offsets_.size() > 0) points.middleRows(c, f_.num_free()) += offsets_.transpose();
        }
        return points;
    }

private:
    const SplineFamily& f_;
    Eigen::MatrixXd start_, end_, offsets_;  // jets in t (c x dim) and offsets (dim x free)
    std::vector<Eigen::MatrixXd> powers_;     // dim x columns: coefficient of T^k
    Eigen::MatrixXd constant_;                // dim x columns: the offsets' share
};

// Trajectories of one shape for any T, refilled in place (the search's hot loop).
class TransferEvaluator {
public:
    TransferEvaluator(const FlatState& start, const FlatState& goal, const TransferShape& shape)
        : pos_(position_family(shape.position_control_points), position_jet(start), position_jet(goal),
               shape.position_offsets),
          yaw_(yaw_family(shape.yaw_control_points), yaw_jet(start), yaw_jet(goal), shape.yaw_offsets.transpose()),
          pos_pp_(pos_.polynomial()), yaw_pp_(yaw_.polynomial()) {}

    void set_duration(double T) {
        pos_.fill(T, pos_pp_);
        yaw_.fill(T, yaw_pp_);
        T_ = T;
    }
    void set_offsets(const double* x) {  // 3 * free position values, then free yaw values
        Eigen::MatrixXd pos = pos_.offsets(), yaw = yaw_.offsets();
        for (int j = 0; j < pos.cols(); ++j)
            for (int d = 0; d < 3; ++d) pos(d, j) = *x++;
        for (int j = 0; j < yaw.cols(); ++j) yaw(0, j) = *x++;
        pos_.set_offsets(pos);
        yaw_.set_offsets(yaw);
    }
    const PiecewisePolynomial& position() const { return pos_pp_; }
    const PiecewisePolynomial& yaw() const { return yaw_pp_; }
    // The splines of the last set_duration: only a returned trajectory needs them.
    std::pair<BSpline, BSpline> splines() const {
        return {BSpline(kTransferPositionDegree, T_, pos_.control_points(T_).transpose()),
                BSpline(kTransferYawDegree, T_, yaw_.control_points(T_).transpose())};
    }

private:
    ScaledCurve pos_, yaw_;
    PiecewisePolynomial pos_pp_, yaw_pp_;
    double T_ = 0.0;
};

// ------------------------------------------------------------------------------------------
// Minimum duration of one shape: grid scan, then NLopt inside the bracket.
struct Counters {
    int durations = 0;
    int rotor_speeds = 0;
};

struct MinimumDuration {
    bool found = false;
    double duration = 0.0;
    int scanned = 0;
    // The trajectory of `duration` and its report, when the check that confirmed it was
    // already the certification (exact extrema at feasibility.samples_per_piece).
    std::optional<TransferTrajectory> certified;
    FeasibilityReport certified_report;
};

// An extremum of one side of Constraint 2 that the refinement follows as T changes; its
// time is kept normalized (s = t / T), where the knots, hence the pieces, stay put.
struct TrackedExtremum {
    RotorSpeedExtremum at;  // at.time in normalized time
    bool upper;             // w_max side (a maximum) or w_min side (a minimum)
    double value = 0.0;     // its constraint value (side_value) when last evaluated
};

// The two constraints of eq. (17) at one T, from the tracked extrema only.
struct SideValues {
    double upper = -1.0, lower = -1.0;  // c_up, c_lo (see side_value)
    int upper_index = -1, lower_index = -1;
    bool violated() const { return upper > 0.0 || lower > 0.0; }
};

class DurationSearch {
public:
    // `samples_per_piece`: density of the search's checks (0: o.search_samples_per_piece).
    // `certify`: confirm the refined minimum with the certification itself (exact
    // extrema at o.feasibility's density, on the trajectory object that is returned), so
    // that the answer needs no second check; a shape search's inner minima skip it.
    DurationSearch(TransferEvaluator& ev, const VehicleParams& v, const TransferOptions& o, Counters& counters,
                   int samples_per_piece = 0, bool certify = false)
        : ev_(ev), v_(v), o_(o), counters_(counters), certify_(certify) {
        fast_ = o.feasibility;
        fast_.samples_per_piece = samples_per_piece > 0 ? samples_per_piece : o.search_samples_per_piece;
        fast_.stop_at_first_violation = true;
        fast_.exact_range = false;
        // Locating an extremum to 1e-4 of a piece moves its value by ~1e-8 of its
        // curvature scale: ample inside a search whose answer is certified afterwards.
        fast_.refine_time_tolerance = std::max(o.feasibility.refine_time_tolerance, 1e-4);
        exact_ = o.feasibility;
        exact_.stop_at_first_violation = true;  // a completed check still has the exact range
        exact_.exact_range = true;
    }

    MinimumDuration minimum();

private:
    FeasibilityReport check(double T);
    FeasibilityReport confirm(double T);
    void track(const FeasibilityReport& r, double T, bool both_sides);
    SideValues local_values(double T);
    SideValues classify(double T);  // local_values, and the bracket updated with its verdict
    double secant_start();
    void local_slopes(double T, const SideValues& c, double* grad);
    double refine(double lo, double hi);
    void run_slsqp();
    double side_value(const RotorSpeedExtremum& e, bool upper) const;
    static double objective(unsigned, const double* x, double* grad, void*);
    static void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data);

    TransferEvaluator& ev_;
    const VehicleParams& v_;
    const TransferOptions& o_;
    Counters& counters_;
    bool certify_;
    FeasibilityOptions fast_, exact_;
    std::optional<TransferTrajectory> certified_;  // the last trajectory that passed confirm()
    FeasibilityReport certified_report_;
    std::vector<TrackedExtremum> tracked_;
    double local_T_ = -1.0;    // T of the last local_values, and its result
    SideValues local_;
    double hint_ = -1.0;       // normalized time of the last worst point
    double best_ = 0.0;        // smallest T that passed a full check
    double candidate_ = 0.0;   // smallest T the tracked extrema call feasible
    double infeasible_ = 0.0;  // largest T below the others proven infeasible
};

FeasibilityReport DurationSearch::check(double T) {
    ev_.set_duration(T);
    const FeasibilityReport r = check_rotor_speeds(ev_.position(), ev_.yaw(), v_, fast_, hint_ >= 0.0 ? hint_ * T : -1.0);
    ++counters_.durations;
    counters_.rotor_speeds += r.evaluations;
    if (r.max_violation > 0.0) hint_ = r.worst(v_).time / T;  // where it failed: try there first
    return r;
}

// A full check of the refined candidate: the certification itself when certify_ is set.
FeasibilityReport DurationSearch::confirm(double T) {
    if (!certify_) return check(T);
    ev_.set_duration(T);
    auto [position, yaw] = ev_.splines();
    TransferTrajectory trajectory(std::move(position), std::move(yaw));
    const FeasibilityReport r = trajectory.check_rotor_speeds(v_, exact_);
    ++counters_.durations;
    counters_.rotor_speeds += r.evaluations;
    if (r.max_violation > 0.0) hint_ = r.worst(v_).time / T;
    if (r.feasible) {
        certified_.emplace(std::move(trajectory));
        certified_report_ = r;
    }
    return r;
}

// Follows the extrema of a full check from now on: its worst point (a failed check stops
// there), or both sides' extrema (a completed check has them).
void DurationSearch::track(const FeasibilityReport& r, double T, bool both_sides) {
    constexpr size_t kMaxTracked = 8;  // each costs a few evaluations per refinement step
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

// Each tracked extremum is followed to its local extremum at this T (parabolic steps
// within one sample spacing of the full checks around where it was): a few evaluations instead of a
// full check. A violation found this way is real, so it proves T infeasible; the absence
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
    for (size_t i = 0; i < tracked_.size(); ++i) {
        TrackedExtremum& k = tracked_[i];
        RotorSpeedExtremum near = k.at;
        near.time *= T;
        if (k.value < kInactive) {  // far from its bound: where it was is good enough
            near.speed = rotor_speeds_on_pieces(ev_.position(), near.position_piece, ev_.yaw(), near.yaw_piece,
                                                near.time, v_)(near.rotor);
            ++counters_.rotor_speeds;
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
    for (int side = 0; side < 2; ++side) {
        grad[side] = 0.0;
        if (index[side] < 0) continue;
        RotorSpeedExtremum moved = tracked_[index[side]].at;
        moved.speed = rotor_speeds_on_pieces(ev_.position(), moved.position_piece, ev_.yaw(), moved.yaw_piece,
                                             moved.time * (T + h), v_)(moved.rotor);
        grad[side] = (side_value(moved, side == 0) - value[side]) / h;
        ++counters_.rotor_speeds;
    }
}

SideValues DurationSearch::classify(double T) {
    // A candidate must clear its bound by a little more than the tracked extrema's own
    // error (parabolic steps, against the certification's Brent to 1e-6 of a piece), or
    // the confirming check would find the same extremum a hair over the bound.
    constexpr double kCandidateMargin = 1e-6;
    const SideValues c = local_values(T);
    if (c.violated()) infeasible_ = std::max(infeasible_, std::min(T, candidate_));
    else if (T > infeasible_ && c.upper < -kCandidateMargin && c.lower < -kCandidateMargin)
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
double DurationSearch::refine(double lo, double hi) {
    constexpr int kMaxConfirmations = 4;
    const double tol = o_.duration_tolerance;
    best_ = hi;
    infeasible_ = lo;
    for (int round = 0; round < kMaxConfirmations && best_ - infeasible_ > tol * best_; ++round) {
        candidate_ = best_;
        run_slsqp();
        // SLSQP's Newton steps usually end just on the infeasible side of the boundary:
        // probe just above it, then bisect what remains (a kink, or a stop at maxeval).
        if (candidate_ - infeasible_ > tol * candidate_) {
            const double probe = infeasible_ * (1.0 + 0.1 * tol);
            classify(probe);
        }
        while (candidate_ - infeasible_ > tol * candidate_) {
            const double mid = 0.5 * (infeasible_ + candidate_);
            classify(mid);
            // Neither verdict (feasible, but within the candidate margin): mid is the
            // boundary to within that margin, and counts as the lower end.
            if (infeasible_ < mid && mid < candidate_) infeasible_ = mid;
        }
        if (!(candidate_ < best_)) break;
        const FeasibilityReport r = confirm(candidate_);
        if (r.feasible) {
            best_ = candidate_;
            break;
        }
        infeasible_ = candidate_;
        track(r, candidate_, false);  // the violation the tracked extrema did not see
    }
    while (best_ - infeasible_ > tol * best_) {  // full checks, should the rounds run out
        const double mid = 0.5 * (infeasible_ + best_);
        (check(mid).feasible ? best_ : infeasible_) = mid;
    }
    return best_;
}

MinimumDuration DurationSearch::minimum() {
    MinimumDuration out;
    double previous = -1.0;
    FeasibilityReport failed;
    for (int k = 0;; ++k) {
        const double T = std::min(o_.duration_min * std::pow(o_.grid_ratio, k), o_.duration_max);
        ++out.scanned;
        const FeasibilityReport r = check(T);
        if (r.feasible) {
            out.found = true;
            if (previous > 0.0) {
                track(failed, previous, false);
                track(r, T, true);
            }
            out.duration = previous < 0.0 ? T : refine(previous, T);
            if (certified_ && certified_->duration() == out.duration) {
                out.certified = std::move(certified_);
                out.certified_report = certified_report_;
            }
            return out;
        }
        if (T >= o_.duration_max) return out;
        previous = T;
        failed = r;
    }
}

// ------------------------------------------------------------------------------------------
// Extra control points: minimize the minimum duration over the free-point offsets.
struct ShapeProblem {
    TransferEvaluator* ev;
    const VehicleParams* v;
    const TransferOptions* o;
    Counters* counters;
    double best_duration;
    std::vector<double> best_x;
};

double shape_objective(unsigned n, const double* x, double*, void* data) {
    auto* p = static_cast<ShapeProblem*>(data);
    p->ev->set_offsets(x);
    DurationSearch search(*p->ev, *p->v, *p->o, *p->counters);
    const MinimumDuration m = search.minimum();
    // No feasible T: a value above every feasible one keeps the simplex away.
    const double value = m.found ? m.duration : 2.0 * p->o->duration_max;
    if (m.found && value < p->best_duration) {
        p->best_duration = value;
        p->best_x.assign(x, x + n);
    }
    return value;
}

// Offsets of the free points (Subplex from zero offsets); returns the best shape found
// and its minimum duration (+inf when none is feasible).
std::pair<TransferShape, double> optimize_shape(const FlatState& start, const FlatState& goal, double reference_T,
                                                const VehicleParams& v, const TransferOptions& o, Counters& counters) {
    TransferShape shape;
    shape.position_control_points = kMinPositionControlPoints + o.extra_position_control_points;
    shape.yaw_control_points = kMinYawControlPoints + o.extra_yaw_control_points;
    shape.position_offsets = Eigen::Matrix3Xd::Zero(3, o.extra_position_control_points);
    shape.yaw_offsets = Eigen::VectorXd::Zero(o.extra_yaw_control_points);
    TransferEvaluator ev(start, goal, shape);

    const unsigned n = static_cast<unsigned>(3 * o.extra_position_control_points + o.extra_yaw_control_points);
    // Initial steps: a few percent of how far the vehicle travels, and of the turn.
    const double T = reference_T;
    const double travel = (goal.position - start.position).norm() + (start.velocity.norm() + goal.velocity.norm()) * T +
                          0.5 * (start.acceleration.norm() + goal.acceleration.norm()) * T * T;
    const double turn = std::abs(goal.yaw - start.yaw) + (std::abs(start.yaw_rate) + std::abs(goal.yaw_rate)) * T;
    std::vector<double> x(n, 0.0), step(n);
    for (unsigned i = 0; i < n; ++i)
        step[i] = i < 3u * o.extra_position_control_points ? 0.05 * travel + 0.01 : 0.05 * turn + 0.01;

    ShapeProblem problem{&ev, &v, &o, &counters, std::numeric_limits<double>::infinity(), {}};
    nlopt_opt opt = nlopt_create(NLOPT_LN_SBPLX, n);
    nlopt_set_min_objective(opt, &shape_objective, &problem);
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_ftol_rel(opt, 0.1 * o.duration_tolerance);
    nlopt_set_maxeval(opt, o.max_shape_evaluations);
    double f = 0.0;
    nlopt_optimize(opt, x.data(), &f);
    nlopt_destroy(opt);

    if (!problem.best_x.empty()) {
        const double* b = problem.best_x.data();
        for (int j = 0; j < o.extra_position_control_points; ++j)
            for (int d = 0; d < 3; ++d) shape.position_offsets(d, j) = *b++;
        for (int j = 0; j < o.extra_yaw_control_points; ++j) shape.yaw_offsets(j) = *b++;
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
bool certify(const FlatState& start, const FlatState& goal, const TransferShape& shape, double T,
             const VehicleParams& v, const TransferOptions& o, Counters& counters, TransferResult& result,
             int attempts = 12) {
    FeasibilityOptions exact = o.feasibility;
    exact.stop_at_first_violation = false;
    exact.exact_range = true;
    for (int i = 0; i < attempts; ++i) {
        const double trial = std::min(T * (1.0 + (i == 0 ? 0.0 : o.duration_tolerance * std::pow(2.0, i - 1))),
                                      o.duration_max);
        TransferTrajectory trajectory(start, goal, trial, shape);
        const FeasibilityReport r = trajectory.check_rotor_speeds(v, exact);
        ++counters.durations;
        counters.rotor_speeds += r.evaluations;
        if (r.feasible) {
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

void TransferShape::validate() const {
    if (position_control_points < kMinPositionControlPoints)
        throw InvalidParameter("shape.position_control_points", "must be >= 8");
    if (yaw_control_points < kMinYawControlPoints)
        throw InvalidParameter("shape.yaw_control_points", "must be >= 4");
    if (position_offsets.size() != 0 && position_offsets.cols() != position_control_points - 8)
        throw InvalidParameter("shape.position_offsets", "need one column per free control point (m_r - 8)");
    if (yaw_offsets.size() != 0 && yaw_offsets.size() != yaw_control_points - 4)
        throw InvalidParameter("shape.yaw_offsets", "need one entry per free control point (m_psi - 4)");
    if (!position_offsets.allFinite() || !yaw_offsets.allFinite())
        throw InvalidParameter("shape", "offsets must be finite");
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
    TransferEvaluator ev(start, unwrapped, shape);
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
    return flat_state_on_pieces(position_pp_, position_pp_.piece_index(tc), yaw_pp_, yaw_pp_.piece_index(tc), tc);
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

TransferResult plan_transfer(const FlatState& start, const FlatState& goal_in, const VehicleParams& vehicle,
                             const TransferOptions& options) {
    options.validate();
    vehicle.validate();
    require_finite_state(start, "start");
    require_finite_state(goal_in, "goal");
    FlatState goal = goal_in;
    goal.yaw = unwrap_yaw_near(goal_in.yaw, start.yaw);

    TransferResult result;
    result.reason = boundary_state_infeasibility(start, vehicle, "start");
    if (result.reason.empty()) result.reason = boundary_state_infeasibility(goal, vehicle, "goal");
    if (!result.reason.empty()) return result;

    Counters counters;
    TransferShape shape;  // minimal: 8 and 4 control points
    TransferEvaluator ev(start, goal, shape);
    MinimumDuration minimal = DurationSearch(ev, vehicle, options, counters, 0, true).minimum();
    const auto finish = [&](TransferResult& r) -> TransferResult& {
        r.duration_evaluations = counters.durations;
        r.rotor_speed_evaluations = counters.rotor_speeds;
        return r;
    };
    if (!minimal.found) {
        result.reason = format("no feasible duration in [%g, %g] s (scanned %.0f durations on a geometric grid)",
                               options.duration_min, options.duration_max, minimal.scanned);
        return finish(result);
    }
    double T = minimal.duration;
    if (options.extra_position_control_points > 0 || options.extra_yaw_control_points > 0) {
        auto [extra_shape, extra_T] = optimize_shape(start, goal, T, vehicle, options, counters);
        // Only a strictly shorter, certified trajectory replaces the minimal one.
        if (extra_T < T && certify(start, goal, extra_shape, extra_T, vehicle, options, counters, result) &&
            result.duration < T)
            return finish(result);
        result = TransferResult{};
    }
    if (minimal.certified) {
        accept(std::move(*minimal.certified), minimal.certified_report, shape, result);
        return finish(result);
    }
    if (certify(start, goal, shape, T, vehicle, options, counters, result, 1)) return finish(result);
    // The search's sparser checks missed a violation the certification found (a narrow
    // dip of one rotor): search again at the certification's density, then certify.
    MinimumDuration dense =
        DurationSearch(ev, vehicle, options, counters, options.feasibility.samples_per_piece, true).minimum();
    result = TransferResult{};
    if (dense.certified) {
        accept(std::move(*dense.certified), dense.certified_report, shape, result);
        return finish(result);
    }
    if (dense.found && certify(start, goal, shape, dense.duration, vehicle, options, counters, result))
        return finish(result);
    result = TransferResult{};
    result.reason = dense.found ? format("no certified feasible duration near T = %.6g s (the final exact check failed)",
                                         dense.duration)
                                : format("no feasible duration in [%g, %g] s (scanned %.0f durations on a geometric grid)",
                                         options.duration_min, options.duration_max, dense.scanned);
    return finish(result);
}

}  // namespace aerograsp
