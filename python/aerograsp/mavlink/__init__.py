"""The MAVLink tools layer: fly a plan on an ArduPilot or PX4 vehicle, or export its setpoints.

Modules (one concept each):

* :mod:`.dialect` - the one import of pymavlink (MAVLink 2, ``ardupilotmega``);
* :mod:`.frames` - W (z up) <-> local NED, yaw, ``SET_POSITION_TARGET_LOCAL_NED`` encoding;
* :mod:`.resample`, :mod:`.setpoints` - a plan as NED setpoints at any time (Hermite);
* :mod:`.gate` - the feasibility gate a plan passes before anything is sent;
* :mod:`.tlog`, :mod:`.setpoint_files`, :mod:`.export` - ``.tlog`` files, ``aerograsp export``;
* :mod:`.autopilot`, :mod:`.link`, :mod:`.clock`, :mod:`.approach`, :mod:`.track`,
  :mod:`.progress`, :mod:`.flight`, :mod:`.report`, :mod:`.fly` - ``aerograsp fly``;
* :mod:`.copter_model`, :mod:`.sitl_endpoint`, :mod:`.sitl` - ``aerograsp sitl``, a MAVLink
  *test vehicle* (the core's simulator and SE(3) controller behind an ArduCopter- or
  PX4-like endpoint), not a flight stack;
* :mod:`.errors`, :mod:`.options` - exit codes and shared command-line options.

Nothing is imported eagerly: ``import aerograsp.mavlink`` does not load pymavlink, and
neither does registering the subcommands (``export.register`` and friends).
"""
