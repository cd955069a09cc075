"""The points of a sweep: the full grid of its axes, or a seeded random sample.

Every point carries a **key**, a stable hash of its parameter names and values (exact: the
shortest repr of each float), by which finished points are recognised when a sweep
resumes: the same point always has the same key, whatever its position in the list.
"""
from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import Dict, List, Sequence, Union

import numpy as np

from .spec import Axis, SweepSpec

Number = Union[int, float]


@dataclass(frozen=True)
class Point:
    """One point: its position in the sweep, its key and its parameter values (spec order)."""

    index: int
    key: str
    parameters: Dict[str, Number]


def point_key(parameters: Dict[str, Number]) -> str:
    """16 hex digits of SHA-256 over the sorted (name, value) pairs; 1 and 1.0 are the same value."""
    doc = sorted((name, float(value)) for name, value in parameters.items())
    text = json.dumps(doc, separators=(",", ":"), allow_nan=False)  # json writes repr(float): exact
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def axis_values(axis: Axis) -> List[Number]:
    """The grid values of one axis: its list, or ``count`` evenly spaced values, ends included."""
    if axis.values is not None:
        return list(axis.values)
    return [float(v) for v in np.linspace(axis.low, axis.high, int(axis.count))]


def grid_points(axes: Sequence[Axis]) -> List[Point]:
    """Every combination, the last axis varying fastest."""
    names = [a.name for a in axes]
    combos = itertools.product(*(axis_values(a) for a in axes))
    return _numbered([dict(zip(names, combo)) for combo in combos])


def _draw(axis: Axis, rng: np.random.Generator) -> Number:
    if axis.values is not None:
        return axis.values[int(rng.integers(len(axis.values)))]
    return float(rng.uniform(axis.low, axis.high))


def random_points(axes: Sequence[Axis], samples: int, seed: int) -> List[Point]:
    """``samples`` draws (sample by sample, axis by axis, from one seeded generator), duplicates
    dropped: a point drawn twice (possible with ``values`` axes) is computed once."""
    rng = np.random.default_rng(seed)
    draws = [{a.name: _draw(a, rng) for a in axes} for _ in range(samples)]
    return _numbered(draws)


def _numbered(parameter_sets: List[Dict[str, Number]]) -> List[Point]:
    points: List[Point] = []
    seen = set()
    for parameters in parameter_sets:
        key = point_key(parameters)
        if key not in seen:
            seen.add(key)
            points.append(Point(index=len(points), key=key, parameters=parameters))
    return points


def sweep_points(spec: SweepSpec) -> List[Point]:
    """The points of a spec, in a deterministic order (index 0, 1, ...)."""
    if spec.mode == "random":
        return random_points(spec.axes, int(spec.samples or 0), int(spec.seed or 0))
    return grid_points(spec.axes)


__all__ = ["Point", "point_key", "axis_values", "grid_points", "random_points", "sweep_points"]
