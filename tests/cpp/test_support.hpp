// Helpers shared by the C++ tests: seeded random draws and an analytic smooth flat
// trajectory whose derivatives are known in closed form (independent of the library).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/planning/paper_examples.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/transfer/piecewise_polynomial.hpp"

namespace aerograsp::test {

inline double uniform(std::mt19937& rng, double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// A seeded random flat state: position in [-3, 3]^2 x [z_min, z_max] (m); velocity,
/// acceleration and jerk uniform per axis, scaled by speed, acc and jerk (the vertical
/// velocity and acceleration half as wide); yaw anywhere, yaw rate within 0.5 rad/s.
inline FlatState random_flat_state(std::mt19937& rng, double speed, double acc, double jerk, double z_min,
                                   double z_max) {
    FlatState s;
    s.position = Eigen::Vector3d(uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, z_min, z_max));
    s.velocity = Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -0.5, 0.5)) * speed;
    s.acceleration = Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -0.5, 0.5)) * acc;
    s.jerk = Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)) * jerk;
    s.yaw = uniform(rng, -M_PI, M_PI);
    s.yaw_rate = uniform(rng, -0.5, 0.5);
    return s;
}

/// A rows x cols matrix of seeded uniform draws in [-scale, scale] (Eigen's Random is not
/// seeded by the test and would make a failure irreproducible across runs and platforms).
inline Eigen::MatrixXd random_matrix(std::mt19937& rng, int rows, int cols, double scale = 1.0) {
    Eigen::MatrixXd m(rows, cols);
    for (int j = 0; j < cols; ++j)
        for (int i = 0; i < rows; ++i) m(i, j) = uniform(rng, -scale, scale);
    return m;
}

/// r(t) = c + A sin(w t + phi) per axis, psi(t) = p0 + pa sin(pw t): every derivative analytic.
struct SineTrajectory {
    Eigen::Vector3d center{0.2, -0.1, 2.0}, amplitude{0.6, 0.4, 0.3}, frequency{1.3, 0.9, 1.7}, phase{0.1, 0.7, 1.2};
    double yaw0 = 0.3, yaw_amplitude = 0.5, yaw_frequency = 1.1;

    FlatState operator()(double t) const {
        FlatState s;
        for (int i = 0; i < 3; ++i) {
            const double w = frequency[i], a = amplitude[i], x = w * t + phase[i];
            s.position[i] = center[i] + a * std::sin(x);
            s.velocity[i] = a * w * std::cos(x);
            s.acceleration[i] = -a * w * w * std::sin(x);
            s.jerk[i] = -a * w * w * w * std::cos(x);
            s.snap[i] = a * w * w * w * w * std::sin(x);
        }
        const double w = yaw_frequency, x = w * t;
        s.yaw = yaw0 + yaw_amplitude * std::sin(x);
        s.yaw_rate = yaw_amplitude * w * std::cos(x);
        s.yaw_acc = -yaw_amplitude * w * w * std::sin(x);
        return s;
    }
};

using aerograsp::paper_example_a;  // the paper's scenarios live in the library
using aerograsp::paper_example_b;

/// The planner settings of the closed-loop re-planning tests: 10 % of the rotor range kept for
/// feedback, and the local search alone (as the re-plans use it), which keeps the tests short.
inline PlannerOptions closed_loop_planner() {
    PlannerOptions o;
    o.rotor_speed_margin = 0.1;
    o.max_evaluations = 80;
    o.global_strategy = GlobalStrategy::None;
    o.polish_extra_control_points = 0;
    return o;
}

/// Paper example (a) planned once with closed_loop_planner(), shared by the tests that fly it.
inline const PlanResult& initial_plan_a() {
    static const PlanResult r = plan_grasp(paper_example_a(), closed_loop_planner());
    return r;
}

// Left and right limits of derivatives 0..max_order of a piecewise polynomial at every
// interior break, relative to the size of the derivative there.
inline double worst_break_jump(const PiecewisePolynomial& pp, int max_order) {
    double worst = 0.0;
    for (int k = 1; k < pp.num_pieces(); ++k) {
        const double length = pp.breaks()(k) - pp.breaks()(k - 1);
        for (int order = 0; order <= max_order; ++order) {
            const Eigen::VectorXd left = pp.evaluate_piece(k - 1, length, order), right = pp.evaluate_piece(k, 0.0, order);
            worst = std::max(worst, (left - right).norm() / (1.0 + right.norm()));
        }
    }
    return worst;
}

}  // namespace aerograsp::test
