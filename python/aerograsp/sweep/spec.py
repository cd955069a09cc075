"""Sweep SPEC files (YAML or JSON): load, validate, resolve defaults.

Keys (docs/sweeps.md): ``base`` (a scenario file, relative to the spec, or an inline
scenario mapping), ``name``, ``mode`` (``grid`` | ``random``), ``samples`` and ``seed``
(random only), ``parameters`` (one axis per dotted scenario key or named design parameter),
``simulate``, and ``planner`` / ``simulation`` blocks laid over the scenario's own, key by key
(the planner's global stage included: ``planner.global_strategy``, ``global_max_evaluations``).

As for scenarios, every problem raises :class:`aerograsp.InvalidParameterError` whose
``field`` is the key path inside the spec (``parameters.gripper.beta.count``); problems of
the base scenario are named below ``base.`` (``base.gripper.rho``). Unknown keys are errors.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple


from .. import _core
from .._fields import boolean, check_keys, fail, integer, number, read_data_file
from ..scenario import parse_scenario
from .variant import apply_point, split_name

MODES = ("grid", "random")
TOP_KEYS = ("name", "base", "mode", "samples", "seed", "parameters", "simulate", "planner", "simulation")
AXIS_KEYS = ("values", "min", "max", "count")
MAX_SEED = 2**32 - 1
#: Bound on the number of points of one spec: a typo like ``count: 10000`` must not allocate forever.
MAX_POINTS = 1_000_000


@dataclass(frozen=True)
class Axis:
    """One swept parameter: explicit ``values``, or the range [``low``, ``high``].

    In grid mode a range is ``count`` evenly spaced values, endpoints included; in random
    mode a range is sampled uniformly and ``values`` uniformly among its entries.
    """

    name: str
    values: Optional[Tuple[float, ...]] = None
    low: Optional[float] = None
    high: Optional[float] = None
    count: Optional[int] = None


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the base scenario (overrides applied) and how to vary it."""

    name: str
    #: The scenario mapping every point starts from (spec's planner/simulation blocks merged in).
    base: Dict[str, Any]
    #: Where the base came from: the resolved file path, or ``"inline"``.
    base_source: str
    mode: str
    axes: Tuple[Axis, ...]
    simulate: bool = True
    samples: Optional[int] = None
    seed: Optional[int] = None

    @property
    def parameter_names(self) -> List[str]:
        """The swept parameters, in the spec's order (also the order of the table's columns)."""
        return [axis.name for axis in self.axes]

    def fingerprint(self) -> str:
        """A stable hash of what a point's result depends on besides its own parameters.

        A resumed sweep must have the same fingerprint, else finished rows would belong to
        another base scenario. The axes are left out on purpose: refining a grid (more
        values) keeps the points already computed.
        """
        doc = {"base": self.base, "simulate": self.simulate}
        text = json.dumps(doc, sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _renamed(exc: _core.InvalidParameterError, field: str) -> _core.InvalidParameterError:
    """The same problem reported under another key path."""
    message = str(exc).split(": ", 1)[-1]
    return _core.InvalidParameterError(f"{field}: {message}", field)


def _mapping(value: Any, path: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        fail(path, f"must be a mapping, got {type(value).__name__}")
    return value


def _merged(base: Mapping[str, Any], override: Mapping[str, Any]) -> Dict[str, Any]:
    """``base`` with ``override`` laid over it, mapping by mapping (a scalar or list replaces)."""
    out = copy.deepcopy(dict(base))
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merged(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _load_base(value: Any, spec_dir: Path) -> Tuple[Dict[str, Any], str]:
    """The base scenario mapping (validated alone, errors under ``base.``) and its source."""
    if isinstance(value, str):
        path = (spec_dir / value).resolve()
        data, source = read_data_file(path, "base"), str(path)
    elif isinstance(value, Mapping):
        data, source = value, "inline"
    else:
        fail("base", f"must be a scenario file name or an inline scenario mapping, got {value!r}")
    if isinstance(data, Mapping) and "tasks" in data:  # missions chain plans: not one plan per point
        fail("base.tasks", "a mission cannot be swept: give a single-target scenario")
    try:
        parse_scenario(data)
    except _core.InvalidParameterError as exc:
        raise _renamed(exc, f"base.{exc.field}" if exc.field else "base") from None
    return copy.deepcopy(dict(data)), source


def _with_overrides(base: Dict[str, Any], data: Mapping[str, Any]) -> Dict[str, Any]:
    """The base with the spec's planner and simulation blocks laid over it (validated)."""
    for key in ("planner", "simulation"):
        if key in data:
            base = _merged(base, {key: _mapping(data[key], key)})
    parse_scenario(base)  # an error now is the spec's: its key paths are the spec's planner.* / simulation.*
    return base


def _numbers(value: Any, path: str) -> Tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or not value:
        fail(path, f"must be a non-empty list of numbers, got {value!r}")
    out = []
    for i, v in enumerate(value):
        number(v, f"{path}[{i}]")
        out.append(v)  # integers stay integers: some keys (planner.max_evaluations) need them
    if len(set(float(v) for v in out)) != len(out):
        fail(path, f"lists a value twice: {value!r}")
    return tuple(out)


def _parse_range(block: Mapping[str, Any], path: str, mode: str) -> Tuple[float, float, Optional[int]]:
    for key in ("min", "max"):
        if key not in block:
            fail(f"{path}.{key}", "is required with a range (or give values)")
    low, high = number(block["min"], f"{path}.min"), number(block["max"], f"{path}.max")
    if not low < high:
        fail(f"{path}.max", f"must be > min ({low!r}), got {high!r}")
    if mode == "random":
        if "count" in block:
            fail(f"{path}.count", "only used in grid mode (random mode samples the range uniformly)")
        return low, high, None
    if "count" not in block:
        fail(f"{path}.count", "is required with a range in grid mode")
    return low, high, integer(block["count"], f"{path}.count", minimum=2, maximum=MAX_POINTS)


def _parse_axis(name: str, block: Any, mode: str) -> Axis:
    path = f"parameters.{name}"
    split_name(name, path)
    check_keys(block, path, AXIS_KEYS)
    if "values" in block:
        for key in ("min", "max", "count"):
            if key in block:
                fail(f"{path}.{key}", "cannot be combined with values")
        return Axis(name=name, values=_numbers(block["values"], f"{path}.values"))
    low, high, count = _parse_range(block, path, mode)
    return Axis(name=name, low=low, high=high, count=count)


def _check_axis_values(base: Dict[str, Any], axis: Axis) -> None:
    """Each value (or range end) applied alone to the base must give a valid scenario, so that
    a mistyped key or an out-of-range value is a spec error rather than a column of failures."""
    if axis.values is not None:
        probes = [(v, f"parameters.{axis.name}.values[{i}]") for i, v in enumerate(axis.values)]
    else:
        probes = [(axis.low, f"parameters.{axis.name}.min"), (axis.high, f"parameters.{axis.name}.max")]
    for value, field in probes:
        variant = apply_point(base, {axis.name: value})
        try:
            parse_scenario(variant)
        except _core.InvalidParameterError as exc:
            # A key the scenario format does not have is the parameter's fault, not the value's.
            unknown = str(exc).split(": ", 1)[-1].startswith("unknown key")
            raise _renamed(exc, f"parameters.{axis.name}" if unknown else field) from None


def _parse_axes(block: Any, mode: str, base: Dict[str, Any]) -> Tuple[Axis, ...]:
    _mapping(block, "parameters")
    if not block:
        fail("parameters", "must list at least one parameter")
    axes = tuple(_parse_axis(str(name), axis, mode) for name, axis in block.items())
    for axis in axes:
        _check_axis_values(base, axis)
    return axes


def _grid_size(axes: Tuple[Axis, ...]) -> int:
    return math.prod(len(a.values) if a.values is not None else int(a.count or 0) for a in axes)


def _parse_sampling(data: Mapping[str, Any], mode: str) -> Tuple[Optional[int], Optional[int]]:
    """(samples, seed): required / optional in random mode, refused in grid mode."""
    if mode == "grid":
        for key in ("samples", "seed"):
            if key in data:
                fail(key, "only used in random mode")
        return None, None
    if "samples" not in data:
        fail("samples", "is required in random mode")
    samples = integer(data["samples"], "samples", minimum=1, maximum=MAX_POINTS)
    seed = integer(data["seed"], "seed", minimum=0, maximum=MAX_SEED) if "seed" in data else 0
    return samples, seed


def parse_spec(data: Any, spec_dir: Path, default_name: str = "sweep") -> SweepSpec:
    """Validate a decoded spec mapping; ``spec_dir`` resolves a relative ``base`` file."""
    if isinstance(data, Mapping) and "global_search" in data:  # the block of the first sweep format
        fail("global_search", "is gone: set planner: {global_strategy: ..., global_max_evaluations: ...} instead")
    check_keys(data, "", TOP_KEYS, required=("base", "parameters"))
    name = data.get("name", default_name)
    if not isinstance(name, str):
        fail("name", f"must be a string, got {name!r}")
    mode = data.get("mode", "grid")
    if mode not in MODES:
        fail("mode", f"must be 'grid' or 'random', got {mode!r}")
    samples, seed = _parse_sampling(data, mode)
    simulate = boolean(data["simulate"], "simulate") if "simulate" in data else True
    base, source = _load_base(data["base"], spec_dir)
    base = _with_overrides(base, data)
    axes = _parse_axes(data["parameters"], mode, base)
    if mode == "grid" and _grid_size(axes) > MAX_POINTS:
        fail("parameters", f"the grid has {_grid_size(axes)} points, more than {MAX_POINTS}")
    return SweepSpec(name=name, base=base, base_source=source, mode=mode, axes=axes, simulate=simulate,
                     samples=samples, seed=seed)


def load_spec(path: "str | Path") -> SweepSpec:
    """Read and validate a SPEC file (``.json`` as JSON, ``.yaml``/``.yml`` as YAML)."""
    path = Path(path)
    return parse_spec(read_data_file(path, "spec"), path.resolve().parent, default_name=path.stem)


__all__ = ["Axis", "SweepSpec", "load_spec", "parse_spec", "MODES", "MAX_POINTS"]
