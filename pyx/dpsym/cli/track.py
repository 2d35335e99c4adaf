"""``dpsym track IN``: where something moved, the motion ROI of every frame.

    dpsym track my_video.mp4                     # raw catadioptric frames: moved or not, and where
    dpsym track panoramas/ --panorama --truth truth.csv --baseline   # hit rates, beside OpenCV MOG2
    dpsym track my_video.mp4 --method symmetry --error zscore        # the paper's symmetry ROI
    dpsym track robot1.bag robot2.bag --topic /omni/image_raw -o fleet -j 2   # fleet/robot1.track/, ...

The default method is ``fused`` (:class:`dpsym.FusedMotionDetector`,
docs/decision.md), the best motion method of docs/EVALUATION.md's held-out
table; the options of the symmetry method alone (``SYMMETRY_ONLY``) are a
usage error without ``--method symmetry``.

Writes OUT/track.csv (one row per frame, :mod:`dpsym.track`'s columns),
OUT/track.mp4 (the paper's Fig. 10) and OUT/summary.md, and prints the
summary; ``--bag-out BAG`` writes the results as a ROS 2 bag too
(:class:`dpsym.bags.BagSink`: the ROI bearings, the tracks, the annotated
frames). The job is :func:`dpsym.track.track_recording` (around
:func:`dpsym.track.run_track`) of a :class:`dpsym.track.TrackSpec`; this
module reads the flags into it and reports. Several inputs are one task
each of :func:`dpsym.jobs.run_tasks` (inline, ``-j`` worker processes or
``--scheduler`` Dask, as ``map build``), one folder ``OUT/<name>.track``
each (``--bag-out NAME``: each one's bag ``OUT/<name>.track/NAME``); the
exit code is 1 when any input failed (one line each naming it, the others'
outputs complete), docs/cli.md "Several inputs".
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any, Sequence

from .. import FusedMotionParams, MotionParams
from .. import bags
from .. import track as track_mod
from ..frames import InputError, StreamError, open_frames
from ..jobs import run_tasks
from ..track import TrackSpec, track_recording
from ..truth import read_truth
from .errors import Invocation, UsageError, one_line
from . import options
from .options import Primed, bag_options, bag_out_option, check_bag_out, common, culprit, front_end_options, \
    front_end_spec, known_frames, open_input, output_file, output_folder, output_name, params_options, \
    pipeline_params, read_file, set_flag, stem, tracker_params, worker_front_end, workers, workers_options

NAME = "track"
SUMMARY = "where something moved: the motion ROI of every frame"

DEFAULT_METHOD = "fused"
# flags of the symmetry method alone (MotionDetector: its reference and its error), and the
# MotionParams fields of a --params file they set
SYMMETRY_ONLY = (("reference_clip", "--reference-clip"), ("error", "--error"), ("update", "--update"),
                 ("update_rate", "--update-rate"))
SYMMETRY_ONLY_FIELDS = ("error", "update")


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=SUMMARY,
                       description="Decide for every frame whether something moved, and where: by default the "
                                   "fused detector (the illumination-normalised change gated by the change of "
                                   "symmetry, calibrated on the first frames; docs/decision.md), or with "
                                   "--method symmetry the paper's method (each frame's symmetry signature "
                                   "against a reference, the first N frames or --reference-clip). The column of "
                                   "the largest score is reported as a bearing. Writes OUT/track.csv (one row "
                                   "per frame), OUT/track.mp4 (the paper's Fig. 10: score bars in red, the ROI "
                                   "in green, its bearing) and OUT/summary.md, and prints the summary; with "
                                   "--bag-out also a ROS 2 bag of the results. Several inputs run in local worker "
                                   "processes (-j) or on a Dask cluster (--scheduler), as map build's, one folder "
                                   "OUT/<IN's name>.track each; the exit code is 1 when any failed (one line each "
                                   "naming it; the others' outputs are complete).")
    p.add_argument("inputs", metavar="IN", nargs="+",
                   help="video, image folder, camera index or ROS bag (--topic); several (not cameras) run in "
                        "worker processes (-j) or on Dask (--scheduler), each into its own folder")
    p.add_argument("-o", "--output", metavar="OUT", help="output folder (default: IN's name + .track); with several "
                                                         "inputs the folder of their OUT/<IN's name>.track "
                                                         "(default: the current folder)")
    p.add_argument("--csv", help="the CSV path (default OUT/track.csv; - for stdout; one input only)")
    p.add_argument("--video", help="the annotated video path (default OUT/track.mp4; one input only)")
    p.add_argument("--no-video", action="store_true", help="no annotated video")
    bag_out_option(p, "/dpsym/roi (the ROI bearing as a geometry_msgs/msg/PoseStamped, on the frames that "
                      "detected something), /dpsym/annotated (the annotated frame, sensor_msgs/msg/Image, every "
                      "frame, with --no-video too) and with --tracker /dpsym/tracks "
                      "(visualization_msgs/msg/MarkerArray)")
    p.add_argument("--reference-clip", metavar="CLIP", help="--method symmetry: a separate clip of the empty scene "
                                                             "as the reference")
    p.add_argument("--truth", metavar="CSV", action="append",
                   help="a ground truth (dpsym.simulate's CSV): adds hit columns and hit rates; with several "
                        "inputs, once per input in input order")
    p.add_argument("--baseline", action="store_true", help="also run OpenCV MOG2 on the same panoramas")
    p.add_argument("--method", choices=list(track_mod.METHODS),
                   help="fused (the default): the illumination-normalised change gated by the change of "
                        "symmetry, which decides whether something moved (columns detected and level; "
                        "docs/decision.md); the default because on docs/EVALUATION.md's held-out scenes it has no "
                        "false alarm on any scene without a mover and its ROI is on a person whenever it fires. "
                        "symmetry: the paper's symmetry signature error (--error, --update, --update-rate and "
                        "--reference-clip go with it alone), which decides too with a reference of >= 3 frames "
                        "(--reference N; docs/decision.md); or an intensity method for comparison, labelled as "
                        "such: OpenCV MOG2, frame differencing of the equalised panoramas, or frame differencing of "
                        "illumination-normalised ones (log minus its blur)")
    p.add_argument("--tracker", action="store_true",
                   help="follow the ROIs with the bearing tracker (Kalman, several targets; docs/tracking.md): "
                        "track columns in the CSV, tracks drawn in the video")
    p.add_argument("--tracker-params", metavar="FILE", help="TrackerParams file (implies --tracker)")
    p.add_argument("--fps", type=options.fps,
                   help="frame rate, > 0, for the time column (default: the video's) and the annotated video; a "
                        "bag's time column is its messages' stamps, its rate (default) the topic's messages over "
                        "the bag's duration, and the tracker steps by the stamps' differences (--method "
                        "symmetry's by 1/fps)")
    p.add_argument("--color", action="store_true", help="--panorama: keep colour panoramas (default: grey)")
    params_options(p, motion=True)
    front_end_options(p, default_polar=True, panorama_flag=True)
    bag_options(p)
    g = p.add_argument_group("several inputs")
    workers_options(g)
    common(p)
    p.set_defaults(func=run)


def _method(a) -> str:
    """--method, else the default; a flag of the symmetry method alone with
    another method is a usage error."""
    method = a.method or DEFAULT_METHOD
    if method != "symmetry":
        which = f"--method {method}" if a.method else f"the default method, {method}"
        for flag, name in SYMMETRY_ONLY:
            if getattr(a, flag, None) is not None:
                raise UsageError(f"dpsym track: {name} goes with --method symmetry, not {which} "
                                 f"(see dpsym track --help)")
    return method


def _check_params_file(a, mp) -> None:
    """A --params file that sets the symmetry method's own motion fields
    (error, update) to other than their defaults asks for that method: without
    --method, a usage error rather than the fused default silently ignoring them."""
    if a.method or not a.params:
        return
    defaults = MotionParams()
    for field in SYMMETRY_ONLY_FIELDS:
        v = getattr(mp, field)
        if v != getattr(defaults, field):
            raise UsageError(f"dpsym track: --params {a.params} sets motion.{field} {v}, which goes with "
                             f"--method symmetry, not the default method, {DEFAULT_METHOD}: give --method "
                             f"symmetry (or --method {DEFAULT_METHOD} to use only its symmetry, axes and "
                             f"hysteresis nodes)")


def _fused_params(a, explicit: bool) -> FusedMotionParams:
    """The fused detector's parameters: its defaults, with --reference, --roi-width,
    --smoothing and --peaks when given."""
    fp = FusedMotionParams()
    given = [(flag, field) for flag, field in (("reference", "reference_frames"), ("roi_width", "roi_width"),
                                               ("smoothing", "smoothing"), ("peaks", "peaks"))
             if set_flag(a, flag, fp, field)]
    try:
        fp.validate()
    except ValueError as e:
        which = "--method fused" if explicit else "(the default method, fused)"
        raise UsageError(f"dpsym track {which}: {culprit(a, e, given)}{e}") from None
    return fp


def _truths(a, srcs: Sequence) -> list:
    """The --truth rows per input (None where there is none): once, or once
    per input, each read whole and checked against its input's frames
    (``srcs``, open) before the work: a row for every frame, when the
    input's frame count is known, and none for a frame it does not have."""
    got = a.truth or []
    if got and len(got) != len(a.inputs):
        raise UsageError(f"--truth is given {len(got)} time(s) for {len(a.inputs)} input(s): give it once per "
                         f"input, in the same order")
    rows = []
    for path, src in zip(got, srcs):
        n = known_frames(src, a)
        r = read_file(read_truth, path, "--truth", frames=n)
        if n is None and src.count is not None and len(r) < src.count:  # the first --limit frames
            raise UsageError(f"--truth {path}: its {len(r)} rows (frames 0..{len(r) - 1}) end before the "
                             f"{src.count} frames of {src.name} tracked (--limit {a.limit}): no row for frame "
                             f"{len(r)}")
        rows.append(r)
    return rows or [None] * len(a.inputs)


def _reference_clip(a, grey: bool) -> None:
    """--reference-clip, opened and its first frame read before the work."""
    if a.reference_clip:
        if not os.path.exists(a.reference_clip):
            raise UsageError(f"--reference-clip {a.reference_clip}: no such file or folder")
        try:
            Primed(open_frames(a.reference_clip, grey=grey)).close()
        except (InputError, UsageError) as e:
            raise UsageError(f"--reference-clip {e}") from None


def _setup(a) -> tuple:
    """The flags read and checked: (method, front end, pipeline, motion, fused, tracker parameters)."""
    method = _method(a)
    fes = front_end_spec(a, default_polar=True)
    pp, mp = pipeline_params(a)
    _check_params_file(a, mp)
    if a.reference_clip and a.reference is None and not a.params:
        mp.reference_frames = 0  # the clip is the reference
    fused = _fused_params(a, a.method is not None) if method == "fused" else None
    tp = tracker_params(a, mp)
    return method, fes, pp, mp, fused, tp


def run(a, inv: Invocation) -> int:
    if len(a.inputs) > 1:
        return run_several(a, inv)
    a.input = a.inputs[0]
    workers(a, 1)  # checked; one input runs in this process
    method, fes, pp, mp, fused, tp = _setup(a)
    out = a.output or f"{stem(a.input)}.track"
    output_folder(out, "-o")
    grey = fes.kind is None and not a.color
    _reference_clip(a, grey)
    src = open_input(a, grey=grey, fps=a.fps)
    truths = _truths(a, [src])
    if a.csv and a.csv != "-":
        output_name(a.csv, "--csv", "csv")
    if a.video and not a.no_video:
        output_name(a.video, "--video", "video")
    os.makedirs(out, exist_ok=True)  # then the folders of the outputs exist (OUT's, or given)
    csv_path = a.csv or os.path.join(out, "track.csv")
    video_path = None if a.no_video else (a.video or os.path.join(out, "track.mp4"))
    output_file(csv_path, "--csv", "csv")
    if video_path:
        output_file(video_path, "--video", "video")
    check_bag_out(a)  # after OUT is made: the bag may go into it
    if src.fps:
        mp.frame_rate = src.fps  # the tracker's time step
    if a.write_params:
        pp.save(a.write_params, motion=mp, tracker=tp)
    spec = TrackSpec(a.input, out, csv_path, video_path, fes, pp, mp, tp, method, fused, truths[0], a.baseline,
                     a.reference_clip, a.topic, a.start, a.end, a.limit, grey, a.fps, a.bag_out)
    prog = inv.progress(src.count, "track", a.quiet, lazy=True)  # started by the job's progress(0)
    try:
        res = track_recording(spec, prog.update, src)
    except StreamError as e:
        prog.close()
        if (video_path and str(e).startswith(f"{video_path}: ")) or getattr(e, "__notes__", None):
            kept = f"{csv_path} keeps its rows"  # the video's message, or its note, says what the video keeps
        else:
            outputs = [o for o in (csv_path, video_path and "video", a.bag_out and "bag") if o]
            kept = f"the {', '.join(outputs[:-1])} and {outputs[-1]}" if len(outputs) > 1 else f"the {outputs[0]}"
            kept += f" keep{'s' if len(outputs) == 1 else ''} the frames before it"
        print(f"dpsym track: {one_line(e, kept)}", file=sys.stderr)
        return 1
    finally:
        prog.close()
    if not a.quiet:
        print(res["summary"])
    return 0


def _one(spec: TrackSpec, progress) -> dict:
    """A task of several inputs: the rows stay in the input's CSV, not in the result."""
    res = track_recording(spec, progress)
    res.pop("rows", None)
    return res


def run_several(a, inv: Invocation) -> int:
    """Several inputs: one output folder each, in worker processes or on Dask;
    exit 1 when any failed (one line each, naming it), the others' outputs complete."""
    for flag, v in (("--csv", a.csv), ("--video", a.video), ("--write-front-end", a.write_front_end)):
        if v:
            raise UsageError(f"dpsym track: {flag} names one file, which goes with one input, not "
                             f"{len(a.inputs)}: the outputs go to OUT/<IN's name>.track/")
    cameras = [x for x in a.inputs if x.isdigit() and not os.path.exists(x)]
    if cameras:
        raise UsageError(f"dpsym track: camera {cameras[0]} cannot be one of several inputs: track a camera alone")
    folders: dict = {}
    for x in a.inputs:
        name = f"{stem(x)}.track"
        if name in folders:
            raise UsageError(f"dpsym track: {folders[name]} and {x} would both write {name}: rename one, or track "
                             f"them in separate runs with -o")
        folders[name] = x
    if a.bag_out is not None and (not a.bag_out or os.path.basename(a.bag_out) != a.bag_out
                                  or a.bag_out in (".", "..")):
        raise UsageError(f"--bag-out {a.bag_out}: with several inputs, a name (no folder): each input's bag is "
                         f"OUT/<IN's name>.track/{os.path.basename(os.path.normpath(a.bag_out)) or 'bag'}")
    jobs = workers(a, len(a.inputs))
    method, fes, pp, mp, fused, tp = _setup(a)
    parent = a.output or "."
    output_folder(parent, "-o")
    grey = fes.kind is None and not a.color
    _reference_clip(a, grey)
    if a.fps:
        mp.frame_rate = a.fps
    worker_fe = worker_front_end(a)
    srcs = []
    try:
        for x in a.inputs:  # every input opens (its first frame read) before any work starts
            srcs.append(open_input(a, x, grey=grey, fps=a.fps))
        truths = _truths(a, srcs)
    finally:
        for src in srcs:
            src.close()
    total: Any = 0
    specs = []
    for x, src, truth in zip(a.inputs, srcs, truths):
        total = total + src.count if (src.count is not None and total is not None) else None
        topic = getattr(src, "topic", None)  # a bag's, chosen here: the worker reads that one
        out = os.path.join(parent, f"{stem(x)}.track")
        bag = os.path.join(out, a.bag_out) if a.bag_out else None
        if bag and os.path.lexists(bag):
            raise UsageError(f"--bag-out: {bag} exists already (a bag is written to a new path, never over one)")
        for path, kind in ((out, None), (os.path.join(out, "track.csv"), "csv"),
                           (None if a.no_video else os.path.join(out, "track.mp4"), "video")):
            if path and os.path.lexists(path) and (kind is None) != os.path.isdir(path):
                raise UsageError(f"-o {parent}: {path} exists already and is {'not ' if kind is None else ''}a "
                                 f"folder")
        specs.append(TrackSpec(x, out, os.path.join(out, "track.csv"),
                               None if a.no_video else os.path.join(out, "track.mp4"), worker_fe, pp, mp, tp,
                               method, fused, truth, a.baseline, a.reference_clip, topic, a.start, a.end,
                               a.limit, grey, a.fps, bag))
    if a.write_params:
        pp.save(a.write_params, motion=mp, tracker=tp)
    for spec in specs:
        os.makedirs(spec.output, exist_ok=True)
        if spec.bag_path:
            try:
                bags.check_bag_out(spec.bag_path, "--bag-out")
            except InputError as e:
                raise UsageError(str(e)) from None
    prog = inv.progress(total, "track", a.quiet)
    t0 = time.perf_counter()
    try:
        outcomes = run_tasks(_one, specs, jobs=jobs, scheduler=a.scheduler, progress=prog.update,
                             size=lambda r: r["frames"], name=lambda s: s.input, keep_going=True)
    finally:
        prog.close()
    failed = [o for o in outcomes if not o.ok]
    if not a.quiet:
        print("\n\n".join(o.value()["summary"] for o in outcomes if o.ok))
    for o in outcomes:
        if o.error is not None:
            kept = "its outputs keep the frames before it" if isinstance(o.error, StreamError) else ""
            print(f"dpsym track: {o.name}: {one_line(o.error, kept)}", file=sys.stderr)
    if not a.quiet:
        how = f"Dask at {a.scheduler}" if a.scheduler else f"{min(jobs, len(specs))} process(es)"
        print(f"dpsym track: {len(specs) - len(failed)} of {len(specs)} input(s) tracked ({how}, "
              f"{time.perf_counter() - t0:.1f} s) -> {os.path.abspath(parent)}", file=sys.stderr)
    return 1 if failed else 0
