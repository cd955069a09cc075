// Transfer trajectories and Algorithm 2. Rotor speeds are re-derived independently of the
// library's splines and flatness map (independent_checker.hpp): the splines rebuilt from the
// control points by Cox-de Boor, attitude from the conventions' construction, body rates and
// accelerations by finite differences of R(t), torques by eq. (3), rotor speeds by solving
// eq. (1) with a general LU factorization.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "aerograsp/errors.hpp"
#include "aerograsp/model/feasibility.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/transfer/transfer.hpp"
#include "independent_checker.hpp"
#include "transfer/duration_search.hpp"
#include "transfer/transfer_evaluator.hpp"
#include "test_support.hpp"

using namespace aerograsp;
using aerograsp::test::uniform;
using aerograsp::test::worst_break_jump;

namespace {

const double kPi = 3.141592653589793;

using independent::check_transfer;

// Rotor speeds (signed) at one sampled flat state, without the library's flatness code.
Eigen::Vector4d independent_rotor_speeds(const FlatState& s, const VehicleParams& v) {
    return independent::rotor_speeds(s, v);
}

// Largest normalized violation at 1 kHz, T and both limits of every break, on splines
// rebuilt from the control points by Cox-de Boor (independent_checker.hpp). The library's
// evaluate(t) must agree with those splines at every sample.
// `mismatch`: the relative agreement asked of evaluate(t). Free knots can make pieces of a few
// milliseconds whose snap is 1e5 m/s^4, where both evaluations' round-off grows as the
// inverse fourth power of the piece: 1e-6 there.
double independent_violation_1khz(const TransferTrajectory& tr, const VehicleParams& v, double mismatch = 1e-8) {
    const independent::TransferCheck c = check_transfer(tr, v);
    INFO("evaluate(t) differs from the Cox-de Boor state by " << c.state_mismatch << " at t = " << c.mismatch_time);
    CHECK(c.state_mismatch < mismatch);
    return c.worst_violation;
}

FlatState hover(double x, double y, double z, double yaw) {
    FlatState s;
    s.position << x, y, z;
    s.yaw = yaw;
    return s;
}

// The benchmark's maneuver start: moving, tilted thrust, turning.
FlatState maneuver_start() {
    FlatState s;
    s.position << 1.0, 1.0, 2.0;
    s.velocity << 1.0, 1.0, 0.0;
    s.acceleration << 2.0, 0.0, 0.0;
    s.yaw_rate = 0.5;
    return s;
}

// Heights 1.0-4.0 m: well above the ground.
FlatState random_state(std::mt19937& rng, double speed, double acc, double jerk) {
    return test::random_flat_state(rng, speed, acc, jerk, 1.0, 4.0);
}

void check_boundary(const FlatState& expected, const FlatState& got, double tol) {
    CHECK((got.position - expected.position).norm() < tol);
    CHECK((got.velocity - expected.velocity).norm() < tol);
    CHECK((got.acceleration - expected.acceleration).norm() < tol);
    CHECK((got.jerk - expected.jerk).norm() < tol);
    CHECK(std::abs(std::remainder(got.yaw - expected.yaw, 2 * kPi)) < tol);
    CHECK(std::abs(got.yaw_rate - expected.yaw_rate) < tol);
}

// What every certified transfer from a to b must be, whatever search made it: on both
// boundary states, within 0.5 % of every bound by the independent 1 kHz check (`mismatch` as
// for independent_violation_1khz), and continuous where the controller needs it at every
// knot: position up to jerk, yaw up to its rate.
void check_certified_transfer(const FlatState& a, const FlatState& b, const TransferResult& r,
                              const VehicleParams& v, double mismatch = 1e-8) {
    REQUIRE(r.trajectory.has_value());
    CHECK(independent_violation_1khz(*r.trajectory, v, mismatch) <= 0.005);
    check_boundary(a, r.trajectory->evaluate(0.0), 1e-6);
    check_boundary(b, r.trajectory->evaluate(r.duration), 1e-6);
    CHECK(worst_break_jump(r.trajectory->position_polynomial(), 3) < 1e-8);
    CHECK(worst_break_jump(r.trajectory->yaw_polynomial(), 1) < 1e-8);
}

// The properties every feasible Algorithm 2 answer must have.
void check_minimal_and_feasible(const FlatState& a, const FlatState& b, const VehicleParams& v,
                                const TransferResult& r) {
    REQUIRE(r.feasible());
    REQUIRE(r.trajectory.has_value());
    CHECK(r.reason.empty());
    CHECK(r.duration == Approx(r.trajectory->duration()));
    check_boundary(a, r.trajectory->evaluate(0.0), 1e-6);
    check_boundary(b, r.trajectory->evaluate(r.duration), 1e-6);
    // Feasible by an independent check at 1 kHz, within 0.5 %.
    CHECK(independent_violation_1khz(*r.trajectory, v) <= 0.005);
    CHECK(r.max_violation <= 0.0);
    CHECK(r.rotor_speed_min >= v.rotor_speed_min);
    CHECK(r.rotor_speed_max <= v.rotor_speed_max);
    // Minimal: 1 % shorter is infeasible by the same independent check.
    const TransferTrajectory shorter(a, b, 0.99 * r.duration, r.shape);
    CHECK(independent_violation_1khz(shorter, v) > 0.0);
}

}  // namespace

TEST_CASE("the independent rotor-speed model agrees with the library's flatness map", "[transfer]") {
    // Guards the test's own checker: two independent derivations must agree.
    const VehicleParams v = default_vehicle();
    const TransferTrajectory tr(hover(0, 0, 2, 0.3), maneuver_start(), 1.7);
    for (double t = 0.0; t <= 1.7; t += 0.0137) {
        const FlatState s = tr.evaluate(t);
        CHECK((independent_rotor_speeds(s, v) - flat_to_rotor_speeds(s, v)).norm() < 1e-3);
    }
}

TEST_CASE("transfer meets both boundary states for any duration and shape", "[transfer]") {
    std::mt19937 rng(21);
    for (int trial = 0; trial < 40; ++trial) {
        const FlatState a = random_state(rng, 3.0, 4.0, 5.0), b = random_state(rng, 3.0, 4.0, 5.0);
        const double T = uniform(rng, 0.2, 8.0);
        TransferShape shape;
        if (trial % 2 == 1) {
            shape.position_control_points = 8 + trial % 4;
            shape.yaw_control_points = 4 + trial % 3;
            shape.position_offsets = aerograsp::test::random_matrix(rng, 3, shape.position_control_points - 8);
            shape.yaw_offsets = aerograsp::test::random_matrix(rng, shape.yaw_control_points - 4, 1);
        }
        const TransferTrajectory tr(a, b, T, shape);
        CHECK(tr.duration() == T);
        CHECK(tr.position_spline().num_control_points() == shape.position_control_points);
        CHECK(tr.yaw_spline().num_control_points() == shape.yaw_control_points);
        check_boundary(a, tr.evaluate(0.0), 1e-6);
        check_boundary(b, tr.evaluate(T), 1e-6);
        // The unwrapped goal yaw turns the short way.
        CHECK(std::abs(tr.evaluate(T).yaw - a.yaw) <= kPi + 1e-12);
    }
}

TEST_CASE("minimal control points solve the square boundary system on [0, T]", "[transfer]") {
    // Independent of the normalized-time factorization: assemble and solve the 8x8 system
    // with basis rows on the actual knot vector of duration T.
    const FlatState a = maneuver_start();
    FlatState b = hover(-2, 3, 4, 1.0);
    b.jerk << 0.3, -0.2, 0.1;
    for (double T : {0.3, 1.0, 4.5}) {
        const TransferTrajectory tr(a, b, T);
        const BSplineBasis basis(4, 8, T);
        Eigen::MatrixXd M(8, 8), rhs(8, 3);
        const Eigen::Vector3d ja[4] = {a.position, a.velocity, a.acceleration, a.jerk};
        const Eigen::Vector3d jb[4] = {b.position, b.velocity, b.acceleration, b.jerk};
        for (int k = 0; k < 4; ++k) {
            M.row(k) = basis.basis_row(0.0, k);
            M.row(4 + k) = basis.basis_row(T, k);
            rhs.row(k) = ja[k].transpose();
            rhs.row(4 + k) = jb[k].transpose();
        }
        const Eigen::MatrixXd P = M.fullPivLu().solve(rhs).transpose();
        CHECK((P - tr.position_spline().control_points()).norm() < 1e-8 * (1.0 + P.norm()));
    }
}

TEST_CASE("yaw is unwrapped to the equivalent nearest the start", "[transfer]") {
    CHECK(unwrap_yaw_near(-3.0, 3.0) == Approx(-3.0 + 2 * kPi));
    CHECK(unwrap_yaw_near(3.0, -3.0) == Approx(3.0 - 2 * kPi));
    CHECK(unwrap_yaw_near(0.2 + 6 * kPi, 0.1) == Approx(0.2));
    CHECK(unwrap_yaw_near(1.0, 1.0) == 1.0);
    const TransferTrajectory tr(hover(0, 0, 2, 3.0), hover(1, 0, 2, -3.0), 2.0);
    CHECK(tr.goal_state().yaw == Approx(-3.0 + 2 * kPi));
    double max_dyaw = 0.0;  // turns 0.28 rad, not 6 rad
    for (double t = 0.0; t <= 2.0; t += 0.01) max_dyaw = std::max(max_dyaw, std::abs(tr.evaluate(t).yaw - 3.0));
    CHECK(max_dyaw < 0.3);
}

TEST_CASE("evaluate returns the spline's flat outputs and rejects times outside [0, T]", "[transfer]") {
    const TransferTrajectory tr(hover(0, 0, 2, 0.0), maneuver_start(), 1.3);
    // The reference: the control points on knots rebuilt in the test, by Cox-de Boor.
    const independent::TransferSplines ref(tr);
    for (double t : {0.0, 0.2, 0.65, 0.9999, 1.3}) {
        const FlatState s = tr.evaluate(t), r = ref.state(t, t == 1.3);
        CHECK((s.position - r.position).norm() < 1e-10);
        CHECK((s.velocity - r.velocity).norm() < 1e-9);
        CHECK((s.acceleration - r.acceleration).norm() < 1e-8);
        CHECK((s.jerk - r.jerk).norm() < 1e-7);
        CHECK((s.snap - r.snap).norm() < 1e-6);
        CHECK(s.yaw == Approx(r.yaw).margin(1e-12));
        CHECK(s.yaw_rate == Approx(r.yaw_rate).margin(1e-12));
        CHECK(s.yaw_acc == Approx(r.yaw_acc).margin(1e-12));
    }
    CHECK_THROWS_AS(tr.evaluate(-0.01), InvalidParameter);
    CHECK_THROWS_AS(tr.evaluate(1.31), InvalidParameter);
    CHECK_THROWS_AS(TransferTrajectory(hover(0, 0, 1, 0), hover(1, 0, 1, 0), 0.0), InvalidParameter);
    FlatState bad = hover(0, 0, 1, 0);
    bad.velocity.x() = std::nan("");
    CHECK_THROWS_AS(TransferTrajectory(bad, hover(1, 0, 1, 0), 1.0), InvalidParameter);
}

TEST_CASE("the rotor-speed check finds the true extrema (vs 200 kHz sampling)", "[transfer][feasibility]") {
    std::mt19937 rng(31);
    const VehicleParams v = default_vehicle();
    for (int trial = 0; trial < 12; ++trial) {
        const FlatState a = random_state(rng, 2.0, 3.0, 3.0), b = random_state(rng, 2.0, 3.0, 3.0);
        const double T = uniform(rng, 1.5, 5.0);
        const TransferTrajectory tr(a, b, T);
        const FeasibilityReport r = tr.check_rotor_speeds(v);
        double lo = 1e9, hi = -1e9;
        const int n = static_cast<int>(T * 200000);
        std::vector<double> times;
        for (int k = 0; k <= n; ++k) times.push_back(T * k / n);
        // Snap and yaw_acc jump at the knots: evaluate() gives the right limit there, so
        // add the left limits (just before each break) explicitly.
        for (const Eigen::VectorXd* breaks : {&tr.position_polynomial().breaks(), &tr.yaw_polynomial().breaks()})
            for (int k = 1; k < breaks->size(); ++k) times.push_back((*breaks)(k) - 1e-10);
        for (double t : times) {
            const Eigen::Vector4d w = flat_to_rotor_speeds(tr.evaluate(t), v);
            lo = std::min(lo, w.minCoeff());
            hi = std::max(hi, w.maxCoeff());
        }
        // The reported extrema are attained values, so they cannot lie outside the dense
        // range by more than round-off, and must reach it to within the dense resolution.
        CHECK(r.rotor_speed_max() == Approx(hi).margin(1e-3));
        CHECK(r.rotor_speed_min() == Approx(lo).margin(1e-3));
        CHECK(r.feasible == (r.rotor_speed_min() >= v.rotor_speed_min && r.rotor_speed_max() <= v.rotor_speed_max));
    }
}

TEST_CASE("the local extremum follower reaches the extremum a dense scan of its window finds", "[transfer][feasibility]") {
    std::mt19937 rng(57);
    const VehicleParams v = default_vehicle();
    int checked = 0;
    for (int trial = 0; trial < 20; ++trial) {
        const FlatState a = random_state(rng, 2.0, 3.0, 3.0), b = random_state(rng, 2.0, 3.0, 3.0);
        const TransferTrajectory tr(a, b, uniform(rng, 1.5, 5.0));
        const FeasibilityReport r = tr.check_rotor_speeds(v);
        const PiecewisePolynomial& pos = tr.position_polynomial();
        const PiecewisePolynomial& yaw = tr.yaw_polynomial();
        for (const bool maximum : {true, false}) {
            // Start a little off the true extremum, as after a small change of T.
            RotorSpeedExtremum near = maximum ? r.highest : r.lowest;
            const double piece_a = std::max(pos.breaks()(near.position_piece), yaw.breaks()(near.yaw_piece));
            const double piece_b = std::min(pos.breaks()(near.position_piece + 1), yaw.breaks()(near.yaw_piece + 1));
            const double length = piece_b - piece_a, half_width = 0.125 * length;
            near.time = std::clamp(near.time + uniform(rng, -0.03, 0.03) * length, piece_a, piece_b);
            int evaluations = 0;
            const RotorSpeedExtremum found =
                local_rotor_speed_extremum(pos, yaw, v, near, maximum, half_width / length, 1e-3, &evaluations);
            // Dense scan of the same window, on the same pieces (one-sided at the breaks).
            const double lo = std::max(piece_a, near.time - half_width), hi = std::min(piece_b, near.time + half_width);
            double dense = maximum ? -1e9 : 1e9;
            for (int k = 0; k <= 20000; ++k) {
                const double t = lo + (hi - lo) * k / 20000.0;
                const double w = rotor_speeds_on_pieces(pos, near.position_piece, yaw, near.yaw_piece, t, v)(near.rotor);
                dense = maximum ? std::max(dense, w) : std::min(dense, w);
            }
            // The value returned is attained at the time returned...
            CHECK(found.speed == Approx(rotor_speeds_on_pieces(pos, near.position_piece, yaw, near.yaw_piece, found.time,
                                                               v)(near.rotor)).epsilon(1e-12));
            CHECK(found.time >= lo - 1e-12);
            CHECK(found.time <= hi + 1e-12);
            // ...and is the window's extremum to well within the search's margins.
            CHECK(std::abs(found.speed - dense) <= 1e-5 * v.rotor_speed_max);
            CHECK(evaluations <= 20);
            ++checked;
        }
    }
    CHECK(checked == 40);
}

TEST_CASE("a trajectory through free fall is infeasible, never NaN", "[transfer][feasibility]") {
    const VehicleParams v = default_vehicle();
    const TransferTrajectory drop(hover(0, 0, 5, 0), hover(0, 0, 0, 0), 0.6);  // needs a < -g
    const FeasibilityReport r = drop.check_rotor_speeds(v);
    CHECK_FALSE(r.feasible);
    CHECK(std::isfinite(r.max_violation));
    CHECK(r.max_violation >= 0.5);
    CHECK(std::isfinite(r.rotor_speed_min()));
}

TEST_CASE("Algorithm 2: hover to hover (paper example a) is minimal and feasible", "[transfer][algorithm2]") {
    const VehicleParams v = default_vehicle();
    const FlatState a = hover(0, 4, 3, -3 * kPi / 4), b = hover(0, -4, 3, -3 * kPi / 4);
    const TransferResult r = plan_transfer(a, b, v);
    check_minimal_and_feasible(a, b, v, r);
    CHECK(r.duration_evaluations > 0);
    CHECK(r.rotor_speed_evaluations > r.duration_evaluations);
}

TEST_CASE("Algorithm 2: non-hovering boundary states on both sides", "[transfer][algorithm2]") {
    const VehicleParams v = default_vehicle();
    FlatState moving = hover(-1, 0, 2, 0.4);  // 2 m/s with tilted thrust
    moving.velocity << 2.0, 0.0, 0.0;
    moving.acceleration << 3.0, -1.0, 0.0;
    moving.jerk << 0.0, 1.0, 0.5;
    moving.yaw_rate = -0.3;
    check_minimal_and_feasible(hover(0, 0, 2, 0), maneuver_start(), v, plan_transfer(hover(0, 0, 2, 0), maneuver_start(), v));
    check_minimal_and_feasible(moving, maneuver_start(), v, plan_transfer(moving, maneuver_start(), v));
    check_minimal_and_feasible(maneuver_start(), moving, v, plan_transfer(maneuver_start(), moving, v));
}

TEST_CASE("Algorithm 2: seeded random non-hovering cases", "[transfer][algorithm2]") {
    std::mt19937 rng(41);
    const VehicleParams v = default_vehicle();
    int feasible = 0;
    for (int trial = 0; trial < 25; ++trial) {
        const FlatState a = random_state(rng, 2.0, 3.0, 2.0), b = random_state(rng, 2.0, 3.0, 2.0);
        const TransferResult r = plan_transfer(a, b, v);
        if (!r.feasible()) {
            CHECK_FALSE(r.reason.empty());
            CHECK_FALSE(r.trajectory.has_value());
            continue;
        }
        ++feasible;
        check_minimal_and_feasible(a, b, v, r);
    }
    CHECK(feasible >= 20);  // the draws are moderate: nearly all must be solvable
}

TEST_CASE("Algorithm 2: an unproducible boundary state is infeasible at once, with the reason", "[transfer][algorithm2]") {
    const VehicleParams v = default_vehicle();
    FlatState climbing = hover(0, 0, 2, 0);
    climbing.acceleration << 0.0, 0.0, 15.0;  // m |a + g| = 24.8 N > 4 k_f w_max^2 = 19.4 N
    const TransferResult r = plan_transfer(climbing, hover(3, 0, 2, 0), v);
    CHECK_FALSE(r.feasible());
    CHECK_FALSE(r.trajectory.has_value());
    CHECK(r.reason.find("start state violates rotor bounds") != std::string::npos);
    CHECK(r.reason.find("> w_max") != std::string::npos);
    CHECK(r.duration_evaluations == 0);

    FlatState falling = hover(0, 0, 2, 0);
    falling.acceleration << 0.0, 0.0, -9.81;  // free fall: no thrust at all
    const TransferResult f = plan_transfer(hover(3, 0, 2, 0), falling, v);
    CHECK_FALSE(f.feasible());
    CHECK(f.reason.find("goal state violates rotor bounds") != std::string::npos);
    CHECK(f.reason.find("< w_min") != std::string::npos);
}

TEST_CASE("Algorithm 2: no feasible duration in the range", "[transfer][algorithm2]") {
    TransferOptions o;
    o.duration_max = 1.0;  // 8 m from hover to hover cannot be done in 1 s
    const TransferResult r = plan_transfer(hover(0, 4, 3, 0), hover(0, -4, 3, 0), default_vehicle(), o);
    CHECK_FALSE(r.feasible());
    CHECK(r.reason.find("no feasible duration in [0.05, 1] s") != std::string::npos);
}

TEST_CASE("Algorithm 2: extra control points never give a longer transfer", "[transfer][algorithm2]") {
    const VehicleParams v = default_vehicle();
    const FlatState a = hover(0, 4, 3, -3 * kPi / 4), b = hover(0, -4, 3, -3 * kPi / 4);
    const TransferResult minimal = plan_transfer(a, b, v);
    for (int extra : {1, 2}) {
        TransferOptions o;
        o.extra_position_control_points = extra;
        o.extra_yaw_control_points = extra - 1;
        o.max_shape_evaluations = 60;
        const TransferResult r = plan_transfer(a, b, v, o);
        REQUIRE(r.feasible());
        CHECK(r.duration <= minimal.duration);
        CHECK(independent_violation_1khz(*r.trajectory, v) <= 0.005);
        check_boundary(a, r.trajectory->evaluate(0.0), 1e-6);
        check_boundary(b, r.trajectory->evaluate(r.duration), 1e-6);
    }
    TransferOptions o;
    o.extra_position_control_points = 1;
    o.max_shape_evaluations = 40;
    const TransferResult m = plan_transfer(hover(0, 0, 2, 0), maneuver_start(), v, o);
    REQUIRE(m.feasible());
    CHECK(m.duration <= plan_transfer(hover(0, 0, 2, 0), maneuver_start(), v).duration);
}

TEST_CASE("Algorithm 2 towards a drifting goal meets the goal where it has moved to", "[transfer][algorithm2]") {
    std::mt19937 rng(77);
    const VehicleParams v = default_vehicle();
    int feasible = 0;
    for (int trial = 0; trial < 10; ++trial) {
        const FlatState a = random_state(rng, 1.0, 2.0, 1.0), b = random_state(rng, 1.0, 2.0, 1.0);
        const Eigen::Vector3d drift(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -0.2, 0.2));
        TransferOptions window;
        window.duration_min = 0.5;
        window.duration_max = 8.0;
        const TransferResult r = plan_transfer_to_drifting_goal(a, b, drift, v, window);
        if (!r.feasible()) {
            CHECK(r.max_violation > 0.0);  // how far the closest scanned duration was
            continue;
        }
        ++feasible;
        CHECK(r.duration >= window.duration_min);
        CHECK(r.duration <= window.duration_max);
        FlatState moved = b;
        moved.position += drift * r.duration;
        // The properties of Algorithm 2, towards the goal of the returned duration; the
        // shorter trajectory ends where the goal is at its own duration.
        check_boundary(a, r.trajectory->evaluate(0.0), 1e-6);
        check_boundary(moved, r.trajectory->evaluate(r.duration), 1e-6);
        CHECK(independent_violation_1khz(*r.trajectory, v) <= 0.005);
        FlatState moved_shorter = b;
        moved_shorter.position += drift * 0.99 * r.duration;
        CHECK(independent_violation_1khz(TransferTrajectory(a, moved_shorter, 0.99 * r.duration), v) > 0.0);
    }
    CHECK(feasible >= 7);
    // Without drift it is plan_transfer.
    const FlatState a = hover(0, 0, 2, 0), b = maneuver_start();
    CHECK(plan_transfer_to_drifting_goal(a, b, Eigen::Vector3d::Zero(), v).duration == plan_transfer(a, b, v).duration);
    CHECK_THROWS_AS(plan_transfer_to_drifting_goal(a, b, Eigen::Vector3d(0, NAN, 0), v), InvalidParameter);
}

TEST_CASE("transfer options are validated", "[transfer]") {
    const FlatState a = hover(0, 0, 2, 0), b = hover(1, 0, 2, 0);
    const VehicleParams v = default_vehicle();
    auto bad = [&](auto edit) {
        TransferOptions o;
        edit(o);
        return o;
    };
    CHECK_THROWS_AS(plan_transfer(a, b, v, bad([](TransferOptions& o) { o.duration_min = 0.0; })), InvalidParameter);
    CHECK_THROWS_AS(plan_transfer(a, b, v, bad([](TransferOptions& o) { o.duration_max = 0.01; })), InvalidParameter);
    CHECK_THROWS_AS(plan_transfer(a, b, v, bad([](TransferOptions& o) { o.grid_ratio = 1.0; })), InvalidParameter);
    CHECK_THROWS_AS(plan_transfer(a, b, v, bad([](TransferOptions& o) { o.extra_position_control_points = -1; })),
                    InvalidParameter);
    CHECK_THROWS_AS(plan_transfer(a, b, v, bad([](TransferOptions& o) { o.feasibility.samples_per_piece = 1; })),
                    InvalidParameter);
}

TEST_CASE("evaluate at a break shared by the position and yaw splines takes both from the same side",
          "[transfer][breaks]") {
    // A break of both splines (e.g. T/2 of 6 position and 2 yaw spans) is computed as 3T/6
    // in one and T/2 in the other, which can differ by an ulp. Every quantity at the break
    // must then still come from one side: snap (degree 4) and yaw_acc (degree 2) are
    // constant on each piece, so the right limit is the value a little after the break.
    std::mt19937 rng(2024);
    int shared = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const double T = uniform(rng, 0.5, 6.0);
        TransferShape shape;
        shape.position_control_points = 8 + trial % 5;  // 4..8 position spans
        shape.yaw_control_points = 4 + trial % 3;       // 2..4 yaw spans
        const TransferTrajectory tr(random_state(rng, 1.0, 2.0, 1.0), random_state(rng, 1.0, 2.0, 1.0), T, shape);
        const int np = shape.position_control_points - 4, ny = shape.yaw_control_points - 2;
        for (int i = 1; i < np; ++i) {
            for (int j = 1; j < ny; ++j) {
                if (i * ny != j * np) continue;  // the same break in exact arithmetic
                ++shared;
                for (const double b : {T * i / np, T * j / ny, tr.position_polynomial().breaks()(i),
                                       tr.yaw_polynomial().breaks()(j)}) {
                    const FlatState at = tr.evaluate(b), right = tr.evaluate(b + 1e-6 * T);
                    INFO("T = " << T << ", break " << b);
                    CHECK((at.snap - right.snap).norm() <= 1e-9 * (1.0 + right.snap.norm()));
                    CHECK(std::abs(at.yaw_acc - right.yaw_acc) <= 1e-9 * (1.0 + std::abs(right.yaw_acc)));
                }
            }
        }
    }
    CHECK(shared > 300);
}

TEST_CASE("Gradient shape search: certified, continuous at every knot, never longer with more points",
          "[transfer][algorithm2][shape]") {
    std::mt19937 rng(1212);
    const VehicleParams v = default_vehicle();
    int checked = 0;
    for (int trial = 0; trial < 6; ++trial) {
        const FlatState a = random_state(rng, 1.5, 2.0, 2.0), b = random_state(rng, 1.5, 2.0, 2.0);
        double previous = plan_transfer(a, b, v).duration;
        if (previous <= 0.0) continue;
        for (int extra = 1; extra <= 4; ++extra) {
            TransferOptions o;
            o.extra_position_control_points = extra;
            o.shape_search = TransferShapeSearch::Gradient;
            const TransferResult r = plan_transfer(a, b, v, o);
            REQUIRE(r.feasible());
            CHECK(r.duration <= previous);  // more freedom: never longer
            previous = r.duration;
            CHECK(r.shape.position_control_points <= kMinPositionControlPoints + extra);
            // Certified: an independent 1 kHz re-derivation of the rotor speeds.
            check_certified_transfer(a, b, r, v);
            ++checked;
        }
    }
    CHECK(checked >= 12);
}

TEST_CASE("Both shape searches: never longer than the gradient, Subplex with an envelope, or without extra yaw points",
          "[transfer][algorithm2][shape]") {
    std::mt19937 rng(4711);
    const VehicleParams v = default_vehicle();
    FlightLimits gentle;  // an autopilot's envelope: the gradient search's grid does not hold it
    gentle.ground = -100.0;
    gentle.max_jerk = 10.0;
    gentle.max_body_rate = 1.0;
    int compared = 0;
    for (int trial = 0; trial < 4; ++trial) {
        const FlatState a = random_state(rng, 1.5, 2.0, 2.0), b = random_state(rng, 1.5, 2.0, 2.0);
        for (const bool limited : {false, true}) {
            TransferOptions o;
            o.extra_position_control_points = 2;
            if (limited) o.envelope = TransferEnvelope{gentle, std::nullopt};
            o.shape_search = TransferShapeSearch::Gradient;
            const TransferResult g = plan_transfer(a, b, v, o);
            o.shape_search = TransferShapeSearch::Subplex;
            const TransferResult s = plan_transfer(a, b, v, o);
            o.shape_search = TransferShapeSearch::Both;
            const TransferResult both = plan_transfer(a, b, v, o);
            TransferOptions lean = o;
            lean.extra_position_control_points = 0;
            const TransferResult minimal = plan_transfer(a, b, v, lean);
            REQUIRE(both.feasible() == (g.feasible() || s.feasible()));
            if (!both.feasible()) continue;
            if (g.feasible()) CHECK(both.duration <= g.duration);
            REQUIRE(minimal.feasible());
            CHECK(both.duration <= minimal.duration);
            if (limited) {
                // With motion limits Subplex runs as it does alone (from the minimal spline,
                // solved once for both searches); without, it starts from the gradient's shape.
                if (s.feasible()) CHECK(both.duration <= s.duration);
                CHECK(both.duration_evaluations ==
                      g.duration_evaluations + s.duration_evaluations - minimal.duration_evaluations);
            }
            CHECK(independent_violation_1khz(*both.trajectory, v) <= 0.005);
            // Extra yaw points (the default polish's): never longer, still certified and continuous.
            o.extra_yaw_control_points = 2;
            const TransferResult yawed = plan_transfer(a, b, v, o);
            REQUIRE(yawed.feasible());
            CHECK(yawed.duration <= both.duration);
            check_certified_transfer(a, b, yawed, v);
            ++compared;
        }
    }
    CHECK(compared >= 6);
}

TEST_CASE("Free knot placement: certified, continuous at every knot, never longer than uniform knots",
          "[transfer][algorithm2][shape]") {
    std::mt19937 rng(2024);
    const VehicleParams v = default_vehicle();
    int checked = 0, moved = 0;
    for (int trial = 0; trial < 3; ++trial) {
        const FlatState a = random_state(rng, 1.5, 2.0, 2.0), b = random_state(rng, 1.5, 2.0, 2.0);
        TransferOptions o;
        o.extra_position_control_points = 2;
        o.shape_search = TransferShapeSearch::Gradient;
        const TransferResult uniform_knots = plan_transfer(a, b, v, o);
        o.free_knots = true;
        const TransferResult r = plan_transfer(a, b, v, o);
        REQUIRE(uniform_knots.feasible());
        REQUIRE(r.feasible());
        CHECK(r.duration <= uniform_knots.duration);  // more freedom: never longer
        check_certified_transfer(a, b, r, v, 1e-6);
        if (r.shape.position_breaks.size() > 0) {
            ++moved;
            // The plan's reconstruction from the shape (build_plan) gives the same trajectory.
            const TransferTrajectory again(a, b, r.duration, r.shape);
            for (int k = 0; k <= 20; ++k) {
                const double t = r.duration * k / 20.0;
                CHECK((again.evaluate(t).position - r.trajectory->evaluate(t).position).norm() < 1e-9);
                CHECK((again.evaluate(t).jerk - r.trajectory->evaluate(t).jerk).norm() < 1e-6);
            }
        }
        ++checked;
    }
    CHECK(checked == 3);
    CHECK(moved >= 1);  // at least one transfer took non-uniform knots
}

TEST_CASE("Free knot placement shortens the vertical rest-to-rest move", "[transfer][algorithm2][shape]") {
    // Thrust only: the optimum is bang-bang, which short pieces around the switch approach.
    const VehicleParams v = default_vehicle();
    const FlatState a = hover(0, 0, 0, 0.0), b = hover(0, 0, 1, 0.0);
    TransferOptions o;
    o.extra_position_control_points = 4;
    o.shape_search = TransferShapeSearch::Gradient;
    const TransferResult uniform_knots = plan_transfer(a, b, v, o);
    o.free_knots = true;
    const TransferResult r = plan_transfer(a, b, v, o);
    REQUIRE(r.feasible());
    CHECK(r.duration < uniform_knots.duration);
    CHECK(independent_violation_1khz(*r.trajectory, v, 1e-6) <= 0.005);
    // Never below the closed-form minimum time (full thrust, then minimum thrust).
    const double up = 4 * v.k_f * v.rotor_speed_max * v.rotor_speed_max / v.mass - v.gravity;
    const double down = v.gravity - 4 * v.k_f * v.rotor_speed_min * v.rotor_speed_min / v.mass;
    const double t1 = std::sqrt(2.0 * down / (up * (up + down)));
    CHECK(r.duration > t1 * (1.0 + up / down));
}

TEST_CASE("Rotor acceleration bound: certified against an independent 1 kHz difference, continuous",
          "[transfer][algorithm2][shape][rotor_acceleration]") {
    // The bound is set below what the unbounded transfer needs, so that it binds; the result
    // must keep it (mean-value differences of independently computed rotor speeds), keep the
    // rotor speeds, and stay continuous up to jerk and yaw rate.
    std::mt19937 rng(77);
    const VehicleParams v = default_vehicle();
    std::vector<std::pair<FlatState, FlatState>> pairs = {{hover(0, 4, 3, -3 * kPi / 4), maneuver_start()}};
    for (int trial = 0; trial < 2; ++trial) {
        const FlatState a = random_state(rng, 1.5, 2.0, 2.0);
        pairs.emplace_back(a, random_state(rng, 1.5, 2.0, 2.0));
    }
    for (const auto& [a, b] : pairs) {
        TransferOptions o;
        o.extra_position_control_points = 3;
        o.shape_search = TransferShapeSearch::Gradient;
        const TransferResult unbounded = plan_transfer(a, b, v, o);
        REQUIRE(unbounded.feasible());
        const double needed = independent::rotor_acceleration_lower_bound(*unbounded.trajectory, v);
        o.max_rotor_acceleration = 0.6 * needed;
        const TransferResult r = plan_transfer(a, b, v, o);
        REQUIRE(r.feasible());
        double at = 0.0;
        const double found = independent::rotor_acceleration_lower_bound(*r.trajectory, v, 1000.0, &at);
        INFO("bound " << o.max_rotor_acceleration << " rad/s^2, unbounded " << needed << ", found " << found
                      << " at t = " << at << " of " << r.duration << " s (unbounded " << unbounded.duration << " s)");
        CHECK(found <= o.max_rotor_acceleration * 1.005);
        CHECK(r.duration > unbounded.duration);  // it binds: the bounded transfer is slower
        check_certified_transfer(a, b, r, v);
    }
}

TEST_CASE("Bounded levels: never longer, and a transfer they shorten keeps the rotor-acceleration bound",
          "[transfer][algorithm2][shape][rotor_acceleration]") {
    std::mt19937 rng(5);
    const VehicleParams v = default_vehicle();
    std::vector<std::pair<FlatState, FlatState>> pairs = {{hover(0, 4, 3, -3 * kPi / 4), maneuver_start()},
                                                          {maneuver_start(), hover(0, -4, 3, -3 * kPi / 4)}};
    for (int trial = 0; trial < 3; ++trial) {
        const FlatState a = random_state(rng, 1.5, 2.0, 2.0);
        pairs.emplace_back(a, random_state(rng, 1.5, 2.0, 2.0));
    }
    int shortened = 0;
    for (const auto& [a, b] : pairs) {
        TransferOptions o;  // the default search (both), 2 extra points
        o.extra_position_control_points = 2;
        const TransferResult plain = plan_transfer(a, b, v, o);
        o.bounded_extra_position_control_points = 1;
        o.max_rotor_acceleration = 4500.0;
        const TransferResult r = plan_transfer(a, b, v, o);
        REQUIRE(plain.feasible());
        REQUIRE(r.feasible());
        CHECK(r.duration <= plain.duration);  // more freedom: never longer
        check_certified_transfer(a, b, r, v);
        if (r.duration < plain.duration) {  // the bounded level's transfer: it keeps the bound
            ++shortened;
            CHECK(r.shape.position_control_points == kMinPositionControlPoints + 3);
            CHECK(independent::rotor_acceleration_lower_bound(*r.trajectory, v) <= 4500.0 * 1.005);
        } else {
            CHECK(r.duration == plain.duration);  // the unbounded search's own transfer
        }
    }
    CHECK(shortened >= 1);
}

TEST_CASE("End angular-acceleration jump bound: certified against an independent computation",
          "[transfer][algorithm2][shape][rotor_acceleration]") {
    // Boundary states with their own snap and yaw_acc (as a maneuver's): the transfer ends at
    // jerk and yaw rate, so its angular acceleration steps there; the bound, set below the
    // unbounded transfer's step, must hold by an independent computation of omega_dot.
    std::mt19937 rng(11);
    const VehicleParams v = default_vehicle();
    int checked = 0;
    for (int trial = 0; trial < 3; ++trial) {
        FlatState a = random_state(rng, 1.5, 2.0, 2.0), b = random_state(rng, 1.5, 2.0, 2.0);
        a.snap = Eigen::Vector3d(uniform(rng, -20, 20), uniform(rng, -20, 20), uniform(rng, -10, 10));
        b.snap = Eigen::Vector3d(uniform(rng, -20, 20), uniform(rng, -20, 20), uniform(rng, -10, 10));
        a.yaw_acc = uniform(rng, -1, 1);
        b.yaw_acc = uniform(rng, -1, 1);
        TransferOptions o;
        o.extra_position_control_points = 3;
        o.shape_search = TransferShapeSearch::Gradient;
        const TransferResult unbounded = plan_transfer(a, b, v, o);
        REQUIRE(unbounded.feasible());
        const double step = independent::end_angular_acceleration_jump(*unbounded.trajectory, a, b, v);
        o.max_end_angular_acceleration_jump = 0.5 * step;
        const TransferResult r = plan_transfer(a, b, v, o);
        if (!r.feasible()) continue;  // no duration of any shape tried meets it: not a certification
        const double found = independent::end_angular_acceleration_jump(*r.trajectory, a, b, v);
        INFO("bound " << o.max_end_angular_acceleration_jump << " rad/s^2, unbounded " << step << ", found " << found);
        CHECK(found <= o.max_end_angular_acceleration_jump * 1.005 + 1e-3);
        check_certified_transfer(a, b, r, v);
        ++checked;
    }
    CHECK(checked >= 2);
}

TEST_CASE("Rotor acceleration bound: out of range names its field", "[transfer][rotor_acceleration]") {
    const VehicleParams v = default_vehicle();
    for (const double bad : {0.0, -1.0, std::nan("")}) {
        TransferOptions o;
        o.max_rotor_acceleration = bad;
        try {
            plan_transfer(hover(0, 0, 1, 0.0), hover(1, 0, 1, 0.0), v, o);
            FAIL("accepted max_rotor_acceleration = " << bad);
        } catch (const InvalidParameter& e) {
            CHECK(e.field() == "transfer.max_rotor_acceleration");
        }
        o = TransferOptions{};
        o.max_end_angular_acceleration_jump = bad;
        try {
            plan_transfer(hover(0, 0, 1, 0.0), hover(1, 0, 1, 0.0), v, o);
            FAIL("accepted max_end_angular_acceleration_jump = " << bad);
        } catch (const InvalidParameter& e) {
            CHECK(e.field() == "transfer.max_end_angular_acceleration_jump");
        }
        PlannerOptions p;
        p.polish_max_rotor_acceleration = bad;
        try {
            p.validate();
            FAIL("accepted polish_max_rotor_acceleration = " << bad);
        } catch (const InvalidParameter& e) {
            CHECK(e.field() == "planner.polish_max_rotor_acceleration");
        }
    }
}

TEST_CASE("Gradient shape search shortens the paper's hover-to-hover transfer", "[transfer][algorithm2][shape]") {
    const VehicleParams v = default_vehicle();
    const FlatState a = hover(0, 4, 3, -3 * kPi / 4), b = hover(0, -4, 3, -3 * kPi / 4);
    const TransferResult minimal = plan_transfer(a, b, v);
    TransferOptions o;
    o.extra_position_control_points = 4;
    o.extra_yaw_control_points = 1;
    o.shape_search = TransferShapeSearch::Gradient;
    const TransferResult r = plan_transfer(a, b, v, o);
    REQUIRE(r.feasible());
    CHECK(r.duration < minimal.duration);
    check_certified_transfer(a, b, r, v);
}

namespace {

// A boundary state with its own snap and yaw_acc (as a maneuver's), moderate enough that its
// rotor speeds stay inside the bounds.
FlatState with_snap(FlatState s, std::mt19937& rng) {
    s.snap = Eigen::Vector3d(uniform(rng, -8, 8), uniform(rng, -8, 8), uniform(rng, -4, 4));
    s.yaw_acc = uniform(rng, -0.5, 0.5);
    return s;
}

}  // namespace

TEST_CASE("Snap-continuous ends: meet the boundary snap and yaw_acc, C4 / C2 at every knot, certified, never longer",
          "[transfer][algorithm2][shape][snap_continuous]") {
    // The transfer must meet both boundary states up to snap and yaw_acc (so omega_dot does not
    // step where it meets a maneuver) and stay continuous to snap / yaw_acc at every knot; all of
    // it checked on splines rebuilt from the control points by Cox-de Boor (independent_checker).
    std::mt19937 rng(2024);
    const VehicleParams v = default_vehicle();
    int checked = 0;
    for (int trial = 0; trial < 4; ++trial) {
        const FlatState a = with_snap(random_state(rng, 1.5, 2.0, 2.0), rng);
        const FlatState b = with_snap(random_state(rng, 1.5, 2.0, 2.0), rng);
        double previous = std::numeric_limits<double>::infinity();
        for (int extra = 0; extra <= 3; ++extra) {
            TransferOptions o;
            o.snap_continuous_ends = true;
            o.extra_position_control_points = extra;
            o.shape_search = TransferShapeSearch::Gradient;
            const TransferResult r = plan_transfer(a, b, v, o);
            INFO("trial " << trial << ", extra " << extra << ": " << r.reason);
            REQUIRE(r.feasible());
            CHECK(r.duration <= previous);  // more freedom: never longer
            previous = r.duration;
            const TransferTrajectory& tr = *r.trajectory;
            CHECK(r.shape.snap_continuous_ends);
            CHECK(tr.position_spline().num_control_points() <= 10 + extra);
            CHECK(independent_violation_1khz(tr, v) <= 0.005);  // certified
            // Position to snap and yaw to yaw_acc, each relative (independent::state_difference).
            const independent::TransferSplines ref(tr);
            FlatState goal = b;
            goal.yaw = unwrap_yaw_near(b.yaw, a.yaw);
            CHECK(independent::state_difference(ref.state(0.0), a) < 1e-8);
            CHECK(independent::state_difference(ref.state(tr.duration(), true), goal) < 1e-8);
            for (const double t : ref.breaks)  // both sides of every knot of either spline
                CHECK(independent::state_difference(ref.state(t, true), ref.state(t, false)) < 1e-8);
            // So the body angular acceleration (finite differences of R along each side's own
            // expansion) meets the boundary states' own: no step at the junctions.
            CHECK(independent::end_angular_acceleration_jump(tr, a, goal, v) < 1e-3);
            ++checked;
        }
    }
    CHECK(checked == 16);
}

TEST_CASE("Snap-continuous ends: the Both search and free knots never give a longer transfer, and keep the ends",
          "[transfer][algorithm2][shape][snap_continuous]") {
    std::mt19937 rng(77);
    const VehicleParams v = default_vehicle();
    for (int trial = 0; trial < 2; ++trial) {
        const FlatState a = with_snap(random_state(rng, 1.5, 2.0, 2.0), rng);
        const FlatState b = with_snap(random_state(rng, 1.5, 2.0, 2.0), rng);
        TransferOptions o;
        o.snap_continuous_ends = true;
        const TransferResult minimal = plan_transfer(a, b, v, o);
        o.extra_position_control_points = 2;
        o.shape_search = TransferShapeSearch::Gradient;
        const TransferResult gradient = plan_transfer(a, b, v, o);
        o.shape_search = TransferShapeSearch::Both;
        const TransferResult both = plan_transfer(a, b, v, o);
        o.free_knots = true;
        const TransferResult knots = plan_transfer(a, b, v, o);
        REQUIRE(minimal.feasible());
        REQUIRE(gradient.feasible());
        REQUIRE(both.feasible());
        REQUIRE(knots.feasible());
        CHECK(gradient.duration <= minimal.duration);
        CHECK(both.duration <= gradient.duration);
        CHECK(knots.duration <= both.duration);
        for (const TransferResult* r : {&both, &knots}) {
            // Free knots' short pieces: the two evaluations' round-off grows as the inverse fifth
            // power of the piece at degree 5 (see independent_violation_1khz).
            const double shortest = (r->trajectory->position_polynomial().breaks().tail(
                                         r->trajectory->position_polynomial().num_pieces()) -
                                     r->trajectory->position_polynomial().breaks().head(
                                         r->trajectory->position_polynomial().num_pieces()))
                                        .minCoeff();
            INFO("shortest piece " << shortest << " s");
            CHECK(independent_violation_1khz(*r->trajectory, v, r == &both ? 1e-8 : 1e-4) <= 0.005);
            CHECK(independent::end_angular_acceleration_jump(*r->trajectory, a, b, v) < 1e-3);
            // The plan rebuilds a transfer from its shape: the same trajectory.
            const TransferTrajectory rebuilt(a, b, r->duration, r->shape);
            CHECK(independent::state_difference(rebuilt.evaluate(0.5 * r->duration),
                                                r->trajectory->evaluate(0.5 * r->duration)) < 1e-9);
        }
    }
}

TEST_CASE("Snap-continuous ends: a shape too small for them and a boundary state whose snap needs more than "
          "the rotors give are refused by name",
          "[transfer][snap_continuous]") {
    const VehicleParams v = default_vehicle();
    TransferShape shape;
    shape.snap_continuous_ends = true;  // 8 / 4 points: the paper's counts, too few for 5 / 3 end conditions
    const FlatState a = hover(0, 0, 2, 0), b = hover(2, 0, 2, 0);
    try {
        TransferTrajectory(a, b, 1.0, shape);
        FAIL("no exception");
    } catch (const InvalidParameter& e) {
        CHECK(e.field() == "shape.position_control_points");
    }
    shape = minimal_transfer_shape(true);
    CHECK(shape.position_control_points == 10);
    CHECK(shape.yaw_control_points == 6);
    CHECK_NOTHROW(TransferTrajectory(a, b, 1.0, shape));
    FlatState spinning = a;
    spinning.yaw_acc = 200.0;  // rad/s^2: a yaw torque far beyond k_m w_max^2
    TransferOptions o;
    o.snap_continuous_ends = true;
    const TransferResult r = plan_transfer(spinning, b, v, o);
    CHECK_FALSE(r.feasible());
    CHECK(r.reason.find("snap-continuous") != std::string::npos);
    o.snap_continuous_ends = false;  // the paper's transfer ignores the yaw_acc: feasible
    CHECK(plan_transfer(spinning, b, v, o).feasible());
}

TEST_CASE("Snap-continuous ends: a boundary snap no minimal spline meets at any duration is met with extra points",
          "[transfer][algorithm2][shape][snap_continuous]") {
    // The end of paper (a)'s maneuver in the default plan (rounded): jerk 7 m/s^3 and snap 37 m/s^4,
    // which the minimal degree-5 spline to a hover meets only by swinging wide, infeasible at
    // every duration; the gradient levels, started from the paper's minimal transfer fitted to
    // their points, find certified transfers that meet it.
    const VehicleParams v = default_vehicle();
    FlatState a;
    a.position << -0.1423, 0.5078, 0.7977;
    a.velocity << 0.2191, 0.9882, 0.0978;
    a.acceleration << 1.2509, -0.0672, 0.3778;
    a.jerk << 7.1177, -0.3824, 0.2511;
    a.snap << 37.485, -2.0138, -19.209;
    a.yaw = -0.8428;
    a.yaw_rate = -0.0422;
    a.yaw_acc = -0.4670;
    const FlatState b = hover(3, -4, 3, kPi / 2);
    TransferOptions o;
    o.snap_continuous_ends = true;
    const TransferResult minimal = plan_transfer(a, b, v, o);
    CHECK_FALSE(minimal.feasible());
    for (const TransferShapeSearch search : {TransferShapeSearch::Gradient, TransferShapeSearch::Both}) {
        o.shape_search = search;
        o.extra_position_control_points = 2;
        const TransferResult r = plan_transfer(a, b, v, o);
        REQUIRE(r.feasible());
        CHECK(r.shape.snap_continuous_ends);
        CHECK(independent_violation_1khz(*r.trajectory, v) <= 0.005);
        CHECK(independent::end_angular_acceleration_jump(*r.trajectory, a, b, v) < 1e-3);
        const independent::TransferSplines ref(*r.trajectory);
        CHECK(independent::state_difference(ref.state(0.0), a) < 1e-8);
        if (search == TransferShapeSearch::Gradient) {  // never longer with more points (Both: than its gradient)
            o.extra_position_control_points = 3;
            CHECK(plan_transfer(a, b, v, o).duration <= r.duration);
        } else {
            o.shape_search = TransferShapeSearch::Gradient;
            CHECK(r.duration <= plan_transfer(a, b, v, o).duration);
        }
    }
}

TEST_CASE("Seeded duration search: a proven minimum is one by the independent check, a lower bound bounds it",
          "[transfer][algorithm2][shape]") {
    // The default polish's Subplex objective: the minimum duration of a shape near the last one,
    // its search started from the extrema the last search tracked. Checked against the unseeded
    // search of the same shape and the independent 1 kHz model.
    std::mt19937 rng(2027);
    std::normal_distribution<double> step(0.0, 0.05);
    const VehicleParams v = default_vehicle();
    TransferOptions o;
    const double tol = o.duration_tolerance;
    TransferShape shape = minimal_transfer_shape(false);
    shape.position_control_points += 2;
    shape.position_offsets = Eigen::Matrix3Xd::Zero(3, 2);
    int proven = 0, bounds = 0;
    for (int trial = 0; trial < 6; ++trial) {
        const FlatState a = random_state(rng, 1.5, 2.0, 2.0), b = random_state(rng, 1.5, 2.0, 2.0);
        const detail::TransferEnds ends{a, b, Eigen::Vector3d::Zero()};
        detail::Counters counters;
        detail::TransferEvaluator ev(ends, shape);
        std::vector<double> x(6, 0.0);
        ev.set_offsets(x.data());
        detail::DurationSearch first(ev, v, o, counters);
        const detail::MinimumDuration m0 = first.minimum();
        if (!m0.found) continue;
        const std::vector<detail::TrackedExtremum> seed = first.tracked();
        for (double& xi : x) xi += step(rng);  // a Subplex-sized move of the free points
        ev.set_offsets(x.data());
        const detail::MinimumDuration plain = detail::DurationSearch(ev, v, o, counters).minimum_near(m0.duration);
        if (!plain.found) continue;
        // The moved shape's trajectory of duration T, as the evaluator builds it (its splines).
        const auto trajectory = [&ev](double T) {
            ev.set_duration(T);
            auto [position, yaw] = ev.splines();
            return TransferTrajectory(std::move(position), std::move(yaw));
        };
        for (const double reference : {0.97 * plain.duration, 1.03 * plain.duration}) {
            const detail::MinimumDuration m =
                detail::DurationSearch(ev, v, o, counters).minimum_near_tracked(reference, seed);
            REQUIRE(m.found);
            INFO("trial " << trial << ", reference " << reference << ", unseeded " << plain.duration << ", seeded "
                          << m.duration << (m.proven ? " (proven)" : " (lower bound)"));
            if (m.proven) {
                ++proven;
                // Feasible (within the search checks' density) and minimal: 2 tolerances shorter
                // is infeasible, both by the independent model; the unseeded search agrees.
                CHECK(independent_violation_1khz(trajectory(m.duration), v) <= 0.005);
                CHECK(independent_violation_1khz(trajectory((1.0 - 2.0 * tol) * m.duration), v) >
                      0.0);
                CHECK(std::abs(m.duration - plain.duration) <= 2.0 * tol * plain.duration);
            } else {
                ++bounds;
                // Returned only above the reference (1 % above it), and never above the minimum.
                CHECK(m.duration >= 1.01 * reference);
                CHECK(m.duration <= (1.0 + tol) * plain.duration);
                CHECK(independent_violation_1khz(trajectory((1.0 - 2.0 * tol) * m.duration), v) >
                      0.0);
            }
        }
    }
    CHECK(proven >= 4);
    CHECK(bounds >= 4);
}
