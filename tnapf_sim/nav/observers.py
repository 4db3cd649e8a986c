"""What a run tells those who watch it (a video recorder, a progress bar): protocols, so that any
object with these methods will do and none of them can change what the run does."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.types import Pose2D, Scan, Twist2D


class DriveObserver(Protocol):
    """Called after every control step of a drive; it only looks."""

    def __call__(
        self, sim: Any, true_pose: Pose2D, estimate: Pose2D, scan: Scan, command: Twist2D
    ) -> None: ...


class RunRecorder(Protocol):
    """Follows each drive of a run (``viz.RunRecorder`` writes a video)."""

    def begin_drive(
        self,
        planner: str,
        grid: OccupancyGrid,
        costmap: OccupancyGrid,
        waypoints: np.ndarray,
        details: dict[str, Any],
    ) -> None: ...

    def on_step(
        self, sim: Any, true_pose: Pose2D, estimate: Pose2D, scan: Scan, command: Twist2D
    ) -> None: ...


class RunProgress(Protocol):
    """Told each stage of a run and how far its simulated time has got (``cli.common.Progress``)."""

    def stage(self, text: str, total: float | None = None) -> None: ...

    def tick(self, position: float) -> None: ...

    def close(self) -> None: ...


class RunLog(RunRecorder, Protocol):
    """Follows the whole run, mapping drive and planning included (``logs.McapRunLog``)."""

    def on_mapping_step(self, step: Any) -> None: ...

    def on_mapping_scan(self, record: Any) -> None: ...

    def end_mapping(self, mapping: Any) -> None: ...

    def begin_planning(self, grid: OccupancyGrid, cost_grid: Any) -> None: ...
