"""Records a navigation run: one frame every 1/fps simulated seconds of each drive."""

from __future__ import annotations

import numpy as np

from tnapf_sim.sim.camera import chase_view
from tnapf_sim.viz.frames import SWITCHING_RGB, TITLES, VIRTUAL_RGB, FrameSize, TopDownPanel, compose
from tnapf_sim.viz.video import VideoWriter

#: The camera renders at 1/CAMERA_DOWNSCALE of its panel and is enlarged by pixel repetition:
#: TinyRenderer took 35 ms for a 320 x 320 view and 9 ms for 160 x 160, and at full size the
#: recording tripled the run's time.
CAMERA_DOWNSCALE = 2
#: The plan details drawn on the top-down panel: (details key, colour, key label, opacity).
OVERLAYS = (
    ("switching_area", SWITCHING_RGB, "switching area", 0.55),
    ("virtual_obstacles", VIRTUAL_RGB, "virtual obstacles", 1.0),
)


def render_frame(
    cid: int, panel: TopDownPanel, true_pose, paths, track, estimate, scan, text: str
) -> np.ndarray:
    """One frame: the chase camera beside the top-down panel (the video's and the env's)."""
    k = CAMERA_DOWNSCALE
    camera = (
        chase_view(cid, true_pose, panel.width // k, panel.height // k).repeat(k, axis=0).repeat(k, axis=1)
    )
    return compose(camera, panel.draw(paths, track, true_pose, estimate, scan, text))


class RunRecorder:
    """A run observer (``nav.observers.RunObserver``) that writes each drive into a video: pass
    it to ``run_navigation(request, observer)``; call :meth:`close` when the run is done."""

    def __init__(
        self, path, fps: int = 10, size: FrameSize | None = None, control_hz: int = 20, footprint=None
    ) -> None:
        if not isinstance(fps, int) or fps < 1 or control_hz % fps:
            raise ValueError(f"fps must be a whole divisor of the {control_hz} Hz control rate, got {fps}")
        self.size = size or FrameSize()
        self.footprint = footprint  # the robot drawn (its Footprint); None: the Kobuki's
        self.every = control_hz // fps
        self.writer = VideoWriter(path, fps)
        self._panel: TopDownPanel | None = None
        self._paths: dict[str, np.ndarray] = {}
        self._track: list[tuple[float, float]] = []
        self._planner = ""
        self._count = 0

    def begin_drive(self, planner: str, grid, costmap, waypoints: np.ndarray, details: dict) -> None:
        extra = {} if self.footprint is None else {"robot_radius": self.footprint}
        self._panel = TopDownPanel(grid, costmap, self.size.panel, **extra)
        # switching area first: the virtual obstacles, opaque, go over it and show whole
        for key, rgb, label, alpha in OVERLAYS:
            mask = details.get(key)
            if mask is not None and np.shape(mask) == costmap.shape:
                self._panel.add_overlay(np.asarray(mask, dtype=bool), costmap, rgb, label, alpha)
        self._paths = {planner: np.asarray(waypoints)}
        self._track = []
        self._planner = planner
        self._count = 0

    def on_replan(self, planner: str, waypoints: np.ndarray) -> None:
        # the frames show the path being followed now, not the first one
        self._paths = {planner: np.asarray(waypoints)}

    def on_step(self, sim, true_pose, estimate, scan, command) -> None:
        self._track.append((true_pose.x, true_pose.y))
        self._count += 1
        if (self._count - 1) % self.every or self._panel is None:
            return
        name = TITLES.get(self._planner, self._planner)
        text = f"{name}  t {sim.time:4.1f} s  v {command.v:4.2f} m/s  w {command.omega:+5.2f} rad/s"
        track = np.array(self._track)
        self.writer.append(
            render_frame(sim.cid, self._panel, true_pose, self._paths, track, estimate, scan, text)
        )

    def close(self) -> None:
        self.writer.close()

    def abort(self) -> None:
        self.writer.abort()
