// Closed-loop simulation with online re-planning: the geometric controller tracks the
// replanner's current plan on the simulated vehicle, while the true target moves on its own
// (possibly changing velocity once), the estimator fuses noisy measurements of it and the
// replanner re-plans during the transfer in. The grasp is judged against the TRUE target,
// as simulate_plan judges it: O_G within the capture tolerances of O_T for the whole
// closure [t_g, t_g + T_g^min] of the plan finally flown.
//
// A re-plan called at t is planned from the flown reference at t + replanner.latency and
// flown from then on (latency 0: re-plans take no simulated time), blended in over
// replanner.blend_time. The
// replanner's deadline is wall-clock time: a run is reproducible bit for bit only when the
// deadline is never reached (the tests and the table of docs/replanning.md set it to 10 s).
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "aerograsp/planning/planner.hpp"
#include "aerograsp/replanning/replanner.hpp"
#include "aerograsp/simulation/simulation.hpp"
#include "aerograsp/replanning/target_estimator.hpp"

namespace aerograsp {

/// The true target motion: O_T(t) = position + velocity (t - time) until change_time, then
/// the velocity changes by velocity_change (the position stays continuous).
struct TargetTruth {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();         ///< m, at `time`
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();         ///< m/s, before change_time
    double time = 0.0;                                          ///< s
    double change_time = std::numeric_limits<double>::infinity();  ///< s (inf: never)
    Eigen::Vector3d velocity_change = Eigen::Vector3d::Zero();  ///< m/s, added at change_time
    Eigen::Vector3d position_at(double t) const;  ///< m
    Eigen::Vector3d velocity_at(double t) const;  ///< m/s (the later velocity at change_time)
    /// Throws InvalidParameter ("truth.<name>") on non-finite values (change_time may be +inf).
    void validate() const;
};

/// The truth that agrees with `plan`'s target at its start time in position (the plan's
/// O_T at t_g moved back to the start at the plan's target velocity) but moves at
/// `true_velocity` (m/s): the first estimate is right about where the target is and wrong
/// about its velocity by true_velocity - the planned velocity.
TargetTruth target_truth_from_plan(const GraspPlan& plan, const Eigen::Vector3d& true_velocity);

/// Options of simulate_with_replanning (SI units).
struct ReplanningSimulationOptions {
    /// The vehicle loop, as simulate_plan's: rates, model errors, vehicle sensor noise, gains,
    /// capture tolerances, payload, hold time.
    SimulationOptions simulation;
    TargetEstimatorOptions estimator;  ///< the filter (its r is what the filter assumes)
    ReplannerOptions replanner;
    double measurement_rate = 50.0;    ///< Hz of the target position measurements, > 0, <= control_rate
    double measurement_noise = 0.01;   ///< m, true standard deviation per axis of those measurements, >= 0
    double replan_rate = 50.0;         ///< Hz of re-plans (of simulated time), > 0, <= control_rate
    unsigned seed = 1;                 ///< of the target measurement noise (reproducible runs)
    bool replanning = true;            ///< false: fly the initial plan only (the baseline)
    /// Throws InvalidParameter ("replanning.<name>", "simulation.<name>", ...) on bad values.
    void validate() const;
};

/// Time series at the record rate (N rows, W frame).
struct ReplanningRecord {
    Eigen::VectorXd time;                       ///< s
    Eigen::VectorXi phase;                      ///< static_cast<int>(Phase) of the current plan
    Eigen::MatrixXd position, velocity;         ///< true O_B, m and m/s (N x 3)
    Eigen::MatrixXd reference_position;         ///< commanded, m (N x 3)
    Eigen::MatrixXd gripper;                    ///< true O_G, m (N x 3)
    Eigen::MatrixXd target;                     ///< true O_T, m (N x 3)
    Eigen::MatrixXd estimated_position;         ///< filter's O_T, m (N x 3)
    Eigen::MatrixXd estimated_velocity;         ///< filter's velocity, m/s (N x 3)
    Eigen::VectorXd closure;                    ///< 0 open ... 1 closed
    Eigen::VectorXi saturated;                  ///< 1 when the allocation clamped a rotor
};

struct ReplanningSimulationResult {
    ReplanningRecord record;
    GraspEvent grasp;                       ///< judged against the true target
    bool success = false;                   ///< the grasp succeeded
    std::vector<ReplanOutcome> replans;     ///< every replan call, in order
    std::optional<GraspPlan> final_plan;    ///< the plan flown at the end (always set)
    /// Largest jump of the reference (max over r, r', r'', r''' of the norm of the change, and
    /// of yaw and yaw rate) at the instants a new plan was adopted.
    double max_reference_jump = 0.0;
    /// Largest jump of the snap (norm of its change) and of the yaw acceleration at those
    /// instants: zero with ReplannerOptions::blend_time > 0.
    double max_snap_jump = 0.0;
    double max_tracking_error = 0.0;        ///< m, max |r - r_d|
    double rms_tracking_error = 0.0;        ///< m
    double saturation_time = 0.0;           ///< s with at least one rotor clamped
};

/// Flies `initial` (a feasible plan_grasp result for `problem`) from its start state with
/// re-planning (options.replanning) against the true target `truth`. The estimator starts
/// at the plan's start time with the plan's own target belief (position extrapolated to
/// the start, planned velocity). Throws InvalidParameter on bad input.
ReplanningSimulationResult simulate_with_replanning(const GraspProblem& problem, const PlanResult& initial,
                                                    const TargetTruth& truth,
                                                    const ReplanningSimulationOptions& options = {});

}  // namespace aerograsp
