"""What differs between flight stacks (ArduPilot Copter, PX4): :mod:`.profiles`."""
