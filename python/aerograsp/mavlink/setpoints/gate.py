"""The feasibility gate: what a plan must satisfy before a single byte is sent to a vehicle.

A plan on disk may have been edited, truncated or planned for another vehicle; flying a
bad one is dangerous, so ``aerograsp fly`` (and ``export``) check it first:

1. plan.json says ``status: ok`` (else refused);
2. every value the vehicle would be sent or that the check needs is finite: a NaN or an
   infinity anywhere but the ``target_*`` columns (empty by design outside a known target
   motion) is *bad input* (exit 2);
3. times strictly increase (repeated times at phase boundaries are allowed), and the rows
   span plan.json's ``t_start`` .. ``t_end`` (a truncated file would end the flight early);
   every ``phase`` is one of the planner's (``transfer_in``, ``grasp``, ``transfer_out``);
4. the CSV's rotor speeds ``w1..w4`` lie in [w_min, w_max] of plan.json's vehicle, with a
   0.5 % tolerance (the planner's own check guarantees this at 1 kHz);
5. the CSV is *consistent*: rotor speeds and thrust recomputed from its flat outputs with
   the vehicle of plan.json (the core's flatness map, not the planner) match the CSV's
   columns and lie within the bounds too; each derivative chain (p, v, a, j, s and
   psi, psi', psi'') agrees with a Taylor step from one row to the next.

Failures of 1, 3, 4 and 5 raise :class:`PlanRefusedError` (exit 3) naming the first
offending column, row and time.

A plan that passes may still be a poor one to fly: :func:`headroom_warning` says when it
leaves the rotors (almost) no authority for feedback, as a minimum-time plan planned
without ``planner.rotor_speed_margin`` does.
"""
from __future__ import annotations

import math
from typing import Dict, List

import numpy as np

from ... import _core
from ...io.plan_files import PlanFiles
from ...planning import vehicle_from_dict
from ..errors import PlanRefusedError

#: Relative tolerance on the rotor-speed bounds.
ROTOR_BOUND_TOLERANCE = 0.005
#: Largest allowed difference between the CSV's and the recomputed rotor speeds, as a
#: fraction of w_max (the CSV holds exact round-trip floats; this only absorbs the
#: flatness map's rounding differences).
ROTOR_CONSISTENCY_TOLERANCE = 1e-3
#: Columns allowed to be empty (NaN): the target is unknown outside a known motion.
OPTIONAL_COLUMNS = ("target_x", "target_y", "target_z")

#: The phase labels the planner writes (the names of _core.Phase).
PHASES = ("transfer_in", "grasp", "transfer_out")
#: How far the rows may start after t_start or end before t_end, s (plan.json and the CSV
#: hold the same doubles; this absorbs only their decimal round trip).
SPAN_TOLERANCE = 1e-6

#: Below this fraction of the rotor-speed range kept free, fly warns (README, "Flying a plan").
FEEDBACK_HEADROOM = 0.05

_CHAINS = [("x y z", "vx vy vz", "ax ay az", "jx jy jz", "sx sy sz"), ("yaw", "yaw_rate", "yaw_acc")]


def _at(plan: PlanFiles, row: int) -> str:
    return f"row {row + 2} (t = {plan.times[row]:.6g} s)"  # +2: the header is line 1


def check_finite(plan: PlanFiles) -> None:
    """Raise InvalidParameterError('trajectory.csv.<column>') at the first non-finite value."""
    for name, values in plan.columns.items():
        if name == "phase" or name in OPTIONAL_COLUMNS:
            continue
        bad = np.where(~np.isfinite(values))[0]
        if len(bad):
            row = int(bad[0])
            where = f"row {row + 2}" if not math.isfinite(plan.times[row]) else _at(plan, row)
            raise _core.InvalidParameterError(
                f"trajectory.csv.{name}: non-finite value {float(values[row])!r} at {where}; refusing the plan",
                f"trajectory.csv.{name}")


def check_phases(plan: PlanFiles) -> None:
    """Raise InvalidParameterError('trajectory.csv.phase') at the first label the planner never writes."""
    unknown = np.where(~np.isin(plan.columns["phase"], PHASES))[0]
    if len(unknown):
        row = int(unknown[0])
        raise _core.InvalidParameterError(
            f"trajectory.csv.phase: unknown phase {str(plan.columns['phase'][row])!r} at {_at(plan, row)} "
            f"(expected one of {', '.join(PHASES)}); refusing the plan", "trajectory.csv.phase")


def _check_status(plan: PlanFiles) -> None:
    status = plan.summary.get("status")
    if status != "ok":
        reason = plan.summary.get("reason", "no reason given")
        raise PlanRefusedError(f"plan.json status is {status!r} ({reason}); refusing the plan")


def _check_times(plan: PlanFiles) -> None:
    dt = np.diff(plan.times)
    bad = np.where(dt < 0.0)[0]
    if len(bad):
        raise PlanRefusedError(f"trajectory.csv: time goes backwards at {_at(plan, int(bad[0]) + 1)}")
    if plan.times[-1] <= plan.times[0]:
        raise PlanRefusedError("trajectory.csv: the plan has zero duration")
    _check_span(plan)


def _check_span(plan: PlanFiles) -> None:
    """The rows cover plan.json's [t_start, t_end] (when plan.json gives them)."""
    for key, row, late in (("t_start", 0, 1.0), ("t_end", -1, -1.0)):
        planned = plan.summary.get(key)
        if not isinstance(planned, (int, float)) or isinstance(planned, bool) or not math.isfinite(planned):
            continue
        if late * (plan.times[row] - planned) > SPAN_TOLERANCE:
            which = "starts" if row == 0 else "ends"
            raise PlanRefusedError(f"trajectory.csv {which} at t = {plan.times[row]:.6g} s but plan.json's "
                                   f"{key} is {planned:.6g} s (a truncated or edited file?)")


def check_rotor_bounds(speeds: np.ndarray, vehicle: Dict, what: str, plan: PlanFiles) -> None:
    """Refuse when any rotor speed (N, 4) leaves [w_min, w_max] by more than the tolerance."""
    lo, hi = float(vehicle["rotor_speed_min"]), float(vehicle["rotor_speed_max"])
    excess = np.maximum((lo - speeds) / lo, (speeds - hi) / hi)  # relative distance outside the bounds
    row, rotor = np.unravel_index(int(np.argmax(excess)), excess.shape)
    if excess[row, rotor] > ROTOR_BOUND_TOLERANCE:
        w = speeds[row, rotor]
        raise PlanRefusedError(
            f"{what} w{rotor + 1} = {w:.2f} rad/s at {_at(plan, int(row))} is outside "
            f"[{lo:g}, {hi:g}] rad/s by {100 * excess[row, rotor]:.2f} % (> {100 * ROTOR_BOUND_TOLERANCE:g} %)")


def _recompute(plan: PlanFiles) -> Dict[str, np.ndarray]:
    try:
        vehicle = vehicle_from_dict(plan.vehicle)
        return _core.flat_to_full_states(
            plan.vector("x y z"), plan.vector("vx vy vz"), plan.vector("ax ay az"), plan.vector("jx jy jz"),
            plan.vector("sx sy sz"), plan.columns["yaw"], plan.columns["yaw_rate"], plan.columns["yaw_acc"], vehicle)
    except (_core.InvalidParameterError, _core.SingularConfigurationError) as exc:
        raise PlanRefusedError(f"trajectory.csv: flat outputs cannot be mapped to rotor speeds ({exc})") from None


def _check_consistency(plan: PlanFiles) -> None:
    full = _recompute(plan)
    check_rotor_bounds(full["rotor_speeds"], plan.vehicle, "recomputed rotor speed", plan)
    diff = np.abs(full["rotor_speeds"] - plan.vector("w1 w2 w3 w4")) / float(plan.vehicle["rotor_speed_max"])
    row, rotor = np.unravel_index(int(np.argmax(diff)), diff.shape)
    if diff[row, rotor] > ROTOR_CONSISTENCY_TOLERANCE:
        raise PlanRefusedError(
            f"trajectory.csv is inconsistent: w{rotor + 1} at {_at(plan, int(row))} is "
            f"{plan.columns[f'w{rotor + 1}'][row]:.3f} rad/s but its flat outputs give "
            f"{full['rotor_speeds'][row, rotor]:.3f} rad/s")
    for chain in _CHAINS:
        _check_chain(plan, chain)


def _check_chain(plan: PlanFiles, chain: "tuple[str, ...]") -> None:
    """Each quantity of ``chain`` against a Taylor step from its higher derivatives.

    From row i to i+1, ``q + q' h + ... + q^(k) h^k / k!`` (k: derivatives left in the
    chain) misses ``(q^(k)(xi) - q^(k)(t_i)) h^k / k!`` by the mean-value theorem; we allow
    twice the largest change of the chain's last column over the step and its two
    neighbours in its place, plus a rounding floor. A column that does not belong with its derivatives fails by far more.
    """
    h = np.diff(plan.times)
    step = h > 1e-12
    cols = [plan.vector(c) for c in chain]
    if chain[0] == "yaw":
        cols[0] = np.unwrap(cols[0], axis=0)  # a wrapped yaw jumps by 2 pi between rows
    last_change = np.max(np.abs(np.diff(cols[-1], axis=0)), axis=1)
    # Near an extremum of the last column its change over one step can vanish while its
    # excursion inside the step does not; the neighbouring steps' changes bound that.
    padded = np.pad(last_change, 1, mode="edge")
    last_change = np.maximum(np.maximum(padded[:-2], padded[1:-1]), padded[2:])
    for order in range(len(chain) - 1):
        k_max = len(chain) - 1 - order
        predicted = cols[order][:-1].copy()
        for k in range(1, k_max + 1):
            predicted += cols[order + k][:-1] * (h ** k / math.factorial(k))[:, None]
        floor = 1e-9 * (1.0 + float(np.max(np.abs(cols[order]))))
        tol = floor + 2.0 * last_change * h ** k_max / math.factorial(k_max)
        err = np.max(np.abs(cols[order][1:] - predicted), axis=1)
        bad = np.where(step & (err > tol))[0]
        if len(bad):
            i = int(bad[0])
            raise PlanRefusedError(
                f"trajectory.csv is inconsistent: ({chain[order]}) does not follow from its derivatives "
                f"({'; '.join(chain[order + 1:])}) between {_at(plan, i)} and the next row (off by {err[i]:.3g})")


def check_plan(plan: PlanFiles) -> None:
    """Run the whole gate; returns quietly when the plan may be flown."""
    _check_status(plan)
    check_finite(plan)
    check_phases(plan)
    _check_times(plan)
    check_rotor_bounds(plan.vector("w1 w2 w3 w4"), plan.vehicle, "trajectory.csv rotor speed", plan)
    _check_consistency(plan)


def rotor_headroom(plan: PlanFiles) -> float:
    """The smallest fraction of the rotor-speed range [w_min, w_max] the plan leaves free,
    above its fastest rotor or below its slowest (0 when some rotor reaches a bound)."""
    lo, hi = float(plan.vehicle["rotor_speed_min"]), float(plan.vehicle["rotor_speed_max"])
    speeds = plan.vector("w1 w2 w3 w4")
    return max(0.0, min(hi - float(speeds.max()), float(speeds.min()) - lo) / (hi - lo))


def headroom_warning(plan: PlanFiles) -> "str | None":
    """A one-line warning when the plan leaves less than FEEDBACK_HEADROOM of the rotor
    range free, else None."""
    free = rotor_headroom(plan)
    if free >= FEEDBACK_HEADROOM:
        return None
    return (f"the plan keeps only {100 * free:.1f} % of the rotor-speed range free: a vehicle off its "
            f"reference has no authority left to correct with; for flight, plan with "
            f"planner.rotor_speed_margin (e.g. 0.1)")


def problems(plan: PlanFiles) -> List[str]:
    """The gate's verdict as a list (empty: the plan passes); for reports and tests."""
    try:
        check_plan(plan)
    except (PlanRefusedError, _core.InvalidParameterError) as exc:
        return [str(exc)]
    return []


__all__ = ["check_plan", "check_finite", "check_phases", "PHASES", "SPAN_TOLERANCE", "check_rotor_bounds", "problems", "rotor_headroom", "headroom_warning",
           "ROTOR_BOUND_TOLERANCE", "ROTOR_CONSISTENCY_TOLERANCE", "OPTIONAL_COLUMNS", "FEEDBACK_HEADROOM"]
