#include "aerograsp/model/flight_limits.hpp"

#include <cmath>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

// A bound is > 0 or +inf (off); NaN, 0, negative and -inf are refused.
void require_bound(double value, const std::string& field) {
    if (std::isnan(value) || !(value > 0.0))
        throw InvalidParameter(field, "must be > 0 (or infinity: off), got " + describe_value(value));
}

}  // namespace

void FlightLimits::validate() const {
    require_finite(ground, "limits.ground");
    require_finite(ground_clearance, "limits.ground_clearance");
    if (ground_clearance < 0.0)
        throw InvalidParameter("limits.ground_clearance", "must be >= 0 m, got " + describe_value(ground_clearance));
    static const char* const kAxes[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
        const std::string axis = kAxes[i];
        if (std::isnan(geofence_min(i)) || geofence_min(i) == kOff)
            throw InvalidParameter("limits.geofence.min", axis + " must be a number or -infinity, got " +
                                                              describe_value(geofence_min(i)));
        if (std::isnan(geofence_max(i)) || geofence_max(i) == -kOff)
            throw InvalidParameter("limits.geofence.max", axis + " must be a number or infinity, got " +
                                                              describe_value(geofence_max(i)));
        if (!(geofence_min(i) < geofence_max(i)))
            throw InvalidParameter("limits.geofence", "min must be < max on " + axis + ", got " +
                                                          describe_value(geofence_min(i)) + " >= " +
                                                          describe_value(geofence_max(i)));
    }
    if (!(lowest_body_height() < geofence_max(2)))
        throw InvalidParameter("limits.geofence.max",
                               "z must be above ground + ground_clearance = " + describe_value(lowest_body_height()) +
                                   " m, got " + describe_value(geofence_max(2)));
    require_bound(max_speed, "limits.max_speed");
    require_bound(max_tilt, "limits.max_tilt");
    if (max_tilt != kOff && max_tilt > M_PI)
        throw InvalidParameter("limits.max_tilt", "must be <= pi rad (or infinity: off), got " + describe_value(max_tilt));
    require_bound(max_horizontal_acceleration, "limits.max_horizontal_acceleration");
    require_bound(max_vertical_acceleration_up, "limits.max_vertical_acceleration.up");
    require_bound(max_vertical_acceleration_down, "limits.max_vertical_acceleration.down");
    require_bound(max_body_rate, "limits.max_body_rate");
    require_bound(max_jerk, "limits.max_jerk");
    require_finite(approach_duration, "limits.approach.duration");
    if (approach_duration < 0.0)
        throw InvalidParameter("limits.approach.duration", "must be >= 0 s, got " + describe_value(approach_duration));
    require_bound(approach_max_acceleration, "limits.approach.max_acceleration");
    require_bound(approach_max_jerk, "limits.approach.max_jerk");
    // A duration without a bound, or a bound without a duration, would do nothing: refused.
    const bool bounded = approach_max_acceleration < kOff || approach_max_jerk < kOff;
    if (approach_duration > 0.0 && !bounded)
        throw InvalidParameter("limits.approach.duration",
                               "needs max_acceleration or max_jerk, got a duration of " + describe_value(approach_duration) +
                                   " s without a bound");
    if (approach_duration == 0.0 && bounded)
        throw InvalidParameter("limits.approach.duration", "must be > 0 s with max_acceleration or max_jerk, got 0");
}

bool FlightLimits::limits_motion() const {
    return max_speed < kOff || max_tilt < kOff || max_horizontal_acceleration < kOff ||
           max_vertical_acceleration_up < kOff || max_vertical_acceleration_down < kOff || max_body_rate < kOff ||
           max_jerk < kOff || has_approach();
}

bool FlightLimits::has_approach() const {
    return approach_duration > 0.0 && (approach_max_acceleration < kOff || approach_max_jerk < kOff);
}

bool FlightLimits::has_geofence() const {
    return (geofence_min.array() > -kOff).any() || (geofence_max.array() < kOff).any();
}

}  // namespace aerograsp
