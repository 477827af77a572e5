"""Keep the memory a frame frees for the next frame.

The reference renderer allocates and frees some hundred megabytes of numpy temporaries a frame.
glibc's defaults hand a large freed block back to the kernel (a block over the mmap threshold, or
the top of the heap past the trim threshold), and the next frame faults it in again page by page,
zeroed: about a fifth to a third of a frame's time, measured (BENCHMARKS.md). A process that renders
frame after frame (a render worker, the CLI, the benchmarks) asks glibc to serve large blocks from
the heap and keep freed memory; its resident size then stays near its peak frame's, which the render
worker's memory limit already bounds. Elsewhere (not glibc) this does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util

# mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD = -1
_M_TOP_PAD = -2
_M_MMAP_THRESHOLD = -3
_MMAP_THRESHOLD_MAX = 32 << 20  # glibc's largest mmap threshold on 64-bit (HEAP_MAX_SIZE / 2)
_TOP_PAD = 256 << 20


def keep_freed_memory() -> bool:
    """Tune glibc's allocator for repeated frames; True where it took (glibc), False elsewhere."""
    name = ctypes.util.find_library("c")
    if name is None:
        return False
    try:
        mallopt = ctypes.CDLL(name).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    return all(mallopt(param, value) == 1 for param, value in (
        (_M_MMAP_THRESHOLD, _MMAP_THRESHOLD_MAX), (_M_TRIM_THRESHOLD, 2**31 - 1), (_M_TOP_PAD, _TOP_PAD)))
