"""``dpsym map build | locate | evaluate``: place maps from recordings, the
place and heading of every frame, and the evaluation on simulated routes.

    dpsym map build run1.mp4 run2.mp4 -o map.yml --poses p1.csv --poses p2.csv -j 2
    dpsym map locate query.mp4 --map map.yml -o located.csv --truth truth.csv
    dpsym map build run.bag -o map.yml --topic /camera/image_raw --pose-topic /odom
    dpsym map locate run.bag --topic /omni/image_raw --map map.yml -o located.csv --bag-out located_bag
    dpsym map evaluate -o docs/LOCALISATION.md

The jobs are :mod:`dpsym.localisation` (build, locate) and
:mod:`dpsym.evaluate.localisation`; this module reads the flags, shows
progress and reports. ``build`` stores the front end and pipeline
parameters in the map (:class:`dpsym.MapSettings`); ``locate`` and
``evaluate --map`` use them (:func:`map_front_end`, :func:`map_pipeline`):
a flag that contradicts the map is a usage error naming the flag, both
values and the map, unless ``--override-map-settings``.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from typing import Optional

import numpy as np

from .. import LocalisationParams, MapSettings, PlaceMap, bags
from ..evaluate import localisation as loc_eval
from ..evaluate import recorded
from ..bags import BagSink
from ..frames import CsvSink, close_all, write_text
from ..frontend import FrontEndSpec
from ..localisation import (LOCATE_COLUMNS, TRUTH_COLUMNS, RecordingSpec, build_map, locate_recording, read_poses,
                            run_recordings, track_poses, uses_axes)
from ..sequence import METHODS as SEQUENCE_METHODS, SequenceMatcher
from ..simulate.routes import CONDITIONS, ROUTES
from . import options
from .errors import Invocation, UsageError, one_line
from .options import bag_options, bag_out_option, check_bag_out, common, culprit, finite, front_end_options, \
    front_end_spec, imwrite, integer, known_frames, need_file, open_input, output_file, params_options, \
    pipeline_params, read_file, set_flag, whole, worker_front_end, workers, workers_options

NAME = "map"
SUMMARY = "place maps: build from recordings, locate frames (place and heading), evaluate on simulated routes"


#: (argparse dest, LocalisationParams field): the flags that say what a map's descriptors are; given to locate or
#: evaluate --map, each must equal the map's
DESCRIPTOR_FLAGS = (("descriptor", "descriptor"), ("bands", "bands"), ("symmetry_cue", "symmetry_cue"),
                    ("symmetry_weight", "symmetry_weight"), ("axes_share", "axes_share"))


def _localisation_params(a, base: Optional[LocalisationParams] = None) -> LocalisationParams:
    p = base.copy() if base is not None else LocalisationParams()
    given = [(flag, name) for flag, name in DESCRIPTOR_FLAGS + (("coefficients", "fourier_coefficients"),
                                                                ("candidates", "candidates"))
             if set_flag(a, flag, p, name)]
    try:
        p.validate()
    except (ValueError, TypeError) as e:
        raise UsageError(culprit(a, e, given) + one_line(e)) from None
    return p


def _unmatched(flag: str, path: str, ann: dict, d) -> None:
    """ValueError when none of the frames of the CSV ``path`` is one of the
    frames ``d`` (a :class:`dpsym.localisation.Described` or the located
    rows) has: numbered from another origin, or for another recording."""
    frames = d.frames if hasattr(d, "frames") else [r["frame"] for r in d]
    if ann and frames and not any(i in ann for i in frames):
        raise ValueError(f"{flag} {path}: none of its frames ({min(ann)}..{max(ann)}) is a frame of "
                         f"{getattr(d, 'name', 'the input')} read ({frames[0]}..{frames[-1]}, numbered from 0): "
                         f"number its frames from 0, as the input's")


def build(a, inv: Invocation) -> int:
    output_file(a.output, "-o", "params")
    for flag in ("poses", "labels"):
        got = getattr(a, flag) or []
        if got and len(got) != len(a.inputs):
            raise UsageError(f"--{flag} is given {len(got)} time(s) for {len(a.inputs)} input(s): give it once per "
                             f"input, in the same order")
        for p in got:
            need_file(p, f"--{flag}")
    if a.poses and a.labels:
        raise UsageError("give --poses (which may have a label column) or --labels, not both")
    if a.pose_topic is not None:
        if a.poses or a.labels:
            raise UsageError(f"give --pose-topic or --{'poses' if a.poses else 'labels'}, not both")
        for path in a.inputs:
            if not bags.is_bag(path):
                raise UsageError(f"--pose-topic {a.pose_topic}: {path} is not a ROS bag (a .bag or .mcap file, "
                                 f"or a folder with metadata.yaml); --pose-topic poses every input, so every "
                                 f"input must be a bag")
    jobs = workers(a, len(a.inputs))
    pp, _ = pipeline_params(a)
    lp = _localisation_params(a)
    built_with = front_end_spec(a, default_polar=True)  # the flags checked here, once
    total: Optional[int] = 0
    topics, counts, width = [], [], None
    for path in a.inputs:  # every input opens (its first frame read, a bag's topic chosen) before any work starts
        with open_input(a, path) as src:
            total = total + src.count if (src.count is not None and total is not None) else None
            topics.append(getattr(src, "topic", None))
            counts.append(known_frames(src, a))
            if width is None:
                width = built_with.panorama_width(src.first_frame)
    # the width-dependent defaults (max_radius, hysteresis) for the panoramas' width, stored in the settings
    assert width is not None  # a map has an input, and every input its first frame
    pp = options.pipeline_for_width(a, pp, width, axes=uses_axes(lp) or pp.signature.kind == "axes")
    flag = "--poses" if a.poses else "--labels"
    csvs = a.poses or a.labels or []
    annotations = [read_file(read_poses, p, flag, frames=n) for p, n in zip(csvs, counts)]
    tracks = [bags.read_pose_topic(path, a.pose_topic) for path in a.inputs] if a.pose_topic is not None else []
    worker_fe = worker_front_end(a)
    specs = [RecordingSpec(path, worker_fe, pp, lp, a.every, a.limit, topic, a.start, a.end)
             for path, topic in zip(a.inputs, topics)]
    prog = inv.progress(total, "map build", a.quiet)
    t0 = time.perf_counter()
    try:
        described = run_recordings(specs, jobs=jobs, scheduler=a.scheduler, progress=prog.update)
    finally:
        prog.close()
    for p, ann, d in zip(csvs, annotations, described):
        _unmatched(flag, p, ann, d)
    if tracks:
        annotations = [track_poses(d, tr) for d, tr in zip(described, tracks)]
    settings = MapSettings(front_end=built_with.map_front_end(), pipeline=pp)
    m = build_map(described, lp, annotations, settings=settings)
    m.save(a.output)
    if not a.quiet:
        how = f"Dask at {a.scheduler}" if a.scheduler else f"{min(jobs, len(specs))} process(es)"
        unposed = sum(len(d.frames) - len(ann) for d, ann in zip(described, annotations)) if tracks else 0
        print(f"map build: {len(m.labels)} places of width {m.width} from {len(specs)} recording(s) ({how}, "
              f"{time.perf_counter() - t0:.1f} s) -> {a.output}"
              + (f"; {unposed} place(s) outside the time span of {a.pose_topic} have no pose" if unposed else ""),
              file=sys.stderr)
    return 0


def _open_map(a) -> PlaceMap:
    """--map loaded and checked against the descriptor flags (which no
    override changes: they are what the map's descriptors are)."""
    need_file(a.map, "--map")
    try:
        m = PlaceMap.load(a.map)
    except (RuntimeError, ValueError, TypeError) as e:
        raise UsageError(f"--map {a.map}: {' '.join(str(e).split())}")
    lp = m.params
    asked = _localisation_params(a, lp)
    for flag, name in DESCRIPTOR_FLAGS:
        if getattr(asked, name) != getattr(lp, name):
            raise UsageError(f"--{flag.replace('_', '-')} {getattr(asked, name)} contradicts --map {a.map}, which "
                             f"holds '{lp.descriptor}' descriptors of {lp.bands} band(s) (its localisation.{name} is "
                             f"{getattr(lp, name)}): build the map with the descriptor to locate with")
    if len(m) == 0:
        raise UsageError(f"--map {a.map} has no places")
    return m


# ------------------------------------------------------------------ the map's settings
#
# A map of map format 2 carries the front end and the pipeline its
# descriptors were made with (dpsym.MapSettings); locate and evaluate --map
# use them. A flag given is compared with the map's value: equal is fine, a
# different value is a usage error naming the flag, both values and the map,
# unless --override-map-settings (then the flags win over the map's
# settings, the rest stay the map's). A map without settings (map format 1)
# is located with the flags given and the defaults, as before.

OVERRIDE = "--override-map-settings"
_KIND_FLAGS = ("front_end", "hyperbolic", "omnidir", "annulus", "polar", "panorama")
# the MapFrontEndParams field -> the flag that sets it
_FE_FLAG = {"kind": None, "width": "width", "height": "height", "min_elevation": "min_elevation",
            "max_elevation": "max_elevation", "inner": "inner", "annulus": "annulus", "hyperbolic": "hyperbolic",
            "omnidir": "omnidir"}


def _flag_name(dest: str) -> str:
    return "--" + dest.replace("_", "-")


def _shown(v) -> str:
    if isinstance(v, (tuple, list, np.ndarray)):
        return ",".join(_shown(x) for x in np.asarray(v, dtype=object).reshape(-1))
    if isinstance(v, float):
        return f"{v:.17g}" if float(f"{v:g}") != v else f"{v:g}"
    return str(v)


def _first_difference(x, y, prefix: str = "") -> Optional[tuple]:
    """(key, x's value, y's value) of the first field where the parameter
    structs x and y differ (nested structs followed), else None."""
    fx, fy = x._fields(), y._fields()
    for k in fx:
        a, b = fx[k], fy[k]
        if hasattr(a, "_fields"):
            d = _first_difference(a, b, prefix + k + ".")
            if d is not None:
                return d
        elif not (bool(np.array_equal(a, b)) if isinstance(a, np.ndarray) else a == b):
            return prefix + k, a, b
    return None


def _contradiction(flag: str, given, path: str, key: str, value) -> UsageError:
    return UsageError(f"{flag} {given} contradicts --map {path}, built with {key} {value}: leave {flag} out to "
                      f"locate with the map's settings, or give {OVERRIDE} to locate with {given}")


def _fe_value(m, field: str) -> str:
    if field == "height" and m.height == 0:
        return "0 (one row per pixel of radius)"
    if field == "annulus":
        u = m.annulus
        return _shown((*u.centre, u.inner_radius, u.outer_radius))
    if field == "hyperbolic":
        return f"{_shown((m.hyperbolic.a, m.hyperbolic.b, m.hyperbolic.f))} and --centre {_shown(m.hyperbolic.centre)}"
    if field == "omnidir":
        return f"the calibration {m.omnidir!r}"
    return _shown(getattr(m, field))


def map_front_end(a, m: PlaceMap, path: str) -> "options.FrontEndSpec":
    """The front end to locate in ``m`` with: the map's (its settings) with
    the front-end flags checked against it, or, for a map without settings,
    the flags' (:func:`dpsym.cli.options.front_end_spec`)."""
    if m.settings is None:
        return front_end_spec(a, default_polar=True)
    stored = m.settings.front_end
    given = [k for k in options.SPEC_FLAGS if k != "write_front_end" and getattr(a, k, None) not in (None, False)]
    kinds = [k for k in given if k in _KIND_FLAGS]
    # a front end named by the flags is checked as it is; geometry flags alone go with the map's
    flags = front_end_spec(a, default_polar=True) if kinds else None
    try:
        spec = FrontEndSpec.from_map(stored, front_end=a.front_end if stored.kind == "file" else None,
                                     write_front_end=getattr(a, "write_front_end", None))
    except ValueError as e:  # a file map without --front-end (or --front-end for another kind)
        if not (kinds and getattr(a, "override_map_settings", False)):
            raise UsageError(f"--map {path}: {one_line(e)}") from None
        spec = None
    if flags is not None and (flags.kind or "panorama") != stored.kind:
        if getattr(a, "override_map_settings", False):
            return flags
        flag = kinds[0]
        shown = "" if isinstance(getattr(a, flag), bool) else " " + _shown(getattr(a, flag))
        raise UsageError(f"{_flag_name(flag)}{shown} contradicts --map {path}, built with the front end "
                         f"'{stored.kind}' (settings.front_end.kind): leave the front-end flags out to locate with "
                         f"the map's, or give {OVERRIDE} to locate with {_flag_name(flag)}")
    if not given or stored.kind == "file":
        assert spec is not None
        return spec
    # the flags over the map's front end, then compared with it field by field
    assert spec is not None
    changes = {k: getattr(a, k) for k in given if k not in ("polar", "panorama", "front_end")}
    try:
        merged = spec.replace(**changes)
    except ValueError as e:
        shown = ", ".join(f"{_flag_name(k)} {_shown(v)}" for k, v in changes.items())
        raise UsageError(f"{shown} with --map {path}, built with the front end '{stored.kind}' "
                         f"(settings.front_end.kind): {one_line(e)}") from None
    mine = merged.map_front_end()
    d = _first_difference(mine, stored)
    if d is None or getattr(a, "override_map_settings", False):
        return merged
    field = d[0].split(".")[0]
    if d[0] == "hyperbolic.centre":
        field, flag, value = d[0], "centre", _shown(stored.hyperbolic.centre)
    else:
        flag, value = _FE_FLAG.get(field) or field, _fe_value(stored, field)
    given_value = _shown(getattr(a, flag)) if flag != "omnidir" else f"{a.omnidir} (another calibration)"
    raise _contradiction(_flag_name(flag), given_value, path, f"settings.front_end.{field}", value)


def map_pipeline(a, m: PlaceMap, path: str):
    """The PipelineParams to locate in ``m`` with: the map's with the
    parameter flags (and --params) checked against them, or, for a map
    without settings, the flags' (:func:`dpsym.cli.options.pipeline_params`)."""
    if m.settings is None:
        return pipeline_params(a)[0]
    stored = m.settings.pipeline
    write_to, a.write_params = getattr(a, "write_params", None), None
    try:
        pipeline_params(a)  # the flags and --params checked as they are
    finally:
        a.write_params = write_to
    base = stored.copy()
    if a.params:
        file_pp = options.load(options.MotionDetector, a.params, "--params").params
        d = _first_difference(file_pp, stored)
        if d is not None and not getattr(a, "override_map_settings", False):
            raise UsageError(f"--params {a.params} contradicts --map {path}: its {d[0]} is {_shown(d[1])}, the "
                             f"map's (settings.pipeline.{d[0]}) {_shown(d[2])}: leave --params out to locate with "
                             f"the map's settings, or give {OVERRIDE} to locate with the file's")
        base = file_pp
    given = []
    for flag, stage, field in options.PIPELINE_FLAGS:
        name = field if isinstance(field, str) else field[0]
        before = getattr(getattr(base, stage), name)
        if set_flag(a, flag, getattr(base, stage), name):
            given.append((flag, field))
            after = getattr(getattr(base, stage), name)
            same = bool(np.array_equal(before, after)) if isinstance(before, (tuple, np.ndarray)) else before == after
            if not same and not getattr(a, "override_map_settings", False):
                raise _contradiction(_flag_name(flag), _shown(getattr(a, flag)), path,
                                     f"settings.pipeline.{stage}.{name}", _shown(before))
    try:
        base.validate()
    except (ValueError, TypeError) as e:
        raise UsageError(culprit(a, e, given) + one_line(e)) from None
    if write_to:
        output_file(write_to, "--write-params", "params")
        base.save(write_to)
    return base


def _truth_of(a) -> tuple:
    """(None, --truth-topic PoseTrack), checked: at most one of --truth and
    --truth-topic (the --truth rows are read by :func:`_locate_all`, with the
    input's frames)."""
    truth, track = None, None
    if a.truth and a.truth_topic:
        raise UsageError("give --truth or --truth-topic, not both")
    if a.truth:
        need_file(a.truth, "--truth")  # read with the input's frames (_locate_all)
    if a.truth_topic is not None:
        if not bags.is_bag(a.input):
            raise UsageError(f"--truth-topic {a.truth_topic}: {a.input} is not a ROS bag (a .bag or .mcap file, "
                             f"or a folder with metadata.yaml)")
        track = bags.read_pose_topic(a.input, a.truth_topic)
    return truth, track


def _locate_all(a, inv: Invocation, m: PlaceMap, track, csv_path: Optional[str], csv_flag: str, what: str,
                poses: bool = False) -> tuple:
    """Every frame of IN (a.input) located in ``m``: (the rows, the --truth
    rows or None), the rows also written to ``csv_path`` (when given, with
    ``csv_flag``) and to --bag-out (when given). --truth is read whole
    against IN's frames before the work (``poses``: it must give poses);
    when none of its frames was a frame of IN, ValueError after it."""
    matcher = None
    if a.sequence is not None:
        matcher = SequenceMatcher(len(m), method=a.sequence_method, length=a.sequence)
    pp = map_pipeline(a, m, a.map)
    fes = map_front_end(a, m, a.map)
    if m.settings is None and not a.quiet:
        print(f"{what}: --map {a.map} does not store its settings (map format 1): located with the front-end and "
              f"parameter flags given and the defaults", file=sys.stderr)
    if csv_path:
        output_file(csv_path, csv_flag, "csv")
    check_bag_out(a)
    src = open_input(a, grey=fes.kind is None, fps=a.fps)
    truth = None
    try:
        if a.truth:
            truth = read_file(read_poses, a.truth, "--truth", frames=known_frames(src, a))
            if poses and not any("pose" in e for e in truth.values()):
                raise UsageError(f"--truth {a.truth}: no row has a pose (columns frame,x,y,heading)")
    except BaseException:
        src.close()
        raise
    cols = LOCATE_COLUMNS + (TRUTH_COLUMNS if truth is not None or track is not None else [])
    try:
        sink = CsvSink(csv_path, cols) if csv_path else None
        bag = BagSink(a.bag_out, ["pose", "place"]) if getattr(a, "bag_out", None) else None
    except BaseException as e:
        close_all([src], e)
        raise
    prog = inv.progress(src.count, what, a.quiet)
    try:
        rows = locate_recording(m, src, fes, pp, k=a.k, truth=truth, truth_track=track, sink=sink,
                                progress=prog.update, bag=bag, sequence=matcher)
    except BaseException as e:
        prog.close()
        close_all([s for s in (sink, bag) if s is not None], e)
        raise
    prog.close()
    close_all([s for s in (sink, bag) if s is not None])
    if truth is not None:
        _unmatched("--truth", a.truth, truth, rows)
    return rows, truth


def locate(a, inv: Invocation) -> int:
    m = _open_map(a)
    _, track = _truth_of(a)
    rows, truth = _locate_all(a, inv, m, track, a.output, "-o", "map locate")
    n = len(rows)
    scored = [r for r in rows if truth is not None and r.get("hit") is not None]
    hits = sum(r["hit"] for r in scored)
    hits_k = sum(r["hit_k"] for r in scored)
    herr = [r["heading_error"] for r in scored if r["hit"] and r["heading_error"] is not None]
    if not a.quiet:
        s = f"map locate: {n} frame(s) against {len(m)} places -> {a.output}"
        if scored:  # over the frames whose truth has a label (the others cannot be scored)
            s += f"; recall@1 {hits / len(scored):.0%}, recall@{a.k} {hits_k / len(scored):.0%}"
            if len(scored) < n:
                s += f" of the {len(scored)} labelled frame(s)"
            if herr:
                s += f", median heading error {float(np.median(herr)):.2f} deg"
        perr = [r["position_error"] for r in rows if r.get("position_error") is not None]
        if track is not None and perr:
            s += f"; median position error {float(np.median(perr)):.3g} against {a.truth_topic}"
        print(s, file=sys.stderr)
    return 0


def _distances(text: str) -> list:
    try:
        ds = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"--within {text}: expected distances in metres separated by commas, e.g. 0.25,0.5,1") \
            from None
    if not ds or not all(d > 0 and np.isfinite(d) for d in ds):
        raise UsageError(f"--within {text}: every distance must be a finite number > 0")
    return ds


def evaluate_recorded(a, inv: Invocation) -> int:
    """map evaluate --map M --queries REC: a recorded route against its truth."""
    simulated = [f for f, v in (("--places", a.places), ("--seed", a.seed), ("--conditions", a.conditions),
                                ("--timing-places", a.timing_places), ("-j", a.jobs),
                                ("--heldout-seed", a.heldout_seed), ("--route", a.route)) if v is not None]
    if simulated:
        raise UsageError(f"{', '.join(simulated)} go{'es' if len(simulated) == 1 else ''} with the simulated route, "
                         f"not with --map (a recorded route)")
    if not a.queries:
        raise UsageError("--map needs --queries REC: the recording to locate")
    if not a.truth and not a.truth_topic:
        raise UsageError("--map needs the queries' true poses: --truth POSES.csv (frame,x,y,heading) or, for a "
                         "bag, --truth-topic TOPIC")
    within = _distances(a.within)
    if a.output:
        output_file(a.output, "-o")
    if a.plot:
        output_file(a.plot, "--plot", "image")
    a.input, a.k = a.queries, 1
    m = _open_map(a)
    places = recorded.map_positions(m)
    if not np.isfinite(places).all(axis=1).any():
        raise UsageError(f"--map {a.map}: no place has a pose; a recorded route is measured in metres against "
                         f"the places' poses (build the map with --poses or --pose-topic)")
    _, track = _truth_of(a)
    rows, _ = _locate_all(a, inv, m, track, a.csv, "--csv", "map evaluate", poses=True)
    try:
        res = recorded.route_metrics(rows, places, within, a.tolerance)
    except ValueError as e:
        raise RuntimeError(f"{a.queries}: {e}") from None
    text = recorded.report(res, a.queries, a.map, f"sequence matching over {a.sequence} frames ({a.sequence_method})"
                           if a.sequence else "one frame at a time")
    if a.output:
        write_text(a.output, text + "\n")
    if a.plot:
        imwrite(a.plot, recorded.route_figure(rows, places, a.tolerance))
    if not a.quiet:
        print(text)
    return 0


def evaluate(a, inv: Invocation) -> int:
    if a.map is not None:
        return evaluate_recorded(a, inv)
    recorded_only = [f for f, v in (("--queries", a.queries), ("--truth", a.truth), ("--truth-topic", a.truth_topic),
                                    ("--plot", a.plot), ("--csv", a.csv), ("--sequence", a.sequence)) if v is not None]
    if recorded_only:
        raise UsageError(f"{', '.join(recorded_only)} go{'es' if len(recorded_only) == 1 else ''} with --map (a "
                         f"recorded route), not with the simulated one")
    a.places = 40 if a.places is None else a.places
    a.seed = 0 if a.seed is None else a.seed
    a.route = "rooms" if a.route is None else a.route
    if a.heldout_seed is not None and a.heldout_seed == a.seed:
        raise UsageError(f"dpsym map evaluate: --heldout-seed {a.heldout_seed} is the tuning seed (--seed "
                         f"{a.seed}); a held-out seed must be another")
    a.timing_places = 10000 if a.timing_places is None else a.timing_places
    conds = a.conditions.split(",") if a.conditions else None
    bad = [c for c in (conds or []) if c not in CONDITIONS]
    if bad:
        raise UsageError(f"dpsym map evaluate: unknown condition(s) {', '.join(bad)}; one of {', '.join(CONDITIONS)}")
    if a.output:
        output_file(a.output, "-o")
    others = [f for f in ("front_end", "hyperbolic", "omnidir", "annulus", "polar", "panorama", "centre",
                          "min_elevation", "max_elevation", "write_front_end") if getattr(a, f, None)]
    if others:
        raise UsageError(f"{', '.join(options._flag(f) for f in others)}: the simulated route has its own front end "
                         f"(only --width and --height choose its panoramas' size); front-end flags go with --map")
    width = 720 if a.width is None else a.width
    height = 128 if a.height is None else a.height
    rows = max(kw["bands"] for _, kw in loc_eval.EVAL_DESCRIPTORS)
    if width < 8 or height < rows:
        raise UsageError(f"--width {width}, --height {height}: the simulated route's panoramas need a width >= 8 "
                         f"and a height >= {rows} (the most bands of the evaluated descriptors)")
    pp, _ = pipeline_params(a)
    pp = options.pipeline_for_width(a, pp, width)
    t0 = time.perf_counter()
    seeds = [a.seed] + ([a.heldout_seed] if a.heldout_seed is not None else [])
    prog = inv.progress(a.places * len(seeds), "map evaluate (places)", a.quiet)
    try:
        res = [loc_eval.evaluate(a.places, s, conds, jobs=a.jobs or 2, progress=prog.update, width=width,
                                 height=height, pipeline=pp, route=a.route) for s in seeds]
    finally:
        prog.close()
    timing = loc_eval.time_queries(sizes=(100, a.timing_places), width=width)
    text = loc_eval.report(res[0], timing, time.perf_counter() - t0,
                           f"`{platform.machine()}` ({os.cpu_count()} cores, shared)",
                           heldout=res[1] if len(res) > 1 else None)
    if a.output:
        write_text(a.output, text)
    if not a.quiet:
        print(text)
    return 0


def add_parser(sub) -> None:
    """``dpsym map build | locate | evaluate``."""
    p = sub.add_parser(NAME, help=SUMMARY,
                       description="Localisation by place descriptors of the panoramas (docs/localisation.md).")
    msub = p.add_subparsers(dest="map_command", metavar="MAP_COMMAND", parser_class=sub._parser_class)
    def usage(a, inv: Invocation) -> int:  # `dpsym map` alone, as `dpsym` alone
        p.print_help(sys.stderr)
        return 2
    p.set_defaults(func=usage)

    def sequence_options(q):
        q.add_argument("--sequence", type=whole(1, 10000), metavar="N",
                       help="rank each frame's places by sequence matching over its last N frames (the map's places "
                            "in route order; dpsym.sequence)")
        q.add_argument("--sequence-method", choices=list(SEQUENCE_METHODS), default="seqslam",
                       help="seqslam (default): the best straight line through the scores at 0.5 to 2 places a "
                            "frame; viterbi: the most likely path over the places (advancing 0 to 2 a frame)")

    def override_option(q):
        q.add_argument(OVERRIDE, action="store_true",
                       help="front-end and parameter flags (and --params) that differ from the map's stored "
                            "settings are used instead of an error (the descriptor flags must still match the "
                            "map); without it a map that stores its settings is located with them, and a flag "
                            "given must equal the map's")

    def desc_options(q, defaults: bool):
        g = q.add_argument_group("descriptor" + ("" if defaults else " (as the map's; given, they must match it)"))
        g.add_argument("--descriptor", choices=["axes", "symmetry", "column_means", "fourier", "multi"],
                       help="axes: column sums of H (default); symmetry: of S; column_means, fourier: the baselines; "
                            "multi: the bands of S (or H, or both: --symmetry-cue) and the grey bands together")
        g.add_argument("--bands", type=integer, help="horizontal bands of the panorama (default 1)")
        g.add_argument("--symmetry-cue", choices=["symmetry", "axes", "both"],
                       help="multi: the symmetry cue beside the grey bands, the bands of S (default), of H, or both")
        g.add_argument("--symmetry-weight", type=finite, metavar="W",
                       help="multi: the symmetry cue's share of the score, in [0, 1] (default 0.5; the grey bands' "
                            "is 1 - W)")
        g.add_argument("--axes-share", type=finite, metavar="A",
                       help="multi with --symmetry-cue both: H's share of the symmetry weight, in [0, 1] (default "
                            "0.5; S's is 1 - A)")
        if defaults:
            g.add_argument("--coefficients", type=integer, help="fourier: DFT coefficients per band (default 16)")
            g.add_argument("--candidates", type=integer, help="places verified by the full correlation (default 64; "
                                                          "0: all)")

    q = msub.add_parser("build", help="a place map from recordings",
                        description="Every frame (or every --every-th) of each input becomes a place: its "
                                    "descriptor, a label (from --poses or --labels, else NAME:FRAME) and a pose "
                                    "when --poses gives one, or, for bags, --pose-topic (interpolated at the "
                                    "image's stamp). Inputs run in local worker processes (-j) or on a "
                                    "Dask cluster (--scheduler), merged in input order. Panoramas narrower "
                                    "than 720 columns: unless given (--max-radius, --low, --high, --params), "
                                    "max_radius = round(W * 64 / 720), at least 4 (W the panorama width: 11 at "
                                    "120 columns), and the hysteresis low, high = max_radius / 8, / 4; the map "
                                    "stores the values, which locate uses (docs/signatures.md, \"Low-resolution "
                                    "panoramas\"). A --high no panorama of the width can reach (above 2 * "
                                    "min(max_radius, W/2)) is a usage error.")
    q.add_argument("inputs", metavar="IN", nargs="+", help="videos, image folders, images or ROS bags")
    q.add_argument("-o", "--output", required=True, metavar="MAP", help="the map file (.yml, .xml, .json)")
    q.add_argument("--poses", action="append", metavar="CSV",
                   help="per input (repeat in input order): frame,x,y,heading[,label]")
    q.add_argument("--labels", action="append", metavar="CSV", help="per input (repeat in input order): frame,label")
    q.add_argument("--pose-topic", metavar="TOPIC",
                   help="the poses from this topic of every input (all bags; nav_msgs/msg/Odometry, "
                        "geometry_msgs/msg/PoseStamped or PoseWithCovarianceStamped): x, y and the yaw in degrees "
                        "interpolated at each image's stamp; an image outside the topic's time span has no pose")
    q.add_argument("--every", type=whole(1), default=1, metavar="N", help="every N-th frame is a place (default 1)")
    workers_options(q)
    desc_options(q, True)
    bag_options(q)
    params_options(q, motion=False)
    front_end_options(q, default_polar=True, panorama_flag=True)
    common(q)
    q.set_defaults(func=build)

    q = msub.add_parser("locate", help="the place and heading of every frame of a recording",
                        description="Each frame's best place of the map: CSV columns " + ", ".join(LOCATE_COLUMNS)
                                    + "; with --truth (a poses CSV) or --truth-topic (a pose topic of the bag IN) "
                                    "also " + ", ".join(TRUTH_COLUMNS) + "; with --bag-out also a ROS 2 bag of the "
                                    "places and poses. A map that stores its settings (map format 2) "
                                    "is located with the front end and parameters it was built with; a flag "
                                    "given must equal the map's, unless --override-map-settings. A map of "
                                    "format 1 is located with the flags given and the defaults.")
    q.add_argument("input", metavar="IN", help="video, image folder, image or ROS bag (--topic)")
    q.add_argument("--map", required=True, metavar="MAP", help="a map file (dpsym map build)")
    q.add_argument("-o", "--output", required=True, metavar="CSV", help="CSV file, or - for stdout")
    q.add_argument("--fps", type=options.fps, help="frame rate, > 0, for the time column (default: the video's; a "
                                                   "bag's time column is its messages' stamps)")
    bag_out_option(q, "/dpsym/place (the best place's label, std_msgs/msg/String, every frame) and, when the "
                      "place has a pose, /dpsym/pose (geometry_msgs/msg/PoseStamped in frame map: place_x, "
                      "place_y and heading_estimate)")
    q.add_argument("-k", type=whole(1), default=5, help="places ranked per frame (hit_k; default 5)")
    q.add_argument("--truth", metavar="CSV", help="the true poses and labels (frame,x,y,heading,label)")
    q.add_argument("--truth-topic", metavar="TOPIC", help="IN a bag: the true poses from this pose topic of it, as "
                                                          "--pose-topic of build (no labels: no hit, hit_k)")
    sequence_options(q)
    desc_options(q, False)
    override_option(q)
    bag_options(q)
    params_options(q, motion=False)
    front_end_options(q, default_polar=True, panorama_flag=True)
    common(q)
    q.set_defaults(func=locate)

    q = msub.add_parser("evaluate", help="the localisation evaluation: a simulated route, or a recorded one (--map)",
                        description="Without --map: renders a route through rooms and corridors "
                                    "(dpsym.simulate.routes), builds a map of every descriptor (and the "
                                    "perfect-memory baseline) from the mapping run and locates the revisits of every "
                                    "lighting condition; times queries against maps of synthetic descriptors; "
                                    "writes the report (docs/LOCALISATION.md); --width and --height (default "
                                    "720 x 128) size its panoramas, the pipeline flags describe them, with the "
                                    "width's defaults of map build for those not given; its front-end flags are "
                                    "refused. With --map M --queries REC and the "
                                    "queries' truth (--truth or --truth-topic): a recorded route located in M, "
                                    "reported as recall within each --within distance, the heading error and "
                                    "precision-recall over the score (dpsym.evaluate.recorded), with the "
                                    "map's stored front end and parameters (as map locate).")
    q.add_argument("-o", "--output", metavar="MD", help="write the report (Markdown) here")
    g = q.add_argument_group("the simulated route (without --map)")
    g.add_argument("--places", type=whole(2), help="places of the route (default 40)")
    g.add_argument("--seed", type=options.seed, help="route seed, the tuning seed (default 0)")
    g.add_argument("--heldout-seed", type=options.seed, metavar="S",
                   help="also evaluate the route of seed S (another route, other revisits) and check the targets "
                        "there, for the configurations chosen at --seed (default: none)")
    g.add_argument("--route", choices=list(ROUTES),
                   help="the kind of route: " + "; ".join(f"{k}: {v}" for k, v in ROUTES.items())
                        + " (default rooms)")
    g.add_argument("--conditions", help="comma-separated revisit conditions (default: all of dpsym.simulate.routes.CONDITIONS)")
    g.add_argument("--timing-places", type=whole(1), help="the large synthetic map (default 10000)")
    g.add_argument("-j", "--jobs", type=whole(1), help="worker processes rendering places (default 2)")
    g = q.add_argument_group("a recorded route (--map)")
    g.add_argument("--map", metavar="MAP", help="a map file with poses (dpsym map build --poses / --pose-topic)")
    g.add_argument("--queries", metavar="REC", help="the recording to locate: video, image folder or ROS bag")
    g.add_argument("--truth", metavar="CSV", help="the queries' true poses (frame,x,y,heading[,label])")
    g.add_argument("--truth-topic", metavar="TOPIC", help="REC a bag: the true poses from this pose topic of it")
    g.add_argument("--within", default="0.25,0.5,1,2", metavar="D,D,...",
                   help="distances (m) for the recall (default 0.25,0.5,1,2)")
    g.add_argument("--tolerance", type=options.real(above=0), default=recorded.DEFAULT_TOLERANCE, metavar="D",
                   help=f"a frame is placed correctly within D m: the heading error and precision-recall "
                        f"(default {recorded.DEFAULT_TOLERANCE:g})")
    g.add_argument("--plot", metavar="PNG", help="the route from above with each frame's match")
    g.add_argument("--csv", metavar="CSV", help="also the per-frame rows (map locate's columns with the truth)")
    g.add_argument("--fps", type=options.fps, help="frame rate for the time column of a folder")
    g.add_argument("--limit", type=whole(1), metavar="N", help="locate the first N frames only")
    sequence_options(g)
    desc_options(q, False)
    override_option(g)
    bag_options(q)
    params_options(q, motion=False)
    front_end_options(q, default_polar=True, panorama_flag=True)
    q.add_argument("--quiet", "-q", action="store_true", help="no progress and no report on stdout")
    q.set_defaults(func=evaluate)
