"""CSV tables as a report writes them: UTF-8 with a byte-order mark, units in the headers,
values at full precision, a missing value as an empty cell."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np


def csv_cell(x):
    """A table value as CSV text at full precision (``repr`` round-trips a float); a missing
    value (nan) as an empty cell, which spreadsheets and ``pandas.read_csv`` read as missing."""
    if isinstance(x, (bool, np.bool_)):
        return str(bool(x))
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return "" if math.isnan(x) else repr(x)
    if isinstance(x, np.integer):
        return str(int(x))
    return x


#: CSV tables are UTF-8 with a byte-order mark: Excel then reads the µ and ³ of the headers
#: (without it, it takes the file for the local 8-bit code page); pandas, R and Python's csv
#: module with encoding "utf-8-sig" read it as plain UTF-8
CSV_ENCODING = "utf-8-sig"


def write_table(path: Path, table) -> None:
    """A :class:`~powderbreak.pipeline.stage.Table` as CSV: the unit in each header, every
    value at full precision (:func:`csv_cell`)."""
    names = list(table.columns)
    with open(path, "w", newline="", encoding=CSV_ENCODING) as fh:
        w = csv.writer(fh)
        w.writerow([f"{n} ({table.units.get(n)})" if table.units.get(n) else n for n in names])
        for row in zip(*(table.columns[n] for n in names)):
            w.writerow([csv_cell(x) for x in row])
