"""Frozen configuration dataclasses from plain data (YAML, JSON) and back, strictly.

Every unknown key is an error naming its key path and the closest valid key; every value must
have its default's type (an int is taken where a float is expected, a list where a tuple is);
a dataclass's own checks (``__post_init__``) report with the key path in front.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, TypeVar

# ConfigError's home is errors.py; it stays importable from here
from tnapf_sim.errors import ConfigError as ConfigError
from tnapf_sim.errors import suggest

T = TypeVar("T")


def _default(field: dataclasses.Field) -> Any:
    if field.default is not dataclasses.MISSING:
        return field.default
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return dataclasses.MISSING


def _value(default: Any, value: Any, where: str) -> Any:
    if dataclasses.is_dataclass(default) and not isinstance(default, type):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping of settings, got {value!r}")
        return build(type(default), value, where)
    if default is None or isinstance(default, dict):
        return value  # free-form (e.g. planner options, checked by the planner registry)
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected text, got {value!r}")
        return value
    if isinstance(default, tuple):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        items = tuple(value)
        if default and len(items) == len(default):
            return tuple(
                _value(d, v, f"{where}[{i}]") for i, (d, v) in enumerate(zip(default, items, strict=True))
            )
        return items
    return value


def build(cls: type[T], data: Mapping[str, Any], where: str = "config") -> T:
    """An instance of dataclass ``cls`` with the settings in ``data``, defaults elsewhere.

    A dataclass may name keys it no longer has in a ``MOVED`` class attribute (old key -> where
    the setting is now), so that an old file gets told where each went.

    Raises:
        ConfigError: an unknown key (with the closest valid one), a value of the wrong type, or a
            value the dataclass itself refuses; the message starts with the key path.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: expected a mapping of settings, got {data!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    kwargs = {}
    for key, value in data.items():
        if key not in fields:
            moved = getattr(cls, "MOVED", {}).get(key)
            if moved:  # a key of an earlier version: say where it went
                raise ConfigError(f"{where}.{key}: this setting is now {where}.{moved}")
            extra = suggest(key, fields)
            raise ConfigError(f"{where}.{key}: unknown key (valid: {', '.join(fields)}){extra}")
        default = _default(fields[key])
        kwargs[key] = value if default is dataclasses.MISSING else _value(default, value, f"{where}.{key}")
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"{where}: {exc}") from None


def to_data(obj: Any) -> Any:
    """A dataclass tree as plain JSON/YAML data (tuples become lists)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_data(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_data(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_data(v) for k, v in obj.items()}
    return obj


# -- the checks every configuration class uses, with messages that name the key path ------------


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def require_positive(section: str, obj: Any, *names: str) -> None:
    """Each named attribute of ``obj`` is a finite number above 0 (ValueError names
    ``section.name``)."""
    for name in names:
        value = getattr(obj, name)
        if not _is_number(value) or value <= 0:
            raise ValueError(f"{section}.{name} must be a positive number, got {value!r}")


def require_non_negative(section: str, obj: Any, *names: str) -> None:
    """Each named attribute is a finite number of at least 0."""
    for name in names:
        value = getattr(obj, name)
        if not _is_number(value) or value < 0:
            raise ValueError(f"{section}.{name} must be a non-negative number, got {value!r}")


def require_count(section: str, obj: Any, *names: str, minimum: int = 1) -> None:
    """Each named attribute is an integer of at least ``minimum``."""
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise ValueError(f"{section}.{name} must be an integer of at least {minimum}, got {value!r}")


def require_choice(section: str, obj: Any, name: str, choices: tuple[str, ...]) -> None:
    """The named attribute is one of ``choices``."""
    value = getattr(obj, name)
    if value not in choices:
        raise ValueError(f"{section}.{name} must be one of {', '.join(choices)}, got {value!r}")


def require_fraction(section: str, obj: Any, *names: str) -> None:
    """Each named attribute is a number in [0, 1]."""
    for name in names:
        value = getattr(obj, name)
        if not _is_number(value) or not 0.0 <= value <= 1.0:
            raise ValueError(f"{section}.{name} must be a number in [0, 1], got {value!r}")


# -- settings written one at a time (command lines, sweep specs) -----------------------------------

_WORDS = {"true": True, "false": False, "none": None, "null": None}


def parse_value(raw: str) -> Any:
    """A value as written on a command line: an integer, a number, true/false, none (or null), a
    YAML list or mapping (``[0.2, 0.2]``, ``{at_s: 4, close: door_west}``), else the text itself.

    Raises:
        ValueError: a list or mapping that is not valid YAML.
    """
    text = raw.strip()
    for parse in (int, float):
        try:
            return parse(text)
        except ValueError:
            pass
    if text.lower() in _WORDS:
        return _WORDS[text.lower()]
    if text[:1] in "[{":
        import yaml

        try:
            return yaml.safe_load(text)
        except yaml.YAMLError:
            raise ValueError(f"not a valid YAML list or mapping: {text!r}") from None
    return text


def parse_setting(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` (the key dotted, e.g. ``lidar.dropout=0.2``): the key and its value (see
    :func:`parse_value`). Only the syntax is checked here; the configuration checks the rest.

    Raises:
        ValueError: no ``=``, an empty key or key part, an empty value, or a bad list.
    """
    key, eq, raw = text.partition("=")
    key = key.strip()
    if not eq or not key or any(not part for part in key.split(".")) or not raw.strip():
        raise ValueError(f"expected KEY=VALUE, got {text!r}")
    try:
        return key, parse_value(raw)
    except ValueError as exc:
        raise ValueError(f"the value of {key}: {exc}") from None


def set_dotted(data: Any, key: str, value: Any, where: str = "") -> Any:
    """A copy of ``data`` (nested mappings and lists) with the dotted ``key`` set to ``value``;
    a number indexes a list, a missing mapping on the way is made.

    Raises:
        ConfigError: the path runs through a value, or indexes past a list (named from ``where``).
    """
    import copy

    data = copy.deepcopy(data) if data is not None else {}
    parts = key.split(".")
    here = data
    for k, part in enumerate(parts):
        at = ".".join([where, *parts[:k]] if where else parts[:k]) or "the settings"
        if isinstance(here, list):
            if not part.isdigit() or int(part) >= len(here):
                raise ConfigError(f"{key}: {part!r} does not index the list at {at}")
            step: Any = int(part)
        elif isinstance(here, dict):
            step = part
        else:
            raise ConfigError(f"{key}: {at} is a value, not a section of settings")
        if k == len(parts) - 1:
            here[step] = value
        else:
            if isinstance(here, dict) and step not in here:
                here[step] = {}
            here = here[step]
    return data
