"""Numeric CSV tables (time series, study summaries): exact float round trip."""

from __future__ import annotations

import csv
import io as _stdio
import os
from collections.abc import Sequence

import numpy as np

from . import atomic
from .atomic import PathLike


def _csv_cell(value: object, where: str) -> str:
    # bool before int (bool is an int subclass); written as 0/1 so the file
    # stays purely numeric.
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        # float.__repr__ on a plain float: shortest exact round-trip string
        # (repr(np.float64) would give "np.float64(...)" under numpy 2).
        return float.__repr__(float(value))
    if isinstance(value, str):
        # labels such as the binding time-step limit; must not parse as a number
        try:
            float(value)
        except ValueError:
            return value
        raise ValueError(f"{where}: string {value!r} would read back as a number")
    raise ValueError(f"{where}: {type(value).__name__} value {value!r} is not a number or label")


def write_csv(path: PathLike, columns: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """Atomically write a numeric CSV table with a header line.

    Floats are written with ``repr`` (exact round trip, ``nan``/``inf``
    included), ints as ints, bools as 0/1.

    Raises
    ------
    ValueError
        For empty/duplicate/non-str column names, a row of the wrong length,
        or a non-numeric value (the message gives row and column).
    """
    cols = list(columns)
    if not cols:
        raise ValueError("write_csv needs at least one column")
    for c in cols:
        if not isinstance(c, str) or not c:
            raise ValueError(f"CSV column name {c!r} must be a non-empty string")
    if len(set(cols)) != len(cols):
        raise ValueError(f"duplicate CSV column names in {cols!r}")
    buf = _stdio.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for i, row in enumerate(rows):
        row = list(row)
        if len(row) != len(cols):
            raise ValueError(f"CSV row {i} has {len(row)} values, expected {len(cols)}")
        writer.writerow([_csv_cell(v, f"CSV row {i} column {cols[j]!r}") for j, v in enumerate(row)])
    atomic.atomic_write_text(path, buf.getvalue())


def _csv_value(cell: str) -> float | str:
    try:
        return float(cell)
    except ValueError:
        return cell


def read_csv(path: PathLike) -> tuple[list[str], list[list[float | str]]]:
    """Read a CSV written by :func:`write_csv`: ``(columns, rows of floats)``.

    Ints come back as floats (exact up to 2**53), non-numeric cells as strings.
    Blank lines are skipped.

    Raises
    ------
    ValueError
        Naming ``path`` if the header is missing, a row has the wrong number
        of cells.
    """
    path = os.fspath(path)
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        try:
            columns = next(reader)
        except StopIteration:
            raise ValueError(f"{path}: empty CSV file (no header line)") from None
        except csv.Error as exc:
            raise ValueError(f"{path}: malformed CSV ({exc})") from None
        rows = []
        try:
            for row in reader:
                if not row:
                    continue
                if len(row) != len(columns):
                    raise ValueError(
                        f"{path}: line {reader.line_num} has {len(row)} cells, expected {len(columns)}"
                    )
                rows.append([_csv_value(cell) for cell in row])
        except csv.Error as exc:
            raise ValueError(f"{path}: malformed CSV ({exc})") from None
    return columns, rows
