"""The whole configuration of a navigation run, as one tree: what ``tnapf-sim run`` reads from
``--config`` (YAML, or a run's own metrics.json) and writes into metrics.json under ``config``."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tnapf_sim.config_tree import ConfigError, build
from tnapf_sim.experiments.table3 import DEFAULT_PLANNERS
from tnapf_sim.nav.config import NavConfig
from tnapf_sim.sim import SimConfig
from tnapf_sim.sim.faults import FaultsConfig
from tnapf_sim.slam import GmappingConfig
from tnapf_sim.world.names import names_world_file
from tnapf_sim.yaml_reader import read_data


@dataclass(frozen=True)
class RunConfig:
    """Everything a run depends on; the same tree gives the same metrics (timings apart).

    Attributes:
        world: a shipped world's name or a world file.
        seed / seeds: the first seed and how many runs (seed, seed + 1, ...).
        planners: registry names, one Table 3 row each.
        planner_options: planner name -> options over its defaults (and the rows' own, see
            experiments.table3.ROW_OPTIONS).
        map: a ROS map.yaml to plan on instead of mapping, or None.
        navigation / sim / slam: the cost grid, controller and drive; the simulator, robot and
            sensors; gmapping-lite.
        faults: sensor, wheel and odometry faults and the events of each drive
            (:mod:`tnapf_sim.sim.faults`); none by default.
    """

    world: str = "corridor"
    seed: int = 0
    seeds: int = 1
    planners: tuple[str, ...] = DEFAULT_PLANNERS
    planner_options: dict = field(default_factory=dict)
    map: str | None = None
    navigation: NavConfig = field(default_factory=NavConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    slam: GmappingConfig = field(default_factory=GmappingConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)

    def __post_init__(self) -> None:
        if self.seed < 0:
            raise ValueError(f"seed must be at least 0, got {self.seed}")
        if self.seeds < 1:
            raise ValueError(f"seeds must be at least 1, got {self.seeds}")
        if not self.planners or not all(isinstance(p, str) for p in self.planners):
            raise ValueError(f"planners must be a list of planner names, got {self.planners!r}")
        if not isinstance(self.planner_options, dict) or not all(
            isinstance(v, dict) for v in self.planner_options.values()
        ):
            raise ValueError("planner_options must map planner names to mappings of options")


def load_run_config(path: Path) -> RunConfig:
    """A RunConfig from a YAML file of its keys, or from the ``config`` of a run's metrics.json.

    Raises:
        ConfigError: one line naming the file and the key path.
        InputFileError: the file cannot be read or parsed (one line naming it).
    """
    data = read_data(path)
    if isinstance(data, dict) and "config" in data and "planners" in data and Path(path).suffix == ".json":
        data = data["config"]  # a run's metrics.json: repeat the run it records
    try:
        if data is not None and not isinstance(data, dict):
            raise ConfigError(f"expected a mapping of run settings, found {type(data).__name__}")
        data = dict(data or {})
        for key in ("world", "map"):
            if isinstance(data.get(key), str):
                data[key] = file_beside(data[key], Path(path).parent)
        return build(RunConfig, data, "config")
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def file_beside(text: str, folder: Path) -> str:
    """A relative file path written in a configuration file, read from the file's own folder, as
    configuration files' paths are; one that is not there but is in the current folder (a
    metrics.json written before runs recorded absolute paths, read where that run was started)
    is kept as it is."""
    if not names_world_file(text) or Path(text).is_absolute():
        return text
    beside = folder / text
    if beside.exists() or not Path(text).exists():
        return str(beside)
    return text
