"""The layering rules of the design guide, checked on the source: who may import what."""

import ast

import pytest

from tests.conftest import ROOT

PACKAGE = ROOT / "tnapf_sim"

#: third-party module -> the only package directories allowed to import it
CONFINED = {"pybullet": ("sim",), "gymnasium": ("envs",), "matplotlib": ("viz",)}
#: the pure layers: they must not import the simulator, orchestration or faces
PURE = ("grid", "planning", "slam", "control", "localization", "world")
HIGHER = ("tnapf_sim.sim", "tnapf_sim.nav", "tnapf_sim.experiments", "tnapf_sim.envs", "tnapf_sim.viz")


def imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module


SOURCES = sorted(PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_respect_the_layers(path):
    rel = path.relative_to(PACKAGE)
    top = rel.parts[0] if len(rel.parts) > 1 else ""
    for name in imports(path):
        root = name.split(".")[0]
        if root in CONFINED:
            assert top in CONFINED[root], f"{rel} imports {name}; only {CONFINED[root]} may"
        if top in PURE:
            assert not name.startswith(HIGHER), f"{rel} (pure layer {top}) imports {name}"
