"""The layers of the design guide, checked two ways: on the source (who imports whom, for every
module of the package) and in a fresh interpreter (the lower layers import with the simulator,
gymnasium and matplotlib absent)."""

import ast
import subprocess
import sys

import pytest

from tests.conftest import ROOT

PACKAGE = ROOT / "tnapf_sim"

#: Every package and top-level module, by layer; a module may import its own layer and those below.
LAYERS = [
    ("values", {"", "types", "errors", "yaml_reader", "config_tree", "defaults", "atomic", "resources"}),
    ("grid", {"grid", "world"}),
    ("algorithms", {"planning", "slam", "control", "localization"}),
    ("simulator", {"sim"}),
    ("orchestration", {"nav", "experiments", "sweep"}),
    ("faces", {"cli", "envs", "viz", "logs", "run", "table1", "mapping", "movingai", "report"}),
]
RANK = {unit: rank for rank, (_, units) in enumerate(LAYERS) for unit in units}
#: Third-party packages only one part of the package may import.
CONFINED = {
    "pybullet": {"sim"},
    "gymnasium": {"envs"},
    "matplotlib": {"viz"},
    "dask": {"sweep"},
    "distributed": {"sweep"},
    "pyarrow": {"sweep"},
    "mcap": {"logs"},
    "mcap_ros2": {"logs"},
    "rosbags": {"logs"},
}
SOURCES = sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def unit_of(module: str) -> str:
    """The layer unit of a dotted tnapf_sim module name: its first part below the package."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def source_unit(path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 else ("" if rel.stem == "__init__" else rel.stem)


def imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module
            if node.module == "tnapf_sim":  # from tnapf_sim import envs: a submodule
                yield from (f"tnapf_sim.{a.name}" for a in node.names)


def test_every_package_and_top_level_module_has_a_layer():
    units = {source_unit(p) for p in SOURCES}
    assert units <= set(RANK), f"no layer for {sorted(units - set(RANK))}"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_run_down_the_layers_only(path):
    unit = source_unit(path)
    for name in imports(path):
        root = name.split(".")[0]
        if root in CONFINED:
            assert unit in CONFINED[root], (
                f"{path.relative_to(PACKAGE)} imports {name}; only {CONFINED[root]} may"
            )
        if root == "tnapf_sim":
            target = unit_of(name)
            if target in RANK:
                assert RANK[target] <= RANK[unit], (
                    f"{path.relative_to(PACKAGE)} ({LAYERS[RANK[unit]][0]}) imports {name} "
                    f"({LAYERS[RANK[target]][0]})"
                )


LOWER = [
    ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
    for p in SOURCES
    if RANK[source_unit(p)] <= RANK["planning"]
]

BLOCKER = """
import importlib.abc, sys
BLOCKED = {"pybullet", "pybullet_data", "gymnasium", "matplotlib"}
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ImportError(f"{name} is blocked in this test")
        return None
sys.meta_path.insert(0, Block())
"""


def test_the_lower_layers_import_without_the_simulator_gymnasium_or_matplotlib():
    assert "tnapf_sim.planning.planners" in LOWER and "tnapf_sim.grid.occupancy" in LOWER
    code = (
        BLOCKER
        + "".join(f"import {m}\n" for m in LOWER)
        + (
            "import tnapf_sim\n"
            "tnapf_sim.plan, tnapf_sim.OccupancyGrid\n"
            "import tnapf_sim.experiments.table3, tnapf_sim.experiments.table1\n"
            "print(len(sys.modules))\n"
        )
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr


def test_import_tnapf_sim_alone_loads_no_heavy_package():
    heavy = ("gymnasium", "pybullet", "matplotlib", "numba", "scipy")
    code = f"import sys, tnapf_sim, tnapf_sim.types\nprint(sorted(m for m in {heavy} if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 0 and done.stdout.strip() == "[]", done.stdout + done.stderr
