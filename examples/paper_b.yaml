# Paper Sec. V, second simulation (Fig. 7): hover at (-1, 4, 3), yaw 0 -> hover at
# (3, -4, 3), yaw pi/2; same target as example (a): (0, 0, 0.478) moving along +y at 1 m/s.
# Vehicle and gripper as in paper_a.yaml (see the reasons there).
name: paper-fig7
vehicle:
  preset: default
gripper:
  alpha: 0.7853981633974483
  beta: 2.6
  rho: 0.35
  grasp_time_min: 0.5
start:
  position: [-1, 4, 3]
  yaw: 0.0
goal:
  position: [3, -4, 3]
  yaw: 1.5707963267948966
target:
  position: [0, 0, 0.478]
  velocity: [0, 1, 0]
planner:
  maneuvers: [horizontal_ccw, horizontal_cw, vertical]
