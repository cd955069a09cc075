// The flight-envelope check (FlightLimits) along a flat trajectory, with the rigour of the
// rotor-speed check (feasibility.hpp): dense samples per smooth piece locate every local
// extremum of each quantity, and the extrema that may decide a bound (or, for exact
// peaks, the worst one) are refined by Brent's method on the bracket of their neighbours.
//
// Every quantity is written "larger is worse" (a badness b_k), with its bound B_k and scale
// S_k, so that its normalized violation (b_k - B_k) / S_k is <= 0 when it holds: rates
// relative to their bound (0.01 = 1 % over it), positions in metres (S = 1 m).
//
// Inside one polynomial piece of the position and of the yaw, every quantity is a smooth
// function of time (heights and the geofence are polynomials; speed, accelerations and
// jerk norms of polynomials; tilt and the gripper height smooth functions of r'' and psi;
// the body rate of r'', r''', psi, psi'), so the per-piece sampling with refinement finds
// the true extrema to the refinement tolerance (the same argument as for the rotor speeds).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/flight_limits.hpp"
#include "aerograsp/model/vehicle.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"

namespace aerograsp {

/// The quantities of the envelope, in the order of EnvelopeReport::peaks.
enum class EnvelopeQuantity {
    BodyHeight,                ///< ground + clearance - z(O_B): limits.ground_clearance
    GripperHeight,             ///< ground - z(O_G): limits.ground
    GeofenceMinX, GeofenceMinY, GeofenceMinZ,  ///< min - r: limits.geofence.min
    GeofenceMaxX, GeofenceMaxY, GeofenceMaxZ,  ///< r - max: limits.geofence.max
    Speed,                     ///< |r'|: limits.max_speed
    Tilt,                      ///< angle(z_B, e3): limits.max_tilt
    HorizontalAcceleration,    ///< |r''_xy|: limits.max_horizontal_acceleration
    VerticalAccelerationUp,    ///< r''_z: limits.max_vertical_acceleration.up
    VerticalAccelerationDown,  ///< -r''_z: limits.max_vertical_acceleration.down
    BodyRate,                  ///< |omega|: limits.max_body_rate
    Jerk,                      ///< |r'''|: limits.max_jerk
};
constexpr int kEnvelopeQuantities = 15;

/// The scenario key of the limit that bounds `q` ("limits.max_tilt", ...).
std::string limit_name(EnvelopeQuantity q);

/// Badness of every quantity at one instant (EnvelopeQuantity order, natural units).
using EnvelopeValues = std::array<double, kEnvelopeQuantities>;

/// Knobs of the envelope check.
struct EnvelopeOptions {
    int samples_per_piece = 16;           ///< uniform sub-intervals per smooth piece, [2, 512]
    double refine_band = 0.02;            ///< of the scale: extrema predicted this close are refined
    double refine_time_tolerance = 1e-6;  ///< Brent tolerance on the time, relative to the piece
    bool stop_at_first_violation = false; ///< for searches (the report then proves infeasibility only)
    /// Refine the worst extremum of every quantity (exact peaks, also of limits that are
    /// off); when false, only quantities with a bound, near it.
    bool exact_peaks = false;
    /// Check the gripper point's height (off during a closure, where O_G is at the target).
    bool check_gripper = true;
    void validate() const;  ///< InvalidParameter ("envelope.<name>")
};

/// Outcome of an envelope check.
struct EnvelopeReport {
    bool feasible = true;
    /// max_k (b_k - B_k) / S_k over the checked bounds: <= 0 feasible; > 0 how far over.
    double max_violation = -std::numeric_limits<double>::infinity();
    EnvelopeQuantity binding = EnvelopeQuantity::BodyHeight;  ///< the quantity of max_violation
    double binding_time = 0.0;                                ///< s
    EnvelopeValues peaks;  ///< worst badness of each quantity found (-inf: not evaluated)
    int evaluations = 0;
    bool stopped_early = false;
    /// The scenario key of the binding limit.
    std::string binding_limit() const { return limit_name(binding); }
    EnvelopeReport() { peaks.fill(-std::numeric_limits<double>::infinity()); }
    /// Merges another part of the same trajectory (worst of both).
    void merge(const EnvelopeReport& other);
};

/// Badness of every quantity at one flat state (O_G from r_G^B when `gripper_offset` is set;
/// otherwise GripperHeight is -inf). Near free fall (|r'' + g e3| < 1e-6) the tilt counts
/// as pi and the body rate as infinite: no attitude, so no envelope.
EnvelopeValues envelope_values(const FlatState& s, const VehicleParams& vehicle, const FlightLimits& limits,
                               const std::optional<Eigen::Vector3d>& gripper_offset, bool with_body_rate);

/// Checks the envelope along (position, yaw) over their common domain.
EnvelopeReport check_flight_envelope(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                     const VehicleParams& vehicle, const FlightLimits& limits,
                                     const std::optional<Eigen::Vector3d>& gripper_offset,
                                     const EnvelopeOptions& options = {});

/// Checks the envelope of any trajectory given as a function of time on smooth pieces
/// (`breaks` ascending, one piece between consecutive entries): `values(piece, t)`.
EnvelopeReport check_flight_envelope(const std::vector<double>& breaks,
                                     const std::function<EnvelopeValues(int, double)>& values,
                                     const FlightLimits& limits, const EnvelopeOptions& options = {});

}  // namespace aerograsp
