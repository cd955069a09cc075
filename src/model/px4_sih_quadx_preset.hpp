// The px4_sih_quadx vehicle preset (internal: registered in vehicle_presets.cpp).
#pragma once

#include "aerograsp/model/vehicle_presets.hpp"

namespace aerograsp {

/// PX4's SIH quadrotor (../shared/sitl/px4) in our model, with the envelope PX4 flies it in.
VehiclePreset px4_sih_quadx_preset();

}  // namespace aerograsp
