// Shared by the benchmarks: order statistics of timings, thread CPU time (the paper's scenarios: paper_examples.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <ctime>
#include <vector>

#include "aerograsp/planning/paper_examples.hpp"
#include "aerograsp/planning/planner.hpp"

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

/// CPU time of the calling thread, ms: the planner is single-threaded, and on a shared
/// machine the wall clock measures the other jobs' load more than the solve.
inline double thread_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

using aerograsp::paper_example_a;  // the paper's scenarios live in the library
using aerograsp::paper_example_b;

}  // namespace aerograsp::bench
