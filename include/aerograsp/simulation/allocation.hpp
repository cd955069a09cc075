// Saturation-aware control allocation: the wrench a controller asks for, mapped to rotor
// speeds in [w_min, w_max] by giving up what matters least first, as the motor mixers of
// flight stacks do (PX4's and ArduPilot's mixers keep roll/pitch authority before
// collective thrust and yaw).
#pragma once

#include <string>

#include <Eigen/Dense>

#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// How a wrench that the rotors cannot produce is brought within [w_min, w_max].
enum class AllocationMode {
    /// Priorities: roll/pitch torque first (scaled down only when the roll/pitch torque
    /// alone needs more than the whole squared-speed range), then collective thrust
    /// (shifted, all rotors alike, as far as needed to make room for roll/pitch), then yaw
    /// torque (scaled down to whatever room is left). The result is exactly producible.
    Prioritized,
    /// Each rotor's squared speed clamped on its own (the result distorts every axis,
    /// including roll/pitch, when one rotor hits a bound). Kept for comparison.
    Clamp,
};
std::string to_string(AllocationMode mode);
/// "prioritized" or "clamp"; throws InvalidParameter(field) otherwise.
AllocationMode allocation_mode_from_string(const std::string& name, const std::string& field);

/// What the allocation produced and what it had to give up.
struct Allocation {
    Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();  ///< rad/s, in [w_min, w_max]
    Eigen::Vector4d wrench = Eigen::Vector4d::Zero();        ///< (u1, tau) the rotor speeds produce
    bool saturated = false;         ///< some rotor speed left [w_min, w_max] before allocation
    bool thrust_limited = false;    ///< the collective thrust differs from the one asked for
    bool attitude_limited = false;  ///< the roll/pitch torque was scaled down
    bool yaw_limited = false;       ///< the yaw torque was scaled down
};

/// Rotor speeds for the wrench (thrust u1 in N, torque in N m) of `v` (eq. (1)), within
/// [w_min, w_max] by the rules of `mode`. Non-finite input throws InvalidParameter.
Allocation allocate_wrench(const VehicleParams& v, double thrust, const Eigen::Vector3d& torque,
                           AllocationMode mode = AllocationMode::Prioritized);

}  // namespace aerograsp
