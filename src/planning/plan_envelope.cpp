#include "aerograsp/planning/plan_envelope.hpp"

#include "aerograsp/model/approach_check.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace aerograsp {

EnvelopeReport check_closure_envelope(const GraspManeuver& m, const FlightLimits& limits,
                                      const Eigen::Vector3d& offset, const EnvelopeOptions& options) {
    const VehicleParams& v = m.vehicle();
    const bool with_rate = std::isfinite(limits.max_body_rate) || options.exact_peaks;
    const bool target_height = options.check_gripper;
    const std::vector<double> breaks{m.start_time(), m.end_time()};
    const std::function<EnvelopeValues(int, double)> values = [&](int, double t) {
        FlatState s = m.flat_state(t);
        s.position += offset;
        EnvelopeValues e = envelope_values(s, v, limits, std::nullopt, false);
        e[static_cast<int>(EnvelopeQuantity::BodyRate)] =
            with_rate ? m.body_rates(t).norm() : -std::numeric_limits<double>::infinity();
        e[static_cast<int>(EnvelopeQuantity::GripperHeight)] =
            target_height ? limits.ground - kTargetOnGroundTolerance - (m.target_position(t).z() + offset.z())
                          : -std::numeric_limits<double>::infinity();
        return e;
    };
    return check_flight_envelope(breaks, values, limits, options);
}

PlanEnvelope plan_envelope(const GraspPlan& plan, const GraspProblem& problem) {
    const FlightLimits& l = problem.limits;
    EnvelopeOptions exact;
    exact.exact_peaks = true;
    const std::optional<Eigen::Vector3d> rg = problem.gripper.offset_body();
    EnvelopeReport r = check_flight_envelope(plan.transfer_in().position_polynomial(),
                                             plan.transfer_in().yaw_polynomial(), problem.vehicle, l, rg, exact);
    r.merge(check_flight_envelope(plan.transfer_out().position_polynomial(), plan.transfer_out().yaw_polynomial(),
                                  problem.vehicle, l, rg, exact));
    EnvelopeOptions closure = exact;
    closure.check_gripper = false;
    closure.samples_per_piece = 64;
    r.merge(check_closure_envelope(plan.maneuver(), l, Eigen::Vector3d::Zero(), closure));
    PlanEnvelope out;
    out.report = r;
    const auto peak = [&](EnvelopeQuantity q) { return r.peaks[static_cast<int>(q)]; };
    out.min_body_height = l.ground_clearance - peak(EnvelopeQuantity::BodyHeight);
    out.min_gripper_height = -peak(EnvelopeQuantity::GripperHeight);
    if (l.has_geofence()) {
        double worst = -std::numeric_limits<double>::infinity();
        for (EnvelopeQuantity q : {EnvelopeQuantity::GeofenceMinX, EnvelopeQuantity::GeofenceMinY,
                                   EnvelopeQuantity::GeofenceMinZ, EnvelopeQuantity::GeofenceMaxX,
                                   EnvelopeQuantity::GeofenceMaxY, EnvelopeQuantity::GeofenceMaxZ})
            worst = std::max(worst, peak(q));
        out.min_geofence_margin = -worst;
    }
    out.max_speed = peak(EnvelopeQuantity::Speed);
    out.max_tilt = peak(EnvelopeQuantity::Tilt);
    out.max_horizontal_acceleration = peak(EnvelopeQuantity::HorizontalAcceleration);
    out.max_vertical_acceleration_up = peak(EnvelopeQuantity::VerticalAccelerationUp);
    out.max_vertical_acceleration_down = peak(EnvelopeQuantity::VerticalAccelerationDown);
    out.max_body_rate = peak(EnvelopeQuantity::BodyRate);
    out.max_jerk = peak(EnvelopeQuantity::Jerk);
    if (l.has_approach()) {
        const EnvelopeReport a = check_approach(plan.transfer_in().position_polynomial(), l, exact);
        out.approach_max_acceleration = a.peaks[static_cast<int>(EnvelopeQuantity::HorizontalAcceleration)];
        out.approach_max_jerk = a.peaks[static_cast<int>(EnvelopeQuantity::Jerk)];
    }
    return out;
}

}  // namespace aerograsp
