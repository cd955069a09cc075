#include "aerograsp/simulation/simulator.hpp"

#include <array>
#include <cmath>

#include <boost/numeric/odeint.hpp>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

// r (3), v (3), R column-major (9), omega (3), rotor speeds (4).
using OdeState = std::array<double, 22>;

template <class Derived>
void put(OdeState& x, int offset, const Eigen::MatrixBase<Derived>& value) {
    for (Eigen::Index i = 0; i < value.size(); ++i) x[offset + i] = value(i);
}

void pack(const RigidBodyState& s, const Eigen::Vector4d& w, OdeState& x) {
    put(x, 0, s.position);
    put(x, 3, s.velocity);
    put(x, 6, s.attitude.reshaped());
    put(x, 15, s.omega);
    put(x, 18, w);
}

// The nearest rotation matrix (polar decomposition): RK4 drifts off SO(3) by O(dt^5)
// per step, which would otherwise accumulate over a long flight.
Eigen::Matrix3d orthonormalize(const Eigen::Matrix3d& m) {
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    return svd.matrixU() * svd.matrixV().transpose();
}

void require_nonnegative(double value, const std::string& field) {
    require_finite(value, field);
    if (value < 0.0) throw InvalidParameter(field, "must be >= 0");
}

}  // namespace

void SimulatorOptions::validate() const {
    require_nonnegative(motor_time_constant, "simulation.motor_time_constant");
    require_finite(mass_scale, "simulation.mass_scale");
    require_finite(inertia_scale, "simulation.inertia_scale");
    if (!(mass_scale > 0.0)) throw InvalidParameter("simulation.mass_scale", "must be > 0");
    if (!(inertia_scale > 0.0)) throw InvalidParameter("simulation.inertia_scale", "must be > 0");
    require_finite(gust.start, "simulation.gust.start");
    require_nonnegative(gust.duration, "simulation.gust.duration");
    for (int i = 0; i < 3; ++i) require_finite(gust.force[i], "simulation.gust.force");
    for (int i = 0; i < 3; ++i) require_nonnegative(drag[i], "simulation.drag");
}

QuadrotorSimulator::QuadrotorSimulator(const VehicleParams& vehicle, const SimulatorOptions& options,
                                       const RigidBodyState& initial, const Eigen::Vector4d& initial_rotor_speeds,
                                       double start_time)
    : true_vehicle_(vehicle), options_(options), state_(initial), time_(start_time) {
    vehicle.validate();
    options.validate();
    require_finite(start_time, "simulation.start_time");
    true_vehicle_.mass *= options.mass_scale;
    true_vehicle_.inertia *= options.inertia_scale;
    rotor_speeds_ = initial_rotor_speeds.cwiseMax(vehicle.rotor_speed_min).cwiseMin(vehicle.rotor_speed_max);
}

void QuadrotorSimulator::add_payload(double mass) {
    require_finite(mass, "payload_mass");
    if (!(true_vehicle_.mass + mass > 0.0)) throw InvalidParameter("payload_mass", "would make the mass <= 0");
    true_vehicle_.mass += mass;
}

void QuadrotorSimulator::step(const Eigen::Vector4d& rotor_speed_command, double dt) {
    require_finite(dt, "dt");
    if (!(dt > 0.0)) throw InvalidParameter("dt", "must be > 0");
    for (int i = 0; i < 4; ++i) require_finite(rotor_speed_command[i], "rotor_speed_command");
    const VehicleParams& v = true_vehicle_;
    const Eigen::Vector4d command = rotor_speed_command.cwiseMax(v.rotor_speed_min).cwiseMin(v.rotor_speed_max);
    const double tau = options_.motor_time_constant;
    const WindGust& gust = options_.gust;
    const Eigen::Vector3d& drag = options_.drag;
    const bool has_drag = !drag.isZero(0.0);

    auto rhs = [&](const OdeState& x, OdeState& dx, double t) {
        Eigen::Map<const Eigen::Vector4d> w(&x[18]);
        const Eigen::Vector4d rotors = tau > 0.0 ? Eigen::Vector4d(w) : command;
        const Eigen::Vector4d u = wrench_from_rotor_speeds(v, rotors);
        RigidBodyState s;
        s.position = Eigen::Map<const Eigen::Vector3d>(&x[0]);
        s.velocity = Eigen::Map<const Eigen::Vector3d>(&x[3]);
        s.attitude = Eigen::Map<const Eigen::Matrix3d>(&x[6]);
        s.omega = Eigen::Map<const Eigen::Vector3d>(&x[15]);
        const RigidBodyStateDot d = dynamics(v, s, u[0], u.tail<3>());
        Eigen::Vector3d acceleration = d.acceleration;
        if (has_drag) acceleration -= s.attitude * drag.asDiagonal() * (s.attitude.transpose() * s.velocity);
        if (gust.duration > 0.0 && t >= gust.start && t < gust.start + gust.duration)
            acceleration += gust.force / v.mass;
        put(dx, 0, d.velocity);
        put(dx, 3, acceleration);
        put(dx, 6, d.attitude_rate.reshaped());
        put(dx, 15, d.omega_dot);
        put(dx, 18, tau > 0.0 ? Eigen::Vector4d((command - w) / tau) : Eigen::Vector4d::Zero());
    };
    OdeState x;
    pack(state_, tau > 0.0 ? rotor_speeds_ : command, x);
    boost::numeric::odeint::runge_kutta4<OdeState> rk4;
    rk4.do_step(rhs, x, time_, dt);
    state_.position = Eigen::Map<const Eigen::Vector3d>(&x[0]);
    state_.velocity = Eigen::Map<const Eigen::Vector3d>(&x[3]);
    state_.attitude = orthonormalize(Eigen::Map<const Eigen::Matrix3d>(&x[6]));
    state_.omega = Eigen::Map<const Eigen::Vector3d>(&x[15]);
    rotor_speeds_ = tau > 0.0 ? Eigen::Vector4d(Eigen::Map<const Eigen::Vector4d>(&x[18])) : command;
    time_ += dt;
}

}  // namespace aerograsp
