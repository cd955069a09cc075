// Sampling a plan into the columns of the trajectory.csv of docs/files.md.
#pragma once

#include <Eigen/Dense>

#include "aerograsp/model/gripper.hpp"
#include "aerograsp/planning/plan.hpp"
#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

/// Every column of trajectory.csv, one row per sample, all derived from the same flat
/// outputs through flat_to_full_state. Rows: one per 1/rate from the start, plus one at
/// every phase boundary and at the final time.
struct PlanSamples {
    Eigen::VectorXd time;            ///< s
    Eigen::VectorXi phase;           ///< static_cast<int>(Phase)
    Eigen::MatrixXd flat;            ///< N x 15: position, velocity, acceleration, jerk, snap (W)
    Eigen::MatrixXd yaw;             ///< N x 3: yaw, yaw rate, yaw acceleration
    Eigen::MatrixXd quaternion;      ///< N x 4: qw, qx, qy, qz of R (qw >= 0)
    Eigen::MatrixXd body_rates;      ///< N x 3: p, q, r (B)
    Eigen::VectorXd thrust;          ///< N, u1
    Eigen::MatrixXd torque;          ///< N x 3: u2, u3, u4
    Eigen::MatrixXd rotor_speeds;    ///< N x 4: w1..w4
    Eigen::MatrixXd gripper;         ///< N x 3: O_G in W
    Eigen::MatrixXd target;          ///< N x 3: O_T in W (zeros where target_known is 0)
    Eigen::VectorXi target_known;    ///< 1 where the target motion is known
    Eigen::VectorXd gripper_closure; ///< N, 0 open ... 1 closed
};

/// The highest sample rate a plan is written at, Hz: 50 x the 200 Hz default, and 10 rows per
/// millisecond of flight already; beyond it a long plan's rows would not fit in memory.
inline constexpr double kMaxSampleRate = 10000.0;

/// The sample times of a plan: k / rate from the start, the phase boundaries and the end.
/// Throws InvalidParameter unless 0 < rate <= kMaxSampleRate.
Eigen::VectorXd plan_sample_times(const GraspPlan& plan, double rate);

/// Samples the plan at `rate` (Hz, in (0, kMaxSampleRate]). Throws InvalidParameter on a bad rate.
PlanSamples sample_plan(const GraspPlan& plan, const VehicleParams& vehicle, const GripperParams& gripper,
                        double rate);

}  // namespace aerograsp
