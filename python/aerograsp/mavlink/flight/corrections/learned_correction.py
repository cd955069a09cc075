"""``fly --learn-from FLIGHT_DIR ...``: the repeatable part of earlier flights' tracking error, pre-compensated.

A vehicle flying the same plan with the same autopilot misses it the same way every time
(PX4 on SIH: 0.3 m behind in paper (a)'s transfer in, then 0.1-0.16 m past the reversal
before the closure, in every flight; docs/flying-px4.md). Iterative learning control takes
that repeatable part out: the tracking error ``e(t) = p - p_ref`` of earlier flights of the
*same plan* (their flight.csv: the estimate, the plan stage, plan time) is averaged, smoothed
(three passes of a centred moving average of ``SMOOTHING`` s, close to a Gaussian of
sigma 0.1 s, which also removes the flights' own noise),
and subtracted from the setpoints, with its derivatives: ``p -= e``, ``v -= e'``,
``a -= e''`` (central differences of the smoothed error). The reference fly records stays
the plan (the error is measured against it, not against the shifted setpoints), so the
next flight's error is again the vehicle's own, and may be learnt from again: a flight that
itself flew with a learned correction (flight.json names the flights it learned from) teaches
its correction minus its own error, i.e. the next iteration ``u_(k+1) = u_k - e_k``.

Only a flight of the same plan teaches anything: the plan's duration (plan.json's
``total_time``) must match within 1 ms, and each flight must have completed.
"""
from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path
from typing import List, Sequence, Tuple

import numpy as np

from .... import _core

#: Width of the centred moving average, s, applied PASSES times (a Gaussian of sigma 0.1 s:
#: the autopilot's response is slower than that, and the error's second derivative is fed forward).
SMOOTHING = 0.2
PASSES = 3
#: How many generations of flights that learned from flights that learned ... are followed.
MAX_GENERATIONS = 5
#: Grid of the learned error, s.
GRID = 0.01


def _flight_error(flight: Path, start: float, end: float) -> Tuple[np.ndarray, np.ndarray, dict]:
    """(plan times, W error rows) of one flight's estimate over the plan stage, and its flight.json."""
    field = "--learn-from"
    summary_path, track_path = flight / "flight.json", flight / "flight.csv"
    if not summary_path.is_file() or not track_path.is_file():
        raise _core.InvalidParameterError(f"{field}: {flight} holds no flight.json and flight.csv", field)
    summary = json.loads(summary_path.read_text())
    if summary.get("status") != "completed":
        raise _core.InvalidParameterError(f"{field}: {flight} is not a completed flight "
                                          f"(status {summary.get('status')!r})", field)
    if abs(float(summary.get("plan_end", np.nan)) - end) > 1e-3 or abs(float(summary.get("plan_start", np.nan)) - start) > 1e-3:
        raise _core.InvalidParameterError(f"{field}: {flight} flew another plan ({summary.get('plan_start')} .. "
                                          f"{summary.get('plan_end')} s, this one {start:g} .. {end:g} s)", field)
    with open(track_path, newline="", encoding="utf-8") as f:
        rows = [r for r in csv.DictReader(f) if r["stage"] == "plan" and r["source"] == "estimate"]
    t = np.array([float(r["t"]) for r in rows])
    e = np.array([[float(r[k]) - float(r[k + "_ref"]) for k in "xyz"] for r in rows])
    if len(t) < 10 or not np.all(np.isfinite(e)):
        raise _core.InvalidParameterError(f"{field}: {flight}'s track has no usable plan stage", field)
    return t, e, summary


def _smoothed(values: np.ndarray, width: int) -> np.ndarray:
    """Three passes of a centred moving average of ``width`` samples (close to a Gaussian of
    sigma = width / 2 samples), the ends held: smooth enough to differentiate twice."""
    kernel = np.ones(width) / width
    out = values
    for _ in range(PASSES):
        padded = np.pad(out, ((width, width), (0, 0)), mode="edge")
        out = np.column_stack([np.convolve(padded[:, k], kernel, mode="same")[width:-width] for k in range(3)])
    return out


@dataclass
class LearnedCorrection:
    """The negated, smoothed mean error on a grid of plan times (W, m), and its derivatives."""

    times: np.ndarray
    offset: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    flights: List[str]

    @classmethod
    def from_flights(cls, flights: Sequence["str | Path"], start: float, end: float,
                     depth: int = 0) -> "LearnedCorrection":
        """Each flight's own correction (rebuilt from the flights *it* learned from, as its
        flight.json names them) minus its smoothed error, averaged over ``flights``: one
        iteration of learning on top of the last."""
        if depth > MAX_GENERATIONS:
            raise _core.InvalidParameterError(f"--learn-from: more than {MAX_GENERATIONS} generations of "
                                              "learned flights", "--learn-from")
        grid = np.arange(start, end + GRID / 2, GRID)
        width = max(1, int(round(SMOOTHING / GRID)))
        offsets = []
        for flight in flights:
            path = Path(flight).resolve()
            t, e, summary = _flight_error(path, start, end)
            error = _smoothed(np.column_stack([np.interp(grid, t, e[:, k]) for k in range(3)]), width)
            earlier = (summary.get("learned_correction") or {}).get("flights")
            applied = cls.from_flights(earlier, start, end, depth + 1).offset if earlier else 0.0
            offsets.append(applied - error)
        offset = np.mean(offsets, axis=0)
        velocity = np.gradient(offset, GRID, axis=0)
        acceleration = np.gradient(velocity, GRID, axis=0)
        return cls(grid, offset, velocity, acceleration, [str(Path(f).resolve()) for f in flights])

    def at(self, t: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(dp, dv, da) at plan time ``t`` (held at the ends)."""
        def interp(values: np.ndarray) -> np.ndarray:
            return np.array([np.interp(t, self.times, values[:, k]) for k in range(3)])
        return interp(self.offset), interp(self.velocity), interp(self.acceleration)

    def describe(self) -> dict:
        peak = float(np.max(np.linalg.norm(self.offset, axis=1)))
        return {"flights": self.flights, "smoothing_s": SMOOTHING, "peak_offset_m": peak}


__all__ = ["LearnedCorrection", "SMOOTHING", "PASSES", "GRID"]
