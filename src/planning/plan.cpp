#include "aerograsp/planning/plan.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "aerograsp/errors.hpp"

namespace aerograsp {

std::string to_string(Phase phase) {
    switch (phase) {
        case Phase::TransferIn: return "transfer_in";
        case Phase::Grasp: return "grasp";
        case Phase::TransferOut: return "transfer_out";
    }
    return "unknown";
}

GraspPlan::GraspPlan(double start_time, TransferTrajectory transfer_in, std::shared_ptr<const GraspManeuver> maneuver,
                     TransferTrajectory transfer_out, GripperAction action,
                     std::optional<KnownTargetMotion> known_target)
    : start_time_(start_time),
      transfer_in_(std::move(transfer_in)),
      maneuver_(std::move(maneuver)),
      transfer_out_(std::move(transfer_out)),
      action_(action),
      known_target_(std::move(known_target)) {
    if (!maneuver_) throw InvalidParameter("maneuver", "must not be null");
    const double gap = std::abs(start_time_ + transfer_in_.duration() - maneuver_->start_time());
    if (gap > 1e-9 * std::max(1.0, std::abs(start_time_))) {
        std::ostringstream msg;
        msg << "the grasp must start when the transfer in ends (" << start_time_ + transfer_in_.duration()
            << " s), got " << maneuver_->start_time() << " s";
        throw InvalidParameter("maneuver.start_time", msg.str());
    }
    yaw_offset_ = transfer_in_.goal_state().yaw - maneuver_->start_flat_state().yaw;
}

Phase GraspPlan::phase(double t) const {
    if (t < grasp_start_time()) return Phase::TransferIn;
    if (t < grasp_end_time()) return Phase::Grasp;
    return Phase::TransferOut;
}

FlatState GraspPlan::flat_state(double t) const {
    require_finite(t, "t");
    constexpr double kSlack = 1e-9;
    if (t < start_time_ - kSlack || t > end_time() + kSlack) {
        std::ostringstream msg;
        msg << "must lie in the plan [" << start_time_ << ", " << end_time() << "] s, got " << t;
        throw InvalidParameter("t", msg.str());
    }
    switch (phase(t)) {
        case Phase::TransferIn: return transfer_in_.evaluate(std::max(t - start_time_, 0.0));
        case Phase::Grasp: {
            FlatState s = maneuver_->flat_state(t);
            s.yaw += yaw_offset_;
            return s;
        }
        case Phase::TransferOut: break;
    }
    return transfer_out_.evaluate(std::min(t - grasp_end_time(), transfer_out_.duration()));
}

double GraspPlan::gripper_closure(double t) const {
    const double closing = std::clamp((t - grasp_start_time()) / maneuver_->gripper().grasp_time_min, 0.0, 1.0);
    return action_ == GripperAction::Grasp ? closing : 1.0 - closing;
}

std::optional<Eigen::Vector3d> GraspPlan::target_position(double t) const {
    if (known_target_ && t >= known_target_->window_start && t <= known_target_->window_end)
        return known_target_->position_at(t);
    if (t >= grasp_start_time() && t <= grasp_end_time()) return maneuver_->target_position(t);
    return std::nullopt;
}

}  // namespace aerograsp
