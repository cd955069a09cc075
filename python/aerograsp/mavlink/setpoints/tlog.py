"""MAVLink telemetry logs (``.tlog``): writing them, and reading them back through pymavlink.

The format is the one MAVProxy and Mission Planner write and pymavlink's
``mavutil.mavlink_connection("file.tlog")`` reads (``mavutil.mavlogfile``): for every
message, its Unix time in microseconds as an 8-byte big-endian unsigned integer, then the
packed MAVLink frame. (pymavlink takes the two low bits of that timestamp as a link id,
which does not change the time it reports by more than 3 us.)
"""
from __future__ import annotations

import struct
from pathlib import Path
from typing import BinaryIO, Iterator, List, Tuple

from ..transport.dialect import mavlink, mavutil, new_encoder


class _TimestampedFile:
    """A file the MAVLink encoder writes into; every frame gets the pending timestamp first."""

    def __init__(self, f: BinaryIO) -> None:
        self._f = f
        self.timestamp_us = 0

    def write(self, frame: bytes) -> None:
        self._f.write(struct.pack(">Q", self.timestamp_us) + frame)


class TlogWriter:
    """Writes messages with their timestamps to a ``.tlog`` file (a context manager).

    ``source_system`` / ``source_component`` are the ids stamped on every frame (those of
    the sender being logged; 255 / 190 = a ground station by default).
    """

    def __init__(self, path: "str | Path", source_system: int = 255, source_component: int = 190) -> None:
        self._file = open(path, "wb")
        self._sink = _TimestampedFile(self._file)
        self._encoder = new_encoder(source_system, source_component)
        self._encoder.file = self._sink  # MAVLink.send() writes packed frames into .file
        self.count = 0

    def write(self, unix_time_s: float, message: "mavlink.MAVLink_message") -> None:
        """Append ``message`` stamped with ``unix_time_s`` (s since 1970, µs resolution)."""
        if unix_time_s < 0:
            raise ValueError(f"tlog timestamps are unsigned, got {unix_time_s} s")
        self._sink.timestamp_us = int(round(unix_time_s * 1e6))
        self._encoder.send(message)  # packs with the next sequence number
        self.count += 1

    def close(self) -> None:
        """Flush and close the file."""
        self._file.close()

    def __enter__(self) -> "TlogWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_tlog(path: "str | Path", message_type: str = "SET_POSITION_TARGET_LOCAL_NED",
              max_messages: int = 10_000_000) -> List[Tuple[float, "mavlink.MAVLink_message"]]:
    """(timestamp s, message) of every ``message_type`` in a tlog, read with pymavlink's reader."""
    return list(iter_tlog(path, message_type, max_messages))


def iter_tlog(path: "str | Path", message_type: str, max_messages: int) -> Iterator[Tuple[float, object]]:
    """Like :func:`read_tlog`, lazily; stops after ``max_messages`` matches."""
    log = mavutil.mavlink_connection(str(path))
    try:
        for _ in range(max_messages):
            msg = log.recv_match(type=message_type)
            if msg is None:
                return
            yield msg._timestamp, msg
    finally:
        log.close()


__all__ = ["TlogWriter", "read_tlog", "iter_tlog"]
