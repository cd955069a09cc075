"""Scenario files (YAML or JSON, same keys): load, validate, resolve defaults.

The format is documented in docs/scenario-format.md. Every problem is reported as an
:class:`aerograsp.InvalidParameterError` whose ``field`` is the dotted key path
(``"start.position"``, ``"vehicle.mass"``); unknown keys are errors so that a typo
is never silently ignored. The result is plain Python data (:class:`Scenario`); turning
it into core objects is :func:`aerograsp.planning.problem_from_scenario`'s job.

Beyond the paper's problem (docs/scenario-format.md, docs/missions.md):
``planner.rotor_speed_margin``, the ``simulation`` block
(:mod:`aerograsp.simulation_settings`) and ``tasks``, a list of grasp/release tasks flown
one after the other in place of the single ``target``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple


from . import _core
from ._fields import check_keys as _check_keys
from ._fields import fail as _fail
from ._fields import number as _number
from ._fields import read_data_file as _read_data_file
from ._fields import vector as _vector
from .simulation_settings import SimulationSettings, parse_simulation

InvalidParameterError = _core.InvalidParameterError

MANEUVER_NAMES: Tuple[str, ...] = ("horizontal_ccw", "horizontal_cw", "vertical")

#: Built-in vehicle presets (the core's registry, aerograsp.vehicle_preset_names()):
#: ``default`` is the core's documented default vehicle with the ground at z = 0.
VEHICLE_PRESETS: Tuple[str, ...] = tuple(_core.vehicle_preset_names())


@dataclass
class FlatBoundary:
    """A boundary flat state in W: position up to jerk (m, m/s, m/s^2, m/s^3), yaw (rad) and yaw rate (rad/s)."""

    position: List[float]
    velocity: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    acceleration: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    jerk: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    yaw: float = 0.0
    yaw_rate: float = 0.0


@dataclass
class TargetSpec:
    """Target motion: ``free`` timing (rendezvous wherever the UAV meets this state) or ``fixed``."""

    position: List[float]
    velocity: List[float]
    timing: str = "free"
    time: float = 0.0
    window: Tuple[float, float] = (-math.inf, math.inf)


@dataclass
class InitialGuess:
    """Initial guess of Algorithm 1 (the paper's hovering guess by default; ``None`` = that default)."""

    zeta_g: Optional[float] = None
    xi_g: Optional[float] = None
    xi_dot_g: Optional[float] = None
    grasp_duration: Optional[float] = None


@dataclass
class PlannerSettings:
    """The optional ``planner`` block."""

    maneuvers: List[str] = field(default_factory=lambda: list(MANEUVER_NAMES))
    sample_rate: float = 200.0
    initial_guess: InitialGuess = field(default_factory=InitialGuess)
    max_evaluations: int = 300
    #: Fraction of [w_min, w_max] kept free for feedback (PlannerOptions.rotor_speed_margin).
    rotor_speed_margin: float = 0.0
    #: Search settings beyond the paper (PlannerOptions of the same names); None keeps the
    #: core's defaults (BOBYQA, DIRECT-L global stage, 2 extra transfer control points).
    local_algorithm: Optional[str] = None
    global_strategy: Optional[str] = None
    global_max_evaluations: Optional[int] = None
    global_time_budget_s: Optional[float] = None
    polish_extra_control_points: Optional[int] = None
    #: Extra yaw control points of the same polish (PlannerOptions.polish_extra_yaw_control_points).
    polish_extra_yaw_control_points: Optional[int] = None
    #: How the polish optimizes the extra control points: "both" (the core's default: the
    #: shorter of the two searches), "gradient" (SLSQP on a grid of rotor-speed
    #: constraints, docs/transfers.md) or "subplex".
    transfer_shape_search: Optional[str] = None
    #: Certified bounds on the polished transfers, rad/s^2 (None: off; docs/transfers.md,
    #: "Fourth pass"): every rotor's |dw_i/dt|, and the jump of the body angular acceleration
    #: where a transfer meets the maneuver; and the gradient levels that must keep them.
    polish_max_rotor_acceleration: Optional[float] = None
    polish_max_end_angular_acceleration_jump: Optional[float] = None
    polish_bounded_extra_control_points: Optional[int] = None
    seed: Optional[int] = None


@dataclass
class TaskSpec:
    """One task of a mission: grasp the target from (or release it onto) a carrier, then reach ``goal``."""

    action: str
    target: TargetSpec
    goal: FlatBoundary


@dataclass
class Scenario:
    """A validated scenario with every default resolved."""

    vehicle: Dict[str, Any]
    gripper: Dict[str, float]
    start: FlatBoundary
    start_time: float
    goal: FlatBoundary
    #: The single target; None for a mission (``tasks:`` in the file).
    target: Optional[TargetSpec]
    planner: PlannerSettings
    name: str = ""
    #: The tasks in order, always at least one: a single-target scenario is one grasp task
    #: whose goal is ``goal``; a mission's last task ends at ``goal`` too.
    tasks: List[TaskSpec] = field(default_factory=list)
    simulation: SimulationSettings = field(default_factory=SimulationSettings)
    #: The flight envelope (:func:`parse_limits`): the vehicle preset's limits with the
    #: scenario's ``limits:`` keys on top, JSON-ready (``None`` = off).
    limits: Dict[str, Any] = field(default_factory=lambda: limits_to_dict(_core.vehicle_preset("default").limits))

    @property
    def is_mission(self) -> bool:
        """True when the file lists ``tasks`` (written out as a mission, even with one task)."""
        return self.target is None


_VEHICLE_KEYS = ("preset", "mass", "inertia", "arm_length", "k_f", "k_m", "rotor_speed_min", "rotor_speed_max", "gravity")
_GRIPPER_KEYS = ("alpha", "beta", "rho", "grasp_time_min")
_STATE_KEYS = ("position", "velocity", "acceleration", "jerk", "yaw", "yaw_rate")
_TARGET_KEYS = ("position", "velocity", "timing", "time", "window")
_PLANNER_KEYS = ("maneuvers", "sample_rate", "initial_guess", "max_evaluations", "rotor_speed_margin",
                 "local_algorithm", "global_strategy", "global_max_evaluations", "global_time_budget_s",
                 "polish_extra_control_points", "polish_extra_yaw_control_points", "transfer_shape_search",
                 "polish_max_rotor_acceleration", "polish_max_end_angular_acceleration_jump",
                 "polish_bounded_extra_control_points", "seed")
_LOCAL_ALGORITHMS = ("bobyqa", "cobyla", "subplex", "nelder_mead")
_GLOBAL_STRATEGIES = ("none", "multistart", "direct_l")
_TRANSFER_SHAPE_SEARCHES = ("both", "subplex", "gradient")
_GUESS_KEYS = ("zeta_g", "xi_g", "xi_dot_g", "grasp_duration")
_TASK_KEYS = ("action", "target", "goal")
_ACTIONS = ("grasp", "release")
_TOP_KEYS = ("name", "vehicle", "gripper", "start", "goal", "target", "tasks", "planner", "simulation", "limits")
_LIMIT_KEYS = ("ground", "ground_clearance", "geofence", "max_speed", "max_tilt", "max_horizontal_acceleration",
               "max_vertical_acceleration", "max_body_rate", "max_jerk", "approach")
#: Keys of limits.approach: the calm approach of the transfers into a closure (duration required).
_APPROACH_KEYS = ("duration", "max_acceleration", "max_jerk")
#: The bounds of the limits block that are off (None) unless set; each > 0.
_LIMIT_BOUNDS = ("max_speed", "max_tilt", "max_horizontal_acceleration", "max_body_rate", "max_jerk")
#: Upper bound of planner.rotor_speed_margin (PlannerOptions.validate's range).
MAX_ROTOR_SPEED_MARGIN = 0.45


def _parse_inertia(value: Any, path: str) -> List[List[float]]:
    if isinstance(value, (list, tuple)) and len(value) == 3 and all(isinstance(r, (list, tuple)) for r in value):
        return [_vector(row, f"{path}[{i}]") for i, row in enumerate(value)]
    diag = _vector(value, path)
    return [[diag[0], 0.0, 0.0], [0.0, diag[1], 0.0], [0.0, 0.0, diag[2]]]


def _preset(block: Mapping[str, Any]) -> "_core.VehiclePreset":
    preset = block.get("preset", "default")
    if not isinstance(preset, str) or preset not in VEHICLE_PRESETS:
        _fail("vehicle.preset", f"unknown preset {preset!r} (available: {', '.join(VEHICLE_PRESETS)})")
    return _core.vehicle_preset(preset)


def _parse_vehicle(block: Mapping[str, Any]) -> Dict[str, Any]:
    _check_keys(block, "vehicle", _VEHICLE_KEYS)
    preset = block.get("preset", "default")
    base = _preset(block).vehicle
    out: Dict[str, Any] = {"preset": preset}
    out["inertia"] = _parse_inertia(block["inertia"], "vehicle.inertia") if "inertia" in block else base.inertia.tolist()
    for key in ("mass", "arm_length", "k_f", "k_m", "rotor_speed_min", "rotor_speed_max", "gravity"):
        out[key] = _number(block[key], f"vehicle.{key}", positive=True) if key in block else float(getattr(base, key))
    return out


def _finite_or_none(x: float) -> Optional[float]:
    return float(x) if math.isfinite(x) else None


def limits_to_dict(limits: "_core.FlightLimits") -> Dict[str, Any]:
    """The JSON-ready form of core :class:`FlightLimits` (the keys of the ``limits:`` block;
    ``None`` = off), as plan.json reports it."""
    lo, hi = [_finite_or_none(x) for x in limits.geofence_min], [_finite_or_none(x) for x in limits.geofence_max]
    doc: Dict[str, Any] = {"ground": float(limits.ground), "ground_clearance": float(limits.ground_clearance),
                           "geofence": {"min": lo, "max": hi}}
    for key in _LIMIT_BOUNDS:
        doc[key] = _finite_or_none(getattr(limits, key))
    doc["max_vertical_acceleration"] = {"up": _finite_or_none(limits.max_vertical_acceleration_up),
                                        "down": _finite_or_none(limits.max_vertical_acceleration_down)}
    doc["approach"] = ({"duration": float(limits.approach_duration),
                        "max_acceleration": _finite_or_none(limits.approach_max_acceleration),
                        "max_jerk": _finite_or_none(limits.approach_max_jerk)}
                       if limits.has_approach() else None)
    return doc


def limits_from_dict(doc: Mapping[str, Any]) -> "_core.FlightLimits":
    """Core :class:`FlightLimits` from :func:`limits_to_dict`'s form (validated)."""
    def value(x: Optional[float], off: float = math.inf) -> float:
        return off if x is None else float(x)

    limits = _core.FlightLimits()
    limits.ground = float(doc["ground"])
    limits.ground_clearance = float(doc["ground_clearance"])
    limits.geofence_min = [value(x, -math.inf) for x in doc["geofence"]["min"]]
    limits.geofence_max = [value(x) for x in doc["geofence"]["max"]]
    for key in _LIMIT_BOUNDS:
        setattr(limits, key, value(doc[key]))
    limits.max_vertical_acceleration_up = value(doc["max_vertical_acceleration"]["up"])
    limits.max_vertical_acceleration_down = value(doc["max_vertical_acceleration"]["down"])
    approach = doc.get("approach")
    if approach is not None:
        limits.approach_duration = float(approach["duration"])
        limits.approach_max_acceleration = value(approach.get("max_acceleration"))
        limits.approach_max_jerk = value(approach.get("max_jerk"))
    limits.validate()
    return limits


def _bound(value: Any, path: str) -> Optional[float]:
    """A limit: a number > 0, or null (off)."""
    return None if value is None else _number(value, path, positive=True)


def _geofence_side(value: Any, path: str) -> List[Optional[float]]:
    if value is None:
        return [None, None, None]
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        _fail(path, f"must be a list of 3 numbers (null: unbounded on that axis), got {value!r}")
    return [None if x is None else _number(x, f"{path}[{i}]") for i, x in enumerate(value)]


def parse_limits(block: Mapping[str, Any], defaults: "_core.FlightLimits") -> Dict[str, Any]:
    """The ``limits:`` block over ``defaults`` (the vehicle preset's limits), validated.

    Keys: ``ground``, ``ground_clearance`` (m), ``geofence: {min: [x, y, z], max: [x, y, z]}``
    (m; null entries unbounded), ``max_speed`` (m/s), ``max_tilt`` (rad),
    ``max_horizontal_acceleration`` (m/s^2), ``max_vertical_acceleration`` (m/s^2: a number
    for both directions or ``{up: .., down: ..}``), ``max_body_rate`` (rad/s), ``max_jerk``
    (m/s^3), ``approach: {duration: s, max_acceleration: m/s^2, max_jerk: m/s^3}`` (the calm
    approach: |r''| and |r'''| over the last ``duration`` of every transfer into a closure; null:
    off). A bound given as null is off (also when the preset sets it).
    """
    _check_keys(block, "limits", _LIMIT_KEYS)
    doc = limits_to_dict(defaults)
    if "ground" in block:
        doc["ground"] = _number(block["ground"], "limits.ground")
    if "ground_clearance" in block:
        doc["ground_clearance"] = _number(block["ground_clearance"], "limits.ground_clearance", nonnegative=True)
    if "geofence" in block:
        fence = block["geofence"]
        if fence is None:
            doc["geofence"] = {"min": [None] * 3, "max": [None] * 3}
        else:
            _check_keys(fence, "limits.geofence", ("min", "max"))
            for side in ("min", "max"):
                if side in fence:
                    doc["geofence"][side] = _geofence_side(fence[side], f"limits.geofence.{side}")
    for key in _LIMIT_BOUNDS:
        if key in block:
            doc[key] = _bound(block[key], f"limits.{key}")
    if "max_vertical_acceleration" in block:
        value = block["max_vertical_acceleration"]
        if isinstance(value, Mapping):
            _check_keys(value, "limits.max_vertical_acceleration", ("up", "down"))
            for side in ("up", "down"):
                if side in value:
                    doc["max_vertical_acceleration"][side] = _bound(value[side], f"limits.max_vertical_acceleration.{side}")
        else:
            both = _bound(value, "limits.max_vertical_acceleration")
            doc["max_vertical_acceleration"] = {"up": both, "down": both}
    if "approach" in block:
        doc["approach"] = _parse_approach(block["approach"])
    limits_from_dict(doc)  # the core's own checks (geofence order, tilt <= pi), naming the field
    return doc


def _parse_approach(value: Any) -> Optional[Dict[str, Any]]:
    """limits.approach: null (off) or ``{duration, max_acceleration, max_jerk}``; the duration is
    required, each bound > 0 or null (off), and at least one set (checked by the core)."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        _fail("limits.approach", f"must be a mapping with duration, max_acceleration, max_jerk (or null), got {value!r}")
    _check_keys(value, "limits.approach", _APPROACH_KEYS, required=("duration",))
    return {"duration": _number(value["duration"], "limits.approach.duration", positive=True),
            "max_acceleration": _bound(value.get("max_acceleration"), "limits.approach.max_acceleration"),
            "max_jerk": _bound(value.get("max_jerk"), "limits.approach.max_jerk")}


def _parse_gripper(block: Mapping[str, Any]) -> Dict[str, float]:
    _check_keys(block, "gripper", _GRIPPER_KEYS, required=_GRIPPER_KEYS)
    out = {key: _number(block[key], f"gripper.{key}") for key in _GRIPPER_KEYS}
    if not 0.0 <= out["beta"] <= math.pi:
        _fail("gripper.beta", f"must be in [0, pi], got {out['beta']!r}")
    if out["rho"] <= 0.0:
        _fail("gripper.rho", f"must be > 0, got {out['rho']!r}")
    if out["grasp_time_min"] <= 0.0:
        _fail("gripper.grasp_time_min", f"must be > 0, got {out['grasp_time_min']!r}")
    return out


def _parse_state(block: Mapping[str, Any], path: str, with_time: bool) -> Tuple[FlatBoundary, float]:
    allowed = _STATE_KEYS + (("time",) if with_time else ())
    _check_keys(block, path, allowed, required=("position", "yaw"))
    state = FlatBoundary(position=_vector(block["position"], f"{path}.position"), yaw=_number(block["yaw"], f"{path}.yaw"))
    for key in ("velocity", "acceleration", "jerk"):
        if key in block:
            setattr(state, key, _vector(block[key], f"{path}.{key}"))
    if "yaw_rate" in block:
        state.yaw_rate = _number(block["yaw_rate"], f"{path}.yaw_rate")
    time = _number(block["time"], f"{path}.time") if "time" in block else 0.0
    return state, time


def _parse_target(block: Mapping[str, Any], path: str = "target") -> TargetSpec:
    _check_keys(block, path, _TARGET_KEYS, required=("position", "velocity"))
    target = TargetSpec(position=_vector(block["position"], f"{path}.position"),
                        velocity=_vector(block["velocity"], f"{path}.velocity"))
    target.timing = block.get("timing", "free")
    if target.timing not in ("free", "fixed"):
        _fail(f"{path}.timing", f"must be 'free' or 'fixed', got {target.timing!r}")
    if target.timing == "free":
        for key in ("time", "window"):
            if key in block:
                _fail(f"{path}.{key}", "only allowed with timing: fixed")
        return target
    if "time" in block:
        target.time = _number(block["time"], f"{path}.time")
    if "window" in block:
        lo, hi = _vector(block["window"], f"{path}.window", 2)
        if not lo < hi:
            _fail(f"{path}.window", f"must be [start, end] with start < end, got {block['window']!r}")
        target.window = (lo, hi)
    return target


def _parse_guess(block: Mapping[str, Any]) -> InitialGuess:
    _check_keys(block, "planner.initial_guess", _GUESS_KEYS)
    guess = InitialGuess()
    for key in _GUESS_KEYS:
        if key in block:
            setattr(guess, key, _number(block[key], f"planner.initial_guess.{key}", positive=(key == "grasp_duration")))
    return guess


def _parse_planner(block: Mapping[str, Any]) -> PlannerSettings:
    _check_keys(block, "planner", _PLANNER_KEYS)
    settings = PlannerSettings()
    if "maneuvers" in block:
        names = block["maneuvers"]
        if not isinstance(names, (list, tuple)) or not names:
            _fail("planner.maneuvers", f"must be a non-empty list of {', '.join(MANEUVER_NAMES)}, got {names!r}")
        for i, name in enumerate(names):
            if name not in MANEUVER_NAMES:
                _fail(f"planner.maneuvers[{i}]", f"unknown maneuver {name!r} (expected one of {', '.join(MANEUVER_NAMES)})")
        if len(set(names)) != len(names):
            _fail("planner.maneuvers", f"lists a maneuver twice: {names!r}")
        settings.maneuvers = list(names)
    if "sample_rate" in block:
        settings.sample_rate = checked_sample_rate(block["sample_rate"], "planner.sample_rate")
    if "initial_guess" in block:
        settings.initial_guess = _parse_guess(block["initial_guess"])
    if "max_evaluations" in block:
        value = block["max_evaluations"]
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            _fail("planner.max_evaluations", f"must be a positive integer, got {value!r}")
        settings.max_evaluations = value
    if "rotor_speed_margin" in block:
        margin = _number(block["rotor_speed_margin"], "planner.rotor_speed_margin", nonnegative=True)
        if margin > MAX_ROTOR_SPEED_MARGIN:
            _fail("planner.rotor_speed_margin", f"must be in [0, {MAX_ROTOR_SPEED_MARGIN}], got {margin!r}")
        settings.rotor_speed_margin = margin
    _parse_search_settings(block, settings)
    return settings


def _integer(value: Any, path: str, lo: int, hi: Optional[int] = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo or (hi is not None and value > hi):
        bounds = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
        _fail(path, f"must be an integer {bounds}, got {value!r}")
    return value


def _choice(value: Any, path: str, choices: Sequence[str]) -> str:
    if value not in choices:
        _fail(path, f"must be one of {', '.join(choices)}, got {value!r}")
    return value


def _parse_search_settings(block: Mapping[str, Any], settings: PlannerSettings) -> None:
    """The global-search and richer-transfer keys of the planner block."""
    if "local_algorithm" in block:
        settings.local_algorithm = _choice(block["local_algorithm"], "planner.local_algorithm", _LOCAL_ALGORITHMS)
    if "global_strategy" in block:
        settings.global_strategy = _choice(block["global_strategy"], "planner.global_strategy", _GLOBAL_STRATEGIES)
    if "global_max_evaluations" in block:
        settings.global_max_evaluations = _integer(block["global_max_evaluations"], "planner.global_max_evaluations", 1)
    if "global_time_budget_s" in block:
        settings.global_time_budget_s = _number(block["global_time_budget_s"], "planner.global_time_budget_s",
                                                positive=True)
    if "polish_extra_control_points" in block:
        settings.polish_extra_control_points = _integer(block["polish_extra_control_points"],
                                                        "planner.polish_extra_control_points", 0, 8)
    if "polish_extra_yaw_control_points" in block:
        settings.polish_extra_yaw_control_points = _integer(block["polish_extra_yaw_control_points"],
                                                            "planner.polish_extra_yaw_control_points", 0, 8)
    if "transfer_shape_search" in block:
        settings.transfer_shape_search = _choice(block["transfer_shape_search"], "planner.transfer_shape_search",
                                                 _TRANSFER_SHAPE_SEARCHES)
    for key in ("polish_max_rotor_acceleration", "polish_max_end_angular_acceleration_jump"):
        if block.get(key) is not None:  # null: off, as when absent
            setattr(settings, key, _number(block[key], f"planner.{key}", positive=True))
    if "polish_bounded_extra_control_points" in block:
        settings.polish_bounded_extra_control_points = _integer(block["polish_bounded_extra_control_points"],
                                                                "planner.polish_bounded_extra_control_points", 0, 8)
    if "seed" in block:
        settings.seed = _integer(block["seed"], "planner.seed", 0, 2**32 - 1)


def _parse_task(block: Any, path: str, last: bool, final_goal: FlatBoundary) -> TaskSpec:
    # The last task's goal is the scenario's goal: a second one would be ambiguous.
    _check_keys(block, path, _TASK_KEYS, required=("target",) if last else ("target", "goal"))
    if last and "goal" in block:
        _fail(f"{path}.goal", "not allowed on the last task (it ends at the top-level goal)")
    action = block.get("action", "grasp")
    if action not in _ACTIONS:
        _fail(f"{path}.action", f"must be 'grasp' or 'release', got {action!r}")
    goal = final_goal if last else _parse_state(block["goal"], f"{path}.goal", with_time=False)[0]
    return TaskSpec(action=action, target=_parse_target(block["target"], f"{path}.target"), goal=goal)


def _parse_tasks(value: Any, final_goal: FlatBoundary) -> List[TaskSpec]:
    if not isinstance(value, (list, tuple)) or not value:
        _fail("tasks", f"must be a non-empty list of tasks, got {value!r}")
    return [_parse_task(block, f"tasks[{i}]", i == len(value) - 1, final_goal) for i, block in enumerate(value)]


def _parse_targets(data: Mapping[str, Any], goal: FlatBoundary) -> Tuple[Optional[TargetSpec], List[TaskSpec]]:
    if "target" in data and "tasks" in data:
        _fail("target", "cannot be given together with tasks (a scenario has a single target or a list of tasks)")
    if "tasks" in data:
        return None, _parse_tasks(data["tasks"], goal)
    if "target" not in data:
        _fail("target", "is required (or tasks, for a mission)")
    target = _parse_target(data["target"])
    return target, [TaskSpec(action="grasp", target=target, goal=goal)]


def checked_sample_rate(value: Any, field: str) -> float:
    """A plan sample rate, Hz: a number in (0, MAX_SAMPLE_RATE], refused naming ``field`` otherwise
    (checked before planning, so that a typo does not cost a whole solve first)."""
    rate = _number(value, field, positive=True)
    if rate > _core.MAX_SAMPLE_RATE:
        _fail(field, f"must be <= {_core.MAX_SAMPLE_RATE:g} Hz, got {value!r}")
    return rate


def parse_scenario(data: Any) -> Scenario:
    """Validate an already-decoded scenario mapping and resolve its defaults."""
    if not isinstance(data, Mapping):
        _fail("scenario", f"must be a mapping of the scenario's blocks, got {type(data).__name__}")
    _check_keys(data, "", _TOP_KEYS, required=("gripper", "start", "goal"))
    name = data.get("name", "")
    if not isinstance(name, str):
        _fail("name", f"must be a string, got {name!r}")
    start, start_time = _parse_state(data["start"], "start", with_time=True)
    goal, _ = _parse_state(data["goal"], "goal", with_time=False)
    target, tasks = _parse_targets(data, goal)
    vehicle_block = data.get("vehicle", {}) or {}
    limits_block = data.get("limits", {}) or {}
    return Scenario(
        name=name,
        vehicle=_parse_vehicle(vehicle_block),
        gripper=_parse_gripper(data["gripper"]),
        start=start,
        start_time=start_time,
        goal=goal,
        target=target,
        planner=_parse_planner(data.get("planner", {}) or {}),
        tasks=tasks,
        simulation=parse_simulation(data.get("simulation", {}) or {}),
        limits=parse_limits(limits_block, _preset(vehicle_block).limits),
    )


def load_scenario(path: "str | Path") -> Scenario:
    """Read a scenario file (``.json`` as JSON, ``.yaml``/``.yml`` as YAML) and validate it."""
    data = _read_data_file(Path(path), "scenario")
    return parse_scenario(data)
