"""Atomic file output: every file ptsmc writes goes through :func:`atomic_write`.

The content is written to a temporary file in the target's own folder, flushed and fsynced, then
moved over the target with :func:`os.replace` (atomic on POSIX). An interrupt, a write error or a
full disk therefore leaves either the previous file or the complete new one, never a torn file;
the temporary file is removed on failure and the error names the target.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from ptsmc.errors import OutputError

__all__ = ["atomic_write", "write_text_atomic", "write_bytes_atomic"]


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w", *, newline: str | None = None,
                 encoding: str | None = "utf-8") -> Iterator[IO]:
    """Open a temporary file beside ``path``; on success move it over ``path`` atomically.

    Parameters
    ----------
    path : str or path-like
        The target file. Its folder must exist.
    mode : {"w", "wb"}
        Text or binary.
    newline, encoding : str, optional
        As for :func:`open` (text mode only).

    Yields
    ------
    file object
        Write the whole content to it; nothing is visible at ``path`` until the block ends.

    Raises
    ------
    OutputError
        The file cannot be written (the message names ``path`` and the reason, for example
        ``no space left on device``). The previous content of ``path``, if any, is intact.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    target = Path(path)
    folder = target.parent
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise OutputError(f"{target}: {exc.strerror or exc}") from None
    kwargs = {} if "b" in mode else {"newline": newline, "encoding": encoding}
    try:
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        if target.exists():  # keep the permissions the user gave the old file
            with contextlib.suppress(OSError):
                os.chmod(tmp, target.stat().st_mode & 0o7777)
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise OutputError(f"{target}: {(exc.strerror or str(exc)).lower()}") from None
        raise


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write`).

    Parameters
    ----------
    path : str or path-like
        The target file; its folder must exist.
    text : str
        The whole content (UTF-8).

    Returns
    -------
    pathlib.Path
    """
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_write`).

    Parameters
    ----------
    path : str or path-like
        The target file; its folder must exist.
    data : bytes
        The whole content.

    Returns
    -------
    pathlib.Path
    """
    with atomic_write(path, "wb") as fh:
        fh.write(data)
    return Path(path)
