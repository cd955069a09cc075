# A design sweep around paper example (a): gripper geometry (alpha, beta, rho), vehicle mass
# and target speed, 3 x 4 x 3 x 3 x 3 = 324 points, each planned and flown in closed loop.
#   aerograsp sweep examples/sweep_paper_a.yaml -o out/sweep_a
# (docs/sweeps.md). Interrupt it at any time: the same command resumes.
name: paper-a-design
base: paper_a.yaml                 # relative to this file
mode: grid
parameters:
  gripper.alpha: {values: [0.0, 0.7853981633974483, 1.5707963267948966]}
  gripper.beta: {min: 2.2, max: 2.9, count: 4}
  gripper.rho: {min: 0.25, max: 0.45, count: 3}
  vehicle.mass: {values: [0.9, 1.0, 1.1]}
  target.speed: {values: [0.5, 1.0, 1.5]}   # target.velocity rescaled to this norm (m/s)
simulate: true
planner: {max_evaluations: 60, global_max_evaluations: 60}
simulation: {record_rate: 50}
