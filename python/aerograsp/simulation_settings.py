"""The scenario's optional ``simulation`` block: closed-loop simulation options (SI units).

Every key maps one to one onto the core's :class:`aerograsp.SimulationOptions` (docs/scenario-format.md,
"simulation"); omitted keys take the core's defaults, which are read from the core
itself so that there is a single source of truth. Controller gains given in the block
override :meth:`GeometricControllerGains.for_vehicle` key by key.
"""
from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from typing import Any, Dict, List

import numpy as np

from . import _core
from ._fields import boolean, check_keys, fail, integer, number, vector

NOISE_KEYS = ("position", "velocity", "attitude", "angular_rate")
GUST_KEYS = ("start", "duration", "force")
GAIN_VECTOR_KEYS = ("position", "velocity", "attitude", "angular_rate", "position_integral")
GAIN_KEYS = GAIN_VECTOR_KEYS + ("integral_limit",)
#: Plain numeric keys of the block: (name, must be > 0 rather than >= 0).
_SCALARS = (("physics_rate", True), ("control_rate", True), ("record_rate", True), ("motor_time_constant", False),
            ("mass_scale", True), ("inertia_scale", True), ("capture_position_tolerance", True),
            ("capture_velocity_tolerance", True), ("payload_mass", False), ("hold_time", False))
FEED_FORWARD_KEYS = ("drag", "motor_time_constant")
ALLOCATION_MODES = ("prioritized", "clamp")
SIMULATION_KEYS = tuple(name for name, _ in _SCALARS) + (
    "sensor_noise", "noise", "seed", "gust", "gains", "drag", "allocation", "anti_windup", "feed_forward")
MAX_SEED = 2**32 - 1


def _core_defaults() -> _core.SimulationOptions:
    return _core.SimulationOptions()


@dataclass
class NoiseLevels:
    """Standard deviations of the measurement noise: m, m/s, rad, rad/s."""

    position: float = field(default_factory=lambda: _core_defaults().noise.position)
    velocity: float = field(default_factory=lambda: _core_defaults().noise.velocity)
    attitude: float = field(default_factory=lambda: _core_defaults().noise.attitude)
    angular_rate: float = field(default_factory=lambda: _core_defaults().noise.angular_rate)


@dataclass
class Gust:
    """A constant force ``force`` (N, W frame) on the body over [start, start + duration] (s)."""

    start: float = 0.0
    duration: float = 0.0
    force: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


def _default(name: str) -> Any:
    o = _core_defaults()
    return getattr(o.model, name) if name in ("motor_time_constant", "mass_scale", "inertia_scale") else getattr(o, name)


@dataclass
class FeedForward:
    """What the controller's feed-forward assumes beyond the plan's model: linear rotor-drag
    coefficients ``drag`` (1/s, body axes) and the rotors' time constant (s). Zero: none."""

    drag: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    motor_time_constant: float = 0.0


@dataclass
class SimulationSettings:
    """The resolved ``simulation`` block. ``gains`` holds only the gains the scenario sets."""

    physics_rate: float = field(default_factory=lambda: _default("physics_rate"))
    control_rate: float = field(default_factory=lambda: _default("control_rate"))
    record_rate: float = field(default_factory=lambda: _default("record_rate"))
    motor_time_constant: float = field(default_factory=lambda: _default("motor_time_constant"))
    mass_scale: float = field(default_factory=lambda: _default("mass_scale"))
    inertia_scale: float = field(default_factory=lambda: _default("inertia_scale"))
    sensor_noise: bool = field(default_factory=lambda: _default("sensor_noise"))
    noise: NoiseLevels = field(default_factory=NoiseLevels)
    seed: int = field(default_factory=lambda: _default("seed"))
    capture_position_tolerance: float = field(default_factory=lambda: _default("capture_position_tolerance"))
    capture_velocity_tolerance: float = field(default_factory=lambda: _default("capture_velocity_tolerance"))
    payload_mass: float = field(default_factory=lambda: _default("payload_mass"))
    hold_time: float = field(default_factory=lambda: _default("hold_time"))
    gust: Gust = field(default_factory=Gust)
    gains: Dict[str, Any] = field(default_factory=dict)
    #: The true vehicle's linear rotor drag (d_x, d_y, d_z), 1/s (Faessler et al. 2018).
    drag: List[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    #: How the controller allocates at the rotor limits: "prioritized" or "clamp".
    allocation: str = "prioritized"
    #: Hold the integral while the allocation gives up thrust or roll/pitch.
    anti_windup: bool = True
    feed_forward: FeedForward = field(default_factory=FeedForward)

    def copy(self) -> "SimulationSettings":
        """A deep copy (CLI overrides must not alter the scenario's own settings)."""
        return copy.deepcopy(self)


def _parse_noise(block: Any, path: str) -> NoiseLevels:
    check_keys(block, path, NOISE_KEYS)
    levels = NoiseLevels()
    for key in NOISE_KEYS:
        if key in block:
            setattr(levels, key, number(block[key], f"{path}.{key}", nonnegative=True))
    return levels


def _parse_gust(block: Any, path: str) -> Gust:
    check_keys(block, path, GUST_KEYS)
    gust = Gust()
    if "start" in block:
        gust.start = number(block["start"], f"{path}.start")
    if "duration" in block:
        gust.duration = number(block["duration"], f"{path}.duration", nonnegative=True)
    if "force" in block:
        gust.force = vector(block["force"], f"{path}.force")
    return gust


def _parse_gains(block: Any, path: str) -> Dict[str, Any]:
    # Checked here rather than by the core, whose messages name "controller.<gain>".
    check_keys(block, path, GAIN_KEYS)
    gains: Dict[str, Any] = {}
    for key in GAIN_VECTOR_KEYS:
        if key in block:
            integral = key == "position_integral"
            gains[key] = vector(block[key], f"{path}.{key}", positive=not integral, nonnegative=integral)
    if "integral_limit" in block:
        gains["integral_limit"] = number(block["integral_limit"], f"{path}.integral_limit", positive=True)
    return gains


def _parse_feed_forward(block: Any, path: str) -> FeedForward:
    check_keys(block, path, FEED_FORWARD_KEYS)
    ff = FeedForward()
    if "drag" in block:
        ff.drag = vector(block["drag"], f"{path}.drag", nonnegative=True)
    if "motor_time_constant" in block:
        ff.motor_time_constant = number(block["motor_time_constant"], f"{path}.motor_time_constant", nonnegative=True)
    return ff


def allocation_mode(name: Any, path: str) -> str:
    """One of :data:`ALLOCATION_MODES`."""
    if name not in ALLOCATION_MODES:
        fail(path, f"must be one of {', '.join(ALLOCATION_MODES)}, got {name!r}")
    return str(name)


def parse_simulation(block: Any, path: str = "simulation") -> SimulationSettings:
    """Validate a ``simulation`` block (a mapping, possibly empty) and resolve its defaults."""
    check_keys(block, path, SIMULATION_KEYS)
    s = SimulationSettings()
    for name, positive in _SCALARS:
        if name in block:
            setattr(s, name, number(block[name], f"{path}.{name}", positive=positive, nonnegative=not positive))
    if "sensor_noise" in block:
        s.sensor_noise = boolean(block["sensor_noise"], f"{path}.sensor_noise")
    if "noise" in block:
        s.noise = _parse_noise(block["noise"], f"{path}.noise")
    if "seed" in block:
        s.seed = integer(block["seed"], f"{path}.seed", minimum=0, maximum=MAX_SEED)
    if "gust" in block:
        s.gust = _parse_gust(block["gust"], f"{path}.gust")
    if "gains" in block:
        s.gains = _parse_gains(block["gains"], f"{path}.gains")
    if "drag" in block:
        s.drag = vector(block["drag"], f"{path}.drag", nonnegative=True)
    if "allocation" in block:
        s.allocation = allocation_mode(block["allocation"], f"{path}.allocation")
    if "anti_windup" in block:
        s.anti_windup = boolean(block["anti_windup"], f"{path}.anti_windup")
    if "feed_forward" in block:
        s.feed_forward = _parse_feed_forward(block["feed_forward"], f"{path}.feed_forward")
    validate(s)
    return s


def resolved_gains(settings: SimulationSettings, vehicle: _core.VehicleParams) -> _core.GeometricControllerGains:
    """The controller gains: for_vehicle(vehicle) with the scenario's gains laid over them."""
    gains = _core.GeometricControllerGains.for_vehicle(vehicle)
    for key, value in settings.gains.items():
        setattr(gains, key, np.asarray(value, dtype=float) if isinstance(value, list) else value)
    return gains


def to_core(settings: SimulationSettings, vehicle: "_core.VehicleParams | None" = None,
            ground: float = 0.0) -> _core.SimulationOptions:
    """The core :class:`SimulationOptions` (gains resolved for ``vehicle``; unset without one).
    ``ground``: the scenario's ``limits.ground`` (m), the plane a flight fails on touching."""
    o = _core.SimulationOptions()
    o.ground = ground
    for name, _ in _SCALARS:
        target = o.model if name in ("motor_time_constant", "mass_scale", "inertia_scale") else o
        setattr(target, name, getattr(settings, name))
    o.sensor_noise = settings.sensor_noise
    for key in NOISE_KEYS:
        setattr(o.noise, key, getattr(settings.noise, key))
    o.seed = settings.seed
    gust = _core.WindGust()
    gust.start, gust.duration = settings.gust.start, settings.gust.duration
    gust.force = np.asarray(settings.gust.force, dtype=float)
    o.model.gust = gust
    o.model.drag = np.asarray(settings.drag, dtype=float)
    o.controller.allocation = _core.AllocationMode.__members__[settings.allocation]
    o.controller.anti_windup = settings.anti_windup
    o.controller.drag = np.asarray(settings.feed_forward.drag, dtype=float)
    o.controller.motor_time_constant = settings.feed_forward.motor_time_constant
    if vehicle is not None:
        o.gains = resolved_gains(settings, vehicle)
    return o


def validate(settings: SimulationSettings) -> None:
    """The core's own checks (rates and their order, ranges); errors name ``simulation.<key>``."""
    to_core(settings).validate()


def settings_document(settings: SimulationSettings, vehicle: _core.VehicleParams) -> Dict[str, Any]:
    """Every option used, as plain JSON data (gains resolved for ``vehicle``)."""
    doc = asdict(settings)
    gains = resolved_gains(settings, vehicle)
    doc["gains"] = {key: np.asarray(getattr(gains, key), dtype=float).tolist() for key in GAIN_VECTOR_KEYS}
    doc["gains"]["integral_limit"] = float(gains.integral_limit)
    return doc


__all__ = ["SimulationSettings", "NoiseLevels", "Gust", "FeedForward", "ALLOCATION_MODES", "parse_simulation", "to_core", "validate",
           "resolved_gains", "settings_document", "SIMULATION_KEYS"]
