r"""The one CSV writer: a header line and rows, ``\n`` line ends, written atomically.

Trajectories (``simulate --csv``), the metrics table (``reproduce``) and the Monte Carlo samples
(``montecarlo --csv``) are all written by :func:`write_csv`, so quoting, line endings, folder
creation, atomicity and the target checks (:func:`ptsmc._util.atomic.check_target`: not an input,
not in the package, no link loop, folder or device) are the same for every CSV file ptsmc writes.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from ptsmc._util.atomic import atomic_write, check_target
from ptsmc._util.validate import integer
from ptsmc.errors import InputError

__all__ = ["write_csv", "float_repr", "float_g"]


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
    if hasattr(path, "write"):  # an open text file: ``--csv -`` writes to sys.stdout
        _write_rows(path, getattr(path, "name", "<stream>"), header, rows, float_format)
        return path
    check_target(path, "path", inputs=inputs)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "w", newline="") as fh:
        _write_rows(fh, path, header, rows, float_format)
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
