// Benchmark of the compound planner (issue 3, section 5): one full three-case plan of paper
// example (a), median and spread over many runs; and, to choose the default local search,
// every NLopt algorithm on the same seeded random problems (total time and solve time).
//
//   bench_planner [runs] [random_problems]     (defaults 30 and 40; idle machine, one core)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "aerograsp/planner.hpp"

using namespace aerograsp;

namespace {

struct Stats {
    double median, q1, q3, min, max;
};

Stats stats(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    auto at = [&](double q) { return v[static_cast<size_t>(q * (v.size() - 1))]; };
    return {at(0.5), at(0.25), at(0.75), v.front(), v.back()};
}

GraspProblem paper_example_a() {
    GraspProblem p;
    p.start.position = {0, 4, 3};
    p.start.yaw = -3 * M_PI / 4;
    p.goal.position = {0, -4, 3};
    p.goal.yaw = -3 * M_PI / 4;
    p.target.position = {0, 0, 0.478};
    p.target.velocity = {0, 1, 0};
    return p;
}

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

void bench_paper_plan(int runs) {
    const GraspProblem p = paper_example_a();
    std::vector<double> ms;
    double total = 0.0;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const PlanResult r = plan_grasp(p);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        total = r.plan->total_time();
    }
    const Stats s = stats(ms);
    std::printf("full plan, paper (a), 3 cases: median %.1f ms  IQR [%.1f, %.1f]  min %.1f  max %.1f  (T = %.4f s)\n",
                s.median, s.q1, s.q3, s.min, s.max, total);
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
        PlannerOptions o;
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

}  // namespace

int main(int argc, char** argv) {
    const int runs = argc > 1 ? std::max(3, std::atoi(argv[1])) : 30;
    const int problems = argc > 2 ? std::max(1, std::atoi(argv[2])) : 40;
    bench_paper_plan(runs);
    compare_algorithms(problems);
    return 0;
}
