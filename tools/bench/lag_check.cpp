// The suite's two motor-lag closed-loop tests, for any planner configuration (the flight
// check of issue 12: faster transfers must still be flown by a vehicle whose motors lag):
//
//   1. "closed loop still grasps with 5% mass error, 20 ms motor lag and sensor noise"
//      (tests/cpp/test_simulation.cpp): 10 % rotor margin, 80 evaluations, mass x1.05 and
//      x0.95, seed 7; passes when every flight succeeds (grasp within 2 cm and 0.10 m/s).
//   2. "closed loop: minimum-time plans under motor lag and mass error do not diverge"
//      (tests/cpp/test_allocation.cpp): the default plan, mass x1.00, x1.05, x0.95, seed 3;
//      passes when the tracking error stays within 0.3 m and the grasp within 0.1 m.
//
//   lag_check [configurations]      names as bench_plan_time's (bench_configuration.hpp),
//                                    default "b2"
// Prints per example the jumps of the body angular acceleration where the margin plan's
// transfers meet its maneuver, and per mass the errors, with "ok" / "FAIL" by those tolerances.
#include <cstdio>
#include <sstream>
#include <utility>
#include <string>

#include "aerograsp/model/flatness.hpp"
#include "aerograsp/planning/paper_examples.hpp"
#include "aerograsp/planning/planner.hpp"
#include "aerograsp/simulation/simulation.hpp"
#include "bench_configuration.hpp"

using namespace aerograsp;

namespace {

SimulationOptions lagging(double mass_scale, bool noise, unsigned seed) {
    SimulationOptions o;
    o.model.mass_scale = mass_scale;
    o.model.motor_time_constant = 0.02;
    o.sensor_noise = noise;
    o.seed = seed;
    return o;
}

// The jump of the body angular acceleration (rad/s^2) where the plan's transfers meet its
// maneuver: at the grasp start (transfer in, left; maneuver, right) and at the maneuver's end.
std::pair<double, double> junction_jumps(const GraspPlan& g, const VehicleParams& v) {
    const auto omega_dot = [&](const FlatState& s) { return flat_to_full_state(s, v).omega_dot; };
    const double in = (omega_dot(g.transfer_in().goal_state()) - omega_dot(g.maneuver().start_flat_state())).norm();
    const double out = (omega_dot(g.maneuver().end_flat_state()) - omega_dot(g.transfer_out().start_state())).norm();
    return {in, out};
}

// Returns whether both checks passed on this example.
bool check_example(const bench::Configuration& c, bool second) {
    const GraspProblem p = second ? paper_example_b() : paper_example_a();
    const char name = second ? 'b' : 'a';
    bool passed = true;
    PlannerOptions margin = bench::options_of(c);
    margin.max_evaluations = 80;
    margin.global_time_budget_s = 1e9;
    margin.rotor_speed_margin = 0.1;
    const PlanResult kept = plan_grasp(p, margin);
    const PlanResult fastest = plan_grasp(p, bench::options_of(c));
    if (!kept.feasible || !fastest.feasible) {
        std::printf("%s paper (%c): infeasible\n", c.name.c_str(), name);
        return false;
    }
    const auto [in_jump, out_jump] = junction_jumps(*kept.plan, p.vehicle);
    std::printf("%s paper (%c) margin 0.1: omega_dot jumps at the maneuver's start %.2f, end %.2f rad/s^2\n",
                c.name.c_str(), name, in_jump, out_jump);
    for (const double mass : {1.05, 0.95}) {
        const SimulationResult s = simulate_plan(*kept.plan, p.vehicle, p.gripper, lagging(mass, true, 7));
        const bool ok = s.success;
        passed = passed && ok;
        std::printf("%s paper (%c) margin 0.1 (plan %.4f s), mass x%.2f: grasp %.4f m %.4f m/s  %s\n", c.name.c_str(),
                    name, kept.plan->total_time(), mass, s.grasps[0].max_position_error,
                    s.grasps[0].max_velocity_error, ok ? "ok" : "FAIL");
    }
    for (const double mass : {1.0, 1.05, 0.95}) {
        const SimulationResult s = simulate_plan(*fastest.plan, p.vehicle, p.gripper, lagging(mass, mass != 1.0, 3));
        const bool ok = s.max_tracking_error <= 0.3 && s.grasps[0].max_position_error <= 0.1;
        passed = passed && ok;
        std::printf("%s paper (%c) margin 0 (plan %.4f s), mass x%.2f: tracking %.3f m, grasp %.4f m  %s\n",
                    c.name.c_str(), name, fastest.plan->total_time(), mass, s.max_tracking_error,
                    s.grasps[0].max_position_error, ok ? "ok" : "FAIL");
    }
    return passed;
}

}  // namespace

int main(int argc, char** argv) {
    std::stringstream list(argc > 1 ? argv[1] : "b2");
    for (std::string item; std::getline(list, item, ',');) {
        const bench::Configuration c = bench::parse_configuration(item);
        const bool a = check_example(c, false), b = check_example(c, true);
        std::printf("%s: %s\n", c.name.c_str(), a && b ? "both checks pass" : "a check FAILS");
        std::fflush(stdout);
    }
    return 0;
}
