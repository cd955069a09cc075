// Internal to the model layer and the transfer searches (not installed): the body frame and
// its first two derivatives from the flat outputs (Sec. IV-A), written once for any scalar
// type. flatness.cpp instantiates it with double (the map of every feasibility check); the
// gradient shape search instantiates it with a forward-mode derivative type, so that the
// derivatives of the thrust and torques with respect to its variables come from the same
// formulas as the values (no finite differences, no second copy of the map).
//
// The scalar type S needs +, -, *, / with S and double, comparisons of its value through
// scalar_value(), and sqrt, sin, cos found by argument-dependent lookup (std:: for double).
#pragma once

#include <cmath>

#include <Eigen/Dense>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/vehicle.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"

namespace aerograsp::detail {

// Below these the map is singular; the thresholds are far from any flyable state
// (1e-6 m/s^2 of specific thrust, x_B within 1e-6 rad of the yaw reference).
constexpr double kMinSpecificThrust = 1e-6;  // m/s^2
constexpr double kMinNormOfXb = 1e-6;

inline double scalar_value(double x) { return x; }

template <typename S>
using Vector3 = Eigen::Matrix<S, 3, 1>;

// Dot and cross products and squared norms written out in one order, (x + y) + z, for every scalar
// type: Eigen's reductions of a double Vector3d and of a vector of another scalar type
// associate differently, and the two-lane map must give each lane the scalar map's bits.
template <typename S>
inline S dot3(const Vector3<S>& a, const Vector3<S>& b) {
    return a.x() * b.x() + a.y() * b.y() + a.z() * b.z();
}

template <typename S>
inline Vector3<S> cross3(const Vector3<S>& a, const Vector3<S>& b) {
    return {a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x()};
}

/// The flat outputs' derivatives the attitude depends on (position and velocity do not).
template <typename S>
struct FlatJet {
    Vector3<S> acceleration, jerk, snap;  // m/s^2, m/s^3, m/s^4
    S yaw, yaw_rate, yaw_acc;             // rad, rad/s, rad/s^2
};

/// The attitude (only with WithAttitude), body rates, their derivative and the specific
/// thrust |a + g e3| with its rate.
template <typename S>
struct AttitudeJet {
    Eigen::Matrix<S, 3, 3> R;
    Vector3<S> omega, omega_dot;
    S specific_thrust, specific_thrust_rate;
};

// A unit vector u = n/|n| and its first two time derivatives, from n, n', n''.
// With s = |n|: u' = (n' - u s')/s and u'' = (n'' - 2 u' s' - u s'')/s,
// where s' = u.n' and s'' = u'.n' + u.n''.
template <typename S>
struct UnitVectorJet {
    Vector3<S> u, du, ddu;
    S norm, dnorm;
};

template <typename S>
inline UnitVectorJet<S> normalize_jet(const Vector3<S>& n, const S& norm, const Vector3<S>& dn,
                                      const Vector3<S>& ddn) {
    UnitVectorJet<S> j;
    const S inverse = 1.0 / norm;  // one division: this runs in every feasibility check
    j.norm = norm;
    j.u = n * inverse;
    j.dnorm = dot3<S>(j.u, dn);
    j.du = (dn - j.u * j.dnorm) * inverse;
    const S ddnorm = dot3<S>(j.du, dn) + dot3<S>(j.u, ddn);
    j.ddu = (ddn - 2.0 * j.dnorm * j.du - ddnorm * j.u) * inverse;
    return j;
}

// p x u for a horizontal p = (p0, p1, 0): y_C and its derivatives are horizontal, and
// skipping their zero component saves a third of each product on the hot path.
template <typename S>
inline Vector3<S> horizontal_cross(const S& p0, const S& p1, const Vector3<S>& u) {
    return {p1 * u.z(), -p0 * u.z(), p0 * u.y() - p1 * u.x()};
}

// The body frame and its derivatives from the flat outputs. z_B follows the specific
// thrust a + g e3 (eq. 2); x_B = y_C x z_B / |y_C x z_B| with y_C = (-sin psi, cos psi, 0)
// as in CONVENTIONS.md; y_B = z_B x x_B. The body rates are the entries of
// [omega]x = R^T R': omega = (-y.z', x.z', y.x'), and their derivatives follow by the
// product rule, omega' = (-y'.z' - y.z'', x'.z' + x.z'', y'.x' + y.x''): a few dot
// products instead of 3x3 products (this is the hot path of every feasibility check).
// Throws SingularConfiguration where the map is not defined (flatness.hpp).
template <typename S, bool WithAttitude>
AttitudeJet<S> attitude_jet(const FlatJet<S>& s, double gravity) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const Vector3<S> thrust = s.acceleration + gravity * Vector3<S>::UnitZ();
    const S thrust_norm = sqrt(dot3<S>(thrust, thrust));
    if (!(scalar_value(thrust_norm) > kMinSpecificThrust))
        throw SingularConfiguration("flatness: the thrust vanishes (acceleration is free fall, a = -g e3)");
    const UnitVectorJet<S> z = normalize_jet<S>(thrust, thrust_norm, s.jerk, s.snap);

    // y_C = (-sin psi, cos psi, 0), y_C' = -psi' x_C, y_C'' = -psi'' x_C - psi'^2 y_C.
    const S c = cos(s.yaw), sn = sin(s.yaw);
    const S r = s.yaw_rate, r2 = r * r, ra = s.yaw_acc;
    const S y0 = -sn, y1 = c;
    const S dy0 = -r * c, dy1 = -r * sn;
    const S ddy0 = -ra * c - r2 * y0, ddy1 = -ra * sn - r2 * y1;

    const Vector3<S> n = horizontal_cross<S>(y0, y1, z.u);
    const S n_norm = sqrt(dot3<S>(n, n));
    if (!(scalar_value(n_norm) > kMinNormOfXb))
        throw SingularConfiguration("flatness: the thrust direction is parallel to the yaw reference y_C");
    const Vector3<S> dn = horizontal_cross<S>(dy0, dy1, z.u) + horizontal_cross<S>(y0, y1, z.du);
    const Vector3<S> ddn = horizontal_cross<S>(ddy0, ddy1, z.u) + horizontal_cross<S>(2.0 * dy0, 2.0 * dy1, z.du) +
                           horizontal_cross<S>(y0, y1, z.ddu);
    const UnitVectorJet<S> x = normalize_jet<S>(n, n_norm, dn, ddn);

    const Vector3<S> y = cross3<S>(z.u, x.u);
    const Vector3<S> dy = cross3<S>(z.du, x.u) + cross3<S>(z.u, x.du);

    AttitudeJet<S> a;
    if constexpr (WithAttitude) {
        a.R.col(0) = x.u;
        a.R.col(1) = y;
        a.R.col(2) = z.u;
    }
    a.omega = {-dot3<S>(y, z.du), dot3<S>(x.u, z.du), dot3<S>(y, x.du)};
    a.omega_dot = {-dot3<S>(dy, z.du) - dot3<S>(y, z.ddu), dot3<S>(x.du, z.du) + dot3<S>(x.u, z.ddu),
                   dot3<S>(dy, x.du) + dot3<S>(y, x.ddu)};
    a.specific_thrust = z.norm;
    a.specific_thrust_rate = z.dnorm;
    return a;
}

/// The body torques of eq. (3), J omega' + omega x J omega (N m), J written out as the dot
/// products above (J stays a matrix of doubles).
template <typename S>
Vector3<S> euler_torque(const Eigen::Matrix3d& inertia, const Vector3<S>& w, const Vector3<S>& dw) {
    const auto times = [&](const Vector3<S>& x) -> Vector3<S> {
        Vector3<S> out;
        for (int i = 0; i < 3; ++i) out(i) = inertia(i, 0) * x(0) + inertia(i, 1) * x(1) + inertia(i, 2) * x(2);
        return out;
    };
    return times(dw) + cross3<S>(w, times(w));
}

/// flat_to_rotor_speeds of two flat states at once, each lane's result bit for bit the
/// scalar map's (lane_pair.hpp). Throws SingularConfiguration when either state is singular.
void flat_to_rotor_speeds_pair(const FlatState& a, const FlatState& b, const VehicleParams& v, Eigen::Vector4d& wa,
                               Eigen::Vector4d& wb);

/// rotor_speeds_on_pieces (feasibility.hpp) at two points, (kr_a, ky_a, t_a) and (kr_b, ky_b,
/// t_b), the flatness map of both in one pass; each result bit for bit the scalar one.
void rotor_speeds_on_pieces_pair(const PiecewisePolynomial& position, int kr_a, int kr_b,
                                 const PiecewisePolynomial& yaw, int ky_a, int ky_b, double t_a, double t_b,
                                 const VehicleParams& vehicle, Eigen::Vector4d& w_a, Eigen::Vector4d& w_b);

}  // namespace aerograsp::detail
