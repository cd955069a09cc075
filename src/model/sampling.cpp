#include "aerograsp/model/sampling.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/flatness.hpp"

namespace aerograsp {

Eigen::VectorXd plan_sample_times(const GraspPlan& plan, double rate) {
    require_finite(rate, "planner.sample_rate");
    if (!(rate > 0.0)) throw InvalidParameter("planner.sample_rate", "must be > 0");
    if (rate > kMaxSampleRate)
        throw InvalidParameter("planner.sample_rate", "must be <= " + std::to_string(static_cast<int>(kMaxSampleRate)) +
                                                          " Hz, got " + std::to_string(rate));
    const double t0 = plan.start_time(), t1 = plan.end_time();
    std::vector<double> times;
    const auto n = static_cast<long>(std::floor((t1 - t0) * rate));
    for (long k = 0; k <= n; ++k) times.push_back(t0 + k / rate);
    times.push_back(plan.grasp_start_time());
    times.push_back(plan.grasp_end_time());
    times.push_back(t1);
    std::sort(times.begin(), times.end());
    // A grid point within 1 ns of a boundary is the boundary: keep one row.
    times.erase(std::unique(times.begin(), times.end(), [](double a, double b) { return b - a < 1e-9; }),
                times.end());
    return Eigen::Map<Eigen::VectorXd>(times.data(), static_cast<Eigen::Index>(times.size()));
}

PlanSamples sample_plan(const GraspPlan& plan, const VehicleParams& vehicle, const GripperParams& gripper,
                        double rate) {
    const Eigen::VectorXd t = plan_sample_times(plan, rate);
    const Eigen::Index n = t.size();
    PlanSamples s;
    s.time = t;
    s.phase.resize(n);
    s.flat.resize(n, 15);
    s.yaw.resize(n, 3);
    s.quaternion.resize(n, 4);
    s.body_rates.resize(n, 3);
    s.thrust.resize(n);
    s.torque.resize(n, 3);
    s.rotor_speeds.resize(n, 4);
    s.gripper.resize(n, 3);
    s.target.setZero(n, 3);
    s.target_known.setZero(n);
    s.gripper_closure.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const FlatState f = plan.flat_state(t[i]);
        const FullState x = flat_to_full_state(f, vehicle);
        s.phase[i] = static_cast<int>(plan.phase(t[i]));
        s.flat.row(i) << f.position.transpose(), f.velocity.transpose(), f.acceleration.transpose(),
            f.jerk.transpose(), f.snap.transpose();
        s.yaw.row(i) << f.yaw, f.yaw_rate, f.yaw_acc;
        Eigen::Quaterniond q(x.attitude);
        if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // one sign: the hemisphere qw >= 0
        s.quaternion.row(i) << q.w(), q.x(), q.y(), q.z();
        s.body_rates.row(i) = x.omega.transpose();
        s.thrust[i] = x.thrust;
        s.torque.row(i) = x.torque.transpose();
        s.rotor_speeds.row(i) = x.rotor_speeds.transpose();
        s.gripper.row(i) = gripper.position_world(x.position, x.attitude).transpose();
        if (const auto target = plan.target_position(t[i])) {
            s.target.row(i) = target->transpose();
            s.target_known[i] = 1;
        }
        s.gripper_closure[i] = plan.gripper_closure(t[i]);
    }
    return s;
}

}  // namespace aerograsp
