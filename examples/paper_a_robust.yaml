# Paper example (a) (paper_a.yaml) planned for a real, imperfect vehicle and simulated with
# the mismatch the C++ test tests/cpp/test_simulation.cpp asserts: the true vehicle is 5 %
# heavier than the model, its rotors lag by 20 ms and the controller sees noisy sensors.
# A minimum-time plan (margin 0) runs the rotors at their limits and leaves no authority
# for feedback; keeping 10 % of the rotor-speed range free costs some time and keeps the
# gripper on the target (docs/simulation.md).
name: paper-fig6-robust
vehicle:
  preset: default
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
  maneuvers: [horizontal_ccw, horizontal_cw, vertical]
  rotor_speed_margin: 0.1
simulation:
  mass_scale: 1.05
  motor_time_constant: 0.02
  sensor_noise: true
  seed: 7
