"""Scratch memory a search kernel keeps between calls, as Nav2's NavFn keeps its arrays while the
costmap's size does not change.

A kernel that allocated its scratch arrays on every call paid for them on big maps: the C library
hands blocks this large back to the system when they are freed, so every call faulted its pages
in again (about 1 us a 4 KiB page on the two-core machine: 2.3 ms of a two-cell query on a
1024 x 1024 map, against 0.6 ms for pyastar2d's whole call). One byte buffer per kernel and
thread, carved into typed views by the kernel, is faulted in once.

The buffer is allocated by numba, not numpy: numpy asks the kernel for transparent huge pages on
arrays this large, and a search touches a fresh buffer sparsely, so each cell it touched first
had 2 MiB zeroed (14 ms for a 116 MiB buffer touched once every 64 KiB, against 2 ms in 4 KiB
pages).
"""

from __future__ import annotations

import threading

import numpy as np
from numba import njit

_local = threading.local()

#: A buffer more than this many times what a call needs is given back and a smaller one taken, so
#: one plan on a big map does not keep its memory for every small plan after it.
_SHRINK = 4


@njit(cache=True)
def _allocate(nbytes):
    return np.empty(nbytes, np.uint8)


def buffer(kernel: str, nbytes: int) -> np.ndarray:
    """A uint8 buffer of at least ``nbytes`` for ``kernel``, this thread's own (a kernel runs to the
    end before its thread can call it again, so one buffer per kernel and thread is never shared).
    Its contents are whatever the last call left."""
    held = getattr(_local, "buffers", None)
    if held is None:
        held = _local.buffers = {}
    buf = held.get(kernel)
    if buf is None or buf.size < nbytes or buf.size > _SHRINK * max(nbytes, 1 << 16):
        held.pop(kernel, None)  # the old one goes before the new one is taken
        buf = held[kernel] = _allocate(max(nbytes, 1 << 16))
    return buf


def release() -> None:
    """Gives back every buffer this thread holds (for a long-lived process done with big maps)."""
    getattr(_local, "buffers", {}).clear()
