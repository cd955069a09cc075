// The flight-envelope check (see envelope_check.hpp).
#include "aerograsp/model/envelope_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <boost/math/tools/minima.hpp>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/feasibility.hpp"

namespace aerograsp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxHullDegree = 8;          // the Bernstein hull below takes degrees up to this
constexpr double kSliver = 1e-12;          // relative: merged pieces shorter than this are skipped
constexpr double kFreeFall = 1e-6;         // m/s^2: no thrust direction below this specific thrust
constexpr double kSingularRate = 1e6;      // rad/s: the body rate scored where it is undefined

// Bound B_k and scale S_k of every quantity; an off bound is +inf.
struct Bounds {
    EnvelopeValues bound, scale;
    std::array<bool, kEnvelopeQuantities> on;
};

Bounds bounds_of(const FlightLimits& l, bool check_gripper) {
    Bounds b;
    b.bound.fill(0.0);
    b.scale.fill(1.0);
    b.on.fill(false);
    auto set = [&](EnvelopeQuantity q, double bound, double scale, bool on) {
        const int k = static_cast<int>(q);
        b.bound[k] = bound;
        b.scale[k] = scale;
        b.on[k] = on;
    };
    set(EnvelopeQuantity::BodyHeight, 0.0, 1.0, true);
    set(EnvelopeQuantity::GripperHeight, 0.0, 1.0, check_gripper);
    for (int i = 0; i < 3; ++i) {
        set(static_cast<EnvelopeQuantity>(static_cast<int>(EnvelopeQuantity::GeofenceMinX) + i), 0.0, 1.0,
            std::isfinite(l.geofence_min(i)));
        set(static_cast<EnvelopeQuantity>(static_cast<int>(EnvelopeQuantity::GeofenceMaxX) + i), 0.0, 1.0,
            std::isfinite(l.geofence_max(i)));
    }
    const std::pair<EnvelopeQuantity, double> rates[] = {
        {EnvelopeQuantity::Speed, l.max_speed},
        {EnvelopeQuantity::Tilt, l.max_tilt},
        {EnvelopeQuantity::HorizontalAcceleration, l.max_horizontal_acceleration},
        {EnvelopeQuantity::VerticalAccelerationUp, l.max_vertical_acceleration_up},
        {EnvelopeQuantity::VerticalAccelerationDown, l.max_vertical_acceleration_down},
        {EnvelopeQuantity::BodyRate, l.max_body_rate},
        {EnvelopeQuantity::Jerk, l.max_jerk}};
    for (const auto& [q, bound] : rates) set(q, bound, std::isfinite(bound) ? bound : 1.0, std::isfinite(bound));
    return b;
}

// Same prediction as the rotor-speed check's (feasibility.cpp): the vertex of the parabola
// through a sampled local maximum and its neighbours, correction doubled; at a piece end,
// the linear extrapolation by one spacing.
double predicted_maximum(double l, double w, double r, bool at_end) {
    if (at_end) return w + std::abs(l == w ? r - w : l - w);
    const double curvature = l + r - 2.0 * w;
    if (curvature >= 0.0) return w;
    const double correction = (r - l) * (r - l) / (8.0 * std::abs(curvature));
    return w + 2.0 * std::min(correction, std::abs(r - l) + std::abs(curvature));
}

class Checker {
public:
    Checker(const std::vector<double>& breaks, const std::function<EnvelopeValues(int, double)>& values,
            const FlightLimits& limits, const EnvelopeOptions& o, const std::function<bool(int)>* clear = nullptr)
        : breaks_(breaks), values_(values), b_(bounds_of(limits, o.check_gripper)), o_(o), clear_(clear) {}

    EnvelopeReport run() {
        sample();
        if (!stop()) refine();
        rep_.stopped_early = stop();
        rep_.feasible = !(rep_.max_violation > 0.0);
        return rep_;
    }

private:
    struct Sample {
        double t;
        EnvelopeValues v;
    };

    bool stop() const { return o_.stop_at_first_violation && rep_.max_violation > 0.0; }

    const EnvelopeValues& evaluate(int piece, double t) {
        last_ = values_(piece, t);
        ++rep_.evaluations;
        for (int k = 0; k < kEnvelopeQuantities; ++k) {
            const double v = std::isnan(last_[k]) ? kInf : last_[k];  // never let NaN pass a bound
            last_[k] = v;
            if (v > rep_.peaks[k]) rep_.peaks[k] = v;
            if (!b_.on[k]) continue;
            const double violation = (v - b_.bound[k]) / b_.scale[k];
            if (violation > rep_.max_violation) {
                rep_.max_violation = violation;
                rep_.binding = static_cast<EnvelopeQuantity>(k);
                rep_.binding_time = t;
            }
        }
        return last_;
    }

    void sample() {
        const int n = o_.samples_per_piece;
        const int pieces = static_cast<int>(breaks_.size()) - 1;
        samples_.resize(static_cast<size_t>(std::max(pieces, 0)) * (n + 1));
        for (int p = 0; p < pieces && !stop(); ++p) {
            const double a = breaks_[p], b = breaks_[p + 1], h = (b - a) / n;
            if (clear_ && (*clear_)(p)) {  // proven inside: nothing there to sample or refine
                EnvelopeValues none;
                none.fill(-kInf);
                for (int j = 0; j <= n; ++j) samples_[p * (n + 1) + j] = {a + j * h, none};
                continue;
            }
            for (int j = 0; j <= n && !stop(); ++j) {
                const double t = j == n ? b : a + j * h;
                samples_[p * (n + 1) + j] = {t, evaluate(p, t)};
            }
        }
    }

    // Which quantities are worth refining, and from which predicted value on.
    double threshold(int k) const {
        const double band = o_.refine_band * (b_.on[k] ? b_.scale[k] : std::max(std::abs(rep_.peaks[k]), 1e-3));
        if (o_.exact_peaks) return rep_.peaks[k] - band;
        if (!b_.on[k]) return kInf;
        return b_.bound[k] - 2.0 * band;  // only extrema that may come near the bound
    }

    void refine() {
        const int n = o_.samples_per_piece;
        const int pieces = static_cast<int>(breaks_.size()) - 1;
        EnvelopeValues limit;
        for (int k = 0; k < kEnvelopeQuantities; ++k) limit[k] = threshold(k);
        for (int p = 0; p < pieces && !stop(); ++p) {
            const Sample* s = &samples_[p * (n + 1)];
            for (int k = 0; k < kEnvelopeQuantities && !stop(); ++k) {
                if (!std::isfinite(limit[k]) && limit[k] > 0.0) continue;
                for (int j = 0; j <= n && !stop(); ++j) {
                    const double w = s[j].v[k], l = s[std::max(j - 1, 0)].v[k], r = s[std::min(j + 1, n)].v[k];
                    if (!std::isfinite(w) || w < l || w < r) continue;
                    if (predicted_maximum(l, w, r, j == 0 || j == n) < limit[k]) continue;
                    refine_one(p, k, s[std::max(j - 1, 0)].t, s[std::min(j + 1, n)].t);
                }
            }
        }
    }

    void refine_one(int piece, int k, double lo, double hi) {
        if (!(hi > lo)) return;
        const double length = breaks_[piece + 1] - breaks_[piece];
        const double tol = std::max(o_.refine_time_tolerance * length, 1e-12);
        // Bits of precision for Brent from the relative tolerance on the bracket.
        const int bits = std::clamp(static_cast<int>(-std::log2(tol / (hi - lo))) + 1, 8, 40);
        std::uintmax_t max_iter = 60;
        auto f = [&](double t) { return -evaluate(piece, t)[k]; };
        boost::math::tools::brent_find_minima(f, lo, hi, bits, max_iter);
    }

    const std::vector<double>& breaks_;
    const std::function<EnvelopeValues(int, double)>& values_;
    const Bounds b_;
    const EnvelopeOptions& o_;
    const std::function<bool(int)>* clear_;
    EnvelopeReport rep_;
    EnvelopeValues last_{};
    // Reused between calls on the same thread: no allocation in a search's hot loop.
    static thread_local std::vector<Sample> samples_;
};

thread_local std::vector<Checker::Sample> Checker::samples_;

// The bounding box of piece k of `position` (dimension 3) on [a, b] (within the piece) by the
// convex hull property of its Bernstein form: every value lies between the smallest and the
// largest Bernstein coefficient. Monomial coefficients in s = (t - a) / (b - a) are the Taylor
// coefficients at a times (b - a)^k; then b_j = sum_{k <= j} C(j, k) / C(n, k) a_k.
void bernstein_bounds(const PiecewisePolynomial& position, int k, double a, double b, Eigen::Vector3d& lo,
                      Eigen::Vector3d& hi) {
    const int n = position.degree();
    const double h = b - a, tau = a - position.breaks()(k);
    double taylor[3][kMaxHullDegree + 1];
    const double* c = position.coefficients().data() + static_cast<std::ptrdiff_t>(k) * (n + 1) * 3;
    for (int d = 0; d < 3; ++d) {
        polynomial_taylor(c + d, 3, n, tau, taylor[d], n + 1);  // Taylor coefficients at a
        double scale = 1.0;
        for (int j = 0; j <= n; ++j, scale *= h) taylor[d][j] *= scale;
    }
    double binomial_n[kMaxHullDegree + 1];  // C(n, j)
    binomial_n[0] = 1.0;
    for (int j = 1; j <= n; ++j) binomial_n[j] = binomial_n[j - 1] * (n - j + 1) / j;
    for (int j = 0; j <= n; ++j) {
        Eigen::Vector3d coefficient = Eigen::Vector3d::Zero();
        double binomial_j = 1.0;  // C(j, i)
        for (int i = 0; i <= j; ++i) {
            for (int d = 0; d < 3; ++d) coefficient(d) += binomial_j / binomial_n[i] * taylor[d][i];
            binomial_j = binomial_j * (j - i) / (i + 1);
        }
        if (j == 0) lo = hi = coefficient;
        lo = lo.cwiseMin(coefficient);
        hi = hi.cwiseMax(coefficient);
    }
}

}  // namespace

std::string limit_name(EnvelopeQuantity q) {
    switch (q) {
        case EnvelopeQuantity::BodyHeight: return "limits.ground_clearance";
        case EnvelopeQuantity::GripperHeight: return "limits.ground";
        case EnvelopeQuantity::GeofenceMinX:
        case EnvelopeQuantity::GeofenceMinY:
        case EnvelopeQuantity::GeofenceMinZ: return "limits.geofence.min";
        case EnvelopeQuantity::GeofenceMaxX:
        case EnvelopeQuantity::GeofenceMaxY:
        case EnvelopeQuantity::GeofenceMaxZ: return "limits.geofence.max";
        case EnvelopeQuantity::Speed: return "limits.max_speed";
        case EnvelopeQuantity::Tilt: return "limits.max_tilt";
        case EnvelopeQuantity::HorizontalAcceleration: return "limits.max_horizontal_acceleration";
        case EnvelopeQuantity::VerticalAccelerationUp: return "limits.max_vertical_acceleration.up";
        case EnvelopeQuantity::VerticalAccelerationDown: return "limits.max_vertical_acceleration.down";
        case EnvelopeQuantity::BodyRate: return "limits.max_body_rate";
        case EnvelopeQuantity::Jerk: return "limits.max_jerk";
    }
    return "limits";
}

void EnvelopeOptions::validate() const {
    if (samples_per_piece < 2 || samples_per_piece > 512)
        throw InvalidParameter("envelope.samples_per_piece", "must be in [2, 512]");
    if (!(refine_band >= 0.0 && refine_band <= 1.0)) throw InvalidParameter("envelope.refine_band", "must be in [0, 1]");
    if (!(refine_time_tolerance > 0.0 && refine_time_tolerance < 0.1))
        throw InvalidParameter("envelope.refine_time_tolerance", "must be in (0, 0.1)");
}

void EnvelopeReport::merge(const EnvelopeReport& other) {
    for (int k = 0; k < kEnvelopeQuantities; ++k) peaks[k] = std::max(peaks[k], other.peaks[k]);
    if (other.max_violation > max_violation) {
        max_violation = other.max_violation;
        binding = other.binding;
        binding_time = other.binding_time;
    }
    feasible = feasible && other.feasible;
    evaluations += other.evaluations;
    stopped_early = stopped_early || other.stopped_early;
}

EnvelopeValues envelope_values(const FlatState& s, const VehicleParams& vehicle, const FlightLimits& limits,
                               const std::optional<Eigen::Vector3d>& gripper_offset, bool with_body_rate) {
    EnvelopeValues v;
    auto at = [&](EnvelopeQuantity q) -> double& { return v[static_cast<int>(q)]; };
    const Eigen::Vector3d& r = s.position;
    at(EnvelopeQuantity::BodyHeight) = limits.lowest_body_height() - r.z();
    for (int i = 0; i < 3; ++i) {
        at(static_cast<EnvelopeQuantity>(static_cast<int>(EnvelopeQuantity::GeofenceMinX) + i)) =
            limits.geofence_min(i) - r(i);
        at(static_cast<EnvelopeQuantity>(static_cast<int>(EnvelopeQuantity::GeofenceMaxX) + i)) =
            r(i) - limits.geofence_max(i);
    }
    at(EnvelopeQuantity::Speed) = s.velocity.norm();
    at(EnvelopeQuantity::HorizontalAcceleration) = s.acceleration.head<2>().norm();
    at(EnvelopeQuantity::VerticalAccelerationUp) = s.acceleration.z();
    at(EnvelopeQuantity::VerticalAccelerationDown) = -s.acceleration.z();
    at(EnvelopeQuantity::Jerk) = s.jerk.norm();
    const Eigen::Vector3d specific = s.acceleration + vehicle.gravity * Eigen::Vector3d::UnitZ();
    const double thrust_norm = specific.norm();
    at(EnvelopeQuantity::GripperHeight) = -kInf;
    at(EnvelopeQuantity::BodyRate) = with_body_rate ? kSingularRate : -kInf;
    if (!(thrust_norm > kFreeFall)) {  // no thrust direction: tilt and attitude undefined
        at(EnvelopeQuantity::Tilt) = M_PI;
        if (gripper_offset) at(EnvelopeQuantity::GripperHeight) = limits.ground - (r.z() - gripper_offset->norm());
        return v;
    }
    const Eigen::Vector3d z_b = specific / thrust_norm;
    at(EnvelopeQuantity::Tilt) = std::acos(std::clamp(z_b.z(), -1.0, 1.0));
    if (gripper_offset || with_body_rate) {
        try {
            if (with_body_rate) {
                const FullState full = flat_to_full_state(s, vehicle);
                at(EnvelopeQuantity::BodyRate) = full.omega.norm();
                if (gripper_offset)
                    at(EnvelopeQuantity::GripperHeight) = limits.ground - (r.z() + (full.attitude * *gripper_offset).z());
            } else {
                const Eigen::Matrix3d R = attitude_from_thrust_direction_and_yaw(z_b, s.yaw);
                at(EnvelopeQuantity::GripperHeight) = limits.ground - (r.z() + (R * *gripper_offset).z());
            }
        } catch (const SingularConfiguration&) {  // z_B along y_C: the gripper may be anywhere on its circle
            if (gripper_offset) at(EnvelopeQuantity::GripperHeight) = limits.ground - (r.z() - gripper_offset->norm());
        }
    }
    return v;
}

EnvelopeReport check_flight_envelope(const std::vector<double>& breaks,
                                     const std::function<EnvelopeValues(int, double)>& values,
                                     const FlightLimits& limits, const EnvelopeOptions& options) {
    options.validate();
    for (size_t i = 1; i < breaks.size(); ++i)
        if (!(breaks[i] >= breaks[i - 1])) throw InvalidParameter("breaks", "must be ascending");
    return Checker(breaks, values, limits, options).run();
}

EnvelopeReport check_flight_envelope(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                     const VehicleParams& vehicle, const FlightLimits& limits,
                                     const std::optional<Eigen::Vector3d>& gripper_offset,
                                     const EnvelopeOptions& options) {
    if (position.dimension() != 3) throw InvalidParameter("position", "must have dimension 3");
    if (yaw.dimension() != 1) throw InvalidParameter("yaw", "must have dimension 1");
    // Merge the two break sequences: on each merged piece both polynomials are fixed.
    thread_local std::vector<double> breaks;
    thread_local std::vector<std::pair<int, int>> piece_of;
    breaks.clear();
    piece_of.clear();
    const Eigen::VectorXd& rb = position.breaks();
    const Eigen::VectorXd& yb = yaw.breaks();
    const double end = position.end_time();
    const double sliver = kSliver * std::max(1.0, end - position.start_time());
    int i = 0, j = 0;
    double a = position.start_time();
    breaks.push_back(a);
    while (i < position.num_pieces() && j < yaw.num_pieces()) {
        const double b = std::min(rb(i + 1), yb(j + 1));
        if (b - a > sliver) {
            breaks.push_back(std::min(b, end));
            piece_of.emplace_back(i, j);
            a = b;
        }
        if (rb(i + 1) <= b + sliver) ++i;
        if (yb(j + 1) <= b + sliver) ++j;
    }
    const bool with_rate = std::isfinite(limits.max_body_rate) || options.exact_peaks;
    EnvelopeOptions o = options;
    o.check_gripper = options.check_gripper && gripper_offset.has_value();
    const std::function<EnvelopeValues(int, double)> values = [&](int p, double t) {
        const FlatState s = flat_state_on_pieces(position, piece_of[p].first, yaw, piece_of[p].second, t);
        return envelope_values(s, vehicle, limits, gripper_offset, with_rate);
    };
    // With position limits only (the default: the ground), a piece whose position stays
    // provably inside is skipped: one evaluation instead of samples_per_piece + 1. The proof
    // is the convex hull property of the Bernstein form on the piece (every value lies
    // between the smallest and largest Bernstein coefficient), with O_G within rho of O_B.
    // The searches' checks are mostly such pieces.
    const bool only_positions =
        !limits.limits_motion() && !options.exact_peaks && position.degree() >= 1 && position.degree() <= kMaxHullDegree;
    const double reach = o.check_gripper ? gripper_offset->norm() : 0.0;
    const auto inside = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
        if (lo.z() < limits.lowest_body_height() || lo.z() - reach < limits.ground) return false;
        return (lo.array() >= limits.geofence_min.array()).all() && (hi.array() <= limits.geofence_max.array()).all();
    };
    const std::function<bool(int)> clear = [&](int p) {
        if (position.degree() != 4) {  // any other degree (the snap-continuous transfers' 5)
            Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
            bernstein_bounds(position, piece_of[p].first, breaks[p], breaks[p + 1], lo, hi);
            return inside(lo, hi);
        }
        const FlatState s = flat_state_on_pieces(position, piece_of[p].first, yaw, piece_of[p].second, breaks[p]);
        const double h = breaks[p + 1] - breaks[p];
        // Monomial coefficients in s = (t - a) / h in [0, 1], then Bernstein (degree 4):
        // b_j = sum_{k <= j} C(j, k) / C(4, k) a_k.
        const Eigen::Vector3d a0 = s.position, a1 = s.velocity * h, a2 = s.acceleration * (h * h / 2.0),
                              a3 = s.jerk * (h * h * h / 6.0), a4 = s.snap * (h * h * h * h / 24.0);
        const Eigen::Vector3d b[5] = {a0, a0 + a1 / 4.0, a0 + a1 / 2.0 + a2 / 6.0,
                                      a0 + 3.0 * a1 / 4.0 + a2 / 2.0 + a3 / 4.0, a0 + a1 + a2 + a3 + a4};
        Eigen::Vector3d lo = b[0], hi = b[0];
        for (const Eigen::Vector3d& c : b) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
        return inside(lo, hi);
    };
    options.validate();
    return Checker(breaks, values, limits, o, only_positions ? &clear : nullptr).run();
}

}  // namespace aerograsp
