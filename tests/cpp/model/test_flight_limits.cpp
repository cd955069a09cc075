// FlightLimits validation, the vehicle preset registry and the problem-level envelope checks.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/flight_limits.hpp"
#include "aerograsp/model/vehicle_presets.hpp"
#include "aerograsp/planning/paper_examples.hpp"
#include "test_support.hpp"

using namespace aerograsp;

namespace {

std::string field_of(const FlightLimits& l) {
    try {
        l.validate();
    } catch (const InvalidParameter& e) {
        return e.field();
    }
    return "";
}

std::string field_of(const GraspProblem& p) {
    try {
        p.validate();
    } catch (const InvalidParameter& e) {
        return e.field();
    }
    return "";
}

}  // namespace

TEST_CASE("flight limits: default is the ground at z = 0 with clearance, every other bound off", "[limits]") {
    const FlightLimits l;
    REQUIRE_NOTHROW(l.validate());
    REQUIRE(l.ground == 0.0);
    REQUIRE(l.ground_clearance == kDefaultGroundClearance);
    REQUIRE(l.lowest_body_height() == kDefaultGroundClearance);
    REQUIRE_FALSE(l.limits_motion());
    REQUIRE_FALSE(l.has_geofence());
    REQUIRE(std::isinf(l.max_tilt));
}

TEST_CASE("flight limits: every bad value is refused naming its field", "[limits]") {
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    auto with = [](auto set) {
        FlightLimits l;
        set(l);
        return field_of(l);
    };
    REQUIRE(with([&](FlightLimits& l) { l.ground = nan; }) == "limits.ground");
    REQUIRE(with([&](FlightLimits& l) { l.ground = inf; }) == "limits.ground");
    REQUIRE(with([&](FlightLimits& l) { l.ground_clearance = -0.1; }) == "limits.ground_clearance");
    REQUIRE(with([&](FlightLimits& l) { l.max_speed = 0.0; }) == "limits.max_speed");
    REQUIRE(with([&](FlightLimits& l) { l.max_speed = nan; }) == "limits.max_speed");
    REQUIRE(with([&](FlightLimits& l) { l.max_tilt = -1.0; }) == "limits.max_tilt");
    REQUIRE(with([&](FlightLimits& l) { l.max_tilt = 4.0; }) == "limits.max_tilt");
    REQUIRE(with([&](FlightLimits& l) { l.max_horizontal_acceleration = -inf; }) ==
            "limits.max_horizontal_acceleration");
    REQUIRE(with([&](FlightLimits& l) { l.max_vertical_acceleration_up = 0.0; }) ==
            "limits.max_vertical_acceleration.up");
    REQUIRE(with([&](FlightLimits& l) { l.max_vertical_acceleration_down = nan; }) ==
            "limits.max_vertical_acceleration.down");
    REQUIRE(with([&](FlightLimits& l) { l.max_body_rate = -2.0; }) == "limits.max_body_rate");
    REQUIRE(with([&](FlightLimits& l) { l.max_jerk = 0.0; }) == "limits.max_jerk");
    REQUIRE(with([&](FlightLimits& l) { l.geofence_min = {1, 0, 0}, l.geofence_max = {0, 5, 5}; }) ==
            "limits.geofence");
    REQUIRE(with([&](FlightLimits& l) { l.geofence_min.x() = nan; }) == "limits.geofence.min");
    REQUIRE(with([&](FlightLimits& l) { l.geofence_max.y() = -inf; }) == "limits.geofence.max");
    REQUIRE(with([&](FlightLimits& l) { l.geofence_max.z() = 0.1; }) == "limits.geofence.max");  // below the clearance
    REQUIRE(with([&](FlightLimits& l) { l.max_tilt = M_PI / 4, l.geofence_max.z() = 10; }).empty());
    // The calm approach: a duration needs a bound and a bound a duration (either alone does nothing).
    REQUIRE(with([&](FlightLimits& l) { l.approach_duration = -1.0, l.approach_max_jerk = 2.0; }) ==
            "limits.approach.duration");
    REQUIRE(with([&](FlightLimits& l) { l.approach_duration = nan, l.approach_max_jerk = 2.0; }) ==
            "limits.approach.duration");
    REQUIRE(with([&](FlightLimits& l) { l.approach_duration = 1.0; }) == "limits.approach.duration");
    REQUIRE(with([&](FlightLimits& l) { l.approach_max_acceleration = 0.5; }) == "limits.approach.duration");
    REQUIRE(with([&](FlightLimits& l) { l.approach_duration = 1.0, l.approach_max_acceleration = 0.0; }) ==
            "limits.approach.max_acceleration");
    REQUIRE(with([&](FlightLimits& l) { l.approach_duration = 1.0, l.approach_max_jerk = nan; }) ==
            "limits.approach.max_jerk");
    REQUIRE(with([&](FlightLimits& l) { l.approach_duration = 1.0, l.approach_max_acceleration = 0.5; }).empty());
}

TEST_CASE("vehicle presets: the default preset is the default vehicle, unknown names list the available", "[limits]") {
    const std::vector<std::string> names = vehicle_preset_names();
    REQUIRE(!names.empty());
    REQUIRE(names.front() == "default");
    const VehiclePreset& d = vehicle_preset("default");
    REQUIRE(d.vehicle.mass == default_vehicle().mass);
    REQUIRE(d.vehicle.rotor_speed_max == default_vehicle().rotor_speed_max);
    REQUIRE(d.limits.ground == 0.0);
    for (const std::string& name : names) {
        REQUIRE(vehicle_preset(name).name == name);
        REQUIRE_NOTHROW(vehicle_preset(name).vehicle.validate());
        REQUIRE_NOTHROW(vehicle_preset(name).limits.validate());
    }
    try {
        vehicle_preset("no_such_vehicle");
        FAIL("an unknown preset was accepted");
    } catch (const InvalidParameter& e) {
        REQUIRE(e.field() == "vehicle.preset");
        REQUIRE(std::string(e.what()).find("default") != std::string::npos);
    }
}

TEST_CASE("grasp problem: start, goal and target outside the envelope are bad input", "[limits]") {
    GraspProblem p = paper_example_a();
    REQUIRE(field_of(p).empty());
    GraspProblem low = p;
    low.start.position.z() = 0.1;  // under the default clearance of 0.2 m
    REQUIRE(field_of(low) == "start.position");
    GraspProblem fenced = p;
    fenced.limits.geofence_max = {10, 3, 10};  // the goal is at y = -4, the start at y = 4
    REQUIRE(field_of(fenced) == "start.position");
    GraspProblem sinking = p;
    sinking.target.velocity = {0, 0, -20};  // the third case: 10 m under ground after T_g^min
    REQUIRE(field_of(sinking) == "target.position");
    GraspProblem bad_limits = p;
    bad_limits.limits.max_tilt = 0.0;
    REQUIRE(field_of(bad_limits) == "limits.max_tilt");
    GraspProblem lower_ground = p;
    lower_ground.limits.ground = -5.0;
    lower_ground.start.position.z() = 0.1;
    REQUIRE(field_of(lower_ground).empty());
}
