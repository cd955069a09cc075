// Transfer trajectories between two flat states, and their minimum duration
// (Sec. IV-B, Algorithm 2, eq. 17).
//
// Position is a degree-4 B-spline, yaw a degree-2 B-spline, both clamped with uniform
// interior knots on [0, T]. The boundary conditions (r, r', r'', r''' and psi, psi' at both
// ends) fix the first and last 4 position control points and the first and last 2 yaw
// control points: on a clamped spline the k-th derivative at an end depends only on the
// k + 1 control points nearest it. With the minimal counts (8 and 4, the paper's choice)
// nothing else is free, so T alone selects the trajectory; with more control points the
// middle ones are free and can be optimized together with T to shorten it.
//
// In the normalized time s = t / T, d^k/dt^k = T^-k d^k/ds^k, so the boundary systems
// read M P = diag(1, T, T^2, T^3) b with a matrix M that does not depend on T: it is
// factorized once per (control point count), and the control points of any T cost a
// few small matrix products.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <utility>

#include <Eigen/Dense>

#include "aerograsp/transfer/bspline.hpp"
#include "aerograsp/model/feasibility.hpp"
#include "aerograsp/model/flatness.hpp"
#include "aerograsp/model/flight_limits.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"
#include "aerograsp/model/vehicle.hpp"

namespace aerograsp {

constexpr int kTransferPositionDegree = 4;       ///< n_r of the paper
constexpr int kTransferYawDegree = 2;            ///< n_psi of the paper
constexpr int kMinPositionControlPoints = 8;     ///< m_r fixed by r..r''' at both ends
constexpr int kMinYawControlPoints = 4;          ///< m_psi fixed by psi, psi' at both ends

/// The equivalent yaw yaw + 2 pi k closest to `reference` (rad). Transfers unwrap the goal
/// yaw this way so that they turn by at most pi, the short way round.
double unwrap_yaw_near(double yaw, double reference);

/// Control points beyond the minimal ones and the values of the free ones.
struct TransferShape {
    int position_control_points = kMinPositionControlPoints;  ///< m_r >= 8 (10)
    int yaw_control_points = kMinYawControlPoints;            ///< m_psi >= 4 (6)
    /// Offsets (m) of the m_r - 8 (m_r - 10) free position control points from their reference
    /// values, one column each; empty means zero. The reference is the least-squares fit
    /// of the minimal (8- or 10-point) spline of the same T, so zero offsets give nearly the
    /// minimal trajectory.
    Eigen::Matrix3Xd position_offsets;
    /// Offsets (rad) of the m_psi - 4 (m_psi - 6) free yaw control points, likewise; empty = zero.
    Eigen::VectorXd yaw_offsets;
    /// Interior knots of the position spline as fractions of T: m_r - 5 (m_r - 6 with
    /// snap-continuous ends: m_r - degree - 1) strictly increasing
    /// values in (0, 1); empty = uniform (the paper's). Free knots (TransferOptions::free_knots)
    /// give short pieces where the thrust changes fast. The reference points of the offsets
    /// are fitted on these knots.
    Eigen::VectorXd position_breaks;
    /// The transfer also meets the boundary states' snap and yaw_acc (position: r..r'''' at
    /// both ends, 5 fixed control points per end; yaw: psi, psi', psi'', 3 per end), so the
    /// body angular acceleration, hence the torque and the rotor speeds, are continuous where
    /// it meets a maneuver (TransferOptions::snap_continuous_ends). The splines are then one
    /// degree higher, position 5 and yaw 3, so that the snap and yaw_acc stay continuous inside
    /// too and the new end condition fixes only their value at the end, not a whole span (a
    /// degree-4 spline's snap is constant on each span: matching it would hold the maneuver's
    /// snap over the last span, a sixth of the transfer). Then m_r >= 10, m_psi >= 6 and the
    /// offsets are those of the m_r - 10 and m_psi - 6 free points.
    bool snap_continuous_ends = false;

    /// Spline degrees: 4 and 2 (the paper's), or 5 and 3 with snap-continuous ends.
    int position_degree() const { return snap_continuous_ends ? 5 : kTransferPositionDegree; }
    int yaw_degree() const { return snap_continuous_ends ? 3 : kTransferYawDegree; }
    /// Derivative orders each end fixes: 4 or 5 (position), 2 or 3 (yaw).
    int position_end_conditions() const { return snap_continuous_ends ? 5 : 4; }
    int yaw_end_conditions() const { return snap_continuous_ends ? 3 : 2; }
    /// The fewest control points of this kind of shape (8 / 4, or 10 / 6).
    int min_position_control_points() const { return 2 * position_end_conditions(); }
    int min_yaw_control_points() const { return 2 * yaw_end_conditions(); }
    /// The free points beyond them (offset columns / entries).
    int free_position_points() const { return position_control_points - min_position_control_points(); }
    int free_yaw_points() const { return yaw_control_points - min_yaw_control_points(); }
    /// Throws InvalidParameter ("shape.<name>") on bad counts or offset sizes.
    void validate() const;
};

/// The minimal shape of a kind (the paper's 8 and 4 points, or 10 and 6 with snap-continuous
/// ends), all points fixed by the end conditions.
TransferShape minimal_transfer_shape(bool snap_continuous_ends);

/// A transfer trajectory sigma(t) = (r(t), psi(t)), t in [0, T] (local time, s).
class TransferTrajectory {
public:
    /// The interpolating transfer of duration T (s) from `start` to `goal`: meets r, r',
    /// r'', r''' and psi, psi' of both states exactly (up to round-off); snap and yaw_acc of
    /// the states are ignored (the spline chooses them) unless shape.snap_continuous_ends,
    /// which meets them too. The goal yaw is replaced by
    /// unwrap_yaw_near(goal.yaw, start.yaw). Throws InvalidParameter on non-finite
    /// states, T <= 0 or a bad shape.
    TransferTrajectory(const FlatState& start, const FlatState& goal, double duration,
                       const TransferShape& shape = {});

    /// From explicit splines of the same duration (position: dimension 3, yaw: 1).
    TransferTrajectory(BSpline position, BSpline yaw);

    double duration() const { return position_.duration(); }  ///< T, s

    /// Flat state at t in [0, T] (s): r up to snap, psi up to psi''. Snap and psi'' are
    /// discontinuous at the knots; there the value of the piece on the right is returned
    /// (at T, the left limit), for both splines alike: a break of the position and one of
    /// the yaw within round-off (1e-12 T) of each other are the same break. Throws
    /// InvalidParameter "t" outside [0, T] (1e-9 s slack).
    FlatState evaluate(double t) const;

    FlatState start_state() const { return evaluate(0.0); }
    FlatState goal_state() const { return evaluate(duration()); }  ///< yaw unwrapped

    const BSpline& position_spline() const { return position_; }
    const BSpline& yaw_spline() const { return yaw_; }
    const PiecewisePolynomial& position_polynomial() const { return position_pp_; }
    const PiecewisePolynomial& yaw_polynomial() const { return yaw_pp_; }

    /// Rotor-speed check of the whole trajectory (feasibility.hpp).
    FeasibilityReport check_rotor_speeds(const VehicleParams& vehicle,
                                         const FeasibilityOptions& options = {}) const;

private:
    explicit TransferTrajectory(std::pair<BSpline, BSpline> splines);

    BSpline position_;
    BSpline yaw_;
    PiecewisePolynomial position_pp_;
    PiecewisePolynomial yaw_pp_;
};

/// How plan_transfer optimizes the free control points (TransferOptions).
enum class TransferShapeSearch {
    /// SLSQP over the free points and T together, the squared rotor speeds on a fixed grid
    /// of every piece as differentiated constraints, warm-started from the solution with one
    /// position control point fewer (so more points never give a longer transfer).
    Gradient,
    /// NLopt Subplex over the free points, each objective a duration search (the default
    /// before issue 12).
    Subplex,
    /// Both, the shorter certified transfer kept: the default. Subplex starts from the
    /// gradient's shape (a local search around it) unless the envelope limits motion, whose
    /// constraints are not in the gradient search's grid: then from the minimal spline, as
    /// Subplex alone. Never longer than the gradient, and with motion limits never longer
    /// than Subplex alone (docs/transfers.md compares them).
    Both,
};

/// The flight envelope a transfer stays inside besides Constraint 2 (issue 10).
struct TransferEnvelope {
    FlightLimits limits;
    /// r_G^B (m): when set, the gripper point O_G keeps above limits.ground too.
    std::optional<Eigen::Vector3d> gripper_offset;
    /// The transfer ends where a closure begins: its last limits.approach_duration keeps the
    /// approach bounds too (approach_check.hpp). The planner sets it on the transfers in.
    bool approach = false;
};

/// Knobs of the minimum-duration search (plan_transfer).
struct TransferOptions {
    /// Control points beyond the minimal 8 (position) and 4 (yaw), or 10 and 6 with
    /// snap_continuous_ends. When > 0 their
    /// values are optimized with T (shape_search); the result is never slower than the
    /// minimal spline's.
    int extra_position_control_points = 0;
    int extra_yaw_control_points = 0;
    double duration_min = 0.05;         ///< s, lower end of the searched range, > 0
    double duration_max = 60.0;         ///< s, upper end, > duration_min
    /// Ratio between consecutive durations of the bracketing scan, > 1. A feasible
    /// window narrower than one grid step below the first feasible grid point can be
    /// missed (feasibility is not monotonic in T for non-hovering states).
    double grid_ratio = 1.25;
    double duration_tolerance = 1e-3;   ///< relative tolerance on the minimum T
    int max_refine_evaluations = 16;    ///< NLopt evaluations of the 1-D refinement (per round)
    int max_shape_evaluations = 200;    ///< NLopt evaluations of the extra-point stage (per level)
    /// The extra-point stage's method (ignored without extra control points).
    TransferShapeSearch shape_search = TransferShapeSearch::Both;
    /// Free knot placement (Gradient and Both, with extra position control points): after the
    /// position levels, one more gradient level with the position spline's interior knots as
    /// variables too (each piece's duration, MINCO-style time allocation), from the best
    /// trajectory so far on its own knots and from the reference points on uniform knots;
    /// kept only when shorter, so never longer. Off by default: 3-5 times the CPU time, and
    /// its shapes step the body angular acceleration by 33-38 rad/s^2 where they meet the
    /// maneuver, which a 20 ms motor turns into a grasp velocity error (docs/transfers.md; a
    /// minimum piece duration does not help).
    bool free_knots = false;
    /// Snap-continuous junctions: every transfer of the search (the minimal spline and the
    /// richer levels) also meets the boundary states' snap and yaw_acc (TransferShape::
    /// snap_continuous_ends), so the body angular acceleration does not step where the
    /// transfer meets a maneuver, by construction. The minimal shape is then 10 position and 6
    /// yaw control points, and extra_position_control_points / extra_yaw_control_points count
    /// beyond those. Off by default (the paper's transfers end at jerk and yaw rate).
    bool snap_continuous_ends = false;
    /// rad/s^2, > 0 (+inf: off, the default): |dw_i/dt| of every rotor within every smooth
    /// piece of the transfer, checked and certified as the flight envelope is (dense samples,
    /// refined maxima; an envelope limit of every duration search), and a constraint of the
    /// gradient search at each of its grid points (central differences on the grid's pieces;
    /// Subplex sees it only through its duration searches). A rotor with motor time constant
    /// tau lags its command by about tau dw/dt along a ramp; the jumps of the rotor speeds at
    /// the knots (the snap of a degree-4 spline jumps) are not bounded by it. With
    /// bounded_extra_position_control_points > 0 it bounds only the transfers of those
    /// levels; otherwise every transfer the search returns.
    double max_rotor_acceleration = std::numeric_limits<double>::infinity();
    /// Further position control points, in [0, 32]: after the whole search of
    /// extra_position_control_points (which then runs without the two bounds around this),
    /// this many more gradient levels of one more point each (m_r = 9 + extra, ...), each
    /// warm-started from the best transfer so far, whose certified transfers also keep
    /// max_rotor_acceleration and max_end_angular_acceleration_jump; a level's transfer
    /// replaces the best only when strictly shorter (so never longer than without them). The
    /// extra freedom may shorten a transfer only within the bounds, while the transfers of the
    /// levels before are returned as without them. Then the yaw level, bounded too.
    int bounded_extra_position_control_points = 0;
    /// rad/s^2, > 0 (+inf: off, the default): the body angular acceleration's jump at both ends,
    /// |omega_dot(0+) - omega_dot(start)| and |omega_dot(T-) - omega_dot(goal)|, with the
    /// boundary states' omega_dot from their snap and yaw_acc (which the transfer does not
    /// meet: it ends at jerk and yaw rate, so the torque steps there). Checked exactly at both
    /// ends in every duration search and the certification, and a constraint of the gradient
    /// search. A motor with a time constant tau turns the step into a body-rate error where the
    /// grasp begins (docs/transfers.md). Bounds the same transfers as max_rotor_acceleration.
    double max_end_angular_acceleration_jump = std::numeric_limits<double>::infinity();
    /// The rotor-speed check (Constraint 2) that certifies the returned trajectory.
    FeasibilityOptions feasibility;
    /// Samples per piece of the many checks inside the search (the extrema are refined
    /// there too, so the samples only have to find each extremum's basin). The returned
    /// trajectory is always certified with feasibility.samples_per_piece.
    int search_samples_per_piece = 8;
    /// The flight envelope every checked T must also respect (envelope_check.hpp), with the
    /// same sampling densities as the rotor check; empty: rotor speeds only (the paper's
    /// Algorithm 2). The planner sets it from GraspProblem::limits.
    std::optional<TransferEnvelope> envelope;
    /// Throws InvalidParameter ("transfer.<name>") on out-of-range values.
    void validate() const;
};

enum class TransferStatus { Feasible, Infeasible };

/// Outcome of plan_transfer.
struct TransferResult {
    TransferStatus status = TransferStatus::Infeasible;
    std::string reason;           ///< why it is infeasible (empty when feasible)
    double duration = 0.0;        ///< s, the minimum T found (0 when infeasible)
    std::optional<TransferTrajectory> trajectory;  ///< set only when feasible
    TransferShape shape;          ///< control point counts and offsets of `trajectory`
    double rotor_speed_min = 0.0; ///< rad/s over the returned trajectory (certified check)
    double rotor_speed_max = 0.0; ///< rad/s
    /// Normalized (feasibility.hpp): <= 0 when feasible. When no duration of the range is
    /// feasible, the smallest violation the scan met (how far from feasible it stays).
    double max_violation = 0.0;
    /// When infeasible: what bound the longest duration scanned violated ("rotor speeds" or
    /// the envelope limit's scenario key, e.g. "limits.max_tilt"); empty otherwise.
    std::string binding;
    int duration_evaluations = 0; ///< trajectories checked (Algorithm 2 iterations)
    int rotor_speed_evaluations = 0;  ///< flatness-map evaluations spent
    bool feasible() const { return status == TransferStatus::Feasible; }
};

/// Algorithm 2: the minimum T in [duration_min, duration_max] such that the transfer
/// from `start` to `goal` satisfies Constraint 2 (w_min <= w_i <= w_max) everywhere.
///
/// 1. Each boundary state must be producible at all: its thrust m |a + g e3| must lie in
///    [4 k_f w_min^2, 4 k_f w_max^2] (its torque is free: it depends on the snap and
///    yaw_acc that the spline chooses). Otherwise: infeasible at once, with the reason.
/// 2. Scan T over the geometric grid duration_min * grid_ratio^k with a fast check that
///    stops at the first violation; the first feasible grid point brackets the minimum
///    with the previous (infeasible) one. No feasible grid point: infeasible. A grid T that
///    no trajectory can fly (with every rotor at most w_max, |a + g e3| <= 4 k_f w_max^2 / m
///    bounds the change of velocity and the double integrals of a over T) is skipped
///    without a check.
/// 3. NLopt SLSQP solves min T s.t. c_up(T) <= 0, c_lo(T) <= 0 inside the bracket, the two
///    sides of Constraint 2 in squared rotor speeds (nearly linear in T), with slopes from
///    Danskin's theorem (the derivative at the worst point). The constraints are evaluated
///    on the rotor-speed extrema that decide them: the extremes of the bracket's feasible
///    end and the violation of its infeasible end, each followed to its local extremum at
///    every T (a few evaluations instead of a full check). Any violation found so is real,
///    so the bracket's lower end stays proven infeasible; a bisection safeguard closes the
///    bracket to duration_tolerance; the candidate at its upper end is then confirmed by
///    step 4's full check, and should that find a violation elsewhere, the violation is
///    followed too and the bracket shrinks from above. So the answer is the smallest
///    feasible T of the grid, refined down to the nearest infeasible T below it:
///    feasibility is not monotonic in T for non-hovering states (long transfers also fail
///    when the boundary jerk is non-zero), and a feasible window narrower than one grid
///    step below the first feasible grid point can be missed.
/// 4. The confirming check is the certification of the returned trajectory object itself:
///    feasibility.samples_per_piece and exact extrema. Should no candidate pass (the
///    search's sparser scan missed a narrow dip), the search is repeated at the
///    certification's density, and T is increased by multiples of the tolerance until the
///    check passes.
/// 5. With extra control points and shape_search Gradient, from the certified
///    minimal spline, for m_r = 9, 10, ... 8 + extra_position_control_points in turn: the
///    free points start at the least-squares fit of the best trajectory so far, SLSQP
///    minimizes T over the points and T subject to the rotor speeds on a grid of every piece
///    (shape_search.hpp), and the shape it ends at gets its minimum T by steps 2-4,
///    certified. Then, with free_knots, one level with the interior knots free too, and with
///    extra yaw points one level that adds them; each is warm-started from the best so far.
///    A level's trajectory replaces the best so far only when strictly shorter, so more
///    control points or free knots never give a longer transfer. With Subplex, NLopt
///    Subplex minimizes the minimum T over the free points' offsets (each objective value a
///    search of steps 3-4 from the best minimum so far, not certified); the result replaces
///    the minimal spline's only when strictly shorter and certified. With Both: the
///    Gradient position (and knot) levels, then Subplex over the position points from the
///    gradient's shape with half the evaluations (from the minimal spline with all of them
///    when the envelope limits motion), the shorter kept, then the yaw level. With
///    snap_continuous_ends the first gradient level has one more start, the paper's minimal
///    transfer of the same ends (which ignores their snap) fitted to its points; when no
///    snap-continuous minimal spline is feasible it is the only start (Subplex alone: infeasible).
/// Never returns a trajectory violating the bounds as feasible. Throws InvalidParameter
/// on invalid vehicle, options or non-finite states.
TransferResult plan_transfer(const FlatState& start, const FlatState& goal, const VehicleParams& vehicle,
                             const TransferOptions& options = {});

/// Algorithm 2 towards a goal that drifts with the duration: the transfer of duration T
/// ends at `goal` with its position moved by goal_drift * T (m/s; its velocity and the
/// rest unchanged). This is the transfer in of a grasp at a fixed time: a target moving at
/// constant velocity v is met at t_g = t_0 + T, so the maneuver's start moves by v T. The
/// minimum T in [options.duration_min, options.duration_max] such that Constraint 2 holds,
/// found and certified exactly as by plan_transfer (the drift only changes which
/// trajectory each T stands for). Throws InvalidParameter as plan_transfer, and
/// "goal_drift" when it is not finite.
TransferResult plan_transfer_to_drifting_goal(const FlatState& start, const FlatState& goal,
                                              const Eigen::Vector3d& goal_drift, const VehicleParams& vehicle,
                                              const TransferOptions& options = {});

/// Why a boundary state cannot be flown by any trajectory (thrust outside what the rotors
/// produce, or a singular attitude), or an empty string. `name` prefixes the reason.
std::string boundary_state_infeasibility(const FlatState& state, const VehicleParams& vehicle,
                                         const std::string& name);

}  // namespace aerograsp
