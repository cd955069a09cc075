// Shared by the benchmarks: order statistics of timings and the paper's two scenarios.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "aerograsp/planner.hpp"

namespace aerograsp::bench {

/// Median, quartiles and extremes of a sample.
struct Stats {
    double median, q1, q3, min, max;
};

inline Stats stats(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
    return {at(0.5), at(0.25), at(0.75), v.front(), v.back()};
}

/// Sec. V, Fig. 6: hover (0, 4, 3) -> hover (0, -4, 3), yaw -3 pi/4, target (0, 0, 0.478) at +1 m/s along y.
inline GraspProblem paper_example_a() {
    GraspProblem p;
    p.start.position = {0, 4, 3};
    p.start.yaw = -3 * M_PI / 4;
    p.goal.position = {0, -4, 3};
    p.goal.yaw = -3 * M_PI / 4;
    p.target.position = {0, 0, 0.478};
    p.target.velocity = {0, 1, 0};
    return p;
}

/// Sec. V, Fig. 7: hover (-1, 4, 3), yaw 0 -> hover (3, -4, 3), yaw pi/2, same target.
inline GraspProblem paper_example_b() {
    GraspProblem p = paper_example_a();
    p.start.position = {-1, 4, 3};
    p.start.yaw = 0.0;
    p.goal.position = {3, -4, 3};
    p.goal.yaw = M_PI / 2;
    return p;
}

}  // namespace aerograsp::bench
