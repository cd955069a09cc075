# examples/paper_b.yaml's boundary states and target for ArduPilot's Copter SITL quadrotor
# (docs/flying-ardupilot.md): vehicle preset arducopter_sitl, which carries the envelope that
# `aerograsp fly --autopilot ardupilot --configure-autopilot` sets on the autopilot.
name: paper-fig7-arducopter
vehicle:
  preset: arducopter_sitl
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
