"""``dpsym track IN``: where something moved, the motion ROI of every frame.

    dpsym track my_video.mp4                     # raw catadioptric frames: moved or not, and where
    dpsym track panoramas/ --panorama --truth truth.csv --baseline   # hit rates, beside OpenCV MOG2
    dpsym track my_video.mp4 --method symmetry --error zscore        # the paper's symmetry ROI

The default method is ``fused`` (:class:`dpsym.FusedMotionDetector`,
docs/decision.md), the best motion method of docs/EVALUATION.md's held-out
table; the options of the symmetry method alone (``SYMMETRY_ONLY``) are a
usage error without ``--method symmetry``.

Writes OUT/track.csv (one row per frame, :mod:`dpsym.track`'s columns),
OUT/track.mp4 (the paper's Fig. 10) and OUT/summary.md, and prints the
summary; ``--bag-out BAG`` writes the results as a ROS 2 bag too
(:class:`dpsym.bags.BagSink`: the ROI bearings, the tracks, the annotated
frames). The job is :func:`dpsym.track.run_track`; this module reads the
flags into its arguments and reports.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any

from .. import BearingTracker, FusedMotionParams, MotionDetector, MotionParams
from .. import track as track_mod
from ..frames import StreamError, write_text
from ..intensity import IntensityDetector
from ..truth import read_truth
from .errors import Invocation, UsageError, one_line
from .options import bag_options, bag_out_option, check_bag_out, common, front_end_options, front_end_spec, \
    need_folder, open_input, params_options, pipeline_params, read_file, stem, tracker_params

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
                                   "--bag-out also a ROS 2 bag of the results.")
    p.add_argument("input", metavar="IN", help="video, image folder, camera index or ROS bag (--topic)")
    p.add_argument("-o", "--output", metavar="OUT", help="output folder (default: IN's name + .track)")
    p.add_argument("--csv", help="the CSV path (default OUT/track.csv; - for stdout)")
    p.add_argument("--video", help="the annotated video path (default OUT/track.mp4)")
    p.add_argument("--no-video", action="store_true", help="no annotated video")
    bag_out_option(p, "/dpsym/roi (the ROI bearing as a geometry_msgs/msg/PoseStamped, on the frames that "
                      "detected something), /dpsym/annotated (the annotated frame, sensor_msgs/msg/Image, every "
                      "frame, with --no-video too) and with --tracker /dpsym/tracks "
                      "(visualization_msgs/msg/MarkerArray)")
    p.add_argument("--reference-clip", metavar="CLIP", help="--method symmetry: a separate clip of the empty scene "
                                                             "as the reference")
    p.add_argument("--truth", metavar="CSV", help="a ground truth (dpsym.simulate's CSV): adds hit columns and "
                                                  "hit rates")
    p.add_argument("--baseline", action="store_true", help="also run OpenCV MOG2 on the same panoramas")
    p.add_argument("--method", choices=["fused", "symmetry", "mog2", "framediff", "framediff_lognorm"],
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
    p.add_argument("--fps", type=float, help="frame rate for the time column (default: the video's) and the annotated "
                                             "video; a bag's time column is its messages' stamps, its rate "
                                             "(default) the topic's messages over the bag's duration, and the "
                                             "tracker steps by the stamps' differences (--method symmetry's by "
                                             "1/fps)")
    p.add_argument("--color", action="store_true", help="--panorama: keep colour panoramas (default: grey)")
    params_options(p, motion=True)
    front_end_options(p, default_polar=True, panorama_flag=True)
    bag_options(p)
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
    for flag, field in (("reference", "reference_frames"), ("roi_width", "roi_width"), ("smoothing", "smoothing"),
                        ("peaks", "peaks")):
        v = getattr(a, flag, None)
        if v is not None:
            setattr(fp, field, v)
    try:
        fp.validate()
    except ValueError as e:
        which = "--method fused" if explicit else "(the default method, fused)"
        raise UsageError(f"dpsym track {which}: {e}") from None
    return fp


def run(a, inv: Invocation) -> int:
    method = _method(a)
    fes = front_end_spec(a, default_polar=True)
    pp, mp = pipeline_params(a)
    _check_params_file(a, mp)
    truth = None
    if a.truth:
        truth = read_file(read_truth, a.truth, "--truth")
    if a.reference_clip:
        if not os.path.exists(a.reference_clip):
            raise UsageError(f"--reference-clip {a.reference_clip}: no such file or folder")
        if a.reference is None and not a.params:
            mp.reference_frames = 0  # the clip is the reference
    out = a.output or f"{stem(a.input)}.track"
    os.makedirs(out, exist_ok=True)
    csv_path = a.csv or os.path.join(out, "track.csv")
    video_path = None if a.no_video else (a.video or os.path.join(out, "track.mp4"))
    for p, flag in ((csv_path, "--csv"), (video_path, "--video")):
        if p:
            need_folder(p, flag)
    check_bag_out(a)
    tp = tracker_params(a, mp)
    src = open_input(a, grey=fes.kind is None and not a.color, fps=a.fps)
    if src.fps:
        mp.frame_rate = src.fps  # the tracker's time step
    if a.write_params:
        need_folder(a.write_params, "--write-params")
        pp.save(a.write_params, motion=mp, tracker=tp)
    tracker = BearingTracker(tp) if mp.tracker else None
    det: Any
    if method == "symmetry":
        det = MotionDetector(pp, mp, tp)
    elif method == "fused":
        det = track_mod.FusedDetector(pp, _fused_params(a, a.method is not None), fes, mp.frame_rate)
    else:
        det = IntensityDetector(method, mp, fes)
    prog = inv.progress(src.count, "track", a.quiet, lazy=True)  # started by the job's progress(0)
    t0 = time.perf_counter()
    try:
        res = track_mod.run_track(src, det, fes.build, csv_path=csv_path, video_path=video_path, truth=truth,
                                  baseline=a.baseline, reference_clip=a.reference_clip, progress=prog.update,
                                  tracker=tracker, dt=1.0 / mp.frame_rate, bag_path=a.bag_out)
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
    wall = time.perf_counter() - t0
    text = track_mod.summary_text(a.input, res, wall, csv_path, video_path, a.bag_out)
    write_text(os.path.join(out, "summary.md"), text + "\n")
    if not a.quiet:
        print(text)
    return 0
