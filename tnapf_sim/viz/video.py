"""Writing frames to MP4 (imageio-ffmpeg's own ffmpeg) or GIF, whole or not at all."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from tnapf_sim.errors import TnapfError

FORMATS = (".mp4", ".gif")


class VideoWriter:
    """Frames go to a temporary file beside the target; :meth:`close` renames it into place,
    :meth:`abort` deletes it, so a failed run leaves no half-written video."""

    def __init__(self, path: str | Path, fps: int) -> None:
        self.path = Path(path)
        self.fps = fps
        suffix = self.path.suffix.lower()
        if suffix not in FORMATS:
            raise TnapfError(
                f"{self.path}: cannot record to {suffix or 'a file without extension'}; use .mp4 or .gif"
            )
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{self.path.stem}.", suffix=suffix, dir=self.path.parent)
            os.close(fd)
        except OSError as exc:
            raise TnapfError(f"cannot write {self.path}: {exc.strerror or exc}") from None
        self._tmp = Path(tmp)
        self._frames: list[np.ndarray] = []  # GIFs are written in one go
        self._writer = None
        if suffix == ".mp4":
            import imageio.v2 as iio

            self._writer = iio.get_writer(self._tmp, fps=fps, codec="libx264", quality=6, macro_block_size=16)
        self.frames = 0

    def append(self, frame: np.ndarray) -> None:
        if self._writer is not None:
            self._writer.append_data(frame)
        else:
            self._frames.append(frame)
        self.frames += 1

    def close(self) -> None:
        try:
            if self._writer is not None:
                self._writer.close()
            else:
                import imageio.v3 as iio

                if not self._frames:
                    raise TnapfError(f"{self.path}: no frames were recorded")
                iio.imwrite(self._tmp, np.stack(self._frames), duration=1000 / self.fps, loop=0)
            from tnapf_sim.atomic import _FILE_MODE

            os.chmod(self._tmp, _FILE_MODE)
            os.replace(self._tmp, self.path)
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        if self._writer is not None:
            try:
                self._writer.close()
            except Exception:  # noqa: BLE001 - the file is being thrown away anyway
                pass
            self._writer = None
        self._tmp.unlink(missing_ok=True)
