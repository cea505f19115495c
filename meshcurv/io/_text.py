"""Bulk parsing of text records: all rows at once in C, with row boundaries kept."""

from __future__ import annotations

import warnings

import numpy as np


def parse_rows(
    rows: list[bytes], integer: bool, sentinel: bytes
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Parse whitespace-separated numbers of many rows with one call into NumPy.

    The rows are joined with ``sentinel`` (a number that cannot occur in valid data: NaN for
    coordinates, an invalid index for faces); its positions in the result give each row's start
    and width. Returns ``(values, starts, widths)``, or None when any token is not a number or
    the sentinel value occurs in the data itself (the caller then parses row by row and reports
    the line).
    """
    if not rows:
        return np.zeros(0), np.zeros(0, np.int64), np.zeros(0, np.int64)
    buf = sentinel.join(rows)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # numpy < 2.3 only warns about unparsed data
            values = np.fromstring(buf, dtype=np.int64 if integer else np.float64, sep=" ")
    except (ValueError, DeprecationWarning):
        return None
    mark = values == int(sentinel) if integer else np.isnan(values)
    cuts = np.flatnonzero(mark)
    if cuts.size != len(rows) - 1:
        return None
    bounds = np.concatenate(([-1], cuts, [values.size]))
    return values, bounds[:-1] + 1, np.diff(bounds) - 1


def take_columns(values: np.ndarray, starts: np.ndarray, first: int, count: int) -> np.ndarray:
    """``(rows, count)`` array of columns ``first .. first + count - 1`` of every row."""
    return values[(starts + first)[:, None] + np.arange(count)]
