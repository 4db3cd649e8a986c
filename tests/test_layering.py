"""The layers of the design guide, checked two ways: on the source (who imports whom, for every
module of the package) and in a fresh interpreter (the lower layers import with the simulator,
gymnasium and matplotlib absent)."""

import ast
import subprocess
import sys

import pytest

from tests.conftest import ROOT

PACKAGE = ROOT / "tnapf_sim"

#: Every package and top-level module, by rank, bottom to top; a module may import its own rank
#: and those below (the design guide's layers: nav, sweep and experiments each a rank of its own).
LAYERS = [
    ("values", {"", "types", "errors", "yaml_reader", "config_tree", "defaults", "atomic", "resources",
                "plugins", "stats", "kernel_cache"}),
    ("grid, world, control", {"grid", "world", "control"}),
    ("algorithms and simulator", {"planning", "localization", "slam", "sim", "precompile"}),
    ("navigation", {"nav"}),
    ("sweep engine", {"sweep"}),
    ("experiments", {"experiments"}),
    ("logs and figures", {"logs", "viz"}),
    ("faces", {"cli", "envs", "run", "table1", "mapping", "movingai", "report"}),
]  # fmt: skip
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
    """Every module name ``path`` imports, at the top, inside functions or for type checkers
    only (a cycle through ``if TYPE_CHECKING:`` is a cycle still); ``from a import b`` gives
    ``a`` and ``a.b`` (b may be a module)."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module
            if node.module.split(".")[0] == "tnapf_sim":
                yield from (f"{node.module}.{a.name}" for a in node.names)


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


def module_name(path) -> str:
    return ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")


MODULES = {module_name(p): p for p in SOURCES}


def internal_imports(path) -> set[str]:
    """The package's modules ``path`` imports, anywhere in it (inside functions too): a name
    that is a package's attribute rather than a module counts as the package."""
    out = set()
    for name in imports(path):
        while name and name not in MODULES:
            name = name.rpartition(".")[0]
        if name.startswith("tnapf_sim") and name != module_name(path):
            out.add(name)
    return out


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import cycles of ``graph`` (module -> modules it imports): its strongly connected
    components of more than one module, by Tarjan's algorithm."""
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):  # recursion depth is bounded by the module count (about 150)
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return cycles


def test_the_cycle_check_finds_cycles_and_only_cycles(tmp_path):
    assert find_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert find_cycles({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []
    # an import inside a function is an import
    path = tmp_path / "m.py"
    path.write_text("def f():\n    from tnapf_sim.nav import pipeline\n")
    assert "tnapf_sim.nav.pipeline" in set(imports(path))


def test_no_module_imports_itself_through_others():
    graph = {m: internal_imports(p) for m, p in MODULES.items()}
    cycles = find_cycles(graph)
    assert not cycles, f"import cycles: {cycles}"


LOWER = [
    ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
    for p in SOURCES
    if RANK[source_unit(p)] <= RANK["planning"] and source_unit(p) != "sim"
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
