"""The MAVLink tools layer: fly a plan on an ArduPilot or PX4 vehicle, or export its setpoints.

Subpackages, by layer (data flows downward: a plan becomes setpoints, a flight streams them
over the link):

* :mod:`.setpoints` - a plan as NED setpoints, the feasibility gate, ``aerograsp export``;
* :mod:`.flight` - ``aerograsp fly``: the flight sequence, the flown track, the report;
* :mod:`.autopilot` - what differs between flight stacks (modes);
* :mod:`.transport` - the one pymavlink import, W <-> NED frames, the link to a vehicle;
* :mod:`.testvehicle` - ``aerograsp sitl``, a MAVLink *test vehicle* (the core's simulator
  and SE(3) controller behind an ArduCopter- or PX4-like endpoint), not a flight stack;
* :mod:`.errors`, :mod:`.options` - exit codes and shared command-line options.

Nothing is imported eagerly: ``import aerograsp.mavlink`` does not load pymavlink, and
neither does registering the subcommands (``export.register`` and friends).
"""
