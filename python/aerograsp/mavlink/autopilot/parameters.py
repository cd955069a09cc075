"""Autopilot parameters a flight depends on: what the plan needs, reading, writing, restoring.

An autopilot profile supplies a *parameter table* (:data:`ParameterTable`): from the plan's
demands (:class:`~aerograsp.mavlink.setpoints.demands.PlanDemands`) and the control path it
returns the :class:`ParameterNeed` list - each parameter, the value the plan needs and why.
The rest is the same for every flight stack:

* :func:`unmet` compares the needs with the values read from the vehicle; without
  ``--configure-autopilot``, ``aerograsp fly`` refuses (exit 3, before arming) a plan with
  an unmet need, naming each parameter, its value and the value needed;
* :class:`ParameterSession` reads parameters (PARAM_REQUEST_READ -> PARAM_VALUE), writes
  them (PARAM_SET, confirmed only by a PARAM_VALUE echoing the new value; retried, then a
  :class:`~aerograsp.mavlink.errors.VehicleAbortError`), remembers the values it replaced
  and writes them back in :meth:`ParameterSession.restore` - after an abort too.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from ..errors import PlanRefusedError, VehicleAbortError

AT_LEAST, AT_MOST, BITS_SET, EQUALS = ">=", "<=", "bits", "=="

#: Relative tolerance of a confirmed write: PARAM_VALUE carries a float32.
CONFIRM_TOLERANCE = 1e-5


@dataclass(frozen=True)
class ParameterNeed:
    """``name`` must be ``relation`` ``value`` (in the autopilot's own units), because ``why``.
    ``limit``: the largest (AT_LEAST) or smallest (AT_MOST) value the autopilot accepts;
    a need beyond it cannot be configured (the plan is outside the configurable envelope).
    ``advisory``: the need describes the vehicle's sensors, not a limit that reshapes the plan:
    unmet without ``--configure-autopilot`` it is reported, not refused."""

    name: str
    relation: str
    value: float
    why: str
    limit: Optional[float] = None
    advisory: bool = False

    def met_by(self, current: float) -> bool:
        """Whether the current value already satisfies the need."""
        if self.relation == AT_LEAST:
            return current >= self.value
        if self.relation == AT_MOST:
            return current <= self.value
        if self.relation == EQUALS:
            return _same(current, self.value)
        return (int(current) & int(self.value)) == int(self.value)

    def target(self, current: float) -> float:
        """The value to write: the need itself (for bits, the current bits plus the needed ones)."""
        return float(int(current) | int(self.value)) if self.relation == BITS_SET else float(self.value)

    def configurable(self) -> bool:
        """False when the need lies beyond the autopilot's accepted range."""
        if self.limit is None or self.relation in (BITS_SET, EQUALS):
            return True
        return self.value <= self.limit if self.relation == AT_LEAST else self.value >= self.limit

    def describe(self) -> str:
        """``ANGLE_MAX >= 4500`` (``GUID_OPTIONS with bits 8 set``)."""
        if self.relation == BITS_SET:
            return f"{self.name} with bit(s) {int(self.value)} set"
        return f"{self.name} {self.relation} {self.value:g}"


#: (demands, control path) -> needs; each autopilot profile supplies one.
ParameterTable = Callable[[object, str], List[ParameterNeed]]
#: (read a parameter that may not exist -> value or None) -> needs that describe the vehicle's
#: sensors (advisory); a profile may supply one.
SensorTable = Callable[[Callable[[str], Optional[float]]], List[ParameterNeed]]
#: (parameter reader, control path) -> the needs of one simulated airframe (its rate-loop gains).
AirframeTable = Callable[[Callable[[str], Optional[float]], str], List[ParameterNeed]]


def unmet(needs: Sequence[ParameterNeed], current: Dict[str, float]) -> List[Tuple[ParameterNeed, float]]:
    """The needs the current values do not meet, with those values."""
    return [(need, current[need.name]) for need in needs if not need.met_by(current[need.name])]


def refusal_message(missing: Sequence[Tuple[ParameterNeed, float]]) -> str:
    """One line naming each parameter, its value and the value the plan needs."""
    parts = [f"{need.name} is {value:g}, the plan needs {need.describe()} ({need.why})" for need, value in missing]
    return ("the autopilot's current limits would reshape the plan: " + "; ".join(parts)
            + "; pass --configure-autopilot to set them for the flight (restored afterwards)")


def check_configurable(needs: Sequence[ParameterNeed]) -> None:
    """PlanRefusedError when a need is beyond what the autopilot accepts."""
    beyond = [n for n in needs if not n.configurable()]
    if beyond:
        raise PlanRefusedError("the plan is outside the envelope the autopilot can be configured to: "
                               + "; ".join(f"{n.describe()} ({n.why}) but the autopilot accepts {n.relation} "
                                           f"{n.limit:g} at most" for n in beyond))


class ParameterSession:
    """Reads and writes parameters over ``link`` (a :class:`~aerograsp.mavlink.transport.link.VehicleLink`).

    ``wait_until(done, timeout_s, what)`` services the link until ``done()`` (the flight's
    own loop, so that heartbeats and streams go on meanwhile) and raises on timeout.
    """

    def __init__(self, link, wait_until: Callable[[Callable[[], bool], float, str], None],
                 log: Callable[[str], None], timeout: float = 1.0, attempts: int = 3) -> None:
        self.link = link
        self.wait_until = wait_until
        self.log = log
        self.timeout = timeout
        self.attempts = attempts
        self.original: Dict[str, float] = {}   # name -> value before our first write
        self.changed: List[str] = []           # in the order written

    def read_optional(self, name: str) -> Optional[float]:
        """The value of ``name``, or None when the autopilot does not answer one request
        (it has no such parameter: ArduPilot stays silent on unknown names)."""
        self.link.state.params.pop(name, None)
        self.link.request_param(name)
        try:
            self.wait_until(lambda: name in self.link.state.params, self.timeout, f"reading {name}")
        except VehicleAbortError:
            return None
        return self.link.state.params[name]

    def read(self, names: Sequence[str]) -> Dict[str, float]:
        """The current value of each parameter (VehicleAbortError when one never answers)."""
        values = {}
        for name in names:
            values[name] = self._read_one(name)
        return values

    def _read_one(self, name: str) -> float:
        for _ in range(self.attempts):
            self.link.state.params.pop(name, None)
            self.link.request_param(name)
            try:
                self.wait_until(lambda: name in self.link.state.params, self.timeout, f"reading {name}")
                return self.link.state.params[name]
            except VehicleAbortError:
                continue
        raise VehicleAbortError(f"parameter {name}: no PARAM_VALUE after {self.attempts} requests "
                                "(does this autopilot have it?)")

    def write(self, name: str, value: float) -> None:
        """Set ``name`` to ``value``, confirmed by its PARAM_VALUE; VehicleAbortError if never confirmed."""
        last: List[Optional[float]] = [None]
        for _ in range(self.attempts):
            self.link.state.params.pop(name, None)
            self.link.set_param(name, value)
            try:
                self.wait_until(lambda: name in self.link.state.params, self.timeout, f"writing {name}")
            except VehicleAbortError:
                continue
            last[0] = self.link.state.params[name]
            if _same(last[0], value):
                return
        got = "no PARAM_VALUE" if last[0] is None else f"PARAM_VALUE says {last[0]:g}"
        raise VehicleAbortError(f"parameter {name}: writing {value:g} was not confirmed ({got} after "
                                f"{self.attempts} attempts)")

    def apply(self, needs: Sequence[ParameterNeed], current: Dict[str, float]) -> List[str]:
        """Write every unmet need (remembering the old values); the lines of what was changed."""
        lines = []
        for need, value in unmet(needs, current):
            target = need.target(value)
            self.original.setdefault(need.name, value)
            self.changed.append(need.name)
            self.write(need.name, target)
            lines.append(f"{need.name} {value:g} -> {target:g} ({need.why})")
        return lines

    def restore(self) -> List[str]:
        """Write back every value :meth:`apply` replaced (newest first); the failures, as
        lines (empty: all restored). Never raises: it runs after aborts too."""
        failures = []
        for name in reversed(self.changed):
            try:
                self.write(name, self.original[name])
            except Exception as exc:  # noqa: BLE001 - one failure (a dead link) must not hide the others
                failures.append(f"{name} not restored to {self.original[name]:g} ({exc})")
        if not failures:
            self.changed.clear()
        return failures


def _same(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=CONFIRM_TOLERANCE, abs_tol=1e-6)


__all__ = ["AirframeTable", "ParameterNeed", "ParameterSession", "ParameterTable", "SensorTable", "unmet", "refusal_message",
           "check_configurable", "AT_LEAST", "AT_MOST", "BITS_SET", "EQUALS"]
