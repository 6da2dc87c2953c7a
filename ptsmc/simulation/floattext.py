"""Exact text of floats, fast: Python's ``repr`` of every value, byte for byte, compiled.

The CSV files whose floats must read back exactly (``montecarlo --csv``) print each value as
Python's ``repr`` does: the shortest decimal that rounds back to the same double. ``repr`` works
with big integers, one value at a time, holding the GIL; :func:`float_rows` produces the same
bytes with fixed-width integer arithmetic (the Ryu algorithm,
:mod:`ptsmc.simulation._engine.floattext`), compiled, without the GIL, so that a file's formatting
runs beside the simulation instead of after it. Its ``float_rows`` argument form is the one
:func:`ptsmc._util.csvfile.write_csv_columns` takes.
"""

from __future__ import annotations

import numpy as np

from ptsmc.simulation._engine import floattext as _ft

__all__ = ["float_rows"]


def float_rows(values: np.ndarray) -> list[str]:
    """Return one line per row of ``values``: ``",".join(map(repr, row))``, byte for byte.

    ``repr`` of a float is the shortest decimal that reads back to the same double (``0.1``,
    ``1e-05``, ``-0.0``, ``5e-324``, ``inf``, ``nan``); so is each value here.

    Parameters
    ----------
    values : array_like of float, shape (n, k)
        The values (converted to float64).

    Returns
    -------
    list of str
        n lines, without line ends.

    Raises
    ------
    InputError
        ``values`` is not two-dimensional.
    """
    return _ft.format_rows(np.asarray(values, dtype=np.float64))
