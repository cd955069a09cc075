// Plan the paper's first scenario (Sec. V, Fig. 6) with the C++ API alone, fly it in the
// closed-loop simulation, and print the plan and the grasp error.
//
//   build/example_01_plan
#include <cstdio>

#include "aerograsp/aerograsp.hpp"

int main() {
    using namespace aerograsp;
    GraspProblem problem;  // default vehicle and gripper (alpha pi/4, beta 2.6, rho 0.35 m, T_g^min 0.5 s)
    problem.start.position = {0.0, 4.0, 3.0};
    problem.start.yaw = -3.0 * M_PI / 4.0;
    problem.goal.position = {0.0, -4.0, 3.0};
    problem.goal.yaw = -3.0 * M_PI / 4.0;
    problem.target.position = {0.0, 0.0, 0.478};  // where the target is when the grasp starts
    problem.target.velocity = {0.0, 1.0, 0.0};

    const PlanResult result = plan_grasp(problem);
    if (!result.feasible) {
        std::printf("infeasible: %s\n", result.reason.c_str());
        return 3;
    }
    const GraspPlan& plan = *result.plan;
    std::printf("%s maneuver: %.3f s in all (transfer in %.3f s, grasp %.3f s, transfer out %.3f s)\n",
                to_string(result.kind).c_str(), plan.total_time(), plan.transfer_in_duration(), plan.grasp_duration(),
                plan.transfer_out_duration());
    for (const CandidateOutcome& c : result.candidates)
        std::printf("  %-14s %s %.3f s\n", to_string(c.kind).c_str(), c.feasible ? "ok" : "infeasible", c.total_time);

    const SimulationResult flight = simulate_plan(plan, problem.vehicle, problem.gripper);
    std::printf("closed loop: grasp %s, gripper within %.2f mm of the target during the closure\n",
                flight.success ? "succeeded" : "FAILED", 1e3 * flight.grasps.front().max_position_error);
    return flight.success ? 0 : 1;
}
