// Benchmark of one warm-started re-plan (issue 6, items 3 and 5: <= 2 ms median on one core,
// so that re-planning runs at >= 50 Hz).
//
// Paper example (a) is planned from hover (the closed-loop settings: 10 % rotor margin,
// local search only); then, half-way through its transfer in, the target estimate is
// perturbed by a seeded random error (velocity up to 0.5 m/s, position up to 2 cm, any
// direction) and one replan() is timed, for several evaluation budgets. A full re-plan
// (300 evaluations) of the same problem gives the total time the budgeted ones are judged
// against. Then the cost of one objective evaluation is split into its parts (the fixed-
// timing transfer in and the minimum-time transfer out), timed separately.
//
// With --closed-loop it prints instead the README's table of closed-loop grasps with
// re-planning (simulate_with_replanning, the settings of tests/cpp/test_replanning.cpp)
// for each tested velocity error, over several noise seeds.
//
//   bench_replan [runs]                 (default 200; run pinned to one core: taskset -c 0)
//   bench_replan --closed-loop [seeds] [--mismatch] [--freeze S] [--min-improvement S]
//       [--blend S] [--latency S] [--max-angular-acceleration A] [--feed-forward]
//       [--allocation clamp|prioritized]
//       (default 5 seeds; --mismatch: a 5 % heavier vehicle with 20 ms motor lag and sensor
//       noise, and the replanner's max_angular_acceleration 15 rad/s^2 for such rotors;
//       --freeze, --min-improvement, --blend, --latency, --max-angular-acceleration: those
//       ReplannerOptions (freeze_time, min_improvement, blend_time, latency,
//       max_angular_acceleration; "inf" for none) instead of the defaults;
//       --feed-forward: the controller's motor-lag feed-forward with the true time constant;
//       --allocation: the controller's allocation at the rotor limits)
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "aerograsp/replanning/replanner.hpp"
#include "aerograsp/replanning/replanning_simulation.hpp"
#include "bench_support.hpp"

using namespace aerograsp;
using Clock = std::chrono::steady_clock;

namespace {

struct Stats {
    double median, q1, q3, p90, min, max;
};

Stats stats(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    auto at = [&](double q) { return v[static_cast<size_t>(q * (v.size() - 1))]; };
    return {at(0.5), at(0.25), at(0.75), at(0.9), v.front(), v.back()};
}

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

using bench::paper_example_a;

PlannerOptions closed_loop_planner() {
    PlannerOptions o;
    o.rotor_speed_margin = 0.1;
    o.global_strategy = GlobalStrategy::None;
    o.polish_extra_control_points = 0;
    return o;
}

Eigen::Vector3d random_direction(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// The seeded estimates: the initial plan's belief at t, off by a random error.
std::vector<TargetEstimate> perturbed_estimates(const GraspPlan& plan, double t, int count) {
    std::mt19937 rng(2012);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<TargetEstimate> out;
    const TargetMotion& m = plan.maneuver().target();
    for (int i = 0; i < count; ++i) {
        TargetEstimate e;
        e.time = t;
        e.position = m.position - m.velocity * (plan.grasp_start_time() - t) + 0.02 * u(rng) * random_direction(rng);
        e.velocity = m.velocity + 0.5 * u(rng) * random_direction(rng);
        out.push_back(e);
    }
    return out;
}

void bench_budgets(const GraspProblem& p, const PlanResult& initial, double t, int runs) {
    const std::vector<TargetEstimate> estimates = perturbed_estimates(*initial.plan, t, runs);
    // Reference: a full re-plan of each perturbed problem.
    ReplannerOptions full;
    full.planner = closed_loop_planner();
    full.max_evaluations = 300;
    full.deadline = 10.0;
    std::vector<double> best_end;
    for (const TargetEstimate& e : estimates) {
        Replanner r(p, initial, full);
        r.replan(t, e);
        best_end.push_back(r.plan().end_time());
    }
    std::printf("%-9s %8s %8s %8s %8s %8s %8s %7s %12s %9s\n", "max_eval", "median", "q1", "q3", "p90", "min", "max",
                "evals", "+T vs full", "adopted");
    for (const int budget : {1, 2, 4, 6, 8, 12}) {
        ReplannerOptions o = full;
        o.max_evaluations = budget;
        std::vector<double> ms;
        double evals = 0.0, excess = 0.0;
        int adopted = 0;
        for (std::size_t i = 0; i < estimates.size(); ++i) {
            Replanner r(p, initial, o);  // not timed: the replanner holds the flown plan already
            const auto t0 = Clock::now();
            const ReplanOutcome out = r.replan(t, estimates[i]);
            ms.push_back(ms_since(t0));
            evals += out.evaluations;
            adopted += out.decision == ReplanDecision::Adopted;
            excess += r.plan().end_time() - best_end[i];
        }
        const Stats s = stats(ms);
        std::printf("%-9d %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %7.1f %10.4f s %5d/%d\n", budget, s.median, s.q1, s.q3,
                    s.p90, s.min, s.max, evals / runs, excess / runs, adopted, runs);
    }
}

// The parts of one objective evaluation, timed alone: what dominates a re-plan.
void profile_evaluation(const GraspProblem& p, const PlanResult& initial, double t, int runs) {
    const TargetEstimate e = perturbed_estimates(*initial.plan, t, 1).front();
    ReplannerOptions o;
    o.planner = closed_loop_planner();
    const Replanner r(p, initial, o);
    GraspProblem q = r.replanning_problem(t, e);
    PlannerOptions po = closed_loop_planner();
    std::vector<double> whole, out_leg;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = Clock::now();
        const PlanResult c = evaluate_candidate(q, initial.kind, initial.parameters, po);
        whole.push_back(ms_since(t0));
        if (!c.feasible) {
            std::printf("profile: candidate infeasible: %s\n", c.reason.c_str());
            return;
        }
        // The transfer out alone, between the same states (minimum-time Algorithm 2).
        const GraspPlan& plan = *c.plan;
        const FlatState from = plan.flat_state(plan.grasp_end_time());
        const FlatState to = plan.flat_state(plan.end_time());
        VehicleParams narrowed = p.vehicle;
        const double span = p.vehicle.rotor_speed_max - p.vehicle.rotor_speed_min;
        narrowed.rotor_speed_min += po.rotor_speed_margin * span;
        narrowed.rotor_speed_max -= po.rotor_speed_margin * span;
        const auto t1 = Clock::now();
        const TransferResult tr = plan_transfer(from, to, narrowed, po.transfer);
        out_leg.push_back(ms_since(t1));
        (void)tr;
    }
    const Stats w = stats(whole), o2 = stats(out_leg);
    std::printf("one evaluation (evaluate_candidate of the re-plan problem, plan built): median %.3f ms\n", w.median);
    std::printf("  of which the transfer out (plan_transfer alone):                   median %.3f ms\n", o2.median);
    std::printf("  the rest (fixed-timing transfer in, maneuver, plan assembly):       about %.3f ms\n",
                w.median - o2.median);
}

// What the closed-loop table varies (command line): the true vehicle's mismatch and two
// replanner settings.
// rad/s^2: ReplannerOptions::max_angular_acceleration for the 20 ms motor lag of --mismatch
// (with the motor-lag feed-forward on; measured on 15-40 rad/s^2 in docs/robustness.md).
constexpr double kLaggingVehicleAngularAcceleration = 25.0;

struct ClosedLoopSettings {
    SimulationOptions vehicle;
    double freeze_time = ReplannerOptions{}.freeze_time;
    double min_improvement = ReplannerOptions{}.min_improvement;
    double blend_time = ReplannerOptions{}.blend_time;
    double latency = ReplannerOptions{}.latency;
    double max_angular_acceleration = ReplannerOptions{}.max_angular_acceleration;
    bool feed_forward = false;
};

struct ClosedLoopCase {
    std::string label;
    Eigen::Vector3d dv;
    bool change;  // at 1 s, instead of from the start
};

// One row of the README table: the worst case over the seeds.
void closed_loop_row(const GraspProblem& p, const PlanResult& initial, const ClosedLoopCase& c, int seeds,
                     const ClosedLoopSettings& settings, std::vector<double>& solve_ms) {
    int ok = 0, replans = 0, adopted = 0;
    double worst_p = 0.0, worst_v = 0.0, worst_end = 0.0;
    for (int seed = 1; seed <= seeds; ++seed) {
        ReplanningSimulationOptions o;
        o.simulation = settings.vehicle;
        o.simulation.seed = static_cast<unsigned>(seed);
        o.replanner.planner = closed_loop_planner();
        o.replanner.deadline = 10.0;  // reproducible: no wall-clock dependence
        o.replanner.freeze_time = settings.freeze_time;
        o.replanner.min_improvement = settings.min_improvement;
        o.replanner.blend_time = settings.blend_time;
        o.replanner.latency = settings.latency;
        o.replanner.max_angular_acceleration = settings.max_angular_acceleration;
        if (settings.feed_forward) o.simulation.controller.motor_time_constant = o.simulation.model.motor_time_constant;
        o.seed = static_cast<unsigned>(seed);
        const Eigen::Vector3d initial_error = c.change ? Eigen::Vector3d::Zero() : c.dv;
        TargetTruth truth = target_truth_from_plan(*initial.plan, p.target.velocity + initial_error);
        if (c.change) {
            truth.change_time = initial.plan->start_time() + 1.0;
            truth.velocity_change = c.dv;
        }
        const ReplanningSimulationResult s = simulate_with_replanning(p, initial, truth, o);
        ok += s.success;
        worst_p = std::max(worst_p, s.grasp.max_position_error);
        worst_v = std::max(worst_v, s.grasp.max_velocity_error);
        worst_end = std::max(worst_end, s.final_plan->end_time());
        replans += static_cast<int>(s.replans.size());
        for (const ReplanOutcome& r : s.replans) {
            adopted += r.decision == ReplanDecision::Adopted;
            if (r.decision != ReplanDecision::Committed) solve_ms.push_back(r.solve_time_s * 1e3);
        }
    }
    std::printf("| %s | (%.2f, %.2f, %.2f) | %d/%d | %.1f | %.1f | %.2f | %.0f | %.0f |\n", c.label.c_str(), c.dv.x(),
                c.dv.y(), c.dv.z(), ok, seeds, worst_p * 1e3, worst_v * 1e3, worst_end,
                static_cast<double>(replans) / seeds, static_cast<double>(adopted) / seeds);
}

void closed_loop_table(const GraspProblem& p, const PlanResult& initial, int seeds, const ClosedLoopSettings& settings) {
    const bool mismatch = settings.vehicle.sensor_noise;
    const double d = 0.5 / std::sqrt(2.0), e = 0.5 / std::sqrt(3.0);
    const std::vector<std::pair<std::string, Eigen::Vector3d>> dirs = {
        {"+x", {0.5, 0, 0}}, {"-x", {-0.5, 0, 0}}, {"+y", {0, 0.5, 0}}, {"-y", {0, -0.5, 0}},
        {"+z", {0, 0, 0.5}}, {"-z", {0, 0, -0.5}}, {"+x+y", {d, d, 0}}, {"-x-y", {-d, -d, 0}},
        {"+x-y+z", {e, -e, e}}};
    std::printf("closed loop, paper (a), initial plan %s ending at %.3f s; worst case over seeds 1..%d%s\n\n",
                to_string(initial.kind).c_str(), initial.plan->end_time(), seeds,
                mismatch ? "; vehicle mass +5 %, 20 ms motor lag, sensor noise" : "");
    std::printf("| velocity error | dv [m/s] | grasps | grasp position error [mm] | grasp velocity error [mm/s] "
                "| plan end [s] | re-plans | adopted |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    std::vector<double> solve_ms;
    for (const bool change : {false, true})
        for (const auto& [name, dv] : dirs)
            closed_loop_row(p, initial, {(change ? "change at 1 s, " : "from the start, ") + name, dv, change}, seeds,
                            settings, solve_ms);
    const Stats s = stats(solve_ms);
    std::printf("\nre-plan solve time in these runs (%zu re-plans): median %.3f ms, q1 %.3f, q3 %.3f, p90 %.3f, "
                "max %.3f ms\n", solve_ms.size(), s.median, s.q1, s.q3, s.p90, s.max);
}

}  // namespace

int main(int argc, char** argv) {
    const bool closed_loop = argc > 1 && std::string(argv[1]) == "--closed-loop";
    const int runs = !closed_loop && argc > 1 ? std::max(5, std::atoi(argv[1])) : 200;
    // The sinking directions of the closed-loop table (-z at 0.5 m/s) take the target from
    // 0.478 m to under z = 0 before the grasp: these flights happen over a ground 5 m lower
    // (a pit), as in tests/cpp/test_replanning.cpp, so that every direction is a target the
    // gripper may reach under issue 10's ground limit.
    GraspProblem p = paper_example_a();
    p.limits.ground = -5.0;
    PlannerOptions cold = closed_loop_planner();
    const PlanResult initial = plan_grasp(p, cold);
    if (!initial.feasible) {
        std::printf("initial plan infeasible: %s\n", initial.reason.c_str());
        return 1;
    }
    if (closed_loop) {
        ClosedLoopSettings settings;
        int seeds = 5;
        bool mismatch = false, limit_given = false;
        for (int i = 2; i < argc; ++i) {
            const std::string a = argv[i];
            if (a == "--mismatch") {  // the README's simulation mismatch, on top of the target's errors
                settings.vehicle.model.mass_scale = 1.05;
                settings.vehicle.model.motor_time_constant = 0.02;
                settings.vehicle.sensor_noise = true;
                mismatch = true;
            } else if (a == "--freeze" && i + 1 < argc) {
                settings.freeze_time = std::atof(argv[++i]);
            } else if (a == "--min-improvement" && i + 1 < argc) {
                settings.min_improvement = std::atof(argv[++i]);
            } else if (a == "--blend" && i + 1 < argc) {
                settings.blend_time = std::atof(argv[++i]);
            } else if (a == "--latency" && i + 1 < argc) {
                settings.latency = std::atof(argv[++i]);
            } else if (a == "--max-angular-acceleration" && i + 1 < argc) {
                settings.max_angular_acceleration = std::atof(argv[++i]);
                limit_given = true;
            } else if (a == "--feed-forward") {
                settings.feed_forward = true;
            } else if (a == "--allocation" && i + 1 < argc) {
                settings.vehicle.controller.allocation = allocation_mode_from_string(argv[++i], "--allocation");
            } else {
                seeds = std::max(1, std::atoi(a.c_str()));
            }
        }
        // With the mismatch the replanner is configured for lagging rotors (docs/robustness.md).
        // The vehicle of --mismatch lags: its controller feeds the lag forward and the
        // replanner refuses plans whose angular acceleration lagging rotors cannot follow.
        if (mismatch && !limit_given) settings.max_angular_acceleration = kLaggingVehicleAngularAcceleration;
        if (mismatch) settings.feed_forward = true;
        std::printf("replanner: freeze_time %g s, min_improvement %g s, blend_time %g s, latency %g s, "
                    "max_angular_acceleration %g rad/s^2; controller: %s allocation, motor-lag feed-forward %s\n",
                    settings.freeze_time, settings.min_improvement, settings.blend_time, settings.latency,
                    settings.max_angular_acceleration,
                    to_string(settings.vehicle.controller.allocation).c_str(), settings.feed_forward ? "on" : "off");
        closed_loop_table(p, initial, seeds, settings);
        return 0;
    }
    const GraspPlan& plan = *initial.plan;
    const double t = plan.start_time() + 0.5 * plan.transfer_in_duration();
    std::printf("paper (a), margin 0.1, %s, T = %.4f s (T_i = %.4f s); re-plan at t = %.4f s (mid transfer in), "
                "%d seeded estimate errors (|dv| <= 0.5 m/s, |dp| <= 2 cm)\n",
                to_string(initial.kind).c_str(), plan.total_time(), plan.transfer_in_duration(), t, runs);
    bench_budgets(p, initial, t, runs);
    profile_evaluation(p, initial, t, std::max(20, runs / 4));
    return 0;
}
