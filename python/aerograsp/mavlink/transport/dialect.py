"""The one place that imports pymavlink: MAVLink 2 framing, the ``ardupilotmega`` dialect.

pymavlink picks MAVLink 1 or 2 from the ``MAVLINK20`` environment variable when its
dialect module is first loaded. We ask for MAVLink 2 because PX4 expects it and ArduPilot
speaks it (both still parse MAVLink 1), and because v2 is what pymavlink switches to anyway
on the first v2 frame it hears. ``ardupilotmega`` includes the ``common`` messages PX4 uses.
"""
from __future__ import annotations

import os

os.environ.setdefault("MAVLINK20", "1")

from pymavlink import mavutil  # noqa: E402  (must follow the environment variable)

if mavutil.mavlink is None or getattr(mavutil.mavlink, "WIRE_PROTOCOL_VERSION", "1.0") != "2.0":
    mavutil.set_dialect("ardupilotmega")

#: The generated dialect module (message classes, enums such as POSITION_TARGET_TYPEMASK_*).
mavlink = mavutil.mavlink


def new_encoder(source_system: int = 255, source_component: int = 0) -> "mavlink.MAVLink":
    """A MAVLink encoder not bound to any link (``file=None``), for packing messages."""
    return mavlink.MAVLink(None, srcSystem=source_system, srcComponent=source_component)


__all__ = ["mavutil", "mavlink", "new_encoder"]
