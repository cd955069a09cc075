// Constraint 2 (eq. 8) along a piecewise-polynomial flat trajectory: w_min <= w_i <= w_max.
//
// Kept apart from trajectory generation so that any flat trajectory given as piecewise
// polynomials (position of degree >= 4, yaw of degree >= 2) can be checked, and the check
// can be replaced without touching the planner.
//
// Why sampling per piece is trustworthy here: the rotor speeds are smooth functions of
// the flat outputs up to snap and yaw_acc, and inside one polynomial piece of the
// position *and* of the yaw those are polynomials, so w_i(t) is smooth (analytic) there.
// Between pieces snap and yaw_acc jump, so w_i jumps too: each merged piece is sampled
// on its closed interval with its own polynomials, which evaluates both one-sided limits
// at every break. Dense uniform samples locate every local extremum of w_i to within one
// sample spacing; each sampled local extremum whose prediction (the vertex of the parabola
// through it and its neighbours, correction doubled) reaches the band of the worst sampled
// value is then refined by Brent's method on the bracket of its two neighbouring samples,
// so the reported extrema are the true ones to the refinement tolerance, not the sampled
// ones. The prediction matters: a narrow dip of one rotor between two samples (fast
// attitude changes) is far from the worst *sampled* value but bends its neighbours.
// Validated against an independent 1 kHz check on 1000 random non-hovering transfers
// (tests/cpp/test_transfer.cpp and the sweep reported with the benchmark).
#pragma once

#include <Eigen/Dense>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"
#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// Knobs of the rotor-speed check.
struct FeasibilityOptions {
    /// Uniform sub-intervals per merged polynomial piece (>= 2, <= 512); both ends sampled.
    int samples_per_piece = 16;
    /// A sampled local extremum is refined when it lies within this fraction of the
    /// bound (w_max for maxima, w_min for minima) of the worst sampled value. Must exceed
    /// the sampling error of the extrema, which is far below 1 % at the default density.
    double refine_band = 0.02;
    /// Brent tolerance on the time of an extremum, relative to the piece length.
    double refine_time_tolerance = 1e-6;
    /// Return as soon as one evaluated point violates the bounds (the result then only
    /// proves infeasibility; extrema and violation are lower bounds). For searches.
    bool stop_at_first_violation = false;
    /// Refine the extrema of both sides even when they are far (more than refine_band)
    /// from their bound. When false, feasibility and max_violation near 0 stay exact but
    /// the reported range may be the sampled one (up to the sampling error). For searches.
    bool exact_range = true;
    /// Throws InvalidParameter ("feasibility.<name>") on out-of-range values.
    void validate() const;
};

/// Where a rotor speed extremum occurs.
struct RotorSpeedExtremum {
    double speed = 0.0;       ///< rad/s (signed as in signed_sqrt)
    double time = 0.0;        ///< s
    int rotor = -1;           ///< 0..3 (rotor 1..4); -1 before any evaluation
    int position_piece = 0;   ///< position piece of `time` (which one-sided limit at a break)
    int yaw_piece = 0;        ///< yaw piece of `time`
};

/// Outcome of the rotor-speed check over [start, end] of a trajectory.
struct FeasibilityReport {
    bool feasible = false;          ///< every rotor speed within [w_min, w_max] everywhere
    RotorSpeedExtremum lowest;      ///< the smallest rotor speed found
    RotorSpeedExtremum highest;     ///< the largest rotor speed found
    /// max((highest - w_max)/w_max, (w_min - lowest)/w_min): <= 0 means feasible, and its
    /// magnitude is the margin; > 0 is the relative excess over the violated bound.
    double max_violation = 0.0;
    bool singular = false;          ///< z_B parallel to y_C was met (scored as w = 0)
    bool stopped_early = false;     ///< stop_at_first_violation ended the check
    int evaluations = 0;            ///< rotor-speed evaluations spent

    double rotor_speed_min() const { return lowest.speed; }   ///< rad/s
    double rotor_speed_max() const { return highest.speed; }  ///< rad/s
    /// The extremum that decides max_violation.
    const RotorSpeedExtremum& worst(const VehicleParams& vehicle) const;
};

/// Checks Constraint 2 for the flat trajectory (position(t), yaw(t)) over the common
/// domain of the two polynomials (which must coincide). `position` has dimension 3 and
/// degree >= 4 is not required (missing derivatives are zero), `yaw` has dimension 1.
/// A flatness singularity never yields NaN: a thrust below a quarter of what four rotors
/// at w_min produce (which includes free fall) is scored by the rms rotor speed
/// sqrt(u1 / (4 k_f)) alone, a provable lower bound of the violation (>= 0.5), without
/// calling the flatness map; z_B parallel to y_C counts as all rotors at 0 (violation 1,
/// `singular` set). Both are infeasible.
/// `hint_time` (s), when inside the domain, is evaluated first: a search passes the
/// worst extremum's time of its previous check, so that an infeasible trajectory usually fails on
/// its first evaluation.
FeasibilityReport check_rotor_speeds(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                     const VehicleParams& vehicle, const FeasibilityOptions& options = {},
                                     double hint_time = -1.0);

/// Rotor speeds (rad/s) at t on the explicit pieces kr, ky, scored as check_rotor_speeds
/// scores them (near free fall: the rms speed; z_B parallel to y_C: zeros).
Eigen::Vector4d rotor_speeds_on_pieces(const PiecewisePolynomial& position, int kr, const PiecewisePolynomial& yaw,
                                       int ky, double t, const VehicleParams& vehicle);

/// The local extremum of one rotor's speed near a known point, for searches that follow
/// an extremum while the trajectory changes a little (Algorithm 2's refinement in T).
/// Maximizes (or minimizes) rotor `near.rotor` on the pieces near.position_piece and
/// near.yaw_piece, over [near.time - h, near.time + h] clipped to where both pieces
/// overlap, h = relative_half_width times that overlap's length, by parabolic steps
/// through three points relative_spacing times the overlap apart: an extremum that moved
/// a little since `near` costs three to five evaluations. Every point it evaluates is a
/// true rotor speed of the trajectory, so a returned value outside the bounds proves
/// infeasibility; one inside proves nothing about elsewhere. `evaluations` (if not null)
/// is increased by the rotor-speed evaluations spent.
RotorSpeedExtremum local_rotor_speed_extremum(const PiecewisePolynomial& position, const PiecewisePolynomial& yaw,
                                              const VehicleParams& vehicle, const RotorSpeedExtremum& near,
                                              bool maximum, double relative_half_width, double relative_spacing,
                                              int* evaluations = nullptr);

/// Flat state of (position, yaw) on the explicit pieces kr and ky at time t (s): the
/// one-sided value of those pieces, also at or beyond their ends.
FlatState flat_state_on_pieces(const PiecewisePolynomial& position, int kr, const PiecewisePolynomial& yaw,
                               int ky, double t);

/// Normalized violation of a lowest and a highest rotor speed (rad/s), as max_violation.
double rotor_speed_violation(double lowest, double highest, const VehicleParams& vehicle);

}  // namespace aerograsp
