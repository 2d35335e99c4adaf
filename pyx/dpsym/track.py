"""The track job: frames -> panoramas -> symmetry signatures -> motion ROI,
one CSV row per frame, scored against a ground truth when there is one; and
the peer a user would try first, OpenCV's MOG2 background subtractor, on the
same panoramas.

    from dpsym import MotionDetector, track
    det = MotionDetector(motion=dpsym.MotionParams(reference_frames=3))
    for pano in panoramas:
        row = track.row(i, t, det.apply(pano))

The CSV columns (``COLUMNS``) are those of the C++ program ``dpsym-track``:
frame (0-based), time (s, empty when unknown), reference (1: the frame went
into the reference), roi_column, roi_start, roi_width, bearing (degrees,
-180..180), error (the ROI's score). With a truth (``TRUTH_COLUMNS``):
people (how many are visible), truth_bearing / truth_width (person 0, the
annotated one), hit (the ROI overlaps person 0), hit_any (it overlaps
someone), bearing_error (degrees from the ROI centre to person 0).
"""

from __future__ import annotations

import csv
import math
from typing import Iterable, Optional, Sequence

import cv2
import numpy as np

from . import column_bearing, motion_roi

__all__ = ["COLUMNS", "TRUTH_COLUMNS", "TRACK_COLUMNS", "read_truth", "row", "best_track", "track_columns",
           "truth_columns_at", "visible_people", "truth_columns", "roi_overlaps", "Mog2Columns", "Summary",
           "summarise"]

COLUMNS = ["frame", "time", "reference", "roi_column", "roi_start", "roi_width", "bearing", "error"]
TRUTH_COLUMNS = ["people", "truth_bearing", "truth_width", "hit", "hit_any", "bearing_error"]


def read_truth(path: str) -> list:
    """A ground-truth CSV (the format :mod:`dpsym.simulate` writes: one row per
    frame, ``frame`` 0, 1, 2, ... and ``person<k>_bearing`` /
    ``person<k>_width`` in degrees, empty where that person is not visible) as
    one dict per frame: numbers as float, empty cells as None, ``frame`` and
    ``people`` int, ``events`` text."""
    with open(path, newline="", encoding="utf-8") as f:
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


def row(index: int, time: Optional[float], result) -> dict:
    """The CSV row of one :class:`dpsym.MotionResult`."""
    r = {"frame": index, "time": time, "reference": bool(result.is_reference)}
    roi = result.roi
    if roi is not None:
        r.update(roi_column=int(roi.center), roi_start=int(roi.start), roi_width=int(roi.width),
                 bearing=float(roi.bearing), error=float(roi.error))
    return r


def _wrap(deg: float) -> float:
    """An angle difference in [-180, 180)."""
    return (deg + 180.0) % 360.0 - 180.0


def roi_overlaps(roi_start: int, roi_width: int, W: int, bearing: float, width: float) -> bool:
    """Whether the ROI's columns [start, start + width) (circular, W columns
    over 360 degrees) overlap a person's angular extent bearing +- width / 2:
    the ROI rectangle of the paper's Fig. 10 touches the person."""
    deg = 360.0 / W
    roi_mid = column_bearing(roi_start, W) - deg / 2 + roi_width * deg / 2  # the interval's middle
    return abs(_wrap(roi_mid - bearing)) <= roi_width * deg / 2 + width / 2


TRACK_COLUMNS = ["tracks", "track_id", "track_bearing", "track_velocity", "track_std"]


def best_track(tracks: Sequence):
    """The confirmed track of the highest score this frame (ties: the older id), or None."""
    conf = [t for t in tracks if t.confirmed]
    return min(conf, key=lambda t: (-t.score, t.id)) if conf else None


def track_columns(tracks: Sequence) -> dict:
    """The CSV columns of the tracker: how many tracks are confirmed, and the best one."""
    best = best_track(tracks)
    out: dict = {"tracks": sum(1 for t in tracks if t.confirmed)}
    if best is not None:
        out.update(track_id=best.id, track_bearing=float(best.bearing), track_velocity=float(best.velocity),
                   track_std=float(best.bearing_std))
    return out


def truth_columns_at(bearing: Optional[float], roi_width: int, truth: dict, W: int) -> dict:
    """hit / hit_any / bearing_error of an ROI of ``roi_width`` columns centred
    at ``bearing`` (a track's), or misses when there is none."""
    people = visible_people(truth)
    out: dict = {}
    p0 = next((p for p in people if p[0] == 0), None)
    if bearing is None:
        out["hit_any"] = False if people else None
        if p0 is not None:
            out["hit"] = False
        return out
    deg = 360.0 / W

    def on(b, w):
        return abs(_wrap(bearing - b)) <= roi_width * deg / 2 + w / 2

    out["hit_any"] = any(on(b, w) for _, b, w in people) if people else None
    if p0 is not None:
        out["hit"] = on(p0[1], p0[2])
        out["bearing_error"] = abs(_wrap(bearing - p0[1]))
    return out


def visible_people(truth: dict) -> list:
    """(k, bearing, width) of every visible person of a truth row."""
    people = []
    k = 0
    while f"person{k}_bearing" in truth:
        b, w = truth.get(f"person{k}_bearing"), truth.get(f"person{k}_width")
        if b is not None and w is not None:
            people.append((k, float(b), float(w)))
        k += 1
    return people


def truth_columns(r: dict, truth: dict, W: int) -> dict:
    """The truth columns of row ``r`` from one truth row (as
    :func:`dpsym.simulate.read_truth` gives: person<k>_bearing, person<k>_width,
    None when that person is not visible)."""
    people = visible_people(truth)
    out: dict = {"people": len(people)}
    p0 = next((p for p in people if p[0] == 0), None)
    if p0 is not None:
        out.update(truth_bearing=p0[1], truth_width=p0[2])
    if r.get("roi_start") is not None and not r["reference"]:
        hits = [roi_overlaps(r["roi_start"], r["roi_width"], W, b, w) for _, b, w in people]
        out["hit_any"] = any(hits) if people else None
        if p0 is not None:
            out["hit"] = roi_overlaps(r["roi_start"], r["roi_width"], W, p0[1], p0[2])
            out["bearing_error"] = abs(_wrap(r["bearing"] - p0[1]))
    return out


class Mog2Columns:
    """The baseline: OpenCV MOG2 foreground on the same panoramas, its column
    sums (circularly smoothed like dpsym's error) and the ROI of their
    maximum, the same width as dpsym's. The reference frames train it."""

    def __init__(self, roi_width: int, smoothing: int = 0, history: int = 500, var_threshold: float = 16.0):
        self.roi_width, self.smoothing = roi_width, smoothing
        self.mog = cv2.createBackgroundSubtractorMOG2(history=history, varThreshold=var_threshold,
                                                      detectShadows=False)

    def learn(self, panorama: np.ndarray) -> None:
        self.mog.apply(panorama)

    def apply(self, panorama: np.ndarray):
        """The MOG2 ROI (a :class:`dpsym.MotionROI`) and the column sums."""
        fg = self.mog.apply(panorama)
        cols = (fg > 0).sum(axis=0).astype(np.float64)
        return motion_roi(cols, self.roi_width, self.smoothing), cols


class Summary:
    """Hit rates and bearing errors of one method over a run."""

    def __init__(self, name: str, rows: Sequence[dict], ms_per_frame: Optional[float] = None):
        self.name, self.ms_per_frame = name, ms_per_frame
        scored = [r for r in rows if r.get("hit") is not None]
        anyone = [r for r in rows if r.get("hit_any") is not None]
        self.frames = len(scored)
        self.hit = _rate(r["hit"] for r in scored)
        self.hit_any = _rate(r["hit_any"] for r in anyone)
        errs = sorted(r["bearing_error"] for r in scored)
        self.median_error = _quantile(errs, 0.5)
        self.p90_error = _quantile(errs, 0.9)

    def cells(self) -> list:
        def pct(v):
            return "-" if v is None else f"{100 * v:.1f} %"

        def deg(v):
            return "-" if v is None else f"{v:.1f}"

        return [self.name, str(self.frames), pct(self.hit), pct(self.hit_any), deg(self.median_error),
                deg(self.p90_error), "-" if self.ms_per_frame is None else f"{self.ms_per_frame:.2f}"]

    HEADER = ["method", "frames scored", "ROI on person 0", "ROI on anyone", "median bearing error (deg)",
              "90th pct (deg)", "ms per frame"]


def summarise(summaries: Iterable[Summary]) -> str:
    """A Markdown table of several :class:`Summary`."""
    rows = [Summary.HEADER] + [s.cells() for s in summaries]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |" for r in rows]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(lines)


def _rate(values) -> Optional[float]:
    v = list(values)
    return sum(1 for x in v if x) / len(v) if v else None


def _quantile(sorted_values: Sequence[float], q: float) -> Optional[float]:
    if not sorted_values:
        return None
    # linear interpolation between closest ranks (numpy's default)
    pos = q * (len(sorted_values) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(sorted_values) - 1)
    return sorted_values[lo] + (sorted_values[hi] - sorted_values[lo]) * (pos - lo)
