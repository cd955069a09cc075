"""Plan the paper's first scenario (Sec. V, Fig. 6) from Python, fly it in the closed-loop
simulation, and print the plan and the grasp error. The same as examples/01_plan.cpp.

    python3 examples/01_plan.py
"""
import math

import aerograsp as ag

problem = ag.GraspProblem()  # default vehicle and gripper
problem.start.position = [0.0, 4.0, 3.0]
problem.start.yaw = -3.0 * math.pi / 4.0
problem.goal.position = [0.0, -4.0, 3.0]
problem.goal.yaw = -3.0 * math.pi / 4.0
target = ag.TargetSpec()
target.position = [0.0, 0.0, 0.478]  # where the target is when the grasp starts
target.velocity = [0.0, 1.0, 0.0]
problem.target = target

result = ag.plan_grasp(problem)
if not result.feasible:
    raise SystemExit(f"infeasible: {result.reason}")
plan = result.plan
print(f"{ag.to_string(result.kind)} maneuver: {plan.total_time:.3f} s in all (transfer in "
      f"{plan.transfer_in_duration:.3f} s, grasp {plan.grasp_duration:.3f} s, transfer out "
      f"{plan.transfer_out_duration:.3f} s)")
for c in result.candidates:
    print(f"  {ag.to_string(c.kind):14s} {'ok' if c.feasible else 'infeasible'} {c.total_time:.3f} s")

flight = ag.simulate_plan(plan, problem.vehicle, problem.gripper)
print(f"closed loop: grasp {'succeeded' if flight.success else 'FAILED'}, gripper within "
      f"{1e3 * flight.grasps[0].max_position_error:.2f} mm of the target during the closure")
