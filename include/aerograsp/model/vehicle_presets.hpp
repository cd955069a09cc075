// Named vehicle presets: the parameters of a vehicle and the flight envelope it is flown
// with (the envelope of its autopilot, when it has one), selected in a scenario by
// `vehicle: {preset: NAME}`.
//
// Adding a preset is one entry in the table of vehicle_presets.cpp.
#pragma once

#include <string>
#include <vector>

#include "aerograsp/model/flight_limits.hpp"
#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// A named vehicle with its flight envelope.
struct VehiclePreset {
    std::string name;         ///< the scenario's vehicle.preset
    std::string description;  ///< one line: what it is and where its numbers come from
    VehicleParams vehicle;
    FlightLimits limits;      ///< the defaults a scenario's own limits: keys override
};

/// The preset called `name`. Throws InvalidParameter ("vehicle.preset") listing the
/// available names when there is none.
const VehiclePreset& vehicle_preset(const std::string& name);

/// Names of every preset, in registration order ("default" first).
std::vector<std::string> vehicle_preset_names();

}  // namespace aerograsp
