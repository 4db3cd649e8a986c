"""Write output files whole or not at all: temporary names first, renamed only when all are done."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from pathlib import Path

from tnapf_sim.errors import TnapfError


def _default_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


_FILE_MODE = _default_mode()


def write_files(files: Mapping[str | Path, bytes | str]) -> None:
    """Write every file to a temporary sibling, then rename them all into place.

    Raises:
        TnapfError: a directory cannot be created or written; nothing is left behind.
    """
    staged: list[tuple[str, Path]] = []
    try:
        for path, data in files.items():
            path = Path(path)
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            except OSError as exc:
                raise TnapfError(f"cannot write {path}: {exc.strerror or exc}") from None
            staged.append((tmp, path))
            with os.fdopen(fd, "wb") as fh:
                fh.write(data.encode() if isinstance(data, str) else data)
            os.chmod(tmp, _FILE_MODE)  # mkstemp makes files private; outputs are ordinary files
        for tmp, path in staged:
            os.replace(tmp, path)
        staged.clear()
    finally:
        for tmp, _ in staged:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
