"""Planner options: how each is declared (:class:`Option`), its converters, and their checking."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from tnapf_sim.errors import UnknownOptionError, suggest


@dataclass(frozen=True)
class Option:
    """One planner option: its default and how a value is checked and converted."""

    default: Any
    convert: Callable[[Any], Any]
    doc: str


def choice(*names: str) -> Callable[[Any], str]:
    def convert(value: Any) -> str:
        if value not in names:
            hint = suggest(value, names)
            extra = f" ({hint[2:]})" if hint else ""
            raise ValueError(f"expected one of {', '.join(map(repr, names))}, got {value!r}{extra}")
        return value

    return convert


def positive_int(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
        raise ValueError(f"expected a positive integer, got {value!r}")
    return int(value)


def non_negative_int(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"expected a non-negative integer, got {value!r}")
    return int(value)


def positive_float(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
        raise ValueError(f"expected a positive number, got {value!r}")
    if not math.isfinite(float(value)) or value <= 0:
        raise ValueError(f"expected a positive number, got {value!r}")
    return float(value)


def boolean(value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"expected true or false, got {value!r}")
    return bool(value)


def optional_positive_int(value: Any) -> int | None:
    return None if value is None else positive_int(value)


def optional_non_negative_int(value: Any) -> int | None:
    return None if value is None else non_negative_int(value)


def check_options(planner: str, declared: Mapping[str, Option], options: Mapping[str, Any]) -> dict[str, Any]:
    """Defaults merged with ``options``, each checked and converted; an unknown name or a bad value
    is an :class:`UnknownOptionError` of one line, with a suggestion for a misspelt name."""
    resolved = {k: opt.default for k, opt in declared.items()}
    for key, value in options.items():
        if key not in declared:
            valid = ", ".join(sorted(declared)) or "none"
            raise UnknownOptionError(
                f"planner {planner!r} has no option {key!r} (options: {valid}){suggest(key, declared)}"
            )
        try:
            resolved[key] = declared[key].convert(value)
        except ValueError as exc:
            raise UnknownOptionError(f"planner {planner!r} option {key!r}: {exc}") from None
    return resolved


def parse_option(text: str) -> tuple[str, Any]:
    """``NAME=VALUE`` from a command line, read as every setting of the project is
    (``config_tree.parse_setting``: an int, a float, true/false, none, a YAML list, or text).

    Only the syntax is checked here; :func:`resolve_options` checks names and values per planner.
    """
    from tnapf_sim.config_tree import parse_setting

    try:
        return parse_setting(text)
    except ValueError:
        raise ValueError(f"expected NAME=VALUE, got {text!r}") from None
