#include "aerograsp/model/vehicle.hpp"

#include <cmath>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

void require_positive(double value, const std::string& field) {
    require_finite(value, field);
    if (value <= 0.0) throw InvalidParameter(field, "must be > 0, got " + describe_value(value));
}

void validate_inertia(const Eigen::Matrix3d& J) {
    for (int i = 0; i < 9; ++i) require_finite(J(i), "vehicle.inertia");
    const double scale = J.cwiseAbs().maxCoeff();
    if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(scale, 1.0))
        throw InvalidParameter("vehicle.inertia", "must be symmetric");
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
    if (eig.eigenvalues().minCoeff() <= 0.0)
        throw InvalidParameter("vehicle.inertia",
                               "must be positive-definite, smallest eigenvalue " +
                                   describe_value(eig.eigenvalues().minCoeff()));
}

}  // namespace

void VehicleParams::validate() const {
    require_positive(mass, "vehicle.mass");
    validate_inertia(inertia);
    require_positive(arm_length, "vehicle.arm_length");
    require_positive(k_f, "vehicle.k_f");
    require_positive(k_m, "vehicle.k_m");
    require_positive(rotor_speed_min, "vehicle.rotor_speed_min");
    require_positive(rotor_speed_max, "vehicle.rotor_speed_max");
    require_positive(gravity, "vehicle.gravity");
    if (rotor_speed_min >= rotor_speed_max)
        throw InvalidParameter("vehicle.rotor_speed_min",
                               "must be < rotor_speed_max (" + describe_value(rotor_speed_max) + "), got " +
                                   describe_value(rotor_speed_min));
    const double weight = mass * gravity;
    const double thrust_min = 4.0 * k_f * rotor_speed_min * rotor_speed_min;
    const double thrust_max = 4.0 * k_f * rotor_speed_max * rotor_speed_max;
    if (weight > thrust_max)
        throw InvalidParameter("vehicle.mass", "cannot hover: weight " + describe_value(weight) +
                                                   " N exceeds the full thrust " + describe_value(thrust_max) + " N");
    if (weight < thrust_min)
        throw InvalidParameter("vehicle.mass", "cannot hover: weight " + describe_value(weight) +
                                                   " N is below the idle thrust " + describe_value(thrust_min) + " N");
}

double VehicleParams::thrust_to_weight() const {
    return 4.0 * k_f * rotor_speed_max * rotor_speed_max / (mass * gravity);
}

double VehicleParams::hover_rotor_speed() const { return std::sqrt(mass * gravity / (4.0 * k_f)); }

// The default preset is the example vehicle of CONVENTIONS.md: a 1 kg quadrotor with
// 0.23 m arms, the size class of the MikroKopter-type platforms flown in the paper's
// group. Inertia (0.012, 0.012, 0.022) kg m^2 is what a 1 kg "X" frame of that span has
// (four 0.1 kg motor/rotor masses at 0.23 m give 2 * 0.1 * 0.23^2 = 0.011 about x and y,
// twice that about z, plus the hub). k_f = 6e-6 N/(rad/s)^2 and k_m/k_f = 1/60 m are
// typical of 10-inch propellers; with w_max = 900 rad/s the thrust-to-weight ratio is
// 4 k_f w_max^2 / (m g) = 1.98 (the issue asks for >= 1.8), hover is at 639 rad/s,
// and the idle speed w_min = 150 rad/s keeps the rotors spinning (thrust 0.54 N).
VehicleParams default_vehicle() { return VehicleParams{}; }

Eigen::Matrix4d allocation_matrix(const VehicleParams& v) {
    const double kf = v.k_f, kfl = v.k_f * v.arm_length, km = v.k_m;
    Eigen::Matrix4d A;
    A << kf, kf, kf, kf,     //
        0.0, kfl, 0.0, -kfl,  //
        -kfl, 0.0, kfl, 0.0,  //
        km, -km, km, -km;
    return A;
}

Eigen::Vector4d wrench_from_rotor_speeds(const VehicleParams& v, const Eigen::Vector4d& w) {
    return allocation_matrix(v) * w.cwiseProduct(w.cwiseAbs());
}

RigidBodyStateDot dynamics(const VehicleParams& v, const RigidBodyState& x, double thrust,
                           const Eigen::Vector3d& torque) {
    RigidBodyStateDot d;
    d.velocity = x.velocity;
    d.acceleration = thrust / v.mass * x.attitude.col(2) - v.gravity * Eigen::Vector3d::UnitZ();
    d.attitude_rate = x.attitude * hat(x.omega);
    d.omega_dot = v.inertia.ldlt().solve(torque - x.omega.cross(v.inertia * x.omega));
    return d;
}

Eigen::Matrix3d hat(const Eigen::Vector3d& a) {
    Eigen::Matrix3d m;
    m << 0.0, -a.z(), a.y(),  //
        a.z(), 0.0, -a.x(),   //
        -a.y(), a.x(), 0.0;
    return m;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& m) {
    return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

}  // namespace aerograsp
