// Internal to Algorithm 2 (not installed): the rotor-acceleration bound of the polished
// transfers (TransferOptions::max_rotor_acceleration), checked with the rigour of the
// rotor-speed check: dense samples per smooth piece, every local maximum that may come near
// the bound refined by Brent's method on the bracket of its neighbours.
//
// Inside one piece of the position and of the yaw, every rotor speed is a smooth function of
// time (feasibility.hpp), so its derivative is too: it is taken by a central difference on
// the piece's own polynomials (they extend smoothly past the piece's ends), with a step of
// 1e-5 of the piece, far below the sampling and far above round-off. At the knots the snap,
// hence the torques and the rotor speeds, jump (a degree-4 spline); those jumps are not
// bounded here: a motor smooths a jump over its time constant, while a fast ramp within a
// piece makes it lag by tau dw/dt for as long as the ramp lasts (docs/transfers.md).
#pragma once

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/vehicle.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"

namespace aerograsp::detail {

/// The jumps of the body angular acceleration at the transfer's two ends (rad/s^2, the larger
/// of |omega_dot(0+) - omega_dot(start)| and |omega_dot(T-) - omega_dot(goal)|, in B), with
/// the boundary states' own omega_dot from their snap and yaw_acc (a maneuver's states carry
/// them; a hover's are zero). The transfer meets the boundary states up to jerk and yaw rate
/// only, so its snap, hence the torque, steps at the junction; a lagging motor turns that step
/// into a body-rate error right where the grasp begins (docs/transfers.md). Singular states
/// count as an infinite jump.
double end_angular_acceleration_jump(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                     const FlatState& start, const FlatState& goal, const VehicleParams& vehicle);

struct RotorAccelerationReport {
    bool feasible = true;
    double peak = 0.0;   ///< rad/s^2, the largest |dw_i/dt| found over the rotors and pieces
    double time = 0.0;   ///< s, where
    int evaluations = 0; ///< rotor-speed evaluations (two per sample)
};

/// max_i |dw_i/dt| (rad/s^2) at t on the explicit pieces kr, ky.
double rotor_acceleration_on_pieces(const PiecewisePolynomial& position, int kr, const PiecewisePolynomial& yaw,
                                    int ky, double t, const VehicleParams& vehicle);

/// Checks |dw_i/dt| <= bound on every smooth piece of (position, yaw): `samples_per_piece`
/// uniform sub-intervals, maxima predicted within 10 % of the bound (all of them when
/// `exact`) refined to `refine_time_tolerance` of the piece. `stop_at_first_violation` for
/// searches (the report then only proves infeasibility).
RotorAccelerationReport check_rotor_acceleration(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                                 const VehicleParams& vehicle, double bound, int samples_per_piece,
                                                 double refine_time_tolerance, bool exact,
                                                 bool stop_at_first_violation);

}  // namespace aerograsp::detail
