// Stress target of Algorithm 2 (in the manner of ruckig's random tests): seeded random pairs
// of flat states, each planned by plan_transfer and checked by the independent checker of the
// C++ tests (tests/cpp/independent_checker.hpp: Cox-de Boor splines from the control points,
// rotor speeds by finite differences of R(t) and eq. (1), at 1 kHz, T and both limits of every
// break). Run on demand, never part of the test suite:
//
//   cmake -S . -B build -DAEROGRASP_BUILD_BENCHMARKS=ON && cmake --build build --target stress_transfer
//   build/tools/stress_transfer [pairs=100000] [seed=1] [extra_every=20] [minimal_every=10]
//
// Pair k draws from std::mt19937(seed * 1000003 + k), so any pair is reproduced alone by its
// index. The vehicle is the 2.2 kg quadrotor of the break-point report (k_f 1.1e-5, k_m 2e-7,
// l 0.3, J diag(0.03, 0.035, 0.06), w in [120, 800] rad/s); states are hovering or moving
// (velocity, acceleration, jerk, yaw rate) in a 6 m box. Every `extra_every`-th pair uses 2
// extra position control points (the shape search), every `minimal_every`-th feasible pair is
// also checked for minimality (the same shape 1 % shorter must violate the bounds).
//
// Checked for every feasible answer: the worst independent violation (must be <= 1e-6: the
// certified extrema are exact, the sampled ones can only be lower), the largest difference of
// evaluate(t) from the checker's state (<= 1e-8: catches a wrong piece at a break), the
// boundary states (r..r''' and psi, psi' within 1e-6). Prints the counts, the worst values
// with the pair index that produced them, and the time; exits 1 if any check failed.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "aerograsp/errors.hpp"
#include "aerograsp/transfer/transfer.hpp"
#include "independent_checker.hpp"

using namespace aerograsp;

namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kViolationTolerance = 1e-6;  // relative to the bound
constexpr double kStateTolerance = 1e-8;      // relative, per quantity
constexpr double kBoundaryTolerance = 1e-6;   // m, m/s, ..., rad, rad/s

VehicleParams stress_vehicle() {
    VehicleParams v;
    v.mass = 2.2;
    v.k_f = 1.1e-5;
    v.k_m = 2e-7;
    v.arm_length = 0.3;
    v.inertia = Eigen::Vector3d(0.03, 0.035, 0.06).asDiagonal();
    v.rotor_speed_min = 120.0;
    v.rotor_speed_max = 800.0;
    return v;
}

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// Half the states hover; the others move with moderate velocity, acceleration and jerk.
FlatState random_state(std::mt19937& rng) {
    FlatState s;
    s.position << uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, 1, 7);
    s.yaw = uniform(rng, -kPi, kPi);
    if (uniform(rng, 0, 1) < 0.5) return s;
    for (int i = 0; i < 3; ++i) {
        s.velocity(i) = uniform(rng, -2, 2);
        s.acceleration(i) = uniform(rng, -2, 2);
        s.jerk(i) = uniform(rng, -2, 2);
    }
    s.velocity.z() *= 0.25;
    s.acceleration.z() *= 0.25;
    s.yaw_rate = uniform(rng, -0.5, 0.5);
    return s;
}

double boundary_error(const FlatState& expected, const FlatState& got) {
    double e = std::max({(got.position - expected.position).norm(), (got.velocity - expected.velocity).norm(),
                         (got.acceleration - expected.acceleration).norm(), (got.jerk - expected.jerk).norm()});
    e = std::max(e, std::abs(std::remainder(got.yaw - expected.yaw, 2 * kPi)));
    return std::max(e, std::abs(got.yaw_rate - expected.yaw_rate));
}

struct Worst {
    double value = -1e300;
    long pair = -1;
    void update(double v, long k) {
        if (v > value) {
            value = v;
            pair = k;
        }
    }
};

long argument(int argc, char** argv, int i, long fallback) {
    if (argc <= i) return fallback;
    char* end = nullptr;
    const long value = std::strtol(argv[i], &end, 10);
    if (*end != '\0' || value < 0) {
        std::fprintf(stderr, "error: argument %d: '%s' is not a non-negative integer\n", i, argv[i]);
        std::exit(2);
    }
    return value;
}

}  // namespace

int main(int argc, char** argv) {
    const long pairs = argument(argc, argv, 1, 100000);
    const long seed = argument(argc, argv, 2, 1);
    const long extra_every = argument(argc, argv, 3, 20);
    const long minimal_every = argument(argc, argv, 4, 10);
    const VehicleParams v = stress_vehicle();

    long feasible = 0, infeasible = 0, with_extra = 0, minimality_checked = 0, failures = 0, not_minimal = 0;
    long samples = 0;
    Worst violation, mismatch, boundary, shorter_violation_min;
    shorter_violation_min.value = -1e300;  // tracks -(violation of the 1 % shorter one)
    const auto start = std::chrono::steady_clock::now();
    for (long k = 0; k < pairs; ++k) {
        std::mt19937 rng(static_cast<std::mt19937::result_type>(seed * 1000003 + k));
        const FlatState a = random_state(rng), b = random_state(rng);
        TransferOptions options;
        if (extra_every > 0 && k % extra_every == 0) {
            options.extra_position_control_points = 2;
            ++with_extra;
        }
        const TransferResult r = plan_transfer(a, b, v, options);
        if (!r.feasible()) {
            ++infeasible;
            if (r.reason.empty() || r.trajectory) {
                std::printf("FAIL pair %ld: infeasible without a reason, or with a trajectory\n", k);
                ++failures;
            }
            continue;
        }
        ++feasible;
        const TransferTrajectory& tr = *r.trajectory;
        const independent::TransferCheck c = independent::check_transfer(tr, v);
        samples += c.samples;
        violation.update(c.worst_violation, k);
        mismatch.update(c.state_mismatch, k);
        const independent::TransferSplines ref(tr);
        FlatState goal = b;
        goal.yaw = unwrap_yaw_near(b.yaw, a.yaw);
        const double e = std::max(boundary_error(a, ref.state(0.0)), boundary_error(goal, ref.state(tr.duration(), true)));
        boundary.update(e, k);
        const bool failed = c.worst_violation > kViolationTolerance || c.state_mismatch > kStateTolerance ||
                            e > kBoundaryTolerance;
        if (failed) {
            ++failures;
            std::printf("FAIL pair %ld: T = %.9g s, violation %.3g at t = %.9g s, evaluate() off by %.3g at t = %.9g s, "
                        "boundary error %.3g\n",
                        k, tr.duration(), c.worst_violation, c.worst_time, c.state_mismatch, c.mismatch_time, e);
        }
        if (minimal_every > 0 && feasible % minimal_every == 0) {
            ++minimality_checked;
            const TransferTrajectory shorter(a, b, 0.99 * tr.duration(), r.shape);
            const double w = independent::check_transfer(shorter, v).worst_violation;
            shorter_violation_min.update(-w, k);
            if (!(w > 0.0)) ++not_minimal;  // reported, not a failure: feasibility is not monotonic in T
        }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    std::printf("stress_transfer: %ld pairs (seed %ld), %ld with 2 extra position control points\n", pairs, seed,
                with_extra);
    std::printf("  feasible %ld, infeasible %ld (each with its reason)\n", feasible, infeasible);
    std::printf("  independent rotor-speed samples: %ld\n", samples);
    std::printf("  worst violation (relative to the bound, <= %.0e passes): %.3e (pair %ld)\n", kViolationTolerance,
                violation.value, violation.pair);
    std::printf("  worst evaluate() vs Cox-de Boor state (<= %.0e passes): %.3e (pair %ld)\n", kStateTolerance,
                mismatch.value, mismatch.pair);
    std::printf("  worst boundary error (<= %.0e passes): %.3e (pair %ld)\n", kBoundaryTolerance, boundary.value,
                boundary.pair);
    std::printf("  minimality: %ld checked, %ld where 1 %% shorter was still feasible; smallest violation 1 %% "
                "shorter: %.3e (pair %ld)\n",
                minimality_checked, not_minimal, -shorter_violation_min.value, shorter_violation_min.pair);
    std::printf("  failures: %ld\n", failures);
    std::printf("  time: %.1f s (%.2f ms per pair)\n", seconds, pairs > 0 ? 1e3 * seconds / pairs : 0.0);
    return failures == 0 ? 0 : 1;
}
