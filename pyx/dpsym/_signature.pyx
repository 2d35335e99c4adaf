# cython: language_level=3, boundscheck=False, wraparound=False
"""Symmetry axes, hysteresis, symmetry signatures and the motion region of
interest (spec sections 2 to 5), the signature pipeline and the motion detector.
"""

from libc.string cimport memcpy
from libcpp cimport bool as cbool
from libcpp.string cimport string
from libcpp.vector cimport vector
cimport numpy as cnp

import os
from typing import NamedTuple, Optional

import numpy as np

from ._cv cimport CV_64F, Mat, View, image_arg, map_doubles, new_array, raise_py_error, to_name, view_of
from ._params cimport params_copy, params_struct
from ._params import Params
from ._convert import as_bool, as_float, as_int
from ._symmetry cimport CSymmetryParams
from ._tracking cimport CBearingTrack, CTrackerParams, track_list
from ._tracking import TrackerParams

cnp.import_array()

__all__ = ["row_maxima", "hysteresis", "signature", "symmetry_signature", "estimate_noise", "signature_error", "smooth_error", "motion_roi",
           "motion_rois", "column_bearing", "ReferenceSignature", "MotionROI", "AxesParams", "HysteresisParams",
           "MotionParams", "SignatureParams", "NoiseThresholdParams", "PipelineParams", "PipelineResult", "SignaturePipeline", "MotionResult",
           "MotionDetector", "FusedMotionParams", "FusedMotionDetector", "prediction_bound",
           "IntensityMotionParams", "IntensityMotionDetector"]

cdef extern from "dpsym/pipeline.hpp" namespace "dpsym" nogil:
    cdef cppclass CAxesParams "dpsym::AxesParams":
        int radius
        void validate() except +raise_py_error
    cdef cppclass CHysteresisParams "dpsym::HysteresisParams":
        double low, high
        cbool binary
        void validate() except +raise_py_error
    cdef cppclass CMotionParams "dpsym::MotionParams":
        int referenceFrames, smoothing, roiWidth
        double updateRate
        void validate() except +raise_py_error
    cdef cppclass CPipelineStats "dpsym::PipelineStats":
        double noise, threshold
    cdef cppclass CPipelineParams "dpsym::PipelineParams":
        CSymmetryParams symmetry
        CAxesParams axes
        CHysteresisParams hysteresis
        void validate() except +raise_py_error
    cdef cppclass CMotionDetectorParams "dpsym::MotionDetectorParams":
        CPipelineParams pipeline
        CMotionParams motion
        CTrackerParams tracker
        void validate() except +raise_py_error
    cdef cppclass CMotionRoi "dpsym::MotionRoi":
        int center, width, start
        double bearing, error
        int extentStart, extentEnd
    cdef cppclass CReferenceSignature "dpsym::ReferenceSignature":
        int count()
        cbool empty()
        int width()
        void reset()

cdef extern from "dpsym/decision.hpp" namespace "dpsym" nogil:
    cdef cppclass CFusedMotionParams "dpsym::FusedMotionParams":
        void validate() except +raise_py_error
    double cppPredictionBound "dpsym::predictionBound"(int, double) except +raise_py_error

cdef extern from "dpsym/intensity.hpp" namespace "dpsym" nogil:
    cdef cppclass CIntensityMotionParams "dpsym::IntensityMotionParams":
        void validate() except +raise_py_error

cdef extern from "glue/py_signature.hpp" namespace "dpsym_py" nogil:

    void cppRowMaxima "dpsym_py::rowMaxima"(const View&, int, const string&,
                                            View&) except +raise_py_error
    void cppHysteresis "dpsym_py::hysteresis"(const View&, double, double, const string&, cbool,
                                              View&) except +raise_py_error
    void cppSignature "dpsym_py::signature"(const View&, View&) except +raise_py_error
    void cppSymmetrySignature "dpsym_py::symmetrySignature"(const View&, double, View&) except +raise_py_error
    double cppEstimateNoise "dpsym_py::estimateNoise"(const View&) except +raise_py_error
    void cppSignatureError "dpsym_py::signatureError"(const View&, const View&,
                                                      View&) except +raise_py_error
    void cppSmoothError "dpsym_py::smoothError"(const View&, int, View&) except +raise_py_error
    CMotionRoi cppMotionRoi "dpsym_py::motionRoi"(const View&, int, int, View&) except +raise_py_error
    vector[CMotionRoi] cppMotionRois "dpsym_py::motionRois"(const View&, int, int, int) except +raise_py_error
    void cppColumnBearings "dpsym_py::columnBearings"(const double*, long long, int,
                                                      double*) except +raise_py_error

    void referenceAdd(CReferenceSignature&, const View&) except +raise_py_error
    void referenceBlend(CReferenceSignature&, const View&, double) except +raise_py_error
    vector[double] referenceMean(const CReferenceSignature&) except +raise_py_error
    vector[double] referenceVariance(const CReferenceSignature&) except +raise_py_error

    void saveDetectorParams(const string&, const CMotionDetectorParams&) except +raise_py_error
    CMotionDetectorParams loadDetectorParams(const string&) except +raise_py_error

    void pipelineCompute(const CPipelineParams&, const View&, View&, View&, View&,
                         View&, CPipelineStats&) except +raise_py_error

    cdef cppclass FusedHandle:
        void create(const CPipelineParams&, const CFusedMotionParams&) except +raise_py_error
        void apply(const View&, const View&, View&, View&, CMotionRoi&, vector[CMotionRoi]&, cbool&, cbool&,
                   double&, CPipelineStats&) except +raise_py_error
        void reset() except +raise_py_error
        int referenceCount() except +raise_py_error
        CPipelineParams pipelineParams() except +raise_py_error
        CFusedMotionParams fusedParams() except +raise_py_error

    cdef cppclass IntensityHandle:
        void create(const CIntensityMotionParams&) except +raise_py_error
        void apply(const View&, View&, CMotionRoi&, vector[CMotionRoi]&, cbool&, cbool&,
                   double&) except +raise_py_error
        void reset() except +raise_py_error
        int referenceCount() except +raise_py_error
        CIntensityMotionParams params() except +raise_py_error

    cdef cppclass MotionHandle:
        void create(const CMotionDetectorParams&) except +raise_py_error
        void apply(const View&, View&, View&, View&, CMotionRoi&, vector[CMotionRoi]&, vector[CBearingTrack]&,
                   cbool&, int&, double&, CPipelineStats&) except +raise_py_error
        void addReference(const View&) except +raise_py_error
        void addReferenceSignature(const View&) except +raise_py_error
        void resetReference() except +raise_py_error
        int referenceCount() except +raise_py_error
        vector[double] reference() except +raise_py_error
        CMotionDetectorParams params() except +raise_py_error


# ---------------------------------------------------------------- helpers

cdef object _vector_arg(v, str name, View* out):
    """A signature-like argument as a C-contiguous float64 1-D array, its View in *out.

    Accepts a 1-D array (or a (1, W) row, as cv2 returns them) of any real dtype.
    """
    arr = np.asarray(v)
    if arr.ndim == 2 and arr.shape[0] == 1:
        arr = arr[0]
    if arr.ndim != 1:
        raise TypeError(f"{name} must be a 1-D array of length W (a signature), got shape {arr.shape}")
    if arr.dtype == np.bool_ or not (np.issubdtype(arr.dtype, np.integer)
                                     or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    if arr.shape[0] > np.iinfo(np.int32).max:
        raise ValueError(f"{name} is too long: {arr.shape[0]}")
    return view_of(np.ascontiguousarray(arr, dtype=np.float64), CV_64F, out)


cdef object _array_or_none(const vector[double]& v):
    """A copy of `v` as float64, or None when it is empty."""
    if v.size() == 0:
        return None
    out = np.empty(v.size(), np.float64)
    memcpy(cnp.PyArray_DATA(out), v.data(), v.size() * sizeof(double))
    return out


def _check_front_end(front_end):
    if front_end is not None and not callable(front_end):
        raise TypeError("front_end must be None or a callable frame -> panorama, got "
                        f"{type(front_end).__name__}")
    return front_end


cdef object _panorama(front_end, frame):
    """The panorama the pipeline sees: the frame, or the front end's output."""
    return frame if front_end is None else front_end(frame)


# ---------------------------------------------------------------- stages

def row_maxima(S, radius=1, border="clip"):
    """The axes image N of a symmetry image S (spec section 2).

    ``S``: 2-D uint8, uint16 or float32 (normally ``dpsym.symmetry(img).S``).
    ``N`` has S's shape and dtype: ``N = S`` at the centre ``a + (b-a)//2`` of
    every plateau ``[a, b]`` of a row whose two outside neighbours are smaller,
    that is positive and not smaller than any S within ``radius`` columns;
    0 elsewhere. ``border="wrap"`` treats rows as circular (a 360-degree
    panorama: plateaus and windows continue across the seam); under ``"clip"``
    off-image counts as smaller. A constant row has no maximum.
    """
    cdef View src, dst
    arr = image_arg(S, "S", &src)
    cdef int r = as_int(radius, "radius")
    cdef string b = to_name(border, "border")
    out = new_array((src.rows, src.cols), arr.dtype, &dst)
    with nogil:
        cppRowMaxima(src, r, b, dst)
    return out


def hysteresis(N, low, high, border="clip", binary=False):
    """Hysteresis threshold of an axes image N (spec section 3).

    Keeps ``N`` where ``N >= high``, or where ``N >= low`` and an 8-connected
    path of pixels ``>= low`` joins it to a pixel ``>= high``; 0 elsewhere.
    ``border="wrap"``: the left and right image edges are adjacent (the
    panorama seam). Output: N's dtype and values, or with ``binary=True``
    uint8 255 where kept. ``low <= high`` (ValueError otherwise); ``binary``
    is a bool (TypeError otherwise).
    """
    cdef View src, dst
    arr = image_arg(N, "N", &src)
    cdef double lo = as_float(low, "low"), hi = as_float(high, "high")
    cdef string b = to_name(border, "border")
    cdef cbool bin_ = as_bool(binary, "binary")
    out = new_array((src.rows, src.cols), np.uint8 if bin_ else arr.dtype, &dst)
    with nogil:
        cppHysteresis(src, lo, hi, b, bin_, dst)
    return out


def signature(H):
    """The symmetry image signature (spec section 4): the sum of every column
    of H (2-D uint8, uint16 or float32) as a float64 vector of length W."""
    cdef View src, dst
    arr = image_arg(H, "H", &src)
    out = new_array(src.cols, np.float64, &dst)
    with nogil:
        cppSignature(src, dst)
    return out


def symmetry_signature(S, level=0.0):
    """A soft signature of the dense symmetry image S (2-D uint8, uint16 or
    float32, finite): ``s[x] = sum over rows y of max(S[y, x] - level, 0)``,
    each term rounded to float64 once and each column's sum exactly rounded
    (``math.fsum``); float64 of length W. ``level`` finite; 0 gives the column
    sums of S. See docs/signatures.md, "Soft signatures"."""
    cdef View src, dst
    arr = image_arg(S, "S", &src)
    cdef double lv = as_float(level, "level")
    out = new_array(src.cols, np.float64, &dst)
    with nogil:
        cppSymmetrySignature(src, lv, dst)
    return out


def estimate_noise(image):
    """A robust estimate of the noise standard deviation of ``image`` (2-D or
    (H, W, C); uint8, uint16 or float32; at least 2 columns): the lower median
    ``m`` of the absolute differences of horizontal neighbours
    ``|I[y, x+1] - I[y, x]|`` (every channel, no wrap) divided by
    ``0.6745 * sqrt(2)``. The pipeline's ``noise_threshold`` uses it."""
    cdef View src
    arr = image_arg(image, "image", &src)
    cdef double sigma
    with nogil:
        sigma = cppEstimateNoise(src)
    return sigma


def signature_error(reference, signature):
    """The squared error vector ``e = (reference - signature)**2`` (spec section 5).

    Both are 1-D of the same length W (TypeError otherwise), finite
    (ValueError for NaN or inf). Returns float64 of length W.
    """
    cdef View vr, vs, ve
    r = _vector_arg(reference, "reference", &vr)
    s = _vector_arg(signature, "signature", &vs)
    out = new_array(vs.cols, np.float64, &ve)
    with nogil:
        cppSignatureError(vr, vs, ve)
    return out


def smooth_error(error, radius):
    """The circular moving average of an error vector over ``2*radius+1``
    columns: ``out[x] = mean(error[(x+d) % W] for |d| <= radius)``;
    ``0 <= radius <= (W-1)//2``. Returns float64 of length W."""
    cdef View ve, vo
    e = _vector_arg(error, "error", &ve)
    cdef int k = as_int(radius, "radius")
    out = new_array(ve.cols, np.float64, &vo)
    with nogil:
        cppSmoothError(ve, k, vo)
    return out


class MotionROI(NamedTuple):
    """The motion region of interest: ``width`` columns centred at ``center``,
    wrapping around the seam; ``extent_start .. extent_end`` (inclusive,
    circular) is the run of columns around ``center`` whose score is at least
    half the peak's (``extent_columns(W)`` lists them). The extent fields
    default to -1 (unknown), so a MotionROI made from the first five fields
    alone still constructs."""
    center: int      #: column of the largest error (ties: the smallest column)
    width: int       #: number of columns
    start: int       #: first column, ``(center - width // 2) % W``
    bearing: float   #: bearing of ``center`` in degrees, ``(center + 0.5) * 360 / W - 180``
    error: float     #: the error at ``center`` (the smoothed error when smoothing > 0)
    extent_start: int = -1  #: first column of the peak's half-height run (``> extent_end`` across the seam)
    extent_end: int = -1    #: last column of that run, inclusive (0 .. W-1 when every column qualifies)

    def extent_columns(self, W):
        """The extent's column indices in a panorama of width W (wrapping)."""
        if self.extent_start < 0 or self.extent_end < 0:
            raise ValueError("this MotionROI has no extent (extent_start/extent_end are -1)")
        return (self.extent_start + np.arange((self.extent_end - self.extent_start) % W + 1)) % W

    def columns(self, W):
        """The ROI's column indices in a panorama of width W (wrapping)."""
        return (self.start + np.arange(self.width)) % W


cdef object _roi(const CMotionRoi& r):
    return MotionROI(r.center, r.width, r.start, r.bearing, r.error, r.extentStart, r.extentEnd)


cdef list _rois(const vector[CMotionRoi]& v):
    return [_roi(v[i]) for i in range(v.size())]


def motion_roi(error, width, smoothing=0):
    """The motion ROI of an error vector (spec section 5): its centre is the
    argmax of ``error`` (ties: the smallest column), or with ``smoothing > 0``
    the argmax of ``smooth_error(error, smoothing)``; ``1 <= width <= W``.
    Returns a :class:`MotionROI`."""
    cdef View ve, vs
    e = _vector_arg(error, "error", &ve)
    cdef int w = as_int(width, "roi_width"), k = as_int(smoothing, "smoothing")
    score = new_array(ve.cols, np.float64, &vs)
    cdef CMotionRoi r
    with nogil:
        r = cppMotionRoi(ve, w, k, vs)
    return _roi(r)


def motion_rois(score, width, k=1, separation=0):
    """Up to ``k`` ROIs at the strongest separated peaks of a circular score
    (normally ``MotionResult.score``; no smoothing is applied here): the argmax
    (ties: the smallest column), then the largest score among the columns at a
    circular distance ``>= separation`` from every centre chosen so far (ties:
    the smallest column), and so on until ``k`` are chosen or no column is left.
    ``1 <= width <= W``; ``k >= 1``; ``separation >= 1``, or 0 for ``width``
    (ROIs that do not overlap). Returns a list of :class:`MotionROI`, the
    first equal to ``motion_roi(score, width)``."""
    cdef View vs
    s = _vector_arg(score, "score", &vs)
    cdef int w = as_int(width, "roi_width"), n = as_int(k, "peaks"), sep = as_int(separation, "peak_separation")
    cdef vector[CMotionRoi] r
    with nogil:
        r = cppMotionRois(vs, w, n, sep)
    return _rois(r)


def column_bearing(column, width):
    """The bearing in degrees of a column of a 360-degree panorama of
    ``width`` columns: ``(column + 0.5) * 360 / width - 180`` (spec section 5),
    for ``-0.5 <= column <= width - 0.5`` (ValueError outside).
    ``column`` is a number (returns a float) or an array (returns float64 of
    its shape)."""
    return map_doubles(column, as_int(width, "width"), cppColumnBearings)


cdef class ReferenceSignature:
    """The reference signature: the mean of the signatures added so far.

    ``add(s)`` adds one (all of the first one's length), ``blend(s, rate)``
    applies a running-mean update ``mean = (1-rate)*mean + rate*s``,
    ``reset()`` empties it; ``mean`` is a copy (None while empty).
    ``variance`` (a copy, None while empty) is the per-column population
    variance of the added signatures (Welford's update), and after ``blend``
    the exponentially weighted one, ``var = (1-rate)*(var + rate*d**2)`` with
    ``d = s - mean`` (the mean before the blend). A sum of
    signatures beyond the float64 range is a ValueError that leaves the
    reference as it was. Every call holds the GIL (they take O(W)), so one
    object may be shared by threads.
    """
    cdef CReferenceSignature c

    def add(self, signature):
        cdef View v
        s = _vector_arg(signature, "signature", &v)
        referenceAdd(self.c, v)

    def blend(self, signature, rate):
        cdef View v
        s = _vector_arg(signature, "signature", &v)
        cdef double r = as_float(rate, "update_rate")
        referenceBlend(self.c, v, r)

    def reset(self):
        self.c.reset()

    @property
    def mean(self):
        return _array_or_none(referenceMean(self.c))

    @property
    def variance(self):
        return _array_or_none(referenceVariance(self.c))

    @property
    def count(self):
        return self.c.count()

    @property
    def width(self):
        """The signature length (0 while empty)."""
        return self.c.width()

    def __len__(self):
        return self.c.count()

    def __repr__(self):
        return f"ReferenceSignature(count={self.count}, width={self.width})"


# ---------------------------------------------------------------- parameters

class AxesParams(Params):
    """Parameters of the axes stage (node ``axes``).

    ``radius``: q >= 1, the neighbourhood ``|x' - x| <= q`` an axis must dominate.
    ``border``: ``"follow_symmetry"`` (the DPS border: wrap for a panorama),
    ``"clip"`` or ``"wrap"``.
    """
    _type = "AxesParams"


class HysteresisParams(Params):
    """Parameters of the hysteresis stage (node ``hysteresis``).

    ``low <= high``: pixels ``>= high`` are kept, pixels ``>= low`` when
    8-connected to one. ``border``: ``"follow_symmetry"``, ``"clip"`` or
    ``"wrap"``. ``binary`` (a bool): output uint8 255 instead of the axes' values.
    """
    _type = "HysteresisParams"


class MotionParams(Params):
    """Parameters of the motion detector (node ``motion``).

    ``reference_frames``: n >= 0, the first n frames form the reference (0: only
    frames passed to ``add_reference``). ``update``: ``"fixed"`` (the paper) or
    ``"running"`` (after each frame ``ref = (1-update_rate)*ref + update_rate*s``).
    ``update_rate`` in (0, 1]. ``smoothing``: the ROI centre is the argmax of the
    error averaged circularly over ``2*smoothing+1`` columns (0: the raw error,
    the paper). ``roi_width``: ROI width in columns (1 .. W).

    ``error``: the error vector of a compared frame: ``"paper"`` (the default,
    ``(ref - s)**2``), ``"zscore"`` (``(ref - s)**2 / max(var, variance_floor)``,
    ``var`` the reference's per-column variance), ``"signature_difference"``
    (``(s - s_prev)**2``, the previous frame's signature) or
    ``"symmetry_difference"`` (column sums of ``|S - S_prev|``, the previous
    frame's dense symmetry image). ``variance_floor`` in (0, 1e100] (default 1). ``peaks``
    >= 1: how many ROIs (``MotionResult.rois``); ``peak_separation``: least
    circular distance of their centres in columns (0: ``roi_width``). The exact
    rules are in docs/signatures.md.

    ``tracker`` (a bool, default False): every compared frame also feeds its
    ROIs, as (bearing, error) measurements, to the detector's
    :class:`dpsym.BearingTracker` (its parameters: the detector's ``tracker``,
    a :class:`dpsym.TrackerParams`), ``dt = 1 / frame_rate`` seconds after the
    previous compared frame; ``MotionResult.tracks`` holds its tracks (when
    the detector decides, a frame not detected gives no measurement).
    ``frame_rate``: frames per second, a finite number > 0 (default 15).

    The decision (docs/decision.md, "The symmetry detector's decision"; made
    once the reference holds at least 3 signatures; the names and defaults of
    :class:`FusedMotionParams`): ``false_alarm_rate`` (0.01), ``sigma_floor``
    (0.3, in (0, 5]), ``noise_floor`` (0.25), ``window`` (60), ``adapt_rate`` (0.05),
    ``holdoff`` (5), ``confirm`` (True) and ``confirm_radius`` (64).

    ``save(path)`` writes a file with the ``motion`` node only (see
    ``PipelineParams.save`` for one file); ``load`` reads the ``motion`` node
    of a parameter file.
    """
    _type = "MotionParams"


class SignatureParams(Params):
    """Which signature the pipeline gives (node ``signature``).

    ``kind``: ``"axes"`` (the default, the paper: column sums of the hysteresis
    output H), ``"symmetry"`` (column sums of the dense symmetry image S) or
    ``"symmetry_above"`` (column sums of ``max(S - level, 0)``); ``level``: a
    finite number in S's units (symmetry_above only). The soft kinds change by
    as much as S changes; see docs/signatures.md, "Soft signatures".
    """
    _type = "SignatureParams"


class NoiseThresholdParams(Params):
    """A DPS threshold relative to the frame's noise (node ``noise_threshold``).

    ``factor`` k >= 0: with k > 0 every panorama is thresholded at
    ``T = max(k * estimate_noise(panorama), minimum)`` instead of
    ``symmetry.threshold``; 0 (the default) keeps ``symmetry.threshold``.
    ``minimum`` > 0 (default 1). The estimate and T are reported in
    ``PipelineResult`` and ``MotionResult`` (``noise``, ``threshold``).
    """
    _type = "NoiseThresholdParams"


class PipelineParams(Params):
    """The parameters of every stage from a panorama to its signature.

    ``symmetry``: a :class:`dpsym.SymmetryParams` (default: the SymmetryParams
    defaults with ``border="wrap"``, a 360-degree panorama); ``axes``: an
    :class:`AxesParams`; ``hysteresis``: a :class:`HysteresisParams`. Setting
    one copies it in; reading one gives a view (``p.symmetry.threshold = 40``
    changes ``p``). The axes and hysteresis borders default to
    ``"follow_symmetry"``. The DPS orientation must be ``"vertical"``.
    ``signature``: a :class:`SignatureParams` (the paper's axes signature by
    default, or a soft one); ``noise_threshold``: a
    :class:`NoiseThresholdParams` (off by default).

    ``save(path, motion=None, tracker=None)`` writes one OpenCV FileStorage
    file (YAML, XML or JSON by extension) with the nodes ``symmetry``,
    ``axes``, ``hysteresis``, ``motion`` and ``tracker`` (a
    :class:`dpsym.TrackerParams`; the defaults when not given): the file C++
    ``MotionDetectorParams::read`` and ``PipelineParams::read`` use;
    ``PipelineParams.load(path)``, ``MotionParams.load(path)``,
    ``TrackerParams.load(path)`` and ``MotionDetector.load(path)`` read it.
    """
    _type = "PipelineParams"

    def __init__(self, symmetry=None, axes=None, hysteresis=None, signature=None, noise_threshold=None):
        # checked as a whole by validate() and by every algorithm, not here:
        # the stages may be set one after another
        for name, value in (("symmetry", symmetry), ("axes", axes), ("hysteresis", hysteresis),
                            ("signature", signature), ("noise_threshold", noise_threshold)):
            if value is not None:
                setattr(self, name, value)

    def save(self, path, motion=None, tracker=None):
        """Write every stage's parameters (and ``motion``, a MotionParams, and
        ``tracker``, a TrackerParams) to one file."""
        self.validate()
        cdef CMotionDetectorParams d
        d.pipeline = (<CPipelineParams*>params_struct(self, "PipelineParams", "params"))[0]
        if motion is not None:
            d.motion = (<CMotionParams*>params_struct(motion, "MotionParams", "motion"))[0]
            d.motion.validate()
        if tracker is not None:
            d.tracker = (<CTrackerParams*>params_struct(tracker, "TrackerParams", "tracker"))[0]
            d.tracker.validate()
        saveDetectorParams(os.fsencode(path), d)


cdef object _pipeline_copy(const CPipelineParams& c):
    return params_copy(&c, "PipelineParams")


cdef CPipelineParams _pipeline_struct(params, what) except *:
    return (<CPipelineParams*>params_struct(params, "PipelineParams", what))[0]


# ---------------------------------------------------------------- pipeline

class PipelineResult(NamedTuple):
    """What the pipeline computes from one frame (the paper's Fig. 9)."""
    panorama: np.ndarray    #: the panorama (the frame, or the front end's output)
    symmetry: np.ndarray    #: uint16 (H, W): the DPS symmetry image S
    axes: np.ndarray        #: uint16 (H, W): the axes image N (row maxima of S)
    hysteresis: np.ndarray  #: uint16 (H, W), or uint8 255 when binary: the thresholded axes H
    signature: np.ndarray   #: float64 (W,): the column sums of H (or of S: ``params.signature``)
    noise: float = float("nan")  #: the panorama's noise estimate (NaN unless ``noise_threshold.factor > 0``)
    threshold: float = 0.0  #: the DPS threshold used on this panorama

    def __repr__(self):
        h, w = self.symmetry.shape
        return f"PipelineResult({h}x{w}, signature sum {float(self.signature.sum()):g})"


cdef class SignaturePipeline:
    """Panorama -> symmetry image -> axes -> hysteresis -> signature, in one call.

    ``params``: a :class:`PipelineParams` (default ``PipelineParams()``), copied
    at construction. ``front_end``: None (frames are panoramas: uint8 (H, W) or
    (H, W, 3)) or a callable frame -> panorama applied first (e.g. the
    omnidirectional front end). ``signature(frame)`` returns the signature;
    ``compute(frame)`` a :class:`PipelineResult` with the intermediates.
    The GIL is released while C++ runs.
    """
    cdef CPipelineParams c
    cdef object _front_end

    def __init__(self, params=None, *, front_end=None):
        if params is None:
            params = PipelineParams()
        self.c = _pipeline_struct(params, "params")
        self.c.validate()
        self._front_end = _check_front_end(front_end)

    @property
    def params(self):
        """A copy of the parameters."""
        return _pipeline_copy(self.c)

    @property
    def front_end(self):
        return self._front_end


    def signature(self, frame):
        """The signature of ``frame``: float64 of length W (the panorama's width)."""
        return self._run(frame, False).signature

    def compute(self, frame):
        """The signature of ``frame`` and the intermediates, a :class:`PipelineResult`."""
        return self._run(frame, True)

    def __call__(self, frame):
        """Same as ``signature(frame)``."""
        return self.signature(frame)

    cdef object _run(self, frame, cbool intermediates):
        cdef View src, vsig, vs, vn, vh  # vs, vn, vh: no data (not wanted) unless intermediates
        cdef CPipelineStats st
        pano = _panorama(self._front_end, frame)
        arr = image_arg(pano, "panorama", &src)
        hw = (src.rows, src.cols)
        sig = new_array(src.cols, np.float64, &vsig)
        S = N = H = None
        if intermediates:
            S, N = new_array(hw, np.uint16, &vs), new_array(hw, np.uint16, &vn)
            H = new_array(hw, np.uint8 if self.c.hysteresis.binary else np.uint16, &vh)
        with nogil:
            pipelineCompute(self.c, src, vsig, vs, vn, vh, st)
        return PipelineResult(pano, S, N, H, sig, st.noise, st.threshold)

    def __repr__(self):
        return f"SignaturePipeline(params={self.params!r}, front_end={self._front_end!r})"


# ---------------------------------------------------------------- motion

class MotionResult(NamedTuple):
    """What the motion detector gives for one frame."""
    is_reference: bool               #: the frame went into the reference (no error, no ROI)
    signature: np.ndarray            #: float64 (W,)
    error: Optional[np.ndarray]      #: float64 (W,), the chosen error (``motion.error``; paper: (reference - signature)**2); None for a reference frame
    score: Optional[np.ndarray]      #: the vector the ROI is the argmax of (error, or its smoothed version)
    roi: Optional[MotionROI]         #: the motion ROI; None for a reference frame
    rois: Optional[list]             #: up to ``motion.peaks`` MotionROIs, ``rois[0] == roi``; None for a reference frame
    tracks: Optional[list] = None    #: ``motion.tracker``: the tracker's live dpsym.BearingTracks after this frame ([] when off); None for a reference frame
    noise: float = float("nan")      #: the frame's noise estimate (NaN unless ``noise_threshold.factor > 0``)
    threshold: float = 0.0           #: the DPS threshold used on this frame
    detected: Optional[bool] = None  #: whether something moved (FusedMotionDetector; MotionDetector with at least 3 reference signatures); None for a reference frame and without a decision
    level: float = float("nan")      #: how far the evidence stands above the scene's noise, in noise units (docs/decision.md); NaN without a decision


cdef class MotionDetector:
    """Symmetry signatures of a frame sequence compared with a reference.

    ``params``: a :class:`PipelineParams`; ``motion``: a :class:`MotionParams`;
    ``tracker``: a :class:`dpsym.TrackerParams`, the parameters of the bearing
    tracker used when ``motion.tracker`` is on (None: the defaults);
    ``front_end``: None (frames are panoramas) or a callable frame -> panorama.
    The first ``motion.reference_frames`` frames passed to ``apply`` (and any
    passed to ``add_reference``) form the reference, the mean of their
    signatures; every later frame yields its error vector and its
    :class:`MotionROI` (centre column, width, bearing in degrees). With
    ``motion.update="running"`` the reference follows the scene slowly. Once
    the reference holds at least 3 signatures the detector also decides
    (``MotionResult.detected`` and ``level``; docs/decision.md, "The symmetry
    detector's decision"; the fields ``false_alarm_rate`` .. ``confirm_radius``
    of :class:`MotionParams`); with fewer it gives a score only. With
    ``motion.tracker=True`` the ROIs of every compared frame update a
    :class:`dpsym.BearingTracker` (``dt = 1 / motion.frame_rate``; when the
    detector decides, only those of detected frames) and
    ``MotionResult.tracks`` is its list of tracks, as ``BearingTracker.update``
    returns it; ``reset_reference()`` deletes the tracks.
    State lives in C++; calls release the GIL (also to wait for another
    thread's call) and are serialised per detector.
    Until ``__init__`` has run (a subclass's ``__init__`` must call it) every
    call raises RuntimeError.
    """
    cdef MotionHandle h
    cdef object _front_end

    def __init__(self, params=None, motion=None, tracker=None, *, front_end=None):
        if params is None:
            params = PipelineParams()
        if motion is None:
            motion = MotionParams()
        if tracker is None:
            tracker = TrackerParams()
        cdef CMotionDetectorParams c
        c.pipeline = _pipeline_struct(params, "params")
        c.motion = (<CMotionParams*>params_struct(motion, "MotionParams", "motion"))[0]
        c.tracker = (<CTrackerParams*>params_struct(tracker, "TrackerParams", "tracker"))[0]
        self._front_end = _check_front_end(front_end)
        with nogil:
            self.h.create(c)

    @classmethod
    def load(cls, path, *, front_end=None):
        """A detector with the parameters of one file (nodes symmetry, axes,
        hysteresis, motion and, when present, tracker)."""
        cdef CMotionDetectorParams c = loadDetectorParams(os.fsencode(path))  # absent nodes: the defaults
        return cls(params_copy(&c.pipeline, "PipelineParams"), params_copy(&c.motion, "MotionParams"),
                   params_copy(&c.tracker, "TrackerParams"), front_end=front_end)

    cdef CMotionDetectorParams _params(self) except *:
        cdef CMotionDetectorParams c
        with nogil:  # may wait for another thread's apply
            c = self.h.params()
        return c

    @property
    def params(self):
        """A copy of the pipeline parameters."""
        cdef CMotionDetectorParams c = self._params()
        return _pipeline_copy(c.pipeline)

    @property
    def motion(self):
        """A copy of the motion parameters."""
        cdef CMotionDetectorParams c = self._params()
        return params_copy(&c.motion, "MotionParams")

    @property
    def tracker(self):
        """A copy of the bearing tracker's parameters (a TrackerParams)."""
        cdef CMotionDetectorParams c = self._params()
        return params_copy(&c.tracker, "TrackerParams")

    @property
    def front_end(self):
        return self._front_end

    def apply(self, frame):
        """Process one frame; returns a :class:`MotionResult`."""
        cdef View src, vs, ve, vc
        arr = image_arg(_panorama(self._front_end, frame), "panorama", &src)
        sig = new_array(src.cols, np.float64, &vs)
        err = new_array(src.cols, np.float64, &ve)
        score = new_array(src.cols, np.float64, &vc)
        cdef CMotionRoi r
        cdef vector[CMotionRoi] rs
        cdef vector[CBearingTrack] ts
        cdef cbool is_ref = False
        cdef int decided = -1
        cdef double level = float("nan")
        cdef CPipelineStats st
        with nogil:
            self.h.apply(src, vs, ve, vc, r, rs, ts, is_ref, decided, level, st)
        if is_ref:
            return MotionResult(True, sig, None, None, None, None, None, st.noise, st.threshold)
        return MotionResult(False, sig, err, score, _roi(r), _rois(rs), track_list(ts), st.noise, st.threshold,
                            None if decided < 0 else bool(decided), level)

    def add_reference(self, frame):
        """Add a frame's signature to the reference."""
        cdef View src
        arr = image_arg(_panorama(self._front_end, frame), "panorama", &src)
        with nogil:
            self.h.addReference(src)

    def add_reference_signature(self, signature):
        """Add a signature (float64 length W) to the reference."""
        cdef View v
        s = _vector_arg(signature, "signature", &v)
        with nogil:
            self.h.addReferenceSignature(v)

    def reset_reference(self):
        """Empty the reference (and delete the tracker's tracks): the next
        reference_frames frames form a new one."""
        with nogil:
            self.h.resetReference()

    @property
    def reference(self):
        """A copy of the reference signature, or None while there is none."""
        cdef vector[double] r
        with nogil:
            r = self.h.reference()
        return _array_or_none(r)

    @property
    def reference_count(self):
        """How many signatures the reference is the mean of."""
        cdef int n
        with nogil:
            n = self.h.referenceCount()
        return n

    def __repr__(self):
        return (f"MotionDetector(params={self.params!r}, motion={self.motion!r}, tracker={self.tracker!r}, "
                f"reference_count={self.reference_count})")


# ---------------------------------------------------------------- the fused detector

def prediction_bound(n, false_alarm_rate):
    """The one-sided Student-t prediction bound of the next value of a sample of
    ``n`` >= 2 values, in standard deviations: ``t(1 - rate; n - 1) * sqrt(1 + 1/n)``
    (docs/decision.md)."""
    cdef int cn = as_int(n, "n")
    cdef double r = as_float(false_alarm_rate, "false_alarm_rate")
    cdef double k
    with nogil:
        k = cppPredictionBound(cn, r)
    return k


class FusedMotionParams(Params):
    """Parameters of the fused detector's decision (node ``fused``; docs/decision.md).

    ``reference_frames`` (>= 3, default 8): the first frames, nobody moving,
    calibrate the per-column noise levels and the null samples of the two
    evidences. ``false_alarm_rate`` (default 0.01): the tail of the Student-t
    prediction bound each evidence must exceed. ``sigma_floor`` /
    ``structure_sigma_floor``: the least spread (log units) of the intensity
    and structure null samples, each in (0, 5] (larger floors can never
    detect: docs/decision.md, "Ranges"). ``noise_floor``: a column's noise level is at
    least this fraction of the median level. ``window``: null values kept.
    ``adapt_rate``, ``holdoff``: how the levels follow frames judged still.
    ``confirm``, ``confirm_radius``: a detection needs the previous frame's
    intensity evidence near its ROI. ``smoothing``, ``roi_width``, ``peaks``,
    ``peak_separation``: as in :class:`MotionParams`. ``blur_sigma``,
    ``log_offset``: the illumination normalisation ``log(median5(plain) +
    log_offset)`` minus its Gaussian blur.
    """
    _type = "FusedMotionParams"


cdef class FusedMotionDetector:
    """Motion as a decision (docs/decision.md): the change of the
    illumination-normalised panorama, gated by the change of the dense
    symmetry image, each against its own noise calibrated on the reference
    frames; ``apply`` returns a :class:`MotionResult` whose ``detected`` says
    whether something moved and ``level`` how far above the scene's noise.

        det = dpsym.FusedMotionDetector()
        for pano, plain in frames:              # equalised and unequalised grey panoramas
            r = det.apply(pano, plain)
            if r.detected:
                print(r.roi.bearing, r.level)

    ``params``: a :class:`PipelineParams` (DPS, axes, hysteresis); ``fused``:
    a :class:`FusedMotionParams`. Panoramas are single-channel uint8 of one
    size; ``plain`` (default: ``pano``) is the same geometry without
    equalisation. ``score`` and ``error`` are the noise-normalised intensity
    evidence ``z_I`` the ROIs are the peaks of. State lives in C++; calls
    release the GIL and are serialised per detector.
    """
    cdef FusedHandle h

    def __init__(self, params=None, fused=None):
        if params is None:
            params = PipelineParams()
        if fused is None:
            fused = FusedMotionParams()
        cdef CPipelineParams p = _pipeline_struct(params, "params")
        cdef CFusedMotionParams f = (<CFusedMotionParams*>params_struct(fused, "FusedMotionParams", "fused"))[0]
        with nogil:
            self.h.create(p, f)

    @property
    def params(self):
        """A copy of the pipeline parameters."""
        cdef CPipelineParams c
        with nogil:
            c = self.h.pipelineParams()
        return _pipeline_copy(c)

    @property
    def fused(self):
        """A copy of the decision's parameters (a FusedMotionParams)."""
        cdef CFusedMotionParams c
        with nogil:
            c = self.h.fusedParams()
        return params_copy(&c, "FusedMotionParams")

    @property
    def reference_count(self):
        """Frames of the reference seen so far (up to ``fused.reference_frames``)."""
        cdef int n
        with nogil:
            n = self.h.referenceCount()
        return n

    def apply(self, pano, plain=None):
        """Process one frame; returns a :class:`MotionResult` (``detected``, ``level``)."""
        cdef View vp, vq, vs, vc
        a = image_arg(pano, "panorama", &vp)
        b = image_arg(plain, "plain", &vq) if plain is not None else None
        sig = new_array(vp.cols, np.float64, &vs)
        score = new_array(vp.cols, np.float64, &vc)
        cdef CMotionRoi r
        cdef vector[CMotionRoi] rs
        cdef cbool is_ref = False, det = False
        cdef double level = float("nan")
        cdef CPipelineStats st
        with nogil:
            self.h.apply(vp, vq, vs, vc, r, rs, is_ref, det, level, st)
        if is_ref:
            return MotionResult(True, sig, None, None, None, None, None, st.noise, st.threshold)
        return MotionResult(False, sig, score, score, _roi(r), _rois(rs), [], st.noise, st.threshold, bool(det), level)

    def reset(self):
        """A new reference from the next frames."""
        with nogil:
            self.h.reset()

    def __repr__(self):
        return f"FusedMotionDetector(params={self.params!r}, fused={self.fused!r}, reference_count={self.reference_count})"


# ---------------------------------------------------------------- the intensity detectors

class IntensityMotionParams(Params):
    """Parameters of an intensity detector (node ``intensity_motion``;
    docs/decision.md, "Single-evidence detectors").

    ``kind``: ``"lognorm"`` (frame differencing of the illumination-normalised
    panorama ``log(median5(panorama) + log_offset)`` minus its Gaussian blur
    of ``blur_sigma``), ``"diff"`` (frame differencing of the panorama) or
    ``"mog2"`` (OpenCV's MOG2 foreground, ``history``, ``var_threshold``, no
    shadows; ``count_offset`` is added to every column's foreground count).
    The decision's fields (``reference_frames``, ``false_alarm_rate``,
    ``sigma_floor``, ``noise_floor``, ``window``, ``adapt_rate``,
    ``holdoff``, ``confirm``, ``confirm_radius``, ``smoothing``,
    ``roi_width``, ``peaks``, ``peak_separation``) are those of
    :class:`FusedMotionParams`, with the same defaults.
    """
    _type = "IntensityMotionParams"


cdef class IntensityMotionDetector:
    """Motion as a decision from one intensity evidence (docs/decision.md,
    "Single-evidence detectors"): frame differencing (``lognorm``, ``diff``)
    or MOG2 foreground (``mog2``) per column, against its own noise
    calibrated on the reference frames, with the fused detector's decision;
    ``apply`` returns a :class:`MotionResult` whose ``detected`` says whether
    something moved and ``level`` how far above the scene's noise.

        det = dpsym.IntensityMotionDetector(dpsym.IntensityMotionParams(kind="lognorm"))
        for plain in frames:                    # unequalised grey panoramas
            r = det.apply(plain)
            if r.detected:
                print(r.roi.bearing, r.level)

    ``params``: an :class:`IntensityMotionParams`. Panoramas are
    single-channel uint8 of one size (``lognorm``: without equalisation).
    ``score`` and ``error`` are the noise-normalised evidence ``z`` the ROIs
    are the peaks of; ``signature`` is None. State lives in C++; calls
    release the GIL and are serialised per detector.
    """
    cdef IntensityHandle h

    def __init__(self, params=None):
        if params is None:
            params = IntensityMotionParams()
        cdef CIntensityMotionParams c = (<CIntensityMotionParams*>params_struct(params, "IntensityMotionParams",
                                                                                 "params"))[0]
        with nogil:
            self.h.create(c)

    @property
    def params(self):
        """A copy of the parameters (an IntensityMotionParams)."""
        cdef CIntensityMotionParams c
        with nogil:
            c = self.h.params()
        return params_copy(&c, "IntensityMotionParams")

    @property
    def reference_count(self):
        """Frames of the reference seen so far (up to ``params.reference_frames``)."""
        cdef int n
        with nogil:
            n = self.h.referenceCount()
        return n

    def apply(self, pano):
        """Process one panorama; returns a :class:`MotionResult` (``detected``, ``level``)."""
        cdef View vp, vc
        a = image_arg(pano, "panorama", &vp)
        score = new_array(vp.cols, np.float64, &vc)
        cdef CMotionRoi r
        cdef vector[CMotionRoi] rs
        cdef cbool is_ref = False, det = False
        cdef double level = float("nan")
        with nogil:
            self.h.apply(vp, vc, r, rs, is_ref, det, level)
        if is_ref:
            return MotionResult(True, None, None, None, None, None, None)
        return MotionResult(False, None, score, score, _roi(r), _rois(rs), [], float("nan"), 0.0, bool(det), level)

    def reset(self):
        """A new reference (and a new MOG2 model) from the next frames."""
        with nogil:
            self.h.reset()

    def __repr__(self):
        return f"IntensityMotionDetector(params={self.params!r}, reference_count={self.reference_count})"
