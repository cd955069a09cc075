# examples/paper_b.yaml's boundary states and target for PX4's SIH quadrotor (docs/flying-px4.md):
# vehicle preset px4_sih_quadx, and 35 % of the rotor-speed range kept free for PX4's feedback and SIH's drag.
name: paper-fig7-px4
vehicle:
  preset: px4_sih_quadx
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
  rotor_speed_margin: 0.35
  maneuvers: [horizontal_ccw, horizontal_cw, vertical]
