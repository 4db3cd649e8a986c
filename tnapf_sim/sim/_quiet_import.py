"""Import pybullet without its build-time banner.

pybullet writes "pybullet build time: ..." to stderr from C when first imported, which would stand
before a CLI's one-line error message. The descriptor is pointed at /dev/null for the import only;
where stderr has no descriptor (captured by a test runner), the import happens as is.
"""

from __future__ import annotations

import os
import sys


def import_pybullet_quietly() -> None:
    if "pybullet" in sys.modules:
        return
    try:
        fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        import pybullet  # noqa: F401

        return
    sys.stderr.flush()
    saved = os.dup(fd)
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, fd)
            import pybullet  # noqa: F401
        finally:
            os.close(devnull)
    finally:
        os.dup2(saved, fd)
        os.close(saved)


import_pybullet_quietly()
