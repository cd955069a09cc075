#include "aerograsp/simulation/allocation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

// The largest k in [0, 1] with lo <= base + k * delta <= hi on every rotor (base inside).
double largest_fitting_scale(const Eigen::Vector4d& base, const Eigen::Vector4d& delta, double lo, double hi) {
    double k = 1.0;
    for (int i = 0; i < 4; ++i) {
        if (delta[i] > 0.0) k = std::min(k, (hi - base[i]) / delta[i]);
        if (delta[i] < 0.0) k = std::min(k, (lo - base[i]) / delta[i]);
    }
    return std::max(0.0, k);
}

// The per-rotor thrust share a (squared speed, every rotor alike) nearest to `wanted` that
// keeps lo <= a + spread <= hi: the collective thrust moved as little as roll/pitch needs.
double fitting_collective(double wanted, const Eigen::Vector4d& spread, double lo, double hi) {
    const double low = lo - spread.minCoeff(), high = hi - spread.maxCoeff();
    if (low > high) return 0.5 * (low + high);  // cannot happen after the roll/pitch scaling
    return std::clamp(wanted, low, high);
}

Allocation prioritized(const VehicleParams& v, double thrust, const Eigen::Vector3d& torque, double lo, double hi) {
    Allocation out;
    // The contributions of eq. (1)'s inverse, axis by axis (squared_rotor_speeds is linear).
    const double collective = thrust / (4.0 * v.k_f);
    Eigen::Vector4d roll_pitch = squared_rotor_speeds(v, 0.0, Eigen::Vector3d(torque.x(), torque.y(), 0.0));
    const Eigen::Vector4d yaw = squared_rotor_speeds(v, 0.0, Eigen::Vector3d(0.0, 0.0, torque.z()));

    const double spread = roll_pitch.maxCoeff() - roll_pitch.minCoeff();
    if (spread > hi - lo) {  // even with the thrust centred, roll/pitch alone does not fit
        roll_pitch *= (hi - lo) / spread;
        out.attitude_limited = true;
    }
    const double share = fitting_collective(collective, roll_pitch, lo, hi);
    out.thrust_limited = std::abs(share - collective) > 1e-12 * std::max(1.0, std::abs(collective));
    const Eigen::Vector4d base = Eigen::Vector4d::Constant(share) + roll_pitch;
    const double k = largest_fitting_scale(base, yaw, lo, hi);
    out.yaw_limited = k < 1.0;
    // The final clamp only removes rounding (base + k yaw is inside by construction).
    const Eigen::Vector4d squared = (base + k * yaw).cwiseMax(lo).cwiseMin(hi);
    out.rotor_speeds = squared.cwiseSqrt();
    return out;
}

}  // namespace

std::string to_string(AllocationMode mode) {
    return mode == AllocationMode::Prioritized ? "prioritized" : "clamp";
}

AllocationMode allocation_mode_from_string(const std::string& name, const std::string& field) {
    if (name == "prioritized") return AllocationMode::Prioritized;
    if (name == "clamp") return AllocationMode::Clamp;
    throw InvalidParameter(field, "must be 'prioritized' or 'clamp', got '" + name + "'");
}

Allocation allocate_wrench(const VehicleParams& v, double thrust, const Eigen::Vector3d& torque, AllocationMode mode) {
    require_finite(thrust, "thrust");
    for (int i = 0; i < 3; ++i) require_finite(torque[i], "torque");
    const double lo = v.rotor_speed_min * v.rotor_speed_min, hi = v.rotor_speed_max * v.rotor_speed_max;
    const Eigen::Vector4d squared = squared_rotor_speeds(v, thrust, torque);
    const bool outside = squared.minCoeff() < lo || squared.maxCoeff() > hi;
    Allocation out;
    if (!outside) {
        out.rotor_speeds = squared.cwiseSqrt();
    } else if (mode == AllocationMode::Prioritized) {
        out = prioritized(v, thrust, torque, lo, hi);
    } else {
        out.rotor_speeds = squared.cwiseMax(lo).cwiseMin(hi).cwiseSqrt();
        out.thrust_limited = out.attitude_limited = out.yaw_limited = true;  // every axis may be distorted
    }
    out.saturated = outside;
    out.wrench = wrench_from_rotor_speeds(v, out.rotor_speeds);
    return out;
}

}  // namespace aerograsp
