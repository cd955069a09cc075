#include "aerograsp/model/vehicle_presets.hpp"

#include "aerograsp/errors.hpp"
#include "px4_sih_quadx_preset.hpp"

namespace aerograsp {
namespace {

// The documented default vehicle with the default envelope: the ground at z = 0, nothing else.
VehiclePreset default_preset() {
    return {"default", "1 kg quadrotor of the paper's size (vehicle.cpp); ground at z = 0, no other limit",
            default_vehicle(), FlightLimits{}};
}

// ArduPilot's SITL quadrotor (ArduCopter's built-in physics, `--model quad`; SIM_Frame.cpp /
// SIM_Motor.cpp at ArduPilot 90700977c553), in the paper's model (docs/flying-ardupilot.md):
// - mass 3.0 kg; motors at diagonal_size = 0.35 m from the centre on the body axes ("+" frame,
//   SIM_Frame's quad_plus_motors: our rotor order, CONVENTIONS.md), so l = 0.35 m;
// - inertia as SIM_Frame estimates it without a frame file: half the mass on a ring of radius
//   diagonal/2, Jxx = Jyy = m/4 (d/2)^2, Jzz = m/2 (d/2)^2;
// - thrust: the SITL's motor thrust is 0.5 rho A (v_out^2 - v_in^2) with v_out^2 proportional
//   to (1 - e) c + e c^2 (MOT_THST_EXPO e = 0.65, c the command between MOT_SPIN_MIN and
//   MOT_SPIN_MAX), which ArduCopter linearises: thrust = fraction x full thrust. A rotor "speed"
//   w proportional to v_out makes that k_f w^2 with w_max = 1000 rad/s at c = 1. Full thrust
//   4 k_f w_max^2 = 76.14 N = m g / 0.3864, the hover thrust fraction measured in flight
//   (tools/sitl/identify_arducopter_sitl.py: hover PWM 1588; full-throttle specific force 25.41 m/s^2);
// - w_min = 316 rad/s: 10 % of full thrust per rotor, room below the plan for feedback;
// - k_m: the SITL's yaw torque 0.05 d c T per rotor, linearised at the hover command c = 0.5475:
//   k_m = 0.0175 x 0.5475 k_f.
// The envelope is what the autopilot, configured by `aerograsp fly --configure-autopilot`,
// flies accurately (measured in docs/flying-ardupilot.md): 35 deg of tilt (ANGLE_MAX 4500 with
// fly's 10 deg feedback margin), 8 m/s^2 horizontally, 10 m/s^3 of jerk, 1.0 rad/s body rate,
// 10 m/s. Jerk and body rate were 25 m/s^3 and 2.5 rad/s: at 10 and 1.0 the autopilot's attitude
// loop keeps up, and the gripper's velocity error over the closure falls from 0.22-0.41 m/s to
// 0.06-0.08 m/s (by the estimate; paper (a) and (b), 2 flights each) for 1.2-1.8 s more plan.
// The drag the SITL adds is fed forward by fly (flight/drag.py), not planned.
VehiclePreset arducopter_sitl_preset() {
    VehicleParams v;
    v.mass = 3.0;
    const double r = 0.35 / 2.0;
    v.inertia = Eigen::Vector3d(v.mass / 4.0 * r * r, v.mass / 4.0 * r * r, v.mass / 2.0 * r * r).asDiagonal();
    v.arm_length = 0.35;
    v.rotor_speed_max = 1000.0;
    v.k_f = 76.14 / 4.0 / (v.rotor_speed_max * v.rotor_speed_max);
    v.k_m = 0.0175 * 0.5475 * v.k_f;
    v.rotor_speed_min = 316.0;
    v.gravity = 9.80665;
    FlightLimits limits;
    limits.max_tilt = 35.0 * 3.14159265358979323846 / 180.0;
    limits.max_horizontal_acceleration = 8.0;
    limits.max_jerk = 10.0;
    limits.max_body_rate = 1.0;
    limits.max_speed = 10.0;
    return {"arducopter_sitl",
            "ArduPilot's SITL quad (3 kg, l = 0.35 m, 76 N full thrust) with the envelope a configured "
            "ArduCopter flies it in (35 deg tilt, 8 m/s^2, 10 m/s^3, 1.0 rad/s)",
            v, limits};
}

// The registry. A new preset is one more function like default_preset() and one entry here.
const std::vector<VehiclePreset>& presets() {
    static const std::vector<VehiclePreset> table = {
        default_preset(),
        arducopter_sitl_preset(),
        px4_sih_quadx_preset(),  // px4_sih_quadx_preset.cpp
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
