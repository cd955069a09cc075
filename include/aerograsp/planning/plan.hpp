// The compound trajectory of Problem 1: transfer in, gripper closure, transfer out.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Dense>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/maneuvers/maneuver.hpp"
#include "aerograsp/transfer/transfer.hpp"

namespace aerograsp {

/// The three phases of a plan (docs/files.md names: transfer_in, grasp, transfer_out).
enum class Phase { TransferIn, Grasp, TransferOut };
std::string to_string(Phase phase);

/// Whether the gripper closes on the target (grasp) or opens to let it go (release).
enum class GripperAction { Grasp, Release };

/// Known target motion: O_T(t) = position + velocity (t - reference_time), valid over
/// [window_start, window_end]. Free timing knows it only during the grasp.
struct KnownTargetMotion {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, at reference_time
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s
    double reference_time = 0.0;                         ///< s
    double window_start = 0.0, window_end = 0.0;         ///< s
    Eigen::Vector3d position_at(double t) const { return position + velocity * (t - reference_time); }
};

/// One continuous flat trajectory made of a transfer, a maneuver and a transfer, in
/// absolute time: [start_time, end_time] with the grasp on [grasp_start_time,
/// grasp_end_time]. Position is C^3 across the phase boundaries (the transfers meet the
/// maneuver's end states up to jerk) and the yaw is continuous (the maneuver's yaw is
/// shifted by the 2 pi k the transfer-in unwrapping chose).
class GraspPlan {
public:
    GraspPlan(double start_time, TransferTrajectory transfer_in, std::shared_ptr<const GraspManeuver> maneuver,
              TransferTrajectory transfer_out, GripperAction action = GripperAction::Grasp,
              std::optional<KnownTargetMotion> known_target = std::nullopt);

    double start_time() const { return start_time_; }
    double grasp_start_time() const { return maneuver_->start_time(); }
    double grasp_end_time() const { return maneuver_->end_time(); }
    double end_time() const { return grasp_end_time() + transfer_out_.duration(); }
    double total_time() const { return end_time() - start_time_; }
    double transfer_in_duration() const { return transfer_in_.duration(); }
    double grasp_duration() const { return maneuver_->duration(); }
    double transfer_out_duration() const { return transfer_out_.duration(); }

    /// Flat outputs at t in [start_time, end_time] (InvalidParameter "t" outside). At a
    /// phase boundary the later phase answers.
    FlatState flat_state(double t) const;
    Phase phase(double t) const;
    /// 0 = open ... 1 = closed: a grasp closes linearly over T_g^min from the grasp start
    /// and stays closed; a release opens the same way.
    double gripper_closure(double t) const;
    /// O_T(t) where the target's motion is known at t (the grasp phase, or the known
    /// window of fixed timing), else nullopt.
    std::optional<Eigen::Vector3d> target_position(double t) const;

    const TransferTrajectory& transfer_in() const { return transfer_in_; }
    const GraspManeuver& maneuver() const { return *maneuver_; }
    const TransferTrajectory& transfer_out() const { return transfer_out_; }
    GripperAction action() const { return action_; }
    /// Yaw added to the maneuver's own yaw output (a multiple of 2 pi).
    double maneuver_yaw_offset() const { return yaw_offset_; }

private:
    double start_time_;
    TransferTrajectory transfer_in_;
    std::shared_ptr<const GraspManeuver> maneuver_;
    TransferTrajectory transfer_out_;
    GripperAction action_;
    std::optional<KnownTargetMotion> known_target_;
    double yaw_offset_;
};

}  // namespace aerograsp
