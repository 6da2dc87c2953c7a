"""The column writer gives the row writer's bytes, formats while the caller computes, and fails
cleanly (the previous file kept)."""

from __future__ import annotations

import io
import threading

import numpy as np
import pytest

from ptsmc._util.csvfile import format_columns, repr_rows, write_csv, write_csv_columns
from ptsmc.errors import InputError

HEADER = ["i", "name", "x", "y", "flag", "z"]


def _block(rng, n, start=0):
    return [np.arange(start, start + n), np.array(["a", "b,c", 'q"t', ""] * n)[:n],
            rng.standard_normal(n) * 1e-300, np.array([-0.0, 5e-324, np.nan, np.inf] * n)[:n],
            np.arange(n) % 2 == 0, rng.standard_normal(n).astype(np.float32)]


def _rows(blocks):
    for b in blocks:
        yield from zip(*[c.tolist() for c in b], strict=True)


def test_columns_give_the_row_writers_bytes(tmp_path):
    rng = np.random.default_rng(3)
    blocks = [_block(rng, 7), _block(rng, 1, 7), _block(rng, 12, 8)]
    write_csv(tmp_path / "rows.csv", HEADER, _rows(blocks))
    write_csv_columns(tmp_path / "cols.csv", HEADER, iter(blocks))
    assert (tmp_path / "cols.csv").read_bytes() == (tmp_path / "rows.csv").read_bytes()
    buf = io.StringIO()
    write_csv_columns(buf, HEADER, iter(blocks))
    assert buf.getvalue().encode() == (tmp_path / "rows.csv").read_bytes()


def test_a_lone_empty_text_column_is_quoted_as_csv_does(tmp_path):
    write_csv(tmp_path / "rows.csv", ["s"], [[""], ["x"]])
    write_csv_columns(tmp_path / "cols.csv", ["s"], [[np.array(["", "x"])]])
    assert (tmp_path / "cols.csv").read_bytes() == (tmp_path / "rows.csv").read_bytes()


def test_the_float_formatter_is_the_one_given():
    seen = []

    def rows(x):
        seen.append(x.shape)
        return repr_rows(x)

    text = format_columns([np.array([1, 2]), np.array([0.5, 0.25]), np.array([1.0, 2.0]),
                           np.array(["u", "v"]), np.array([3.0, 4.0])], rows)
    assert text == "1,0.5,1.0,u,3.0\n2,0.25,2.0,v,4.0\n"
    assert seen == [(2, 2), (2, 1)]  # neighbouring float columns formatted together


def test_blocks_are_written_while_the_next_is_computed(tmp_path):
    """The writer thread formats block k while the caller's thread computes block k + 1."""
    formatting = threading.Event()
    overlapped = []

    def rows(x):
        formatting.set()
        return repr_rows(x)

    def blocks():
        for k in range(3):
            if k:
                overlapped.append(formatting.wait(5.0))  # block k - 1 is being formatted
                formatting.clear()
            yield [np.arange(k, k + 1), np.array([k + 0.5])]

    write_csv_columns(tmp_path / "a.csv", ["i", "x"], blocks(), rows)
    assert overlapped == [True, True]
    assert (tmp_path / "a.csv").read_text() == "i,x\n0,0.5\n1,1.5\n2,2.5\n"


@pytest.mark.parametrize("bad, match", [
    ([np.arange(2)], r"block 1 has 1 columns for 2 in the header"),
    ([np.arange(2), np.arange(3.0)], r"block 1 has columns of different lengths"),
])
def test_a_bad_block_keeps_the_previous_file(tmp_path, bad, match):
    target = tmp_path / "a.csv"
    target.write_text("old\n")
    with pytest.raises(InputError, match=match):
        write_csv_columns(target, ["i", "x"], iter([[np.arange(2), np.arange(2.0)], bad]))
    assert target.read_text() == "old\n"


def test_an_error_computing_a_block_keeps_the_previous_file(tmp_path):
    target = tmp_path / "a.csv"
    target.write_text("old\n")

    def blocks():
        yield [np.arange(2), np.arange(2.0)]
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_csv_columns(target, ["i", "x"], blocks())
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]  # no temporary file left
