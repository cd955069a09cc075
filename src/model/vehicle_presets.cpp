#include "aerograsp/model/vehicle_presets.hpp"

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

// The documented default vehicle with the default envelope: the ground at z = 0, nothing else.
VehiclePreset default_preset() {
    return {"default", "1 kg quadrotor of the paper's size (vehicle.cpp); ground at z = 0, no other limit",
            default_vehicle(), FlightLimits{}};
}

// The registry. A new preset is one more function like default_preset() and one entry here.
const std::vector<VehiclePreset>& presets() {
    static const std::vector<VehiclePreset> table = {
        default_preset(),
    };
    return table;
}

}  // namespace

const VehiclePreset& vehicle_preset(const std::string& name) {
    for (const VehiclePreset& p : presets())
        if (p.name == name) return p;
    std::string available;
    for (const VehiclePreset& p : presets()) available += (available.empty() ? "" : ", ") + p.name;
    throw InvalidParameter("vehicle.preset", "unknown preset '" + name + "' (available: " + available + ")");
}

std::vector<std::string> vehicle_preset_names() {
    std::vector<std::string> names;
    for (const VehiclePreset& p : presets()) names.push_back(p.name);
    return names;
}

}  // namespace aerograsp
