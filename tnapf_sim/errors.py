"""Typed errors that users can cause; CLIs turn them into one line on stderr and a non-zero exit."""

from __future__ import annotations


class TnapfError(Exception):
    """Base class of every error the project raises on purpose."""


class InputFileError(TnapfError, ValueError):
    """A file given by the user is missing or malformed (the message names the file and the line)."""


class GridError(TnapfError, ValueError):
    """An occupancy grid is not usable (wrong shape, dtype or values)."""


class PlanningError(TnapfError, ValueError):
    """A planning request is invalid before any search starts."""


class OutOfBoundsError(PlanningError):
    """Start or goal lies outside the grid."""


class OccupiedCellError(PlanningError):
    """Start or goal lies on an obstacle (or on unknown space treated as blocked)."""


class UnknownPlannerError(PlanningError, KeyError):
    """No planner of that name is registered."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class UnknownOptionError(PlanningError, TypeError):
    """A planner was given an option it does not take, or a value it does not accept."""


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
