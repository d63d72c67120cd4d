"""Tables as files: the one CSV writer of the Python side, and the CSV and .sto readers.

Needs numpy only (opensim.bounds writes through it from an OpenSim Python).
"""
from __future__ import annotations

import csv
import numbers
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, str):
        return v
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        return repr(float(v))
    raise TypeError(f"write_csv: no CSV cell for {type(v).__name__} {v!r}")


def write_csv(path, table: Mapping[str, Sequence] | Sequence[Mapping[str, object]],
              comment: str | None = None) -> Path:
    """Write ``table`` to the CSV file ``path`` (folders made as needed) and return the path.

    ``table`` is either columns, ``{name: sequence}`` (numpy arrays or lists, all of one
    length), or rows, ``[{name: value}, ...]`` (the columns of the first row, in its order).
    Floats are written as ``repr`` writes them: the shortest text (at most 17 significant
    digits) that reads back to the same double, so a file read back gives the same numbers bit
    for bit (a replay of an inputs file by another tool is exact). Integers as integers,
    strings as they are (quoted where CSV needs it), None as an empty cell. ``comment``: a first
    line ``# comment``. One header row, ``\\n`` line ends.
    """
    if isinstance(table, Mapping):
        names = list(table)
        cols = [np.asarray(c).tolist() if isinstance(c, np.ndarray) else list(c)
                for c in table.values()]
        lengths = {len(c) for c in cols}
        if len(lengths) > 1:
            raise ValueError(f"write_csv: columns of different lengths {sorted(lengths)} for {path}")
        rows = zip(*cols)
    else:
        table = list(table)
        if not table:
            raise ValueError(f"write_csv: no rows for {path}")
        names = list(table[0])
        rows = ([r[n] for n in names] for r in table)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        if comment is not None:
            f.write(f"# {comment}\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(names)
        w.writerows([_cell(v) for v in row] for row in rows)
    return path


def read_csv_table(path) -> dict:
    """A CSV with a header row into {column: array}."""
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", dtype=float)
    return {n: np.asarray(data[n]) for n in data.dtype.names}


def read_sto(path) -> dict:
    """An OpenSim .sto/.mot file (header up to ``endheader``, then tab-separated columns)."""
    with open(path) as f:
        lines = f.read().splitlines()
    i = next(k for k, l in enumerate(lines) if l.strip().lower() == "endheader")
    header = lines[i + 1].split()
    data = np.array([[float(x) for x in l.split()] for l in lines[i + 2:] if l.strip()])
    return {h.strip(): data[:, j] for j, h in enumerate(header)}
