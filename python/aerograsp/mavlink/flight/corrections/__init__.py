"""What ``fly`` adds to the plan before it becomes a setpoint.

The plan is the flat output of the planner's model (eq. 2): no drag, a vehicle that starts
exactly on the plan's first state and tracks without error. A real vehicle differs, and each
module here is one correction for one of those differences:

* ``drag``: the vehicle's aerodynamic drag, fed forward in the acceleration;
* ``drag_tilt``: the centre's setpoint shifted so the gripper, not the centre, follows the plan
  under the tilt the drag adds;
* ``start_correction``: a fading offset from the vehicle's measured start to the plan's;
* ``learned_correction``: the repeatable tracking error of earlier flights, subtracted;
* ``reanchoring``: before the closure, the setpoint re-anchored to the measured state, the
  offset fading out by the closure (the start correction's construction, mid-flight).
* ``closure_loop``: an outer loop on the gripper's own measured error through the approach and
  the closure (opt-in).
"""
