// The rotor-acceleration check of transfers (see rotor_acceleration.hpp).
#include "transfer/rotor_acceleration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <boost/math/tools/minima.hpp>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/feasibility.hpp"

namespace aerograsp::detail {
namespace {

constexpr double kSliver = 1e-12;      // relative: merged pieces shorter than this are skipped
constexpr double kStep = 1e-5;         // central-difference step, relative to the piece
constexpr double kRefineBand = 0.1;    // maxima predicted within this fraction of the bound are refined

struct MergedPiece {
    int kr, ky;
    double a, b;
};

std::vector<MergedPiece> merged_pieces(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw) {
    std::vector<MergedPiece> pieces;
    const Eigen::VectorXd& rb = position.breaks();
    const Eigen::VectorXd& yb = yaw.breaks();
    const double end = position.end_time();
    const double sliver = kSliver * std::max(1.0, end - position.start_time());
    int i = 0, j = 0;
    double a = position.start_time();
    while (i < position.num_pieces() && j < yaw.num_pieces()) {
        const double b = std::min(rb(i + 1), yb(j + 1));
        if (b - a > sliver) {
            pieces.push_back({i, j, a, std::min(b, end)});
            a = b;
        }
        if (rb(i + 1) <= b + sliver) ++i;
        if (yb(j + 1) <= b + sliver) ++j;
    }
    return pieces;
}

double rate_with_step(const PiecewisePolynomial& position, int kr, const PiecewisePolynomial& yaw, int ky, double t,
                      double h, const VehicleParams& v) {
    const Eigen::Vector4d before = rotor_speeds_on_pieces(position, kr, yaw, ky, t - h, v);
    const Eigen::Vector4d after = rotor_speeds_on_pieces(position, kr, yaw, ky, t + h, v);
    const double rate = (after - before).cwiseAbs().maxCoeff() / (2.0 * h);
    return std::isnan(rate) ? std::numeric_limits<double>::infinity() : rate;  // never let NaN pass
}

}  // namespace

double end_angular_acceleration_jump(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                     const FlatState& start, const FlatState& goal, const VehicleParams& vehicle) {
    try {
        const double T = position.end_time();
        const FlatState first = flat_state_on_pieces(position, 0, yaw, 0, position.start_time());
        const FlatState last = flat_state_on_pieces(position, position.num_pieces() - 1, yaw, yaw.num_pieces() - 1, T);
        const double at_start =
            (flat_to_full_state(first, vehicle).omega_dot - flat_to_full_state(start, vehicle).omega_dot).norm();
        const double at_goal =
            (flat_to_full_state(last, vehicle).omega_dot - flat_to_full_state(goal, vehicle).omega_dot).norm();
        const double jump = std::max(at_start, at_goal);
        return std::isnan(jump) ? std::numeric_limits<double>::infinity() : jump;
    } catch (const SingularConfiguration&) {
        return std::numeric_limits<double>::infinity();
    }
}

double rotor_acceleration_on_pieces(const PiecewisePolynomial& position, int kr, const PiecewisePolynomial& yaw,
                                    int ky, double t, const VehicleParams& vehicle) {
    const double length = position.breaks()(kr + 1) - position.breaks()(kr);
    return rate_with_step(position, kr, yaw, ky, t, kStep * length, vehicle);
}

RotorAccelerationReport check_rotor_acceleration(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                                 const VehicleParams& vehicle, double bound, int samples_per_piece,
                                                 double refine_time_tolerance, bool exact,
                                                 bool stop_at_first_violation) {
    RotorAccelerationReport report;
    const int n = samples_per_piece;
    std::vector<double> t(static_cast<size_t>(n + 1)), value(static_cast<size_t>(n + 1));
    for (const MergedPiece& piece : merged_pieces(position, yaw)) {
        const double length = piece.b - piece.a, h = kStep * length;
        const auto at = [&](double time) {
            report.evaluations += 2;
            const double x = rate_with_step(position, piece.kr, yaw, piece.ky, time, h, vehicle);
            if (x > report.peak) {
                report.peak = x;
                report.time = time;
            }
            return x;
        };
        for (int j = 0; j <= n; ++j) {
            t[j] = j == n ? piece.b : piece.a + j * length / n;
            value[j] = at(t[j]);
            if (stop_at_first_violation && report.peak > bound) {
                report.feasible = false;
                return report;
            }
        }
        // Refine every sampled local maximum that may reach the bound (all when exact): the
        // vertex of its parabola, correction doubled, as the rotor-speed check predicts it.
        for (int j = 0; j <= n; ++j) {
            const double l = value[std::max(j - 1, 0)], w = value[j], r = value[std::min(j + 1, n)];
            if (w < l || w < r) continue;
            const double curvature = l + r - 2.0 * w;
            const double predicted =
                (j == 0 || j == n) ? w + std::abs(j == 0 ? r - w : l - w)
                : curvature >= 0.0 ? w
                                   : w + 2.0 * std::min((r - l) * (r - l) / (8.0 * std::abs(curvature)),
                                                        std::abs(r - l) + std::abs(curvature));
            if (!exact && predicted < (1.0 - kRefineBand) * bound) continue;
            const double lo = t[std::max(j - 1, 0)], hi = t[std::min(j + 1, n)];
            const double tol = std::max(refine_time_tolerance * length, 1e-12);
            const int bits = std::clamp(static_cast<int>(-std::log2(tol / (hi - lo))) + 1, 8, 40);
            std::uintmax_t max_iter = 60;
            boost::math::tools::brent_find_minima([&](double time) { return -at(time); }, lo, hi, bits, max_iter);
            if (stop_at_first_violation && report.peak > bound) {
                report.feasible = false;
                return report;
            }
        }
    }
    report.feasible = !(report.peak > bound);
    return report;
}

}  // namespace aerograsp::detail
