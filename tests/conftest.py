from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: The Moving AI files the tests use, shipped with them (see tests/data/movingai/README.md).
MOVINGAI = ROOT / "tests" / "data" / "movingai"


@pytest.fixture(scope="session")
def movingai_dir() -> Path:
    if not MOVINGAI.is_dir():
        pytest.fail(f"Moving AI benchmark data expected at {MOVINGAI}")
    return MOVINGAI
