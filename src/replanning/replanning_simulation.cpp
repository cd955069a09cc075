#include "aerograsp/replanning/replanning_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "aerograsp/simulation/controller.hpp"
#include "aerograsp/errors.hpp"
#include "aerograsp/simulation/simulator.hpp"

namespace aerograsp {
namespace {

void require_finite_vector(const Eigen::Vector3d& v, const std::string& field) {
    for (int i = 0; i < 3; ++i) require_finite(v[i], field);
}

void require_rate(double rate, double control_rate, const std::string& field) {
    require_finite(rate, field);
    if (!(rate > 0.0)) throw InvalidParameter(field, "must be > 0");
    if (rate > control_rate) throw InvalidParameter(field, "must be <= simulation.control_rate");
}

Eigen::Vector3d gaussian(std::mt19937& rng, double sigma) {
    if (!(sigma > 0.0)) return Eigen::Vector3d::Zero();
    std::normal_distribution<double> n(0.0, sigma);
    return {n(rng), n(rng), n(rng)};
}

// What the vehicle's controller measures: the true state plus white noise (as
// simulate_plan's sensor; the attitude is perturbed by a small rotation so it stays one).
RigidBodyState measure_vehicle(const RigidBodyState& x, const SimulationOptions& o, std::mt19937& rng) {
    if (!o.sensor_noise) return x;
    RigidBodyState m = x;
    m.position += gaussian(rng, o.noise.position);
    m.velocity += gaussian(rng, o.noise.velocity);
    const Eigen::Vector3d tilt = gaussian(rng, o.noise.attitude);
    if (tilt.norm() > 0.0) m.attitude = x.attitude * Eigen::AngleAxisd(tilt.norm(), tilt.normalized()).toRotationMatrix();
    m.omega += gaussian(rng, o.noise.angular_rate);
    return m;
}

// The reference: the current plan, then (hovering goal) its final setpoint held.
struct Reference {
    FlatState state;
    double end_time;  // when the run ends for this plan
};

// The replanner's flown reference (its plans blended) while the current plan lasts.
Reference reference_at(const Replanner& replanner, double t, double hold_time) {
    const GraspPlan& plan = replanner.plan();
    FlatState final_state = plan.flat_state(plan.end_time());
    const bool hovering = final_state.velocity.norm() < 1e-9 && final_state.acceleration.norm() < 1e-9 &&
                          final_state.jerk.norm() < 1e-9 && std::abs(final_state.yaw_rate) < 1e-9;
    const double end = plan.end_time() + (hovering ? hold_time : 0.0);
    if (t <= plan.end_time()) return {replanner.reference(t), end};
    final_state.snap.setZero();
    final_state.yaw_acc = 0.0;
    return {final_state, end};
}

// Size of the jump between two references: the largest change of r..r''' and yaw, yaw rate.
double reference_jump(const FlatState& a, const FlatState& b) {
    return std::max({(a.position - b.position).norm(), (a.velocity - b.velocity).norm(),
                     (a.acceleration - b.acceleration).norm(), (a.jerk - b.jerk).norm(), std::abs(a.yaw - b.yaw),
                     std::abs(a.yaw_rate - b.yaw_rate)});
}

// Judges the closure of the plan being flown against the true target. Nothing is observed
// before the grasp starts, and from then on the plan is committed, so the window observed
// is the one of the plan finally flown.
class TrueTargetJudge {
public:
    TrueTargetJudge(double position_tolerance, double velocity_tolerance, double closure_time)
        : position_tolerance_(position_tolerance), velocity_tolerance_(velocity_tolerance), closure_(closure_time) {
        event_.success = true;
    }
    void observe(const GraspPlan& plan, double t, const Eigen::Vector3d& position_error,
                 const Eigen::Vector3d& velocity_error) {
        event_.action = plan.action();
        event_.start_time = plan.grasp_start_time();
        event_.end_time = plan.grasp_start_time() + closure_;
        if (t < event_.start_time - 1e-12 || t > event_.end_time + 1e-12) return;
        observed_ = true;
        event_.max_position_error = std::max(event_.max_position_error, position_error.norm());
        event_.max_velocity_error = std::max(event_.max_velocity_error, velocity_error.norm());
        if (position_error.norm() > position_tolerance_ || velocity_error.norm() > velocity_tolerance_)
            event_.success = false;
    }
    bool closed(double t) const { return observed_ && t > event_.end_time + 1e-12; }
    GraspEvent event() const {
        GraspEvent e = event_;
        e.success = e.success && observed_;  // a run that never reached the closure did not grasp
        return e;
    }

private:
    double position_tolerance_, velocity_tolerance_, closure_;
    bool observed_ = false;
    GraspEvent event_;
};

struct RecordRow {
    double t;
    int phase;
    Eigen::Vector3d position, velocity, reference, gripper, target, estimated_position, estimated_velocity;
    double closure;
    int saturated;
};

ReplanningRecord pack(const std::vector<RecordRow>& rows) {
    const auto n = static_cast<Eigen::Index>(rows.size());
    ReplanningRecord r;
    r.time.resize(n);
    r.phase.resize(n);
    r.closure.resize(n);
    r.saturated.resize(n);
    for (Eigen::MatrixXd* m : {&r.position, &r.velocity, &r.reference_position, &r.gripper, &r.target,
                               &r.estimated_position, &r.estimated_velocity})
        m->resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        const RecordRow& w = rows[static_cast<std::size_t>(i)];
        r.time[i] = w.t;
        r.phase[i] = w.phase;
        r.closure[i] = w.closure;
        r.saturated[i] = w.saturated;
        r.position.row(i) = w.position.transpose();
        r.velocity.row(i) = w.velocity.transpose();
        r.reference_position.row(i) = w.reference.transpose();
        r.gripper.row(i) = w.gripper.transpose();
        r.target.row(i) = w.target.transpose();
        r.estimated_position.row(i) = w.estimated_position.transpose();
        r.estimated_velocity.row(i) = w.estimated_velocity.transpose();
    }
    return r;
}

long steps_per(double rate, double control_rate) { return std::max(1L, std::lround(control_rate / rate)); }

// Fuses one noisy measurement of the true target taken at t.
void measure_target(TargetEstimator& estimator, const TargetTruth& truth, double t, double sigma, std::mt19937& rng) {
    estimator.predict(std::max(0.0, t - estimator.time()));
    estimator.update(truth.position_at(t) + gaussian(rng, sigma));
}

}  // namespace

Eigen::Vector3d TargetTruth::position_at(double t) const {
    if (t <= change_time) return position + velocity * (t - time);
    return position + velocity * (change_time - time) + (velocity + velocity_change) * (t - change_time);
}

Eigen::Vector3d TargetTruth::velocity_at(double t) const {
    return t < change_time ? velocity : Eigen::Vector3d(velocity + velocity_change);
}

void TargetTruth::validate() const {
    require_finite_vector(position, "truth.position");
    require_finite_vector(velocity, "truth.velocity");
    require_finite(time, "truth.time");
    require_finite_vector(velocity_change, "truth.velocity_change");
    if (std::isnan(change_time) || change_time == -std::numeric_limits<double>::infinity())
        throw InvalidParameter("truth.change_time", "must be a time or +inf");
}

TargetTruth target_truth_from_plan(const GraspPlan& plan, const Eigen::Vector3d& true_velocity) {
    require_finite_vector(true_velocity, "true_velocity");
    const TargetMotion& planned = plan.maneuver().target();
    TargetTruth truth;
    truth.time = plan.start_time();
    truth.position = planned.position - planned.velocity * (plan.grasp_start_time() - plan.start_time());
    truth.velocity = true_velocity;
    return truth;
}

void ReplanningSimulationOptions::validate() const {
    simulation.validate();
    estimator.validate();
    replanner.validate();
    require_rate(measurement_rate, simulation.control_rate, "replanning.measurement_rate");
    require_rate(replan_rate, simulation.control_rate, "replanning.replan_rate");
    require_finite(measurement_noise, "replanning.measurement_noise");
    if (measurement_noise < 0.0) throw InvalidParameter("replanning.measurement_noise", "must be >= 0");
}

ReplanningSimulationResult simulate_with_replanning(const GraspProblem& problem, const PlanResult& initial,
                                                    const TargetTruth& truth, const ReplanningSimulationOptions& o) {
    o.validate();
    truth.validate();
    Replanner replanner(problem, initial, o.replanner);  // validates problem and initial
    const SimulationOptions& so = o.simulation;
    const VehicleParams& vehicle = problem.vehicle;
    const GraspPlan& first = replanner.plan();
    const double t0 = first.start_time();

    // The filter starts from the plan's own belief about the target.
    const TargetMotion& believed = first.maneuver().target();
    TargetEstimator estimator(o.estimator, t0, believed.position - believed.velocity * (first.grasp_start_time() - t0),
                              believed.velocity);
    std::mt19937 target_rng(o.seed), vehicle_rng(so.seed);

    const FullState x0 = flat_to_full_state(first.flat_state(t0), vehicle);
    QuadrotorSimulator sim(vehicle, so.model, RigidBodyState{x0.position, x0.velocity, x0.attitude, x0.omega},
                           x0.rotor_speeds, t0);
    const GeometricController controller(vehicle, so.gains.value_or(GeometricControllerGains::for_vehicle(vehicle)),
                                         so.controller);
    const double lead = so.controller.motor_time_constant;
    TrueTargetJudge judge(so.capture_position_tolerance, so.capture_velocity_tolerance, problem.gripper.grasp_time_min);

    const double dt = 1.0 / so.physics_rate;
    const long substeps = steps_per(so.control_rate, so.physics_rate);
    const double h = substeps * dt;  // control period
    const long measure_every = steps_per(o.measurement_rate, so.control_rate);
    const long replan_every = steps_per(o.replan_rate, so.control_rate);
    const long record_every = steps_per(so.record_rate, so.control_rate);
    // A generous cap: the plan may grow by re-planning, but never beyond ten times its length.
    const long max_steps = static_cast<long>(std::ceil(10.0 * (first.total_time() + so.hold_time + 1.0) / h));

    ReplanningSimulationResult result;
    std::vector<RecordRow> rows;
    Eigen::Vector3d integral = Eigen::Vector3d::Zero();
    double error_sq_sum = 0.0;
    long k = 0;
    bool payload_added = false;
    for (;; ++k) {
        const double t = t0 + static_cast<double>(k) * h;
        if (k % measure_every == 0) measure_target(estimator, truth, t, o.measurement_noise, target_rng);
        if (o.replanning && k > 0 && k % replan_every == 0 && t + o.replanner.latency <= replanner.plan().end_time() &&
            replanner.plan().phase(t) == Phase::TransferIn) {
            const double start = t + o.replanner.latency;  // where an adopted plan takes over
            const FlatState before = replanner.reference(start);
            result.replans.push_back(replanner.replan(t, estimator.estimate()));
            if (result.replans.back().decision == ReplanDecision::Adopted) {
                const FlatState after = replanner.reference(start);
                result.max_reference_jump = std::max(result.max_reference_jump, reference_jump(before, after));
                result.max_snap_jump = std::max({result.max_snap_jump, (after.snap - before.snap).norm(),
                                                 std::abs(after.yaw_acc - before.yaw_acc)});
            }
        }
        const GraspPlan& plan = replanner.plan();
        const Reference ref = reference_at(replanner, t, so.hold_time);
        const RigidBodyState& x = sim.state();
        const RigidBodyState measured = measure_vehicle(x, so, vehicle_rng);
        const std::optional<FlatState> ahead =
            lead > 0.0 ? std::optional<FlatState>(reference_at(replanner, t + lead, so.hold_time).state) : std::nullopt;
        const ControlOutput u = controller.compute(measured, ref.state, integral, ahead);
        integral = controller.integrate_position_error(integral, measured.position - ref.state.position, h, u);

        const double track = (x.position - ref.state.position).norm();
        result.max_tracking_error = std::max(result.max_tracking_error, track);
        error_sq_sum += track * track;
        const Eigen::Vector3d o_g = problem.gripper.position_world(x.position, x.attitude);
        const Eigen::Vector3d v_g = problem.gripper.velocity_world(x.velocity, x.attitude, x.omega);
        judge.observe(plan, t, o_g - truth.position_at(t), v_g - truth.velocity_at(t));
        if (!payload_added && judge.closed(t) && judge.event().success && so.payload_mass > 0.0) {
            sim.add_payload(so.payload_mass);  // the payload joins once the gripper has closed on it
            payload_added = true;
        }
        if (k % record_every == 0) {
            const TargetEstimate now = estimator.estimate_at(t);  // the last estimate, predicted to t
            rows.push_back({t, static_cast<int>(plan.phase(std::min(t, plan.end_time()))), x.position, x.velocity,
                            ref.state.position, o_g, truth.position_at(t), now.position, now.velocity,
                            plan.gripper_closure(t), u.saturated ? 1 : 0});
        }
        if (t >= ref.end_time - 1e-9 || k >= max_steps) break;
        if (u.saturated) result.saturation_time += h;
        for (long s = 0; s < substeps; ++s) sim.step(u.rotor_speeds, dt);
    }
    result.record = pack(rows);
    result.rms_tracking_error = std::sqrt(error_sq_sum / static_cast<double>(k + 1));
    result.grasp = judge.event();
    result.success = result.grasp.success;
    result.final_plan = replanner.plan();
    return result;
}

}  // namespace aerograsp
