# cython: language_level=3, boundscheck=False, wraparound=False
"""The bearing tracker: targets moving round the robot followed by their
bearing, a Kalman filter per track with a constant angular velocity model on
the circle (docs/tracking.md).
"""

from libcpp cimport bool as cbool
from libcpp.vector cimport vector
cimport numpy as cnp

from typing import NamedTuple

import numpy as np

from ._cv cimport raise_py_error
from ._params cimport params_copy, params_struct
from ._params import Params
from ._convert import as_float

cnp.import_array()

__all__ = ["TrackerParams", "BearingTrack", "BearingTracker", "wrap_bearing"]

cdef extern from "dpsym/tracking.hpp" namespace "dpsym" nogil:
    double cppWrapBearing "dpsym::wrapBearing"(double)

cdef extern from "glue/py_tracking.hpp" namespace "dpsym_py" nogil:
    cdef cppclass TrackerHandle:
        void create(const CTrackerParams&) except +raise_py_error
        vector[CBearingTrack] update(const double*, const double*, long long, double) except +raise_py_error
        vector[CBearingTrack] tracks() except +raise_py_error
        void reset() except +raise_py_error
        CTrackerParams params() except +raise_py_error
        void setParams(const CTrackerParams&) except +raise_py_error


class TrackerParams(Params):
    """Parameters of the bearing tracker (node ``tracker``).

    ``process_noise``: std of the angular acceleration in deg/s^2 (in [0,
    1e6]; default 60). ``measurement_noise``: std of a measured bearing in
    degrees (in [1e-6, 180]; default 5). ``gate``: a measurement can update a track when its
    wrapped innovation is within ``gate`` standard deviations of the
    innovation (> 0, or ``inf``; default 3). ``birth_hits`` m and
    ``birth_window`` n (1 <= m <= n; default 3 and 5): a tentative track is
    confirmed once it has m hits within its first n frames, and deleted when
    it can no longer reach m. ``max_misses`` (>= 1; default 10): a confirmed
    track is deleted at its max_misses-th consecutive frame without a
    measurement. ``initial_velocity_std``: std in deg/s of a new track's
    angular velocity, which starts at 0 (in [0, 1e6]; default 45). ``max_tracks``
    (>= 1; default 16): live tracks at most.
    """
    _type = "TrackerParams"


class BearingTrack(NamedTuple):
    """A track after a frame."""
    id: int              #: 1, 2, ... in order of birth, never reused (until ``reset``)
    bearing: float       #: estimated bearing in degrees, in [-180, 180)
    velocity: float      #: estimated angular velocity in deg/s (positive: increasing bearing)
    bearing_std: float   #: standard deviation of the bearing, degrees
    velocity_std: float  #: standard deviation of the velocity, deg/s
    age: int             #: frames since birth, the birth frame counted (1 at birth)
    hits: int            #: frames with a measurement (1 at birth)
    misses: int          #: consecutive frames without a measurement, up to this one
    confirmed: bool      #: False while tentative
    score: float         #: the score of this frame's measurement; 0.0 when it had none


cdef list track_list(const vector[CBearingTrack]& v):
    return [BearingTrack(v[i].id, v[i].bearing, v[i].velocity, v[i].bearingStd, v[i].velocityStd,
                         v[i].age, v[i].hits, v[i].misses, v[i].confirmed, v[i].score)
            for i in range(v.size())]


def _measurements(measurements):
    """(bearings, scores) as C-contiguous float64 arrays of one length."""
    if measurements is None or isinstance(measurements, (str, bytes)):
        raise TypeError("measurements must be a sequence of bearings or of (bearing, score) pairs, got "
                        f"{type(measurements).__name__}")
    try:
        arr = np.asarray(measurements)
    except ValueError:  # ragged
        raise TypeError("measurements must be a sequence of bearings or of (bearing, score) pairs of one "
                        "form, got a ragged sequence") from None
    if arr.size == 0:
        if arr.ndim == 2 and arr.shape[1] not in (0, 2):
            raise TypeError(f"measurements must have shape (k,) or (k, 2), got shape {arr.shape}")
        arr = np.zeros((0, 2))
    elif arr.dtype == np.bool_ or not (np.issubdtype(arr.dtype, np.integer)
                                       or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"measurements must hold real numbers, got dtype {arr.dtype}")
    if arr.ndim == 1:
        b = np.ascontiguousarray(arr, dtype=np.float64)
        return b, np.zeros_like(b)
    if arr.ndim == 2 and arr.shape[1] == 2:
        arr = arr.astype(np.float64)
        return np.ascontiguousarray(arr[:, 0]), np.ascontiguousarray(arr[:, 1])
    raise TypeError(f"measurements must have shape (k,) or (k, 2) (bearing, score), got shape {arr.shape}")


def wrap_bearing(degrees):
    """A bearing in degrees wrapped to [-180, 180)."""
    return cppWrapBearing(as_float(degrees, "degrees"))


cdef class BearingTracker:
    """Targets followed by their bearing round the robot.

    ``params``: a :class:`TrackerParams` (default ``TrackerParams()``), or the
    TrackerParams fields as keywords. Each track is a Kalman filter over
    [bearing (deg), angular velocity (deg/s)] with a constant angular
    velocity model on the circle: innovations are wrapped to [-180, 180) and
    so is the bearing. ``update(measurements, dt)`` takes one frame, ``dt``
    seconds (in (0, 1e6]) after the previous one: ``measurements`` is a sequence of
    bearings in degrees, or of (bearing, score) pairs, or a float array of
    shape (k,) or (k, 2); it predicts every track, assigns measurements to
    tracks inside the gate (greedily by normalised distance, confirmed
    tracks first), corrects, starts tentative tracks from the rest (larger
    score first) and confirms and deletes; it returns every live track
    (confirmed and tentative) as a list of :class:`BearingTrack`, by id (a
    track whose filter is no longer finite is deleted, never confirmed).
    ``tracks`` is that list again, ``reset()`` deletes every track (ids
    start from 1 again). State lives in C++; calls release the GIL and are
    serialised per tracker. Until ``__init__`` has run every call raises
    RuntimeError.
    """
    cdef TrackerHandle h

    def __init__(self, params=None, **keywords):
        params = TrackerParams._given(params, keywords, "TrackerParams")
        cdef CTrackerParams c = (<CTrackerParams*>params_struct(params, "TrackerParams", "params"))[0]
        with nogil:
            self.h.create(c)

    def update(self, measurements, dt):
        """One frame ``dt`` seconds after the previous one; returns the live tracks."""
        b, s = _measurements(measurements)
        cdef double d = as_float(dt, "dt")
        cdef const double[::1] vb = b
        cdef const double[::1] vs = s
        cdef long long k = vb.shape[0]
        cdef const double* pb = &vb[0] if k > 0 else NULL
        cdef const double* ps = &vs[0] if k > 0 else NULL
        cdef vector[CBearingTrack] out
        with nogil:
            out = self.h.update(pb, ps, k, d)
        return track_list(out)

    @property
    def tracks(self):
        """The live tracks, as the last ``update`` returned them."""
        cdef vector[CBearingTrack] out
        with nogil:
            out = self.h.tracks()
        return track_list(out)

    def reset(self):
        """Delete every track; the next id is 1."""
        with nogil:
            self.h.reset()

    @property
    def params(self):
        """A copy of the parameters; setting them applies from the next update and keeps the tracks."""
        cdef CTrackerParams c
        with nogil:
            c = self.h.params()
        return params_copy(&c, "TrackerParams")

    @params.setter
    def params(self, value):
        cdef CTrackerParams c = (<CTrackerParams*>params_struct(value, "TrackerParams", "params"))[0]
        with nogil:
            self.h.setParams(c)

    def __repr__(self):
        return f"BearingTracker(params={self.params!r}, tracks={len(self.tracks)})"
