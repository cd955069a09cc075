// Benchmark of the default plan's solve time and of its polished transfers (issue 12
// targets: the whole default plan of paper (a) within 300 ms on one core, one polished
// certified transfer within 5 ms). CPU time of the calling thread (the planner is single
// threaded), so the numbers do not count time the process waited for a shared core.
//
//   bench_plan_time [runs] [configurations]
//       runs: plans per configuration and example (default 21); configurations: a comma
//       list of configuration names (bench_configuration.hpp): s<N> (Subplex, N extra position control points), g<N> (gradient shape
//       search, N points), b<N> (both, the shorter kept: the default search) and 0 (no polish),
//       each optionally followed by y<M> (M extra yaw control points, e.g. b2y2; default 0)
//       and by k (free knot placement, e.g. b2k), l<N> (N bounded levels,
//       polish_bounded_extra_control_points) and r<A> (polish_max_rotor_acceleration A rad/s^2,
//       e.g. g3r4500, b2l1r4500),
//       default "s2,g4,g6". For each: paper (a) and
//       (b), median / quartiles of the plan's CPU time and its total time; then the two
//       polished transfers of that plan solved alone (plan_transfer_to_drifting_goal for the
//       transfer in, as the planner does; plan_transfer out), median and quartiles of the CPU time over
//       5 x runs.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "aerograsp/planning/planner.hpp"
#include "bench_configuration.hpp"
#include "bench_support.hpp"

using namespace aerograsp;

namespace {

// Median CPU time (ms) of `f` over `runs` calls.
template <class F>
bench::Stats cpu_ms(int runs, F&& f) {
    std::vector<double> ms;
    for (int i = 0; i < runs; ++i) {
        const double t0 = bench::thread_cpu_ms();
        f();
        ms.push_back(bench::thread_cpu_ms() - t0);
    }
    return bench::stats(ms);
}

void bench_configuration(const bench::Configuration& c, int runs) {
    const PlannerOptions o = bench::options_of(c);
    for (const bool second : {false, true}) {
        const GraspProblem p = second ? paper_example_b() : paper_example_a();
        PlanResult r;
        const bench::Stats plan = cpu_ms(runs, [&] { r = plan_grasp(p, o); });
        if (!r.feasible) {
            std::printf("%-4s paper (%c): infeasible: %s\n", c.name.c_str(), second ? 'b' : 'a', r.reason.c_str());
            continue;
        }
        const GraspPlan& g = *r.plan;
        // The polished transfers alone, between the plan's own boundary states.
        TransferOptions t = o.transfer;
        t.extra_position_control_points = c.extra;
        t.extra_yaw_control_points = c.yaw_extra;
        t.max_rotor_acceleration = c.max_rotor_acceleration;
        t.bounded_extra_position_control_points = c.bounded;
        t.max_end_angular_acceleration_jump = c.max_end_jump;
        // With the snap and yaw_acc of the maneuver they meet (the end-jump bound needs them).
        FlatState in_goal = g.transfer_in().goal_state();
        in_goal.snap = g.maneuver().start_flat_state().snap;
        in_goal.yaw_acc = g.maneuver().start_flat_state().yaw_acc;
        FlatState out_start = g.transfer_out().start_state();
        out_start.snap = g.maneuver().end_flat_state().snap;
        out_start.yaw_acc = g.maneuver().end_flat_state().yaw_acc;
        const Eigen::Vector3d drift = p.target.velocity;  // the grasp point moves with the target
        FlatState in_goal_at_zero = in_goal;
        in_goal_at_zero.position -= drift * g.transfer_in_duration();
        double in_T = 0.0, out_T = 0.0;
        const bench::Stats in = cpu_ms(5 * runs, [&] {
            in_T = plan_transfer_to_drifting_goal(p.start, in_goal_at_zero, drift, p.vehicle, t).duration;
        });
        const bench::Stats out = cpu_ms(5 * runs, [&] {
            out_T = plan_transfer(out_start, p.goal, p.vehicle, t).duration;
        });
        std::printf("%-4s paper (%c): plan %.4f s (in %.4f, out %.4f)  plan CPU median %7.1f ms IQR [%.1f, %.1f]  "
                    "transfer in %.4f s %6.2f ms [%.2f, %.2f], out %.4f s %6.2f ms [%.2f, %.2f] (CPU medians, IQR)\n",
                    c.name.c_str(), second ? 'b' : 'a', g.total_time(), g.transfer_in_duration(),
                    g.transfer_out_duration(), plan.median, plan.q1, plan.q3, in_T, in.median, in.q1, in.q3, out_T,
                    out.median, out.q1, out.q3);
        std::fflush(stdout);
    }
}

}  // namespace

int main(int argc, char** argv) {
    const int runs = argc > 1 ? std::max(3, std::atoi(argv[1])) : 21;
    std::stringstream list(argc > 2 ? argv[2] : "s2,g4,g6");
    for (std::string item; std::getline(list, item, ',');) bench_configuration(bench::parse_configuration(item), runs);
    return 0;
}
