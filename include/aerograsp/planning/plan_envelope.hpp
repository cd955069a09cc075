// The flight envelope (FlightLimits) of a grasp plan's parts: the closure maneuver, and a
// whole plan's peaks as plan.json reports them (issue 10).
#pragma once

#include <optional>

#include <Eigen/Dense>

#include "aerograsp/maneuvers/maneuver.hpp"
#include "aerograsp/model/envelope_check.hpp"
#include "aerograsp/model/flight_limits.hpp"
#include "aerograsp/planning/plan.hpp"
#include "aerograsp/planning/planner.hpp"

namespace aerograsp {

/// Envelope of a closure maneuver with O_B shifted by `offset` (m; fixed timing: where the
/// target really is at t_g). The gripper is at the target then, so GripperHeight stands
/// for the target's own height when options.check_gripper is set (a closure more than
/// kTargetOnGroundTolerance under the ground is refused), and is not evaluated otherwise.
/// Attitude and body rates come from the maneuver's closed forms; one smooth piece,
/// sampled and refined like a transfer.
EnvelopeReport check_closure_envelope(const GraspManeuver& maneuver, const FlightLimits& limits,
                                      const Eigen::Vector3d& offset, const EnvelopeOptions& options);

/// The peaks of a plan against its problem's limits, from exact checks (every quantity's
/// worst extremum refined) of the transfers (with the gripper height) and of the closure
/// (without it: O_G is at the target).
struct PlanEnvelope {
    EnvelopeReport report;           ///< all three parts merged
    double min_body_height = 0.0;    ///< m, min z(O_B) - ground
    double min_gripper_height = 0.0; ///< m, min z(O_G) - ground outside the closure
    std::optional<double> min_geofence_margin;  ///< m, when a geofence is set (< 0: outside)
    double max_speed = 0.0, max_tilt = 0.0, max_horizontal_acceleration = 0.0;
    double max_vertical_acceleration_up = 0.0, max_vertical_acceleration_down = 0.0;
    double max_body_rate = 0.0, max_jerk = 0.0;
    /// m/s^2 and m/s^3, |r''| and |r'''| of the transfer in over its last
    /// limits.approach_duration (set when the limits have an approach; approach_check.hpp).
    std::optional<double> approach_max_acceleration, approach_max_jerk;
};
PlanEnvelope plan_envelope(const GraspPlan& plan, const GraspProblem& problem);

}  // namespace aerograsp
