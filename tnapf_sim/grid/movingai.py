"""Readers for the Moving AI grid benchmark formats (``.map`` and ``.scen``).

Format reference: N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE T-CIAIG 4(2), 2012.
Passable terrain is ``.``, ``G`` and ``S``; every other character blocks. The array row is the
file's row (row 0 = top line of the map), so a Moving AI grid is stored upside down relative to the
ROS convention; planning is unaffected, and world coordinates of such maps carry no meaning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tnapf_sim.errors import InputFileError
from tnapf_sim.grid.occupancy import OccupancyGrid

_PASSABLE = frozenset(".GS")
_TERRAIN = frozenset(".GS@OTW")


@dataclass(frozen=True)
class Scenario:
    """One Moving AI problem: start and goal as ``(row, col)`` cells and the optimal length."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    line: int = 0  # where it stands in its .scen file, for error messages


def _read_lines(path: Path) -> list[str]:
    try:
        text = path.read_bytes().decode("ascii")
    except FileNotFoundError:
        raise InputFileError(f"{path}: file not found") from None
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{path}: not an ASCII text file ({exc.reason} at byte {exc.start})") from None
    # splitlines() takes CRLF and LF alike; trailing spaces are not part of the format.
    return [line.rstrip() for line in text.splitlines()]


def read_map(path: str | Path) -> OccupancyGrid:
    """Read a Moving AI ``.map`` file into an :class:`OccupancyGrid` (resolution 1, rows from top)."""
    path = Path(path)
    lines = _read_lines(path)
    header: dict[str, str] = {}
    i = 0
    for key in ("type", "height", "width"):
        if i >= len(lines):
            raise InputFileError(f"{path}: line {i + 1}: missing header line '{key} ...'")
        parts = lines[i].split()
        if len(parts) != 2 or parts[0] != key:
            raise InputFileError(f"{path}: line {i + 1}: expected '{key} <value>', got {lines[i]!r}")
        header[key] = parts[1]
        i += 1
    if i >= len(lines) or lines[i] != "map":
        raise InputFileError(f"{path}: line {i + 1}: expected 'map'")
    i += 1
    try:
        height, width = int(header["height"]), int(header["width"])
    except ValueError:
        raise InputFileError(f"{path}: height and width must be integers, got {header}") from None
    if height <= 0 or width <= 0:
        raise InputFileError(f"{path}: height and width must be positive, got {height} x {width}")
    rows = lines[i : i + height]
    if len(rows) != height:
        raise InputFileError(f"{path}: expected {height} map rows after 'map', found {len(rows)}")
    if any(line for line in lines[i + height :]):
        raise InputFileError(f"{path}: line {i + height + 1}: text after the last of {height} map rows")
    blocked = np.empty((height, width), dtype=bool)
    for r, row in enumerate(rows):
        if len(row) != width:
            raise InputFileError(f"{path}: line {i + r + 1}: expected {width} cells, found {len(row)}")
        bad = set(row) - _TERRAIN
        if bad:
            raise InputFileError(f"{path}: line {i + r + 1}: unknown terrain {''.join(sorted(bad))!r}")
        blocked[r] = [ch not in _PASSABLE for ch in row]
    return OccupancyGrid.from_blocked(blocked, resolution=1.0)


def read_scen(path: str | Path) -> list[Scenario]:
    """Read a ``.scen`` file: a ``version 1`` header, or the older form whose first line is the map name."""
    path = Path(path)
    lines = _read_lines(path)
    if not lines:
        raise InputFileError(f"{path}: empty scenario file")
    first = lines[0].split()
    if first[:1] == ["version"]:
        if len(first) != 2 or first[1] not in ("1", "1.0"):
            raise InputFileError(f"{path}: line 1: unsupported scenario version {lines[0]!r}")
    elif len(first) != 1 or not first[0].endswith(".map"):
        raise InputFileError(f"{path}: line 1: expected 'version 1' or a map file name, got {lines[0]!r}")
    scenarios = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        parts = line.split()
        if len(parts) != 9:
            raise InputFileError(f"{path}: line {n}: expected 9 columns, found {len(parts)}")
        try:
            bucket, w, h, sx, sy, gx, gy = (int(parts[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            optimal = float(parts[8])
        except ValueError:
            raise InputFileError(f"{path}: line {n}: non-numeric field in {line!r}") from None
        if not math.isfinite(optimal) or optimal < 0:
            raise InputFileError(f"{path}: line {n}: optimal length must be >= 0, got {parts[8]}")
        for name, v, lim in (("start x", sx, w), ("start y", sy, h), ("goal x", gx, w), ("goal y", gy, h)):
            if not 0 <= v < lim:
                raise InputFileError(f"{path}: line {n}: {name} {v} outside the {w} x {h} map")
        scenarios.append(Scenario(bucket, parts[1], w, h, (sy, sx), (gy, gx), optimal, n))
    return scenarios
