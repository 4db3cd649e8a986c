from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MOVINGAI = ROOT.parent / "shared" / "data" / "movingai"


@pytest.fixture(scope="session")
def movingai_dir() -> Path:
    if not MOVINGAI.is_dir():
        pytest.fail(f"Moving AI benchmark data expected at {MOVINGAI}")
    return MOVINGAI
