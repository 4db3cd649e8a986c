"""numba's on-disk cache for the planning kernels, keyed on the content of every kernel file.

Why: numba's ``cache=True`` checks a cached kernel only against its own source file. A helper
inlined from another file (``_kernels_common.diagonal_allowed``), a constant from another file
(``_kernel_codes.N_COUNTERS``, ``grid.moves.DIRECTIONS``) or a kernel called from another file is
compiled into the cached machine code, so after an edit of that other file numba would load the
old code, silently.

The scheme: every cached function defined in ``tnapf_sim/planning/`` gets a cache locator whose
*source stamp* is one SHA-256 over the content of all :func:`kernel_sources` (every private
``_*.py`` module of the package, which is where all compiled code and its constants live, plus
the few modules of other packages they import: :data:`EXTERNAL_SOURCES`). numba stores the stamp
in each function's index file (``__pycache__/<module>.<function>-<line>.py311.nbi``, or under
``NUMBA_CACHE_DIR``) and recompiles a function whose stamp differs. So:

- an edit of any kernel file recompiles every planning kernel: a stale kernel cannot be loaded;
- with nothing changed the stamp is the same and the cache stays warm across runs (CI, the test
  suite's one warm-up before its workers start); a checkout that only touches modification times
  keeps it warm too, the stamp being a content hash;
- public modules (``planners.py``, ``base.py``, ...) hold no compiled code and are not hashed, so
  editing them costs no recompilation. ``tests/planning/test_kernel_cache.py`` checks that every
  compiled function lives in a hashed module and that the hashed set is closed under imports.

The locator is installed by :func:`key_cache_on_content`, called from the package's
``__init__`` before any kernel module is imported (a submodule import always runs the package's
``__init__`` first). It is placed first in numba's list of locators, answers only for functions
defined in the directories it was given and otherwise wraps the locator numba would have chosen
(``NUMBA_CACHE_DIR`` or ``__pycache__``), changing only the stamp. ``NUMBA_CACHE_LOCATOR_CLASSES``
set in the environment replaces numba's list and so bypasses this scheme.
"""

from __future__ import annotations

from pathlib import Path

from tnapf_sim.kernel_cache import key_cache_on_content

PACKAGE_DIR = Path(__file__).resolve().parent
#: Modules outside planning/ whose values the kernels compile in (``DIRECTIONS``, the corner codes).
EXTERNAL_SOURCES = (PACKAGE_DIR.parent / "grid" / "moves.py",)


def kernel_sources() -> list[Path]:
    """The files the planning kernels are compiled from: planning's private modules and
    :data:`EXTERNAL_SOURCES`, sorted."""
    own = [p for p in PACKAGE_DIR.glob("_*.py") if p.name != "__init__.py"]
    return sorted(own) + list(EXTERNAL_SOURCES)


def install() -> str:
    """Key the planning kernels' cache on :func:`kernel_sources` (idempotent)."""
    return key_cache_on_content(PACKAGE_DIR, kernel_sources())
