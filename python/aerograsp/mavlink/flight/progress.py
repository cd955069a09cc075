"""Terminal output of ``aerograsp fly``: one line per milestone, and a live progress line.

The live line (stage, plan time, phase, tracking error) is redrawn in place with ``\\r`` on
a terminal, at most 5 times a second; elsewhere (a log file, a CI run) it is printed as a
plain line once a second, and only when ``--progress`` asks for it.
"""
from __future__ import annotations

import sys
import time
from typing import Optional, TextIO


class FlightProgress:
    """Milestones (unless quiet) and the rate-limited live line (see the module doc)."""

    def __init__(self, quiet: bool = False, force_live: bool = False, stream: TextIO = sys.stderr) -> None:
        self.quiet = quiet
        self.stream = stream
        self.tty = stream.isatty()
        self.live = not quiet and (self.tty or force_live)
        self._period = 0.2 if self.tty else 1.0
        self._next = 0.0
        self._dirty = False

    def milestone(self, text: str) -> None:
        """Print one line (clearing a live line first)."""
        if self.quiet:
            return
        self._clear()
        print(f"[fly] {text}", file=self.stream, flush=True)

    def update(self, stage: str, plan_time: Optional[float], plan_end: float, phase: str,
               error: Optional[float], max_error: Optional[float]) -> None:
        """Redraw the live line when due."""
        now = time.monotonic()
        if not self.live or now < self._next:
            return
        self._next = now + self._period
        t = "      -" if plan_time is None else f"{plan_time:7.2f}"
        err = "    -  " if error is None else f"{error:6.3f} m"
        peak = "   -   " if max_error is None else f"{max_error:6.3f} m"
        line = f"[fly] {stage:<8} t {t} / {plan_end:.2f} s  {phase:<12} error {err}  max {peak}"
        if self.tty:
            print("\r" + line, end="", file=self.stream, flush=True)
            self._dirty = True
        else:
            print(line, file=self.stream, flush=True)

    def _clear(self) -> None:
        if self._dirty:
            print("\r\033[K", end="", file=self.stream)
            self._dirty = False

    def close(self) -> None:
        """End the live line."""
        if self._dirty:
            print(file=self.stream, flush=True)
            self._dirty = False


__all__ = ["FlightProgress"]
