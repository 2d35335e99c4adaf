"""The track job: frames -> panoramas -> motion detector -> one CSV row per
frame (the ROI bearing), scored against a ground truth when there is one,
with the annotated video of the paper's Fig. 10; and the peer a user would
try first, OpenCV's MOG2 background subtractor, on the same panoramas.

    import dpsym
    from dpsym import track
    from dpsym.frames import open_frames
    from dpsym.frontend import FrontEndSpec
    det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=3))
    res = track.run_track(open_frames("raw.mp4"), det, FrontEndSpec(polar=True).build,
                          csv_path="track.csv", video_path="track.mp4")
    res["rows"][5]["bearing"]            # degrees, -180..180

:func:`run_track` reads a frame source (:mod:`dpsym.frames`), builds the
front end at the first frame (``build_front_end(frame)``, None for
panoramas), and hands every panorama to the detector: a
:class:`dpsym.MotionDetector` (wrapped in :class:`SymmetryDetector`) or any
object with ``motion`` (a :class:`dpsym.MotionParams`), ``label``,
``own_tracker``, ``decides``, ``add_reference(pano)`` and ``apply(frame,
pano) ->`` :class:`dpsym.MotionResult` (:class:`dpsym.intensity.IntensityDetector`,
:class:`FusedDetector`). A detector with a ``twin`` (a
:class:`dpsym.intensity.PlainPanorama`, its unequalised panoramas) has the
front end's panoramas made by ``twin.panoramas(fe, frame)``, which makes the
plain panorama in the same call when it can (the same values). A detector that decides (``decides``: the fused
one, and the symmetry one with a reference of at least 3 frames) adds the
columns ``detected`` (1: something moved) and ``level`` (how far above the
scene's noise, docs/decision.md), and only its detected frames feed the
bearing tracker. The tracker's time step is the difference of two
consecutive frames' times when both are known and increasing (a bag's
header stamps, a video's frame times), else ``dt`` (a detector with its
own tracker, ``own_tracker``, steps by its ``motion.frame_rate``).
Rows go to the CSV as they are made and frames to the video, both flushed or
finalised when a frame fails (the error is raised, the outputs keep the
frames before it); a source that gives no frame at all raises
:class:`dpsym.frames.InputError` (the command line reads the first frame
before it starts). With ``bag_path``, a ROS 2 bag too
(:class:`dpsym.bags.BagSink`, finished the same way): every frame's
annotated image on ``/dpsym/annotated``, the ROI's bearing on
``/dpsym/roi`` on every frame with a bearing that is not ``detected`` 0
(reference frames have none), and with a ``tracker`` the frame's tracks on
``/dpsym/tracks`` (every frame: a reference frame clears them), each
message stamped with the frame's time (a bag input's header stamp), else
``index * dt``. ``progress(n)`` is called with 0 once the outputs are
open, then with 1 after every frame. It returns the rows, the detector's
label (``method``), the front end, the timings and, with a truth, the
per-method :class:`Summary`.

:func:`track_recording` is the whole job of one input of ``dpsym track``:
a picklable :class:`TrackSpec` (the input, its source options, the method
and its parameters, the output paths) opened, its detector built, run and
its ``summary.md`` written; the same in this process, in a worker process
or on Dask (:func:`dpsym.jobs.run_tasks`), so several inputs give the rows
one input gives.

The CSV columns (``COLUMNS``) are those of the C++ program ``dpsym-track``:
frame (0-based), time (s, empty when unknown), reference (1: the frame went
into the reference), roi_column, roi_start, roi_width, bearing (degrees,
-180..180), error (the ROI's score). With a truth (``TRUTH_COLUMNS``, the
rows of :func:`dpsym.truth.read_truth`): people (how many are visible),
truth_bearing / truth_width (person 0, the annotated one), hit (the ROI
overlaps person 0), hit_any (it overlaps someone), bearing_error (degrees
from the ROI centre to person 0). With a tracker, ``TRACK_COLUMNS``; with
the MOG2 baseline, mog2_column and mog2_bearing (and its hits).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Optional, Sequence

import cv2
import numpy as np

from . import figures
from . import (BearingTracker, FusedMotionDetector, FusedMotionParams, MotionDetector, MotionParams, OmniFrontEnd,
               PipelineParams, TrackerParams, column_bearing, motion_roi)
from .bags import BagSink, open_source
from .frames import CsvSink, FrameSource, InputError, StreamError, VideoSink, close_all, open_frames, write_text
from .frontend import FrontEndSpec
from .intensity import IntensityDetector, PlainPanorama, grey
from .angles import angle_difference

__all__ = ["COLUMNS", "TRUTH_COLUMNS", "TRACK_COLUMNS", "row", "best_track", "track_columns",
           "truth_columns_at", "visible_people", "moving_people", "truth_columns", "roi_overlaps", "bearing_overlaps", "Mog2Columns",
           "Summary", "summarise", "SymmetryDetector", "FusedDetector", "run_track", "summary_text", "SYMMETRY_LABEL",
           "FUSED_LABEL", "DECISION_COLUMNS", "METHODS", "TrackSpec", "track_recording"]

COLUMNS = ["frame", "time", "reference", "roi_column", "roi_start", "roi_width", "bearing", "error"]
TRUTH_COLUMNS = ["people", "truth_bearing", "truth_width", "hit", "hit_any", "bearing_error"]


DECISION_COLUMNS = ["detected", "level"]


def row(index: int, time: Optional[float], result) -> dict:
    """The CSV row of one :class:`dpsym.MotionResult` (with ``detected`` and
    ``level`` when the detector decides)."""
    r = {"frame": index, "time": time, "reference": bool(result.is_reference)}
    detected = getattr(result, "detected", None)
    if detected is not None:
        r.update(detected=bool(detected), level=float(result.level))
    roi = result.roi
    if roi is not None:
        r.update(roi_column=int(roi.center), roi_start=int(roi.start), roi_width=int(roi.width),
                 bearing=float(roi.bearing), error=float(roi.error))
    return r


def roi_overlaps(roi_start: int, roi_width: int, W: int, bearing: float, width: float) -> bool:
    """Whether the ROI's columns [start, start + width) (circular, W columns
    over 360 degrees) overlap a person's angular extent bearing +- width / 2:
    the ROI rectangle of the paper's Fig. 10 touches the person."""
    deg = 360.0 / W
    roi_mid = column_bearing(roi_start, W) - deg / 2 + roi_width * deg / 2  # the interval's middle
    return angle_difference(roi_mid, bearing) <= roi_width * deg / 2 + width / 2


def bearing_overlaps(bearing: float, roi_width: int, W: int, b: float, w: float) -> bool:
    """Whether an ROI of ``roi_width`` columns (of W over 360 degrees) centred
    at ``bearing`` overlaps a person's extent ``b`` +- ``w`` / 2 (degrees)."""
    return angle_difference(bearing, b) <= roi_width * 180.0 / W + w / 2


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
    out["hit_any"] = any(bearing_overlaps(bearing, roi_width, W, b, w) for _, b, w in people) if people else None
    if p0 is not None:
        out["hit"] = bearing_overlaps(bearing, roi_width, W, p0[1], p0[2])
        out["bearing_error"] = angle_difference(bearing, p0[1])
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


def moving_people(previous: Optional[dict], truth: dict) -> list:
    """(k, bearing, width) of every person of a truth row who moves: visible,
    and not visible in the ``previous`` row (None: the first frame), or whose
    bearing changed by more than 0.05 degrees or distance by more than 5 mm
    since it (a person standing still does not move)."""
    out = []
    for k, b, w in visible_people(truth):
        before = previous.get(f"person{k}_bearing") if previous is not None else None
        if before is None:
            out.append((k, b, w))
            continue
        assert previous is not None
        d0, d1 = previous.get(f"person{k}_distance"), truth.get(f"person{k}_distance")
        if angle_difference(b, float(before)) > 0.05 or (d0 is not None and d1 is not None
                                                        and abs(float(d1) - float(d0)) > 0.005):
            out.append((k, b, w))
    return out


def truth_columns(r: dict, truth: dict, W: int) -> dict:
    """The truth columns of row ``r`` from one truth row (as
    :func:`dpsym.truth.read_truth` gives: person<k>_bearing, person<k>_width,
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
            out["bearing_error"] = angle_difference(r["bearing"], p0[1])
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


# ------------------------------------------------------------------ the job

SYMMETRY_LABEL = "dpsym symmetry signatures (the paper's ROI)"


class SymmetryDetector:
    """A :class:`dpsym.MotionDetector` behind the detector calls of
    :func:`run_track` (its own tracker when ``motion.tracker``, which gets
    the detected frames' ROIs when it decides). It decides (``decides``) with
    a reference of at least 3 frames (``motion.reference_frames``; or a
    reference clip, ``reference_clip``): docs/decision.md, "The symmetry
    detector's decision"; its frames without a decision have empty
    ``detected`` and ``level``."""

    label = SYMMETRY_LABEL
    own_tracker = True

    def __init__(self, detector: MotionDetector, reference_clip: bool = False):
        self.detector = detector
        self.motion = detector.motion
        self.decides = reference_clip or self.motion.reference_frames >= 3

    def add_reference(self, pano: np.ndarray) -> None:
        self.detector.add_reference(pano)

    def apply(self, frame: np.ndarray, pano: np.ndarray):
        return self.detector.apply(pano)


FUSED_LABEL = "dpsym fused: illumination-normalised change gated by the change of symmetry (decides)"


class FusedDetector:
    """A :class:`dpsym.FusedMotionDetector` behind the detector calls of
    :func:`run_track`: it decides (``detected``, ``level``); ``front_end``, a
    :class:`dpsym.frontend.FrontEndSpec`, gives the unequalised panorama.
    ``motion`` carries the ROI width, smoothing and peaks the job reports
    with (those of the fused parameters)."""

    label = FUSED_LABEL
    own_tracker = False
    decides = True

    def __init__(self, pipeline: PipelineParams, fused: FusedMotionParams, front_end=None,
                 frame_rate: float = 15.0):
        self.detector = FusedMotionDetector(pipeline, fused)
        self.motion = MotionParams(reference_frames=fused.reference_frames, roi_width=fused.roi_width,
                                   smoothing=fused.smoothing, peaks=fused.peaks,
                                   peak_separation=fused.peak_separation, frame_rate=frame_rate)
        self.plain = self.twin = PlainPanorama(front_end)

    def add_reference(self, pano: np.ndarray) -> None:
        raise ValueError("a reference clip goes with the symmetry method")

    def apply(self, frame: np.ndarray, pano: np.ndarray):
        return self.detector.apply(grey(pano), self.plain(frame, pano))


def run_track(src, detector: Any, build_front_end: Callable[[np.ndarray], Optional[OmniFrontEnd]], *,
              csv_path: Optional[str] = None, video_path: Optional[str] = None, truth: Optional[list] = None,
              baseline: bool = False, reference_clip: Optional[str] = None,
              progress: Optional[Callable[[int], None]] = None, on_frame: Optional[Callable] = None,
              mog_training: Sequence = (), tracker: Optional[BearingTracker] = None,
              dt: float = 1.0 / 15, bag_path: Optional[str] = None) -> dict:
    """The track job over a frame source (see the module's contract)."""
    if isinstance(detector, MotionDetector):
        detector = SymmetryDetector(detector, reference_clip is not None)
    motion = detector.motion
    twin = getattr(detector, "twin", None)  # a PlainPanorama: the plain panoramas made with the panoramas
    rows: list = []
    mog_rows: list = []
    trk_rows: list = []
    fe = None
    columns = list(COLUMNS) + (DECISION_COLUMNS if detector.decides else []) + \
        (list(TRUTH_COLUMNS) if truth is not None else [])
    if baseline:
        columns += ["mog2_column", "mog2_bearing"] + (["mog2_hit", "mog2_hit_any"] if truth is not None else [])
    if tracker is not None:
        columns += TRACK_COLUMNS + (["track_hit", "track_hit_any"] if truth is not None else [])
    mog = Mog2Columns(motion.roi_width, motion.smoothing) if baseline else None
    if mog is not None:
        for pano in mog_training:
            mog.learn(pano)
    csv = CsvSink(csv_path, columns) if csv_path else None
    video: Optional[VideoSink] = None
    bag: Optional[BagSink] = None
    try:
        video = VideoSink(video_path, src.fps) if video_path else None
        bag = BagSink(bag_path, ["roi", "annotated"] + (["tracks"] if tracker is not None else []),
                      rate=1.0 / dt) if bag_path else None
    except BaseException as e:
        close_all([csv, video], e)
        raise
    t_dps = t_fe = t_mog = t_trk = 0.0
    W = None
    t_prev: Optional[float] = None  # the previous frame's time: the tracker's step when both are known
    try:
        if progress is not None:
            progress(0)
        if reference_clip is not None:
            with open_frames(reference_clip, grey=src.grey, color=src.color) as ref:
                for _, _, frame in ref:
                    if fe is None:
                        fe = build_front_end(frame)
                    pano = fe(frame) if fe is not None else frame
                    detector.add_reference(pano)
                    if mog is not None:
                        mog.learn(pano)
        with src:
            for i, t, frame in src:
                if fe is None:
                    fe = build_front_end(frame)  # None: the frames are panoramas
                t0 = time.perf_counter()
                pano = frame if fe is None else twin.panoramas(fe, frame) if twin is not None else fe(frame)
                t1 = time.perf_counter()
                res = detector.apply(frame, pano)
                t2 = time.perf_counter()
                t_fe += t1 - t0
                t_dps += t2 - t1
                W = pano.shape[1]
                r = row(i, t, res)
                gt = truth[i] if truth is not None and i < len(truth) else None
                if truth is not None:
                    if gt is None:
                        raise StreamError(f"the truth file has no row for frame {i}", i)
                    r.update(truth_columns(r, gt, W))
                tracks: list = []
                if tracker is not None and not res.is_reference:
                    t3 = time.perf_counter()
                    if detector.own_tracker:  # the MotionDetector's own (motion.tracker)
                        tracks = list(res.tracks)
                    else:
                        fired = getattr(res, "detected", None) is not False  # only detected peaks
                        step = t - t_prev if t is not None and t_prev is not None and t > t_prev else dt
                        tracks = tracker.update([(float(x.bearing), float(x.error)) for x in res.rois]
                                                if fired else [], step)
                    t_trk += time.perf_counter() - t3
                    r.update(track_columns(tracks))
                    if gt is not None:
                        best = best_track(tracks)
                        m = truth_columns_at(best.bearing if best else None, motion.roi_width, gt, W)
                        r.update(track_hit=m.get("hit"), track_hit_any=m.get("hit_any"))
                        trk_rows.append(m)
                mroi = None
                if mog is not None:
                    t3 = time.perf_counter()
                    if res.is_reference:
                        mog.learn(pano)
                    else:
                        mroi, _ = mog.apply(pano)
                        r.update(mog2_column=int(mroi.center), mog2_bearing=float(mroi.bearing))
                        if gt is not None:
                            m = truth_columns({"roi_start": mroi.start, "roi_width": mroi.width,
                                               "bearing": mroi.bearing, "reference": False}, gt, W)
                            r.update(mog2_hit=m.get("hit"), mog2_hit_any=m.get("hit_any"))
                            mog_rows.append({"hit": m.get("hit"), "hit_any": m.get("hit_any"),
                                             "bearing_error": m.get("bearing_error")})
                    t_mog += time.perf_counter() - t3
                t_prev = t
                rows.append(r)
                if csv is not None:
                    csv.write(r)
                if video is not None or on_frame is not None or bag is not None:
                    people = [(b, w) for _, b, w in visible_people(gt)] if gt is not None else []
                    label = f"frame {i}" + (f"  t={t:.2f} s" if t is not None else "") + \
                        ("  reference" if res.is_reference else "")
                    other = [(mroi, (0, 140, 255), "MOG2")] if mroi is not None else []
                    img = figures.fig10_frame(pano, res.error, res.roi, label=label, truth=people, other=other,
                                              tracks=[(x.id, x.bearing, x.confirmed) for x in tracks])
                    if video is not None:
                        video.write(img)
                    if bag is not None:
                        if r.get("bearing") is not None and r.get("detected") is not False:
                            bag.roi(i, t, r["bearing"])
                        if tracker is not None:
                            bag.tracks(i, t, [(x.id, float(x.bearing), bool(x.confirmed)) for x in tracks])
                        bag.image(i, t, img)
                    if on_frame is not None:
                        on_frame(i, frame, pano, res, img)
                if progress is not None:
                    progress(1)
        if not rows:  # an input without frames is no result (the caller may check it first)
            raise InputError(f"{getattr(src, 'name', 'the input')}: no frames")
    except BaseException as e:  # a failure of a sink's own does not replace e
        close_all([csv, video, bag], e)
        raise
    close_all([csv, video, bag])
    n = max(len(rows), 1)
    out: dict[str, Any] = {"rows": rows, "method": detector.label, "front_end": fe, "frames": len(rows), "width": W,
                           "ms_front_end": 1e3 * t_fe / n, "ms_dps": 1e3 * t_dps / n,
                           "ms_mog2": 1e3 * t_mog / n if mog else None,
                           "ms_tracker": 1e3 * t_trk / n if tracker is not None else None}
    if truth is not None:
        label = detector.label
        out["summaries"] = [Summary(label, rows, out["ms_front_end"] + out["ms_dps"])]
        if tracker is not None:
            out["summaries"].append(Summary(f"{label} + bearing tracker (best confirmed track)", trk_rows,
                                            out["ms_front_end"] + out["ms_dps"] + out["ms_tracker"]))
        if mog is not None:
            out["summaries"].append(Summary("OpenCV MOG2 foreground column sums", mog_rows,
                                            out["ms_front_end"] + out["ms_mog2"]))
    return out


def summary_text(name: str, res: dict, wall: float, csv_path: str, video_path: Optional[str],
                 bag_path: Optional[str] = None) -> str:
    """The Markdown summary of a :func:`run_track` result (``summary.md``)."""
    rows = res["rows"]
    compared = [r for r in rows if not r["reference"]]
    lines = [f"# dpsym track {os.path.basename(name)}", ""]
    if res.get("method"):
        lines.append(f"- method: {res['method']}")
    lines += [f"- frames: {res['frames']} ({res['frames'] - len(compared)} reference, {len(compared)} compared)",
              f"- time per frame: front end {res['ms_front_end']:.2f} ms, symmetry pipeline + ROI "
              f"{res['ms_dps']:.2f} ms" + (f", MOG2 {res['ms_mog2']:.2f} ms" if res.get("ms_mog2") else "")
              + f" (wall {wall:.1f} s with reading and writing)"]
    decided = [r for r in compared if r.get("detected") is not None]
    if decided:
        n = sum(1 for r in decided if r["detected"])
        lines.append(f"- motion detected on {n} of {len(decided)} compared frames")
    if compared:
        b = np.array([r["bearing"] for r in compared])
        hist, edges = np.histogram(b, bins=12, range=(-180, 180))
        k = int(np.argmax(hist))
        lines.append(f"- ROI bearings: median {np.median(b):+.1f} deg; most often in [{edges[k]:+.0f}, "
                     f"{edges[k + 1]:+.0f}) deg ({hist[k]} of {len(b)} frames)")
    lines.append(f"- CSV: {os.path.abspath(csv_path)}")
    if video_path:
        lines.append(f"- annotated video: {os.path.abspath(video_path)}")
    if bag_path:
        lines.append(f"- ROS 2 bag: {os.path.abspath(bag_path)}")
    if res.get("summaries"):
        lines += ["", "Against the ground truth (a hit: the ROI's columns overlap the person's angular extent):", "",
                  summarise(res["summaries"])]
    return "\n".join(lines)


# ------------------------------------------------------------------ one input, anywhere

METHODS = ("fused", "symmetry", "mog2", "framediff", "framediff_lognorm")


@dataclass
class TrackSpec:
    """What a worker needs to track one input (all picklable): the input
    and its source options (:func:`dpsym.bags.open_source`), the method
    (one of ``METHODS``) and its parameters (``fused``: the fused
    detector's; ``tracker``: the bearing tracker's, used when
    ``motion.tracker``), the truth rows (:func:`dpsym.truth.read_truth`)
    and the outputs (``output``: the folder of ``summary.md``;
    ``bag_path``: a ROS 2 bag of the results, :class:`dpsym.bags.BagSink`)."""
    input: str
    output: str
    csv_path: str
    video_path: Optional[str]
    front_end: FrontEndSpec
    pipeline: PipelineParams
    motion: MotionParams
    tracker: TrackerParams
    method: str = "fused"
    fused: Optional[FusedMotionParams] = None
    truth: Optional[list] = None
    baseline: bool = False
    reference_clip: Optional[str] = None
    topic: Optional[str] = None
    start: Optional[float] = None
    end: Optional[float] = None
    limit: Optional[int] = None
    grey: bool = True
    fps: Optional[float] = None
    bag_path: Optional[str] = None

    def open(self) -> FrameSource:
        """The input's frame source."""
        return open_source(self.input, topic=self.topic, start=self.start, end=self.end, limit=self.limit,
                           grey=self.grey, fps=self.fps)

    def detector(self, motion: MotionParams) -> Any:
        """The method's detector (``motion``: :attr:`motion` with the input's frame rate)."""
        if self.method == "symmetry":
            return MotionDetector(self.pipeline, motion, self.tracker)
        if self.method == "fused":
            return FusedDetector(self.pipeline, self.fused if self.fused is not None else FusedMotionParams(),
                                 self.front_end, motion.frame_rate)
        return IntensityDetector(self.method, motion, self.front_end)


def track_recording(spec: TrackSpec, progress: Optional[Callable[[int], None]] = None,
                    src: Optional[FrameSource] = None) -> dict:
    """One input tracked (``src``: its source already open, else
    :meth:`TrackSpec.open`): :func:`run_track` with the spec's detector and
    tracker, ``summary.md`` written to ``spec.output``. Returns
    :func:`run_track`'s result without the front end, with ``input``,
    ``wall`` (s) and ``summary`` (the text of ``summary.md``)."""
    motion = spec.motion.copy()
    if src is None:
        src = spec.open()
    if src.fps:
        motion.frame_rate = src.fps  # the tracker's time step
    try:
        tracker = BearingTracker(spec.tracker) if motion.tracker else None
        det = spec.detector(motion)
    except BaseException:
        src.close()
        raise
    t0 = time.perf_counter()
    res = run_track(src, det, spec.front_end.build, csv_path=spec.csv_path, video_path=spec.video_path,
                    truth=spec.truth, baseline=spec.baseline, reference_clip=spec.reference_clip,
                    progress=progress, tracker=tracker, dt=1.0 / motion.frame_rate, bag_path=spec.bag_path)
    wall = time.perf_counter() - t0
    res.pop("front_end", None)  # a compiled object: it does not pickle
    res.update(input=spec.input, wall=wall, summary=summary_text(spec.input, res, wall, spec.csv_path,
                                                                  spec.video_path, spec.bag_path))
    write_text(os.path.join(spec.output, "summary.md"), res["summary"] + "\n")
    return res
