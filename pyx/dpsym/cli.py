"""The ``dpsym`` command line (also ``python -m dpsym``).

    dpsym panorama IN -o OUT          raw catadioptric image, video or folder -> panorama(s)
    dpsym symmetry IN -o S.png        DPS symmetry image and axes image of one picture
    dpsym signature IN -o sig.csv     symmetry signatures (one row per frame), --plot sig.png
    dpsym track IN                    motion ROI per frame: annotated video, CSV, summary
    dpsym demo [-o DIR]               a simulated walk around the robot, the paper's figures, accuracy
    dpsym map build IN... -o map.yml  a place map; map locate IN --map map.yml -o out.csv; map evaluate

Each subcommand has ``--help``. Parameters: ``--params FILE`` (the FileStorage
file of ``PipelineParams.save(path, motion=...)``, which C++
``MotionDetectorParams::read`` reads too), flags that override it, and
``--write-params FILE`` to save what is in effect. Front end (raw frames ->
panorama): ``--front-end FILE`` (``OmniFrontEnd.save``), a mirror model
(``--hyperbolic A,B,F --centre CX,CY``, or ``--omnidir CALIB.yml``, a
cv::omnidir calibration), or ``--polar`` (no calibration: the rim found on
the first frame, unwrapped linearly in radius; the default of ``panorama``
and ``track``). Exit codes: 0 done, 2 bad usage or parameters (one line on
stderr), 1 failure while running (the message says at which frame; what was
written before is kept), 130 interrupted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any, Callable, Optional, Sequence

import cv2
import numpy as np

from . import figures, track as track_mod
from . import (BearingTracker, HyperbolicMirror, MotionDetector, MotionParams, MotionResult, OmniFrontEnd,
               PanoramaParams, PipelineParams, PolarUnwrap, PreprocessParams, SignaturePipeline, TrackerParams,
               UnifiedModel, __version__, estimate_mirror_region, row_maxima)
from . import symmetry as dps_symmetry
from .frames import CsvSink, InputError, StreamError, VideoSink, close_all, open_frames, IMAGE_EXTENSIONS, \
    VIDEO_EXTENSIONS

__all__ = ["main", "Progress"]

_PNG = [cv2.IMWRITE_PNG_COMPRESSION, 6]


class UsageError(Exception):
    """Bad usage or parameters: exit 2."""


# ------------------------------------------------------------------ progress

class Progress:
    """A progress bar (tqdm) on a terminal; plain lines every ``every``
    seconds otherwise; nothing when quiet."""

    started = False  # set once any sequence starts: errors after that are failures (exit 1), not usage

    def __init__(self, total: Optional[int], desc: str, quiet: bool = False, every: float = 10.0,
                 stream=None):
        Progress.started = True
        self.stream = stream or sys.stderr
        self.total, self.desc, self.quiet, self.every = total, desc, quiet, every
        self.n, self.t0, self.last = 0, time.perf_counter(), time.perf_counter()
        self.bar = None
        if not quiet and self.stream.isatty():
            from tqdm import tqdm  # type: ignore[import-untyped]
            self.bar = tqdm(total=total, desc=desc, unit="frame", file=self.stream, dynamic_ncols=True)

    def update(self, k: int = 1) -> None:
        self.n += k
        if self.bar is not None:
            self.bar.update(k)
        elif not self.quiet and time.perf_counter() - self.last >= self.every:
            self.last = time.perf_counter()
            self._line()

    def _line(self) -> None:
        el = time.perf_counter() - self.t0
        fps = self.n / el if el > 0 else 0.0
        s = f"{self.desc}: {self.n}" + (f"/{self.total}" if self.total else "") + f" frames, {fps:.1f} fps"
        if self.total and fps > 0:
            s += f", {max(self.total - self.n, 0) / fps:.0f} s left"
        print(s, file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        elif not self.quiet and self.n:
            self._line()


# ------------------------------------------------------------------ options

class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block: exit 2
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def _pair(text: str):
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers X,Y, got {text!r}")
    return a, b


def _triple(text: str):
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        v = ()
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers A,B,C, got {text!r}")
    return v


def _four(text: str):
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        v = ()
    if len(v) != 4:
        raise argparse.ArgumentTypeError(f"expected four numbers CX,CY,R_IN,R_OUT, got {text!r}")
    return v


def _params_options(p: argparse.ArgumentParser, motion: bool) -> None:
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
        g.add_argument("--reference", type=int, metavar="N", help="the first N frames form the reference")
        g.add_argument("--update", choices=["fixed", "running"], help="reference update")
        g.add_argument("--update-rate", type=float, help="weight of the newest signature under running")
        g.add_argument("--smoothing", type=int, help="circular smoothing of the error (columns each side)")
        g.add_argument("--roi-width", type=int, help="ROI width in columns")
        g.add_argument("--peaks", type=int, help="how many peaks of the score become ROIs (default 1; 3 with "
                                                 "--tracker)")
        g.add_argument("--error", choices=["paper", "zscore", "signature_difference", "symmetry_difference"],
                       help="the error compared per column (default: the paper's; docs/signatures.md)")


def _front_end_options(p: argparse.ArgumentParser, default_polar: bool, panorama_flag: bool) -> None:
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


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", "-q", action="store_true", help="no progress and no summary")
    p.add_argument("--limit", type=int, metavar="N", help="stop after N frames")


def _pipeline_params(a) -> tuple:
    """(PipelineParams, MotionParams) from --params and the flags."""
    if a.params:
        _need_file(a.params, "--params")
        det = _load(MotionDetector, a.params, "--params")  # one read of the detector's nodes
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
        _need_folder(a.write_params, "--write-params")
        pp.save(a.write_params, motion=mp)
    return pp, mp


def _tracker_params(a, mp: MotionParams) -> TrackerParams:
    """The tracker of ``track``: --tracker-params, else the --params file's
    "tracker" node (defaults when it has none); --tracker switches it on."""
    if a.tracker_params:
        _need_file(a.tracker_params, "--tracker-params")
        tp = _load(TrackerParams, a.tracker_params, "--tracker-params")
    elif a.params:
        tp = _load(MotionDetector, a.params, "--params").tracker
    else:
        tp = TrackerParams()
    if a.tracker or a.tracker_params:
        mp.tracker = True
        if a.peaks is None and not a.params:
            mp.peaks = 3  # the tracker picks among the strongest peaks
    return tp


def _load(cls, path: str, flag: str):
    """``cls.load(path)``; a file that does not parse or holds something else is the caller's to fix."""
    try:
        return cls.load(path)
    except (RuntimeError, ValueError, TypeError, cv2.error) as e:
        raise UsageError(f"{flag} {path}: {_one_line(e)}")


def _need_file(path: str, flag: str) -> None:
    if "\0" in path:
        raise UsageError(f"{flag}: the path contains a NUL byte")
    if not os.path.isfile(path):
        raise UsageError(f"{flag} {path}: no such file")


def _need_folder(path: str, flag: str) -> None:
    if "\0" in path:
        raise UsageError(f"{flag}: the path contains a NUL byte")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{flag} {path}: the folder {folder} does not exist")


def _panorama_geometry(a, **defaults) -> PanoramaParams:
    kw = dict(defaults)
    for flag in ("width", "height", "min_elevation", "max_elevation"):
        v = getattr(a, flag, None)
        if v is not None:
            kw[flag] = v
    return PanoramaParams(**kw)


def polar_front_end(frame: np.ndarray, inner: float = 0.2, width: int = 720,
                    height: Optional[int] = None) -> OmniFrontEnd:
    """The front end for an uncalibrated raw frame: the rim found by
    :func:`dpsym.estimate_mirror_region`, then a :class:`dpsym.PolarUnwrap` of
    the largest annulus around its centre that lies on the image, from
    ``inner`` times the rim radius out to 0.97 of it; one panorama row per
    pixel of radius unless ``height`` is given. The C++ program dpsym-track
    does the same."""
    h, w = frame.shape[:2]
    try:
        rim = estimate_mirror_region(frame)
    except RuntimeError as e:
        raise RuntimeError(f"{e}; give the ring with --annulus CX,CY,R_IN,R_OUT, or a model (--front-end, "
                           f"--hyperbolic, --omnidir)") from None
    cx, cy = rim.centre
    outer = min(0.97 * rim.outer_radius, cx, cy, w - 1 - cx, h - 1 - cy)
    inner_r = inner * rim.outer_radius
    if not outer > inner_r + 4:
        raise RuntimeError(f"the mirror rim found (centre ({cx:.1f}, {cy:.1f}), radius {rim.outer_radius:.1f}) "
                           f"leaves no annulus on the image; give --front-end, --hyperbolic or --omnidir")
    rows = height or int(round(outer - inner_r))
    return OmniFrontEnd(PolarUnwrap((cx, cy), inner_r, outer), (w, h),
                        panorama=PanoramaParams(width=width, height=rows))


class _FrontEndChoice:
    """What the flags ask for; built at the first frame (the polar front end
    needs it, and the image size of every model comes from it)."""

    def __init__(self, a, default_polar: bool):
        self.a = a
        self.kind = ("file" if a.front_end else "hyperbolic" if a.hyperbolic else "omnidir" if a.omnidir
                     else "annulus" if a.annulus else "polar" if (a.polar or (default_polar and not getattr(a, "panorama", False)))
                     else None)
        if a.centre is not None and self.kind != "hyperbolic":
            raise UsageError("--centre goes with --hyperbolic")
        if self.kind == "hyperbolic" and a.centre is None:
            raise UsageError("--hyperbolic needs --centre CX,CY")
        if a.front_end:
            _need_file(a.front_end, "--front-end")
            self.fixed = _load(OmniFrontEnd, a.front_end, "--front-end")
        elif a.omnidir:
            _need_file(a.omnidir, "--omnidir")
            self.model = _load(UnifiedModel, a.omnidir, "--omnidir")
        elif self.kind == "hyperbolic":
            A, B, F = a.hyperbolic
            self.model = HyperbolicMirror(A, B, F, a.centre)
        if not 0 <= a.inner < 1:
            raise UsageError(f"--inner must be in [0, 1), got {a.inner}")
        if self.kind is None and any(getattr(a, f, None) is not None
                                     for f in ("width", "height", "min_elevation", "max_elevation")):
            raise UsageError("panorama geometry flags need a front end (--polar, --hyperbolic, --omnidir)")
        if self.kind in ("file",) and any(getattr(a, f, None) is not None
                                          for f in ("width", "height", "min_elevation", "max_elevation")):
            raise UsageError("the panorama geometry comes from the --front-end file; edit it there")
        if self.kind in ("polar", "annulus") and any(getattr(a, f, None) is not None for f in ("min_elevation", "max_elevation")):
            raise UsageError("a polar unwrap has no elevations: use --height and --inner")
        if self.kind is None and a.write_front_end:
            raise UsageError("--write-front-end needs a front end")
        if a.write_front_end:
            _need_folder(a.write_front_end, "--write-front-end")

    def required(self, frame: np.ndarray) -> OmniFrontEnd:
        fe = self.build(frame)
        if fe is None:
            raise UsageError("this command needs a front end")
        return fe

    def build(self, frame: np.ndarray) -> Optional[OmniFrontEnd]:
        """The front end for frames like ``frame``; None when the frames are panoramas."""
        a = self.a
        if self.kind is None:
            return None
        h, w = frame.shape[:2]
        if self.kind == "file":
            fe = self.fixed
        elif self.kind == "polar":
            fe = polar_front_end(frame, a.inner, a.width or 720, a.height)
        elif self.kind == "annulus":
            cx, cy, r0, r1 = a.annulus
            model = PolarUnwrap((cx, cy), r0, r1)
            fe = OmniFrontEnd(model, (w, h), panorama=PanoramaParams(width=a.width or 720,
                                                                     height=a.height or int(round(r1 - r0))))
        else:
            fe = OmniFrontEnd(self.model, (w, h), panorama=_panorama_geometry(a))
        if tuple(fe.image_size) != (w, h):
            raise InputError(f"the front end is for {fe.image_size[0]}x{fe.image_size[1]} frames, "
                             f"the input's are {w}x{h}")
        if a.write_front_end:
            fe.save(a.write_front_end)
        return fe


def _stem(path: str) -> str:
    base = os.path.basename(os.path.normpath(path))
    return os.path.splitext(base)[0] or "input"


# ------------------------------------------------------------------ panorama

def cmd_panorama(a) -> int:
    fes = _FrontEndChoice(a, default_polar=True)
    src = open_frames(a.input, limit=a.limit)
    out = a.output
    if src.kind == "image":
        if not out.lower().endswith(IMAGE_EXTENSIONS):
            raise UsageError(f"-o {out}: an image input needs an image file name ({', '.join(IMAGE_EXTENSIONS)})")
        _need_folder(out, "-o")
    elif out.lower().endswith(VIDEO_EXTENSIONS):
        _need_folder(out, "-o")
    elif not os.path.isdir(out):
        os.makedirs(out, exist_ok=True) if os.path.isdir(os.path.dirname(os.path.abspath(out))) else None
        if not os.path.isdir(out):
            raise UsageError(f"-o {out}: not a video file name ({', '.join(VIDEO_EXTENSIONS)}) and no folder")
    fe: Optional[OmniFrontEnd] = None
    sink = VideoSink(out, src.fps) if src.kind != "image" and out.lower().endswith(VIDEO_EXTENSIONS) else None
    prog = Progress(src.count if src.kind != "image" else None, "panorama", a.quiet or src.kind == "image")
    n = 0
    try:
        with src:
            for i, _, frame in src:
                if fe is None:
                    fe = fes.required(frame)
                pano = fe(frame)
                if src.kind == "image":
                    _imwrite(out, pano)
                elif sink is not None:
                    sink.write(pano if pano.ndim == 3 else cv2.cvtColor(pano, cv2.COLOR_GRAY2BGR))
                else:
                    _imwrite(os.path.join(out, f"panorama_{i:05d}.png"), pano)
                n += 1
                prog.update()
    except BaseException as e:  # a failure of the video's own does not replace e
        prog.close()
        close_all([sink], e)
        raise
    prog.close()
    close_all([sink])
    if not a.quiet and fe is not None:
        print(f"panorama: {n} frame(s) of {src.name} -> {out} ({fe.panorama.width}x{fe.panorama.height}, "
              f"{fe.model!r})", file=sys.stderr)
    return 0


def _imwrite(path: str, img: np.ndarray) -> None:
    if not cv2.imwrite(path, img, _PNG if path.lower().endswith(".png") else []):
        raise OSError(f"cannot write {path}")


# ------------------------------------------------------------------ symmetry

def cmd_symmetry(a) -> int:
    fes = _FrontEndChoice(a, default_polar=False)
    pp, _ = _pipeline_params(a)
    if not a.output.lower().endswith(IMAGE_EXTENSIONS):
        raise UsageError(f"-o {a.output}: an image file name ({', '.join(IMAGE_EXTENSIONS)})")
    _need_folder(a.output, "-o")
    axes_out = a.axes or "{0}_axes{1}".format(*os.path.splitext(a.output))
    _need_folder(axes_out, "--axes")
    src = open_frames(a.input, limit=1, color=None)  # as it is: grey stays grey, colour stays colour
    if src.kind != "image":
        raise UsageError(f"{a.input}: symmetry takes one image (use signature or track for sequences)")
    with src:
        _, _, frame = next(iter(src))
    fe = fes.build(frame)
    t0 = time.perf_counter()
    if fe is not None:  # a panorama: the pipeline, border wrap
        res = SignaturePipeline(pp, front_end=fe).compute(frame)
        S, N = res.symmetry, res.axes
        image = res.panorama
    else:  # any picture: DPS as configured, the axes with the same border
        image = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if a.grey and frame.ndim == 3 else frame
        sym = pp.symmetry
        if a.params is None and a.border is None:
            sym.border = "clip"  # a picture, not a panorama: no wrap unless asked for
        S = dps_symmetry(image, sym).S
        N = row_maxima(S, pp.axes.radius, sym.border)
    elapsed = time.perf_counter() - t0
    for path, img in ((a.output, S), (axes_out, N)):
        if not path.lower().endswith((".png", ".tif", ".tiff")):  # 8-bit formats: scaled to 0..255
            img = cv2.normalize(img, None, 0, 255, cv2.NORM_MINMAX, cv2.CV_8U)
        _imwrite(path, img)
    if not a.quiet:
        print(f"symmetry: {a.input} ({image.shape[1]}x{image.shape[0]}) S in [0, {int(S.max())}], "
              f"{int((N > 0).sum())} axis pixels, {elapsed * 1e3:.1f} ms -> {a.output}, {axes_out}",
              file=sys.stderr)
    return 0


# ------------------------------------------------------------------ signature

def cmd_signature(a) -> int:
    fes = _FrontEndChoice(a, default_polar=False)
    pp, _ = _pipeline_params(a)
    if a.plot:
        _need_folder(a.plot, "--plot")
    src = open_frames(a.input, limit=a.limit, grey=fes.kind is None)
    sink = None
    fe, pipe = None, None
    sigs = []
    prog = Progress(src.count if src.kind != "image" else None, "signature", a.quiet or src.kind == "image")
    try:
        with src:
            for i, t, frame in src:
                if pipe is None:
                    fe = fes.build(frame)
                    pipe = SignaturePipeline(pp, front_end=fe)
                s = pipe.signature(frame)
                if sink is None:
                    sink = CsvSink(a.output, ["frame", "time"] + [f"s{u}" for u in range(s.size)])
                sink.write({"frame": i, "time": t, **{f"s{u}": float(v) for u, v in enumerate(s)}})
                sigs.append(s)
                prog.update()
    finally:
        prog.close()
        if sink is not None:
            sink.close()
    if a.plot and sigs:
        curves = [(sigs[-1], "signature" if len(sigs) == 1 else f"frame {len(sigs) - 1}", (0, 0, 200))]
        if len(sigs) > 1:
            curves.insert(0, (np.mean(sigs, axis=0), f"mean of {len(sigs)} frames", (40, 40, 40)))
        W = sigs[0].size
        _imwrite(a.plot, figures.plot(curves, W + 68, 200, y_label="signature",
                                      title=f"symmetry signature of {os.path.basename(a.input)}"))
    if not a.quiet:
        print(f"signature: {len(sigs)} frame(s), {sigs[0].size} columns -> {a.output}"
              + (f", plot {a.plot}" if a.plot else ""), file=sys.stderr)
    return 0


# ------------------------------------------------------------------ track

def run_track(src, detector: Any, build_front_end: Callable[[np.ndarray], Optional[OmniFrontEnd]], *,
              csv_path: Optional[str],
              video_path: Optional[str], truth: Optional[list], baseline: bool, reference_clip: Optional[str],
              quiet: bool, on_frame: Optional[Callable] = None, mog_training: Sequence = (),
              tracker: Optional[BearingTracker] = None, dt: float = 1.0 / 15) -> dict:
    """The track job over a frame source; returns rows, timings and the
    per-method summaries. Everything written is flushed or finalised even
    when a frame fails."""
    motion = detector.motion
    rows: list = []
    mog_rows: list = []
    trk_rows: list = []
    fe = None
    columns = list(track_mod.COLUMNS) + (list(track_mod.TRUTH_COLUMNS) if truth is not None else [])
    if baseline:
        columns += ["mog2_column", "mog2_bearing"] + (["mog2_hit", "mog2_hit_any"] if truth is not None else [])
    if tracker is not None:
        columns += track_mod.TRACK_COLUMNS + (["track_hit", "track_hit_any"] if truth is not None else [])
    mog = track_mod.Mog2Columns(motion.roi_width, motion.smoothing) if baseline else None
    if mog is not None:
        for pano in mog_training:
            mog.learn(pano)
    csv = CsvSink(csv_path, columns) if csv_path else None
    video = VideoSink(video_path, src.fps) if video_path else None
    t_dps = t_fe = t_mog = t_trk = 0.0
    prog = Progress(src.count, "track", quiet)
    W = None
    try:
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
                pano = fe(frame) if fe is not None else frame
                t1 = time.perf_counter()
                res = detector.apply(pano) if not callable(getattr(detector, "apply_frame", None)) \
                    else detector.apply_frame(frame, pano)
                t2 = time.perf_counter()
                t_fe += t1 - t0
                t_dps += t2 - t1
                W = pano.shape[1]
                r = track_mod.row(i, t, res)
                gt = truth[i] if truth is not None and i < len(truth) else None
                if truth is not None:
                    if gt is None:
                        raise StreamError(f"the truth file has no row for frame {i}", i)
                    r.update(track_mod.truth_columns(r, gt, W))
                tracks: list = []
                if tracker is not None and not res.is_reference:
                    t3 = time.perf_counter()
                    if isinstance(detector, MotionDetector):  # its own tracker (motion.tracker)
                        tracks = list(res.tracks)
                    else:
                        tracks = tracker.update([(float(x.bearing), float(x.error)) for x in res.rois], dt)
                    t_trk += time.perf_counter() - t3
                    r.update(track_mod.track_columns(tracks))
                    if gt is not None:
                        best = track_mod.best_track(tracks)
                        m = track_mod.truth_columns_at(best.bearing if best else None, motion.roi_width, gt, W)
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
                            m = track_mod.truth_columns({"roi_start": mroi.start, "roi_width": mroi.width,
                                                         "bearing": mroi.bearing, "reference": False}, gt, W)
                            r.update(mog2_hit=m.get("hit"), mog2_hit_any=m.get("hit_any"))
                            mog_rows.append({"hit": m.get("hit"), "hit_any": m.get("hit_any"),
                                             "bearing_error": m.get("bearing_error")})
                    t_mog += time.perf_counter() - t3
                rows.append(r)
                if csv is not None:
                    csv.write(r)
                if video is not None or on_frame is not None:
                    people = [(b, w) for _, b, w in track_mod.visible_people(gt)] if gt is not None else []
                    label = f"frame {i}" + (f"  t={t:.2f} s" if t is not None else "") + \
                        ("  reference" if res.is_reference else "")
                    other = [(mroi, (0, 140, 255), "MOG2")] if mroi is not None else []
                    img = figures.fig10_frame(pano, res.error, res.roi, label=label, truth=people, other=other,
                                              tracks=[(x.id, x.bearing, x.confirmed) for x in tracks])
                    if video is not None:
                        video.write(img)
                    if on_frame is not None:
                        on_frame(i, frame, pano, res, img)
                prog.update()
    except BaseException as e:  # a failure of a sink's own does not replace e
        prog.close()
        close_all([csv, video], e)
        raise
    prog.close()
    close_all([csv, video])
    n = max(len(rows), 1)
    out: dict[str, Any] = {"rows": rows, "front_end": fe, "frames": len(rows), "width": W,
           "ms_front_end": 1e3 * t_fe / n, "ms_dps": 1e3 * t_dps / n, "ms_mog2": 1e3 * t_mog / n if mog else None,
           "ms_tracker": 1e3 * t_trk / n if tracker is not None else None}
    if truth is not None:
        label = getattr(detector, "label", "dpsym symmetry signatures (the paper's ROI)")
        out["summaries"] = [track_mod.Summary(label, rows,
                                              out["ms_front_end"] + out["ms_dps"])]
        if tracker is not None:
            out["summaries"].append(track_mod.Summary(f"{label} + bearing tracker (best confirmed track)", trk_rows,
                                                      out["ms_front_end"] + out["ms_dps"] + out["ms_tracker"]))
        if mog is not None:
            out["summaries"].append(track_mod.Summary("OpenCV MOG2 foreground column sums", mog_rows,
                                                      out["ms_front_end"] + out["ms_mog2"]))
    return out


class _IntensityDetector:
    """An intensity method of :mod:`dpsym.evaluate` behind the MotionDetector
    calls run_track makes: the first ``reference_frames`` frames train it, then
    its score's strongest peaks are the ROIs."""

    def __init__(self, method: str, mp: MotionParams, fes: "_FrontEndChoice"):
        from . import evaluate
        self.label = evaluate.METHODS[method].label
        self.motion = mp
        n = max(mp.reference_frames, 1)
        kind = {"mog2": "mog2", "framediff": "diff", "framediff_lognorm": "lognorm"}[method]
        self.inner = evaluate._Columns(0, n, kind, mp.roi_width, mp.smoothing, mp.peaks,
                                       mp.peak_separation or mp.roi_width)
        self.fes = fes
        self.plain: Optional[Callable[[np.ndarray], np.ndarray]] = None
        self.lognorm = method == "framediff_lognorm"

    def apply_frame(self, frame: np.ndarray, pano: np.ndarray):
        plain = pano
        if self.lognorm:
            if self.plain is None:
                fe = self.fes.build(frame)
                self.plain = (lambda f: f) if fe is None else OmniFrontEnd(
                    fe.model, fe.image_size, panorama=fe.panorama, region=fe.region,
                    preprocess=PreprocessParams(equalize=False))
            plain = self.plain(frame)
            if plain.ndim == 3:
                plain = cv2.cvtColor(plain, cv2.COLOR_BGR2GRAY)
        fs = self.inner.apply(pano if pano.ndim == 2 else cv2.cvtColor(pano, cv2.COLOR_BGR2GRAY), plain)
        empty = dict.fromkeys(MotionResult._fields)
        if fs is None:
            return MotionResult(**{**empty, "is_reference": True})
        return MotionResult(**{**empty, "is_reference": False, "error": fs.score, "score": fs.score,
                               "roi": fs.rois[0], "rois": fs.rois})


def cmd_track(a) -> int:
    fes = _FrontEndChoice(a, default_polar=True)
    pp, mp = _pipeline_params(a)
    truth = None
    if a.truth:
        _need_file(a.truth, "--truth")
        try:
            truth = track_mod.read_truth(a.truth)
        except (ValueError, KeyError) as e:
            raise UsageError(f"--truth {a.truth}: {e}")
    if a.reference_clip:
        if not os.path.exists(a.reference_clip):
            raise UsageError(f"--reference-clip {a.reference_clip}: no such file or folder")
        if a.reference is None and not a.params:
            mp.reference_frames = 0  # the clip is the reference
    out = a.output or f"{_stem(a.input)}.track"
    os.makedirs(out, exist_ok=True)
    csv_path = a.csv or os.path.join(out, "track.csv")
    video_path = None if a.no_video else (a.video or os.path.join(out, "track.mp4"))
    for p, flag in ((csv_path, "--csv"), (video_path, "--video")):
        if p:
            _need_folder(p, flag)
    tp = _tracker_params(a, mp)
    src = open_frames(a.input, grey=fes.kind is None and not a.color, fps=a.fps, limit=a.limit)
    if src.fps:
        mp.frame_rate = src.fps  # the tracker's time step
    if a.write_params:
        _need_folder(a.write_params, "--write-params")
        pp.save(a.write_params, motion=mp, tracker=tp)
    tracker = BearingTracker(tp) if mp.tracker else None
    det: Any = MotionDetector(pp, mp, tp)
    if a.method != "symmetry":
        if a.reference_clip:
            raise UsageError("--reference-clip goes with the symmetry method")
        det = _IntensityDetector(a.method, mp, fes)
    t0 = time.perf_counter()
    try:
        res = run_track(src, det, fes.build, csv_path=csv_path, video_path=video_path, truth=truth,
                        baseline=a.baseline, reference_clip=a.reference_clip, quiet=a.quiet, tracker=tracker,
                        dt=1.0 / mp.frame_rate)
    except StreamError as e:
        if (video_path and str(e).startswith(f"{video_path}: ")) or getattr(e, "__notes__", None):
            kept = f"{csv_path} keeps its rows"  # the video's message, or its note, says what the video keeps
        else:
            kept = f"the {csv_path} and video keep the frames before it"
        print(f"dpsym track: {_one_line(e, kept)}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - t0
    text = _track_summary(a.input, res, wall, csv_path, video_path)
    with open(os.path.join(out, "summary.md"), "w", encoding="utf-8") as f:
        f.write(text + "\n")
    if not a.quiet:
        print(text)
    return 0


def _track_summary(name: str, res: dict, wall: float, csv_path: str, video_path: Optional[str]) -> str:
    rows = res["rows"]
    compared = [r for r in rows if not r["reference"]]
    lines = [f"# dpsym track {os.path.basename(name)}", "",
             f"- frames: {res['frames']} ({res['frames'] - len(compared)} reference, {len(compared)} compared)",
             f"- time per frame: front end {res['ms_front_end']:.2f} ms, symmetry pipeline + ROI "
             f"{res['ms_dps']:.2f} ms" + (f", MOG2 {res['ms_mog2']:.2f} ms" if res.get("ms_mog2") else "")
             + f" (wall {wall:.1f} s with reading and writing)"]
    if compared:
        b = np.array([r["bearing"] for r in compared])
        hist, edges = np.histogram(b, bins=12, range=(-180, 180))
        k = int(np.argmax(hist))
        lines.append(f"- ROI bearings: median {np.median(b):+.1f} deg; most often in [{edges[k]:+.0f}, "
                     f"{edges[k + 1]:+.0f}) deg ({hist[k]} of {len(b)} frames)")
    lines.append(f"- CSV: {os.path.abspath(csv_path)}")
    if video_path:
        lines.append(f"- annotated video: {os.path.abspath(video_path)}")
    if res.get("summaries"):
        lines += ["", "Against the ground truth (a hit: the ROI's columns overlap the person's angular extent):", "",
                  track_mod.summarise(res["summaries"])]
    return "\n".join(lines)


# ------------------------------------------------------------------ evaluate

def cmd_evaluate(a) -> int:
    if a.illumination:
        return _evaluate_illumination(a)
    if a.quick or a.video:
        raise UsageError("--quick and --video go with --illumination")
    from . import evaluate, simulate
    methods = a.methods.split(",") if a.methods else list(evaluate.METHODS)
    bad = [m for m in methods if m not in evaluate.METHODS]
    if bad:
        raise UsageError(f"dpsym evaluate: unknown method(s) {', '.join(bad)}; one of {', '.join(evaluate.METHODS)}")
    for p, flag in ((a.output, "-o"), (a.plot, "--plot")):
        if p:
            _need_folder(p, flag)
    if a.heldout_seed is not None and (a.input or a.heldout_seed == a.seed):
        raise UsageError("--heldout-seed goes with the simulated scenarios and a seed other than --seed")
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    heldout = None
    if a.input:  # a user's sequence with its truth
        if not a.truth:
            raise UsageError("dpsym evaluate IN needs --truth CSV")
        _need_file(a.truth, "--truth")
        try:
            truth = track_mod.read_truth(a.truth)
        except ValueError as e:
            raise UsageError(f"--truth {a.truth}: {e}")
        fes = _FrontEndChoice(a, default_polar=True)
        src = open_frames(a.input, limit=a.limit)
        with src:
            it = iter(src)
            first = next(it, None)
            if first is None:
                raise InputError(f"{a.input}: no frames")
            fe = fes.required(first[2])
            prog = Progress(src.count, "evaluate", a.quiet)

            def frames():
                yield first[2]
                for _, _, f in it:
                    yield f
            try:
                res = evaluate.run_sequence(frames(), truth, fe, methods, fps=src.fps or 15.0,
                                            progress=prog.update)
            finally:
                prog.close()
        results = [evaluate.Result(_stem(a.input), m, metrics, n) for m, (metrics, n) in res.items()]
        what = f"`{os.path.basename(a.input)}` with the truth `{os.path.basename(a.truth)}`"
    else:
        if a.truth:
            raise UsageError("--truth goes with an input sequence")
        scenarios = a.scenarios.split(",") if a.scenarios else evaluate.default_scenarios()
        bad = [x for x in scenarios if x not in simulate.SCENARIOS]
        if bad:
            raise UsageError(f"dpsym evaluate: unknown scenario(s) {', '.join(bad)}; one of "
                             f"{', '.join(simulate.SCENARIOS)}")
        Progress.started = True  # from here on a failure is a failure of the run
        results = evaluate.run(scenarios, methods, frames=a.frames, seed=a.seed, progress=not a.quiet)
        if a.heldout_seed is not None:
            heldout = (a.heldout_seed, evaluate.run(scenarios, methods, frames=a.frames, seed=a.heldout_seed,
                                                    progress=not a.quiet))
        what = (f"the simulated scenarios ({', '.join(scenarios)}), seed {a.seed}"
                + (f", {a.frames} frames each" if a.frames else ""))
    link = os.path.relpath(a.plot, os.path.dirname(os.path.abspath(a.output)) if a.output else ".") if a.plot else None
    load = f"load average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end"
    text = evaluate.report(results, what, time.perf_counter() - t0, plot=link, heldout=heldout, load=load)
    if a.output:
        with open(a.output, "w", encoding="utf-8") as f:
            f.write(text)
    if a.plot:
        _imwrite(a.plot, evaluate.heatmaps(results))
    if not a.quiet:
        print(text)
    return 0


def _evaluate_illumination(a) -> int:
    """dpsym evaluate --illumination: the lighting benchmark of dpsym.illumination."""
    from . import illumination
    if a.input or a.truth or a.methods or a.scenarios or a.plot:
        raise UsageError("--illumination takes -o, --frames, --video and --quick only")
    if a.output:
        _need_folder(a.output, "-o")
    if a.video:
        _need_file(a.video, "--video")
    if a.frames is not None and a.frames < 2:
        raise UsageError(f"--frames must be at least 2, got {a.frames}")
    Progress.started = True
    text = illumination.main(frames=a.frames or 16, quick=a.quick, video=a.video, output=a.output,
                             progress_factory=lambda total, desc: Progress(total, desc, a.quiet))
    if not a.quiet:
        print(text)
    return 0


# ------------------------------------------------------------------ demo

def cmd_demo(a) -> int:
    from . import demo
    return demo.run(a)


# ------------------------------------------------------------------ main

def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="dpsym", description="Quantitative bilateral symmetry (DPS), symmetry signatures and "
                                           "motion bearings of omnidirectional video.",
                 epilog="Exit codes: 0 done, 2 bad usage or parameters, 1 failure while running, 130 interrupted.")
    ap.add_argument("--version", action="version", version=f"dpsym {__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("panorama", help="raw catadioptric image, video or folder -> panorama(s)",
                       description="Unwarp raw catadioptric frames to 360-degree panoramas (pre-processing: "
                                   "mirror region, median, equalisation). OUT: an image for an image, a video "
                                   "(.mp4/.avi) or a folder for a sequence.")
    p.add_argument("input", metavar="IN", help="image, video, image folder or camera index")
    p.add_argument("-o", "--output", required=True, metavar="OUT")
    _front_end_options(p, default_polar=True, panorama_flag=False)
    _common(p)
    p.set_defaults(func=cmd_panorama)

    p = sub.add_parser("symmetry", help="DPS symmetry image and axes image of one picture",
                       description="The DPS symmetry image S (PL + PR per pixel) and the axes after non-maxima "
                                   "suppression of one picture, or of its panorama with a front-end option. A "
                                   "16-bit PNG/TIFF keeps the raw values, other formats are scaled to 0..255.")
    p.add_argument("input", metavar="IN", help="an image")
    p.add_argument("-o", "--output", required=True, metavar="S_IMAGE")
    p.add_argument("--axes", metavar="AXES_IMAGE", help="the axes image (default: S_IMAGE with _axes)")
    p.add_argument("--grey", action="store_true", help="convert a colour picture to grey first (default: DPS on "
                                                       "all channels)")
    _params_options(p, motion=False)
    _front_end_options(p, default_polar=False, panorama_flag=False)
    _common(p)
    p.set_defaults(func=cmd_symmetry)

    p = sub.add_parser("signature", help="symmetry signatures of an image or a sequence",
                       description="The symmetry signature (column sums of the axes kept by the hysteresis "
                                   "threshold) of every frame: a CSV with one row per frame (frame, time, s0.."
                                   "s{W-1}). Frames are taken as panoramas (grey) unless a front-end option "
                                   "is given.")
    p.add_argument("input", metavar="IN", help="image, video, image folder or camera index")
    p.add_argument("-o", "--output", required=True, metavar="SIG_CSV", help="CSV file, or - for stdout")
    p.add_argument("--plot", metavar="PNG", help="plot the signature (sequences: the mean and the last frame)")
    _params_options(p, motion=False)
    _front_end_options(p, default_polar=False, panorama_flag=False)
    _common(p)
    p.set_defaults(func=cmd_signature)

    p = sub.add_parser("track", help="where something moved: the motion ROI of every frame",
                       description="Compare each frame's symmetry signature with a reference (the first N "
                                   "frames, or --reference-clip) and report the column of the largest error as "
                                   "a bearing. Writes OUT/track.csv (one row per frame), OUT/track.mp4 (the "
                                   "paper's Fig. 10: error bars in red, the ROI in green, its bearing) and "
                                   "OUT/summary.md, and prints the summary.")
    p.add_argument("input", metavar="IN", help="video, image folder or camera index")
    p.add_argument("-o", "--output", metavar="OUT", help="output folder (default: IN's name + .track)")
    p.add_argument("--csv", help="the CSV path (default OUT/track.csv; - for stdout)")
    p.add_argument("--video", help="the annotated video path (default OUT/track.mp4)")
    p.add_argument("--no-video", action="store_true", help="no annotated video")
    p.add_argument("--reference-clip", metavar="CLIP", help="a separate clip of the empty scene as the reference")
    p.add_argument("--truth", metavar="CSV", help="a ground truth (dpsym.simulate's CSV): adds hit columns and "
                                                  "hit rates")
    p.add_argument("--baseline", action="store_true", help="also run OpenCV MOG2 on the same panoramas")
    p.add_argument("--method", choices=["symmetry", "mog2", "framediff", "framediff_lognorm"], default="symmetry",
                   help="symmetry: the symmetry signature error (the default); or an intensity method for "
                        "comparison, labelled as such: OpenCV MOG2, frame differencing of the equalised panoramas, "
                        "or frame differencing of illumination-normalised ones (log minus its blur), which beat "
                        "symmetry in docs/EVALUATION.md")
    p.add_argument("--tracker", action="store_true",
                   help="follow the ROIs with the bearing tracker (Kalman, several targets; docs/tracking.md): "
                        "track columns in the CSV, tracks drawn in the video")
    p.add_argument("--tracker-params", metavar="FILE", help="TrackerParams file (implies --tracker)")
    p.add_argument("--fps", type=float, help="frame rate for the time column (default: the video's)")
    p.add_argument("--color", action="store_true", help="--panorama: keep colour panoramas (default: grey)")
    _params_options(p, motion=True)
    _front_end_options(p, default_polar=True, panorama_flag=True)
    _common(p)
    p.set_defaults(func=cmd_track)

    p = sub.add_parser("evaluate", help="motion methods against a ground truth: symmetry options, tracker, MOG2, "
                                        "frame differencing",
                       description="Runs the motion methods (the paper's symmetry error and its options, each with "
                                   "and without the bearing tracker, OpenCV MOG2 and frame differencing) on the "
                                   "simulated scenarios, or on IN with --truth, and reports per scenario and method: "
                                   "ROI on person 0, on anyone, person 0 among the k peaks, firing on someone, false "
                                   "alarms on empty frames, bearing error and ms per frame.")
    p.add_argument("input", metavar="IN", nargs="?", help="a sequence with a truth CSV (default: the simulator)")
    p.add_argument("--truth", metavar="CSV", help="the truth of IN (dpsym.simulate's format)")
    p.add_argument("--scenarios", help="comma-separated simulator scenarios (default: all)")
    p.add_argument("--methods", help="comma-separated methods (default: all; see dpsym.evaluate.METHODS)")
    p.add_argument("--frames", type=int, help="frames per scenario (default: the scenario's)")
    p.add_argument("--seed", type=int, default=0, help="simulator seed (default 0)")
    p.add_argument("--heldout-seed", type=int, metavar="SEED",
                   help="also run every scenario rendered from SEED and report it as a held-out section")
    p.add_argument("-o", "--output", metavar="MD", help="write the report (Markdown) here")
    p.add_argument("--plot", metavar="PNG", help="write scenario x method heat maps of 'ROI on person 0' and of "
                                                 "false alarms")
    p.add_argument("--illumination", action="store_true",
                   help="the illumination benchmark instead (docs/ILLUMINATION.md): signature correlation and ROI "
                        "under lighting changes per cost, pre-processing and signature kind; with -o, --frames "
                        "(per source, default 16), --video, --quick")
    p.add_argument("--video", metavar="MP4", help="--illumination: the catadioptric video (default "
                                                  "../shared/data/bloggie-catadioptric/input.mp4)")
    p.add_argument("--quick", action="store_true", help="--illumination: 3 frames per source, fewer configurations")
    _front_end_options(p, default_polar=True, panorama_flag=False)
    _common(p)
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("demo", help="simulated walk around the robot: the paper's figures and accuracy",
                       description="Simulates a person walking around a robot with a hyperboloidal-mirror "
                                   "camera, runs the whole pipeline from the raw frames, writes the paper's "
                                   "Fig. 9 panel, the Fig. 10 video and a contact sheet, and prints the ROI hit "
                                   "rate against the ground truth beside OpenCV MOG2 on the same frames.")
    p.add_argument("-o", "--output", default="dpsym-demo", metavar="DIR", help="output folder (default dpsym-demo)")
    p.add_argument("--scenario", default="walk", help="a dpsym.simulate scenario (default walk)")
    p.add_argument("--frames", type=int, help="number of frames (default: the scenario's)")
    p.add_argument("--seed", type=int, default=0, help="simulator seed (default 0)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_demo)

    from .localise import add_map_parser
    add_map_parser(sub, _params_options, _front_end_options, _common)
    return ap


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = build_parser()
    Progress.started = False
    a = None
    try:
        a = ap.parse_args(argv)
        if a.command is None:
            ap.print_help(sys.stderr)
            return 2
        if getattr(a, "limit", None) is not None and a.limit < 1:
            raise UsageError(f"dpsym {a.command}: --limit must be at least 1, got {a.limit}")
        return a.func(a)
    except UsageError as e:
        print(str(e), file=sys.stderr)
        return 2
    except (InputError, ValueError, TypeError) as e:
        # while setting up (parameters, paths, files): the caller's to fix; once
        # frames flow (Progress started), a failure of the run
        print(f"dpsym {getattr(a, 'command', '')}: {_one_line(e)}", file=sys.stderr)
        return 1 if Progress.started else 2
    except StreamError as e:
        print(f"dpsym {getattr(a, 'command', '')}: {_one_line(e)}; the outputs keep what was done before it", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("dpsym: interrupted", file=sys.stderr)
        return 130
    except (OSError, RuntimeError, cv2.error, MemoryError) as e:
        print(f"dpsym {getattr(a, 'command', '')}: {_one_line(e)}", file=sys.stderr)
        return 1
    except Exception as e:  # a bug of ours: still one line, the traceback on request
        if os.environ.get("DPSYM_DEBUG"):
            raise
        print(f"dpsym {getattr(a, 'command', '')}: internal error {type(e).__name__}: {_one_line(e)} "
              f"(DPSYM_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1


def _one_line(e: BaseException, kept: str = "") -> str:
    """The error on one line, then ``kept``, then its notes (a sink that
    failed too while closing)."""
    parts = [str(e) or type(e).__name__] + ([kept] if kept else []) + [str(n) for n in getattr(e, "__notes__", ())]
    return " ".join("; ".join(parts).split())


if __name__ == "__main__":
    sys.exit(main())
