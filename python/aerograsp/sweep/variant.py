"""One point of a sweep applied to a scenario: the scenario variant that point describes.

A sweep parameter is either a **dotted scenario key** (``gripper.beta``, ``vehicle.mass``,
``simulation.mass_scale``, a list element ``start.position[2]``) whose value the point
replaces, or a **named design parameter** computed from the scenario (``target.speed``: the
norm of the target velocity, whose direction the base scenario keeps). Named parameters are
applied after every dotted key, so ``target.velocity[0]`` and ``target.speed`` together mean
"this direction, this speed".

The variant is plain scenario data (a mapping); :func:`aerograsp.scenario.parse_scenario`
validates it, so a sweep can never build a scenario that ``aerograsp plan`` would refuse.
"""
from __future__ import annotations

import copy
import math
import re
from typing import Any, Callable, Dict, List, Mapping, Tuple, Union

from .._fields import fail

Number = Union[int, float]

#: ``key`` or ``key[index]``: one segment of a dotted parameter name.
_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


def _scale_target_speed(scenario: Dict[str, Any], speed: Number, path: str) -> None:
    """target.velocity rescaled to norm ``speed`` (its direction kept)."""
    target = scenario.get("target")
    velocity = target.get("velocity") if isinstance(target, Mapping) else None
    if not isinstance(velocity, list) or len(velocity) != 3 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in velocity):
        fail(path, "needs a target.velocity of 3 numbers in the scenario")
    norm = math.sqrt(sum(float(v) * float(v) for v in velocity))
    if norm == 0.0:  # no direction to keep
        fail(path, "the scenario's target.velocity is zero: it gives no direction to scale")
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not math.isfinite(speed) or speed < 0:
        fail(path, f"must be a number >= 0, got {speed!r}")
    target["velocity"] = [float(v) * float(speed) / norm for v in velocity]


#: Named design parameters: name -> function(scenario mapping, value, key path) editing it in place.
NAMED_PARAMETERS: Dict[str, Callable[[Dict[str, Any], Number, str], None]] = {
    "target.speed": _scale_target_speed,
}


def split_name(name: str, path: str) -> List[Tuple[str, "int | None"]]:
    """The segments of a dotted name, each ``(key, list index or None)``; ``path`` names it in errors."""
    if not isinstance(name, str) or not name:
        fail(path, f"a parameter name must be a non-empty dotted scenario key, got {name!r}")
    segments = []
    for part in name.split("."):
        match = _SEGMENT.match(part)
        if match is None:
            fail(path, f"{name!r} is not a dotted scenario key (like gripper.beta or start.position[2])")
        segments.append((match.group(1), None if match.group(2) is None else int(match.group(2))))
    return segments


def _child(node: Any, key: str, index: "int | None", name: str, path: str, last: bool) -> Any:
    """The node under ``key`` (created as a mapping when absent and more segments follow)."""
    if not isinstance(node, dict):
        fail(path, f"{name!r} goes through a value that is not a mapping")
    if index is None and (last or key in node):
        return node.get(key)
    if index is None:
        node[key] = {}  # an optional block the scenario omits (vehicle:, planner:, ...)
        return node[key]
    values = node.get(key)
    if not isinstance(values, list) or index >= len(values):
        fail(path, f"the scenario has no list {key} with an element [{index}]")
    return values


def _check_numeric_slot(old: Any, name: str, path: str) -> None:
    """The value a parameter replaces must be a number (or absent): not a block, a list, a word."""
    if isinstance(old, Mapping):
        fail(path, f"{name} is a block of the scenario, not a number: name one of its keys "
                   f"({', '.join(f'{name}.{k}' for k in old)})")
    if old is not None and (isinstance(old, bool) or not isinstance(old, (int, float))):
        fail(path, f"{name} is not a numeric scenario key (the scenario has {old!r})")


def _set_dotted(scenario: Dict[str, Any], name: str, value: Number, path: str) -> None:
    """Replace the number at the dotted ``name`` (it may be absent: the scenario's validation decides)."""
    segments = split_name(name, path)
    node: Any = scenario
    for i, (key, index) in enumerate(segments):
        last = i == len(segments) - 1
        child = _child(node, key, index, name, path, last)
        if last:
            _check_numeric_slot(child[index] if index is not None else child, name, path)
            if index is None:
                node[key] = value
            else:
                child[index] = value
            return
        node = child if index is None else child[index]


def apply_point(base: Mapping[str, Any], parameters: Mapping[str, Number], path: str = "parameters") -> Dict[str, Any]:
    """A deep copy of the scenario mapping ``base`` with the point's parameter values applied.

    Errors (a path through a non-mapping, a non-numeric key) raise
    :class:`aerograsp.InvalidParameterError` naming ``path.<parameter>``.
    """
    scenario = copy.deepcopy(dict(base))
    for name, value in parameters.items():
        if name not in NAMED_PARAMETERS:
            _set_dotted(scenario, name, value, f"{path}.{name}")
    for name, value in parameters.items():
        if name in NAMED_PARAMETERS:
            NAMED_PARAMETERS[name](scenario, value, f"{path}.{name}")
    return scenario


__all__ = ["apply_point", "split_name", "NAMED_PARAMETERS"]
