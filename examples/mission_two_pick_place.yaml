# Two pick-and-place operations between three carriers (the paper's Fig. 8): pick the
# object from carrier A, place it on carrier B, pick it again from B, place it on C.
#
# Carriers drive along x at constant velocity on three lanes (y = 0, -3, 3); the object's
# grasp point rides 0.478 m above the ground as in the paper's examples. Every target uses
# `timing: fixed` so that each carrier's motion is one function of time for the whole
# mission (O_T(t) = position + velocity (t - time)): the object placed on B by task 1 is
# where task 2 picks it up again a few seconds later (docs/missions.md has the times). (With `timing: free` each task would meet
# its target wherever the UAV gets there first, which a real carrier would not do.)
# The windows cover the whole mission: the carriers never stop while it runs.
#
# Each task is planned with Algorithm 1 from the previous task's goal and end time; the
# intermediate goals are hovers 2.5 m up between the lanes. The object weighs 50 g
# (simulation.payload_mass): the planner does not know it, the controller's integral
# action absorbs it, and the 10 % rotor-speed margin leaves the authority to do so.
# Vehicle and gripper as in paper_a.yaml.
name: two-pick-place
vehicle:
  preset: default
gripper:
  alpha: 0.7853981633974483
  beta: 2.6
  rho: 0.35
  grasp_time_min: 0.5
start:
  position: [-3, 2, 3]
  yaw: 0.0
goal:                                  # where the last task (release on C) ends
  position: [3, 2, 3]
  yaw: 0.0
tasks:
  - action: grasp                      # pick from carrier A (lane y = 0, +x at 0.5 m/s)
    target: {position: [-3, 0, 0.478], velocity: [0.5, 0, 0], timing: fixed, time: 0.0, window: [0, 60]}
    goal: {position: [-1, -1.5, 2.5], yaw: 0.0}
  - action: release                    # place on carrier B (lane y = -3, -x at 0.5 m/s)
    target: {position: [4, -3, 0.478], velocity: [-0.5, 0, 0], timing: fixed, time: 0.0, window: [0, 60]}
    goal: {position: [0, -1.5, 2.5], yaw: 0.0}
  - action: grasp                      # pick it again from carrier B
    target: {position: [4, -3, 0.478], velocity: [-0.5, 0, 0], timing: fixed, time: 0.0, window: [0, 60]}
    goal: {position: [1, 1.5, 2.5], yaw: 0.0}
  - action: release                    # place on carrier C (lane y = 3, +x at 0.4 m/s)
    target: {position: [-4, 3, 0.478], velocity: [0.4, 0, 0], timing: fixed, time: 0.0, window: [0, 60]}
planner:
  maneuvers: [horizontal_ccw, horizontal_cw, vertical]
  max_evaluations: 100
  rotor_speed_margin: 0.1
simulation:
  payload_mass: 0.05
