import re

import numpy as np
import pytest

from tnapf_sim.errors import InputFileError
from tnapf_sim.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from tnapf_sim.grid.rosmap import load_map, map_files, read_ros_map, save_map

YAML = (
    "image: m.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
)


def pgm(pixels: np.ndarray) -> bytes:
    h, w = pixels.shape
    return f"P5\n# a comment\n{w} {h}\n255\n".encode() + pixels.astype(np.uint8).tobytes()


def write_map(tmp_path, pixels, yaml_text=YAML, image=None):
    (tmp_path / "m.pgm").write_bytes(image if image is not None else pgm(pixels))
    (tmp_path / "m.yaml").write_text(yaml_text)
    return tmp_path / "m.yaml"


def test_round_trip_keeps_cells_geometry_and_row_order(tmp_path):
    rng = np.random.default_rng(0)
    cells = rng.choice(np.array([FREE, OCCUPIED, UNKNOWN], np.uint8), size=(7, 9))
    cells[0, 0] = OCCUPIED  # bottom-left cell
    grid = OccupancyGrid(cells, 0.05, (1.5, -2.0, 0.25))
    save_map(grid, tmp_path / "map.yaml")
    back = load_map(tmp_path / "map.yaml")
    assert np.array_equal(back.cells, grid.cells)
    assert back.origin == grid.origin and back.resolution == grid.resolution
    raw = (tmp_path / "map.pgm").read_bytes()
    body = np.frombuffer(raw[-63:], np.uint8).reshape(7, 9)
    assert body[-1, 0] == 0  # ROS images store the top row first: our row 0 is the last image row
    assert set(np.unique(body)) <= {0, 205, 254}


def test_trinary_thresholds_and_negate_follow_map_server(tmp_path):
    # occupancy p = (255 - v) / 255: 0 -> 1.0, 100 -> 0.61, 205 -> 0.196.., 220 -> 0.137, 254 -> 0.004
    pixels = np.array([[0, 100, 205, 220, 254]])
    m = read_ros_map(write_map(tmp_path, pixels))
    assert m.data.tolist() == [[100, -1, -1, 0, 0]]
    negated = read_ros_map(write_map(tmp_path, pixels, YAML.replace("negate: 0", "negate: 1")))
    # negate: p = v / 255 instead: 0, 0.39, 0.80, 0.86, 0.996
    assert negated.data.tolist() == [[0, -1, 100, 100, 100]]


def test_scale_and_raw_modes(tmp_path):
    pixels = np.array([[0, 128, 254, 60]])
    scale = read_ros_map(write_map(tmp_path, pixels, YAML + "mode: scale\n"))
    # 128 -> p 0.498: between the thresholds -> 1 + 98 * (0.498 - 0.196) / (0.65 - 0.196) = 66
    assert scale.data.tolist() == [[100, 66, 0, 100]]
    assert scale.to_grid().cells.tolist() == [[OCCUPIED, UNKNOWN, FREE, OCCUPIED]]
    raw = read_ros_map(write_map(tmp_path, np.array([[0, 100, 255, 70]]), YAML + "mode: raw\n"))
    assert raw.data.tolist() == [[0, 100, -1, 70]]
    assert raw.to_grid().cells.tolist() == [[FREE, OCCUPIED, UNKNOWN, OCCUPIED]]


def test_ascii_pgm_and_maxval(tmp_path):
    image = b"P2\n3 1\n15\n0 15 8\n"
    m = read_ros_map(write_map(tmp_path, None, image=image))
    assert m.data.tolist() == [[100, 0, -1]]


@pytest.mark.parametrize(
    ("yaml_edit", "image", "message"),
    [
        (None, b"", "map image not found"),
        (None, b"P6\n1 1\n255\n\x00\x00\x00", "not a PGM image (starts with b'P6"),
        (None, b"\x89PNG\r\n\x1a\n" + b"\x00" * 20, "not a PGM image (starts with b'\\x89PNG'"),
        (None, b"P5\n4 4\n255\n\x00\x00", "PGM data holds 2 bytes, the header promises 16"),
        (None, b"P5\n4 four\n255\n", "PGM header has non-numeric fields"),
        (None, b"P5\n2 1\n65535\n\x00\x00\x00\x00", "need 8-bit"),
        (
            ("free_thresh: 0.196", "free_thresh: 0.7"),
            None,
            "free_thresh: must be below occupied_thresh (0.65), got 0.7",
        ),
        (
            ("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
            None,
            "occupied_thresh: expected a number <= 1, got 1.5",
        ),
        (("negate: 0", "negate: 2"), None, "negate: expected 0 or 1, got 2"),
        (("origin: [-1.0, 2.0, 0.0]", "origin: [1, 2]"), None, "origin: expected an origin [x, y, yaw]"),
        (("resolution: 0.05\n", ""), None, "missing required key 'resolution'"),
        (("negate: 0", "negate: 0\nmodes: raw"), None, "unknown key 'modes'; did you mean 'mode'?"),
        (("negate: 0", "negate: 0\nmode: binary"), None, "mode: expected one of trinary, scale, raw"),
    ],
)
def test_bad_map_files_give_one_clear_line(tmp_path, yaml_edit, image, message):
    text = YAML.replace(*yaml_edit) if yaml_edit else YAML
    if image == b"":
        (tmp_path / "m.yaml").write_text(text)
        path = tmp_path / "m.yaml"
    else:
        path = write_map(tmp_path, np.zeros((2, 2)), text, image=image)
    with pytest.raises(InputFileError) as info:
        read_ros_map(path)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_map_files_are_written_whole_or_not_at_all(tmp_path):
    grid = OccupancyGrid(np.zeros((2, 2), np.uint8))
    blocker = tmp_path / "out"
    blocker.write_text("a file where the directory should be")
    with pytest.raises(Exception, match="cannot write"):
        save_map(grid, blocker / "map.yaml")
    assert blocker.read_text().startswith("a file")
    assert set(map_files(grid, tmp_path / "x.yaml")) == {tmp_path / "x.yaml", tmp_path / "x.pgm"}


def map_saver_files(folder, cells):
    """A map as ROS's map_saver writes it: its PGM header and values (254 free, 0 occupied at 65
    and above, 205 unknown) and its YAML, byte for byte as map_saver.cpp's format strings give."""
    height, width = cells.shape
    pixels = np.where(cells == -1, 205, np.where(cells >= 65, 0, 254)).astype(np.uint8)
    header = f"P5\n# CREATOR: map_saver.cpp {0.05:.3f} m/pix\n{width} {height}\n255\n".encode()
    (folder / "map.pgm").write_bytes(header + pixels[::-1].tobytes())  # first image row = top of the map
    (folder / "map.yaml").write_text(
        f"image: map.pgm\nresolution: {0.05:f}\norigin: [{-1.0:f}, {-2.5:f}, {0.0:f}]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n\n"
    )
    return folder / "map.yaml"


def saver_cells():
    rng = np.random.default_rng(4)
    return rng.choice(np.array([-1, 0, 100], np.int8), size=(23, 31), p=[0.2, 0.6, 0.2])


def test_a_map_saver_file_and_a_png_made_from_it_read_alike(tmp_path):
    from PIL import Image

    cells = saver_cells()
    grid = load_map(map_saver_files(tmp_path, cells))
    expected = np.where(cells == -1, UNKNOWN, np.where(cells == 100, OCCUPIED, FREE))
    assert (grid.cells == expected).all() and grid.resolution == 0.05 and grid.origin[:2] == (-1.0, -2.5)
    pixels = np.asarray(Image.open(tmp_path / "map.pgm"))
    variants = {
        "grey.png": Image.fromarray(pixels, "L"),
        "rgb.png": Image.fromarray(np.repeat(pixels[:, :, None], 3, axis=2), "RGB"),
        "map.bmp": Image.fromarray(pixels, "L"),
    }
    for name, image in variants.items():
        image.save(tmp_path / name)
        text = (tmp_path / "map.yaml").read_text().replace("image: map.pgm", f"image: {name}")
        (tmp_path / f"{name}.yaml").write_text(text)
        assert (load_map(tmp_path / f"{name}.yaml").cells == grid.cells).all(), name


def test_alpha_is_averaged_in_trinary_mode_and_marks_unknown_in_scale_mode(tmp_path):
    from PIL import Image

    # one row: a mid-grey pixel fully transparent, the same pixel opaque, and black opaque
    rgba = np.array([[[128, 128, 128, 0], [128, 128, 128, 255], [0, 0, 0, 255]]], np.uint8)
    Image.fromarray(rgba, "RGBA").save(tmp_path / "a.png")
    base = YAML.replace("image: m.pgm", "image: a.png")
    (tmp_path / "t.yaml").write_text(base)
    (tmp_path / "s.yaml").write_text(base + "mode: scale\n")
    trinary = read_ros_map(tmp_path / "t.yaml").data[0].tolist()
    scale = read_ros_map(tmp_path / "s.yaml").data[0].tolist()
    # trinary: the mean of R, G, B and A: (3 x 128 + 0) / 4 = 96 and (3 x 128 + 255) / 4 = 159.75,
    # occupancies 0.62 and 0.37, both between the thresholds: unknown
    assert trinary == [-1, -1, 100]
    # scale: alpha left out of the mean, occupancy 127 / 255 = 0.498, 1 + 98 x (0.498 - 0.196) /
    # (0.65 - 0.196) = 66.2 -> 66; unknown where the pixel is fully transparent
    assert scale == [-1, 66, 100]


def surface_grid():
    rng = np.random.default_rng(3)
    cells = rng.choice(np.array([FREE, OCCUPIED, UNKNOWN], np.uint8), size=(6, 8), p=[0.5, 0.3, 0.2])
    surface = np.full((6, 8, 2), np.nan, np.float32)
    seen = cells == OCCUPIED
    surface[seen] = rng.uniform(-0.025, 0.025, size=(int(seen.sum()), 2)).astype(np.float32)
    return OccupancyGrid(cells, 0.05, (0.5, -1.0, 0.0), surface=surface)


def test_surface_points_go_beside_the_map_and_come_back_bit_for_bit(tmp_path):
    grid = surface_grid()
    save_map(grid, tmp_path / "map.yaml")
    assert {p.name for p in tmp_path.iterdir()} == {"map.yaml", "map.pgm", "map.surface.npy"}
    text = (tmp_path / "map.yaml").read_text()
    assert text.endswith("surface: map.surface.npy\n")
    back = load_map(tmp_path / "map.yaml")
    assert np.array_equal(back.cells, grid.cells)
    assert back.surface.dtype == np.float32
    assert np.array_equal(back.surface, grid.surface, equal_nan=True)
    # the image and the keys map_server reads are what they were without the points
    plain = OccupancyGrid(grid.cells, grid.resolution, grid.origin)
    files = map_files(plain, tmp_path / "map.yaml")
    assert files[tmp_path / "map.pgm"] == (tmp_path / "map.pgm").read_bytes()
    assert text.startswith(files[tmp_path / "map.yaml"].decode())
    assert load_map(write_map(tmp_path, np.full((2, 2), 254))).surface is None


@pytest.mark.parametrize(
    ("points", "message"),
    [
        (None, "surface file not found (named by"),
        (b"not an array", "not a NumPy .npy file of surface points"),
        ("npz", "not a NumPy .npy file of surface points"),
        (np.zeros((5, 8, 2), np.float32), "surface must have shape (6, 8, 2)"),
        (np.zeros((6, 8, 2), np.int32), "must hold floating-point offsets, got dtype int32"),
        (np.full((6, 8, 2), 0.03, np.float32), "offsets must lie within their cells"),
        (np.array([{"a": 1}], dtype=object), "it holds Python objects, which are never unpickled"),
    ],
)
def test_a_bad_surface_file_is_one_line_naming_it(tmp_path, points, message):
    save_map(surface_grid(), tmp_path / "map.yaml")
    target = tmp_path / "map.surface.npy"
    if points is None:
        target.unlink()
    elif isinstance(points, bytes):
        target.write_bytes(points)
    elif isinstance(points, str):  # an .npz archive under the .npy name
        with target.open("wb") as f:
            np.savez(f, surface=surface_grid().surface)
    else:
        np.save(target, points, allow_pickle=True)
    with pytest.raises(InputFileError) as info:
        load_map(tmp_path / "map.yaml")
    text = str(info.value)
    assert message in text and str(target) in text and "\n" not in text


def test_a_surface_key_that_names_no_file_or_a_map_rescaled_by_hand_say_so(tmp_path):
    save_map(surface_grid(), tmp_path / "map.yaml")
    text = (tmp_path / "map.yaml").read_text()
    for key, message in (
        ("surface: ''", "surface: expected the name of a .npy file of surface points"),
        ("surface: .", "a folder, where"),
    ):
        (tmp_path / "map.yaml").write_text(text.replace("surface: map.surface.npy", key))
        with pytest.raises(InputFileError, match=re.escape(message)):
            load_map(tmp_path / "map.yaml")
    # the resolution halved by hand: the points saved at 0.05 m no longer fit their cells
    (tmp_path / "map.yaml").write_text(text.replace("resolution: 0.05", "resolution: 0.025"))
    with pytest.raises(InputFileError, match=r"a resolution of 0.025 m; were the points saved at another\?"):
        load_map(tmp_path / "map.yaml")
