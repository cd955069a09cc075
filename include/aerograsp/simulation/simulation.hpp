// Closed-loop physical simulation of a plan (or a mission of several): the geometric
// controller tracks the planned flat trajectory on the simulated vehicle, the gripper
// closes or opens on schedule and every grasp is judged against the moving target.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "aerograsp/simulation/controller.hpp"
#include "aerograsp/planning/plan.hpp"
#include "aerograsp/simulation/simulator.hpp"

namespace aerograsp {

/// Standard deviations of the white measurement noise the controller sees.
struct SensorNoise {
    double position = 0.002;      ///< m
    double velocity = 0.005;      ///< m/s
    double attitude = 0.0035;     ///< rad (about 0.2 deg, per axis)
    double angular_rate = 0.005;  ///< rad/s
    void validate() const;
};

/// The fastest physics step rate, Hz: 100 x the default; beyond it a plan's simulation runs for
/// hours without being any more exact (RK4's error at 1 kHz is already far below the model's).
inline constexpr double kMaxPhysicsRate = 100000.0;
/// The longest hold after the plan, s: ten minutes of hover; beyond it the recorded rows would
/// not fit in memory.
inline constexpr double kMaxHoldTime = 600.0;

/// Every option of the closed-loop simulation (SI units).
struct SimulationOptions {
    double physics_rate = 1000.0;  ///< Hz, RK4 steps of eq. (2)-(3); in [500, kMaxPhysicsRate]
    double control_rate = 1000.0;  ///< Hz, controller updates (zero-order hold); divides physics_rate
    double record_rate = 200.0;    ///< Hz of the recorded time series; divides control_rate
    SimulatorOptions model;        ///< motor lag, mass/inertia mismatch, wind gust
    bool sensor_noise = false;     ///< add `noise` to what the controller measures
    SensorNoise noise;
    unsigned seed = 1;             ///< of the noise generator: runs are reproducible
    /// Controller gains; unset: GeometricControllerGains::for_vehicle(vehicle).
    std::optional<GeometricControllerGains> gains;
    /// Allocation at the rotor limits, anti-windup and the optional feed-forward (drag and
    /// motor lag the controller assumes; independent of `model`, the true vehicle).
    ControllerOptions controller;
    double capture_position_tolerance = 0.02;  ///< m: grasp succeeds within this ...
    double capture_velocity_tolerance = 0.10;  ///< m/s: ... and this, for the whole closure
    double payload_mass = 0.0;     ///< kg carried after a successful grasp, dropped at a release
    double hold_time = 1.0;        ///< s simulated after the end on the final setpoint (hover goals); <= kMaxHoldTime
    /// Height of the ground plane in W (m; the scenario's limits.ground). A flight whose
    /// centre O_B goes below it, or whose gripper O_G does outside a closure (where O_G is
    /// at the target), has touched the ground: it fails whatever its grasps did.
    double ground = 0.0;
    void validate() const;         ///< InvalidParameter ("simulation.<name>") on a bad value
};

/// One closure (grasp) or opening (release) and whether the gripper stayed on the target.
struct GraspEvent {
    int task = 0;
    GripperAction action = GripperAction::Grasp;
    double start_time = 0.0, end_time = 0.0;  ///< s: [t_g, t_g + T_g^min]
    bool success = false;
    double max_position_error = 0.0;  ///< m, |O_G - O_T| over the closure
    double max_velocity_error = 0.0;  ///< m/s
};

/// Time series at record_rate (N rows).
struct SimulationRecord {
    Eigen::VectorXd time;                  ///< s
    Eigen::VectorXi task, phase;           ///< index of the task; static_cast<int>(Phase)
    Eigen::MatrixXd position, velocity;    ///< true, W (N x 3)
    Eigen::MatrixXd quaternion;            ///< true attitude, wxyz (N x 4)
    Eigen::MatrixXd omega;                 ///< true body rates (N x 3)
    Eigen::MatrixXd reference_position, reference_velocity;  ///< commanded (N x 3)
    Eigen::VectorXd reference_yaw;         ///< commanded yaw
    Eigen::MatrixXd rotor_speeds;          ///< actual (N x 4)
    Eigen::MatrixXd rotor_commands;        ///< commanded after saturation (N x 4)
    Eigen::VectorXi saturated;             ///< 1 when the allocation clamped a rotor
    Eigen::MatrixXd gripper;               ///< O_G, true (N x 3)
    Eigen::MatrixXd target;                ///< O_T of the current task's target/carrier (N x 3)
    Eigen::VectorXd closure;               ///< 0 open ... 1 closed
};

struct SimulationResult {
    SimulationRecord record;
    std::vector<GraspEvent> grasps;  ///< one per task
    bool success = false;            ///< every grasp and release succeeded, and no ground contact
    double max_tracking_error = 0.0;  ///< m, max |r - r_d| over the whole flight
    double rms_tracking_error = 0.0;  ///< m
    double saturation_time = 0.0;     ///< s spent with at least one rotor saturated
    double min_body_height = 0.0;     ///< m, min z(O_B) - ground over the flight
    double min_gripper_height = 0.0;  ///< m, min z(O_G) - ground outside the closures
    /// s, when the vehicle first touched the ground (see SimulationOptions::ground); the
    /// flight then fails (success false).
    std::optional<double> ground_contact_time;
};

/// Simulates the plans of a mission flown back to back (each starts where and when the
/// previous one ends). The vehicle starts exactly on the first plan's start state.
/// Throws InvalidParameter on bad options or a mission whose plans are not contiguous.
SimulationResult simulate_mission(const std::vector<GraspPlan>& mission, const VehicleParams& vehicle,
                                  const GripperParams& gripper, const SimulationOptions& options = {});

/// simulate_mission of a single plan.
SimulationResult simulate_plan(const GraspPlan& plan, const VehicleParams& vehicle, const GripperParams& gripper,
                               const SimulationOptions& options = {});

}  // namespace aerograsp
