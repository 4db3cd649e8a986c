"""ROS map_server files: ``map.yaml`` plus an image, read and written as ROS defines them.

Reading follows map_server's image loader: a pixel's value ``v`` (the mean of its channels;
inverted first when ``negate: 1``) gives an occupancy ``p = (255 - v) / 255``; in ``trinary``
mode p > occupied_thresh is occupied, p < free_thresh free and anything between unknown; ``scale``
mode keeps the values between the thresholds as 1-99 (unknown where the pixel is fully
transparent) and ``raw`` mode takes pixel values as they are. Images are PGM (read here, P5 or
P2) or any format Pillow reads (PNG, BMP, ...). As in map_server, an alpha channel is averaged in
with the colours in trinary mode and left out otherwise, and a palette image's pixels are its
palette indices. Image row 0 is the
*top* of the map, while grid row 0 is the bottom, so rows are flipped. ``origin`` is the pose of
the lower-left pixel. Writing produces what map_saver writes: trinary, 254 free, 0 occupied, 205
unknown, thresholds 0.65 / 0.196. A grid with surface points (gmapping-lite's: where in each
occupied cell the walls were seen) also gets ``map.surface.npy``, named by a ``surface`` key that
map_server does not read; reading takes it back.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tnapf_sim.atomic import write_files
from tnapf_sim.errors import GridError, InputFileError
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid, check_surface
from tnapf_sim.yaml_reader import Node, load_yaml

MODES = ("trinary", "scale", "raw")
_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode", "surface")


@dataclass(frozen=True, eq=False)
class RosMap:
    """A map as map_server would publish it.

    Attributes:
        data: int8 ``[row, col]`` (row 0 at the bottom): 0-100 occupancy, -1 unknown (raw mode:
            the pixel values as int8, as map_server publishes them).
        resolution, origin: as in the YAML file.
        mode, occupied_thresh, free_thresh: as in the YAML file (mode defaulted to trinary).
        surface: the grid's :attr:`~tnapf_sim.grid.occupancy.OccupancyGrid.surface`, from the
            ``.npy`` file that the YAML's ``surface`` key names (rows as the grid's), or None.
    """

    data: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    mode: str
    occupied_thresh: float
    free_thresh: float
    surface: np.ndarray | None = None

    def to_grid(self) -> OccupancyGrid:
        """The three-state grid: 100 occupied, 0 free, everything else unknown.

        Scale-mode values 1-99 lie between the two thresholds, which is what unknown means in
        trinary mode, so they become unknown too. Raw-mode values are read as occupancy
        percentages against the file's thresholds.
        """
        d = self.data.astype(np.int16)
        if self.mode == "raw":
            v = d.astype(np.uint8).astype(np.int16)  # undo the int8 wrap of values above 127
            occupied = (v <= 100) & (v > self.occupied_thresh * 100)
            free = v < self.free_thresh * 100
        else:
            occupied = d == 100
            free = d == 0
        cells = np.full(d.shape, UNKNOWN, dtype=np.uint8)
        cells[occupied] = OCCUPIED
        cells[free] = FREE
        return OccupancyGrid(cells, self.resolution, self.origin, surface=self.surface)


def _read_pgm(path: Path) -> np.ndarray:
    """A binary (P5) or ASCII (P2) PGM with maxval <= 255, as uint8 rows top first."""
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InputFileError(f"{path}: map image not found") from None
    except OSError as exc:
        raise InputFileError(f"{path}: cannot read map image: {exc.strerror or exc}") from None
    magic = raw[:2]
    if magic not in (b"P5", b"P2"):
        raise InputFileError(f"{path}: not a PGM image (starts with {raw[:4]!r}; expected P5 or P2)")
    tokens: list[bytes] = []
    pos = 2
    while len(tokens) < 3:
        while pos < len(raw) and raw[pos : pos + 1].isspace():
            pos += 1
        if pos < len(raw) and raw[pos : pos + 1] == b"#":
            while pos < len(raw) and raw[pos : pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        start = pos
        while pos < len(raw) and not raw[pos : pos + 1].isspace():
            pos += 1
        if start == pos:
            raise InputFileError(f"{path}: PGM header is incomplete (expected width, height and maxval)")
        tokens.append(raw[start:pos])
    try:
        width, height, maxval = (int(t) for t in tokens)
    except ValueError:
        raise InputFileError(f"{path}: PGM header has non-numeric fields {tokens!r}") from None
    if width <= 0 or height <= 0 or not 0 < maxval <= 255:
        raise InputFileError(f"{path}: PGM header gives {width}x{height} with maxval {maxval}; need 8-bit")
    if magic == b"P5":
        body = raw[pos + 1 :]  # exactly one whitespace byte ends the header
        if len(body) < width * height:
            raise InputFileError(
                f"{path}: PGM data holds {len(body)} bytes, the header promises {width * height}"
            )
        pixels = np.frombuffer(body[: width * height], dtype=np.uint8)
    else:
        try:
            values = [int(t) for t in raw[pos:].split()]
        except ValueError:
            raise InputFileError(f"{path}: ASCII PGM data holds non-numeric values") from None
        if len(values) < width * height:
            raise InputFileError(
                f"{path}: PGM data holds {len(values)} values, the header promises {width * height}"
            )
        pixels = np.array(values[: width * height], dtype=np.int64)
        if pixels.max(initial=0) > maxval:
            raise InputFileError(f"{path}: PGM value above maxval {maxval}")
        pixels = pixels.astype(np.uint8)
    if maxval != 255:
        pixels = np.round(pixels.astype(np.float64) * 255.0 / maxval).astype(np.uint8)
    return pixels.reshape(height, width)


def _read_image(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """The mean of each pixel's channels as map_server takes it, and the pixel's alpha (255 where
    there is none), as rows top first. PGM is read here; other formats through Pillow."""
    if path.suffix.lower() in (".pgm", ".pnm"):
        grey = _read_pgm(path).astype(np.float64)
        return grey, np.full(grey.shape, 255, np.uint8)
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as img:
            img.load()
            mode = img.mode
            if mode == "1":
                img = img.convert("L")
                mode = "L"
            if mode not in ("L", "P", "LA", "RGB", "RGBA"):
                raise InputFileError(
                    f"{path}: unsupported image mode {mode!r} (expected 8-bit grey, palette, RGB or RGBA)"
                )
            # A palette image's bytes are palette indices; map_server (SDL) reads those, not colours.
            raw = np.asarray(img, dtype=np.uint8)
    except FileNotFoundError:
        raise InputFileError(f"{path}: map image not found") from None
    except UnidentifiedImageError:
        raise InputFileError(f"{path}: not an image Pillow can read") from None
    except OSError as exc:
        raise InputFileError(f"{path}: cannot read map image: {exc.strerror or exc}") from None
    channels = raw.reshape(raw.shape[0], raw.shape[1], -1)
    has_alpha = mode in ("LA", "RGBA")
    alpha = channels[:, :, -1] if has_alpha else np.full(raw.shape[:2], 255, np.uint8)
    return channels, alpha


def _threshold(node: Node) -> float:
    return node.as_float(minimum=0.0, maximum=1.0)


def read_ros_map(yaml_path: str | Path) -> RosMap:
    """Read a map_server ``map.yaml`` and its image.

    Raises:
        InputFileError: missing or unknown keys, thresholds out of [0, 1] or inconsistent, a
            missing image, or an image that is not an 8-bit PGM (one line naming the file).
    """
    yaml_path = Path(yaml_path)
    keys = load_yaml(yaml_path).as_mapping(
        _KEYS, required=("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
    )
    resolution = keys["resolution"].as_float(positive=True)
    origin_node = keys["origin"]
    origin_items = origin_node.as_list()
    if len(origin_items) != 3:
        raise origin_node.expected("an origin [x, y, yaw]")
    origin = tuple(n.as_float() for n in origin_items)
    negate_node = keys["negate"]
    negate = negate_node.value
    if isinstance(negate, bool):
        negate = int(negate)
    if negate not in (0, 1):
        raise negate_node.expected("0 or 1")
    occ_th, free_th = _threshold(keys["occupied_thresh"]), _threshold(keys["free_thresh"])
    if free_th >= occ_th:
        raise keys["free_thresh"].error(f"must be below occupied_thresh ({occ_th:g}), got {free_th:g}")
    mode = keys["mode"].as_str(MODES) if "mode" in keys else "trinary"
    image_name = keys["image"].as_str()
    image = Path(image_name)
    if not image.is_absolute():
        image = yaml_path.parent / image  # map_server resolves it next to the YAML file
    channels, alpha = _read_image(image)
    if channels.ndim == 2:
        pixels = channels
    else:
        # map_server: the alpha channel counts as a colour in trinary mode, not otherwise
        used = channels if (mode == "trinary" or channels.shape[2] in (1, 3)) else channels[:, :, :-1]
        pixels = used.astype(np.float64).mean(axis=2)
    if negate:
        pixels = 255 - pixels
    if mode == "raw":
        data = pixels.astype(np.int64).astype(np.uint8).view(np.int8)
    else:
        occ = (255 - pixels) / 255.0
        data = np.full(pixels.shape, -1, dtype=np.int8)
        data[occ > occ_th] = 100
        data[occ < free_th] = 0
        if mode == "scale":
            between = (occ <= occ_th) & (occ >= free_th) & (alpha >= 1)
            data[between] = (1 + 98 * (occ[between] - free_th) / (occ_th - free_th)).astype(np.int8)
    data = np.ascontiguousarray(data[::-1])
    surface = _read_surface(keys["surface"], yaml_path, data.shape, resolution) if "surface" in keys else None
    return RosMap(data, resolution, origin, mode, occ_th, free_th, surface)  # type: ignore[arg-type]


def _read_surface(node: Node, yaml_path: Path, shape: tuple[int, int], resolution: float) -> np.ndarray:
    """The surface offsets the ``surface`` key names (a ``.npy`` file beside the YAML)."""
    name = node.as_str()
    if not name.strip():
        raise node.expected("the name of a .npy file of surface points")
    path = Path(name)
    if not path.is_absolute():
        path = yaml_path.parent / path
    try:
        with path.open("rb") as f:
            if f.read(6) != b"\x93NUMPY":
                raise InputFileError(
                    f"{path}: not a NumPy .npy file of surface points (named by {yaml_path})"
                )
            f.seek(0)
            surface = np.load(f, allow_pickle=False)
    except FileNotFoundError:
        raise InputFileError(
            f"{path}: surface file not found (named by {yaml_path}'s surface key; without that key "
            "the map is read from its cells alone)"
        ) from None
    except IsADirectoryError:
        raise InputFileError(f"{path}: a folder, where {yaml_path}'s surface key names a .npy file") from None
    except ValueError as exc:
        why = "it holds Python objects, which are never unpickled" if "pickle" in str(exc) else str(exc)
        raise InputFileError(f"{path}: not a NumPy array of surface offsets ({why})") from None
    except (OSError, EOFError) as exc:
        raise InputFileError(f"{path}: cannot read the surface points: {exc}") from None
    try:
        return check_surface(surface, shape, resolution)
    except GridError as exc:
        hint = f"the map image is {shape[1]} x {shape[0]} pixels"
        if "within their cells" in str(exc):
            hint = f"the YAML gives a resolution of {resolution:g} m; were the points saved at another?"
        raise InputFileError(f"{path}: {exc} ({hint})") from None


def map_inputs(yaml_path: str | Path) -> list[Path]:
    """The files a map is read from: the YAML and the image and surface files it names."""
    yaml_path = Path(yaml_path)
    keys = load_yaml(yaml_path).as_mapping(_KEYS)
    named = [Path(keys[k].as_str()) for k in ("image", "surface") if k in keys]
    return [yaml_path, *(p if p.is_absolute() else yaml_path.parent / p for p in named)]


def load_map(yaml_path: str | Path) -> OccupancyGrid:
    """Read a map_server map straight into an :class:`OccupancyGrid`."""
    return read_ros_map(yaml_path).to_grid()


def map_files(grid: OccupancyGrid, yaml_path: str | Path) -> dict[Path, bytes]:
    """The bytes of ``map.yaml`` and its PGM for ``grid``, as map_saver writes them (trinary), and
    for a grid with surface points (gmapping-lite's) ``map.surface.npy``, which the YAML's extra
    ``surface`` key names."""
    yaml_path = Path(yaml_path)
    pgm_path = yaml_path.with_suffix(".pgm")
    pixels = np.full(grid.shape, 205, dtype=np.uint8)
    pixels[grid.free] = 254
    pixels[grid.occupied] = 0
    header = (
        f"P5\n# CREATOR: tnapf_sim {grid.resolution:.3f} m/pix\n{grid.width} {grid.height}\n255\n".encode()
    )
    pgm = header + pixels[::-1].tobytes()
    x, y, yaw = grid.origin
    yaml_text = (
        f"image: {pgm_path.name}\n"
        "mode: trinary\n"
        f"resolution: {grid.resolution!r}\n"
        f"origin: [{x!r}, {y!r}, {yaw!r}]\n"
        "negate: 0\n"
        "occupied_thresh: 0.65\n"
        "free_thresh: 0.196\n"
    )
    files = {yaml_path: yaml_text, pgm_path: pgm}
    if grid.surface is not None:
        # map_server and Nav2's map_io read the keys they know and pass over this one; a replay
        # (run --map) then localises on the walls where the map saw them, as the run did
        surface_path = yaml_path.with_name(yaml_path.stem + ".surface.npy")
        buf = io.BytesIO()
        np.save(buf, np.ascontiguousarray(grid.surface), allow_pickle=False)
        files[surface_path] = buf.getvalue()
        files[yaml_path] = yaml_text + (
            "# tnapf_sim: each occupied cell's mean beam end, (x, y) m from its centre, rows as the grid's\n"
            f"surface: {surface_path.name}\n"
        )
    return {path: data.encode() if isinstance(data, str) else data for path, data in files.items()}


def save_map(grid: OccupancyGrid, yaml_path: str | Path) -> None:
    """Write ``map.yaml`` and ``map.pgm`` whole or not at all."""
    write_files(map_files(grid, yaml_path))
