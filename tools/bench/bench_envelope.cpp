// Benchmark of the flight envelope (issue 10, item 7): solve time and plan duration of
// paper examples (a) and (b) without limits (the ground a kilometre down: the paper's
// problem), with the default ground only, and with a full envelope (max_tilt 45 deg,
// max_speed 6 m/s, accelerations 8 m/s^2). Median over `runs` solves of each, in thread CPU
// time (CLOCK_THREAD_CPUTIME_ID): on a machine shared with other jobs the wall clock
// measures their load more than the solve. `evals` counts the objective evaluations of
// all cases: the limits change the search's path, not only the cost of each check.
//
//   bench_envelope [runs] [paper]      (defaults 9 and 0; paper = 1: the paper's Algorithm 1
//                                       configuration, local search and minimal splines)
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "aerograsp/planning/planner.hpp"
#include "bench_support.hpp"

using namespace aerograsp;

namespace {

struct Config {
    const char* name;
    FlightLimits limits;
};

std::vector<Config> configs() {
    FlightLimits none;
    none.ground = -1000.0;  // the ground cannot be switched off; a kilometre down it never binds
    none.ground_clearance = 0.0;
    const FlightLimits ground;  // the default
    FlightLimits full;
    full.max_tilt = M_PI / 4.0;
    full.max_speed = 6.0;
    full.max_horizontal_acceleration = 8.0;
    full.max_vertical_acceleration_up = 8.0;
    full.max_vertical_acceleration_down = 8.0;
    return {{"no limits", none}, {"ground only (default)", ground}, {"full envelope", full}};
}

}  // namespace

int main(int argc, char** argv) {
    const int runs = argc > 1 ? std::atoi(argv[1]) : 9;
    const bool paper = argc > 2 && std::atoi(argv[2]) != 0;
    PlannerOptions o;
    if (paper) {
        o.global_strategy = GlobalStrategy::None;
        o.polish_extra_control_points = 0;
    }
    std::printf("| example | envelope | median CPU solve (ms) | IQR (ms) | vs no limits | evals | plan T (s) | T vs no limits | case |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    const std::pair<const char*, GraspProblem> examples[] = {{"paper (a)", bench::paper_example_a()},
                                                              {"paper (b)", bench::paper_example_b()}};
    for (const auto& [name, base] : examples) {
        double reference_ms = 0.0, reference_T = 0.0;
        for (const Config& c : configs()) {
            GraspProblem p = base;
            p.limits = c.limits;
            std::vector<double> ms;
            PlanResult r;
            for (int i = 0; i < runs; ++i) {
                const double t0 = bench::thread_cpu_ms();
                r = plan_grasp(p, o);
                ms.push_back(bench::thread_cpu_ms() - t0);
            }
            const bench::Stats s = bench::stats(ms);
            const double T = r.feasible ? r.plan->total_time() : 0.0;
            int evaluations = 0;
            for (const CandidateOutcome& c : r.candidates) evaluations += c.evaluations;
            if (reference_ms == 0.0) reference_ms = s.median, reference_T = T;
            std::printf("| %s | %s | %.1f | [%.1f, %.1f] | %+.1f %% | %d | %.4f | %+.2f %% | %s |\n", name, c.name,
                        s.median, s.q1, s.q3, 100.0 * (s.median / reference_ms - 1.0), evaluations, T,
                        100.0 * (T / reference_T - 1.0),
                        r.feasible ? to_string(r.kind).c_str() : r.reason.c_str());
        }
    }
    return 0;
}
