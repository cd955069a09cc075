"""``aerograsp fly``: the flight sequence on a vehicle, and what it records and reports.

* :mod:`.fly` - the command (options, gate, outputs, exit codes);
* :mod:`.sequence` - connect, prepare, approach, settle, stream, hold (:class:`.sequence.Flight`);
* :mod:`.clock` - the vehicle's clock seen through its telemetry;
* :mod:`.approach` - the minimum-jerk path to the plan's start;
* :mod:`.track`, :mod:`.report`, :mod:`.progress` - flight.csv / flight.json, dry run, terminal output.
"""
