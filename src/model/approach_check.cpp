// The calm approach's check (see approach_check.hpp).
#include "aerograsp/model/approach_check.hpp"

#include <algorithm>
#include <limits>
#include <vector>

#include "aerograsp/errors.hpp"

namespace aerograsp {

EnvelopeReport check_approach(const PiecewisePolynomial& position, const FlightLimits& limits,
                              const EnvelopeOptions& options) {
    if (!limits.has_approach()) return EnvelopeReport{};
    if (position.dimension() != 3) throw InvalidParameter("position", "must have dimension 3");
    const double end = position.end_time();
    const double from = std::max(position.start_time(), end - limits.approach_duration);
    // The approach window cut on the spline's own breaks: each piece is one polynomial.
    std::vector<double> breaks{from};
    const Eigen::VectorXd& b = position.breaks();
    for (int i = 1; i < b.size() - 1; ++i)
        if (b(i) > from) breaks.push_back(b(i));
    breaks.push_back(end);
    // Only the two approach quantities, in the envelope's slots for |r''_xy| and |r'''|;
    // every other slot (the ground included) is -inf, so it never binds.
    FlightLimits bounds;
    bounds.max_horizontal_acceleration = limits.approach_max_acceleration;
    bounds.max_jerk = limits.approach_max_jerk;
    const std::function<EnvelopeValues(int, double)> values = [&](int piece, double t) {
        // Piece `piece` of `breaks` lies inside one spline piece: that piece's polynomial,
        // also at its ends (the one-sided limits).
        const int k = position.piece_index(0.5 * (breaks[piece] + breaks[piece + 1]));
        const double tau = t - position.breaks()(k);
        EnvelopeValues v;
        v.fill(-std::numeric_limits<double>::infinity());
        v[static_cast<int>(EnvelopeQuantity::HorizontalAcceleration)] = position.evaluate_piece(k, tau, 2).norm();
        v[static_cast<int>(EnvelopeQuantity::Jerk)] = position.evaluate_piece(k, tau, 3).norm();
        return v;
    };
    EnvelopeOptions o = options;
    o.check_gripper = false;
    return check_flight_envelope(breaks, values, bounds, o);
}

std::string approach_limit_name(EnvelopeQuantity q) {
    return q == EnvelopeQuantity::Jerk ? "limits.approach.max_jerk" : "limits.approach.max_acceleration";
}

}  // namespace aerograsp
