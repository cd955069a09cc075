# examples/paper_a.yaml's boundary states and target for PX4's SIH quadrotor (docs/flying-px4.md):
# vehicle preset px4_sih_quadx, and 35 % of the rotor-speed range kept free for PX4's feedback and SIH's drag.
# The plan keeps within PX4's own auto-mode envelope (MPC_ACC_HOR 3 m/s^2, MPC_JERK_MAX 8 m/s^3, its
# defaults): PX4's position controller follows it about twice as closely, and the gripper met 10 cm
# in 25 of 30 flights instead of 11 of 20 (docs/flying-px4.md, "A gentler plan").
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
limits:
  max_horizontal_acceleration: 3.0   # m/s^2, PX4's MPC_ACC_HOR
  max_jerk: 8.0                      # m/s^3, PX4's MPC_JERK_MAX
