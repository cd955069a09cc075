# Paper Sec. V, first simulation (Fig. 6): hover at (0, 4, 3) -> hover at (0, -4, 3),
# yaw -3 pi/4 at both ends, target at (0, 0, 0.478) moving along +y at 1 m/s.
#
# Vehicle: the default preset (1 kg, l = 0.23 m, thrust-to-weight 1.98; see docs/planning.md).
# Gripper: the paper does not print its (alpha, beta, rho, T_g^min). We take
#   alpha = pi/4   - Sec. III-D: (2k+1) pi/4 spreads the torque over all four rotors;
#   beta  = 2.6    - below the rotor plane (ground-transported target, Sec. III-D) and
#                    near the ~2.7 rad that maximizes the Class II thrust duration (Fig. 5);
#   rho   = 0.35 m - an arm long enough to keep the rotors clear of the target;
#   T_g^min = 0.5 s - a gripper that needs half a second to close.
name: paper-fig6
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
  sample_rate: 200
