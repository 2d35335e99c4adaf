"""The ground-truth CSV of a motion sequence: its one reader and one writer.

    >>> from dpsym import simulate, truth
    >>> sim = simulate.scenario("walk", frames=3)
    >>> path = truth.write_truth("walk.csv", sim.truth_rows())
    >>> rows = truth.read_truth(path)
    >>> [r["frame"] for r in rows], [r["people"] for r in rows]   # the first frame is the empty scene
    ([0, 1, 2], [0, 1, 1])
    >>> sorted(rows[1])[:3]
    ['events', 'frame', 'gain']

The format: one row per frame, in order, ``frame`` 0, 1, 2, ...; ``time``
(seconds), ``people`` (how many are visible), and per person ``k``
``person<k>_bearing`` and ``person<k>_width`` in degrees (and optionally
``person<k>_distance`` in metres), empty where that person is not visible;
any other numeric columns (the simulator writes ``gain``) and an ``events``
text column (';'-separated). ``dpsym track --truth`` and ``dpsym evaluate``
read it; :class:`dpsym.simulate.Simulation` writes it.

``read_truth`` gives one dict per frame: numbers as float, empty cells as
None, ``frame`` and ``people`` as int, ``events`` as text. It reads the
whole file and checks it first: a file without a ``frame`` column, with a
column given twice, with a ``_bearing`` column whose ``_width`` is missing,
a row of more or fewer cells than the header, a cell that is not a finite
number (``nan``, ``inf`` and text are refused), a ``frame`` or ``people``
that is not an integer >= 0, a person's bearing without its width (or the
reverse) or a negative width, frames that are not 0, 1, 2, ... in order,
or (``frames`` given: the input's frame count) a row for a frame the input
does not have or no row for one it has, raises ``ValueError`` naming the
file, the line and the column (``truth.csv: line 5, column person0_width:
'nan' is not a finite number``). Blank lines are skipped. ``write_truth``
writes floats by ``repr`` (so they read back exactly) and None as an empty
cell; with ``columns`` None the columns are the union of the rows' keys in
first-seen order. It writes the file whole or not at all (at a temporary name
beside it, renamed into place: a failed write keeps the old file).
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path
from typing import Iterator, Optional, Sequence, Union

from ._files import atomic_path

__all__ = ["read_truth", "write_truth", "csv_rows"]


def csv_rows(reader, name: str, header: Sequence[str]) -> Iterator[tuple[int, list]]:
    """(line, cells) of every row after the header of a ``csv.reader``
    (``line``: where the row starts; blank lines skipped); a row of another
    length than ``header`` is a ``ValueError`` naming ``name`` and the line."""
    n = reader.line_num
    for cells in reader:
        n, line = reader.line_num, n + 1
        if not cells:
            continue
        if len(cells) != len(header):
            raise ValueError(f"{name}: line {line}: {len(cells)} cells, the header has {len(header)} "
                             f"({', '.join(header)})")
        yield line, cells

PathLike = Union[str, "os.PathLike[str]"]


def read_truth(path: PathLike, frames: Optional[int] = None) -> list:
    """A ground-truth CSV as one dict per frame (see the module's contract);
    ``frames``: the input's frame count, when known: the file must have one
    row for each of its frames, no fewer and no more."""
    name = os.fspath(path)
    with open(name, newline="", encoding="utf-8-sig") as f:
        reader = csv.reader(f)
        cols = [c.strip() for c in next(reader, [])]
        if "frame" not in cols:
            raise ValueError(f"{name}: line 1: a truth CSV needs a frame column (got {', '.join(cols) or 'none'})")
        twice = sorted({c for c in cols if cols.count(c) > 1})
        if twice:
            raise ValueError(f"{name}: line 1: the column {twice[0]} is given twice")
        for c in cols:  # a person's columns come in pairs (a scene without people has none)
            if c.endswith("_bearing") and c.replace("_bearing", "_width") not in cols:
                raise ValueError(f"{name}: line 1: a truth CSV with {c} needs {c.replace('_bearing', '_width')}")
        rows: list = []
        for line, cells in csv_rows(reader, name, cols):
            rows.append(_row(name, line, cols, cells, len(rows), frames))
        n = reader.line_num
        if frames is not None and len(rows) < frames:
            raise ValueError(f"{name}: line {n}: the file ends after frame {len(rows) - 1}, the input has {frames} "
                             f"frames: no row for frame {len(rows)}")
    return rows


def _row(name: str, line: int, cols: Sequence[str], cells: Sequence[str], expected: int,
         frames: Optional[int]) -> dict:
    """One row of a truth CSV, checked (see :func:`read_truth`)."""
    out: dict = {}
    for k, v in zip(cols, cells):
        if k == "events":
            out["events"] = v or ""
            continue
        v = v.strip()
        try:
            x = None if v == "" else float(v)
        except ValueError:
            x = math.nan
        if x is not None and not math.isfinite(x):
            raise ValueError(f"{name}: line {line}, column {k}: {v!r} is not a finite number")
        out[k] = x
    where = f"{name}: line {line}, column"
    frame = out["frame"]
    if frame is None or frame != expected:
        if frames is not None and expected >= frames:
            raise ValueError(f"{where} frame: a row for frame {expected}, which the input does not have ({frames} "
                             f"frames, numbered 0..{frames - 1})")
        raise ValueError(f"{where} frame: frame {cells[cols.index('frame')].strip()!r}, expected {expected} (one "
                         f"row per frame, in order, from 0)")
    if frames is not None and expected >= frames:
        raise ValueError(f"{where} frame: frame {expected} matches no frame of the input ({frames} frames, "
                         f"numbered 0..{frames - 1})")
    for k in ("frame", "people"):
        if out.get(k) is not None:
            if out[k] < 0 or not float(out[k]).is_integer():
                raise ValueError(f"{where} {k}: {out[k]:g} is not a count (an integer >= 0)")
            out[k] = int(out[k])
    for k in cols:
        if k.endswith("_bearing"):
            w = k.replace("_bearing", "_width")
            if (out[k] is None) != (out[w] is None):
                given, empty = (k, w) if out[k] is not None else (w, k)
                raise ValueError(f"{where} {empty}: empty, but {given} is given (a visible person has both)")
            if out[w] is not None and out[w] < 0:
                raise ValueError(f"{where} {w}: {out[w]:g} is not a width (degrees >= 0)")
    return out


def write_truth(path: PathLike, rows: Sequence[dict], columns: Optional[Sequence[str]] = None) -> Path:
    """Writes ``rows`` (one dict per frame) as a ground-truth CSV; returns its path."""
    path = Path(path)
    if columns is None:
        seen: dict = {}
        for r in rows:
            seen.update(dict.fromkeys(r))
        columns = list(seen)
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:  # whole or not at all
        wr = csv.writer(f)
        wr.writerow(columns)
        for row in rows:
            wr.writerow(["" if row.get(c) is None else (repr(row[c]) if isinstance(row[c], float) else row[c])
                         for c in columns])
    return path
