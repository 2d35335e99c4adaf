"""Localisation by place maps: recordings described, maps built, frames located.

    import dpsym
    from dpsym import localisation
    from dpsym.bags import open_source
    from dpsym.frontend import FrontEndSpec
    spec = localisation.RecordingSpec("route.mp4", FrontEndSpec(polar=True), dpsym.PipelineParams(),
                                      dpsym.LocalisationParams(descriptor="axes", bands=4))
    m = localisation.build_map([localisation.describe_recording(spec)], spec.localisation,
                               settings=localisation.map_settings(spec))
    m.save("map.yml")                       # the settings too: dpsym map locate uses them
    query = open_source("query.mp4")
    rows = localisation.locate_recording(m, query, spec.front_end, spec.pipeline)
    rows[0]["label"], rows[0]["heading"]

A recording (video, image folder, image, or a ROS bag's image topic:
:func:`dpsym.bags.open_source`) becomes one descriptor per frame
(:func:`describe_recording`: front end, signature pipeline,
:func:`describe_result`: :func:`dpsym.place_descriptor` of the image
:func:`descriptor_source` names, and of the grey panorama too for 'multi'); :func:`build_map` merges recordings in input order into a
:class:`dpsym.PlaceMap` (with the :class:`dpsym.MapSettings` of
:func:`map_settings`, the front end and pipeline a query must be described
with: ``FrontEndSpec.from_map(m.settings.front_end)`` and
``m.settings.pipeline`` give them back), labelled and posed by an annotation of
:func:`read_poses` (else ``<name>:<frame>``) or posed by a bag's pose topic
(:func:`track_poses`). Recordings are described
inline, in local worker processes (``jobs``) or as tasks on a Dask
distributed cluster (``scheduler``) by :func:`run_recordings` (the task
runner :func:`dpsym.jobs.run_tasks`): the same function on the same
picklable :class:`RecordingSpec`, so the map is the same. :func:`locate_recording` gives one row per frame (``LOCATE_COLUMNS``,
with a truth also ``TRUTH_COLUMNS``; :func:`locate_rows`) and calls its
``progress(1)`` after each (a source without frames raises
:class:`dpsym.frames.InputError`). Bad input raises ``ValueError`` or
:class:`dpsym.frames.InputError`; the evaluation on simulated routes is
:mod:`dpsym.evaluate.localisation` (docs/localisation.md).

Panoramas narrower than 720 columns: :func:`pipeline_for_width` gives the
pipeline defaults for a width (:func:`default_max_radius`, the hysteresis
scaled with it; unchanged at 720 and wider), which ``dpsym map build``
applies to the fields it was not given; the functions here use the
:class:`dpsym.PipelineParams` they are given as it is, so pass
``pipeline_for_width(W)`` for the same result. :func:`axes_reach` is the
largest S of a width, above which a hysteresis leaves H empty
(docs/signatures.md, "Low-resolution panoramas").
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import cv2
import numpy as np

from . import (LocalisationParams, MapSettings, PipelineParams, PlaceMap, PlaceMatch, SignaturePipeline,
               place_descriptor, shift_heading)
from .angles import angle_difference, wrap_degrees
from .bags import PoseTrack, interpolate_poses, open_source
from .frames import InputError
from .truth import csv_rows
from .sequence import SequenceMatcher
from .frontend import FrontEndSpec
from .jobs import run_tasks

__all__ = ["uses_axes", "descriptor_source", "describe_result", "describe_panorama", "RecordingSpec", "Described", "describe_recording",
           "run_recordings", "read_poses", "POSE_COLUMNS", "track_poses", "map_settings", "build_map", "locate_rows",
           "sequence_matches", "locate_recording", "LOCATE_COLUMNS", "TRUTH_COLUMNS", "REFERENCE_WIDTH",
           "default_max_radius", "pipeline_for_width", "WIDTH_FIELDS", "axes_reach"]

LOCATE_COLUMNS = ["frame", "time", "place", "label", "score", "shift", "heading", "place_x", "place_y",
                  "place_heading", "heading_estimate"]
TRUTH_COLUMNS = ["truth_label", "truth_x", "truth_y", "truth_heading", "hit", "hit_k", "position_error",
                 "heading_error"]


# ------------------------------------------------------------------ low-resolution panoramas

#: The panorama width the pipeline's defaults (max_radius 64, hysteresis 8, 16) were set for.
REFERENCE_WIDTH = 720

#: The pipeline fields :func:`pipeline_for_width` resolves from the width (each kept when given).
WIDTH_FIELDS = ("symmetry.max_radius", "hysteresis.low", "hysteresis.high")


def default_max_radius(width: int) -> int:
    """The DPS max_radius for panoramas ``width`` columns wide when none is
    given: the same angle as 64 columns of a 720-column panorama (32
    degrees), ``round(width * 64 / 720)`` (halves up), at least 4 and at
    most 64 (so 64 at 720 columns and wider: the defaults there are
    unchanged). 120 columns: 11; 60: 5; 45 or fewer: 4. ValueError for a
    width below 1 (docs/signatures.md, "Low-resolution panoramas")."""
    if isinstance(width, bool) or not isinstance(width, (int, np.integer)) or width < 1:
        raise ValueError(f"width must be an integer >= 1 (panorama columns), got {width!r}")
    return min(64, max(4, (8 * int(width) + 45) // 90))  # round(width * 64 / 720) = floor((8w + 45) / 90)


def pipeline_for_width(width: int, base: Optional[PipelineParams] = None, given: Sequence[str] = ()) -> PipelineParams:
    """``base`` (default :class:`dpsym.PipelineParams`, not changed) for
    panoramas ``width`` columns wide: unless ``given`` names it (one of
    :data:`WIDTH_FIELDS`), ``symmetry.max_radius`` =
    :func:`default_max_radius` (width); and when max_radius was so resolved,
    the hysteresis thresholds scaled with it, ``low`` = R / 8 and ``high`` =
    R / 4 (8 and 16 at R = 64), each unless given. A max_radius that is given
    leaves the hysteresis as it is. At 720 columns and more nothing changes.
    ``dpsym map build`` applies it to the flags it was not given (and stores
    the result in the map's settings) and ``dpsym map evaluate`` to its
    route; a :class:`dpsym.PipelineParams` passed to the functions of this
    module is used as it is."""
    bad = [g for g in given if g not in WIDTH_FIELDS]
    if bad:
        raise ValueError(f"given: unknown field(s) {', '.join(map(repr, bad))}; one of {', '.join(WIDTH_FIELDS)}")
    p = base.copy() if base is not None else PipelineParams()
    R = default_max_radius(width)
    if "symmetry.max_radius" in given:
        return p
    p.symmetry.max_radius = R
    if "hysteresis.low" not in given:
        p.hysteresis.low = R / 8
    if "hysteresis.high" not in given:
        p.hysteresis.high = R / 4
    if p.hysteresis.low > p.hysteresis.high:
        raise ValueError(f"hysteresis low {p.hysteresis.low:g} > high {p.hysteresis.high:g} with max_radius {R} "
                         f"resolved for {width} columns (high = max_radius / 4 unless given, low = max_radius / 8): "
                         f"give both --low and --high, or --max-radius")
    p.validate()
    return p


def axes_reach(params: PipelineParams, width: int, height: int) -> int:
    """The largest S = PL + PR a ``width`` x ``height`` panorama allows
    under ``params`` (2 n, n = min(max_radius, floor(W/2)) under wrap,
    min(max_radius, floor((W-1)/2)) under clip, W = ``width``; a pipeline's
    orientation is vertical); hysteresis.high above it leaves H zero
    everywhere (the pipeline refuses that for the axes signature)."""
    s = params.symmetry
    n = min(s.max_radius, width // 2) if s.border == "wrap" else min(s.max_radius, (width - 1) // 2)
    return 2 * max(n, 0)


# ------------------------------------------------------------------ descriptors

def _grey_panorama(result) -> np.ndarray:
    pano = result.panorama
    return cv2.cvtColor(pano, cv2.COLOR_BGR2GRAY) if pano.ndim == 3 else pano


def uses_axes(params: LocalisationParams) -> bool:
    """Whether descriptors of ``params`` are made of H (the axes image):
    'axes', and 'multi' with ``symmetry_cue`` 'axes' or 'both'."""
    return params.descriptor == "axes" or (params.descriptor == "multi" and params.symmetry_cue != "symmetry")


def descriptor_source(result, params: LocalisationParams) -> np.ndarray:
    """The image a descriptor is built from: H (axes), S (symmetry) or the
    grey panorama (column_means, fourier) of a :class:`dpsym.PipelineResult`;
    for multi the first of its images, S or H by ``symmetry_cue`` (S for 'both',
    whose H :func:`describe_result` passes beside it)."""
    if params.descriptor == "axes" or (params.descriptor == "multi" and params.symmetry_cue == "axes"):
        return result.hysteresis
    if params.descriptor in ("symmetry", "multi"):
        return result.symmetry
    return _grey_panorama(result)


def describe_result(result, params: LocalisationParams) -> np.ndarray:
    """The descriptor of a :class:`dpsym.PipelineResult`: of its
    :func:`descriptor_source`, and for 'multi' also its grey panorama (and
    with ``symmetry_cue`` 'both' its H)."""
    if params.descriptor != "multi":
        return place_descriptor(descriptor_source(result, params), params)
    axes = result.hysteresis if params.symmetry_cue == "both" else None
    return place_descriptor(descriptor_source(result, params), params, grey=_grey_panorama(result), axes=axes)


def describe_panorama(pipeline: SignaturePipeline, panorama: np.ndarray,
                      params: Sequence[LocalisationParams]) -> list[np.ndarray]:
    """One descriptor per parameter set of one panorama (the pipeline runs
    once). An axes descriptor (or multi's axes cue) whose H cannot have a pixel (hysteresis.high
    above :func:`axes_reach` of the panorama, with a soft signature, which
    the pipeline itself allows) raises ValueError naming both."""
    pp = pipeline.params
    if any(uses_axes(p) for p in params) and pp.signature.kind != "axes":
        reach = axes_reach(pp, panorama.shape[1], panorama.shape[0])
        if pp.hysteresis.high > reach:
            raise ValueError(f"descriptor axes: hysteresis.high {pp.hysteresis.high:g} exceeds {reach}, the largest S "
                             f"of a {panorama.shape[1]}x{panorama.shape[0]} panorama (max_radius "
                             f"{pp.symmetry.max_radius}, border {pp.symmetry.border}): H would be zero everywhere; "
                             f"give hysteresis.high <= {reach} or a larger max_radius")
    res = pipeline.compute(panorama)
    return [describe_result(res, p) for p in params]


@dataclass
class RecordingSpec:
    """What a worker needs to describe one recording (all picklable)."""
    path: str
    front_end: FrontEndSpec
    pipeline: PipelineParams
    localisation: LocalisationParams
    every: int = 1
    limit: Optional[int] = None
    topic: Optional[str] = None  # a bag's image topic, start and end (dpsym.bags.open_source)
    start: Optional[float] = None
    end: Optional[float] = None


@dataclass
class Described:
    """A recording's descriptors (n, bands, W) and their frame indices and times."""
    name: str
    descriptors: np.ndarray
    frames: list = field(default_factory=list)
    times: list = field(default_factory=list)


def describe_recording(spec: RecordingSpec, progress: Optional[Callable[[int], None]] = None) -> Described:
    """Every ``every``-th frame of a recording described (a task of
    ``map build``: the same in this process, a worker process or on Dask)."""
    fes = spec.front_end
    src = open_source(spec.path, topic=spec.topic, start=spec.start, end=spec.end, limit=spec.limit,
                      grey=fes.kind is None)
    pipe, fe = None, None
    out, frames, times = [], [], []
    with src:
        for i, t, frame in src:
            if pipe is None:
                fe = fes.build(frame)
                pipe = SignaturePipeline(spec.pipeline)
            if i % spec.every == 0:
                pano = fe(frame) if fe is not None else frame
                out.append(describe_panorama(pipe, pano, [spec.localisation])[0])
                frames.append(i)
                times.append(t)
            if progress is not None:
                progress(1)
    if not out:
        raise ValueError(f"{spec.path}: no frames")
    return Described(spec.path, np.stack(out), frames, times)


def run_recordings(specs: Sequence[RecordingSpec], jobs: int = 1, scheduler: Optional[str] = None,
                   progress: Optional[Callable[[int], None]] = None) -> list[Described]:
    """Every recording described, in input order, by :func:`dpsym.jobs.run_tasks`:
    inline (one recording or ``jobs`` 1), in ``jobs`` local worker processes,
    or on the Dask distributed scheduler at ``scheduler`` (each recording a
    task). ``progress(n)`` is told the frames done (per recording when
    parallel). The first recording that fails raises
    :class:`dpsym.jobs.TaskError` naming its path (the others not started
    are cancelled)."""
    every = specs[0].every if specs else 1
    outcomes = run_tasks(describe_recording, specs, jobs=jobs, scheduler=scheduler, progress=progress,
                         size=lambda d: len(d.frames) * every, name=lambda s: s.path)
    return [o.value() for o in outcomes]


# ------------------------------------------------------------------ poses and labels

POSE_COLUMNS = ("x", "y", "heading")


def read_poses(path: str, frames: Optional[int] = None) -> dict[int, dict]:
    """A poses or labels CSV by frame: columns ``frame`` and any of
    ``label``, ``x``, ``y``, ``heading`` (a pose needs all three), read whole
    and checked before it is used. Every row has the header's cells;
    ``frame`` is an integer >= 0, given once, and below ``frames`` (the
    input's frame count, when known: a frame it does not have is a mistake,
    such as frames numbered from 1); a row's x, y and heading are all
    finite numbers, or all empty (no pose). Blank lines are skipped. A
    problem raises ValueError naming the file, the line and the column
    (``poses.csv: line 4, column x: 'nan' is not a finite number``)."""
    rows: dict[int, dict] = {}
    first_line: dict[int, int] = {}
    with open(path, newline="", encoding="utf-8-sig") as f:
        r = csv.reader(f)
        header = [c.strip() for c in next(r, [])]
        if "frame" not in header:
            raise ValueError(f"{path}: line 1: expected a CSV header with a 'frame' column, got "
                             f"{', '.join(header) or 'nothing'}")
        twice = sorted({c for c in header if header.count(c) > 1})
        if twice:
            raise ValueError(f"{path}: line 1: the column {twice[0]} is given twice")
        named = [c for c in POSE_COLUMNS if c in header]
        if named and len(named) < 3:
            raise ValueError(f"{path}: line 1: a pose needs the columns x, y and heading; "
                             f"{', '.join(c for c in POSE_COLUMNS if c not in header)} missing")
        has_pose = bool(named)
        if not has_pose and "label" not in header:
            raise ValueError(f"{path}: line 1: expected the columns label, or x, y and heading")
        for line, row in csv_rows(r, path, header):
            cell = dict(zip(header, row))
            text = cell["frame"].strip()
            try:
                i = int(text)
            except ValueError:
                raise ValueError(f"{path}: line {line}, column frame: {text!r} is not a frame number (an integer "
                                 f">= 0)") from None
            if i < 0:
                raise ValueError(f"{path}: line {line}, column frame: {i} is not a frame number (an integer >= 0)")
            if frames is not None and i >= frames:
                raise ValueError(f"{path}: line {line}, column frame: frame {i} matches no frame of the input "
                                 f"({frames} frames, numbered 0..{frames - 1})")
            if i in rows:
                raise ValueError(f"{path}: line {line}, column frame: frame {i} is given again (first on line "
                                 f"{first_line[i]})")
            e: dict = {}
            if has_pose:
                given = [c for c in POSE_COLUMNS if cell[c].strip()]
                if given and len(given) < 3:
                    empty = next(c for c in POSE_COLUMNS if c not in given)
                    raise ValueError(f"{path}: line {line}, column {empty}: empty, but {' and '.join(given)} "
                                     f"{'is' if len(given) == 1 else 'are'} given (a pose needs x, y and heading)")
                if given:
                    e["pose"] = tuple(_finite(path, line, c, cell[c]) for c in POSE_COLUMNS)
            if cell.get("label"):
                e["label"] = cell["label"]
            rows[i] = e
            first_line[i] = line
    return rows


def _finite(path: str, line: int, column: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise ValueError(f"{path}: line {line}, column {column}: {text.strip()!r} is not a finite number")
    return v


def track_poses(described: Described, track: PoseTrack) -> dict[int, dict]:
    """The annotation (as :func:`read_poses` gives) of a recording's frames
    posed by a pose topic (:func:`dpsym.bags.read_pose_topic`) at their
    times (:func:`dpsym.bags.interpolate_poses`); a frame outside the
    topic's time span has none (its place has no pose)."""
    x, y, h = interpolate_poses(track, np.asarray(described.times, dtype=np.float64))
    return {i: {"pose": (float(a), float(b), float(c))} for i, a, b, c in zip(described.frames, x, y, h)
            if np.isfinite(a)}


def map_settings(spec: RecordingSpec) -> MapSettings:
    """The :class:`dpsym.MapSettings` of a recording's descriptors: its
    front end (:meth:`dpsym.frontend.FrontEndSpec.map_front_end`) and
    pipeline, which a map stores (docs/localisation.md)."""
    return MapSettings(front_end=spec.front_end.map_front_end(), pipeline=spec.pipeline)


def build_map(described: Sequence[Described], params: LocalisationParams,
              annotations: Sequence[Optional[dict]] = (), settings: Optional[MapSettings] = None) -> PlaceMap:
    """The map of the recordings, in input order: label from the
    annotation's ``label`` (else ``<name>:<frame>``), its pose when given;
    ``settings`` (:func:`map_settings`) saved with it."""
    m = PlaceMap(params, settings=settings)
    for k, d in enumerate(described):
        ann = annotations[k] if k < len(annotations) else None
        stem = os.path.splitext(os.path.basename(os.path.normpath(d.name)))[0] or "input"
        for desc, i in zip(d.descriptors, d.frames):
            a = (ann or {}).get(i, {})
            m.add(desc, a.get("label", f"{stem}:{i}"), a.get("pose"))
    return m


# ------------------------------------------------------------------ locate

def sequence_matches(m: PlaceMap, descriptor: np.ndarray, matcher: SequenceMatcher, k: int) -> list[PlaceMatch]:
    """The k best places of a frame by ``matcher`` (a
    :class:`dpsym.sequence.SequenceMatcher` over ``m``'s places, fed this
    frame's :meth:`dpsym.PlaceMap.scores`), best first (ties: the smaller
    index), each with this frame's own score, shift and heading at that
    place (:func:`dpsym.shift_heading`)."""
    score, shift = m.scores(descriptor)
    value = matcher.push(score)
    ranked = np.lexsort((np.arange(len(value)), -value))[:k]
    out = []
    for i in ranked:
        i = int(i)
        out.append(PlaceMatch(i, m.label(i), float(score[i]), float(shift[i]), shift_heading(float(shift[i]), m.width),
                              m.pose(i)))
    return out


def locate_rows(m: PlaceMap, descriptor: np.ndarray, frame: int, t, k: int,
                truth: Optional[dict], matches: Optional[list] = None) -> dict:
    """One CSV row of ``map locate``: the best place, and the truth columns
    when ``truth`` (this frame's row of the truth CSV, possibly empty) is
    given; ``matches``: the k best places when they come from elsewhere
    (:func:`sequence_matches`), else ``m.locate``'s."""
    if matches is None:
        matches = m.locate(descriptor, k)
    b = matches[0]
    est = wrap_degrees(b.pose.heading + b.heading) if b.pose is not None else None
    row = {"frame": frame, "time": t, "place": b.index, "label": b.label, "score": round(b.score, 6),
           "shift": round(b.shift, 4), "heading": round(b.heading, 4),
           "place_x": b.pose.x if b.pose else None, "place_y": b.pose.y if b.pose else None,
           "place_heading": b.pose.heading if b.pose else None,
           "heading_estimate": round(est, 4) if est is not None else None}
    if truth is not None:
        lab = truth.get("label")
        pose = truth.get("pose")
        row["truth_label"] = lab
        row["truth_x"], row["truth_y"], row["truth_heading"] = pose if pose else (None, None, None)
        row["hit"] = int(b.label == lab) if lab is not None else None
        row["hit_k"] = int(any(x.label == lab for x in matches)) if lab is not None else None
        row["position_error"] = (round(math.hypot(b.pose.x - pose[0], b.pose.y - pose[1]), 4)
                                 if pose and b.pose else None)
        row["heading_error"] = round(angle_difference(est, pose[2]), 4) if pose and est is not None else None
    return row


def locate_recording(m: PlaceMap, src, front_end: FrontEndSpec, pipeline: PipelineParams, *, k: int = 5,
                     truth: Optional[dict] = None, truth_track: Optional[PoseTrack] = None, sink=None,
                     progress: Optional[Callable[[int], None]] = None, bag=None,
                     sequence: Optional[SequenceMatcher] = None) -> list[dict]:
    """Every frame of a frame source (:func:`dpsym.bags.open_source`, grey
    when ``front_end.kind`` is None) located in ``m``: one
    :func:`locate_rows` row per frame (``truth``: :func:`read_poses` of the
    true poses; or ``truth_track``, a bag's pose topic, the true pose at each
    frame's time, which a bag's frames have: none outside its span, no
    label), each also written to ``sink`` (a :class:`dpsym.frames.CsvSink`)
    as it is made, and to ``bag`` (a :class:`dpsym.bags.BagSink` with the
    streams ``place`` and ``pose``): the row's label, and when the place has
    a pose, the pose (place_x, place_y, heading_estimate), stamped with the
    frame's time. With ``sequence`` (a :class:`dpsym.sequence.SequenceMatcher`
    over the map's places) each frame's places are ranked by the sequence
    (:func:`sequence_matches`). The caller closes the sinks."""
    if truth is not None and truth_track is not None:
        raise ValueError("give truth or truth_track, not both")
    pipe, fe = None, None
    rows = []
    with src:
        for i, t, frame in src:
            if pipe is None:
                fe = front_end.build(frame)
                pipe = SignaturePipeline(pipeline)
            pano = fe(frame) if fe is not None else frame
            d = describe_panorama(pipe, pano, [m.params])[0]
            if truth_track is not None:
                x, y, h = interpolate_poses(truth_track, [t])
                this: Optional[dict] = {"pose": (float(x[0]), float(y[0]), float(h[0]))} if np.isfinite(x[0]) \
                    else {}
            else:
                this = truth.get(i, {}) if truth is not None else None
            row = locate_rows(m, d, i, t, k, this,
                              sequence_matches(m, d, sequence, k) if sequence is not None else None)
            if sink is not None:
                sink.write(row)
            if bag is not None:
                bag.place(i, t, row["label"])
                if row["heading_estimate"] is not None:
                    bag.pose(i, t, row["place_x"], row["place_y"], row["heading_estimate"])
            rows.append(row)
            if progress is not None:
                progress(1)
    if not rows:
        raise InputError(f"{getattr(src, 'name', 'the input')}: no frames")
    return rows
