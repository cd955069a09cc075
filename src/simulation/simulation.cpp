#include "aerograsp/simulation/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "aerograsp/errors.hpp"

namespace aerograsp {
namespace {

void require_nonnegative(double value, const std::string& field) {
    require_finite(value, field);
    if (value < 0.0) throw InvalidParameter(field, "must be >= 0");
}

void require_positive(double value, const std::string& field) {
    require_finite(value, field);
    if (!(value > 0.0)) throw InvalidParameter(field, "must be > 0");
}

// The reference the controller tracks: the plans back to back, then (for a hovering
// goal) the final setpoint held.
class MissionReference {
public:
    MissionReference(const std::vector<GraspPlan>& plans, double hold_time) : plans_(plans) {
        final_ = plans.back().flat_state(plans.back().end_time());
        const bool hovering = final_.velocity.norm() < 1e-9 && final_.acceleration.norm() < 1e-9 &&
                              final_.jerk.norm() < 1e-9 && std::abs(final_.yaw_rate) < 1e-9;
        end_time_ = plans.back().end_time() + (hovering ? hold_time : 0.0);
        final_.snap.setZero();
        final_.yaw_acc = 0.0;
    }

    double start_time() const { return plans_.front().start_time(); }
    double end_time() const { return end_time_; }

    int task(double t) const {
        for (std::size_t k = 0; k + 1 < plans_.size(); ++k)
            if (t < plans_[k].end_time()) return static_cast<int>(k);
        return static_cast<int>(plans_.size()) - 1;
    }
    const GraspPlan& plan(int k) const { return plans_[static_cast<std::size_t>(k)]; }

    FlatState flat_state(double t) const {
        const GraspPlan& p = plan(task(t));
        return t <= p.end_time() ? p.flat_state(std::max(t, p.start_time())) : final_;
    }
    Phase phase(double t) const {
        const GraspPlan& p = plan(task(t));
        return p.phase(std::min(t, p.end_time()));
    }
    double closure(double t) const {
        // Before the first closure the gripper is as the first task needs it: open for a
        // grasp, closed (holding the payload) for a release.
        return plan(task(t)).gripper_closure(t);
    }
    // The target (or carrier) of task k, moving at its constant velocity at all times.
    Eigen::Vector3d target(int k, double t) const {
        const GraspManeuver& m = plan(k).maneuver();
        return m.target().position + m.target().velocity * (t - m.start_time());
    }

private:
    const std::vector<GraspPlan>& plans_;
    FlatState final_;
    double end_time_;
};

// Additive white noise on what the controller measures; the attitude is perturbed by a
// small random rotation so that it stays a rotation matrix.
class NoisySensor {
public:
    NoisySensor(bool enabled, const SensorNoise& noise, unsigned seed)
        : enabled_(enabled), noise_(noise), rng_(seed) {}

    RigidBodyState measure(const RigidBodyState& x) {
        if (!enabled_) return x;
        RigidBodyState m = x;
        m.position += gaussian(noise_.position);
        m.velocity += gaussian(noise_.velocity);
        const Eigen::Vector3d tilt = gaussian(noise_.attitude);
        if (tilt.norm() > 0.0) m.attitude = x.attitude * Eigen::AngleAxisd(tilt.norm(), tilt.normalized()).toRotationMatrix();
        m.omega += gaussian(noise_.angular_rate);
        return m;
    }

private:
    Eigen::Vector3d gaussian(double sigma) {
        std::normal_distribution<double> n(0.0, sigma);
        return sigma > 0.0 ? Eigen::Vector3d(n(rng_), n(rng_), n(rng_)) : Eigen::Vector3d::Zero();
    }
    bool enabled_;
    SensorNoise noise_;
    std::mt19937 rng_;
};

void resize(SimulationRecord& r, Eigen::Index n) {
    r.time.resize(n);
    r.task.resize(n);
    r.phase.resize(n);
    for (Eigen::MatrixXd* m : {&r.position, &r.velocity, &r.omega, &r.reference_position, &r.reference_velocity,
                               &r.gripper, &r.target})
        m->resize(n, 3);
    r.quaternion.resize(n, 4);
    r.rotor_speeds.resize(n, 4);
    r.rotor_commands.resize(n, 4);
    r.reference_yaw.resize(n);
    r.saturated.resize(n);
    r.closure.resize(n);
}

void check_contiguous(const std::vector<GraspPlan>& mission) {
    if (mission.empty()) throw InvalidParameter("mission", "needs at least one plan");
    for (std::size_t k = 1; k < mission.size(); ++k) {
        const double gap = mission[k].start_time() - mission[k - 1].end_time();
        const FlatState a = mission[k - 1].flat_state(mission[k - 1].end_time());
        const FlatState b = mission[k].flat_state(mission[k].start_time());
        if (std::abs(gap) > 1e-9 || (a.position - b.position).norm() > 1e-6 || (a.velocity - b.velocity).norm() > 1e-6) {
            std::ostringstream msg;
            msg << "plan " << k << " does not start where and when plan " << k - 1 << " ends";
            throw InvalidParameter("mission", msg.str());
        }
    }
}

// Tracks one task's closure window and whether the gripper stays on the target in it.
class GraspJudge {
public:
    GraspJudge(const GraspPlan& plan, int task, const GripperParams& gripper, const SimulationOptions& o) : o_(o) {
        event_.task = task;
        event_.action = plan.action();
        event_.start_time = plan.grasp_start_time();
        event_.end_time = plan.grasp_start_time() + gripper.grasp_time_min;
        event_.success = true;
    }
    void observe(double t, const Eigen::Vector3d& position_error, const Eigen::Vector3d& velocity_error) {
        if (t < event_.start_time - 1e-12 || t > event_.end_time + 1e-12) return;
        event_.max_position_error = std::max(event_.max_position_error, position_error.norm());
        event_.max_velocity_error = std::max(event_.max_velocity_error, velocity_error.norm());
        if (position_error.norm() > o_.capture_position_tolerance || velocity_error.norm() > o_.capture_velocity_tolerance)
            event_.success = false;
    }
    bool finished(double t) const { return t > event_.end_time + 1e-12; }
    const GraspEvent& event() const { return event_; }

private:
    const SimulationOptions& o_;
    GraspEvent event_;
};

// The lowest heights above the ground so far, and the first time the vehicle touched it:
// O_B below the ground, or O_G below it outside a closure (in a closure O_G is at the
// target, which may ride on the ground).
void watch_ground(SimulationResult& result, double t, const Eigen::Vector3d& body, const Eigen::Vector3d& gripper,
                  bool in_closure, double ground) {
    result.min_body_height = std::min(result.min_body_height, body.z() - ground);
    if (!in_closure) result.min_gripper_height = std::min(result.min_gripper_height, gripper.z() - ground);
    const bool touched = body.z() < ground || (!in_closure && gripper.z() < ground);
    if (touched && !result.ground_contact_time) result.ground_contact_time = t;
}

}  // namespace

void SensorNoise::validate() const {
    require_nonnegative(position, "simulation.noise.position");
    require_nonnegative(velocity, "simulation.noise.velocity");
    require_nonnegative(attitude, "simulation.noise.attitude");
    require_nonnegative(angular_rate, "simulation.noise.angular_rate");
}

void SimulationOptions::validate() const {
    require_positive(physics_rate, "simulation.physics_rate");
    require_positive(control_rate, "simulation.control_rate");
    require_positive(record_rate, "simulation.record_rate");
    if (physics_rate < 500.0) throw InvalidParameter("simulation.physics_rate", "must be >= 500 Hz");
    if (physics_rate > kMaxPhysicsRate)
        throw InvalidParameter("simulation.physics_rate",
                               "must be <= " + std::to_string(static_cast<long>(kMaxPhysicsRate)) + " Hz");
    if (control_rate > physics_rate)
        throw InvalidParameter("simulation.control_rate", "must be <= simulation.physics_rate");
    if (record_rate > control_rate)
        throw InvalidParameter("simulation.record_rate", "must be <= simulation.control_rate");
    // Whole numbers of physics steps per control step and of control steps per record, so
    // that every rate is exactly what was asked for.
    auto divides = [](double fast, double slow) {
        const double ratio = fast / slow;
        return std::abs(ratio - std::round(ratio)) < 1e-9 * ratio;
    };
    if (!divides(physics_rate, control_rate))
        throw InvalidParameter("simulation.control_rate", "must divide simulation.physics_rate (a whole ratio)");
    if (!divides(control_rate, record_rate))
        throw InvalidParameter("simulation.record_rate", "must divide simulation.control_rate (a whole ratio)");
    model.validate();
    noise.validate();
    if (gains) gains->validate();
    controller.validate();
    require_positive(capture_position_tolerance, "simulation.capture_position_tolerance");
    require_positive(capture_velocity_tolerance, "simulation.capture_velocity_tolerance");
    require_nonnegative(payload_mass, "simulation.payload_mass");
    require_nonnegative(hold_time, "simulation.hold_time");
    if (hold_time > kMaxHoldTime)
        throw InvalidParameter("simulation.hold_time",
                               "must be <= " + std::to_string(static_cast<long>(kMaxHoldTime)) + " s");
    require_finite(ground, "simulation.ground");
}

SimulationResult simulate_mission(const std::vector<GraspPlan>& mission, const VehicleParams& vehicle,
                                  const GripperParams& gripper, const SimulationOptions& o) {
    vehicle.validate();
    gripper.validate();
    o.validate();
    check_contiguous(mission);
    const MissionReference ref(mission, o.hold_time);

    // Start exactly on the plan: state and rotor speeds from the flatness map.
    const FullState x0 = flat_to_full_state(ref.flat_state(ref.start_time()), vehicle);
    RigidBodyState initial{x0.position, x0.velocity, x0.attitude, x0.omega};
    QuadrotorSimulator sim(vehicle, o.model, initial, x0.rotor_speeds, ref.start_time());
    const GeometricController controller(vehicle, o.gains.value_or(GeometricControllerGains::for_vehicle(vehicle)),
                                         o.controller);
    const double lead = o.controller.motor_time_constant;
    NoisySensor sensor(o.sensor_noise, o.noise, o.seed);

    std::vector<GraspJudge> judges;
    for (std::size_t k = 0; k < mission.size(); ++k) judges.emplace_back(mission[k], static_cast<int>(k), gripper, o);
    std::vector<bool> payload_moved(mission.size(), false);
    // A mission that starts with a release starts carrying its payload.
    bool carrying = mission.front().action() == GripperAction::Release;
    if (carrying) sim.add_payload(o.payload_mass);

    const double dt = 1.0 / o.physics_rate;
    const long substeps = std::max(1L, std::lround(o.physics_rate / o.control_rate));
    const long record_every = std::max(1L, std::lround(o.control_rate / o.record_rate));
    const long control_steps = static_cast<long>(std::ceil((ref.end_time() - ref.start_time()) / (dt * substeps) - 1e-9));
    SimulationResult result;
    result.min_body_height = result.min_gripper_height = std::numeric_limits<double>::infinity();
    resize(result.record, control_steps / record_every + 1);  // rows at k = 0, record_every, ...
    Eigen::Index rows = 0;
    double error_sq_sum = 0.0;
    ControlOutput u{};
    Eigen::Vector3d error_integral = Eigen::Vector3d::Zero();

    for (long k = 0; k <= control_steps; ++k) {
        const double t = std::min(ref.start_time() + k * substeps * dt, ref.end_time());
        const int task = ref.task(t);
        const FlatState r = ref.flat_state(t);
        const RigidBodyState& x = sim.state();
        const RigidBodyState measured = sensor.measure(x);
        const std::optional<FlatState> ahead =
            lead > 0.0 ? std::optional<FlatState>(ref.flat_state(std::min(t + lead, ref.end_time()))) : std::nullopt;
        u = controller.compute(measured, r, error_integral, ahead);
        error_integral = controller.integrate_position_error(error_integral, measured.position - r.position,
                                                             substeps * dt, u);

        const double track = (x.position - r.position).norm();
        result.max_tracking_error = std::max(result.max_tracking_error, track);
        error_sq_sum += track * track;
        const Eigen::Vector3d o_g = gripper.position_world(x.position, x.attitude);
        const Eigen::Vector3d v_g = gripper.velocity_world(x.velocity, x.attitude, x.omega);
        const GraspManeuver& m = ref.plan(task).maneuver();
        judges[static_cast<std::size_t>(task)].observe(t, o_g - ref.target(task, t), v_g - m.target().velocity);
        watch_ground(result, t, x.position, o_g, ref.phase(t) == Phase::Grasp, o.ground);
        if (judges[static_cast<std::size_t>(task)].finished(t) && !payload_moved[static_cast<std::size_t>(task)]) {
            // The payload joins the vehicle when a grasp has closed on it, and leaves it
            // at the end of a release (whether or not the carrier was under the gripper).
            payload_moved[static_cast<std::size_t>(task)] = true;
            const GraspEvent& e = judges[static_cast<std::size_t>(task)].event();
            if (e.action == GripperAction::Grasp && e.success && !carrying) {
                sim.add_payload(o.payload_mass);
                carrying = true;
            } else if (e.action == GripperAction::Release && carrying) {
                sim.add_payload(-o.payload_mass);
                carrying = false;
            }
        }

        if (k % record_every == 0) {
            SimulationRecord& rec = result.record;
            rec.time[rows] = t;
            rec.task[rows] = task;
            rec.phase[rows] = static_cast<int>(ref.phase(t));
            rec.position.row(rows) = x.position.transpose();
            rec.velocity.row(rows) = x.velocity.transpose();
            Eigen::Quaterniond q(x.attitude);
            if (q.w() < 0.0) q.coeffs() = -q.coeffs();
            rec.quaternion.row(rows) << q.w(), q.x(), q.y(), q.z();
            rec.omega.row(rows) = x.omega.transpose();
            rec.reference_position.row(rows) = r.position.transpose();
            rec.reference_velocity.row(rows) = r.velocity.transpose();
            rec.reference_yaw[rows] = r.yaw;
            rec.rotor_speeds.row(rows) = sim.rotor_speeds().transpose();
            rec.rotor_commands.row(rows) = u.rotor_speeds.transpose();
            rec.saturated[rows] = u.saturated ? 1 : 0;
            rec.gripper.row(rows) = o_g.transpose();
            rec.target.row(rows) = ref.target(task, t).transpose();
            rec.closure[rows] = ref.closure(t);
            ++rows;
        }
        if (k == control_steps) break;
        if (u.saturated) result.saturation_time += substeps * dt;
        for (long s = 0; s < substeps; ++s) sim.step(u.rotor_speeds, dt);
    }
    result.rms_tracking_error = std::sqrt(error_sq_sum / static_cast<double>(control_steps + 1));
    result.success = !result.ground_contact_time;
    for (const GraspJudge& j : judges) {
        result.grasps.push_back(j.event());
        result.success = result.success && j.event().success;
    }
    return result;
}

SimulationResult simulate_plan(const GraspPlan& plan, const VehicleParams& vehicle, const GripperParams& gripper,
                               const SimulationOptions& options) {
    return simulate_mission(std::vector<GraspPlan>{plan}, vehicle, gripper, options);
}

}  // namespace aerograsp
