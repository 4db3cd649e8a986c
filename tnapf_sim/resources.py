"""Locate the shipped data directories (robots/, worlds/, campaigns/) in a checkout and in an
installed wheel."""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """Return the directory of shipped data called ``name`` ("robots", "worlds" or "campaigns").

    A wheel carries the data inside the package (``tnapf_sim/_data``); a source checkout or an
    editable install has it at the repository's top level. The top level is only trusted when it
    is this project's checkout: in site-packages a sibling ``worlds/`` may belong to anything.
    """
    if name not in ("robots", "worlds", "campaigns"):
        raise ValueError(f"unknown data directory {name!r}; expected 'robots', 'worlds' or 'campaigns'")
    packaged = _PACKAGE_DIR / "_data" / name
    if packaged.is_dir():
        return packaged
    checkout = _PACKAGE_DIR.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / name).is_dir():
        return checkout / name
    raise FileNotFoundError(f"data directory {name!r} not found next to or inside {_PACKAGE_DIR}")
