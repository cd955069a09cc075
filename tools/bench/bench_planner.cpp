// Benchmark of the compound planner (issue 3, section 5): one full three-case plan of paper
// example (a), median and spread over many runs; and, to choose the default local search,
// every NLopt algorithm on the same seeded random problems (total time and solve time).
//
//   bench_planner [runs] [random_problems] [global_problems]
//       (defaults 30, 40 and 0; idle machine, one core). With global_problems > 0 it also
//       compares the global stages against the local search from the hovering guess on
//       both paper examples and that many seeded random problems (issue 6, item 1).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "aerograsp/planning/planner.hpp"
#include "bench_support.hpp"

using namespace aerograsp;

namespace {

using bench::paper_example_a;
using bench::paper_example_b;
using bench::stats;

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// Hover or moving boundary states around the target, as in tests/python/test_plan_cli.py.
GraspProblem random_problem(std::mt19937& rng) {
    GraspProblem p;
    p.gripper.alpha = uniform(rng, -M_PI, M_PI);
    p.gripper.beta = uniform(rng, 2.2, 2.9);
    p.gripper.rho = uniform(rng, 0.25, 0.45);
    p.gripper.grasp_time_min = uniform(rng, 0.3, 0.7);
    for (FlatState* s : {&p.start, &p.goal}) {
        s->position = {uniform(rng, -4, 4), uniform(rng, -4, 4), uniform(rng, 2, 4)};
        s->yaw = uniform(rng, -M_PI, M_PI);
        if (uniform(rng, 0, 1) < 0.5) {
            s->velocity = {uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5)};
            s->acceleration = {uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5), uniform(rng, -1.5, 1.5)};
        }
    }
    p.target.position = {uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, 0.2, 1.0)};
    p.target.velocity = {uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -0.2, 0.2)};
    return p;
}

void bench_paper_plan(int runs, bool paper_configuration) {
    const GraspProblem p = paper_example_a();
    PlannerOptions o;
    if (paper_configuration) {  // Algorithm 1 as in the paper: local search, minimal splines
        o.global_strategy = GlobalStrategy::None;
        o.polish_extra_control_points = 0;
    }
    std::vector<double> ms;
    double total = 0.0;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const PlanResult r = plan_grasp(p, o);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        total = r.plan->total_time();
    }
    const bench::Stats s = stats(ms);
    std::printf("full plan, paper (a), 3 cases, %s: median %.1f ms  IQR [%.1f, %.1f]  min %.1f  max %.1f  "
                "(T = %.4f s)\n",
                paper_configuration ? "paper's Algorithm 1" : "default (global + richer transfers)", s.median, s.q1,
                s.q3, s.min, s.max, total);
}

void compare_algorithms(int problems) {
    const LocalAlgorithm algorithms[] = {LocalAlgorithm::Bobyqa, LocalAlgorithm::Cobyla, LocalAlgorithm::Subplex,
                                         LocalAlgorithm::NelderMead};
    std::vector<GraspProblem> set;
    std::mt19937 rng(2012);
    for (int i = 0; i < problems; ++i) set.push_back(random_problem(rng));
    // total[a][i]: best total time of algorithm a on problem i (0 when infeasible).
    std::vector<std::vector<double>> total(4, std::vector<double>(set.size(), 0.0)), ms(4);
    for (int a = 0; a < 4; ++a) {
        PlannerOptions o;  // the paper's Algorithm 1: local search only, minimal splines
        o.global_strategy = GlobalStrategy::None;
        o.polish_extra_control_points = 0;
        o.local_algorithm = algorithms[a];
        for (std::size_t i = 0; i < set.size(); ++i) {
            const PlanResult r = plan_grasp(set[i], o);
            ms[a].push_back(r.solve_time_s * 1e3);
            if (r.feasible) total[a][i] = r.plan->total_time();
        }
    }
    std::printf("%-12s %10s %14s %12s\n", "algorithm", "median ms", "mean T/T_best", "best of 4");
    for (int a = 0; a < 4; ++a) {
        double ratio = 0.0;
        int n = 0, wins = 0;
        for (std::size_t i = 0; i < set.size(); ++i) {
            double best = 1e300;
            for (int b = 0; b < 4; ++b)
                if (total[b][i] > 0.0) best = std::min(best, total[b][i]);
            if (total[a][i] <= 0.0) continue;
            ratio += total[a][i] / best;
            ++n;
            wins += total[a][i] <= best * (1 + 1e-6);
        }
        std::printf("%-12s %10.1f %14.4f %9d/%d\n", to_string(algorithms[a]).c_str(), stats(ms[a]).median,
                    n ? ratio / n : 0.0, wins, n);
    }
}

void compare_global(int problems) {
    std::vector<GraspProblem> set{paper_example_a(), paper_example_b()};
    std::mt19937 rng(6);
    for (int i = 0; i < problems; ++i) set.push_back(random_problem(rng));
    const GlobalStrategy strategies[] = {GlobalStrategy::None, GlobalStrategy::Multistart, GlobalStrategy::DirectL};
    std::vector<std::vector<double>> total(3), ms(3);
    for (int k = 0; k < 3; ++k) {
        PlannerOptions o;
        o.global_strategy = strategies[k];
        o.polish_extra_control_points = 0;  // the stages alone, on the paper's minimal splines
        for (const GraspProblem& p : set) {
            const PlanResult r = plan_grasp(p, o);
            total[k].push_back(r.feasible ? r.plan->total_time() : 0.0);
            ms[k].push_back(r.solve_time_s * 1e3);
        }
    }
    // Richer transfers: the DIRECT-L search, then the winners' transfers re-solved with one
    // or two extra position control points optimized with T, against the minimal splines.
    for (int extra : {1, 2}) {
        PlannerOptions o;
        o.global_strategy = GlobalStrategy::DirectL;
        o.polish_extra_control_points = extra;
        int shorter = 0, n = 0;
        double gain_sum = 0.0, gain_max = 0.0;
        std::vector<double> polish_ms;
        for (std::size_t i = 0; i < set.size(); ++i) {
            const PlanResult r = plan_grasp(set[i], o);
            if (!r.feasible || total[2][i] <= 0.0) continue;
            polish_ms.push_back(r.solve_time_s * 1e3 - ms[2][i]);
            const double gain = (total[2][i] - r.plan->total_time()) / total[2][i];
            if (i < 2) std::printf("paper (%c) with %d extra control point(s): %.4f s (minimal splines %.4f s)\n",
                                   i == 0 ? 'a' : 'b', extra, r.plan->total_time(), total[2][i]);
            if (i < 2) continue;
            ++n;
            if (gain > 1e-9) ++shorter, gain_sum += gain, gain_max = std::max(gain_max, gain);
        }
        std::printf("%d extra control point(s) vs minimal splines on %d random problems: shorter in %d "
                    "(mean gain when shorter %.2f %%, max %.2f %%); extra solve time median %.0f ms\n",
                    extra, n, shorter, shorter ? 100.0 * gain_sum / shorter : 0.0, 100.0 * gain_max,
                    polish_ms.empty() ? 0.0 : stats(polish_ms).median);
    }
    std::printf("paper (a): local %.4f s, multistart %.4f s, direct_l %.4f s\n", total[0][0], total[1][0], total[2][0]);
    std::printf("paper (b): local %.4f s, multistart %.4f s, direct_l %.4f s\n", total[0][1], total[1][1], total[2][1]);
    for (int k = 1; k < 3; ++k) {
        int shorter = 0, longer = 0, n = 0;
        double gain_sum = 0.0, gain_max = 0.0;
        for (std::size_t i = 2; i < set.size(); ++i) {
            if (total[0][i] <= 0.0 || total[k][i] <= 0.0) continue;
            ++n;
            const double gain = (total[0][i] - total[k][i]) / total[0][i];
            if (gain > 1e-9) ++shorter, gain_sum += gain, gain_max = std::max(gain_max, gain);
            if (gain < -1e-9) ++longer;
        }
        std::printf("%-10s vs local on %d random problems: shorter in %d (mean gain when shorter %.2f %%, max %.2f %%), "
                    "longer in %d; median solve %.0f ms (local %.0f ms)\n",
                    to_string(strategies[k]).c_str(), n, shorter, shorter ? 100.0 * gain_sum / shorter : 0.0,
                    100.0 * gain_max, longer, stats(ms[k]).median, stats(ms[0]).median);
    }
}

}  // namespace

int main(int argc, char** argv) {
    const int runs = argc > 1 ? std::max(3, std::atoi(argv[1])) : 30;
    const int problems = argc > 2 ? std::max(1, std::atoi(argv[2])) : 40;
    const int global_problems = argc > 3 ? std::max(0, std::atoi(argv[3])) : 0;
    bench_paper_plan(runs, true);
    bench_paper_plan(std::max(3, runs / 5), false);
    compare_algorithms(problems);
    if (global_problems > 0) compare_global(global_problems);
    return 0;
}
