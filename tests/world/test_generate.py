"""Generated worlds: BARN's automaton, the names, the checks, the redraws and the world files."""

from dataclasses import replace

import numpy as np
import pytest

from tnapf_sim.defaults import KOBUKI_RADIUS
from tnapf_sim.errors import ConfigError, InputFileError
from tnapf_sim.grid import is_reachable
from tnapf_sim.world import load_world, rasterize, resolve_world
from tnapf_sim.world.families import cellular_automaton, smooth
from tnapf_sim.world.generate import (
    FAMILIES,
    MAX_DRAWS,
    ROUTE_CLEARANCE,
    generate,
    is_generated,
    parse_name,
    parse_seeds,
)
from tnapf_sim.world.spec import Box, Cylinder, available_worlds
from tnapf_sim.world.world_files import world_file, world_names, world_yaml

NAMES = ["barn:0", "barn:1?fill=0.15&smooth_iter=2", "rooms:0", "rooms:1?rooms_per_side=2", "clutter:0"]


@pytest.fixture(scope="module")
def made():
    return {name: generate(name) for name in NAMES}


def test_smoothing_follows_barns_rule():
    cells = np.zeros((7, 7), dtype=bool)
    cells[0, :] = cells[-1, :] = True
    cells[3, 3] = True  # alone: 0 filled neighbours, empties
    cells[2, 0] = cells[2, 1] = cells[3, 0] = cells[4, 0] = cells[4, 1] = True  # (3, 1) has 5
    out = smooth(cells)
    assert not out[3, 3]
    assert out[3, 1]  # filled from 5 neighbours (and (3, 0) keeps 4 of its 5 neighbours)
    assert out[0, :].all() and out[-1, :].all()
    # (1, 3): 3 filled neighbours, all in the wall row above: 2-4 keeps its state (empty)
    assert not out[1, 3]


def test_automaton_keeps_its_walls_and_draws_from_the_generator():
    a = cellular_automaton(30, 30, 0.2, 4, np.random.default_rng(5))
    b = cellular_automaton(30, 30, 0.2, 4, np.random.default_rng(5))
    assert a.shape == (30, 30) and a[0].all() and a[-1].all()
    assert (a == b).all()
    assert not cellular_automaton(30, 30, 0.0, 3, np.random.default_rng(5))[1:-1].any()


def test_names_are_canonical_and_checked():
    assert str(parse_name("barn:17")) == "barn:17"
    assert str(parse_name("barn:17?fill=0.2")) == "barn:17"  # the default: the same world
    assert str(parse_name("barn:17?smooth_iter=3&fill=0.25")) == "barn:17?fill=0.25&smooth_iter=3"
    assert parse_name("rooms:2?rooms_per_side=4").values["rooms_per_side"] == 4
    assert is_generated("barn:3") and not is_generated("corridor") and not is_generated("a/b:c.yaml")
    for text, message in (
        ("bran:1", "unknown world family 'bran'.*did you mean 'barn'"),
        ("barn:one", "SEED a non-negative integer"),
        ("barn:-1", "seed must be a non-negative integer"),
        ("barn:1?fil=0.3", "unknown parameter 'fil'.*did you mean 'fill'"),
        ("barn:1?fill=2", r"'fill' must lie in \[0, 0.6\]"),
        ("barn:1?smooth_iter=2.5", "'smooth_iter' must be an integer"),
        ("barn:1?fill", "should be KEY=VALUE"),
    ):
        with pytest.raises(ConfigError, match=message):
            parse_name(text)
    with pytest.raises(InputFileError, match="generated: barn:SEED"):
        resolve_world("nowhere")


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("clutter:1?box_min=0.9", "world clutter: box_min 0.9 is more than box_max 0.8"),
        ("clutter:1?pillar_min=0.3", "world clutter: pillar_min 0.3 is more than pillar_max 0.25"),
        ("clutter:1?width=2&box_max=3", "an obstacle up to 4.24 m across does not fit in the 1.8 m"),
        ("rooms:1?min_room_width=5", "rooms_per_side 3 x min_room_width 5 m is more than the 7.8 m"),
        ("rooms:1?door_width=3", "door_width 3 m does not fit in a room of min_room_width 1.5 m"),
        ("rooms:1?height=3&corridor_width=2", "leaves rooms 0.40 m deep"),
    ],
)
def test_parameters_that_cannot_go_together_are_refused_by_name(name, message):
    # each within its own bounds, together they leave no room (numpy's "high - low < 0" before,
    # or a world file with walls outside its bounds)
    with pytest.raises(ConfigError, match=message):
        parse_name(name)


def test_rules_bind_only_what_the_world_uses():
    # no boxes, so no box sizes to draw; one room a side, so no doorways between rooms
    assert parse_name("clutter:1?box_min=0.9&boxes=0").values["boxes"] == 0
    assert parse_name("rooms:1?rooms_per_side=1&height=3").values["height"] == 3


def test_a_generated_world_that_is_no_valid_world_is_not_kept(tmp_path, monkeypatch):
    import tnapf_sim.world.generate as gen

    corridor = load_world(resolve_world("corridor"))
    broken = replace(corridor, bounds=replace(corridor.bounds, xmax=2.0))  # walls past x = 2
    monkeypatch.setattr(gen, "generate", lambda name: type("Drawn", (), {"world": broken})())
    with pytest.raises(ConfigError, match=r"^world rooms:3: .*outside the bounds.*leave no room"):
        world_file("rooms:3", folder=tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_seed_ranges():
    assert parse_seeds("0-3,7,2") == [0, 1, 2, 3, 7]
    assert parse_seeds("5") == [5]
    with pytest.raises(ConfigError, match="more than 100000 worlds"):
        parse_seeds("0-1000000")
    for bad in ("3-1", "x", "1-", "-2"):
        with pytest.raises(ConfigError, match="seeds"):
            parse_seeds(bad)


def test_a_world_axis_entry_expands_to_names():
    assert world_names("corridor") == ["corridor"]
    assert world_names({"barn": {"seeds": "0-2", "fill": 0.25}}) == [
        "barn:0?fill=0.25",
        "barn:1?fill=0.25",
        "barn:2?fill=0.25",
    ]
    assert world_names({"rooms": {"seeds": [4, 9]}}) == ["rooms:4", "rooms:9"]
    with pytest.raises(ConfigError, match="'seeds' key"):
        world_names({"barn": {"fill": 0.2}})


def test_same_name_same_world_other_seed_other_world(made):
    again = generate("barn:0")
    assert again.world == made["barn:0"].world and world_yaml(again.world) == world_yaml(made["barn:0"].world)
    assert generate("barn:2").world != made["barn:0"].world


def test_redraws_are_counted_and_explained(made):
    # deterministic: barn:0's first two draws leave no way 0.3 m clear through the field
    g = made["barn:0"]
    assert g.draws == 2 and g.rejected == ("no mapping route keeps 0.3 m clear",) * 2
    assert "(draw 2)" in g.world.description
    for g in made.values():
        assert 0 <= g.draws < MAX_DRAWS and len(g.rejected) == g.draws


@pytest.mark.parametrize("name", NAMES)
def test_generated_world_passes_the_shipped_worlds_checks(made, name):
    """The same checks as tests/world/test_raster.py runs on the shipped worlds, done here
    independently: the robot's raster, 4-connectivity, and 101 samples per leg."""
    w = made[name].world
    inflated = rasterize(w, resolution=0.05).inflate(KOBUKI_RADIUS)
    start = inflated.world_to_cell(w.start.x, w.start.y)
    goal = inflated.world_to_cell(w.goal.x, w.goal.y)
    assert is_reachable(inflated.blocked(), start, goal)
    points = [(w.start.x, w.start.y), *w.mapping_route]
    assert points[-1] == pytest.approx((w.goal.x, w.goal.y))
    cells = [inflated.world_to_cell(x, y) for x, y in points]
    assert all(is_reachable(inflated.blocked(), a, b) for a, b in zip(cells, cells[1:], strict=False))
    for (ax, ay), (bx, by) in zip(points, points[1:], strict=False):
        for t in np.linspace(0.0, 1.0, 101):
            assert w.clearance(ax + t * (bx - ax), ay + t * (by - ay)) >= ROUTE_CLEARANCE - 1e-9


def test_families_build_what_they_say(made):
    barn = made["barn:1?fill=0.15&smooth_iter=2"].world
    assert barn.bounds.width == pytest.approx(30 * 0.15 + 2 * 1.0)
    assert barn.bounds.height == pytest.approx(4.5)
    assert barn.obstacles and all(isinstance(o, Cylinder) and o.radius == 0.075 for o in barn.obstacles)
    assert barn.start.x < 1.0 < 5.5 < barn.goal.x
    clutter = made["clutter:0"].world
    kinds = {type(o) for o in clutter.obstacles}
    assert kinds == {Box, Cylinder} and len(clutter.obstacles) <= 16
    rooms = made["rooms:0"].world
    assert len([d for d in rooms.doors if d.name.count("_") == 2]) == 6  # one per room onto the corridor


def test_closing_every_door_shuts_the_start_room(made):
    w = made["rooms:1?rooms_per_side=2"].world
    shut = w.with_obstacles(tuple(d.panel() for d in w.doors))
    inflated = rasterize(shut, resolution=0.05).inflate(KOBUKI_RADIUS)
    start = inflated.world_to_cell(w.start.x, w.start.y)
    goal = inflated.world_to_cell(w.goal.x, w.goal.y)
    assert not is_reachable(inflated.blocked(), start, goal)


@pytest.mark.parametrize("name", [*NAMES, *available_worlds()])
def test_world_file_loads_back_equal(made, tmp_path, name):
    world = made[name].world if name in made else load_world(resolve_world(name))
    path = tmp_path / "w.yaml"
    path.write_text(world_yaml(world))
    assert load_world(path) == replace(world, source=str(path))


def test_names_resolve_through_the_world_cache(made, tmp_path, monkeypatch):
    monkeypatch.setenv("TNAPF_WORLD_CACHE", str(tmp_path))
    path = resolve_world("clutter:0")
    assert path.parent == tmp_path and path.name.startswith("clutter-0-")
    assert load_world(path) == replace(made["clutter:0"].world, source=str(path))
    stamp = path.stat().st_mtime_ns
    again = resolve_world("clutter:0?boxes=8")  # the default written out: the same world
    assert again == path and path.stat().st_mtime_ns == stamp  # found, not written again
    assert world_file("clutter:0", folder=tmp_path / "other").parent == tmp_path / "other"


def test_every_family_documents_its_parameters():
    for family in FAMILIES.values():
        assert family.params and all(p.doc and p.low <= p.default <= p.high for p in family.params.values())


def test_the_docs_name_every_family_and_parameter():
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "docs" / "worlds.md").read_text()
    for family in FAMILIES.values():
        assert f"| `{family.name}` |" in page
        for key in family.params:
            assert f"`{key}`" in page, (family.name, key)
