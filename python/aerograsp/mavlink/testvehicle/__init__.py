"""``aerograsp sitl``: a MAVLink *test vehicle*, not a flight stack.

The core's simulator and SE(3) controller (:mod:`.copter_model`) behind an ArduCopter- or
PX4-like MAVLink endpoint (:mod:`.sitl_endpoint`), run by :mod:`.sitl`.
"""
