"""Video frames: the PyBullet camera beside a top-down panel drawn from our own data.

The top-down panel is drawn with numpy and Pillow, not matplotlib: a frame costs a few
milliseconds, so recording stays within a small multiple of the run's own time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from tnapf_sim.defaults import KOBUKI_RADIUS
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.types import Pose2D, Scan

FREE_RGB = (222, 222, 222)
UNKNOWN_RGB = (140, 140, 140)
OCCUPIED_RGB = (20, 20, 20)
INFLATED_RGB = (170, 200, 235)
VIRTUAL_RGB = (235, 170, 170)
SWITCHING_RGB = (170, 225, 170)
PATH_RGB = {"global_planner": (31, 95, 191), "tnapf": (46, 158, 68), "astar": (140, 86, 75)}
#: Planner names as the video's header gives them.
TITLES = {"global_planner": "global_planner", "tnapf": "TNAPF", "astar": "A*"}
TRACK_RGB = (214, 39, 40)
BEAM_RGB = (250, 160, 40)


@dataclass(frozen=True)
class FrameSize:
    """Frame width and height in pixels; both must be multiples of 16 (video codecs' blocks)."""

    width: int = 640
    height: int = 320

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 64 or v % 16:
                raise ValueError(f"frame {name} must be a multiple of 16 of at least 64, got {v!r}")
        if self.width % 32:
            raise ValueError(f"frame width must split into two panels of a multiple of 16, got {self.width}")

    @property
    def panel(self) -> tuple[int, int]:
        return self.width // 2, self.height


class TopDownPanel:
    """Draws the map, the costmap's inflation, tnapf's virtual obstacles and switching area, the
    planned paths, the driven track, the lidar beams and the true and estimated poses."""

    def __init__(self, grid: OccupancyGrid, costmap: OccupancyGrid | None, size: tuple[int, int]) -> None:
        self.grid = grid
        self.width, self.height = size
        x0, y0 = grid.origin[0], grid.origin[1]
        span_x = grid.width * grid.resolution
        span_y = grid.height * grid.resolution
        self.scale = min(self.width / span_x, (self.height - 16) / span_y)  # pixels per metre; 16 px for text
        self.x0, self.y0 = x0, y0
        self.y_top = y0 + span_y
        self.off_x = (self.width - span_x * self.scale) / 2
        self.off_top = 16 + (self.height - 16 - span_y * self.scale) / 2
        base = np.empty(grid.shape + (3,), dtype=np.uint8)
        base[:] = UNKNOWN_RGB
        base[grid.free] = FREE_RGB
        base[grid.occupied] = OCCUPIED_RGB
        self._base = self._to_panel(base, grid)
        if costmap is not None:
            mask = self._mask_to_panel(costmap.occupied & ~self._coarse(costmap, grid.occupied), costmap)
            self._base[mask] = (0.5 * self._base[mask] + 0.5 * np.array(INFLATED_RGB)).astype(np.uint8)
        self._overlays: list[tuple[np.ndarray, tuple[int, int, int]]] = []

    def _coarse(self, costmap: OccupancyGrid, fine: np.ndarray) -> np.ndarray:
        """Costmap cells holding a fine obstacle cell: left untinted, so only inflation is blue."""
        k = max(1, round(costmap.resolution / self.grid.resolution))
        h, w = costmap.shape
        pad = np.zeros((h * k, w * k), dtype=bool)
        pad[: min(fine.shape[0], h * k), : min(fine.shape[1], w * k)] = fine[: h * k, : w * k]
        return pad.reshape(h, k, w, k).any(axis=(1, 3))

    def _pixel_grid(self, grid: OccupancyGrid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For every panel pixel: the grid cell under it and whether it lies on the grid."""
        ys, xs = np.mgrid[0 : self.height, 0 : self.width]
        wx = self.x0 + (xs + 0.5 - self.off_x) / self.scale
        wy = self.y_top - (ys + 0.5 - self.off_top) / self.scale
        col = np.floor((wx - grid.origin[0]) / grid.resolution).astype(int)
        row = np.floor((wy - grid.origin[1]) / grid.resolution).astype(int)
        inside = (row >= 0) & (row < grid.height) & (col >= 0) & (col < grid.width)
        return np.clip(row, 0, grid.height - 1), np.clip(col, 0, grid.width - 1), inside

    def _to_panel(self, rgb: np.ndarray, grid: OccupancyGrid) -> np.ndarray:
        row, col, inside = self._pixel_grid(grid)
        out = np.full((self.height, self.width, 3), 255, dtype=np.uint8)
        out[inside] = rgb[row[inside], col[inside]]
        return out

    def _mask_to_panel(self, mask: np.ndarray, grid: OccupancyGrid) -> np.ndarray:
        row, col, inside = self._pixel_grid(grid)
        return inside & mask[row, col]

    def add_overlay(self, mask: np.ndarray, grid: OccupancyGrid, rgb: tuple[int, int, int]) -> None:
        """Tint the cells of ``mask`` (on ``grid``'s cells), e.g. tnapf's virtual obstacles."""
        self._overlays.append((self._mask_to_panel(mask, grid), rgb))

    def to_px(self, x: float, y: float) -> tuple[float, float]:
        return self.off_x + (x - self.x0) * self.scale, self.off_top + (self.y_top - y) * self.scale

    def draw(
        self,
        paths: dict[str, np.ndarray],
        track: np.ndarray | None,
        true_pose: Pose2D | None,
        estimate: Pose2D | None,
        scan: Scan | None,
        text: str,
    ) -> np.ndarray:
        img = self._base.copy()
        for mask, rgb in self._overlays:
            img[mask] = (0.45 * img[mask] + 0.55 * np.array(rgb)).astype(np.uint8)
        pil = Image.fromarray(img)
        d = ImageDraw.Draw(pil)
        if scan is not None and true_pose is not None:
            c, s = math.cos(true_pose.yaw), math.sin(true_pose.yaw)
            origin = self.to_px(true_pose.x, true_pose.y)
            for bx, by in scan.points()[::4]:
                d.line(
                    [origin, self.to_px(true_pose.x + c * bx - s * by, true_pose.y + s * bx + c * by)],
                    fill=BEAM_RGB,
                )
        for name, pts in paths.items():
            if len(pts) > 1:
                d.line([self.to_px(x, y) for x, y in pts], fill=PATH_RGB.get(name, (90, 90, 200)), width=2)
        if track is not None and len(track) > 1:
            d.line(
                [self.to_px(x, y) for x, y in track[:: max(1, len(track) // 400)]], fill=TRACK_RGB, width=1
            )
        r = KOBUKI_RADIUS * self.scale
        for pose, colour in ((true_pose, (200, 30, 30)), (estimate, (30, 30, 200))):
            if pose is None:
                continue
            cx, cy = self.to_px(pose.x, pose.y)
            d.ellipse([cx - r, cy - r, cx + r, cy + r], outline=colour, width=2)
            d.line(
                [(cx, cy), (cx + r * math.cos(pose.yaw), cy - r * math.sin(pose.yaw))], fill=colour, width=2
            )
        d.rectangle([0, 0, self.width, 15], fill=(255, 255, 255))
        font = _header_font()
        # "  " separates the header's fields; the last ones go until the line fits the panel
        fields = text.split("  ")
        while len(fields) > 1 and d.textlength("  ".join(fields), font=font) > self.width - 6:
            fields.pop()
        d.text((3, 1), "  ".join(fields), fill=(0, 0, 0), font=font)
        return np.asarray(pil)


def _header_font():
    """Pillow's built-in font at a size legible in a 16-pixel header (the bitmap fallback on a
    Pillow without FreeType)."""
    try:
        return ImageFont.load_default(size=12)
    except TypeError:  # Pillow before 10.1 has no sized default font
        return ImageFont.load_default()


def compose(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Two panels side by side."""
    return np.ascontiguousarray(np.concatenate([left, right], axis=1))
