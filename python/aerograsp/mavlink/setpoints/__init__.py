"""A plan as NED setpoints: interpolation, the feasibility gate, ``aerograsp export``.

* :mod:`.resample`, :mod:`.trajectory` - a plan as NED setpoints at any time (Hermite);
* :mod:`.gate` - the feasibility gate a plan passes before anything is sent;
* :mod:`.tlog`, :mod:`.setpoint_files`, :mod:`.export` - ``.tlog`` files, ``aerograsp export``.
"""
