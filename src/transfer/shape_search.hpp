// Internal to Algorithm 2 (not installed): the gradient-based shape search of transfers with
// extra control points (plan_transfer step 5, TransferShapeSearch::Gradient).
//
// The minimum duration over the free control points is a min-max problem: min T over
// (offsets, T) subject to every rotor speed inside [w_min, w_max] on every piece. It is
// posed to NLopt's SLSQP on a fixed grid in normalized time (search_samples_per_piece + 1
// points on every merged polynomial piece, its ends included): one constraint per grid
// point and rotor, the larger of the two sides of Constraint 2 in normalized squared
// speeds (with TransferOptions::max_rotor_acceleration, one more per grid point and rotor:
// |dw_i/dt| / bound - 1, by a central difference on the point's pieces; with
// TransferOptions::max_end_angular_acceleration_jump, two more: the jumps of omega_dot at
// both ends over their bound, minus 1). At fixed grid points
// each value is a smooth function of the offsets and T (a
// maximum over samples, the earlier formulation, jumps from sample to sample and stalled
// SLSQP short of a local optimum), differentiated by forward differences, each variable
// only on the pieces its control point supports. The solve only proposes a shape: its
// minimum duration is then found and certified by the duration search (steps 2-4) with
// the offsets fixed, so the answer is certified exactly as the minimal spline's is, flight
// envelope included (the SLSQP constraints see only the rotor speeds: an envelope limit
// that binds is left to the duration search's T), and an extremum between grid points
// only lengthens T a little there.
#pragma once

#include <optional>

#include "aerograsp/model/vehicle.hpp"
#include "aerograsp/transfer/transfer.hpp"
#include "transfer/duration_search.hpp"
#include "transfer/transfer_evaluator.hpp"

namespace aerograsp::detail {

/// A certified transfer of a given shape, with its report.
struct ShapedTransfer {
    TransferShape shape;
    TransferTrajectory trajectory;
    FeasibilityReport report;
};

/// The offsets of `shape`'s free control points (its counts; its offsets are ignored) that
/// reproduce `from` best in the least-squares sense (a dense grid in normalized time), at
/// from's duration: the warm start of a richer shape from a leaner solution.
TransferShape fitted_shape(const TransferEnds& ends, const TransferTrajectory& from, TransferShape shape);

/// SLSQP over the free control points and T from `initial` (its counts, offsets and knots)
/// and `initial_duration` (s), then the certified minimum duration of the best shape found.
/// `free_knots`: the position spline's interior knots are variables too (each piece's
/// duration over the first's, in [0.1, 10]), so that short pieces can carry fast changes.
/// Empty when no duration of that shape is feasible and certified.
std::optional<ShapedTransfer> gradient_shape_search(const TransferEnds& ends, const TransferShape& initial,
                                                    double initial_duration, const VehicleParams& v,
                                                    const TransferOptions& o, Counters& counters,
                                                    bool free_knots = false);

}  // namespace aerograsp::detail
