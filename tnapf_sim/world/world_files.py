"""Generated worlds as world files: written exactly (``load_world`` reads them back equal) and
kept in a cache, so a generated world named anywhere a world is named (``--world barn:17``, a
study spec, the gymnasium environment) resolves to a file like any other world.

Importing this module (the ``tnapf_sim.world`` package does) teaches ``resolve_world`` the names.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import TYPE_CHECKING

import tnapf_sim.world.spec as spec_module
from tnapf_sim.atomic import write_files
from tnapf_sim.errors import ConfigError
from tnapf_sim.world.spec import Box, Cylinder, Polygon, WorldSpec

if TYPE_CHECKING:
    from tnapf_sim.world.generate import WorldName


def _num(v: float) -> str:
    return repr(float(v))


def _pt(p: tuple[float, float]) -> str:
    return f"[{_num(p[0])}, {_num(p[1])}]"


def _obstacle_line(ob: Box | Cylinder | Polygon) -> str:
    name = f", name: {ob.name}" if ob.name else ""
    if isinstance(ob, Box):
        return (
            f"  - {{type: box, center: {_pt(ob.center)}, size: {_pt(ob.size)}, yaw: {_num(ob.yaw)}, "
            f"height: {_num(ob.height)}{name}}}"
        )
    if isinstance(ob, Cylinder):
        shape = f"type: cylinder, center: {_pt(ob.center)}, radius: {_num(ob.radius)}"
    else:
        shape = f"type: polygon, vertices: [{', '.join(_pt(v) for v in ob.vertices)}]"
    return f"  - {{{shape}, height: {_num(ob.height)}{name}}}"


def world_yaml(world: WorldSpec) -> str:
    """``world`` as a world file (floats written exactly, so it loads back equal)."""
    b = world.bounds
    quote = '"'
    lines = [
        f"# {world.description}" if world.description else "# a world file",
        f'name: "{world.name}"',
        f"description: {quote}{world.description.replace(quote, chr(39))}{quote}",
        f"bounds: {{x: [{_num(b.xmin)}, {_num(b.xmax)}], y: [{_num(b.ymin)}, {_num(b.ymax)}]}}",
        f"start: {{x: {_num(world.start.x)}, y: {_num(world.start.y)}, yaw: {_num(world.start.yaw)}}}",
        f"goal: {{x: {_num(world.goal.x)}, y: {_num(world.goal.y)}, yaw: {_num(world.goal.yaw)}}}",
    ]
    if world.walls:
        lines.append("walls:")
        for w in world.walls:
            pts = ", ".join(_pt(p) for p in w.points)
            closed = "true" if w.closed else "false"
            lines.append(
                f"  - {{points: [{pts}], thickness: {_num(w.thickness)}, height: {_num(w.height)}, "
                f"closed: {closed}}}"
            )
    if world.obstacles:
        lines.append("obstacles:")
        lines += [_obstacle_line(ob) for ob in world.obstacles]
    if world.doors:
        lines.append("doors:")
        for d in world.doors:
            lines.append(
                f"  - {{name: {d.name}, points: [{_pt(d.points[0])}, {_pt(d.points[1])}], "
                f"thickness: {_num(d.thickness)}, height: {_num(d.height)}}}"
            )
    if world.mapping_route:
        lines.append("mapping_route:")
        lines += [f"  - {_pt(p)}" for p in world.mapping_route]
    return "\n".join(lines) + "\n"


# -- the world cache: a generated world named anywhere is written once, then read as a file -------

#: Folder of generated world files: $TNAPF_WORLD_CACHE, else tnapf_sim/worlds in the user's cache.
CACHE_ENV = "TNAPF_WORLD_CACHE"
_SOURCES = (
    "generate.py",
    "families.py",
    "world_files.py",
    "spec.py",
    "geometry.py",
    "raster.py",
    "difficulty.py",
    # what decides which draw passes the checks: the robot's radii and the reachability test
    "../defaults.py",
    "../grid/moves.py",
    "../grid/occupancy.py",
)


def cache_dir() -> Path:
    """Where generated worlds are kept (see :data:`CACHE_ENV`)."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "tnapf_sim" / "worlds"


def _generator_stamp() -> str:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for name in _SOURCES:
        digest.update(name.encode() + b"\0" + (here / name).read_bytes() + b"\0")
    return digest.hexdigest()


def world_file(name: WorldName | str, folder: Path | None = None) -> Path:
    """The world file of a generated world, written (whole) on first use. Its file name carries
    a hash of the name and of the generator's sources, so an edited generator draws afresh.

    Raises:
        ConfigError: a bad name or a world none of whose draws passes the checks.
        TnapfError: the cache folder cannot be written.
    """
    # the generator (and scipy with it) is imported when a generated world is first asked for:
    # every command imports this module, few of them name a generated world
    from tnapf_sim.world.generate import generate, parse_name

    wname = parse_name(name) if isinstance(name, str) else name
    key = hashlib.sha256(f"{wname}\0{_generator_stamp()}".encode()).hexdigest()[:16]
    path = (folder or cache_dir()) / f"{wname.family}-{wname.seed}-{key}.yaml"
    if not path.is_file():
        text = world_yaml(generate(wname).world)
        # read back as a world file is read before it is kept: a world the parameters leave no
        # room for is refused by name here, not left in the cache to fail on every load
        import yaml

        from tnapf_sim.errors import InputFileError
        from tnapf_sim.yaml_reader import Node

        try:
            spec_module.parse_world(Node(yaml.safe_load(text), f"world {wname}", ""), wname.family)
        except InputFileError as exc:
            raise ConfigError(f"{exc}: its parameters leave no room for a valid world") from None
        write_files({path: text})
    return path


def world_names(entry: str | dict) -> list[str]:
    """A world axis entry as world names: a name stays itself; ``{barn: {seeds: 0-299, fill:
    0.25}}`` (seeds as :func:`parse_seeds` reads them, or a list; other keys are parameters)
    gives ``barn:0?fill=0.25`` ... ``barn:299?fill=0.25``.

    Raises:
        ConfigError: an unknown family or parameter, bad seeds, or another shape.
    """
    from tnapf_sim.world.generate import make_name, parse_seeds

    if isinstance(entry, str):
        return [entry]
    if not isinstance(entry, dict) or len(entry) != 1:
        raise ConfigError(f"world entry {entry!r}: expected a name or {{FAMILY: {{seeds: N-M, KEY: VALUE}}}}")
    ((family, spec),) = entry.items()
    if spec is not None and not isinstance(spec, dict):
        raise ConfigError(f"world entry {family}: expected {{seeds: N-M, KEY: VALUE}}, got {spec!r}")
    spec = dict(spec or {})
    seeds = spec.pop("seeds", None)
    if seeds is None:
        raise ConfigError(f"world entry {family}: expected a 'seeds' key (e.g. seeds: 0-299)")
    if isinstance(seeds, list):
        if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds):
            raise ConfigError(f"world entry {family}: seeds must be whole numbers >= 0, got {seeds!r}")
        listed = list(dict.fromkeys(seeds))
    elif isinstance(seeds, bool) or not isinstance(seeds, (int, str)):
        raise ConfigError(f"world entry {family}: seeds: expected N-M or a list of seeds, got {seeds!r}")
    else:
        listed = parse_seeds(str(seeds))
    return [str(make_name(str(family), s, spec)) for s in listed]


spec_module.generated_world_file = world_file
