# cython: language_level=3, boundscheck=False, wraparound=False
"""Localisation by place descriptors of 360-degree panoramas: a place map
whose matches carry the heading from the circular shift
(docs/localisation.md).
"""

from libcpp cimport bool as cbool
from libcpp.string cimport string
from libcpp.vector cimport vector
cimport numpy as cnp

import os
from typing import NamedTuple, Optional

import numpy as np

from ._cv cimport CV_64F, View, image_arg, map_doubles, new_array, raise_py_error, view_of
from ._params cimport params_copy, params_struct
from ._params import Params
from ._convert import as_float, as_int

cnp.import_array()

__all__ = ["LocalisationParams", "MapFrontEndParams", "MapSettings", "PlacePose", "PlaceMatch", "PlaceMap",
           "place_descriptor", "descriptor_rows", "shift_heading", "SequenceParams", "SequenceMatcher"]

cdef extern from "dpsym/localisation.hpp" namespace "dpsym" nogil:
    cdef cppclass CLocalisationParams "dpsym::LocalisationParams":
        int bands
        void validate() except +raise_py_error

    cdef cppclass CMapSettings "dpsym::MapSettings":
        pass

cdef extern from "dpsym/sequence.hpp" namespace "dpsym" nogil:
    cdef cppclass CSequenceParams "dpsym::SequenceParams":
        pass

cdef extern from "glue/py_localisation.hpp" namespace "dpsym_py" nogil:
    cdef cppclass PyPlaceMatch:
        int index
        string label
        double score, shift, heading
        cbool hasPose
        double x, y, poseHeading
    void cppShiftHeadings "dpsym_py::shiftHeadings"(const double*, long long, int, double*) except +raise_py_error
    void cppPlaceDescriptor "dpsym_py::placeDescriptor"(const View&, const CLocalisationParams&, View&) \
        except +raise_py_error
    void cppPlaceDescriptor2 "dpsym_py::placeDescriptor2"(const View&, const View&, const CLocalisationParams&,
                                                          View&) except +raise_py_error
    void cppPlaceDescriptor3 "dpsym_py::placeDescriptor3"(const View&, const View&, const View&,
                                                          const CLocalisationParams&, View&) except +raise_py_error
    int cppDescriptorRows "dpsym_py::descriptorRows"(const CLocalisationParams&)
    cdef cppclass SequenceHandle:
        void create(int, const CSequenceParams&) except +raise_py_error
        void push(const double*, long long, double*) except +raise_py_error
        void reset() except +raise_py_error
        int places() except +raise_py_error
        int frames() except +raise_py_error
        CSequenceParams params() except +raise_py_error
    cdef cppclass PlaceMapHandle:
        void create(const CLocalisationParams&, cbool, const CMapSettings&) except +raise_py_error
        void load(const string&) except +raise_py_error
        int add(const View&, const string&, cbool, double, double, double) except +raise_py_error
        vector[PyPlaceMatch] locate(const View&, int) except +raise_py_error
        void scores(const View&, View&, View&) except +raise_py_error
        int size() except +raise_py_error
        int width() except +raise_py_error
        string label(int) except +raise_py_error
        cbool pose(int, double*) except +raise_py_error
        void descriptor(int, View&) except +raise_py_error
        CLocalisationParams params() except +raise_py_error
        cbool settings(CMapSettings&) except +raise_py_error
        void setSettings(cbool, const CMapSettings&) except +raise_py_error
        void save(const string&) except +raise_py_error


def shift_heading(shift, width):
    """The heading in degrees of a query relative to a place it matches at
    the circular shift ``shift`` (:attr:`PlaceMatch.shift`: ``query(x) ~
    place((x - shift) mod width)``): ``-shift * 360 / width`` wrapped to
    [-180, 180), the heading :meth:`PlaceMap.locate` reports. ``shift`` is a
    number (returns a float) or an array (returns float64 of its shape);
    ValueError for a width < 1 or a shift that is not finite."""
    return map_doubles(shift, as_int(width, "width"), cppShiftHeadings)


def descriptor_rows(params=None, **keywords):
    """The rows of a descriptor of ``params`` (a :class:`LocalisationParams`,
    or its fields as keywords): ``bands``; 2 x bands for 'multi', 3 x bands
    with ``symmetry_cue`` 'both'."""
    cdef CLocalisationParams c = _params_of(params, keywords)
    return cppDescriptorRows(c)


class LocalisationParams(Params):
    """Parameters of a place map (node ``localisation``).

    ``descriptor``: 'axes' (column sums of the hysteresis image H, the
    paper's signature), 'symmetry' (column sums of the symmetry image S),
    'column_means' (grey-level column means), 'fourier' (the Fourier
    signature: DFT magnitudes of the grey-level column means) or 'multi' (S's
    bands and the grey bands together, :func:`place_descriptor`); default
    'axes'. ``bands`` (>= 1; default 1): the panorama's rows in this many
    horizontal bands, one descriptor row each (two for 'multi', three with 'both').
    ``fourier_coefficients`` K (>= 1, <= W/2+1; default 16): the DFT
    coefficients 0..K-1 per band that 'fourier' compares. ``candidates`` (>=
    0; default 64): the places of largest spectral bound verified by the full
    circular correlation; 0: every place. ``symmetry_weight`` w (in [0, 1];
    default 0.5): 'multi' scores w times the mean band correlation of S plus
    1 - w times that of the grey levels. ``symmetry_cue`` ('symmetry', 'axes'
    or 'both'; default 'symmetry'): 'multi''s symmetry cue, the band sums of
    S, of H, or of both (3 x bands rows). ``axes_share`` a (in [0, 1];
    default 0.5): with 'both', H's share of w (S's 1 - a).
    """
    _type = "LocalisationParams"


class MapFrontEndParams(Params):
    """How a map's recordings became panoramas (node ``front_end`` of a map's
    ``settings``): the front-end choice of :class:`dpsym.frontend.FrontEndSpec`
    (:meth:`~dpsym.frontend.FrontEndSpec.map_front_end`).

    ``kind``: 'panorama' (the frames are panoramas), 'polar' (the rim found
    on the first frame, ``inner`` the inner radius as a fraction of it),
    'annulus' (the ring ``annulus``, a :class:`PolarUnwrap`), 'hyperbolic'
    (the mirror ``hyperbolic``, a :class:`HyperbolicMirror`, its ``centre``
    the image centre of its axis), 'omnidir' (the calibration ``omnidir``, a
    :class:`UnifiedModel`) or 'file' (a front-end file, not stored: given
    again to locate). ``width``, ``height`` (0 for 'polar' and 'annulus': one
    row per pixel of radius), ``min_elevation``, ``max_elevation`` (for
    'hyperbolic' and 'omnidir'): the panorama geometry. The fields of other
    kinds keep their defaults and are not used.
    """
    _type = "MapFrontEndParams"


class MapSettings(Params):
    """What a map's descriptors were made with, besides its
    :class:`LocalisationParams` (node ``settings`` of a map file, map format
    2): ``front_end`` (a :class:`MapFrontEndParams`) and ``pipeline`` (the
    :class:`PipelineParams` of the signature pipeline). ``dpsym map locate``
    uses them (docs/localisation.md, "Maps carry their settings").
    """
    _type = "MapSettings"


class PlacePose(NamedTuple):
    """Where a place was recorded."""
    x: float        #: position, any unit
    y: float        #: position, any unit
    heading: float  #: heading in degrees


class PlaceMatch(NamedTuple):
    """One ranked place of :meth:`PlaceMap.locate`."""
    index: int      #: the place's index (order of ``add``)
    label: str      #: its label
    score: float    #: larger is better: correlation in [-1, 1]; 'fourier': minus the L1 distance / W
    shift: float    #: query(x) ~ place((x - shift) mod W), columns in [-W/2, W/2)
    heading: float  #: the query's heading minus the place's, degrees in [-180, 180): -shift * 360 / W
    pose: Optional[PlacePose]  #: the place's pose, None when it was not given


cdef object _descriptor_arg(d, str name, View* out):
    """A (B, W) descriptor (a 1-D (W,) is one band) as a C-contiguous float64 array."""
    arr = np.asarray(d)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2:
        raise TypeError(f"{name} must be a 2-D (bands, W) array, got shape {arr.shape}")
    if arr.dtype == np.bool_ or not (np.issubdtype(arr.dtype, np.integer)
                                     or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    if arr.size == 0:
        raise ValueError(f"{name} is empty, shape {arr.shape}")
    if max(arr.shape) > np.iinfo(np.int32).max:
        raise ValueError(f"{name} is too large: shape {arr.shape}")
    return view_of(np.ascontiguousarray(arr, dtype=np.float64), CV_64F, out)


cdef CLocalisationParams _params_of(params, keywords):
    params = LocalisationParams._given(params, keywords, "LocalisationParams")
    cdef CLocalisationParams c = (<CLocalisationParams*>params_struct(params, "LocalisationParams", "params"))[0]
    c.validate()
    return c


def place_descriptor(image, params=None, *, grey=None, axes=None, **keywords):
    """The descriptor of a panorama: float64 (bands, W); 'multi': (2 * bands, W), (3 * bands, W) with
    ``symmetry_cue`` 'both'.

    ``image``: 2-D uint8, uint16 or float32 with at least ``bands`` rows: H
    for 'axes', S for 'symmetry', S or H (``symmetry_cue``) for 'multi' (S for 'both'), the grey panorama for
    'column_means' and 'fourier'. Row b holds the column sums ('axes',
    'symmetry') or column means of the image's rows ``b*R//B`` to
    ``(b+1)*R//B - 1``. 'multi' also takes ``grey``, the grey panorama of the
    same size: rows 0 .. B-1 are the image's bands, rows B .. 2B-1 the grey bands,
    each less its mean and scaled to the norm ``sqrt(w / B)`` or ``sqrt((1 -
    w) / B)`` (w: ``symmetry_weight``; docs/localisation.md, "The multi-cue
    descriptor"). With ``symmetry_cue`` 'both' it takes ``axes`` (H) too:
    rows 0 .. B-1 the bands of H at ``sqrt(w a / B)``, B .. 2B-1 those of S
    (``image``) at ``sqrt(w (1 - a) / B)`` (a: ``axes_share``), 2B .. 3B-1
    the grey bands. The other descriptors take no ``grey`` and only 'both' an
    ``axes``. ``params``: a :class:`LocalisationParams`, or its fields as
    keywords.
    """
    cdef CLocalisationParams c = _params_of(params, keywords)
    cdef View src, src2, src3, dst
    cdef int rows = cppDescriptorRows(c)
    arr = image_arg(image, "image", &src)
    both = rows == 3 * c.bands  # 'multi' with symmetry_cue 'both'
    if both and (axes is None or grey is None):
        raise TypeError("place_descriptor: 'multi' with symmetry_cue 'both' takes image (S), axes (H) and grey")
    if axes is not None:
        if not both:
            raise TypeError("place_descriptor: axes (H) is for 'multi' with symmetry_cue 'both' only")
        arr2 = image_arg(grey, "grey", &src2)
        arr3 = image_arg(axes, "axes", &src3)
        out = new_array((rows, src.cols), np.float64, &dst)
        with nogil:
            cppPlaceDescriptor3(src3, src, src2, c, dst)
        return out
    if grey is None:
        out = new_array((rows, src.cols), np.float64, &dst)
        with nogil:
            cppPlaceDescriptor(src, c, dst)
        return out
    arr2 = image_arg(grey, "grey", &src2)
    out = new_array((rows, src.cols), np.float64, &dst)
    with nogil:
        cppPlaceDescriptor2(src, src2, c, dst)
    return out


cdef class PlaceMap:
    """Places, each a descriptor with a label and an optional pose, located by
    a query descriptor with the heading offset (docs/localisation.md).

    ``params``: a :class:`LocalisationParams` (default
    ``LocalisationParams()``), or its fields as keywords; ``settings``: the
    :class:`MapSettings` the descriptors are made with (saved with the map;
    the property ``settings``, None when the map has none, as a map file of
    format 1). ``add(descriptor,
    label, pose=None)`` appends a place (``descriptor`` float (bands, W),
    (2 * bands, W) for 'multi';
    ``pose`` (x, y, heading) or None) and returns its index;
    ``locate(descriptor, k=1)`` the k best :class:`PlaceMatch`, best first;
    ``scores(descriptor)`` every place's (score, shift) without the coarse
    ranking. ``save(path)`` / ``PlaceMap.load(path)`` use the FileStorage map
    file that C++ reads and writes. Calls release the GIL and are serialised
    per map.
    """
    cdef PlaceMapHandle h

    def __init__(self, params=None, settings=None, **keywords):
        cdef CLocalisationParams c = _params_of(params, keywords)
        cdef CMapSettings s
        cdef cbool has = settings is not None
        if has:
            s = (<CMapSettings*>params_struct(settings, "MapSettings", "settings"))[0]
        with nogil:
            self.h.create(c, has, s)

    @property
    def settings(self):
        """A copy of the :class:`MapSettings` (front end and pipeline) the map
        was built with, or None; settable (validated), None removes them."""
        cdef CMapSettings s
        if self.h.settings(s):
            return params_copy(&s, "MapSettings")
        return None

    @settings.setter
    def settings(self, value):
        cdef CMapSettings s
        cdef cbool has = value is not None
        if has:
            s = (<CMapSettings*>params_struct(value, "MapSettings", "settings"))[0]
        self.h.setSettings(has, s)

    @staticmethod
    def load(path):
        """The map saved in ``path`` (by ``save`` or by C++ ``PlaceMap::save``)."""
        cdef PlaceMap m = PlaceMap.__new__(PlaceMap)
        cdef string p = os.fsencode(path)
        with nogil:
            m.h.load(p)
        return m

    def save(self, path):
        """Write the map (parameters, labels, poses, descriptors) to ``path`` (.yml, .xml, .json)."""
        cdef string p = os.fsencode(path)
        with nogil:
            self.h.save(p)

    def add(self, descriptor, label, pose=None):
        """Add a place; returns its index."""
        if not isinstance(label, str):
            raise TypeError(f"label must be a str, got {type(label).__name__}")
        cdef double x = 0, y = 0, hd = 0
        cdef cbool has = pose is not None
        if has:
            if isinstance(pose, (str, bytes)) or len(pose) != 3:
                raise TypeError(f"pose must be None or (x, y, heading), got {pose!r}")
            x, y, hd = as_float(pose[0], "pose x"), as_float(pose[1], "pose y"), as_float(pose[2], "pose heading")
        cdef View v
        arr = _descriptor_arg(descriptor, "descriptor", &v)
        try:
            lab_bytes = label.encode()
        except UnicodeEncodeError as e:  # a lone surrogate: bytes that were not UTF-8 (os.fsdecode, surrogateescape)
            raise ValueError(f"label {label!r} is not valid UTF-8 (at character {e.start}): a label is text") from None
        cdef string lab = lab_bytes
        cdef int i
        with nogil:
            i = self.h.add(v, lab, has, x, y, hd)
        return i

    def locate(self, descriptor, k=1):
        """The ``k`` best places for ``descriptor``, a list of :class:`PlaceMatch`, best first."""
        cdef int kk = as_int(k, "k")
        cdef View v
        arr = _descriptor_arg(descriptor, "descriptor", &v)
        cdef vector[PyPlaceMatch] out
        with nogil:
            out = self.h.locate(v, kk)
        return [PlaceMatch(m.index, m.label.decode(), m.score, m.shift, m.heading,
                           PlacePose(m.x, m.y, m.poseHeading) if m.hasPose else None) for m in out]

    def scores(self, descriptor):
        """Every place's (score, shift) for ``descriptor``: two float64 arrays of length ``len(self)``."""
        cdef View v, vs, vh
        arr = _descriptor_arg(descriptor, "descriptor", &v)
        n = len(self)
        s = new_array(n, np.float64, &vs)
        h = new_array(n, np.float64, &vh)
        with nogil:
            self.h.scores(v, vs, vh)
        return s, h

    def __len__(self):
        return self.h.size()

    @property
    def width(self):
        """W, the descriptors' width; 0 while the map is empty."""
        return self.h.width()

    @property
    def params(self):
        """A copy of the parameters."""
        cdef CLocalisationParams c = self.h.params()
        return params_copy(&c, "LocalisationParams")

    def label(self, index):
        """The label of place ``index``."""
        return self.h.label(as_int(index, "index")).decode()

    @property
    def labels(self):
        """Every place's label, in order."""
        return [self.h.label(i).decode() for i in range(self.h.size())]

    def pose(self, index):
        """The pose of place ``index`` (a :class:`PlacePose`), or None."""
        cdef double xyh[3]
        if self.h.pose(as_int(index, "index"), xyh):
            return PlacePose(xyh[0], xyh[1], xyh[2])
        return None

    def descriptor(self, index):
        """A copy of place ``index``'s descriptor, float64 (bands, W); (2 * bands, W) for 'multi'."""
        cdef int i = as_int(index, "index")
        self.h.label(i)  # the index check
        cdef View v
        out = new_array((cppDescriptorRows(self.h.params()), self.h.width()), np.float64, &v)
        self.h.descriptor(i, v)
        return out

    def __repr__(self):
        p = self.params
        return f"PlaceMap(descriptor={p.descriptor!r}, bands={p.bands}, places={len(self)}, width={self.width})"


class SequenceParams(Params):
    """Parameters of sequence matching (node ``sequence``; docs/localisation.md,
    "Sequence matching").

    ``method``: 'seqslam' (the best straight line through the last
    ``length`` frames' normalised scores over ``speeds`` speeds evenly spaced
    in [``min_speed``, ``max_speed``] places per frame) or 'viterbi' (the best
    path of a hidden Markov model over the places: ``-back`` to ``max_jump``
    places a frame, equally likely, or a jump anywhere with probability
    ``teleport``; a place's log-likelihood is its normalised score /
    ``temperature``). Defaults: 'seqslam', length 10 (in [1, 10000]),
    min_speed 0.5, max_speed 2 (finite, min_speed <= max_speed, both within
    +-places), speeds 7 (in [1, 1000]), max_jump 2, back 0 (each in [0,
    1000], together <= 1000), temperature 0.5 (> 0), teleport 0.001 (in (0,
    1)).
    """
    _type = "SequenceParams"


cdef class SequenceMatcher:
    """Online sequence matching over a map of ``places`` places in route order
    (the contract: :mod:`dpsym.sequence`).

    ``params``: a :class:`SequenceParams`, or its fields as keywords
    (``SequenceMatcher(len(m), method="viterbi")``). ``push(scores)`` takes
    one frame's score of every place (:meth:`PlaceMap.scores`; ``places``
    finite numbers, larger is better) and returns every place's sequence value
    for the newest frame (float64, larger is better); its arg-max is the
    frame's place. A refused frame (TypeError: a wrong count; ValueError: a
    value that is not finite) leaves the matcher as it was. ``reset()`` forgets the frames;
    ``frames`` counts those pushed since. State lives in C++ (the same
    ``dpsym::SequenceMatcher`` a C++ program uses); calls release the GIL and
    are serialised per matcher. Until ``__init__`` has run every call raises
    RuntimeError.
    """
    cdef SequenceHandle h

    def __init__(self, places, params=None, **keywords):
        params = SequenceParams._given(params, keywords, "SequenceParams")
        cdef int n = as_int(places, "places")
        cdef CSequenceParams c = (<CSequenceParams*>params_struct(params, "SequenceParams", "params"))[0]
        with nogil:
            self.h.create(n, c)

    def push(self, scores):
        """The sequence value of every place for the newest frame, whose per-place ``scores`` are given."""
        s = np.ascontiguousarray(np.asarray(scores, dtype=np.float64).reshape(-1))
        cdef int n = self.places
        out = np.empty(n, np.float64)
        cdef long long k = s.shape[0]
        cdef const double* ps = <const double*>cnp.PyArray_DATA(s)
        cdef double* po = <double*>cnp.PyArray_DATA(out)
        with nogil:
            self.h.push(ps, k, po)
        return out

    def reset(self):
        """Forget every frame."""
        with nogil:
            self.h.reset()

    @property
    def places(self):
        """The map's places."""
        cdef int n
        with nogil:
            n = self.h.places()
        return n

    @property
    def frames(self):
        """Frames pushed since ``__init__`` or ``reset``."""
        cdef int n
        with nogil:
            n = self.h.frames()
        return n

    @property
    def params(self):
        """A copy of the parameters."""
        cdef CSequenceParams c
        with nogil:
            c = self.h.params()
        return params_copy(&c, "SequenceParams")

    def __repr__(self):
        return f"SequenceMatcher({self.places}, params={self.params!r})"
