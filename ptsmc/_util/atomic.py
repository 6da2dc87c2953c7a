"""Safe file output: atomic writes, staged sets of files, and output-path checks.

Every file ptsmc writes goes through :func:`atomic_write` (or :func:`write_text_atomic`,
:func:`write_bytes_atomic`). The content goes to a temporary file in the target's own folder; it
is flushed and fsynced, then moved over the target with :func:`os.replace`, which is atomic on
POSIX. An interrupt (SIGINT, or SIGTERM and SIGHUP once :func:`raise_on_signals` is installed, as
the command line does), a write error or a full disk at any moment therefore leaves either the
previous file or the complete new one, never a torn file; the temporary file is removed and the
error names the target (``FILE: no space left on device``). Two processes writing one path each
rename a complete file, so the result is one of the two complete outputs, never a mix.

:func:`staged_outputs` turns every atomic write inside its block into a staged one: nothing is
renamed until the block ends without error, then all files are renamed one after another. A
failure before that leaves every old file in place; a failure during the renames (rare: a rename
does not write data) leaves the old set plus complete new files, and the error lists which.

:func:`check_outputs` is what every command calls before any work: it refuses output paths that
cannot be written (missing or dangling folders, symlink loops, read-only targets, a folder where
a file is expected) or must not be (an input file, a file of the installed ptsmc package or of its
data package ``ptsmc.data``, or the same file as another output of the command), following
symlinks. :func:`check_target` is the same check for the one file a public Python writer is asked
to write (``ptsmc.simulation.simulate.write_csv`` and the others call it first).

A test hook makes interrupts deterministic: with ``PTSMC_FAULT_PAUSE=STAGE`` (or
``STAGE@GLOB`` to match only target names fitting the shell pattern ``GLOB``) in the environment,
an atomic write prints ``ptsmc-fault: paused at STAGE FILE`` to stderr and waits for a signal at
``STAGE``: ``open`` (temporary file created), ``mid`` (after the first write reached it),
``written`` (content written, not yet fsynced), ``replace`` (fsynced, before the rename) or
``done`` (after the rename). SIGUSR1 resumes it; any other signal acts as usual.
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import fnmatch
import os
import signal
import stat
import sys
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import IO

from ptsmc.errors import DataError, InputError, InputTypeError, OutputError

__all__ = [
    "atomic_write",
    "write_text_atomic",
    "write_bytes_atomic",
    "staged_outputs",
    "check_outputs",
    "check_target",
    "check_output_file",
    "check_output_folder",
    "package_folder",
    "data_package_folder",
    "data_package_files",
    "raise_on_signals",
    "EXIT_SIGNALS",
    "FAULT_ENV",
    "STDOUT",
]

#: environment variable of the deterministic fault-injection hook (see the module docstring)
FAULT_ENV = "PTSMC_FAULT_PAUSE"
_STAGES = ("open", "mid", "written", "replace", "done")

#: the output name meaning standard output (where a command allows it, e.g. ``--csv -``)
STDOUT = "-"

#: the staging area of :func:`staged_outputs`, when one is active (per thread / context)
_STAGE: contextvars.ContextVar[list | None] = contextvars.ContextVar("ptsmc_staged_outputs",
                                                                    default=None)


def _reason(exc: OSError) -> str:
    return (exc.strerror or str(exc) or type(exc).__name__).lower()


def _fault_pause(stage: str, target: Path) -> None:
    """Wait for a signal at ``stage`` when ``PTSMC_FAULT_PAUSE`` asks for it (a test hook)."""
    spec = os.environ.get(FAULT_ENV)
    if not spec:
        return
    want, _, pattern = spec.partition("@")
    if want != stage or (pattern and not fnmatch.fnmatch(target.name, pattern)):
        return
    resumed = []
    old = signal.signal(signal.SIGUSR1, lambda *_: resumed.append(True))
    try:
        print(f"ptsmc-fault: paused at {stage} {target}", file=sys.stderr, flush=True)
        while not resumed:
            signal.pause()
    finally:
        signal.signal(signal.SIGUSR1, old)


class _PausingFile:
    """File proxy for the ``mid`` stage: pause once, after the first write reached the disk."""

    def __init__(self, fh, target: Path):
        self._fh, self._target, self._paused = fh, target, False

    def write(self, data):
        n = self._fh.write(data)
        if not self._paused:
            self._paused = True
            self._fh.flush()
            _fault_pause("mid", self._target)
        return n

    def __getattr__(self, name):
        return getattr(self._fh, name)


def _fsync_folder(folder: Path) -> None:
    with contextlib.suppress(OSError):  # not every file system can fsync a folder
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _set_mode(tmp: str, target: Path) -> None:
    """Keep the permissions of the file being replaced; a new file gets 0o666 & ~umask."""
    try:
        mode = target.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    with contextlib.suppress(OSError):
        os.chmod(tmp, mode)


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w", *, newline: str | None = None,
                 encoding: str | None = "utf-8") -> Iterator[IO]:
    """Open a temporary file beside ``path``; on success move it over ``path`` atomically.

    Parameters
    ----------
    path : str or path-like
        The target file. Its folder must exist. A symbolic link is followed: the file it points
        to is replaced, the link stays.
    mode : {"w", "wb"}
        Text or binary.
    newline, encoding : str, optional
        As for :func:`open` (text mode only).

    Yields
    ------
    file object
        Write the whole content to it; nothing is visible at ``path`` until the block ends
        (inside :func:`staged_outputs`, until that block ends).

    Raises
    ------
    OutputError
        The file cannot be written (the message names ``path`` and the reason, for example
        ``no space left on device``), or it exists and is read-only or not a regular file (a
        device such as ``/dev/null`` is never replaced). The previous content of ``path``, if
        any, is intact and the temporary file is removed. Any other exception raised inside the
        block (including ``KeyboardInterrupt``) also removes the temporary file and leaves
        ``path`` untouched.
    """
    if mode not in ("w", "wb"):
        raise InputError(f"mode must be 'w' or 'wb', got {mode!r}")
    if not isinstance(path, str | os.PathLike) or not str(path):
        raise InputTypeError(f"path must be a non-empty str or path-like, got {path!r}")
    shown = Path(path)
    target = Path(os.path.realpath(shown))  # write where a symlink points, keep the link
    try:
        st = os.stat(target)
    except OSError:
        st = None
    if st is not None and not stat.S_ISREG(st.st_mode):  # never replace /dev/null or a pipe
        raise OutputError(f"{shown}: not a regular file (a folder, device, pipe or socket)")
    if st is not None and not _writable(target, st):
        raise OutputError(f"{shown}: read-only (make it writable to replace it)")
    try:
        # the temporary name stays within NAME_MAX (255) even for a long target name
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name[:200]}.", suffix=".tmp",
                                   dir=target.parent)
    except OSError as exc:
        raise OutputError(f"{shown}: {_reason(exc)}") from None
    kwargs = {} if "b" in mode else {"newline": newline, "encoding": encoding}
    staged = _STAGE.get()
    try:
        with os.fdopen(fd, mode, **kwargs) as fh:
            _fault_pause("open", target)
            pausing = os.environ.get(FAULT_ENV, "").partition("@")[0] == "mid"
            yield _PausingFile(fh, target) if pausing else fh
            _fault_pause("written", target)
            fh.flush()
            os.fsync(fh.fileno())
        _set_mode(tmp, target)
        if staged is not None:
            staged.append((tmp, target, shown))
            return
        _fault_pause("replace", target)
        os.replace(tmp, target)
        _fault_pause("done", target)
        _fsync_folder(target.parent)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.filename in (None, tmp, str(target)):
            raise OutputError(f"{shown}: {_reason(exc)}") from None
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
    if not isinstance(text, str):
        raise InputTypeError(f"text must be a str, got {type(text).__name__}")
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
    if not isinstance(data, bytes | bytearray | memoryview):
        raise InputTypeError(f"data must be bytes, got {type(data).__name__}")
    with atomic_write(path, "wb") as fh:
        fh.write(data)
    return Path(path)


@contextlib.contextmanager
def staged_outputs() -> Iterator[list[Path]]:
    """Write a set of files all or nothing (as far as POSIX allows): rename them at the end.

    Every :func:`atomic_write` inside the block writes and fsyncs its temporary file but does
    not rename it. When the block ends without error, the files are renamed in the order they
    were written, and the yielded list is filled with their paths. If the block raises, every
    temporary file is removed and no target changes.

    Yields
    ------
    list of pathlib.Path
        Empty inside the block; after it, the paths written (as given to ``atomic_write``).

    Raises
    ------
    OutputError
        A rename failed: the message names the file and the reason, and lists the files that
        were already replaced (complete new files) and those that keep their previous content.
        An interrupt during the renames prints the same two lists to stderr and propagates.
    """
    if _STAGE.get() is not None:
        raise InputError("staged_outputs blocks cannot be nested")
    staged: list = []
    written: list[Path] = []
    token = _STAGE.set(staged)
    try:
        yield written
    except BaseException:
        for tmp, _, _ in staged:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise
    finally:
        _STAGE.reset(token)
    done = 0
    try:
        for tmp, target, shown in staged:
            _fault_pause("replace", target)
            os.replace(tmp, target)
            written.append(shown)
            done += 1
            _fault_pause("done", target)
        for folder in {target.parent for _, target, _ in staged}:
            _fsync_folder(folder)
    except BaseException as exc:
        for tmp, _, _ in staged[done:]:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        new = ", ".join(str(p) for p in written) or "none"
        kept = ", ".join(str(s) for _, _, s in staged[done:])
        summary = f"replaced: {new}; unchanged (previous content kept): {kept}"
        if isinstance(exc, OSError):
            raise OutputError(f"{staged[done][2]}: {_reason(exc)}; {summary}") from None
        print(f"ptsmc: interrupted while renaming outputs; {summary}", file=sys.stderr)
        raise


# --------------------------------------------------------------------------------------------
# Output-path checks
# --------------------------------------------------------------------------------------------


def package_folder() -> Path:
    """Return the installed ptsmc package folder (its real path); no output may land inside it.

    Returns
    -------
    pathlib.Path
    """
    return Path(os.path.realpath(Path(__file__).parent.parent))   # ptsmc/_util/atomic.py -> ptsmc


def data_package_folder() -> Path:
    """Return the folder of the data package ``ptsmc.data`` (the packaged data files).

    In an installed wheel it lies inside :func:`package_folder`; in a source checkout it is the
    repository's ``data/``, beside the package. A source checkout imported without an editable
    install (``python -m ptsmc`` run from the repository root while a wheel is installed: the
    checkout's ``ptsmc/`` comes first on the path, and its ``ptsmc.data`` is not mapped) finds
    the same ``data/`` beside the package.

    Returns
    -------
    pathlib.Path
        Its real path.

    Raises
    ------
    DataError
        Neither the installed data package nor a checkout's ``data/`` is found.
    """
    import importlib.resources  # here: the command line starts without it

    try:
        return Path(os.path.realpath(str(importlib.resources.files("ptsmc.data"))))
    except ModuleNotFoundError:
        beside = package_folder().parent / "data"
        if (beside / "__init__.py").is_file() and (beside / "plant.toml").is_file():
            return Path(os.path.realpath(beside))
        raise DataError(f"the packaged data (ptsmc.data) is not installed beside "
                        f"{package_folder()}; reinstall ptsmc") from None


def data_package_files() -> list[Path]:
    """Return every file directly in :func:`data_package_folder`: inputs of every command.

    The data TOMLs, ``bounds.toml`` and the package's ``__init__.py``; not the ``results/``
    folder below it, where ``reproduce`` writes in a source checkout.

    Returns
    -------
    list of pathlib.Path
    """
    folder = data_package_folder()
    try:
        return sorted(p for p in folder.iterdir() if not p.is_dir())
    except OSError:
        return []


def _stat(p: Path):
    """``os.stat(p)`` or None if missing; OutputError text for loops and the like."""
    try:
        return os.stat(p)
    except FileNotFoundError:
        return None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise _Refusal("is a symbolic link loop") from None
        if exc.errno == errno.ENOTDIR:
            return _NotDir
        raise _Refusal(_reason(exc)) from None


class _Refusal(Exception):
    pass


_NotDir = object()


def _writable(p: Path, st) -> bool:
    # root passes os.access for any mode: also ask for a write bit, so chmod a-w protects a file
    return os.access(p, os.W_OK) and bool(st.st_mode & 0o222)


def _check_folder_usable(folder: Path, option: str, shown: str, *, create: bool) -> None:
    """Check the folder that receives an output.

    It exists (or, with ``create``, can be made) and is writable; never a file, a dangling link
    or a link loop.
    """
    f = folder
    while True:
        try:
            st = _stat(f)
        except _Refusal as r:
            raise OutputError(f"{option} {shown!r}: folder {str(f)!r} {r}") from None
        if st is _NotDir:
            f = f.parent  # a component above is a file: find and name it
            continue
        if st is None:
            if os.path.islink(f):
                raise OutputError(f"{option} {shown!r}: folder {str(f)!r} is a dangling "
                                  f"symbolic link (to {os.readlink(f)!r})")
            if not create:
                raise OutputError(f"{option} {shown!r}: folder {str(f)!r} does not exist")
            if f.parent == f:
                raise OutputError(f"{option} {shown!r}: no existing folder above it")
            f = f.parent
            continue
        if not stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{option} {shown!r}: {str(f)!r} is a file, not a folder")
        if not _writable(f, st):
            raise OutputError(f"{option} {shown!r}: folder {str(f)!r} is not writable")
        return


def check_output_file(path, option: str, *, stdout: bool = False,
                      make_folders: bool = False) -> Path | None:
    """Refuse, before any work, a file output that cannot be written.

    Parameters
    ----------
    path : str or path-like
        The output file.
    option : str
        The option or argument that named it (``"--csv"``), for the message.
    stdout : bool
        Accept ``"-"`` as standard output (then None is returned).
    make_folders : bool
        The writer creates missing folders (``reproduce``): a missing folder is fine if the
        nearest existing one above it is writable.

    Returns
    -------
    pathlib.Path or None
        The path (None for standard output).

    Raises
    ------
    OutputError
        Empty name, a NUL byte, a folder, not a regular file (a device, a pipe), read-only, a
        dangling symbolic link or a link loop, or its folder missing, not writable, dangling or
        a file. The message names ``option``, the path and the reason.
    """
    if not isinstance(path, str | os.PathLike):
        raise OutputError(f"{option} must name a file, got {type(path).__name__} {path!r}")
    text = os.fspath(path)
    if isinstance(text, bytes):
        text = os.fsdecode(text)
    if text == STDOUT:
        if stdout:
            return None
        raise OutputError(f"{option} '-' (standard output) is not supported here; give a file "
                          f"name (./- for a file called -)")
    if not text.strip():
        raise OutputError(f"{option} must name a file, got {text!r}")
    if "\0" in text:
        raise OutputError(f"{option} {text!r} contains a NUL byte")
    p = Path(text)
    if text.endswith(os.sep) or text.endswith(os.sep + ".") or p.name in ("", ".", ".."):
        raise OutputError(f"{option} {text!r} is a folder; give a file name")
    _check_folder_usable(p.parent, option, text, create=make_folders)  # its folder first
    try:
        st = _stat(p)
    except _Refusal as r:
        raise OutputError(f"{option} {text!r} {r}") from None
    if st is None and os.path.islink(p):
        raise OutputError(f"{option} {text!r} is a dangling symbolic link (to "
                          f"{os.readlink(p)!r}); remove it or give another name")
    if st is not None and st is not _NotDir:
        if stat.S_ISDIR(st.st_mode):
            raise OutputError(f"{option} {text!r} is a folder; give a file name")
        if not stat.S_ISREG(st.st_mode):
            raise OutputError(f"{option} {text!r} is not a regular file (a device, pipe or "
                              f"socket); write to a file" + (" or to '-'" if stdout else ""))
        if not _writable(p, st):
            raise OutputError(f"{option} {text!r} is read-only")
    return p


def check_output_folder(path, option: str) -> Path:
    """Refuse, before any work, an output folder that cannot be used.

    The folder may be missing (the command creates it) if the nearest existing folder above it
    is writable; if it exists it must be a writable folder.

    Parameters
    ----------
    path : str or path-like
        The folder given on the command line.
    option : str
        The option that gave it (named in the message).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    OutputError
        Empty name, a file, a dangling link, a link loop or not writable.
    """
    if not isinstance(path, str | os.PathLike) or not str(os.fspath(path)).strip():
        raise OutputError(f"{option} must name a folder, got {path!r}")
    text = os.fsdecode(os.fspath(path))
    if "\0" in text:
        raise OutputError(f"{option} {text!r} contains a NUL byte")
    p = Path(text)
    try:
        st = _stat(p)
    except _Refusal as r:
        raise OutputError(f"{option} {text!r} {r}") from None
    if st is not None and st is not _NotDir and not stat.S_ISDIR(st.st_mode):
        raise OutputError(f"{option} {text!r} exists and is not a folder")
    _check_folder_usable(p, option, text, create=True)
    return p


def _identity(p: Path) -> tuple:
    """Return what "the same file" means: (device, inode) if it exists, else the real path."""
    real = os.path.realpath(p)
    try:
        st = os.stat(real)
        return ("inode", st.st_dev, st.st_ino)
    except OSError:
        return ("path", real)


def check_outputs(files: Mapping[str, object] | Iterable[tuple[str, object]] = (), *,
                  folders: Mapping[str, object] | Iterable[tuple[str, object]] = (),
                  inputs: Iterable[object] = (), stdout: Iterable[str] = (),
                  make_folders: bool = False, allow_in_package: Iterable[object] = ()) -> None:
    """Check every output of one command before it starts any work.

    Parameters
    ----------
    files : mapping or iterable of (name, path)
        The output files, keyed by the option that names them (``{"--csv": "run.csv"}``); a
        path of None is skipped. Several files of one option: give pairs.
    folders : mapping or iterable of (name, path)
        Output folders (may be missing: the command creates them).
    inputs : iterable of path
        Files the command reads (data TOMLs, notebooks): no output may be one of them. A path
        that does not exist is still refused as an output (an optional input such as a data
        folder's ``bounds.toml``: writing it would change what the next command reads). The
        files of the data package (:func:`data_package_files`) are always inputs.
    stdout : iterable of str
        Options that accept ``"-"`` for standard output.
    make_folders : bool
        The command creates missing folders above its output files.
    allow_in_package : iterable of path
        Folders inside the package that are outputs by design (a source checkout's
        ``data/results`` if it lies there); everything else inside the package is refused.

    Raises
    ------
    OutputError
        The first refused output (see :func:`check_output_file`), or an output that resolves
        (through symbolic links and hard links) to an input file, into the installed ptsmc
        package, or to the same file as another output. The message names the option and path.
    InputTypeError
        ``inputs`` holds something that is not a path.
    """
    files = list(files.items() if isinstance(files, Mapping) else files)
    folders = list(folders.items() if isinstance(folders, Mapping) else folders)
    stdout = set(stdout)
    for option, path in folders:
        if path is not None:
            check_output_folder(path, option)
    checked = []
    for option, path in files:
        if path is None:
            continue
        p = check_output_file(path, option, stdout=option in stdout, make_folders=make_folders)
        if p is not None:
            checked.append((option, p))
    pkg = package_folder()
    allowed = [Path(os.path.realpath(a)) for a in allow_in_package]
    ins = {}
    for i in [*inputs, *data_package_files()]:
        if i is None:
            continue
        if not isinstance(i, str | os.PathLike):
            raise InputTypeError(f"inputs must be paths, got {type(i).__name__} {i!r}")
        ins.setdefault(_identity(Path(i)), Path(i))
    seen: dict[tuple, tuple[str, Path]] = {}
    for option, p in checked + [(o, Path(f)) for o, f in folders if f is not None]:
        real = Path(os.path.realpath(p))
        inside = real == pkg or pkg in real.parents
        if inside and not any(real == a or a in real.parents for a in allowed):
            raise OutputError(f"{option} {str(p)!r} is inside the installed ptsmc package "
                              f"({pkg}); write outputs elsewhere")
    for option, p in checked:
        ident = _identity(p)
        if ident in ins:
            raise OutputError(f"{option} {str(p)!r} is the input file {str(ins[ident])!r} "
                              f"(following links); an output must not overwrite an input")
        if ident in seen:
            other, q = seen[ident]
            raise OutputError(f"{option} {str(p)!r} and {other} {str(q)!r} are the same file "
                              f"(following links); give each output its own name")
        seen[ident] = (option, p)


def check_target(path, name: str = "path", *, inputs: Iterable[object] = (),
                 make_folders: bool = True) -> None:
    """Check the one file a public Python writer is asked to write, as the command line does.

    :func:`check_outputs` for one file (whose missing folders the writer creates): refused are an
    empty name or a NUL byte, a folder, a device or pipe, a read-only file, a dangling link or a
    link loop, a folder that is a file or not writable, and a path resolving (through symbolic
    and hard links) into the installed ptsmc package, to a file of the data package
    ``ptsmc.data`` or to one of ``inputs``. An open text file (anything with ``write``) is not
    checked.

    Parameters
    ----------
    path : str, path-like or text file
        The target.
    name : str
        The argument that named it, for the message.
    inputs : iterable of path
        Further files the writer's caller read (a data folder's files).
    make_folders : bool
        The writer creates missing folders (default); False: the folder must exist.

    Raises
    ------
    OutputError
        The target is refused (the message names ``name``, the path and why).
    """
    if hasattr(path, "write"):
        return
    check_outputs([(name, path)], inputs=inputs, make_folders=make_folders)


class _Terminated(SystemExit):
    """SIGTERM or SIGHUP, raised as an exception so that ``finally`` blocks (temporary files) run."""


#: the signals :func:`raise_on_signals` turns into ``SystemExit(128 + signal)``: a kill (SIGTERM)
#: and a closed terminal (SIGHUP)
EXIT_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


@contextlib.contextmanager
def raise_on_signals() -> Iterator[None]:
    """Inside the block, SIGTERM and SIGHUP raise ``SystemExit(128 + signal)`` in the main thread.

    So cleanup runs (temporary files are removed) and the exit status is 143 (SIGTERM) or 129
    (SIGHUP: the terminal was closed), as for a killed process. The command line wraps every
    command in it; the previous handlers are restored at the end. Off the main thread it does
    nothing. Without it these signals kill the process at once: the target files are still old
    or complete (the rename is atomic), but a temporary ``.NAME.*.tmp`` file may be left beside
    them.
    """
    def handler(signum, frame):
        raise _Terminated(128 + signum)

    try:
        old = {s: signal.signal(s, handler) for s in EXIT_SIGNALS}
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
