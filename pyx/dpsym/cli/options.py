"""The option groups the commands share, and their reading into parameters.

    >>> from dpsym.cli.options import Parser, params_options, pipeline_params
    >>> p = Parser(prog="dpsym x"); params_options(p, motion=True)
    >>> pp, mp = pipeline_params(p.parse_args(["--threshold", "80", "--reference", "5"]))
    >>> pp.symmetry.threshold, mp.reference_frames
    (80.0, 5)

Parameters come from ``--params FILE`` (the file ``PipelineParams.save``
writes, which C++ reads too), then the flags override it; the front-end
flags become one :class:`dpsym.frontend.FrontEndSpec`. Every problem found
here is a :class:`dpsym.cli.errors.UsageError` (exit 2) whose message names
the flag.
"""

from __future__ import annotations

import argparse
import os
import cv2
import numpy as np

from .. import MotionDetector, MotionParams, PipelineParams, TrackerParams
from .. import bags, frames, jobs
from ..frames import FrameSource, InputError, write_image
from ..frontend import FrontEndSpec
from .errors import UsageError, one_line

__all__ = ["Parser", "params_options", "front_end_options", "common", "pipeline_params", "tracker_params",
           "front_end_spec", "front_end_fields", "bag_options", "bag_out_option", "check_bag_out", "open_input",
           "load", "need_file", "need_folder", "read_file", "stem", "imwrite", "workers_options", "workers",
           "worker_front_end"]

_PNG = [cv2.IMWRITE_PNG_COMPRESSION, 6]


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block: exit 2
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def _numbers(text: str, n: int, what: str):
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        v = ()
    if len(v) != n:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return v


def _pair(text: str):
    return _numbers(text, 2, "two numbers X,Y")


def _triple(text: str):
    return _numbers(text, 3, "three numbers A,B,C")


def _four(text: str):
    return _numbers(text, 4, "four numbers CX,CY,R_IN,R_OUT")


def params_options(p: argparse.ArgumentParser, motion: bool) -> None:
    g = p.add_argument_group("parameters (a file, then flags that override it)")
    g.add_argument("--params", metavar="FILE", help="parameter file (YAML/XML/JSON, as PipelineParams.save writes)")
    g.add_argument("--write-params", metavar="FILE", help="write the parameters in effect to FILE")
    g.add_argument("--threshold", type=float, help="DPS threshold T")
    g.add_argument("--weights", type=_triple, metavar="W1,W2,W3", help="DPS weights")
    g.add_argument("--mask", choices=["none", "band", "sector"], help="DPS search mask")
    g.add_argument("--band", type=int, help="band half-width of the band mask")
    g.add_argument("--sector", type=float, help="sector slope of the sector mask")
    g.add_argument("--max-radius", type=int, help="largest search radius of DPS")
    g.add_argument("--border", choices=["clip", "wrap"], help="DPS border (wrap: a 360-degree panorama)")
    g.add_argument("--axes-radius", type=int, help="non-maxima suppression radius along rows")
    g.add_argument("--low", type=float, help="hysteresis low threshold")
    g.add_argument("--high", type=float, help="hysteresis high threshold")
    if motion:
        g.add_argument("--reference", type=int, metavar="N", help="the first N frames form the reference (fused: "
                                                                   "default 8, at least 3; symmetry: default 1)")
        g.add_argument("--update", choices=["fixed", "running"], help="--method symmetry: reference update")
        g.add_argument("--update-rate", type=float, help="--method symmetry: weight of the newest signature under "
                                                         "running")
        g.add_argument("--smoothing", type=int, help="circular smoothing of the error (columns each side)")
        g.add_argument("--roi-width", type=int, help="ROI width in columns")
        g.add_argument("--peaks", type=int, help="how many peaks of the score become ROIs (default 1; 3 with "
                                                 "--tracker)")
        g.add_argument("--error", choices=["paper", "zscore", "signature_difference", "symmetry_difference"],
                       help="--method symmetry: the error compared per column (default: the paper's; "
                            "docs/signatures.md)")


def front_end_options(p: argparse.ArgumentParser, default_polar: bool, panorama_flag: bool) -> None:
    g = p.add_argument_group("front end (raw catadioptric frame -> panorama)")
    how = g.add_mutually_exclusive_group()
    how.add_argument("--front-end", metavar="FILE", help="a front end file (OmniFrontEnd.save)")
    how.add_argument("--hyperbolic", type=_triple, metavar="A,B,F",
                     help="a hyperboloidal mirror: semi-axes a, b and focal length f in pixels (with --centre)")
    how.add_argument("--omnidir", metavar="CALIB", help="a cv::omnidir calibration file (camera_matrix, "
                                                        "distortion_coefficients, xi)")
    how.add_argument("--annulus", type=_four, metavar="CX,CY,R_IN,R_OUT",
                     help="no calibration, a known ring: unwrap linearly in radius between R_IN and R_OUT "
                          "around (CX, CY)")
    how.add_argument("--polar", action="store_true",
                     help="no calibration: find the rim on the first frame and unwrap linearly in radius"
                          + (" (the default)" if default_polar else ""))
    if panorama_flag:
        how.add_argument("--panorama", action="store_true", help="the frames are panoramas already (no front end)")
    g.add_argument("--centre", type=_pair, metavar="CX,CY", help="image centre of the mirror axis (--hyperbolic)")
    g.add_argument("--width", type=int, help="panorama width (default 720)")
    g.add_argument("--height", type=int, help="panorama height (default: 120, or the annulus's radius for --polar)")
    g.add_argument("--min-elevation", type=float, help="lowest elevation (deg) of a calibrated panorama")
    g.add_argument("--max-elevation", type=float, help="highest elevation (deg) of a calibrated panorama")
    g.add_argument("--inner", type=float, default=0.2,
                   help="--polar: inner radius as a fraction of the rim radius (default 0.2)")
    g.add_argument("--write-front-end", metavar="FILE", help="write the front end in effect to FILE")


def common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", "-q", action="store_true", help="no progress and no summary")
    p.add_argument("--limit", type=int, metavar="N", help="stop after N frames")


def bag_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("ROS bags (IN a .bag or .mcap file or a ROS 2 bag folder; needs pip install dpsym[ros])")
    g.add_argument("--topic", metavar="TOPIC", help="the image topic (sensor_msgs/msg/Image or CompressedImage; "
                                                    "default: the bag's only image topic)")
    g.add_argument("--start", type=float, metavar="S", help="from S seconds after the bag's first message")
    g.add_argument("--end", type=float, metavar="S", help="up to S seconds after the bag's first message")


def bag_out_option(p: argparse.ArgumentParser, what: str) -> None:
    """``--bag-out BAG``: the results as a new ROS 2 bag (MCAP); ``what`` says which."""
    p.add_argument("--bag-out", metavar="BAG",
                   help=f"also write the results as a ROS 2 bag, a new folder BAG (MCAP storage; needs pip install "
                        f"dpsym[ros]): {what}, every message stamped with its frame's time (a bag's header stamp; "
                        f"see docs/cli.md)")


def check_bag_out(a) -> None:
    """--bag-out, when given, names a new path in an existing folder, and rosbags is installed."""
    if getattr(a, "bag_out", None):
        try:
            bags.check_bag_out(a.bag_out, "--bag-out")
        except InputError as e:
            raise UsageError(str(e)) from None
def workers_options(p: argparse.ArgumentParser) -> None:
    """-j and --scheduler: where the inputs run (:func:`dpsym.jobs.run_tasks`)."""
    p.add_argument("-j", "--jobs", type=int, help="local worker processes (default: one per input, at most the "
                                                  "cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run each input as a task on this Dask distributed "
                                                          "scheduler (needs dpsym[dask]; the workers read and "
                                                          "write the paths given)")


def workers(a, inputs: int) -> int:
    """The local worker processes of -j (checked; default one per input, at
    most the cores); --scheduler needs Dask distributed."""
    if a.jobs is not None and a.jobs < 1:
        raise UsageError(f"-j must be at least 1, got {a.jobs}")
    if a.scheduler is not None:
        try:
            jobs.need_dask()
        except ImportError as e:
            raise UsageError(f"--scheduler needs {e}") from None
    return a.jobs if a.jobs is not None else min(inputs, os.cpu_count() or 1)


def open_input(a, **kw) -> FrameSource:
    """The frame source of IN (``a.input``): a ROS bag with --topic, --start
    and --end (:func:`dpsym.bags.open_source`), else a video, image, folder
    or camera; ``kw`` as :func:`dpsym.frames.open_frames` takes them."""
    return bags.open_source(a.input, topic=getattr(a, "topic", None), start=getattr(a, "start", None),
                            end=getattr(a, "end", None), limit=a.limit, **kw)


def load(cls, path: str, flag: str):
    """``cls.load(path)``; a file that does not parse or holds something else is the caller's to fix."""
    try:
        return cls.load(path)
    except (RuntimeError, ValueError, TypeError, cv2.error) as e:
        raise UsageError(f"{flag} {path}: {one_line(e)}")


def need_file(path: str, flag: str) -> None:
    """UsageError unless ``path`` (given with ``flag``) is an existing file."""
    try:
        frames.need_file(path, flag)
    except InputError as e:
        raise UsageError(str(e)) from None


def need_folder(path: str, flag: str) -> None:
    """UsageError unless the folder of ``path`` (given with ``flag``) exists."""
    try:
        frames.need_folder(path, flag)
    except InputError as e:
        raise UsageError(str(e)) from None


def read_file(reader, path: str, flag: str):
    """``reader(path)`` of the file given with ``flag``; a missing file or one
    the reader refuses (ValueError, KeyError, OSError) is a usage error."""
    need_file(path, flag)
    try:
        return reader(path)
    except (OSError, ValueError, KeyError) as e:
        raise UsageError(f"{flag} {path}: {e}") from None


def pipeline_params(a) -> tuple:
    """(PipelineParams, MotionParams) from --params and the flags."""
    if a.params:
        need_file(a.params, "--params")
        det = load(MotionDetector, a.params, "--params")  # one read of the detector's nodes
        pp, mp = det.params, det.motion
    else:
        pp, mp = PipelineParams(), MotionParams()
    s = pp.symmetry
    for flag, field in (("threshold", "threshold"), ("weights", "weights"), ("mask", "mask"), ("band", "band"),
                        ("sector", "sector"), ("max_radius", "max_radius"), ("border", "border")):
        v = getattr(a, flag, None)
        if v is not None:
            setattr(s, field, v)
    if getattr(a, "axes_radius", None) is not None:
        pp.axes.radius = a.axes_radius
    for flag in ("low", "high"):
        if getattr(a, flag, None) is not None:
            setattr(pp.hysteresis, flag, getattr(a, flag))
    for flag, field in (("reference", "reference_frames"), ("update", "update"), ("update_rate", "update_rate"),
                        ("smoothing", "smoothing"), ("roi_width", "roi_width"), ("peaks", "peaks"),
                        ("error", "error")):
        v = getattr(a, flag, None)
        if v is not None:
            setattr(mp, field, v)
    pp.validate()
    mp.validate()
    if getattr(a, "write_params", None) and not hasattr(a, "tracker"):  # track writes its own, with the tracker
        need_folder(a.write_params, "--write-params")
        pp.save(a.write_params, motion=mp)
    return pp, mp


def tracker_params(a, mp: MotionParams) -> TrackerParams:
    """The tracker of ``track``: --tracker-params, else the --params file's
    "tracker" node (defaults when it has none); --tracker switches it on."""
    if a.tracker_params:
        need_file(a.tracker_params, "--tracker-params")
        tp = load(TrackerParams, a.tracker_params, "--tracker-params")
    elif a.params:
        tp = load(MotionDetector, a.params, "--params").tracker
    else:
        tp = TrackerParams()
    if a.tracker or a.tracker_params:
        mp.tracker = True
        if a.peaks is None and not a.params:
            mp.peaks = 3  # the tracker picks among the strongest peaks
    return tp


_SPEC_FLAGS = ("front_end", "hyperbolic", "omnidir", "annulus", "polar", "panorama", "centre", "width", "height",
               "min_elevation", "max_elevation", "inner", "write_front_end")


def front_end_fields(a) -> dict:
    """The front-end flags as :class:`dpsym.frontend.FrontEndSpec` keywords."""
    kw = {k: getattr(a, k, None) for k in _SPEC_FLAGS}
    kw["polar"], kw["panorama"] = bool(kw["polar"]), bool(kw["panorama"])
    if kw["inner"] is None:
        kw["inner"] = 0.2
    return kw


def front_end_spec(a, default_polar: bool) -> FrontEndSpec:
    """The :class:`dpsym.frontend.FrontEndSpec` the flags ask for; its
    problems are usage errors."""
    try:
        return FrontEndSpec(**front_end_fields(a), default_polar=default_polar)
    except ValueError as e:
        raise UsageError(str(e)) from None


def worker_front_end(a) -> FrontEndSpec:
    """The front end the workers of several inputs build (no
    --write-front-end: each input has its own; the flags were checked by
    :func:`front_end_spec`)."""
    kw = front_end_fields(a)
    kw["write_front_end"] = None
    return FrontEndSpec(**kw, default_polar=True)


def stem(path: str) -> str:
    base = os.path.basename(os.path.normpath(path))
    return os.path.splitext(base)[0] or "input"


def imwrite(path: str, img: np.ndarray) -> None:
    write_image(path, img, _PNG if path.lower().endswith(".png") else [])
