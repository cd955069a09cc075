#include "aerograsp/maneuvers/vertical_maneuver.hpp"

#include <array>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <boost/numeric/odeint.hpp>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

using OdeState = std::array<double, 2>;  // (xi, xi')
namespace odeint = boost::numeric::odeint;

// Tolerances of the Dormand-Prince error control: the grasp constraint holds exactly by
// construction, these only decide how well the flat outputs obey eq. (2)-(3).
constexpr double kAbsTol = 1e-12, kRelTol = 1e-12;
constexpr double kInitialStep = 1e-3;  // s
constexpr double kScanStep = 2e-3;     // s: spacing of the constraint checks in the duration search
// Longest accepted step: the rotor speeds are checked at every accepted step, and on
// the ~0.2 s time scale sqrt(rho/g) of eq. (13) a 5 ms spacing brackets their extrema to
// ~1e-4 relative.
constexpr double kMaxStep = 5e-3;  // s

auto make_stepper() {
    return odeint::make_controlled(kAbsTol, kRelTol, kMaxStep, odeint::runge_kutta_dopri5<OdeState>());
}

// Eq. (13) solved for xi'' and differentiated twice more (for jerk and snap).
struct Eq13 {
    double g, rho, sb, cb, beta;
    Eq13(const VehicleParams& v, const GripperParams& gr)
        : g(v.gravity), rho(gr.rho), sb(std::sin(gr.beta)), cb(std::cos(gr.beta)), beta(gr.beta) {}
    double xi_ddot(double xi, double xid) const { return (g * std::sin(xi + beta) - rho * sb * xid * xid) / (rho * cb); }
    void operator()(const OdeState& x, OdeState& dx, double) const {
        dx[0] = x[1];
        dx[1] = xi_ddot(x[0], x[1]);
    }
    Eigen::Matrix<double, 5, 1> derivatives(double xi, double d1) const {
        const double s = std::sin(xi + beta), c = std::cos(xi + beta);
        const double d2 = xi_ddot(xi, d1);
        const double d3 = (g * c * d1 - 2.0 * rho * sb * d1 * d2) / (rho * cb);
        const double d4 = (-g * s * d1 * d1 + g * c * d2 - 2.0 * rho * sb * (d2 * d2 + d1 * d3)) / (rho * cb);
        Eigen::Matrix<double, 5, 1> d;
        d << xi, d1, d2, d3, d4;
        return d;
    }
};

// Body rotation axis a_B = R^T e_zeta (constant: the body turns rigidly about the world
// horizontal e_zeta). It depends only on (alpha, beta), so any zeta may be used.
Eigen::Vector3d rotation_axis_body(const GripperParams& gr, double zeta, double xi, double yaw_if_free) {
    const Eigen::Vector3d e_zeta(-std::sin(zeta), std::cos(zeta), 0.0);
    return grasp_attitude(gr, zeta, xi, yaw_if_free).transpose() * e_zeta;
}

// Sec. III-B thrust; torque of eq. (3) for omega = a_B xi', omega_dot = a_B xi'' (eq. 14
// for a general inertia); rotor speeds by A^{-1} (eq. 15).
ManeuverInputs class_ii_inputs(const VehicleParams& v, const GripperParams& gr, const Eigen::Vector3d& axis,
                               double xi, double xid, double xidd) {
    ManeuverInputs in;
    in.thrust = v.mass * gr.rho * (xid * xid * std::cos(gr.beta) - xidd * std::sin(gr.beta)) -
                v.mass * v.gravity * std::cos(xi + gr.beta);
    const Eigen::Vector3d w = axis * xid;
    in.torque = v.inertia * axis * xidd + w.cross(v.inertia * w);
    in.rotor_speeds = rotor_speeds_from_wrench(v, in.thrust, in.torque);
    return in;
}

// Signed distance to the admissible set: > 0 inside (positive thrust and, optionally,
// rotor speeds within bounds), normalized by w_max so both criteria share one scale.
double admissibility_margin(const VehicleParams& v, const ManeuverInputs& in, bool keep_rotor_bounds) {
    double margin = in.thrust / (v.mass * v.gravity);
    if (keep_rotor_bounds) {
        margin = std::min(margin, (in.rotor_speeds.minCoeff() - v.rotor_speed_min) / v.rotor_speed_max);
        margin = std::min(margin, (v.rotor_speed_max - in.rotor_speeds.maxCoeff()) / v.rotor_speed_max);
    }
    return margin;
}

OdeState advance(const Eq13& ode, OdeState x, double from, double to) {
    if (to > from) odeint::integrate_adaptive(make_stepper(), ode, x, from, to, std::min(kInitialStep, to - from));
    return x;
}

// The last admissible time in [from, to) of the solution of eq. (13) that is x at `from`,
// where it is admissible, given that it is not at `to`: bisection to 1e-13 s, each trial
// integrating from `from` (a step or less).
template <typename Admissible>
double last_admissible_time(const Eq13& ode, const OdeState& x, double from, double to, Admissible&& admissible) {
    double lo = 0.0, hi = to - from;
    for (int i = 0; i < 60 && hi - lo > 1e-13; ++i) {
        const double mid = 0.5 * (lo + hi);
        (admissible(advance(ode, x, from, from + mid)) ? lo : hi) = mid;
    }
    return from + lo;
}

}  // namespace

VerticalCircularManeuver::VerticalCircularManeuver(const VehicleParams& vehicle, const GripperParams& gripper,
                                                   double zeta_g, double xi_g, double xi_dot_g, double duration,
                                                   double start_time, const TargetMotion& target)
    : GraspManeuver(vehicle, gripper, start_time, duration, target),
      zeta_g_(zeta_g),
      xi_g_(xi_g),
      xi_dot_g_(xi_dot_g),
      yaw_if_free_(zeta_g) {
    require_finite(zeta_g, "zeta_g");
    require_finite(xi_g, "xi_g");
    require_finite(xi_dot_g, "xi_dot_g");
    if (std::abs(std::cos(gripper.beta)) < 1e-9)
        throw InvalidParameter("gripper.beta", "Class II needs beta != pi/2: eq. (13) is then not an ODE");
    // One pass of the controlled stepper over [0, T_g]: every accepted step becomes a
    // checkpoint, and the thrust and rotor speeds are checked there. The pass stops at the
    // first checkpoint without thrust: past it the maneuver is rejected anyway, and for
    // xi' of the wrong sign eq. (13) blows up in finite time, where the stepper would
    // shrink its steps to nothing (milliseconds of work for a planner's rejected guess).
    struct ThrustLost {};
    const Eq13 ode(vehicle, gripper);
    const Eigen::Vector3d axis = rotation_axis_body(gripper_, zeta_g_, xi_g_, yaw_if_free_);
    rotor_speed_range_ << std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity();
    const auto visit = [&](const OdeState& s, double t) {
        if (!checkpoints_.empty() && !(t > checkpoints_.back()[0])) return;
        checkpoints_.emplace_back(t, s[0], s[1]);
        const ManeuverInputs in = class_ii_inputs(vehicle_, gripper_, axis, s[0], s[1], ode.xi_ddot(s[0], s[1]));
        if (!(in.thrust > 0.0)) throw ThrustLost{};
        rotor_speed_range_[0] = std::min(rotor_speed_range_[0], in.rotor_speeds.minCoeff());
        rotor_speed_range_[1] = std::max(rotor_speed_range_[1], in.rotor_speeds.maxCoeff());
    };
    OdeState x{xi_g, xi_dot_g};
    try {
        visit(x, 0.0);
        odeint::integrate_adaptive(make_stepper(), ode, x, 0.0, duration, kInitialStep, visit);
    } catch (const ThrustLost&) {
        const size_t k = checkpoints_.size() - 1;
        const auto has_thrust = [&](const OdeState& y) {
            return class_ii_inputs(vehicle_, gripper_, axis, y[0], y[1], ode.xi_ddot(y[0], y[1])).thrust > 0.0;
        };
        double until = 0.0;  // the start itself has no thrust
        if (k > 0) {
            const Eigen::Vector3d& last = checkpoints_[k - 1];  // the last checkpoint with thrust
            until = last_admissible_time(ode, OdeState{last[1], last[2]}, last[0], checkpoints_[k][0], has_thrust);
        }
        std::ostringstream msg;
        msg << "the thrust of this vertical maneuver stays positive for " << until << " s only, got a duration of "
            << duration << " s";
        throw InvalidParameter("duration", msg.str());
    }
}

double VerticalCircularManeuver::max_admissible_duration(const VehicleParams& vehicle, const GripperParams& gripper,
                                                         double xi_g, double xi_dot_g, bool keep_rotor_bounds,
                                                         double horizon) {
    const Eq13 ode(vehicle, gripper);
    const Eigen::Vector3d axis = rotation_axis_body(gripper, 0.0, xi_g, 0.0);
    auto margin_at = [&](const OdeState& x) {
        const double xidd = ode.xi_ddot(x[0], x[1]);
        return admissibility_margin(vehicle, class_ii_inputs(vehicle, gripper, axis, x[0], x[1], xidd),
                                    keep_rotor_bounds);
    };
    OdeState x{xi_g, xi_dot_g};
    if (margin_at(x) < 0.0) return 0.0;
    double t = 0.0;
    while (t < horizon) {
        const double t_next = std::min(t + kScanStep, horizon);
        const OdeState x_next = advance(ode, x, t, t_next);
        if (margin_at(x_next) < 0.0) {
            // The first crossing inside (t, t_next].
            return last_admissible_time(ode, x, t, t_next, [&](const OdeState& y) { return margin_at(y) >= 0.0; });
        }
        x = x_next;
        t = t_next;
    }
    return horizon;
}

Eigen::Matrix<double, 5, 1> VerticalCircularManeuver::xi_derivatives(double t) const {
    const double tau = local_time(t);
    // Last checkpoint at or before tau, then the controlled stepper up to tau exactly.
    auto it = std::upper_bound(checkpoints_.begin(), checkpoints_.end(), tau,
                               [](double value, const Eigen::Vector3d& c) { return value < c[0]; });
    const Eigen::Vector3d& c = *std::prev(it);
    const Eq13 ode(vehicle_, gripper_);
    const OdeState x = advance(ode, OdeState{c[1], c[2]}, c[0], tau);
    return ode.derivatives(x[0], x[1]);
}

Eigen::Matrix3d VerticalCircularManeuver::attitude(double t) const {
    const double xi = xi_derivatives(t)[0];
    // Rigid rotation about e_zeta by xi - xi_g from the start attitude (also right when
    // beta is 0 or pi, where the rotation about z_B is otherwise free).
    const Eigen::Vector3d e_zeta(-std::sin(zeta_g_), std::cos(zeta_g_), 0.0);
    return Eigen::AngleAxisd(xi - xi_g_, e_zeta).toRotationMatrix() *
           grasp_attitude(gripper_, zeta_g_, xi_g_, yaw_if_free_);
}

Eigen::Vector3d VerticalCircularManeuver::body_rates(double t) const {
    return rotation_axis_body(gripper_, zeta_g_, xi_g_, yaw_if_free_) * xi_derivatives(t)[1];
}

ManeuverInputs VerticalCircularManeuver::closed_form_inputs(double t) const {
    const Eigen::Matrix<double, 5, 1> d = xi_derivatives(t);
    const Eigen::Vector3d axis = rotation_axis_body(gripper_, zeta_g_, xi_g_, yaw_if_free_);
    return class_ii_inputs(vehicle_, gripper_, axis, d[0], d[1], d[2]);
}

FlatState VerticalCircularManeuver::flat_state(double t) const {
    const double tau = local_time(t);
    const Eigen::Matrix<double, 5, 1> d = xi_derivatives(t);
    const Eigen::Vector3d e_rho(std::cos(zeta_g_), std::sin(zeta_g_), 0.0);
    const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
    // f(xi) = sin xi e_rho + cos xi e3 with f'' = -f; Faa di Bruno up to the 4th derivative.
    const Eigen::Vector3d f = std::sin(d[0]) * e_rho + std::cos(d[0]) * e3;
    const Eigen::Vector3d fp = std::cos(d[0]) * e_rho - std::sin(d[0]) * e3;
    const double rho = gripper_.rho;

    FlatState s;
    s.position = target_.position + target_.velocity * tau + rho * f;
    s.velocity = target_.velocity + rho * fp * d[1];
    s.acceleration = rho * (-f * d[1] * d[1] + fp * d[2]);
    s.jerk = rho * (-fp * std::pow(d[1], 3) - 3.0 * f * d[1] * d[2] + fp * d[3]);
    s.snap = rho * (f * std::pow(d[1], 4) - 6.0 * fp * d[1] * d[1] * d[2] -
                    f * (3.0 * d[2] * d[2] + 4.0 * d[1] * d[3]) + fp * d[4]);

    const Eigen::Vector3d axis = rotation_axis_body(gripper_, zeta_g_, xi_g_, yaw_if_free_);
    const Eigen::Matrix3d R = attitude(t);
    const Eigen::Vector3d yaw = yaw_derivatives(R, axis * d[1], axis * d[2]);
    // Unwrap against the start yaw so the yaw output is continuous over the maneuver.
    const Eigen::Matrix3d R0 = grasp_attitude(gripper_, zeta_g_, xi_g_, yaw_if_free_);
    const double yaw0 = std::atan2(R0(1, 0), R0(0, 0));
    s.yaw = yaw0 + std::remainder(yaw[0] - yaw0, 2.0 * M_PI);
    s.yaw_rate = yaw[1];
    s.yaw_acc = yaw[2];
    return s;
}

Eigen::Vector2d VerticalCircularManeuver::rotor_speed_range() const { return rotor_speed_range_; }

}  // namespace aerograsp
