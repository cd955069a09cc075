// The calm approach (FlightLimits::approach_*): over the last approach_duration of a transfer
// that ends where a closure begins, |r''| <= approach_max_acceleration and |r'''| <=
// approach_max_jerk. A tracking autopilot lags a transfer and overshoots where it turns onto
// the target's motion; what is left of that when the gripper closes is the grasp's error
// (docs/flying-px4.md, section 15). Bounding the approach's acceleration and jerk gives the
// vehicle that long on a nearly steady motion to settle before the closure.
//
// Certified like the flight envelope (envelope_check.hpp): the same sampler with refinement on
// the position spline's pieces inside the approach window (cut at its start).
#pragma once

#include <string>

#include "aerograsp/model/envelope_check.hpp"
#include "aerograsp/model/flight_limits.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"

namespace aerograsp {

/// Checks the approach bounds of `limits` over [end - approach_duration, end] of `position`
/// (clamped to its start). The report's quantities: HorizontalAcceleration stands for |r''|,
/// Jerk for |r'''| (approach_limit_name gives their scenario keys); nothing else is checked.
/// Feasible when limits.has_approach() is false.
EnvelopeReport check_approach(const PiecewisePolynomial& position, const FlightLimits& limits,
                              const EnvelopeOptions& options = {});

/// The scenario key of an approach report's binding quantity: "limits.approach.max_acceleration"
/// or "limits.approach.max_jerk".
std::string approach_limit_name(EnvelopeQuantity q);

}  // namespace aerograsp
