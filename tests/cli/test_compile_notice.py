"""The one line `tnapf-sim run` prints before it compiles: when numba's cache holds no kernel of a
package under its current content stamp."""

import os
import pickle
from pathlib import Path

import numba

from tnapf_sim.kernel_cache import (
    ContentKeyedLocator,
    _magic_tuple,
    key_cache_on_content,
    uncompiled_directories,
)


def _index(path, stamp, version=numba.__version__, magic=None):
    """An index as numba writes it: its version, then (stamp, {(signature, target, code hashes):
    the kernel's file})."""
    key = ((), _magic_tuple() if magic is None else magic, ("code", "closure"))
    with open(path, "wb") as f:
        pickle.dump(version, f, protocol=-1)
        f.write(pickle.dumps((stamp, {key: path.with_suffix(".1.nbc").name}), protocol=-1))


def test_a_package_is_uncompiled_until_its_cache_holds_a_kernel_of_its_current_content(tmp_path, monkeypatch):
    monkeypatch.setattr(ContentKeyedLocator, "stamps", {})
    monkeypatch.setattr(ContentKeyedLocator, "sources", {})
    source = tmp_path / "_kernel.py"
    source.write_text("from numba import njit\n\n@njit(cache=True)\ndef f():\n    return 1\n")
    stamp = key_cache_on_content(tmp_path, [source])
    tmp_path = Path(os.path.realpath(tmp_path))
    assert uncompiled_directories() == [tmp_path]  # nothing cached yet
    cache = tmp_path / "__pycache__"
    cache.mkdir(exist_ok=True)
    _index(cache / "_kernel.f-4.py311.nbi", "a stamp of other content")
    _index(cache / "_kernel.g-9.py311.nbi", stamp, version="0.0.0")  # another numba's
    other_cpu = ("x86_64-unknown-linux-gnu", "another-cpu", "+avx")
    _index(cache / "_kernel.k-15.py311.nbi", stamp, magic=other_cpu)  # a wheel built elsewhere
    (cache / "_kernel.h-12.py311.nbi").write_bytes(b"not a pickle")
    assert uncompiled_directories() == [tmp_path]
    _index(cache / "_kernel.f-4.py311.nbi", stamp)
    assert uncompiled_directories() == []
    source.write_text(source.read_text() + "# edited\n")  # a new stamp: all stale again
    key_cache_on_content(tmp_path, [source])
    assert uncompiled_directories() == [tmp_path]
