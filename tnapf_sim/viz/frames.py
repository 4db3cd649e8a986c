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
from tnapf_sim.types import Footprint, Pose2D, Scan

FREE_RGB = (222, 222, 222)
UNKNOWN_RGB = (140, 140, 140)
OCCUPIED_RGB = (20, 20, 20)
INFLATED_RGB = (170, 200, 235)
#: Drawn opaque and saturated: a tint over the light free and inflated cells left the few cells a
#: corridor run fills (its room block's corners) hard to find.
VIRTUAL_RGB = (230, 60, 170)
SWITCHING_RGB = (170, 225, 170)
PATH_RGB = {"global_planner": (31, 95, 191), "tnapf": (46, 158, 68), "astar": (140, 86, 75)}
#: Planner names as the video's header gives them.
TITLES = {"global_planner": "global_planner", "tnapf": "TNAPF", "astar": "A*"}
TRACK_RGB = (214, 39, 40)
BEAM_RGB = (250, 160, 40)
TRUE_RGB = (200, 30, 30)
ESTIMATE_RGB = (30, 60, 220)
HEADER_PX = 16
#: The key's entries (swatch kind, label) besides each path's and each overlay's.
KEY_ENTRIES = {
    "track": ("line", TRACK_RGB, "driven"),
    "beams": ("line", BEAM_RGB, "lidar"),
    "truth": ("disc", TRUE_RGB, "true pose"),
    "estimate": ("ring", ESTIMATE_RGB, "estimate"),
    "inflation": ("box", INFLATED_RGB, "inflation"),
}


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


#: Worst-case key labels: the key's height is fixed before the paths and overlays are known.
_KEY_LABELS = (
    "plan",
    "driven",
    "lidar",
    "true pose",
    "estimate",
    "inflation",
    "virtual obstacles",
    "switching area",
)
#: The labels a small panel's key uses instead.
_SHORT_LABELS = {
    "true pose": "truth",
    "inflation": "inflated",
    "virtual obstacles": "virtual",
    "switching area": "switching",
}
KEY_ROW_PX = 12
_SWATCH_PX = 12


class TopDownPanel:
    """Draws the map, the costmap's inflation, tnapf's virtual obstacles and switching area, the
    planned paths, the driven track, the lidar beams and the true and estimated poses, with a
    header line and, at the bottom, a key to the colours."""

    def __init__(
        self,
        grid: OccupancyGrid,
        costmap: OccupancyGrid | None,
        size: tuple[int, int],
        robot_radius: float | Footprint = KOBUKI_RADIUS,
    ) -> None:
        # the robot is drawn at the size of the one being driven: its caller passes its footprint
        # (a disc of the circumscribed radius) or radius; the Kobuki's by default
        self.robot_radius = (
            robot_radius.circumscribed_radius if isinstance(robot_radius, Footprint) else float(robot_radius)
        )
        self.grid = grid
        self.width, self.height = size
        self._font = _header_font()
        self._key_font = _key_font()
        self._short = False
        self.key_height = self._key_rows(_KEY_LABELS) * KEY_ROW_PX
        if self.key_height > self.height // 4:  # a small frame: the key in fewer words
            self._short = True
            self.key_height = self._key_rows(_KEY_LABELS) * KEY_ROW_PX
        map_h = self.height - HEADER_PX - self.key_height
        x0, y0 = grid.origin[0], grid.origin[1]
        span_x = grid.width * grid.resolution
        span_y = grid.height * grid.resolution
        self.scale = min(self.width / span_x, map_h / span_y)  # pixels per metre
        self.x0, self.y0 = x0, y0
        self.y_top = y0 + span_y
        self.off_x = (self.width - span_x * self.scale) / 2
        self.off_top = HEADER_PX + (map_h - span_y * self.scale) / 2
        base = np.empty(grid.shape + (3,), dtype=np.uint8)
        base[:] = UNKNOWN_RGB
        base[grid.free] = FREE_RGB
        base[grid.occupied] = OCCUPIED_RGB
        self._base = self._to_panel(base, grid)
        self._inflation = costmap is not None
        if costmap is not None:
            mask = self._mask_to_panel(costmap.occupied & ~self._coarse(costmap, grid.occupied), costmap)
            self._base[mask] = (0.5 * self._base[mask] + 0.5 * np.array(INFLATED_RGB)).astype(np.uint8)
        self._overlays: list[tuple[np.ndarray, tuple[int, int, int], float, str]] = []
        self._keys: dict[tuple, np.ndarray] = {}  # the key strip, drawn once per set of entries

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

    def add_overlay(
        self,
        mask: np.ndarray,
        grid: OccupancyGrid,
        rgb: tuple[int, int, int],
        label: str = "",
        alpha: float = 0.55,
    ) -> None:
        """Colour the cells of ``mask`` (on ``grid``'s cells), e.g. tnapf's virtual obstacles.

        Args:
            mask: boolean, ``grid``'s shape.
            grid: the grid whose cells ``mask`` marks.
            rgb: the colour.
            label: the key's name for it (none: not in the key).
            alpha: how much of ``rgb`` is blended over the map (1: opaque).
        """
        panel = self._mask_to_panel(mask, grid)
        self._overlays.append((panel, rgb, float(alpha), label if panel.any() else ""))

    def to_px(self, x: float, y: float) -> tuple[float, float]:
        """Panel pixel ``(column, row)`` of world point ``(x, y)``."""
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
        """One ``(height, width, 3)`` uint8 panel; ``text`` is the header, fields split by two spaces."""
        img = self._base.copy()
        for mask, rgb, alpha, _ in self._overlays:
            img[mask] = ((1 - alpha) * img[mask] + alpha * np.array(rgb)).astype(np.uint8)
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
        self._draw_poses(d, true_pose, estimate)
        d.rectangle([0, 0, self.width, HEADER_PX - 1], fill=(255, 255, 255))
        # "  " separates the header's fields; the last ones go until the line fits the panel
        fields = text.split("  ")
        while len(fields) > 1 and d.textlength("  ".join(fields), font=self._font) > self.width - 6:
            fields.pop()
        d.text((3, 1), "  ".join(fields), fill=(0, 0, 0), font=self._font)
        out = np.asarray(pil).copy()
        entries = self.key_entries(paths, track, true_pose, estimate, scan)
        if entries not in self._keys:
            self._keys[entries] = self._draw_key(entries)
        out[self.height - self.key_height :] = self._keys[entries]
        return out

    def _draw_poses(self, d: ImageDraw.ImageDraw, true_pose: Pose2D | None, estimate: Pose2D | None) -> None:
        # The estimate is a ring and the truth a smaller disc drawn after it: as two rings of the
        # same size, the estimate drawn last hid the truth whenever localisation was good.
        r = max(self.robot_radius * self.scale, 4.0)
        if estimate is not None:
            cx, cy = self.to_px(estimate.x, estimate.y)
            c, s = math.cos(estimate.yaw), -math.sin(estimate.yaw)
            d.ellipse([cx - r, cy - r, cx + r, cy + r], outline=ESTIMATE_RGB, width=2)
            d.line(
                [(cx + r * c, cy + r * s), (cx + 1.6 * r * c, cy + 1.6 * r * s)], fill=ESTIMATE_RGB, width=2
            )
        if true_pose is not None:
            cx, cy = self.to_px(true_pose.x, true_pose.y)
            c, s = math.cos(true_pose.yaw), -math.sin(true_pose.yaw)
            k = 0.55 * r
            d.ellipse([cx - k, cy - k, cx + k, cy + k], fill=TRUE_RGB)
            d.line([(cx, cy), (cx + 1.6 * r * c, cy + 1.6 * r * s)], fill=TRUE_RGB, width=2)

    def key_entries(
        self,
        paths: dict[str, np.ndarray],
        track: np.ndarray | None,
        true_pose: Pose2D | None,
        estimate: Pose2D | None,
        scan: Scan | None,
    ) -> tuple[tuple[str, tuple[int, int, int], str], ...]:
        """The key for what :meth:`draw` shows with these arguments: ``(swatch, rgb, label)`` each,
        the swatch one of ``"line"``, ``"box"``, ``"disc"``, ``"ring"``."""
        out = [("line", PATH_RGB.get(n, (90, 90, 200)), "plan" if n in PATH_RGB else n) for n in paths]
        shown = {
            "track": track is not None,  # even before it has a length: the key does not reflow
            "beams": scan is not None and true_pose is not None,
            "truth": true_pose is not None,
            "estimate": estimate is not None,
            "inflation": self._inflation,
        }
        out += [KEY_ENTRIES[k] for k, on in shown.items() if on]
        out += [("box", rgb, label) for _, rgb, _, label in self._overlays if label]
        if self._short:
            out = [(kind, rgb, _SHORT_LABELS.get(label, label)) for kind, rgb, label in out]
        return tuple(out)

    def _key_rows(self, labels) -> int:
        if self._short:
            labels = [_SHORT_LABELS.get(label, label) for label in labels]
        return 1 + max(row for _, row in self._key_layout(labels))

    def _key_layout(self, labels) -> list[tuple[int, int]]:
        """Each entry's x and row, flowing left to right."""
        x, row, out = 3, 0, []
        for label in labels:
            w = _SWATCH_PX + 3 + int(math.ceil(self._key_font.getlength(label)))
            if x > 3 and x + w > self.width - 3:
                x, row = 3, row + 1
            out.append((x, row))
            x += w + 8
        return out

    def _draw_key(self, entries) -> np.ndarray:
        rows = self.key_height // KEY_ROW_PX
        strip = Image.new("RGB", (self.width, self.key_height), (255, 255, 255))
        d = ImageDraw.Draw(strip)
        for (kind, rgb, label), (x, row) in zip(
            entries, self._key_layout([e[2] for e in entries]), strict=True
        ):
            if row >= rows:
                break  # more entries than the worst case reserved room for
            y = row * KEY_ROW_PX + KEY_ROW_PX // 2
            if kind == "line":
                d.line([(x, y), (x + _SWATCH_PX - 1, y)], fill=rgb, width=2)
            elif kind == "box":
                d.rectangle([x, y - 4, x + _SWATCH_PX - 1, y + 3], fill=rgb)
            elif kind == "disc":
                d.ellipse([x + 2, y - 4, x + 9, y + 3], fill=rgb)
            else:
                d.ellipse([x + 1, y - 5, x + 10, y + 4], outline=rgb, width=2)
            d.text((x + _SWATCH_PX + 3, y - 6), label, fill=(0, 0, 0), font=self._key_font)
        return np.asarray(strip)


def _header_font():
    """Pillow's built-in font at a size legible in a 16-pixel header (the bitmap fallback on a
    Pillow without FreeType)."""
    try:
        return ImageFont.load_default(size=12)
    except TypeError:  # Pillow before 10.1 has no sized default font
        return ImageFont.load_default()


def _key_font():
    """The key's font: Pillow's built-in one, a size below the header's."""
    try:
        return ImageFont.load_default(size=10)
    except TypeError:  # Pillow before 10.1 has no sized default font
        return ImageFont.load_default()


def compose(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Two panels side by side."""
    return np.ascontiguousarray(np.concatenate([left, right], axis=1))
