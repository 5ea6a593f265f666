"""Hand freed heap memory back to the operating system before a large allocation.

glibc keeps freed blocks below its mmap threshold (up to 32 MB) in the
process's heap; a build that frees many such temporaries and then makes one
large array peaks with both.  ``malloc_trim(0)`` returns the free heap (dask
distributed trims its workers the same way).  Elsewhere this is a no-op.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys
from functools import lru_cache

__all__ = ["release_freed_memory"]


@lru_cache(maxsize=1)
def _malloc_trim():
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        return libc.malloc_trim
    except (OSError, AttributeError):  # not glibc (musl has no malloc_trim)
        return None


def release_freed_memory() -> bool:
    """Return the heap's free memory to the system (glibc); False where that is not possible.

    Returns
    -------
    bool

    Examples
    --------
    >>> isinstance(release_freed_memory(), bool)
    True
    """
    trim = _malloc_trim()
    if trim is None:
        return False
    trim(0)
    return True
