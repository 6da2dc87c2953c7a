"""numba's on-disk cache of the batch kernel: dropped when a compiled-in source changes, and locked.

Both are explicit calls of :func:`ptsmc.simulation._engine.kernel.compile_kernel`, which every
simulation makes first: importing the engine touches no file.
"""

from __future__ import annotations

import hashlib
import os
from contextlib import contextmanager
from pathlib import Path

from ptsmc._util.atomic import write_text_atomic
from ptsmc.errors import OutputError

__all__ = [
    "KERNEL_SOURCES",
    "drop_stale_kernel_cache",
    "cache_lock",
]

#: the sources the kernel compiles in, relative to the ptsmc package (numba keys its cache on
#: ``kernel.py`` alone)
KERNEL_SOURCES = ("problem/plant.py", "problem/controllers.py", "problem/reference.py",
                  "problem/elementwise.py", "simulation/metrics.py", "simulation/_engine/vecmath.py",
                  "simulation/_engine/kernel.py")


def drop_stale_kernel_cache() -> None:
    """Delete numba's cached kernel when a source it inlines changed.

    numba keys its cache on this file alone, but the kernel inlines the physics, the control laws,
    the reference, the vector sine and the metric count: an edit there would otherwise run an old
    compiled kernel. A hash of those sources is kept beside the cache; on mismatch the cached
    ``kernel.*.nbi/nbc`` files are removed (the kernel then recompiles once).
    """
    here = Path(__file__).resolve().parent
    root = here.parent.parent           # the ptsmc package
    try:
        digest = hashlib.sha256(b"".join((root / n).read_bytes() for n in KERNEL_SOURCES)).hexdigest()
        cache = here / "__pycache__"
        stamp = cache / "kernel.sha256"
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for f in list(cache.glob("kernel.*.nbi")) + list(cache.glob("kernel.*.nbc")):
            f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        write_text_atomic(stamp, digest)  # two processes starting at once: never a torn stamp
    except (OSError, OutputError):  # read-only install: numba falls back to its own cache
        pass


@contextmanager
def cache_lock():
    """Hold an exclusive lock on the kernel's numba cache (another process waits for it).

    A process that compiles the kernel holds it, so a second process waits and then loads the
    cached kernel instead of compiling it too and racing numba's unlocked index writes. Without
    ``fcntl`` (Windows) or a writable cache folder this does nothing.
    """
    try:
        import fcntl
        cache = Path(__file__).resolve().parent / "__pycache__"
        cache.mkdir(exist_ok=True)
        fd = os.open(cache / "kernel.lock", os.O_RDWR | os.O_CREAT, 0o644)
    except (ImportError, OSError):
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock
