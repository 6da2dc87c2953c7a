r"""The one CSV writer: a header line and rows, ``\n`` line ends, written atomically.

Trajectories (``simulate --csv``), the metrics table (``reproduce``) and the Monte Carlo samples
(``montecarlo --csv``) are all written here, so quoting, line endings, folder creation, atomicity
and the target checks (:func:`ptsmc._util.atomic.check_target`: not an input, not in the package,
no link loop, folder or device) are the same for every CSV file ptsmc writes. Rows come one by one
(:func:`write_csv`) or as blocks of columns (:func:`write_csv_columns`: each block formatted a
column at a time and written by a background thread while the caller computes the next block);
the two give the same bytes for the same values.
"""

from __future__ import annotations

import csv
import io
import os
import queue
import threading
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from ptsmc._util.atomic import atomic_write, check_target
from ptsmc._util.validate import integer
from ptsmc.errors import InputError

__all__ = ["write_csv", "write_csv_columns", "format_columns", "float_repr", "float_g",
           "repr_rows"]


def float_repr(x: float) -> str:
    """Format a float exactly (shortest round trip): equal results give byte-identical files.

    Parameters
    ----------
    x : float
        The value.

    Returns
    -------
    str
    """
    return repr(float(x))


def float_g(digits: int) -> Callable[[float], str]:
    """Return a formatter of floats to ``digits`` significant digits (``%.{digits}g``).

    Parameters
    ----------
    digits : int
        Significant digits, >= 1.

    Returns
    -------
    callable
        ``float -> str``.
    """
    integer(digits, "digits", 1)
    fmt = f"{{:.{digits}g}}"
    return lambda x: fmt.format(float(x))


def write_csv(path: str | os.PathLike, header: Sequence[str], rows: Iterable[Sequence],
              float_format: Callable[[float], str] = float_repr, *,
              inputs: Iterable[os.PathLike | str] = ()) -> Path:
    """Write a CSV file: one header line, then one line per row; parent folders are created.

    Parameters
    ----------
    path : str or path-like or text file
        The file (replaced atomically: a failed write leaves the previous file intact), or an
        open text file such as ``sys.stdout`` (written as it goes).
    header : sequence of str
        Column names.
    rows : iterable of sequences
        Values, one sequence per line, each as long as ``header``; floats (Python or numpy) go
        through ``float_format``, other values through ``str``.
    float_format : callable, optional
        ``float -> str``; default :func:`float_repr` (exact).
    inputs : iterable of path, optional
        Files the caller read, which ``path`` must not be (the files of the data package are
        always refused, see :func:`ptsmc._util.atomic.check_target`).

    Returns
    -------
    pathlib.Path
        (or the text file given)

    Raises
    ------
    InputError
        A row's length differs from the header's.
    OutputError
        The file cannot or must not be written (:func:`ptsmc._util.atomic.check_target`), checked
        before the first row is read.
    """
    header = [str(h) for h in header]
    return _write_to(path, inputs, lambda fh, name: _write_rows(fh, name, header, rows,
                                                                 float_format))


def _write_to(path, inputs, write):
    """Call ``write(fh, name)`` on the target; return it.

    An open text file (``--csv -``: sys.stdout) is written as it is; a path is checked by
    :func:`~ptsmc._util.atomic.check_target`, then replaced atomically.
    """
    if hasattr(path, "write"):
        write(path, getattr(path, "name", "<stream>"))
        return path
    check_target(path, "path", inputs=inputs)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "w", newline="") as fh:
        write(fh, path)
    return path


def _write_rows(fh, name, header, rows, float_format) -> None:
    import numpy as np

    w = csv.writer(fh, lineterminator="\n")
    w.writerow(header)
    for k, row in enumerate(rows):
        row = list(row)
        if len(row) != len(header):
            raise InputError(f"{name}: row {k} has {len(row)} values for {len(header)} columns")
        w.writerow([float_format(v) if isinstance(v, float | np.floating) else v for v in row])


def repr_rows(values) -> list[str]:
    """Return one line per row of a 2-D float array: its values' :func:`float_repr`, comma-joined.

    The exact float text of :func:`format_columns`, in Python (the compiled equivalent, byte for
    byte, is :func:`ptsmc.simulation.floattext.float_rows`).

    Parameters
    ----------
    values : ndarray, shape (n, k)
        The values.

    Returns
    -------
    list of str
    """
    rep = float.__repr__
    return [",".join(map(rep, row)) for row in values.tolist()]


def _quoted(value: str, alone: bool) -> str:
    """``value`` as the csv module writes it in a row (quoted where it must be)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([value] if alone else [value, ""])
    return buf.getvalue()[:-1] if alone else buf.getvalue()[:-2]


def format_columns(columns: Sequence, float_rows: Callable | None = None, *, width: int | None = None,
                   name: str = "<columns>", block: int = 0) -> str:
    r"""Return the CSV lines of a block of columns, each line ended by ``\n``.

    Each line is what :func:`write_csv` writes for the row of the columns' values with
    :func:`float_repr`: floats exact (shortest round trip), integers and booleans as ``str``,
    text quoted as the csv module quotes it.

    Parameters
    ----------
    columns : sequence of 1-D arrays
        One per CSV column, all of one length. Float columns (dtype kind ``f``) next to each
        other are formatted together by ``float_rows``.
    float_rows : callable, optional
        ``ndarray (n, k) -> list of n str``: the comma-joined exact text of each row; default
        :func:`repr_rows`.
    width : int, optional
        The number of columns the header has (checked).
    name : str
        The file, for messages.
    block : int
        The block's index, for messages.

    Returns
    -------
    str

    Raises
    ------
    InputError
        Not as many columns as the header, or columns of different lengths.
    """
    import numpy as np

    float_rows = repr_rows if float_rows is None else float_rows
    cols = [np.asarray(c) for c in columns]
    if width is not None and len(cols) != width:
        raise InputError(f"{name}: block {block} has {len(cols)} columns for {width} in the "
                         f"header")
    lengths = {c.shape for c in cols}
    if len(lengths) > 1 or any(len(shape) != 1 for shape in lengths):
        raise InputError(f"{name}: block {block} has columns of different lengths or shapes "
                         f"({', '.join(str(s) for s in sorted(lengths))})")
    if not cols or not len(cols[0]):
        return ""
    parts = []
    k = 0
    while k < len(cols):
        c = cols[k]
        if c.dtype.kind == "f":
            j = k
            while j < len(cols) and cols[j].dtype.kind == "f":
                j += 1
            parts.append(float_rows(np.column_stack(cols[k:j]).astype(np.float64, copy=False)))
            k = j
            continue
        if c.dtype.kind in "iub":
            parts.append(list(map(str, c.tolist())))
        else:
            alone = len(cols) == 1
            text = {v: _quoted(str(v), alone) for v in set(c.tolist()) if not isinstance(v, float)}
            parts.append([float_repr(v) if isinstance(v, float) else text[v] for v in c.tolist()])
        k += 1
    lines = parts[0] if len(parts) == 1 else map(",".join, zip(*parts, strict=True))
    return "\n".join(lines) + "\n"


def write_csv_columns(path: str | os.PathLike, header: Sequence[str], blocks: Iterable[Sequence],
                      float_rows: Callable | None = None, *,
                      inputs: Iterable[os.PathLike | str] = ()) -> Path:
    """Write a CSV file from blocks of columns; each block is written while the next is computed.

    The file is the one :func:`write_csv` writes for the same values, one row per position of
    the blocks' columns, byte for byte. The caller's thread iterates ``blocks`` (so the work
    that produces a block, a simulation, runs there and an interrupt reaches it); one
    background thread formats and writes the previous block meanwhile (:func:`format_columns`),
    and at most one block waits between the two.

    Parameters
    ----------
    path : str or path-like or text file
        As for :func:`write_csv`: replaced atomically once every block is written, or an open
        text file written as it goes.
    header : sequence of str
        Column names.
    blocks : iterable of sequences of 1-D arrays
        Each block: one array per header column, all of one length.
    float_rows : callable, optional
        As for :func:`format_columns` (the exact text of float rows).
    inputs : iterable of path, optional
        As for :func:`write_csv`.

    Returns
    -------
    pathlib.Path
        (or the text file given)

    Raises
    ------
    InputError
        A block with another number of columns than the header, or columns of different
        lengths.
    OutputError
        The file cannot or must not be written, checked before the first block is computed.
    """
    header = [str(h) for h in header]
    return _write_to(path, inputs, lambda fh, name: _write_blocks(fh, name, header, blocks,
                                                                   float_rows))


def _write_blocks(fh, name, header, blocks, float_rows) -> None:
    csv.writer(fh, lineterminator="\n").writerow(header)
    pending: queue.Queue = queue.Queue(maxsize=1)
    failed: list[BaseException] = []
    stop = threading.Event()

    def writer():
        while True:
            item = pending.get()
            if item is None:
                return
            if stop.is_set():
                continue
            try:
                fh.write(format_columns(item[1], float_rows, width=len(header), name=str(name),
                                        block=item[0]))
            except BaseException as exc:  # raised in the caller's thread
                failed.append(exc)
                stop.set()

    thread = threading.Thread(target=writer, name="ptsmc-csv-writer", daemon=True)
    thread.start()
    try:
        for k, block in enumerate(blocks):
            if stop.is_set():
                break
            pending.put((k, block))
    except BaseException:
        stop.set()  # the blocks failed or were interrupted: write nothing more
        raise
    finally:
        pending.put(None)
        thread.join()
    if failed:
        raise failed[0]
