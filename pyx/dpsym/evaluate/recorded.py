"""The evaluation of a recorded route (``dpsym map evaluate --map M
--queries REC --truth POSES.csv``): how well a map places the frames of a
recording whose true poses are known.

    from dpsym.evaluate import recorded
    rows = locate_recording(m, src, fes, pp, truth=read_poses("truth.csv"))   # dpsym.localisation
    res = recorded.route_metrics(rows, recorded.map_positions(m), within=(0.25, 0.5, 1.0), tolerance=0.5)
    print(recorded.report(res, "query.mp4", "map.yml"))
    cv2.imwrite("route.png", recorded.route_figure(rows, recorded.map_positions(m), tolerance=0.5))

The contract: ``rows`` are :func:`dpsym.localisation.locate_recording`'s
rows with the truth columns; a frame counts when it has a true position
(``truth_x``, ``truth_y``; the others are skipped and counted), and the map
must have poses (its places' positions are what "placed within d" is
measured against; a map without any is a ``ValueError``).

- **Recall within d** (for each d of ``within``, metres): the share of the
  counted frames whose best place is within d of the true position
  (``position_error <= d``; a best place without a pose is a miss). Beside
  it the **reachable** share: frames with some place of the map within d of
  their true position (no method can do better).
- **Heading error**: |heading_estimate - truth_heading| (degrees, the
  shorter way round) over the frames placed within ``tolerance``: median
  and 90th percentile.
- **Precision-recall**, for routes where a frame may come from a place the
  map does not hold: the frames are accepted in decreasing ``score``; a
  correct one is placed within ``tolerance``. At each threshold, precision
  = correct accepted / accepted and recall = correct accepted / the frames
  with a place of the map within ``tolerance`` (the ones that can be placed).
  Reported: average precision (the sum of precision times the recall gained
  at each correct frame, in [0, 1]), the recall at 100 % precision (0 when
  the best-scored frame is wrong) and its score threshold, and the curve.

:func:`route_figure` draws the route seen from above: the map's places
(grey), the frames' true path (blue) and a line from each frame's true
position to its best place, green when within ``tolerance``, red beyond.
"""

from __future__ import annotations

import math
from typing import Any, Optional, Sequence

import cv2
import numpy as np

from .. import PlaceMap

__all__ = ["DEFAULT_WITHIN", "DEFAULT_TOLERANCE", "map_positions", "route_metrics", "report", "route_figure"]

DEFAULT_WITHIN = (0.25, 0.5, 1.0, 2.0)
DEFAULT_TOLERANCE = 0.5


def map_positions(m: PlaceMap) -> np.ndarray:
    """The places' (x, y) as an N x 2 float64 array, NaN for a place without a pose."""
    out = np.full((len(m), 2), np.nan)
    for i in range(len(m)):
        p = m.pose(i)
        if p is not None:
            out[i] = (p.x, p.y)
    return out


def _value(row: dict, key: str) -> Optional[float]:
    v = row.get(key)
    if v is None or v == "":
        return None
    return float(v)


def route_metrics(rows: Sequence[dict], places: np.ndarray, within: Sequence[float] = DEFAULT_WITHIN,
                  tolerance: float = DEFAULT_TOLERANCE) -> dict:
    """The metrics of the module's contract from ``rows`` and the map's
    place positions ``places`` (:func:`map_positions`)."""
    within = sorted(float(d) for d in within)
    if not within or not all(d > 0 and math.isfinite(d) for d in within):
        raise ValueError(f"the distances must be finite and > 0, got {list(within)}")
    if not (tolerance > 0 and math.isfinite(tolerance)):
        raise ValueError(f"the tolerance must be finite and > 0, got {tolerance}")
    places = np.asarray(places, dtype=np.float64).reshape(-1, 2)
    posed = places[np.isfinite(places).all(axis=1)]
    if len(posed) == 0:
        raise ValueError("the map has no place with a pose: a recorded route is measured in metres against the "
                         "places' poses (build the map with --poses or --pose-topic)")
    counted: list[dict[str, Any]] = []
    for r in rows:
        tx, ty = _value(r, "truth_x"), _value(r, "truth_y")
        if tx is None or ty is None:
            continue
        err = _value(r, "position_error")
        nearest = float(np.min(np.hypot(posed[:, 0] - tx, posed[:, 1] - ty)))
        counted.append({"frame": int(r["frame"]), "x": tx, "y": ty, "error": err, "nearest": nearest,
                        "score": float(r["score"]), "heading_error": _value(r, "heading_error")})
    n = len(counted)
    res: dict = {"frames": len(rows), "counted": n, "skipped": len(rows) - n, "within": within,
                 "tolerance": tolerance, "places": len(places), "posed_places": len(posed)}
    if n == 0:
        raise ValueError(f"none of the {len(rows)} frame(s) has a true position: give the truth of the queries "
                         f"(--truth with x, y or --truth-topic)")
    placed = lambda f, d: f["error"] is not None and f["error"] <= d
    res["recall"] = {d: sum(placed(f, d) for f in counted) / n for d in within}
    res["reachable"] = {d: sum(f["nearest"] <= d for f in counted) / n for d in within}
    herr = [f["heading_error"] for f in counted if placed(f, tolerance) and f["heading_error"] is not None]
    res["heading_median"] = float(np.median(herr)) if herr else float("nan")
    res["heading_p90"] = float(np.percentile(herr, 90)) if herr else float("nan")
    res["heading_frames"] = len(herr)
    # precision-recall over the score: accepted in decreasing score (ties in frame order)
    order = sorted(counted, key=lambda f: (-f["score"], f["frame"]))
    possible = sum(f["nearest"] <= tolerance for f in counted)
    ok = np.array([placed(f, tolerance) for f in order], dtype=bool)
    correct = np.cumsum(ok)
    precision = correct / np.arange(1, n + 1)
    recall = correct / possible if possible else np.zeros(n)
    gained = np.diff(np.concatenate([[0.0], recall]))
    res["possible"] = possible
    res["average_precision"] = float(np.sum(precision * gained))
    lead = int(np.flatnonzero(~ok)[0]) if (~ok).any() else n  # the correct frames from the best score down
    res["recall_at_full_precision"] = float(recall[lead - 1]) if lead else 0.0
    res["threshold_at_full_precision"] = float(order[lead - 1]["score"]) if lead else float("nan")
    res["pr_curve"] = (precision.tolist(), recall.tolist(), [f["score"] for f in order])
    return res


def report(res: dict, queries: str, map_path: str, how: str = "one frame at a time") -> str:
    """The Markdown report of :func:`route_metrics`' result (``how``: the
    matching, e.g. "sequence matching over 10 frames (seqslam)")."""
    pct = lambda v: f"{v:.1%}"
    L = ["# Localisation on a recorded route", "",
         f"Queries `{queries}` against the map `{map_path}` ({res['places']} places, {res['posed_places']} with a "
         f"pose): {res['counted']} frame(s) with a true position"
         + (f" ({res['skipped']} without one, not counted)" if res["skipped"] else "") + f"; places ranked {how}.", "",
         "| within | placed | reachable |", "|---:|---:|---:|"]
    for d in res["within"]:
        L.append(f"| {d:g} m | {pct(res['recall'][d])} | {pct(res['reachable'][d])} |")
    L += ["", "placed: the best place within that distance of the true position; reachable: some place of the "
              "map is (no method can do better).", ""]
    tol = res["tolerance"]
    if res["heading_frames"]:
        L.append(f"Heading error over the {res['heading_frames']} frame(s) placed within {tol:g} m: median "
                 f"{res['heading_median']:.2f} deg, 90th percentile {res['heading_p90']:.2f} deg.")
    else:
        L.append(f"Heading error: no frame placed within {tol:g} m with a true heading.")
    L += ["", f"Precision-recall over the score (correct: within {tol:g} m; recall of the {res['possible']} "
              f"frame(s) with a place within {tol:g} m): average precision {res['average_precision']:.3f}; "
              f"recall at 100 % precision {pct(res['recall_at_full_precision'])}"
          + (f" (score >= {res['threshold_at_full_precision']:.4g})" if res["recall_at_full_precision"] > 0 else "")
          + ".", ""]
    return "\n".join(L)


def route_figure(rows: Sequence[dict], places: np.ndarray, tolerance: float = DEFAULT_TOLERANCE,
                 size: int = 640) -> np.ndarray:
    """The route from above (BGR uint8, ``size`` pixels on its longer side
    plus a margin): x to the right, y up, equal scale."""
    places = np.asarray(places, dtype=np.float64).reshape(-1, 2)
    frames = [(_value(r, "truth_x"), _value(r, "truth_y"), _value(r, "place_x"), _value(r, "place_y"),
               _value(r, "position_error")) for r in rows]
    frames = [f for f in frames if f[0] is not None and f[1] is not None]
    pts = [p for p in places if np.isfinite(p).all()] + [(f[0], f[1]) for f in frames] + \
          [(f[2], f[3]) for f in frames if f[2] is not None and f[3] is not None]
    if not pts:
        raise ValueError("nothing to draw: no place and no frame has a position")
    a = np.array(pts, dtype=np.float64)
    lo, hi = a.min(axis=0), a.max(axis=0)
    span = max(float((hi - lo).max()), 1e-9)
    margin, scale = 30, (size - 60) / span
    w = max(int(round((hi[0] - lo[0]) * scale)) + 2 * margin, 600)  # room for the legend
    h = int(round((hi[1] - lo[1]) * scale)) + 2 * margin + 20
    img = np.full((h, w, 3), 255, np.uint8)
    xy = lambda x, y: (int(round(margin + (x - lo[0]) * scale)), int(round(h - 20 - margin - (y - lo[1]) * scale)))
    for p in places:
        if np.isfinite(p).all():
            cv2.circle(img, xy(*p), 3, (150, 150, 150), -1, cv2.LINE_AA)
    for f in frames:
        if f[2] is not None and f[3] is not None:
            ok = f[4] is not None and f[4] <= tolerance
            cv2.line(img, xy(f[0], f[1]), xy(f[2], f[3]), (0, 160, 0) if ok else (0, 0, 220), 1, cv2.LINE_AA)
    path = np.array([xy(f[0], f[1]) for f in frames], np.int32)
    if len(path) > 1:
        cv2.polylines(img, [path], False, (200, 120, 0), 2, cv2.LINE_AA)
    cv2.putText(img, f"places (grey), true path (blue), match within {tolerance:g} m (green) / beyond (red)",
                (8, h - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (40, 40, 40), 1, cv2.LINE_AA)
    return img
