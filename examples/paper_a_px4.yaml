# examples/paper_a.yaml's boundary states and target for PX4's SIH quadrotor (docs/flying-px4.md):
# vehicle preset px4_sih_quadx, and 35 % of the rotor-speed range kept free for PX4's feedback and SIH's drag.
name: paper-fig6-px4
vehicle:
  preset: px4_sih_quadx
gripper:
  alpha: 0.7853981633974483
  beta: 2.6
  rho: 0.35
  grasp_time_min: 0.5
start:
  position: [0, 4, 3]
  yaw: -2.356194490192345
goal:
  position: [0, -4, 3]
  yaw: -2.356194490192345
target:
  position: [0, 0, 0.478]
  velocity: [0, 1, 0]
  timing: free
planner:
  rotor_speed_margin: 0.35
  maneuvers: [horizontal_ccw, horizontal_cw, vertical]
  sample_rate: 200
