"""Frozen configuration dataclasses from plain data (YAML, JSON) and back, strictly.

Every unknown key is an error naming its key path and the closest valid key; every value must
have its default's type (an int is taken where a float is expected, a list where a tuple is);
a dataclass's own checks (``__post_init__``) report with the key path in front.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping
from typing import Any, TypeVar

from tnapf_sim.errors import ConfigError as ConfigError  # its home is errors.py; kept importable here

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
            hint = difflib.get_close_matches(str(key), list(fields), n=1)
            extra = f"; did you mean {hint[0]!r}?" if hint else ""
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


def require_fraction(section: str, obj: Any, *names: str) -> None:
    """Each named attribute is a number in [0, 1]."""
    for name in names:
        value = getattr(obj, name)
        if not _is_number(value) or not 0.0 <= value <= 1.0:
            raise ValueError(f"{section}.{name} must be a number in [0, 1], got {value!r}")
