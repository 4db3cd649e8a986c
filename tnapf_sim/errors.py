"""Typed errors that users can cause; CLIs turn them into one line on stderr and a non-zero exit."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def plural(n: int, noun: str) -> str:
    """``n`` and ``noun``, with an s unless ``n`` is one ("1 job", "2 jobs")."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def suggest(name: object, choices: Iterable[str], cutoff: float = 0.6) -> str:
    """``"; did you mean 'x'?"`` for the choice closest to ``name``, or ``""`` when none is close:
    the one way every message of the project offers a correction."""
    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1, cutoff=cutoff)
    return f"; did you mean {close[0]!r}?" if close else ""


class TnapfError(Exception):
    """Base class of every error the project raises on purpose."""


class ConfigError(TnapfError, ValueError):
    """A configuration value or key is not valid (the message names its key path)."""


class InputFileError(TnapfError, ValueError):
    """A file given by the user is missing or malformed (the message names the file and the line)."""


class GridError(TnapfError, ValueError):
    """An occupancy grid is not usable (wrong shape, dtype or values)."""


class PlanningError(TnapfError, ValueError):
    """A planning request is invalid before any search starts."""


class EndpointError(PlanningError):
    """Start or goal cannot be planned from: ``which`` says which of the two ("start", "goal")."""

    def __init__(self, message: str, which: str) -> None:
        if which not in ("start", "goal"):
            raise ValueError(f"which must be 'start' or 'goal', got {which!r}")
        super().__init__(message)
        self.which = which

    def __reduce__(self):  # pickled across Dask workers with both arguments
        return (type(self), (str(self), self.which))


class OutOfBoundsError(EndpointError):
    """Start or goal lies outside the grid."""


class OccupiedCellError(EndpointError):
    """Start or goal lies on an obstacle (or on unknown space treated as blocked)."""


class UnknownPlannerError(PlanningError, KeyError):
    """No planner of that name is registered."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class UnknownOptionError(PlanningError, TypeError):
    """A planner was given an option it does not take, or a value it does not accept."""


class MapMismatchError(TnapfError, ValueError):
    """A loaded map does not cover the world it is used in."""


class StartPoseError(TnapfError, ValueError):
    """The robot does not fit where it is asked to start."""


class JobFailedError(TnapfError, RuntimeError):
    """A job whose result was needed did not finish (its key and error text)."""


class SchedulerError(TnapfError):
    """A Dask scheduler cannot be reached (``address``, and ``reason`` as the client said it)."""

    def __init__(self, address: str, reason: str) -> None:
        super().__init__(f"cannot connect to the Dask scheduler at {address} ({reason})")
        self.address, self.reason = address, reason

    def __reduce__(self):
        return (type(self), (self.address, self.reason))


class PluginError(TnapfError, ValueError):
    """A plugin (planner, controller, behaviour, job kind) is unknown, or cannot be loaded."""


def caused_by_ctrl_c(exc: BaseException | None) -> bool:
    """Whether Ctrl-C is behind ``exc``: a KeyboardInterrupt that arrives inside a compiled
    (numba) function comes out as a SystemError whose context is the KeyboardInterrupt."""
    for _ in range(8):
        if exc is None:
            return False
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False
