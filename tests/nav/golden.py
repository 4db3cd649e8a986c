"""The golden corridor run and how a run is compared with it (shared by the regression tests)."""

import math

from tests.conftest import ROOT

GOLDEN = ROOT / "tests" / "golden" / "corridor_seed0.json"


def compare(actual, expected, path="metrics"):
    """Counts, flags and reasons exactly, floats to 1e-6 relative (in case another CPU rounds
    differently); both sides without wall-clock figures."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and set(actual) == set(expected), f"{path}: keys differ"
        for key in expected:
            compare(actual[key], expected[key], f"{path}.{key}")
    elif isinstance(expected, list):
        assert isinstance(actual, (list, tuple)) and len(actual) == len(expected), f"{path}: lengths differ"
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            compare(a, e, f"{path}[{i}]")
    elif isinstance(expected, float) and not isinstance(actual, bool):
        assert math.isclose(actual, expected, rel_tol=1e-6, abs_tol=1e-9), f"{path}: {actual} != {expected}"
    else:
        assert actual == expected, f"{path}: {actual!r} != {expected!r}"
