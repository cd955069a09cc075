"""Validation primitives of the file formats: each failure names the dotted key path.

Shared by the scenario loader (:mod:`aerograsp.scenario`) and its ``simulation`` block
(:mod:`aerograsp.simulation_settings`), so that every message has the same shape,
``<key path>: <what is wrong>``, and the CLI can print it as one ``error:`` line.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any, List, Mapping, NoReturn, Sequence

import yaml

from . import _core

InvalidParameterError = _core.InvalidParameterError


def fail(path: str, message: str) -> NoReturn:
    """Raise :class:`InvalidParameterError` for the key ``path``."""
    raise InvalidParameterError(f"{path}: {message}", path)


def join(path: str, key: str) -> str:
    """``path.key`` (or ``key`` at the top level)."""
    return f"{path}.{key}" if path else str(key)


def check_keys(block: Any, path: str, allowed: Sequence[str], required: Sequence[str] = ()) -> None:
    """``block`` must be a mapping whose keys are all in ``allowed`` and include ``required``."""
    if not isinstance(block, Mapping):
        fail(path, f"must be a mapping, got {type(block).__name__}")
    for key in block:
        if key not in allowed:
            fail(join(path, key), f"unknown key (allowed: {', '.join(allowed)})")
    for key in required:
        if key not in block:
            fail(join(path, key), "is required")


def number(value: Any, path: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """A finite float (booleans are not numbers), optionally > 0 or >= 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail(path, f"must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        fail(path, f"must be finite, got {value!r}")
    if positive and x <= 0.0:
        fail(path, f"must be > 0, got {value!r}")
    if nonnegative and x < 0.0:
        fail(path, f"must be >= 0, got {value!r}")
    return x


def vector(value: Any, path: str, length: int = 3, *, positive: bool = False,
           nonnegative: bool = False) -> List[float]:
    """A list of ``length`` finite numbers (each checked like :func:`number`)."""
    if not isinstance(value, (list, tuple)) or len(value) != length:
        fail(path, f"must be a list of {length} numbers, got {value!r}")
    return [number(x, f"{path}[{i}]", positive=positive, nonnegative=nonnegative) for i, x in enumerate(value)]


def boolean(value: Any, path: str) -> bool:
    """A YAML/JSON boolean (not 0/1, which would hide a misplaced number)."""
    if not isinstance(value, bool):
        fail(path, f"must be true or false, got {value!r}")
    return value


def integer(value: Any, path: str, *, minimum: int, maximum: int) -> int:
    """An integer in [minimum, maximum] (booleans and floats are refused)."""
    if isinstance(value, bool) or not isinstance(value, int) or not minimum <= value <= maximum:
        fail(path, f"must be an integer in [{minimum}, {maximum}], got {value!r}")
    return value


#: File name extensions of the YAML and JSON file formats (scenarios, sweep specs).
DATA_FILE_SUFFIXES = (".yaml", ".yml", ".json")


def data_file_format(path: Path, field: str) -> str:
    """``"JSON"`` or ``"YAML"`` by ``path``'s extension; any other extension is refused
    (naming ``field``), so that a wrong file gets its own message rather than a parse error."""
    suffix = path.suffix.lower()
    if suffix not in DATA_FILE_SUFFIXES:
        what = f"has the extension {suffix!r}" if suffix else "has no extension"
        fail(field, f"{path} {what}; expected a YAML (.yaml, .yml) or JSON (.json) file")
    return "JSON" if suffix == ".json" else "YAML"


class _Yaml12NumbersLoader(yaml.SafeLoader):
    """PyYAML's safe loader reading floats as YAML 1.2 (and JSON) do.

    PyYAML implements YAML 1.1, whose floats need a dot and a signed exponent: ``1e-3``,
    ``5E3`` and ``1.0e9`` are read as *strings* there, which would turn a tolerance written
    the way every engineer writes it into "must be a number, got '1e-3'"."""


_YAML12_FLOAT = re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X)
# Integers keep their own resolver (registered first for digits, so it wins for "200"):
# only text the integer resolver does not take reaches this one.
_Yaml12NumbersLoader.add_implicit_resolver("tag:yaml.org,2002:float", _YAML12_FLOAT,
                                          list("-+0123456789."))


def read_data_file(path: Path, field: str) -> Any:
    """The decoded content of a YAML (``.yaml``, ``.yml``) or JSON (``.json``) file; every
    failure (extension, unreadable, not valid, empty) is an :class:`InvalidParameterError`
    naming ``field``. YAML numbers are read as YAML 1.2 reads them (``1e-3`` is a number)."""
    kind = data_file_format(path, field)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        fail(field, f"cannot read {path}: {exc.strerror}")
    try:
        data = json.loads(text) if kind == "JSON" else yaml.load(text, Loader=_Yaml12NumbersLoader)  # noqa: S506 - a SafeLoader
    except (json.JSONDecodeError, yaml.YAMLError) as exc:
        fail(field, f"{path} is not valid {kind}: {str(exc).splitlines()[0]}")
    if data is None:
        fail(field, f"{path} is empty")
    return data
