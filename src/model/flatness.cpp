#include "aerograsp/model/flatness.hpp"

#include <cmath>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

// Below these the map is singular; the thresholds are far from any flyable state
// (1e-6 m/s^2 of specific thrust, x_B within 1e-6 rad of the yaw reference).
constexpr double kMinSpecificThrust = 1e-6;  // m/s^2
constexpr double kMinNormOfXb = 1e-6;

// A unit vector u = n/|n| and its first two time derivatives, from n, n', n''.
// With s = |n|: u' = (n' - u s')/s and u'' = (n'' - 2 u' s' - u s'')/s,
// where s' = u.n' and s'' = u'.n' + u.n''.
struct UnitVectorJet {
    Eigen::Vector3d u, du, ddu;
    double norm, dnorm;
};

inline UnitVectorJet normalize_jet(const Eigen::Vector3d& n, double norm, const Eigen::Vector3d& dn,
                                   const Eigen::Vector3d& ddn) {
    UnitVectorJet j;
    const double inverse = 1.0 / norm;  // one division: this runs in every feasibility check
    j.norm = norm;
    j.u = n * inverse;
    j.dnorm = j.u.dot(dn);
    j.du = (dn - j.u * j.dnorm) * inverse;
    const double ddnorm = j.du.dot(dn) + j.u.dot(ddn);
    j.ddu = (ddn - 2.0 * j.dnorm * j.du - ddnorm * j.u) * inverse;
    return j;
}

struct AttitudeJet {
    Eigen::Matrix3d R;  // only when asked for (attitude_jet<true>)
    Eigen::Vector3d omega, omega_dot;
    double specific_thrust, specific_thrust_rate;  // |a + g e3| and its rate
};

// p x u for a horizontal p = (p0, p1, 0): y_C and its derivatives are horizontal, and
// skipping their zero component saves a third of each product on the hot path.
inline Eigen::Vector3d horizontal_cross(double p0, double p1, const Eigen::Vector3d& u) {
    return {p1 * u.z(), -p0 * u.z(), p0 * u.y() - p1 * u.x()};
}

// The body frame and its derivatives from the flat outputs. z_B follows the specific
// thrust a + g e3 (eq. 2); x_B = y_C x z_B / |y_C x z_B| with y_C = (-sin psi, cos psi, 0)
// as in CONVENTIONS.md; y_B = z_B x x_B. The body rates are the entries of
// [omega]x = R^T R': omega = (-y.z', x.z', y.x'), and their derivatives follow by the
// product rule, omega' = (-y'.z' - y.z'', x'.z' + x.z'', y'.x' + y.x''): a few dot
// products instead of 3x3 products (this is the hot path of every feasibility check).
template <bool WithAttitude>
AttitudeJet attitude_jet(const FlatState& s, double gravity) {
    const Eigen::Vector3d thrust = s.acceleration + gravity * Eigen::Vector3d::UnitZ();
    const double thrust_norm = thrust.norm();
    if (!(thrust_norm > kMinSpecificThrust))
        throw SingularConfiguration("flatness: the thrust vanishes (acceleration is free fall, a = -g e3)");
    const UnitVectorJet z = normalize_jet(thrust, thrust_norm, s.jerk, s.snap);

    // y_C = (-sin psi, cos psi, 0), y_C' = -psi' x_C, y_C'' = -psi'' x_C - psi'^2 y_C.
    const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
    const double r = s.yaw_rate, r2 = r * r, ra = s.yaw_acc;
    const double y0 = -sn, y1 = c;
    const double dy0 = -r * c, dy1 = -r * sn;
    const double ddy0 = -ra * c - r2 * y0, ddy1 = -ra * sn - r2 * y1;

    const Eigen::Vector3d n = horizontal_cross(y0, y1, z.u);
    const double n_norm = n.norm();
    if (!(n_norm > kMinNormOfXb))
        throw SingularConfiguration("flatness: the thrust direction is parallel to the yaw reference y_C");
    const Eigen::Vector3d dn = horizontal_cross(dy0, dy1, z.u) + horizontal_cross(y0, y1, z.du);
    const Eigen::Vector3d ddn = horizontal_cross(ddy0, ddy1, z.u) + horizontal_cross(2.0 * dy0, 2.0 * dy1, z.du) +
                                horizontal_cross(y0, y1, z.ddu);
    const UnitVectorJet x = normalize_jet(n, n_norm, dn, ddn);

    const Eigen::Vector3d y = z.u.cross(x.u);
    const Eigen::Vector3d dy = z.du.cross(x.u) + z.u.cross(x.du);

    AttitudeJet a;
    if constexpr (WithAttitude) {
        a.R.col(0) = x.u;
        a.R.col(1) = y;
        a.R.col(2) = z.u;
    }
    a.omega = {-y.dot(z.du), x.u.dot(z.du), y.dot(x.du)};
    a.omega_dot = {-dy.dot(z.du) - y.dot(z.ddu), x.du.dot(z.du) + x.u.dot(z.ddu), dy.dot(x.du) + y.dot(x.ddu)};
    a.specific_thrust = z.norm;
    a.specific_thrust_rate = z.dnorm;
    return a;
}

Eigen::Vector3d euler_torque(const VehicleParams& v, const Eigen::Vector3d& w, const Eigen::Vector3d& dw) {
    return v.inertia * dw + w.cross(v.inertia * w);  // eq. (3)
}

}  // namespace

FullState flat_to_full_state(const FlatState& sigma, const VehicleParams& v) {
    const AttitudeJet a = attitude_jet<true>(sigma, v.gravity);
    FullState x;
    x.position = sigma.position;
    x.velocity = sigma.velocity;
    x.acceleration = sigma.acceleration;
    x.attitude = a.R;
    x.omega = a.omega;
    x.omega_dot = a.omega_dot;
    x.thrust = v.mass * a.specific_thrust;
    x.thrust_rate = v.mass * a.specific_thrust_rate;
    x.torque = euler_torque(v, a.omega, a.omega_dot);
    x.rotor_speeds = rotor_speeds_from_wrench(v, x.thrust, x.torque);
    return x;
}

Eigen::Vector4d flat_to_rotor_speeds(const FlatState& sigma, const VehicleParams& v) {
    const AttitudeJet a = attitude_jet<false>(sigma, v.gravity);
    return rotor_speeds_from_wrench(v, v.mass * a.specific_thrust, euler_torque(v, a.omega, a.omega_dot));
}

Eigen::Vector3d yaw_derivatives(const Eigen::Matrix3d& R, const Eigen::Vector3d& omega,
                                const Eigen::Vector3d& omega_dot) {
    // psi = atan2(b, a) with a = R00, b = R10; R' = R [w]x, R'' = R ([w]x^2 + [w']x).
    const Eigen::Matrix3d W = hat(omega);
    const Eigen::Matrix3d dR = R * W;
    const Eigen::Matrix3d ddR = R * (W * W + hat(omega_dot));
    const double a = R(0, 0), b = R(1, 0);
    const double da = dR(0, 0), db = dR(1, 0), dda = ddR(0, 0), ddb = ddR(1, 0);
    const double r2 = a * a + b * b;
    if (!(r2 > kMinNormOfXb * kMinNormOfXb))
        throw SingularConfiguration("yaw: x_B is vertical, the Z-Y-X yaw is undefined");
    const double yaw_rate = (a * db - b * da) / r2;
    const double yaw_acc = (a * ddb - b * dda) / r2 - 2.0 * yaw_rate * (a * da + b * db) / r2;
    return {std::atan2(b, a), yaw_rate, yaw_acc};
}

FlatState flat_state_from_boundary(const BoundaryState& x, const VehicleParams& v) {
    for (int i = 0; i < 3; ++i) {
        require_finite(x.position[i], "position");
        require_finite(x.velocity[i], "velocity");
        require_finite(x.omega[i], "omega");
    }
    for (int i = 0; i < 9; ++i) require_finite(x.attitude(i), "attitude");
    require_finite(x.thrust, "thrust");
    require_finite(x.thrust_rate, "thrust_rate");
    const Eigen::Matrix3d& R = x.attitude;
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0.0)
        throw InvalidParameter("attitude", "must be a rotation matrix (orthonormal, det = +1)");
    if (!(x.thrust > 0.0)) throw SingularConfiguration("boundary: thrust must be > 0 to define the flat state");
    const Eigen::Vector3d z = R.col(2);
    if (!(z.z() > 0.0))
        throw SingularConfiguration("boundary: z_B points downwards; the yaw convention cannot represent it");

    FlatState s;
    s.position = x.position;
    s.velocity = x.velocity;
    s.acceleration = x.thrust / v.mass * z - v.gravity * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d dz = R * x.omega.cross(Eigen::Vector3d::UnitZ());  // z_B' = R ([w]x e3)
    s.jerk = (x.thrust_rate * z + x.thrust * dz) / v.mass;
    const Eigen::Vector3d yaw = yaw_derivatives(R, x.omega, Eigen::Vector3d::Zero());
    s.yaw = yaw[0];
    s.yaw_rate = yaw[1];
    return s;
}

BoundaryState boundary_from_full_state(const FullState& x) {
    BoundaryState b;
    b.position = x.position;
    b.velocity = x.velocity;
    b.attitude = x.attitude;
    b.omega = x.omega;
    b.thrust = x.thrust;
    b.thrust_rate = x.thrust_rate;
    return b;
}

Eigen::Matrix3d attitude_from_thrust_direction_and_yaw(const Eigen::Vector3d& z_body, double yaw) {
    if (!(z_body.norm() > 0.0)) throw SingularConfiguration("attitude: the thrust direction is zero");
    const Eigen::Vector3d z = z_body.normalized();
    const Eigen::Vector3d y_c(-std::sin(yaw), std::cos(yaw), 0.0);
    const Eigen::Vector3d n = y_c.cross(z);
    if (!(n.norm() > kMinNormOfXb))
        throw SingularConfiguration("attitude: the thrust direction is parallel to the yaw reference y_C");
    Eigen::Matrix3d R;
    R.col(0) = n.normalized();
    R.col(1) = z.cross(R.col(0));
    R.col(2) = z;
    return R;
}

}  // namespace aerograsp
