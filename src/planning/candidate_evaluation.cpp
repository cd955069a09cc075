#include "planning/candidate_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <sstream>
#include <vector>

#include "aerograsp/errors.hpp"
#include "aerograsp/planning/plan_envelope.hpp"
#include "aerograsp/maneuvers/horizontal_maneuver.hpp"
#include "aerograsp/maneuvers/vertical_maneuver.hpp"
#include "transfer/duration_search.hpp"

namespace aerograsp::detail {
namespace {

std::string format_seconds(double t) {
    std::ostringstream s;
    s << t << " s";
    return s.str();
}

Evaluation infeasible(std::string reason, double violation) {
    Evaluation e;
    e.reason = std::move(reason);
    e.cost = kInfeasibleCost * (1.0 + std::min(std::max(violation, 0.0), 10.0));
    return e;
}

// How far an infeasible transfer stays from feasible (the least violation its scan met),
// so that the search sees a slope back towards feasibility (issue 10, item 6).
double transfer_violation(const TransferResult& r) {
    return std::isfinite(r.max_violation) && r.max_violation > 0.0 ? r.max_violation : 1.0;
}

// Rotor-speed violation of a maneuver, normalized as in feasibility.hpp.
double maneuver_violation(const GraspManeuver& m) {
    const Eigen::Vector2d r = m.rotor_speed_range();
    const VehicleParams& v = m.vehicle();
    return std::max((r[1] - v.rotor_speed_max) / v.rotor_speed_max, (v.rotor_speed_min - r[0]) / v.rotor_speed_min);
}

// The closure inside the envelope, or why not.
std::string closure_outside(const GraspManeuver& m, const FlightLimits& limits, const Eigen::Vector3d& offset,
                            double* violation) {
    EnvelopeOptions o;
    o.samples_per_piece = 32;  // one piece for the whole closure
    o.stop_at_first_violation = true;
    const EnvelopeReport r = check_closure_envelope(m, limits, offset, o);
    if (r.feasible) return {};
    *violation = r.max_violation;
    if (r.binding == EnvelopeQuantity::GripperHeight)
        return "maneuver: the target is below the ground during the closure (limits.ground)";
    return "maneuver: the closure leaves the flight envelope (binding limit: " + r.binding_limit() + ")";
}

}  // namespace

bool is_horizontal(ManeuverKind kind) { return kind != ManeuverKind::Vertical; }

std::shared_ptr<GraspManeuver> make_maneuver(const GraspProblem& p, ManeuverKind kind, const ManeuverParameters& q,
                                             double start_time, const TargetMotion& target) {
    if (is_horizontal(kind)) {
        const int sign = kind == ManeuverKind::HorizontalCW ? -1 : 1;
        return std::make_shared<HorizontalCircularManeuver>(p.vehicle, p.gripper, q.zeta_g, q.xi_g, sign,
                                                            q.grasp_duration, start_time, target);
    }
    return std::make_shared<VerticalCircularManeuver>(p.vehicle, p.gripper, q.zeta_g, q.xi_g, q.xi_dot_g,
                                                      q.grasp_duration, start_time, target);
}

TransferOptions into_closure(TransferOptions o) {
    if (o.envelope) o.envelope->approach = true;
    return o;
}

FlatState shifted(FlatState s, const Eigen::Vector3d& offset, double yaw_offset) {
    s.position += offset;
    s.yaw += yaw_offset;
    return s;
}

CandidateEvaluator::CandidateEvaluator(const GraspProblem& problem, ManeuverKind kind, const TransferOptions& transfer)
: p_(problem), kind_(kind), transfer_(transfer) {
    transfer_.envelope = TransferEnvelope{problem.limits, problem.gripper.offset_body()};
}

Evaluation CandidateEvaluator::operator()(const ManeuverParameters& q) const {
    try {
        return p_.target.timing == TargetTiming::Free ? evaluate_free(q) : evaluate_fixed(q);
    } catch (const Error& e) {  // a maneuver outside its admissible set, a singular state
        return infeasible(std::string("maneuver: ") + e.what(), 1.0);
    }
}

Evaluation CandidateEvaluator::evaluate_free(const ManeuverParameters& q) const {
    const TargetMotion target{p_.target.position, p_.target.velocity};
    const std::shared_ptr<GraspManeuver> m = make_maneuver(p_, kind_, q, 0.0, target);
    if (const double mv = maneuver_violation(*m); mv > 0.0)
        return infeasible("maneuver: rotor speeds leave [w_min, w_max] during the grasp", mv);
    double ev = 0.0;
    if (std::string why = closure_outside(*m, p_.limits, Eigen::Vector3d::Zero(), &ev); !why.empty())
        return infeasible(std::move(why), ev);
    TransferResult in = plan_transfer(p_.start, m->start_flat_state(), p_.vehicle, into_closure(transfer_));
    if (!in.feasible()) return infeasible("transfer in: " + in.reason, transfer_violation(in));
    TransferResult out = plan_transfer(m->end_flat_state(), p_.goal, p_.vehicle, transfer_);
    if (!out.feasible()) return infeasible("transfer out: " + out.reason, transfer_violation(out));
    return assemble(q, target, *m, std::move(*in.trajectory), std::move(*out.trajectory), out.shape, in.duration);
}

Evaluation CandidateEvaluator::evaluate_fixed(const ManeuverParameters& q) const {
    const TargetSpec& tg = p_.target;
    const TargetMotion at_reference{tg.position, tg.velocity};
    const std::shared_ptr<GraspManeuver> m0 = make_maneuver(p_, kind_, q, 0.0, at_reference);
    if (const double mv = maneuver_violation(*m0); mv > 0.0)
        return infeasible("maneuver: rotor speeds leave [w_min, w_max] during the grasp", mv);
    const double lo = std::max(tg.window_start - p_.start_time, transfer_.duration_min);
    const double hi = std::min(tg.window_end - q.grasp_duration - p_.start_time, transfer_.duration_max);
    if (!(lo < hi))
        return infeasible("timing: the grasp of " + format_seconds(q.grasp_duration) +
                              " does not fit in the target window after the start",
                          (lo - hi) / std::max(q.grasp_duration, 1e-3));
    // The maneuver starts where the target is at t_g = t_0 + T: a goal drifting with T.
    TransferOptions window = into_closure(transfer_);
    window.duration_min = lo;
    window.duration_max = hi;
    const FlatState goal_at_zero = shifted(m0->start_flat_state(), tg.velocity * (p_.start_time - tg.reference_time));
    TransferResult in = plan_transfer_to_drifting_goal(p_.start, goal_at_zero, tg.velocity, p_.vehicle, window);
    if (!in.feasible())
        return infeasible("transfer in: no duration reaches the target inside its window within the " +
                              (in.binding.empty() || in.binding == "rotor speeds" ? std::string("rotor bounds")
                                                                                  : "envelope (binding limit: " +
                                                                                        in.binding + ")"),
                          transfer_violation(in));
    const Eigen::Vector3d shift = tg.velocity * (p_.start_time + in.duration - tg.reference_time);
    const TargetMotion target{tg.position + shift, tg.velocity};
    double ev = 0.0;
    if (std::string why = closure_outside(*m0, p_.limits, shift, &ev); !why.empty())
        return infeasible(std::move(why), ev);
    TransferResult out = plan_transfer(shifted(m0->end_flat_state(), shift), p_.goal, p_.vehicle, transfer_);
    if (!out.feasible()) return infeasible("transfer out: " + out.reason, transfer_violation(out));
    return assemble(q, target, *m0, std::move(*in.trajectory), std::move(*out.trajectory), out.shape, in.duration);
}

Evaluation CandidateEvaluator::assemble(const ManeuverParameters& q, const TargetMotion& target,
                                    const GraspManeuver& m, TransferTrajectory&& in, TransferTrajectory&& out,
                                    const TransferShape& out_shape, double transfer_in_duration) const {
    Evaluation e;
    e.feasible = true;
    e.transfer_in_duration = transfer_in_duration;
    e.cost = transfer_in_duration + m.duration() + out.duration();
    e.kind = kind_;
    e.parameters = q;
    e.target = target;
    e.transfer_in.emplace(std::move(in));
    e.transfer_out.emplace(std::move(out));
    e.transfer_out_shape = out_shape;
    return e;
}

std::optional<Evaluation> polished_evaluation(const GraspProblem& p, ManeuverKind kind, const ManeuverParameters& q,
                                              const PlannerOptions& options) {
    if (options.polish_extra_control_points <= 0) return std::nullopt;
    TransferOptions richer = options.transfer;
    richer.extra_position_control_points = options.polish_extra_control_points;
    richer.extra_yaw_control_points = options.polish_extra_yaw_control_points;
    richer.max_rotor_acceleration = options.polish_max_rotor_acceleration;
    richer.bounded_extra_position_control_points = options.polish_bounded_extra_control_points;
    richer.max_end_angular_acceleration_jump = options.polish_max_end_angular_acceleration_jump;
    Evaluation e = CandidateEvaluator(p, kind, richer)(q);
    if (!e.feasible) return std::nullopt;
    return e;
}

bool inside_envelope(const GraspProblem& p, const Evaluation& e, const TransferOptions& transfer) {
    if (!e.feasible || !e.transfer_in || !e.transfer_out) return false;
    TransferOptions o = transfer;
    o.envelope = TransferEnvelope{p.limits, p.gripper.offset_body()};
    // The envelope alone: the transfers' own bounds (end jumps, rotor accelerations) were
    // certified by their solves, and the end jumps need the boundary states.
    o.max_end_angular_acceleration_jump = std::numeric_limits<double>::infinity();
    if (!within_envelope(*e.transfer_in, p.vehicle, into_closure(o), nullptr)) return false;
    if (!within_envelope(*e.transfer_out, p.vehicle, o, nullptr)) return false;
    // e.target is the target at t_g, fixed timing's shift included: the maneuver on it
    // is the one the evaluation checked with that shift as offset.
    const std::shared_ptr<GraspManeuver> m = make_maneuver(p, e.kind, e.parameters, 0.0, e.target);
    double violation = 0.0;
    return closure_outside(*m, p.limits, Eigen::Vector3d::Zero(), &violation).empty();
}

GraspPlan build_plan(const GraspProblem& p, Evaluation& e) {
    std::optional<KnownTargetMotion> known;
    if (p.target.timing == TargetTiming::Fixed)
        known = KnownTargetMotion{p.target.position, p.target.velocity, p.target.reference_time,
                                  p.target.window_start, p.target.window_end};
    const std::shared_ptr<GraspManeuver> m =
        make_maneuver(p, e.kind, e.parameters, p.start_time + e.transfer_in_duration, e.target);
    // The transfer in may have unwrapped the maneuver's start yaw by 2 pi k: the transfer
    // out then leaves from the maneuver's end yaw shifted by the same amount.
    const double yaw_offset = e.transfer_in->goal_state().yaw - m->start_flat_state().yaw;
    TransferTrajectory out(shifted(m->end_flat_state(), Eigen::Vector3d::Zero(), yaw_offset), p.goal,
                           e.transfer_out->duration(), e.transfer_out_shape);
    return GraspPlan(p.start_time, std::move(*e.transfer_in), m, std::move(out), p.action, known);
}

}  // namespace aerograsp::detail
