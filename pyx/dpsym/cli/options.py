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

The checks the commands share before any work, one helper each: the
argparse types of the number flags (:func:`real`, :func:`whole` and
:data:`finite`, :data:`integer`, :data:`fps`, :data:`seed`: finite, in
range, as the flags are parsed); the parameter flags set and validated
naming the flag (:func:`set_flag`, :func:`culprit`); output files and
folders (:func:`output_file`, :func:`output_name`, :func:`output_folder`:
folder, extension, writable); inputs opened with their first frame read
(:func:`open_input`, :class:`Primed`: no frames is a usage error) and
their frame count when known (:func:`known_frames`, which the CSV readers
check frame numbers against); CSV and parameter files read as usage errors
(:func:`read_file`, :func:`load`).
"""

from __future__ import annotations

import argparse
import math
import os
import re
from typing import Callable, Optional

import cv2
import numpy as np

from .. import MotionDetector, MotionParams, PipelineParams, TrackerParams
from .. import bags, frames, jobs
from ..frames import IMAGE_EXTENSIONS, FrameSource, InputError, StreamError, write_image
from ..frontend import FrontEndSpec
from ..localisation import axes_reach, pipeline_for_width as _for_width
from .errors import UsageError, one_line

__all__ = ["Parser", "params_options", "front_end_options", "common", "pipeline_params", "tracker_params",
           "front_end_spec", "front_end_fields", "bag_options", "bag_out_option", "check_bag_out", "open_input",
           "load", "need_file", "read_file", "Primed", "known_frames", "output_file", "output_name",
           "output_folder", "image_outputs", "VIDEO_OUTPUTS", "set_flag", "culprit", "real", "whole", "finite",
           "integer", "fps", "seed", "stem", "imwrite", "workers_options", "workers", "worker_front_end",
           "PIPELINE_FLAGS", "SPEC_FLAGS"]

_PNG = [cv2.IMWRITE_PNG_COMPRESSION, 6]


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block: exit 2
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


# ------------------------------------------------------------------ numbers
#
# The argparse types of every number flag: checked as the flags are parsed,
# before any work, so a bad value is a usage error (exit 2) naming the flag.
# A number is finite (no nan, inf); the range of a flag whose parameter the
# library validates (--threshold, --width, ...) is the library's to check,
# the others' (--fps, seeds, counts) is given here.

INT32_MAX = 2**31 - 1
SEED_MAX = 2**63 - 1


def _bound(low, above, high) -> str:
    parts = ([f">= {low:g}"] if low is not None else []) + ([f"> {above:g}"] if above is not None else []) \
        + ([f"<= {high:g}"] if high is not None else [])
    return " and ".join(parts)


def real(low: Optional[float] = None, *, above: Optional[float] = None,
         high: Optional[float] = None) -> Callable[[str], float]:
    """An argparse type: a finite number, at least ``low``, more than
    ``above``, at most ``high`` (each when given)."""
    bound = _bound(low, above, high)
    what = "a finite number" + (f" {bound}" if bound else "")

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            v = math.nan
        if not math.isfinite(v) or (low is not None and v < low) or (above is not None and v <= above) \
                or (high is not None and v > high):
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return v
    parse.__name__ = "number"
    return parse


def whole(low: Optional[int] = None, high: int = INT32_MAX) -> Callable[[str], int]:
    """An argparse type: an integer in [``low``, ``high``] (default: what a
    32-bit int holds)."""
    lo = -INT32_MAX - 1 if low is None else low
    if high != INT32_MAX:
        what = f"an integer in [{lo}, {high}]"
    else:
        what = "a 32-bit integer" + (f" >= {lo}" if low is not None else "")

    def parse(text: str) -> int:
        try:
            v = int(text.strip(), 10)
        except ValueError:
            v = None
        if v is None or not lo <= v <= high:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return v
    parse.__name__ = "integer"
    return parse


#: a finite number (the library checks the parameter's range)
finite = real()
#: a 32-bit integer (the library checks the parameter's range)
integer = whole()
#: a frame rate, frames per second
fps = real(above=0)
#: a simulator or route seed
seed = whole(0, SEED_MAX)


def _numbers(text: str, n: int, what: str):
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        v = ()
    if len(v) != n or not all(math.isfinite(x) for x in v):
        raise argparse.ArgumentTypeError(f"expected {what} (finite), got {text!r}")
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
    g.add_argument("--threshold", type=finite, help="DPS threshold T")
    g.add_argument("--weights", type=_triple, metavar="W1,W2,W3", help="DPS weights")
    g.add_argument("--mask", choices=["none", "band", "sector"], help="DPS search mask")
    g.add_argument("--band", type=integer, help="band half-width of the band mask")
    g.add_argument("--sector", type=finite, help="sector slope of the sector mask")
    g.add_argument("--max-radius", type=integer, help="largest search radius of DPS")
    g.add_argument("--border", choices=["clip", "wrap"], help="DPS border (wrap: a 360-degree panorama)")
    g.add_argument("--axes-radius", type=integer, help="non-maxima suppression radius along rows")
    g.add_argument("--low", type=finite, help="hysteresis low threshold")
    g.add_argument("--high", type=finite, help="hysteresis high threshold")
    if motion:
        g.add_argument("--reference", type=integer, metavar="N", help="the first N frames form the reference (fused: "
                                                                   "default 8, at least 3; symmetry: default 1)")
        g.add_argument("--update", choices=["fixed", "running"], help="--method symmetry: reference update")
        g.add_argument("--update-rate", type=finite, help="--method symmetry: weight of the newest signature under "
                                                         "running")
        g.add_argument("--smoothing", type=integer, help="circular smoothing of the error (columns each side)")
        g.add_argument("--roi-width", type=integer, help="ROI width in columns")
        g.add_argument("--peaks", type=integer, help="how many peaks of the score become ROIs (default 1; 3 with "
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
    g.add_argument("--width", type=integer, help="panorama width (default 720)")
    g.add_argument("--height", type=integer, help="panorama height (default: 120, or the annulus's radius for --polar)")
    g.add_argument("--min-elevation", type=finite, help="lowest elevation (deg) of a calibrated panorama")
    g.add_argument("--max-elevation", type=finite, help="highest elevation (deg) of a calibrated panorama")
    g.add_argument("--inner", type=finite,
                   help="--polar: inner radius as a fraction of the rim radius (default 0.2)")
    g.add_argument("--write-front-end", metavar="FILE", help="write the front end in effect to FILE")


def common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", "-q", action="store_true", help="no progress and no summary")
    p.add_argument("--limit", type=whole(1), metavar="N", help="stop after N frames")


def bag_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("ROS bags (IN a .bag or .mcap file or a ROS 2 bag folder; needs pip install dpsym[ros])")
    g.add_argument("--topic", metavar="TOPIC", help="the image topic (sensor_msgs/msg/Image or CompressedImage; "
                                                    "default: the bag's only image topic)")
    g.add_argument("--start", type=real(0), metavar="S", help="from S seconds after the bag's first message")
    g.add_argument("--end", type=real(0), metavar="S", help="up to S seconds after the bag's first message")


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
    p.add_argument("-j", "--jobs", type=whole(1), help="local worker processes (default: one per input, at most the "
                                                  "cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run each input as a task on this Dask distributed "
                                                          "scheduler (needs dpsym[dask]; the workers read and "
                                                          "write the paths given)")


def workers(a, inputs: int) -> int:
    """The local worker processes of -j (checked; default one per input, at
    most the cores); --scheduler needs Dask distributed."""
    if a.scheduler is not None:
        try:
            jobs.need_dask()
        except ImportError as e:
            raise UsageError(f"--scheduler needs {e}") from None
    return a.jobs if a.jobs is not None else min(inputs, os.cpu_count() or 1)


class Primed(FrameSource):
    """A frame source whose first frame was read before the work (so an
    input without frames, or whose first frame cannot be read, is a usage
    error, not a run with empty outputs):
    iterating it gives that frame, then the rest; everything else is the
    source's (``kind``, ``count``, ``fps``, ``topic``, ...). Read once."""

    def __init__(self, src: FrameSource):  # not FrameSource's: the attributes are the source's
        self.source = src
        self._it = iter(src)
        self._first: Optional[tuple] = None
        try:
            self._first = next(self._it)
        except StopIteration:
            src.close()
            raise UsageError(f"{src.name}: no frames{_why_empty(src)}") from None
        except StreamError as e:  # not one frame can be read: the input is unusable, before any work
            src.close()
            raise InputError(str(e)) from None
        except BaseException:
            src.close()
            raise

    def __getattr__(self, name):  # what is not the wrapper's is the source's
        if name == "source":
            raise AttributeError(name)
        return getattr(self.source, name)

    def __len__(self) -> int:
        return len(self.source)

    @property
    def first_frame(self):
        """The first frame (before iterating), else None."""
        return self._first[2] if self._first is not None else None

    def __iter__(self):
        if self._first is None:
            raise RuntimeError(f"{self.source.name}: a primed source is read once")
        first, self._first = self._first, None
        yield first
        yield from self._it

    def close(self) -> None:
        self.source.close()

    def __enter__(self) -> "Primed":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _why_empty(src) -> str:
    if src.kind == "bag":
        return f" (its topic {getattr(src, 'topic', '?')} has no message" + \
            (" from --start to --end)" if src.count is None else ")")
    if src.kind == "video":
        return " (OpenCV opens the video but reads no frame from it)"
    return ""


def open_input(a, path: Optional[str] = None, **kw) -> Primed:
    """The frame source of IN (``path``, default ``a.input``): a ROS bag with
    --topic, --start and --end (:func:`dpsym.bags.open_source`), else a
    video, image, folder or camera; ``kw`` as
    :func:`dpsym.frames.open_frames` takes them. Its first frame is read
    here (:class:`Primed`): an input without frames is a usage error."""
    src = bags.open_source(a.input if path is None else path, topic=getattr(a, "topic", None),
                           start=getattr(a, "start", None), end=getattr(a, "end", None), limit=a.limit, **kw)
    return Primed(src)


def known_frames(src, a) -> Optional[int]:
    """How many frames the input ``src`` has, when that is known before the
    work (a video's declared count, a folder's images, a whole bag topic's
    messages); None when not (a camera, a bag between --start and --end) or
    when --limit may have cut it short."""
    n = src.count
    if n is None or (getattr(a, "limit", None) is not None and n >= a.limit):
        return None
    return n


# ------------------------------------------------------------------ outputs

#: The video file names written (dpsym.frames.VideoSink: MJPG in .avi, mp4v
#: in the others; each tested to read back).
VIDEO_OUTPUTS = (".mp4", ".avi", ".mov", ".mkv", ".m4v")


def image_outputs() -> tuple:
    """The image file extensions OpenCV writes (of those dpsym reads)."""
    return tuple(e for e in IMAGE_EXTENSIONS if cv2.haveImageWriter("x" + e))


def output_file(path: str, flag: str, kind: str = "file") -> None:
    """UsageError, before any work, unless the file ``path`` (given with
    ``flag``) can be written as ``kind``: "image" (an extension OpenCV
    writes, :func:`image_outputs`), "video" (:data:`VIDEO_OUTPUTS`),
    "params" (an OpenCV FileStorage file: .yml, .xml, .json, any other name
    YAML; not compressed), "csv" ("-" is stdout) or "file" (any name). Its
    folder must exist and be writable (a file is written beside itself and
    renamed into place), an existing file writable too (a device, such as
    /dev/stdout, only that), and the path must not be a folder."""
    if kind == "csv" and path == "-":
        return
    output_name(path, flag, kind)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{flag} {path}: the folder {folder} does not exist")
    if os.path.isdir(path):
        raise UsageError(f"{flag} {path}: is a folder, not a file name")
    # a file is written beside itself and renamed into place (dpsym._files): its folder must be writable
    # too; a device (/dev/stdout) is written directly
    device = os.path.exists(path) and not os.path.isfile(path)
    if not (os.access(path, os.W_OK) if os.path.exists(path) else True) or \
            (not device and not os.access(os.path.dirname(os.path.realpath(path)), os.W_OK | os.X_OK)):
        raise UsageError(f"{flag} {path}: cannot be written here (permission denied)")


def output_name(path: str, flag: str, kind: str = "file") -> None:
    """UsageError unless the name of ``path`` says a format written as
    ``kind`` (see :func:`output_file`, which checks its folder too)."""
    if "\0" in path:
        raise UsageError(f"{flag}: the path contains a NUL byte")
    ext = os.path.splitext(path)[1].lower()
    if kind == "image" and ext not in image_outputs():
        raise UsageError(f"{flag} {path}: not an image file name OpenCV writes ({', '.join(image_outputs())})")
    if kind == "video" and ext not in VIDEO_OUTPUTS:
        raise UsageError(f"{flag} {path}: not a video file name ({', '.join(VIDEO_OUTPUTS)})")
    if kind == "params" and ext == ".gz":
        raise UsageError(f"{flag} {path}: compressed (.gz) files are not written; give a .yml, .xml or .json name")


def output_folder(path: str, flag: str) -> None:
    """UsageError, before any work, unless ``path`` is a folder to write in,
    or one that can be created (its nearest existing parent a writable
    folder)."""
    if "\0" in path:
        raise UsageError(f"{flag}: the path contains a NUL byte")
    if os.path.exists(path) and not os.path.isdir(path):
        raise UsageError(f"{flag} {path}: not a folder")
    where = os.path.abspath(path)
    while not os.path.exists(where):
        where = os.path.dirname(where)
    if not os.path.isdir(where):
        raise UsageError(f"{flag} {path}: {where} is not a folder")
    if not os.access(where, os.W_OK | os.X_OK):
        raise UsageError(f"{flag} {path}: cannot be written here (permission denied in {where})")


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


def read_file(reader, path: str, flag: str, **kw):
    """``reader(path, **kw)`` of the file given with ``flag``; a missing file
    or one the reader refuses (ValueError, KeyError, OSError, UnicodeError) is
    a usage error naming the flag (the reader's message names the file, its
    line and column)."""
    need_file(path, flag)
    try:
        return reader(path, **kw)
    except UnicodeError as e:
        raise UsageError(f"{flag} {path}: not a UTF-8 text file ({e})") from None
    except (OSError, ValueError, KeyError) as e:
        raise UsageError(f"{flag} {e}" if str(e).startswith(path) else f"{flag} {path}: {e}") from None


#: The flags of the signature pipeline's parameters: (argparse dest, the
#: PipelineParams node, its field, or the field and the names a validation
#: error may give it).
PIPELINE_FLAGS = [(flag, "symmetry", field) for flag, field in (
    ("threshold", "threshold"), ("weights", ("weights", "w1", "w2", "w3")), ("mask", "mask"), ("band", "band"),
    ("sector", "sector"), ("max_radius", "max_radius"), ("border", "border"))] + \
    [("axes_radius", "axes", "radius"), ("low", "hysteresis", "low"), ("high", "hysteresis", "high")]


def pipeline_params(a) -> tuple:
    """(PipelineParams, MotionParams) from --params and the flags."""
    if a.params:
        need_file(a.params, "--params")
        det = load(MotionDetector, a.params, "--params")  # one read of the detector's nodes
        pp, mp = det.params, det.motion
    else:
        pp, mp = PipelineParams(), MotionParams()
    pairs = [(getattr(pp, stage), flag, field) for flag, stage, field in PIPELINE_FLAGS]
    pairs += [(mp, flag, field) for flag, field in (
        ("reference", "reference_frames"), ("update", "update"), ("update_rate", "update_rate"),
        ("smoothing", "smoothing"), ("roi_width", "roi_width"), ("peaks", "peaks"), ("error", "error"))]
    given = []
    for params, flag, field in pairs:
        if set_flag(a, flag, params, field if isinstance(field, str) else field[0]):
            given.append((flag, field))
    try:
        pp.validate()
        mp.validate()
    except (ValueError, TypeError) as e:
        raise UsageError(culprit(a, e, given) + one_line(e)) from None
    if getattr(a, "write_params", None):
        output_file(a.write_params, "--write-params", "params")
        if not hasattr(a, "tracker"):  # track writes its own, with the tracker
            pp.save(a.write_params, motion=mp)
    return pp, mp


#: The flags of the fields :func:`dpsym.localisation.pipeline_for_width` resolves from the panorama width.
WIDTH_FLAGS = (("max_radius", "symmetry.max_radius"), ("low", "hysteresis.low"), ("high", "hysteresis.high"))


def pipeline_for_width(a, pp, width: int, axes: bool = True):
    """The pipeline ``pp`` (of :func:`pipeline_params`) for panoramas
    ``width`` columns wide: :func:`dpsym.localisation.pipeline_for_width`
    of the fields whose flags were not given (none with --params: the file
    gives every field); with ``axes`` (H is used: the axes signature or
    descriptor) a hysteresis --high above the largest S of the width is a
    usage error naming the flags. --write-params is written again with the
    result."""
    given = [field for dest, field in WIDTH_FLAGS if getattr(a, dest, None) is not None]
    out = pp
    if not a.params:
        try:
            out = _for_width(width, pp, given)
        except ValueError as e:
            raise UsageError(f"{', '.join(_flag(d) for d, f in WIDTH_FLAGS if f in given)}: {one_line(e)}"
                             if given else one_line(e)) from None
    reach = axes_reach(out, width, 1)
    if axes and out.hysteresis.high > reach:
        how = {"symmetry.max_radius": "--max-radius", "hysteresis.high": "--high"}
        named = [f"{how[f]} {getattr(a, d):g}" for d, f in WIDTH_FLAGS if f in given and f in how]
        raise UsageError(f"{', '.join(named) or ('--params ' + a.params if a.params else 'the defaults')}: "
                         f"hysteresis high {out.hysteresis.high:g} exceeds {reach}, the largest S of a panorama "
                         f"{width} columns wide (max_radius {out.symmetry.max_radius}, border "
                         f"{out.symmetry.border}): the axes would be empty; give --high <= {reach} or a larger "
                         f"--max-radius")
    if out is not pp and getattr(a, "write_params", None):
        out.save(a.write_params)
    return out


def _flag(dest: str) -> str:
    return "--" + dest.replace("_", "-")


def _shown(v) -> str:
    if isinstance(v, tuple):
        return ",".join(_shown(x) for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


def set_flag(a, flag: str, params, field: str) -> bool:
    """``params.field`` = the value of the flag ``flag`` (its argparse dest)
    when given; a value the field cannot hold is a usage error naming the
    flag. Returns whether it was given. Validate ``params`` after, and name
    the flag of a value out of range with :func:`culprit`."""
    v = getattr(a, flag, None)
    if v is None:
        return False
    try:
        setattr(params, field, v)
    except (ValueError, TypeError) as e:
        raise UsageError(f"{_flag(flag)} {_shown(v)}: {one_line(e)}") from None
    return True


def culprit(a, e: BaseException, given) -> str:
    """"--flag VALUE: " for the flag of ``given`` ((dest, field or fields)
    pairs) whose field the validation error ``e`` names first (as
    "field ..." or "struct.field ..."), else ""."""
    text = str(e)
    for flag, field in given:
        for name in ((field,) if isinstance(field, str) else field):
            if re.match(rf"([A-Za-z_]+\.)*{re.escape(name)}\b", text):
                return f"{_flag(flag)} {_shown(getattr(a, flag))}: "
    return ""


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


#: The front-end flags (argparse dests, as FrontEndSpec names them).
SPEC_FLAGS = ("front_end", "hyperbolic", "omnidir", "annulus", "polar", "panorama", "centre", "width", "height",
               "min_elevation", "max_elevation", "inner", "write_front_end")


def front_end_fields(a) -> dict:
    """The front-end flags as :class:`dpsym.frontend.FrontEndSpec` keywords."""
    kw = {k: getattr(a, k, None) for k in SPEC_FLAGS}
    kw["polar"], kw["panorama"] = bool(kw["polar"]), bool(kw["panorama"])
    if kw["inner"] is None:
        kw["inner"] = 0.2
    return kw


def front_end_spec(a, default_polar: bool) -> FrontEndSpec:
    """The :class:`dpsym.frontend.FrontEndSpec` the flags ask for; its
    problems are usage errors."""
    if getattr(a, "write_front_end", None):
        output_file(a.write_front_end, "--write-front-end", "params")
    try:
        return FrontEndSpec(**front_end_fields(a), default_polar=default_polar)
    except ValueError as e:
        raise UsageError(one_line(e)) from None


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
