// Shared by the benchmarks that compare planner configurations (bench_plan_time, lag_check):
// a configuration's name and its PlannerOptions.
//
// Names: s<N> (Subplex, N extra position control points), g<N> (gradient shape search, N
// points), b<N> (both, the shorter kept: the default search) and 0 (no polish), each optionally
// followed by y<M> (M extra yaw control points, e.g. b2y2), k (free knot placement, e.g. b2k),
// l<N> (N bounded levels, PlannerOptions::polish_bounded_extra_control_points) and r<A>
// (PlannerOptions::polish_max_rotor_acceleration A rad/s^2) and j<A>
// (PlannerOptions::polish_max_end_angular_acceleration_jump A rad/s^2), e.g. g3r4500, b2l1r4500,
// g3j8 (each suffix read up to the next letter), and c (snap-continuous ends,
// TransferOptions::snap_continuous_ends, on every transfer of the plan: e.g. b2c, g4c, g2kc).
#pragma once

#include <cstdlib>
#include <limits>
#include <string>

#include "aerograsp/planning/planner.hpp"

namespace aerograsp::bench {

struct Configuration {
    std::string name;
    int extra = 0;
    int yaw_extra = 0;  // "y<N>" suffix: N extra yaw control points
    bool free_knots = false;  // "k" suffix: TransferOptions::free_knots
    bool snap_continuous = false;  // "c" suffix: TransferOptions::snap_continuous_ends
    // "r<A>" suffix: PlannerOptions::polish_max_rotor_acceleration A rad/s^2 (e.g. g3r4500)
    double max_rotor_acceleration = std::numeric_limits<double>::infinity();
    // "j<A>" suffix: PlannerOptions::polish_max_end_angular_acceleration_jump A rad/s^2 (e.g. g3j8)
    double max_end_jump = std::numeric_limits<double>::infinity();
    int bounded = 0;  // "l<N>" suffix: PlannerOptions::polish_bounded_extra_control_points N (e.g. b2l1r4500)
    TransferShapeSearch search = TransferShapeSearch::Subplex;
};

inline Configuration parse_configuration(const std::string& text) {
    Configuration c{text};
    if (text.empty()) return c;
    if (text[0] == 's' || text[0] == 'g' || text[0] == 'b') {
        c.search = text[0] == 'g'   ? TransferShapeSearch::Gradient
                   : text[0] == 'b' ? TransferShapeSearch::Both
                                    : TransferShapeSearch::Subplex;
        c.extra = std::atoi(text.c_str() + 1);
    } else {
        c.extra = std::atoi(text.c_str());
    }
    const std::size_t y = text.find('y');
    if (y != std::string::npos) c.yaw_extra = std::atoi(text.c_str() + y + 1);
    c.free_knots = text.find('k') != std::string::npos;
    c.snap_continuous = text.find('c') != std::string::npos;
    const std::size_t l = text.find('l');
    if (l != std::string::npos) c.bounded = std::atoi(text.c_str() + l + 1);
    const std::size_t j = text.find('j');
    if (j != std::string::npos) c.max_end_jump = std::atof(text.c_str() + j + 1);
    const std::size_t r = text.find('r');
    if (r != std::string::npos) c.max_rotor_acceleration = std::atof(text.c_str() + r + 1);
    return c;
}

inline PlannerOptions options_of(const Configuration& c) {
    PlannerOptions o;
    o.polish_extra_control_points = c.extra;
    o.polish_extra_yaw_control_points = c.yaw_extra;
    o.transfer.free_knots = c.free_knots;
    o.transfer.snap_continuous_ends = c.snap_continuous;
    o.polish_max_rotor_acceleration = c.max_rotor_acceleration;
    o.polish_bounded_extra_control_points = c.bounded;
    o.polish_max_end_angular_acceleration_jump = c.max_end_jump;
    o.transfer.shape_search = c.search;
    return o;
}

}  // namespace aerograsp::bench
