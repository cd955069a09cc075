// Rotor-speed check of Constraint 2 along piecewise-polynomial flat trajectories
// (see feasibility.hpp for why per-piece sampling plus refinement is trustworthy).
#include "aerograsp/model/feasibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "aerograsp/errors.hpp"
#include "model/attitude_jet.hpp"

namespace aerograsp {
namespace {

// Breaks closer than this (relative to the duration) are one break split by round-off
// (e.g. T/2 computed as 2T/4 and as T/2); the sliver between them is not a piece.
constexpr double kSliver = 1e-12;

// Below this fraction of the thrust of four rotors at w_min the flatness map is not
// called: the rms rotor speed already proves a violation of at least 50 %.
constexpr double kThrustFloorFraction = 0.25;

// Rotor speeds with the singular cases scored instead of thrown (see feasibility.hpp).
Eigen::Vector4d scored_rotor_speeds(const PiecewisePolynomial& pos, int kr, const PiecewisePolynomial& yaw, int ky,
                                    double t, const VehicleParams& v, bool* singular) {
    const FlatState s = flat_state_on_pieces(pos, kr, yaw, ky, t);
    const double thrust = v.mass * (s.acceleration + v.gravity * Eigen::Vector3d::UnitZ()).norm();
    const double floor = kThrustFloorFraction * 4.0 * v.k_f * v.rotor_speed_min * v.rotor_speed_min;
    if (!(thrust > floor))  // near free fall: bounded without the singular map
        return Eigen::Vector4d::Constant(std::sqrt(std::max(thrust, 0.0) / (4.0 * v.k_f)));
    try {
        return flat_to_rotor_speeds(s, v);
    } catch (const SingularConfiguration&) {
        *singular = true;  // z_B parallel to y_C: no attitude, certainly not flyable
        return Eigen::Vector4d::Zero();
    }
}

// scored_rotor_speeds at two times, the flatness map of both in one pass (attitude_jet.hpp:
// each result bit for bit the scalar one); near free fall or at a singular point, the scalar
// scoring of each.
void scored_rotor_speeds_pair(const PiecewisePolynomial& pos, int kr_a, int kr_b, const PiecewisePolynomial& yaw,
                              int ky_a, int ky_b, double t_a, double t_b, const VehicleParams& v, bool* singular_a,
                              bool* singular_b, Eigen::Vector4d& w_a, Eigen::Vector4d& w_b) {
    const FlatState a = flat_state_on_pieces(pos, kr_a, yaw, ky_a, t_a);
    const FlatState b = flat_state_on_pieces(pos, kr_b, yaw, ky_b, t_b);
    const double floor = kThrustFloorFraction * 4.0 * v.k_f * v.rotor_speed_min * v.rotor_speed_min;
    const auto thrust = [&](const FlatState& s) {
        return v.mass * (s.acceleration + v.gravity * Eigen::Vector3d::UnitZ()).norm();
    };
    if (thrust(a) > floor && thrust(b) > floor) {
        try {
            detail::flat_to_rotor_speeds_pair(a, b, v, w_a, w_b);
            return;
        } catch (const SingularConfiguration&) {
        }
    }
    w_a = scored_rotor_speeds(pos, kr_a, yaw, ky_a, t_a, v, singular_a);
    w_b = scored_rotor_speeds(pos, kr_b, yaw, ky_b, t_b, v, singular_b);
}

struct Sample {
    double t;
    Eigen::Vector4d w;
};

struct Piece {
    int kr, ky;         // position and yaw piece indices
    double a, b;        // s, merged interval
    int first_sample;   // index into the sample buffer; samples_per_piece + 1 of them
};

// Time derivatives 0..Count-1 of dimension d of piece k of p at local time tau.
template <int Count>
void piece_jet(const PiecewisePolynomial& p, int k, int d, double tau, double (&out)[Count]) {
    const int dim = p.dimension(), n = p.degree() + 1;
    const double* c = p.coefficients().data() + static_cast<std::ptrdiff_t>(k) * n * dim + d;
    polynomial_taylor(c, dim, p.degree(), tau, out, Count);
    double factorial = 1.0;
    for (int order = 2; order < Count; ++order) {
        factorial *= order;
        out[order] *= factorial;
    }
}

// Brent's minimization (Brent 1973, "localmin") of a function on [a, b], started from the
// known point (x, fx), as a resumable search: next() proposes the point to evaluate (false
// once converged or out of iterations), feed() takes its value. Golden-section steps
// guarantee progress, parabolic steps give the fast convergence near a smooth extremum. The
// check runs two searches in step, so that each pass of the flatness map serves both.
class BrentSearch {
public:
    BrentSearch(double a, double b, double x, double fx, double tol, int max_iter)
        : a_(a), b_(b), x_(x), w_(x), v_(x), fx_(fx), fw_(fx), fv_(fx), tol_(tol), max_iter_(max_iter) {}

    bool next(double* u) {
        constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt 5) / 2
        if (iter_ >= max_iter_) return false;
        const double xm = 0.5 * (a_ + b_);
        const double tol1 = tol_ + 1e-10 * std::abs(x_), tol2 = 2.0 * tol1;
        if (std::abs(x_ - xm) <= tol2 - 0.5 * (b_ - a_)) return false;
        bool golden = true;
        if (std::abs(e_) > tol1) {
            // Parabola through (x, fx), (w, fw), (v, fv).
            double r = (x_ - w_) * (fx_ - fv_);
            double q = (x_ - v_) * (fx_ - fw_);
            double p = (x_ - v_) * q - (x_ - w_) * r;
            q = 2.0 * (q - r);
            if (q > 0.0) p = -p;
            q = std::abs(q);
            const double etemp = e_;
            e_ = d_;
            if (std::abs(p) < std::abs(0.5 * q * etemp) && p > q * (a_ - x_) && p < q * (b_ - x_)) {
                d_ = p / q;
                const double u_try = x_ + d_;
                if (u_try - a_ < tol2 || b_ - u_try < tol2) d_ = (xm >= x_) ? tol1 : -tol1;
                golden = false;
            }
        }
        if (golden) {
            e_ = (x_ >= xm) ? a_ - x_ : b_ - x_;
            d_ = kGolden * e_;
        }
        u_ = (std::abs(d_) >= tol1) ? x_ + d_ : x_ + (d_ > 0.0 ? tol1 : -tol1);
        *u = u_;
        return true;
    }

    void feed(double fu) {
        ++iter_;
        const double u = u_;
        if (fu <= fx_) {
            (u >= x_ ? a_ : b_) = x_;
            v_ = w_; fv_ = fw_;
            w_ = x_; fw_ = fx_;
            x_ = u; fx_ = fu;
        } else {
            (u < x_ ? a_ : b_) = u;
            if (fu <= fw_ || w_ == x_) {
                v_ = w_; fv_ = fw_;
                w_ = u; fw_ = fu;
            } else if (fu <= fv_ || v_ == x_ || v_ == w_) {
                v_ = u; fv_ = fu;
            }
        }
    }

private:
    double a_, b_, x_, w_, v_, fx_, fw_, fv_;
    double d_ = 0.0, e_ = 0.0, u_ = 0.0;
    double tol_;
    int iter_ = 0, max_iter_;
};

// One check: owns the running extrema and the early-exit flag.
class Checker {
public:
    Checker(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw, const VehicleParams& v,
            const FeasibilityOptions& o)
        : pos_(position), yaw_(yaw), v_(v), o_(o) {
        rep_.lowest.speed = std::numeric_limits<double>::infinity();
        rep_.highest.speed = -std::numeric_limits<double>::infinity();
        rep_.max_violation = -std::numeric_limits<double>::infinity();
    }

    FeasibilityReport run(double hint_time);

private:
    Eigen::Vector4d rotor_speeds(int kr, int ky, double t);
    Eigen::Vector4d evaluate(int kr, int ky, double t);  // rotor speeds + bookkeeping
    void record(int kr, int ky, double t, const Eigen::Vector4d& w);  // the bookkeeping
    void collect_pieces();
    void sample_pieces();
    void refine_extrema();
    // One extremum's refinement: Brent on the bracket of its neighbouring samples.
    struct Refinement {
        const Piece* piece;
        int rotor;
        double sign;  // -1 for a maximum: Brent minimizes
        BrentSearch search;
    };
    Refinement refinement(const Piece& piece, int k, int rotor, bool maximum) const;
    void refine_alone(Refinement& r);
    void refine_two(Refinement& first, Refinement& second);
    bool stop() const { return o_.stop_at_first_violation && rep_.max_violation > 0.0; }

    const PiecewisePolynomial& pos_;
    const PiecewisePolynomial& yaw_;
    const VehicleParams& v_;
    const FeasibilityOptions& o_;
    FeasibilityReport rep_;
    // Reused between calls on the same thread: no allocation in a search's hot loop.
    static thread_local std::vector<Piece> pieces_;
    static thread_local std::vector<Sample> samples_;
    static thread_local std::vector<Refinement> refinements_;
    // The second refinement's evaluations until the first one is done: recorded in the order
    // of one refinement after the other.
    struct Pending {
        double t;
        Eigen::Vector4d w;
        bool singular;
    };
    static thread_local std::vector<Pending> pending_;
};

thread_local std::vector<Piece> Checker::pieces_;
thread_local std::vector<Sample> Checker::samples_;
thread_local std::vector<Checker::Refinement> Checker::refinements_;
thread_local std::vector<Checker::Pending> Checker::pending_;

Eigen::Vector4d Checker::rotor_speeds(int kr, int ky, double t) {
    bool singular = false;
    const Eigen::Vector4d w = scored_rotor_speeds(pos_, kr, yaw_, ky, t, v_, &singular);
    rep_.singular = rep_.singular || singular;
    return w;
}

Eigen::Vector4d Checker::evaluate(int kr, int ky, double t) {
    const Eigen::Vector4d w = rotor_speeds(kr, ky, t);
    record(kr, ky, t, w);
    return w;
}

void Checker::record(int kr, int ky, double t, const Eigen::Vector4d& w) {
    ++rep_.evaluations;
    int lo = 0, hi = 0;
    const double w_lo = w.minCoeff(&lo), w_hi = w.maxCoeff(&hi);
    if (w_lo < rep_.lowest.speed) rep_.lowest = {w_lo, t, lo, kr, ky};
    if (w_hi > rep_.highest.speed) rep_.highest = {w_hi, t, hi, kr, ky};
    rep_.max_violation = rotor_speed_violation(rep_.lowest.speed, rep_.highest.speed, v_);
}

void Checker::collect_pieces() {
    // Merge the two break sequences: on each merged piece both polynomials are fixed.
    pieces_.clear();
    const Eigen::VectorXd& rb = pos_.breaks();
    const Eigen::VectorXd& yb = yaw_.breaks();
    const double end = pos_.end_time();
    const double sliver = kSliver * std::max(1.0, end - pos_.start_time());
    int i = 0, j = 0;
    double a = pos_.start_time();
    while (i < pos_.num_pieces() && j < yaw_.num_pieces()) {
        const double b = std::min(rb(i + 1), yb(j + 1));
        if (b - a > sliver) pieces_.push_back({i, j, a, std::min(b, end), 0});
        if (rb(i + 1) <= b + sliver) ++i;
        if (yb(j + 1) <= b + sliver) ++j;
        a = std::max(a, b);
    }
}

void Checker::sample_pieces() {
    const int n = o_.samples_per_piece;
    const size_t per_piece = static_cast<size_t>(n + 1), total = pieces_.size() * per_piece;
    samples_.resize(total);
    for (size_t p = 0; p < pieces_.size(); ++p) pieces_[p].first_sample = static_cast<int>(p * per_piece);
    const auto time_of = [&](size_t index) {
        const Piece& piece = pieces_[index / per_piece];
        const int k = static_cast<int>(index % per_piece);
        const double h = (piece.b - piece.a) / n;
        return (k == n) ? piece.b : piece.a + k * h;  // left limit at b
    };
    // Sample k of piece p sits at p (n + 1) + k. Two consecutive samples (across a break too)
    // per pass of the flatness map, recorded in order: the check stops where one sample at a
    // time would have stopped, with the same report.
    for (size_t i = 0; i < total && !stop(); i += 2) {
        const Piece& a = pieces_[i / per_piece];
        Sample& first = samples_[i];
        first.t = time_of(i);
        if (i + 1 == total) {
            first.w = evaluate(a.kr, a.ky, first.t);
            break;
        }
        const Piece& b = pieces_[(i + 1) / per_piece];
        Sample& second = samples_[i + 1];
        second.t = time_of(i + 1);
        bool singular[2] = {false, false};
        scored_rotor_speeds_pair(pos_, a.kr, b.kr, yaw_, a.ky, b.ky, first.t, second.t, v_, &singular[0],
                                 &singular[1], first.w, second.w);
        rep_.singular = rep_.singular || singular[0];
        record(a.kr, a.ky, first.t, first.w);
        if (stop()) break;
        rep_.singular = rep_.singular || singular[1];
        record(b.kr, b.ky, second.t, second.w);
    }
}

Checker::Refinement Checker::refinement(const Piece& piece, int k, int rotor, bool maximum) const {
    const int n = o_.samples_per_piece;
    const Sample* s = &samples_[piece.first_sample];
    const double lo = s[std::max(k - 1, 0)].t, hi = s[std::min(k + 1, n)].t;
    const double sign = maximum ? -1.0 : 1.0;  // Brent minimizes
    const double tol = o_.refine_time_tolerance * (piece.b - piece.a);
    return {&piece, rotor, sign, BrentSearch(lo, hi, s[k].t, sign * s[k].w(rotor), tol, 60)};
}

void Checker::refine_alone(Refinement& r) {
    for (double t = 0.0; r.search.next(&t);) r.search.feed(r.sign * evaluate(r.piece->kr, r.piece->ky, t)(r.rotor));
}

// Both refinements in step, two points per pass of the flatness map: the first one's
// evaluations are recorded as they come, the second one's after the first is done, unless
// the check stops there (where the second would not have begun).
void Checker::refine_two(Refinement& first, Refinement& second) {
    pending_.clear();
    double ta = 0.0, tb = 0.0;
    bool more_a = first.search.next(&ta), more_b = second.search.next(&tb);
    while (more_a || more_b) {
        Eigen::Vector4d wa, wb;
        bool singular_a = false, singular_b = false;
        if (more_a && more_b) {
            scored_rotor_speeds_pair(pos_, first.piece->kr, second.piece->kr, yaw_, first.piece->ky,
                                     second.piece->ky, ta, tb, v_, &singular_a, &singular_b, wa, wb);
        } else if (more_a) {
            wa = scored_rotor_speeds(pos_, first.piece->kr, yaw_, first.piece->ky, ta, v_, &singular_a);
        } else {
            wb = scored_rotor_speeds(pos_, second.piece->kr, yaw_, second.piece->ky, tb, v_, &singular_b);
        }
        if (more_a) {
            rep_.singular = rep_.singular || singular_a;
            record(first.piece->kr, first.piece->ky, ta, wa);
            first.search.feed(first.sign * wa(first.rotor));
            more_a = first.search.next(&ta);
        }
        if (more_b) {
            pending_.push_back({tb, wb, singular_b});
            second.search.feed(second.sign * wb(second.rotor));
            more_b = second.search.next(&tb);
        }
    }
    if (stop()) return;
    for (const Pending& p : pending_) {
        rep_.singular = rep_.singular || p.singular;
        record(second.piece->kr, second.piece->ky, p.t, p.w);
    }
}

// What a sampled local extremum w (neighbours l, r one spacing away) may hide between
// the samples: the vertex of the parabola through the three values, with its correction
// doubled for safety; at a piece end, the linear extrapolation by one spacing. A narrow
// dip that the samples only graze still bends them, and this moves its prediction across
// the refinement threshold although the sampled value itself is far from it.
double predicted_extremum(double l, double w, double r, bool at_end, bool maximum) {
    const double sign = maximum ? 1.0 : -1.0;
    if (at_end) return w + sign * std::abs(at_end && l == w ? r - w : l - w);
    const double curvature = l + r - 2.0 * w;  // <= 0 at a maximum, >= 0 at a minimum
    if (sign * curvature >= 0.0) return w;     // flat: the sample is the extremum
    const double correction = (r - l) * (r - l) / (8.0 * std::abs(curvature));
    return w + sign * 2.0 * std::min(correction, std::abs(r - l) + std::abs(curvature));
}

void Checker::refine_extrema() {
    // A local extremum is refined when its prediction reaches within the band of the worst
    // sampled value: one that does not cannot become the worst one after refinement.
    const double band_hi = o_.refine_band * v_.rotor_speed_max;
    const double band_lo = o_.refine_band * v_.rotor_speed_min;
    // Without exact_range, only extrema that may come near a bound matter.
    const double hi_threshold = o_.exact_range ? rep_.highest.speed - band_hi
                                               : std::max(rep_.highest.speed, v_.rotor_speed_max) - band_hi;
    const double lo_threshold = o_.exact_range ? rep_.lowest.speed + band_lo
                                               : std::min(rep_.lowest.speed, v_.rotor_speed_min) + band_lo;
    const int n = o_.samples_per_piece;
    auto for_each_extremum = [&](auto&& visit) {
        for (const Piece& piece : pieces_) {
            const Sample* s = &samples_[piece.first_sample];
            for (int rotor = 0; rotor < 4; ++rotor) {
                for (int k = 0; k <= n; ++k) {
                    const double w = s[k].w(rotor);
                    const double l = s[std::max(k - 1, 0)].w(rotor), r = s[std::min(k + 1, n)].w(rotor);
                    const bool end = (k == 0 || k == n);
                    if (w >= l && w >= r) visit(piece, k, rotor, true, predicted_extremum(l, w, r, end, true));
                    if (w <= l && w <= r) visit(piece, k, rotor, false, predicted_extremum(l, w, r, end, false));
                }
            }
        }
    };
    // Without exact_range a side whose predictions stay far from its bound cannot change
    // the feasibility, so it is not refined.
    double predicted_hi = rep_.highest.speed, predicted_lo = rep_.lowest.speed;
    for_each_extremum([&](const Piece&, int, int, bool maximum, double q) {
        if (maximum) predicted_hi = std::max(predicted_hi, q);
        else predicted_lo = std::min(predicted_lo, q);
    });
    const bool do_hi = o_.exact_range || predicted_hi > v_.rotor_speed_max - 2.0 * band_hi;
    const bool do_lo = o_.exact_range || predicted_lo < v_.rotor_speed_min + 2.0 * band_lo;
    // The refinements in the order of the extrema, two at a time (refine_two); the check
    // stops between two refinements as soon as one of them found a violation.
    refinements_.clear();
    for_each_extremum([&](const Piece& piece, int k, int rotor, bool maximum, double q) {
        if (maximum && do_hi && q >= hi_threshold) refinements_.push_back(refinement(piece, k, rotor, true));
        if (!maximum && do_lo && q <= lo_threshold) refinements_.push_back(refinement(piece, k, rotor, false));
    });
    for (size_t i = 0; i < refinements_.size() && !stop(); i += 2) {
        if (i + 1 == refinements_.size()) refine_alone(refinements_[i]);
        else refine_two(refinements_[i], refinements_[i + 1]);
    }
}

FeasibilityReport Checker::run(double hint_time) {
    collect_pieces();
    if (hint_time >= pos_.start_time() && hint_time <= pos_.end_time()) {
        for (const Piece& piece : pieces_) {
            if (hint_time <= piece.b) {
                evaluate(piece.kr, piece.ky, hint_time);
                break;
            }
        }
    }
    if (!stop()) sample_pieces();
    if (!stop()) refine_extrema();
    rep_.stopped_early = stop();
    rep_.feasible = !(rep_.max_violation > 0.0) && !rep_.singular;
    return rep_;
}

}  // namespace

void FeasibilityOptions::validate() const {
    if (samples_per_piece < 2 || samples_per_piece > 512)
        throw InvalidParameter("feasibility.samples_per_piece", "must be in [2, 512]");
    if (!(refine_band >= 0.0 && refine_band <= 1.0))
        throw InvalidParameter("feasibility.refine_band", "must be in [0, 1]");
    if (!(refine_time_tolerance > 0.0 && refine_time_tolerance < 0.1))
        throw InvalidParameter("feasibility.refine_time_tolerance", "must be in (0, 0.1)");
}

double rotor_speed_violation(double lowest, double highest, const VehicleParams& v) {
    return std::max((highest - v.rotor_speed_max) / v.rotor_speed_max,
                    (v.rotor_speed_min - lowest) / v.rotor_speed_min);
}

const RotorSpeedExtremum& FeasibilityReport::worst(const VehicleParams& v) const {
    const double up = (highest.speed - v.rotor_speed_max) / v.rotor_speed_max;
    const double down = (v.rotor_speed_min - lowest.speed) / v.rotor_speed_min;
    return up > down ? highest : lowest;
}

Eigen::Vector4d rotor_speeds_on_pieces(const PiecewisePolynomial& position, int kr, const PiecewisePolynomial& yaw,
                                       int ky, double t, const VehicleParams& vehicle) {
    bool singular = false;
    return scored_rotor_speeds(position, kr, yaw, ky, t, vehicle, &singular);
}

namespace detail {

void rotor_speeds_on_pieces_pair(const PiecewisePolynomial& position, int kr_a, int kr_b,
                                 const PiecewisePolynomial& yaw, int ky_a, int ky_b, double t_a, double t_b,
                                 const VehicleParams& vehicle, Eigen::Vector4d& w_a, Eigen::Vector4d& w_b) {
    bool singular_a = false, singular_b = false;
    scored_rotor_speeds_pair(position, kr_a, kr_b, yaw, ky_a, ky_b, t_a, t_b, vehicle, &singular_a, &singular_b, w_a,
                             w_b);
}

}  // namespace detail

// Vertex of the parabola through (x0, f0), (x1, f1), (x2, f2), x0 < x1 < x2; `curvature`
// gets its second derivative (its sign says maximum or minimum).
double parabola_vertex(double x0, double f0, double x1, double f1, double x2, double f2, double* curvature) {
    const double d01 = (f1 - f0) / (x1 - x0), d12 = (f2 - f1) / (x2 - x1);
    *curvature = 2.0 * (d12 - d01) / (x2 - x0);
    // f'(x) = d01 + (curvature / 2) (2x - x0 - x1) = 0
    return 0.5 * (x0 + x1) - d01 / *curvature;
}

RotorSpeedExtremum local_rotor_speed_extremum(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                              const VehicleParams& vehicle, const RotorSpeedExtremum& near,
                                              bool maximum, double relative_half_width, double relative_spacing,
                                              int* evaluations) {
    constexpr int kMaxSteps = 6;
    const int kr = near.position_piece, ky = near.yaw_piece, rotor = near.rotor;
    if (rotor < 0 || rotor > 3 || kr < 0 || kr >= position.num_pieces() || ky < 0 || ky >= yaw.num_pieces())
        throw InvalidParameter("near", "needs a rotor in 0..3 and piece indices inside both polynomials");
    const double piece_a = std::max(position.breaks()(kr), yaw.breaks()(ky));
    const double piece_b = std::min(position.breaks()(kr + 1), yaw.breaks()(ky + 1));
    const double length = piece_b - piece_a;
    const double a = std::max(piece_a, near.time - relative_half_width * length);
    const double b = std::min(piece_b, near.time + relative_half_width * length);
    const double delta = std::min(relative_spacing * length, 0.25 * (b - a));
    const double sign = maximum ? 1.0 : -1.0;  // maximize sign * w
    int count = 0;
    bool singular = false;
    auto f = [&](double t) {
        ++count;
        return sign * scored_rotor_speeds(position, kr, yaw, ky, t, vehicle, &singular)(rotor);
    };
    // f at two points in one pass of the flatness map (the same values as two calls).
    auto f_pair = [&](double ta, double tb, double& fa, double& fb) {
        count += 2;
        Eigen::Vector4d wa, wb;
        scored_rotor_speeds_pair(position, kr, kr, yaw, ky, ky, ta, tb, vehicle, &singular, &singular, wa, wb);
        fa = sign * wa(rotor);
        fb = sign * wb(rotor);
    };
    // Parabolic steps: three points `delta` apart around the current one, then its
    // vertex. An extremum that moved a little since `near` was found is reached in one or
    // two steps; a maximum at an end of the window stays there.
    double x = std::clamp(near.time, a, b), fx = f(x);
    double best_x = x, best_f = fx;
    for (int step = 0; step < kMaxSteps && delta > 0.0; ++step) {
        const double x0 = std::clamp(x - delta, a, b - 2.0 * delta);  // keep three distinct points
        const double x1 = x0 + delta, x2 = x0 + 2.0 * delta;
        double f0 = fx, f1 = fx, f2 = fx;
        if (x1 == x) {  // the usual case: the outer two are new
            f_pair(x0, x2, f0, f2);
        } else if (x0 == x) {
            f_pair(x1, x2, f1, f2);
        } else if (x2 == x) {
            f_pair(x0, x1, f0, f1);
        } else {
            f_pair(x0, x1, f0, f1);
            f2 = f(x2);
        }
        for (const auto& [xi, fi] : {std::pair{x0, f0}, std::pair{x1, f1}, std::pair{x2, f2}})
            if (fi > best_f) best_x = xi, best_f = fi;
        double curvature = 0.0;
        const double vertex = parabola_vertex(x0, f0, x1, f1, x2, f2, &curvature);
        // Not concave here: go uphill by a few spacings instead.
        const double next = curvature < 0.0 ? vertex : (f2 > f0 ? x2 + 2.0 * delta : x0 - 2.0 * delta);
        const double clamped = std::clamp(next, a, b);
        if (std::abs(clamped - best_x) < 0.5 * delta && curvature < 0.0) {
            const double fv = f(clamped);
            if (fv > best_f) best_x = clamped, best_f = fv;
            break;
        }
        if (clamped == best_x) break;  // at an end of the window, uphill beyond it
        x = clamped;
        fx = f(x);
        if (fx > best_f) best_x = x, best_f = fx;
        else if (curvature < 0.0) break;  // the vertex did not improve: converged to delta
    }
    if (evaluations) *evaluations += count;
    RotorSpeedExtremum out = near;
    out.time = best_x;
    out.speed = sign * best_f;
    return out;
}

FlatState flat_state_on_pieces(const PiecewisePolynomial& position, int kr, const PiecewisePolynomial& yaw,
                               int ky, double t) {
    FlatState s;
    const double tau_r = t - position.breaks()(kr), tau_y = t - yaw.breaks()(ky);
    if (position.degree() == 4 && position.dimension() == 3 && yaw.degree() == 2) {
        // The transfer's degrees, written out: this runs once per rotor-speed evaluation.
        const double* c = position.coefficients().data() + 15 * static_cast<std::ptrdiff_t>(kr);
        for (int d = 0; d < 3; ++d) {
            const double c0 = c[d], c1 = c[3 + d], c2 = c[6 + d], c3 = c[9 + d], c4 = c[12 + d];
            s.position(d) = (((c4 * tau_r + c3) * tau_r + c2) * tau_r + c1) * tau_r + c0;
            s.velocity(d) = ((4.0 * c4 * tau_r + 3.0 * c3) * tau_r + 2.0 * c2) * tau_r + c1;
            s.acceleration(d) = (12.0 * c4 * tau_r + 6.0 * c3) * tau_r + 2.0 * c2;
            s.jerk(d) = 24.0 * c4 * tau_r + 6.0 * c3;
            s.snap(d) = 24.0 * c4;
        }
        const double* y = yaw.coefficients().data() + 3 * static_cast<std::ptrdiff_t>(ky);
        s.yaw = (y[2] * tau_y + y[1]) * tau_y + y[0];
        s.yaw_rate = 2.0 * y[2] * tau_y + y[1];
        s.yaw_acc = 2.0 * y[2];
        return s;
    }
    if (position.degree() == 5 && position.dimension() == 3 && yaw.degree() == 3) {
        // The snap-continuous transfer's degrees (TransferShape::snap_continuous_ends), likewise.
        const double* c = position.coefficients().data() + 18 * static_cast<std::ptrdiff_t>(kr);
        for (int d = 0; d < 3; ++d) {
            const double c0 = c[d], c1 = c[3 + d], c2 = c[6 + d], c3 = c[9 + d], c4 = c[12 + d], c5 = c[15 + d];
            s.position(d) = ((((c5 * tau_r + c4) * tau_r + c3) * tau_r + c2) * tau_r + c1) * tau_r + c0;
            s.velocity(d) = (((5.0 * c5 * tau_r + 4.0 * c4) * tau_r + 3.0 * c3) * tau_r + 2.0 * c2) * tau_r + c1;
            s.acceleration(d) = ((20.0 * c5 * tau_r + 12.0 * c4) * tau_r + 6.0 * c3) * tau_r + 2.0 * c2;
            s.jerk(d) = (60.0 * c5 * tau_r + 24.0 * c4) * tau_r + 6.0 * c3;
            s.snap(d) = 120.0 * c5 * tau_r + 24.0 * c4;
        }
        const double* y = yaw.coefficients().data() + 4 * static_cast<std::ptrdiff_t>(ky);
        s.yaw = ((y[3] * tau_y + y[2]) * tau_y + y[1]) * tau_y + y[0];
        s.yaw_rate = (3.0 * y[3] * tau_y + 2.0 * y[2]) * tau_y + y[1];
        s.yaw_acc = 6.0 * y[3] * tau_y + 2.0 * y[2];
        return s;
    }
    for (int d = 0; d < 3; ++d) {
        double jet[5];
        piece_jet(position, kr, d, tau_r, jet);
        s.position(d) = jet[0];
        s.velocity(d) = jet[1];
        s.acceleration(d) = jet[2];
        s.jerk(d) = jet[3];
        s.snap(d) = jet[4];
    }
    double jet[3];
    piece_jet(yaw, ky, 0, tau_y, jet);
    s.yaw = jet[0];
    s.yaw_rate = jet[1];
    s.yaw_acc = jet[2];
    return s;
}

FeasibilityReport check_rotor_speeds(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                     const VehicleParams& vehicle, const FeasibilityOptions& options,
                                     double hint_time) {
    options.validate();
    if (position.dimension() != 3) throw InvalidParameter("position", "must have dimension 3");
    if (yaw.dimension() != 1) throw InvalidParameter("yaw", "must have dimension 1");
    const double scale = std::max(1.0, position.end_time() - position.start_time());
    if (std::abs(position.start_time() - yaw.start_time()) > 1e-9 * scale ||
        std::abs(position.end_time() - yaw.end_time()) > 1e-9 * scale)
        throw InvalidParameter("yaw", "must cover the same time interval as the position");
    return Checker(position, yaw, vehicle, options).run(hint_time);
}

}  // namespace aerograsp
