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
None, ``frame`` and ``people`` as int, ``events`` as text. A file without a
``frame`` column, with a ``_bearing`` column whose ``_width`` is missing,
with a cell that is not a number, or whose frames are not 0, 1, 2, ... in
order raises ``ValueError`` naming the line and the column. ``write_truth``
writes floats by ``repr`` (so they read back exactly) and None as an empty
cell; with ``columns`` None the columns are the union of the rows' keys in
first-seen order. It writes the file whole or not at all (at a temporary name
beside it, renamed into place: a failed write keeps the old file).
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Optional, Sequence, Union

from ._files import atomic_path

__all__ = ["read_truth", "write_truth"]

PathLike = Union[str, "os.PathLike[str]"]


def read_truth(path: PathLike) -> list:
    """A ground-truth CSV as one dict per frame (see the module's contract)."""
    with open(os.fspath(path), newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        cols = reader.fieldnames or []
        if "frame" not in cols:
            raise ValueError(f"a truth CSV needs a frame column (got {', '.join(cols) or 'none'})")
        for c in cols:  # a person's columns come in pairs (a scene without people has none)
            if c.endswith("_bearing") and c.replace("_bearing", "_width") not in cols:
                raise ValueError(f"a truth CSV with {c} needs {c.replace('_bearing', '_width')}")
        rows: list = []
        for line, r in enumerate(reader, start=2):
            out: dict = {}
            for k, v in r.items():
                if k == "events" or k is None:
                    out["events"] = v or ""
                    continue
                v = (v or "").strip()
                try:
                    out[k] = None if v == "" else float(v)
                except ValueError:
                    raise ValueError(f"line {line}, column {k}: {v!r} is not a number") from None
            if out["frame"] is None or out["frame"] != len(rows):
                raise ValueError(f"line {line}: frame {r['frame']!r}, expected {len(rows)} (one row per frame, "
                                 f"in order)")
            for k in ("frame", "people"):
                if out.get(k) is not None:
                    out[k] = int(out[k])
            rows.append(out)
    return rows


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
