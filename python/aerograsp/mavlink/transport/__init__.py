"""The MAVLink wire: the one pymavlink import, the W <-> NED boundary, the link to a vehicle.

* :mod:`.dialect` - the one import of pymavlink (MAVLink 2, ``ardupilotmega``);
* :mod:`.frames` - W (z up) <-> local NED, yaw, ``SET_POSITION_TARGET_LOCAL_NED`` encoding;
* :mod:`.link` - heartbeats both ways, vehicle state, commands, link loss.
"""
