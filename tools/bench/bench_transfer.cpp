// Benchmark of one Algorithm 2 solve (issue 3, section 5): hover -> a non-hovering maneuver
// start (velocity (1, 1, 0) m/s, acceleration (2, 0, 0) m/s^2, yaw rate 0.5 rad/s), default
// vehicle and options. Reports the median and the spread over many runs, and a breakdown:
// how many flatness-map evaluations one solve spends and what they cost alone.
//
//   bench_transfer [runs]      (default 2000; run on an idle machine, one core)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/transfer/transfer.hpp"
#include "bench_support.hpp"

using namespace aerograsp;
using Clock = std::chrono::steady_clock;

namespace {

using bench::Stats;
using bench::stats;

void print(const char* name, const Stats& s) {
    std::printf("%-34s median %8.1f us   IQR [%7.1f, %7.1f]   min %7.1f   max %8.1f\n", name, s.median, s.q1, s.q3,
                s.min, s.max);
}

}  // namespace

int main(int argc, char** argv) {
    const int runs = argc > 1 ? std::max(10, std::atoi(argv[1])) : 2000;
    const VehicleParams vehicle = default_vehicle();
    FlatState start;
    start.position << 0.0, 0.0, 2.0;
    FlatState goal;
    goal.position << 1.0, 1.0, 2.0;
    goal.velocity << 1.0, 1.0, 0.0;
    goal.acceleration << 2.0, 0.0, 0.0;
    goal.yaw_rate = 0.5;

    TransferResult r = plan_transfer(start, goal, vehicle);  // warm-up (caches, factorization)
    if (!r.feasible()) {
        std::printf("unexpected: %s\n", r.reason.c_str());
        return 1;
    }
    std::vector<double> solve(runs);
    double sink = 0.0;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = Clock::now();
        const TransferResult x = plan_transfer(start, goal, vehicle);
        solve[i] = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
        sink += x.duration;
    }

    // The flatness map alone, on the returned trajectory's own samples.
    const int n_eval = 1000;
    std::vector<FlatState> samples(n_eval);
    for (int i = 0; i < n_eval; ++i) samples[i] = r.trajectory->evaluate(r.duration * i / (n_eval - 1));
    std::vector<double> per_eval(200);
    for (double& e : per_eval) {
        const auto t0 = Clock::now();
        for (const FlatState& s : samples) sink += flat_to_rotor_speeds(s, vehicle)(0);
        e = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / n_eval;
    }
    std::vector<double> evaluate(200);
    for (double& e : evaluate) {
        const auto t0 = Clock::now();
        for (int i = 0; i < n_eval; ++i) sink += r.trajectory->evaluate(r.duration * i / n_eval).snap(0);
        e = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / n_eval;
    }

    const Stats s = stats(solve), f = stats(per_eval), e = stats(evaluate);
    std::printf("Algorithm 2, hover -> non-hovering maneuver start: T = %.4f s, rotor speeds [%.1f, %.1f] rad/s\n",
                r.duration, r.rotor_speed_min, r.rotor_speed_max);
    std::printf("per solve: %d trajectories checked, %d rotor-speed evaluations (runs: %d)\n",
                r.duration_evaluations, r.rotor_speed_evaluations, runs);
    print("plan_transfer", s);
    std::printf("%-34s median %8.3f us\n", "flat_to_rotor_speeds (one call)", f.median);
    std::printf("%-34s median %8.3f us\n", "TransferTrajectory::evaluate", e.median);
    std::printf("flatness map share of a solve: %.0f %% (%d x %.3f us of %.1f us)\n",
                100.0 * r.rotor_speed_evaluations * f.median / s.median, r.rotor_speed_evaluations, f.median,
                s.median);
    std::printf("targets: <= 200 us (issue 3) %s, <= 50 us (issue 6) %s\n", s.median <= 200.0 ? "met" : "missed",
                s.median <= 50.0 ? "met" : "missed");
    return sink == 12345.0;  // keeps the optimizer from dropping the work
}
