// An independent checker of transfer trajectories, shared by the C++ tests and the stress
// target (tools/bench/stress_transfer.cpp). Nothing here calls the library's spline, flatness or
// feasibility code: the knot vector is rebuilt from its definition, the basis functions come
// from the textbook Cox-de Boor recursion (with derivatives by the derivative formula of a
// B-spline), the attitude from the construction of the conventions (z_B along a + g e3,
// x_B = y_C x z_B normalized), body rates and accelerations from finite differences of R(t),
// torques from eq. (3) and the rotor speeds from solving eq. (1) with a general LU.
// Only the data under test are taken from the library: the control points and the duration.
#pragma once

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/vehicle.hpp"
#include "aerograsp/transfer/transfer.hpp"

namespace aerograsp::independent {

/// The interior knot T j / spans, from the reduced fraction: breaks that are equal in exact
/// arithmetic (3T/6 of the position, T/2 of the yaw) are then equal in floating point too,
/// so that the checker never evaluates the two splines on different sides of one break.
inline double uniform_knot(double T, int j, int spans) {
    const int g = std::gcd(j, spans);
    return T * (j / g) / (spans / g);
}

/// Knots of a clamped B-spline of degree p with n control points and uniform interior
/// knots on [0, T]: 0 (p + 1 times), T / (n - p), ..., T (p + 1 times).
inline std::vector<double> clamped_uniform_knots(int p, int n, double T) {
    std::vector<double> U;
    for (int i = 0; i <= p; ++i) U.push_back(0.0);
    for (int j = 1; j < n - p; ++j) U.push_back(uniform_knot(T, j, n - p));
    for (int i = 0; i <= p; ++i) U.push_back(T);
    return U;
}

/// N_{i,p}(t) by the textbook recursion on an arbitrary knot vector. Spans are half-open
/// [U_i, U_i+1) (the right limit at a knot) unless `left`, then (U_i, U_i+1] (the left
/// limit); the last non-empty span is closed at T and the first at 0 either way.
inline double cox_de_boor(const std::vector<double>& U, int i, int p, double t, bool left = false) {
    if (p == 0) {
        if (!(U[i] < U[i + 1])) return 0.0;
        if (t == U.back()) return U[i + 1] == U.back() ? 1.0 : 0.0;
        if (t == U.front()) return U[i] == U.front() ? 1.0 : 0.0;
        return left ? (U[i] < t && t <= U[i + 1] ? 1.0 : 0.0) : (U[i] <= t && t < U[i + 1] ? 1.0 : 0.0);
    }
    double value = 0.0;
    const double d1 = U[i + p] - U[i], d2 = U[i + p + 1] - U[i + 1];
    if (d1 > 0.0) value += (t - U[i]) / d1 * cox_de_boor(U, i, p - 1, t, left);
    if (d2 > 0.0) value += (U[i + p + 1] - t) / d2 * cox_de_boor(U, i + 1, p - 1, t, left);
    return value;
}

/// A B-spline sum_j P_j N_{j,p}(t) with its derivative splines precomputed: the k-th
/// derivative is a B-spline of degree p - k on U without its k first and last knots, with
/// control points Q_j = p (P_j+1 - P_j) / (U_j+p+1 - U_j+1) applied k times.
class Spline {
public:
    Spline(int degree, std::vector<double> knots, Eigen::MatrixXd control_points, int max_order) {
        std::vector<double> U = std::move(knots);
        Eigen::MatrixXd P = std::move(control_points);
        int p = degree;
        for (int k = 0; k <= max_order; ++k) {
            levels_.push_back({p, U, P});
            if (p == 0) {
                P = Eigen::MatrixXd::Zero(P.rows(), 1);
                U = {U.front(), U.back()};
                continue;
            }
            Eigen::MatrixXd Q(P.rows(), P.cols() - 1);
            for (int j = 0; j + 1 < P.cols(); ++j) {
                const double d = U[j + p + 1] - U[j + 1];
                Q.col(j) = d > 0.0 ? Eigen::VectorXd(p * (P.col(j + 1) - P.col(j)) / d)
                                   : Eigen::VectorXd::Zero(P.rows());
            }
            U = std::vector<double>(U.begin() + 1, U.end() - 1);
            P = Q;
            --p;
        }
    }

    /// The `order`-th derivative at t (right limit at a knot, or the left one if `left`).
    Eigen::VectorXd derivative(double t, int order, bool left = false) const {
        const Level& l = levels_.at(order);
        Eigen::VectorXd v = Eigen::VectorXd::Zero(l.P.rows());
        if (static_cast<int>(l.U.size()) < 2 * (l.p + 1)) return v;  // derivative above the degree
        for (int j = 0; j < l.P.cols(); ++j) v += l.P.col(j) * cox_de_boor(l.U, j, l.p, t, left);
        return v;
    }

private:
    struct Level {
        int p;
        std::vector<double> U;
        Eigen::MatrixXd P;
    };
    std::vector<Level> levels_;
};

/// The flat state at t from a position spline (dimension 3) and a yaw spline (dimension 1).
inline FlatState flat_state(const Spline& position, const Spline& yaw, double t, bool left = false) {
    FlatState s;
    s.position = position.derivative(t, 0, left);
    s.velocity = position.derivative(t, 1, left);
    s.acceleration = position.derivative(t, 2, left);
    s.jerk = position.derivative(t, 3, left);
    s.snap = position.derivative(t, 4, left);
    s.yaw = yaw.derivative(t, 0, left)(0);
    s.yaw_rate = yaw.derivative(t, 1, left)(0);
    s.yaw_acc = yaw.derivative(t, 2, left)(0);
    return s;
}

/// R = [x_B y_B z_B] with z_B along a + g e3 and x_B = y_C x z_B normalized (ZYX yaw).
inline Eigen::Matrix3d attitude_of(const Eigen::Vector3d& acc, double yaw, double g) {
    const Eigen::Vector3d z = (acc + Eigen::Vector3d(0, 0, g)).normalized();
    const Eigen::Vector3d y_c(-std::sin(yaw), std::cos(yaw), 0.0);
    const Eigen::Vector3d x = y_c.cross(z).normalized();
    Eigen::Matrix3d R;
    R << x, z.cross(x), z;
    return R;
}

inline Eigen::Vector3d vee_skew(const Eigen::Matrix3d& m) {
    const Eigen::Matrix3d s = 0.5 * (m - m.transpose());
    return {s(2, 1), s(0, 2), s(1, 0)};
}

/// Rotor speeds (signed, rad/s) at one flat state: the body rate and acceleration are
/// central differences of R along the state's own Taylor expansion (exact for the
/// transfer's degree 4 / 2 pieces up to the difference error).
struct BodyRates {
    Eigen::Vector3d omega, omega_dot;  ///< rad/s, rad/s^2, in B
};

/// The body rate and its derivative at one flat state, by central differences of R along the
/// state's own Taylor expansion (up to snap and yaw_acc).
inline BodyRates body_rates(const FlatState& s, const VehicleParams& v) {
    const double h = 1e-4;  // s
    auto R_at = [&](double tau) {
        const Eigen::Vector3d a = s.acceleration + tau * s.jerk + 0.5 * tau * tau * s.snap;
        return attitude_of(a, s.yaw + tau * s.yaw_rate + 0.5 * tau * tau * s.yaw_acc, v.gravity);
    };
    const Eigen::Matrix3d Rm = R_at(-h), R0 = R_at(0.0), Rp = R_at(h);
    return {vee_skew(R0.transpose() * (Rp - Rm) / (2 * h)), vee_skew(R0.transpose() * (Rp - 2 * R0 + Rm) / (h * h))};
}

inline Eigen::Vector4d rotor_speeds(const FlatState& s, const VehicleParams& v) {
    const auto [omega, omega_dot] = body_rates(s, v);
    const double thrust = v.mass * (s.acceleration + Eigen::Vector3d(0, 0, v.gravity)).norm();
    const Eigen::Vector3d torque = v.inertia * omega_dot + omega.cross(v.inertia * omega);
    const double kf = v.k_f, l = v.arm_length, km = v.k_m;
    Eigen::Matrix4d A;  // eq. (1), rotors 1..4 on +x_B, +y_B, -x_B, -y_B
    A << kf, kf, kf, kf, 0, kf * l, 0, -kf * l, -kf * l, 0, kf * l, 0, km, -km, km, -km;
    const Eigen::Vector4d sq = A.partialPivLu().solve(Eigen::Vector4d(thrust, torque.x(), torque.y(), torque.z()));
    Eigen::Vector4d w;
    for (int i = 0; i < 4; ++i) w(i) = std::copysign(std::sqrt(std::abs(sq(i))), sq(i));
    return w;
}

/// max((w_max_found - w_max) / w_max, (w_min - w_min_found) / w_min): <= 0 within bounds.
inline double violation(const Eigen::Vector4d& w, const VehicleParams& v) {
    return std::max((w.maxCoeff() - v.rotor_speed_max) / v.rotor_speed_max,
                    (v.rotor_speed_min - w.minCoeff()) / v.rotor_speed_min);
}

/// The independent splines of a transfer: its control points on knots rebuilt here.
struct TransferSplines {
    Spline position, yaw;
    std::vector<double> breaks;  ///< interior knots of either spline, s (snap / yaw_acc jump)

    explicit TransferSplines(const TransferTrajectory& tr)
        : position(tr.position_spline().degree(), position_knots(tr), tr.position_spline().control_points(), 4),
          yaw(tr.yaw_spline().degree(),
              clamped_uniform_knots(tr.yaw_spline().degree(), tr.yaw_spline().num_control_points(), tr.duration()),
              tr.yaw_spline().control_points(), 2) {
        const double T = tr.duration();
        const std::vector<double> U = position_knots(tr);
        const int p = tr.position_spline().degree();
        const int np = tr.position_spline().num_control_points() - p;
        const int ny = tr.yaw_spline().num_control_points() - tr.yaw_spline().degree();
        for (int j = 1; j < np; ++j) breaks.push_back(U[static_cast<size_t>(p + j)]);
        for (int j = 1; j < ny; ++j) breaks.push_back(uniform_knot(T, j, ny));
    }

    /// The position spline's knots: rebuilt here when uniform; free knots (a non-uniform
    /// vector) are data of the trajectory like its control points, taken as they are once
    /// checked to be a clamped knot vector on [0, T].
    static std::vector<double> position_knots(const TransferTrajectory& tr) {
        const int p = tr.position_spline().degree(), n = tr.position_spline().num_control_points();
        const double T = tr.duration();
        std::vector<double> U = clamped_uniform_knots(p, n, T);
        const Eigen::VectorXd& given = tr.position_spline().knots();
        bool uniform = true;
        for (int i = 0; i < static_cast<int>(U.size()); ++i) uniform = uniform && std::abs(given(i) - U[i]) <= 1e-12 * T;
        if (uniform) return U;
        for (int i = 0; i < static_cast<int>(U.size()); ++i) U[static_cast<size_t>(i)] = given(i);
        for (int i = 0; i <= p; ++i)
            if (U[static_cast<size_t>(i)] != 0.0 || U[U.size() - 1 - static_cast<size_t>(i)] != T)
                throw std::logic_error("position knots are not clamped on [0, T]");
        for (size_t i = 1; i < U.size(); ++i)
            if (!(U[i] >= U[i - 1])) throw std::logic_error("position knots decrease");
        return U;
    }
    FlatState state(double t, bool left = false) const { return flat_state(position, yaw, t, left); }
};

/// Largest relative difference of two flat states, each quantity scaled by 1 + its size.
inline double state_difference(const FlatState& a, const FlatState& b) {
    const auto rel = [](const Eigen::Vector3d& x, const Eigen::Vector3d& ref) {
        return (x - ref).norm() / (1.0 + ref.norm());
    };
    const auto rel1 = [](double x, double ref) { return std::abs(x - ref) / (1.0 + std::abs(ref)); };
    return std::max({rel(a.position, b.position), rel(a.velocity, b.velocity), rel(a.acceleration, b.acceleration),
                     rel(a.jerk, b.jerk), rel(a.snap, b.snap), rel1(a.yaw, b.yaw), rel1(a.yaw_rate, b.yaw_rate),
                     rel1(a.yaw_acc, b.yaw_acc)});
}

/// What the independent check of one transfer found.
struct TransferCheck {
    double worst_violation = -1e9;   ///< normalized, as violation(); <= 0 within bounds
    double worst_time = 0.0;         ///< s, where it occurs
    double state_mismatch = 0.0;     ///< largest state_difference of evaluate(t) vs the checker
    double mismatch_time = 0.0;      ///< s
    int samples = 0;                 ///< rotor-speed evaluations
};

/// Rotor speeds of `tr` every 1/rate s, at T, and at both limits of every break; the
/// library's evaluate(t) is compared with the checker's state at each of them (the right
/// limit at a break, the left one at T).
inline TransferCheck check_transfer(const TransferTrajectory& tr, const VehicleParams& v, double rate = 1000.0) {
    const TransferSplines ref(tr);
    const double T = tr.duration();
    TransferCheck out;
    const auto visit = [&](double t, bool left, bool compare) {
        const FlatState s = ref.state(t, left);
        const double violation_here = violation(rotor_speeds(s, v), v);
        ++out.samples;
        if (violation_here > out.worst_violation) {
            out.worst_violation = violation_here;
            out.worst_time = t;
        }
        if (!compare) return;
        const double d = state_difference(tr.evaluate(t), s);
        if (d > out.state_mismatch) {
            out.state_mismatch = d;
            out.mismatch_time = t;
        }
    };
    const int n = static_cast<int>(std::floor(T * rate));
    for (int k = 0; k <= n; ++k) visit(std::min(k / rate, T), false, true);
    visit(T, true, true);
    for (const double b : ref.breaks) {
        visit(b, true, false);
        visit(b, false, true);
    }
    return out;
}

/// The largest rotor acceleration |w_i(t + dt) - w_i(t)| / dt over consecutive samples every
/// 1/rate s that have no break of either spline between them (rad/s^2): by the mean value
/// theorem a lower bound of max |dw_i/dt| on every smooth piece, so a value above a certified
/// bound proves the certification wrong. Rotor speeds as check_transfer computes them.
inline double rotor_acceleration_lower_bound(const TransferTrajectory& tr, const VehicleParams& v,
                                             double rate = 1000.0, double* at = nullptr) {
    const TransferSplines ref(tr);
    const double T = tr.duration(), dt = 1.0 / rate;
    double worst = 0.0;
    Eigen::Vector4d before = rotor_speeds(ref.state(0.0), v);
    for (int k = 1; k * dt <= T; ++k) {
        const double a = (k - 1) * dt, b = k * dt;
        const Eigen::Vector4d after = rotor_speeds(ref.state(b), v);
        const bool smooth = std::none_of(ref.breaks.begin(), ref.breaks.end(),
                                         [&](double x) { return x > a - 1e-12 && x <= b + 1e-12; });
        const double r = (after - before).cwiseAbs().maxCoeff() / dt;
        if (smooth && r > worst) {
            worst = r;
            if (at) *at = b;
        }
        before = after;
    }
    return worst;
}

/// The jump of the body angular acceleration at both ends of a transfer (rad/s^2): its own at
/// 0+ and T- (splines rebuilt here) against the boundary states' (from their snap, yaw_acc).
inline double end_angular_acceleration_jump(const TransferTrajectory& tr, const FlatState& start,
                                            const FlatState& goal, const VehicleParams& v) {
    const TransferSplines ref(tr);
    const double at_start = (body_rates(ref.state(0.0), v).omega_dot - body_rates(start, v).omega_dot).norm();
    const double at_goal =
        (body_rates(ref.state(tr.duration(), true), v).omega_dot - body_rates(goal, v).omega_dot).norm();
    return std::max(at_start, at_goal);
}

}  // namespace aerograsp::independent
