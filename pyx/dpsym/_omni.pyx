# cython: language_level=3, boundscheck=False, wraparound=False
"""Omnidirectional front end: mirror models, the panorama remap, pre-processing
(spec section 6; geometry conventions in docs/omnidirectional.md)."""

from libcpp cimport bool as cbool
from libcpp.string cimport string
cimport numpy as cnp

import math
import os

import numpy as np

from ._cv cimport View, image_arg, new_array, raise_py_error, to_name
from ._params cimport params_copy, params_struct
from ._params import Params
from ._convert import as_float, as_int, too_large

cnp.import_array()

__all__ = ["HyperbolicMirror", "UnifiedModel", "PolarUnwrap", "MirrorRegion", "PanoramaParams",
           "PanoramaRemapper", "PreprocessParams", "OmniFrontEnd", "preprocess", "extract_mirror_region",
           "equalize_hist_masked", "estimate_mirror_region"]

cdef extern from "opencv2/core.hpp" namespace "cv" nogil:
    cdef cppclass Point2d:
        Point2d()
        Point2d(double, double)
        double x, y

cdef extern from "dpsym/omni_frontend.hpp" namespace "dpsym" nogil:
    cdef cppclass CMirrorRegion "dpsym::MirrorRegion":
        CMirrorRegion()
        Point2d centre
        double innerRadius, outerRadius
        void validate() except +raise_py_error
        cbool contains(const Point2d&)

    cdef cppclass CHyperbolicMirror "dpsym::HyperbolicMirror":
        CHyperbolicMirror()
        double a, b, f
        Point2d centre
        double c()
        double xi()
        double gamma()
        void validate() except +raise_py_error

    cdef cppclass CUnifiedModel "dpsym::UnifiedModel":
        CUnifiedModel()
        double xi
        void validate() except +raise_py_error
        double visibleSinLimit()

    cdef cppclass CPolarUnwrap "dpsym::PolarUnwrap":
        CPolarUnwrap()
        Point2d centre
        double innerRadius, outerRadius
        void validate() except +raise_py_error

    cdef enum CMirrorModelType "dpsym::MirrorModelType":
        Hyperbolic "dpsym::MirrorModelType::Hyperbolic"
        Unified "dpsym::MirrorModelType::Unified"
        Polar "dpsym::MirrorModelType::Polar"

    cdef cppclass CMirrorModel "dpsym::MirrorModel":
        CMirrorModel()
        CMirrorModelType type
        CMirrorModel(const CHyperbolicMirror&)
        CMirrorModel(const CUnifiedModel&)
        CMirrorModel(const CPolarUnwrap&)
        CHyperbolicMirror hyperbolic
        CUnifiedModel unified
        CPolarUnwrap polar
        void validate() except +raise_py_error

    CUnifiedModel toUnified(const CHyperbolicMirror&) except +raise_py_error
    float kOutsideMap

    cdef cppclass CPanoramaParams "dpsym::PanoramaParams":
        CPanoramaParams()
        int width, height
        double minElevation, maxElevation, azimuthOffset, fill
        cbool flip
        void validate(cbool) except +raise_py_error
        double bearing(double)
        double elevation(double)

    cdef cppclass CPreprocessParams "dpsym::PreprocessParams":
        CPreprocessParams()
        cbool grayscale, extractRegion, median, equalize
        int medianKsize
        void validate() except +raise_py_error

    cdef cppclass COmniFrontEndParams "dpsym::OmniFrontEndParams":
        COmniFrontEndParams()
        CMirrorModel model
        CPreprocessParams preprocess
        CPanoramaParams panorama
        void validate() except +raise_py_error

cdef extern from "glue/py_omni.hpp" namespace "dpsym_py" nogil:
    void projectPoints(const CHyperbolicMirror&, const double*, double*, size_t) except +raise_py_error
    void projectPoints(const CUnifiedModel&, const double*, double*, size_t) except +raise_py_error
    void unifiedUnproject(const CUnifiedModel&, const double*, double*, size_t) except +raise_py_error
    void regionMask(const CMirrorRegion&, View&) except +raise_py_error

    cdef cppclass CRemapper "dpsym_py::Remapper":
        CRemapper()
        void create(const CMirrorModel&, int, int, const CPanoramaParams&, cbool,
                    const CMirrorRegion&) except +raise_py_error
        void remap(const View&, View&) except +raise_py_error
        void maps(View&, View&) except +raise_py_error
        void fixedMaps(View&, View&) except +raise_py_error
        void validMask(View&) except +raise_py_error
        void toImage(const double*, double*, size_t) except +raise_py_error
        void toPanorama(const double*, double*, size_t) except +raise_py_error
        CMirrorRegion footprint() except +raise_py_error
        CMirrorModel model() except +raise_py_error
        CPanoramaParams params() except +raise_py_error
        int imageWidth() except +raise_py_error
        int imageHeight() except +raise_py_error
        cbool hasRegion() except +raise_py_error
        CMirrorRegion region() except +raise_py_error

    void cppPreprocess "dpsym_py::preprocess"(const View&, const CPreprocessParams&,
                                              const CMirrorRegion&, View&) except +raise_py_error
    void extractRegion(const View&, const CMirrorRegion&, double, View&) except +raise_py_error
    void equalizeMasked(const View&, const View&, View&) except +raise_py_error
    CMirrorRegion estimateRegion(const View&, double, double) except +raise_py_error

    cdef cppclass CFrontEnd "dpsym_py::FrontEnd":
        CFrontEnd()
        void create(const COmniFrontEndParams&) except +raise_py_error
        int outputChannels(int) except +raise_py_error
        void apply(const View&, View&) except +raise_py_error
        void applyWithPlain(const View&, View&, View&) except +raise_py_error
        void preprocess(const View&, View&) except +raise_py_error
        COmniFrontEndParams params() except +raise_py_error
        CMirrorRegion region() except +raise_py_error
        CRemapper remapper() except +raise_py_error

    void setRegion(COmniFrontEndParams&, cbool, const CMirrorRegion&)
    cbool hasRegion(const COmniFrontEndParams&)
    CMirrorRegion getRegion(const COmniFrontEndParams&)
    void setImageSize(COmniFrontEndParams&, int, int)
    int imageWidth(const COmniFrontEndParams&)
    int imageHeight(const COmniFrontEndParams&)
    void saveFrontEnd(const string&, const COmniFrontEndParams&) except +raise_py_error
    void loadFrontEnd(const string&, COmniFrontEndParams&) except +raise_py_error


# ---------------------------------------------------------------- helpers

cdef tuple _pair(value, name):
    try:
        x, y = value
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be two numbers (x, y), got {value!r}") from None
    try:
        return float(x), float(y)
    except OverflowError:  # an integer too large for a double
        raise too_large(x if abs(x) > abs(y) else y, name, "two numbers (x, y)") from None
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be two numbers (x, y), got {value!r}") from None


cdef tuple _image_size(value):
    try:
        w, h = value
    except (TypeError, ValueError):
        raise TypeError(f"image_size must be (width, height), got {value!r}") from None
    return as_int(w, "image_size width"), as_int(h, "image_size height")


# n points in, n points out: dim and out_dim doubles each.
cdef struct Points:
    const double* src
    double* dst
    size_t n


cdef tuple _points(points, int dim, int out_dim, str name, Points* p):
    """A float64 C-contiguous copy of `points` (..., dim) and a new (..., out_dim)
    float64 output, in *p; returns (copy, output)."""
    arr = np.array(points, dtype=np.float64, order="C", copy=True)
    if arr.ndim == 0 or arr.shape[arr.ndim - 1] != dim:
        raise TypeError(f"{name} must have shape (..., {dim}), got {arr.shape}")
    out = np.empty(arr.shape[:arr.ndim - 1] + (out_dim,), np.float64)
    p.src = <const double*>cnp.PyArray_DATA(arr)
    p.dst = <double*>cnp.PyArray_DATA(out)
    p.n = arr.size // dim
    return arr, out


cdef CMirrorRegion* _region(obj, what="region") except NULL:
    return <CMirrorRegion*>params_struct(obj, "MirrorRegion", what)


cdef CHyperbolicMirror* _hyperbolic(obj) except NULL:
    return <CHyperbolicMirror*>params_struct(obj, "HyperbolicMirror", "model")


cdef CUnifiedModel* _unified(obj) except NULL:
    return <CUnifiedModel*>params_struct(obj, "UnifiedModel", "model")


cdef CPanoramaParams* _panorama_params(obj, what="params") except NULL:
    return <CPanoramaParams*>params_struct(obj, "PanoramaParams", what)


cdef CPreprocessParams* _preprocess_params(obj, what="params") except NULL:
    return <CPreprocessParams*>params_struct(obj, "PreprocessParams", what)


ctypedef fused CModel:
    CHyperbolicMirror
    CUnifiedModel


cdef object _project(CModel m, points, str name):
    """Image points (..., 2) of 3-D points (..., 3) under the model `m` (a copy)."""
    cdef Points p
    arr, out = _points(points, 3, 2, name, &p)
    with nogil:
        projectPoints(m, p.src, p.dst, p.n)
    return out


# ---------------------------------------------------------------- region

class MirrorRegion(Params):
    """The mirror region of a raw image: the annulus
    ``inner_radius <= |p - centre| <= outer_radius`` (pixels; pixel (x, y) has
    its centre at (x, y)). ``inner_radius`` hides the camera's own reflection.
    """
    _type = "MirrorRegion"

    def __init__(self, centre=None, inner_radius=0.0, outer_radius=None):
        if centre is None or outer_radius is None:
            raise TypeError("MirrorRegion needs centre and outer_radius")
        Params.__init__(self, centre=centre, inner_radius=inner_radius, outer_radius=outer_radius)

    def mask(self, shape):
        """uint8 mask of shape (height, width): 255 on the annulus. ``shape``:
        (height, width, ...) of an image, both positive (ValueError otherwise)."""
        try:
            h, w = shape[:2]
        except (TypeError, ValueError):
            raise TypeError(f"shape must be (height, width), got {shape!r}") from None
        cdef int rows = as_int(h, "shape height"), cols = as_int(w, "shape width")
        if rows <= 0 or cols <= 0:
            raise ValueError(f"shape must have a positive height and width, got {shape!r}")
        cdef View dst
        out = new_array((rows, cols), np.uint8, &dst)
        cdef CMirrorRegion r = _region(self)[0]
        with nogil:
            regionMask(r, dst)
        return out

    def __contains__(self, point):
        x, y = _pair(point, "point")
        return bool(_region(self).contains(Point2d(x, y)))


# ---------------------------------------------------------------- models

class HyperbolicMirror(Params):
    """Hyperboloidal mirror (X^2 + Y^2)/a^2 - Z^2/b^2 = -1, camera in the second
    focus (spec section 6). ``a``, ``b`` in mm, ``f`` the camera's focal length
    in pixels, ``centre`` = (u0, v0) the image centre of the mirror disc.

    ``xi``, ``gamma``: the equivalent unified model, xi = 2bc/(b^2+c^2),
    gamma = f a^2/(b^2+c^2), c = sqrt(a^2+b^2); ``to_unified()`` returns it.
    """
    _type = "HyperbolicMirror"

    def __init__(self, a=30.0, b=40.0, f=600.0, centre=(320.0, 240.0)):
        Params.__init__(self, a=a, b=b, f=f, centre=centre)

    @property
    def c(self):
        """c = sqrt(a^2 + b^2): the foci are at (0, 0, +-c)."""
        return _hyperbolic(self).c()

    @property
    def xi(self):
        return _hyperbolic(self).xi()

    @property
    def gamma(self):
        return _hyperbolic(self).gamma()

    def to_unified(self):
        """The same mirror as a :class:`UnifiedModel` (K = [gamma 0 u0; 0 gamma v0; 0 0 1], D = 0)."""
        cdef CUnifiedModel u = toUnified(_hyperbolic(self)[0])
        return params_copy(&u, "UnifiedModel")

    def project(self, world_points):
        """Image points (..., 2) of world points (..., 3) in mm, the spec's formula.

        The mirror frame: origin midway between the foci, Z along the mirror
        axis towards the mirror, X and Y along the image x and y axes. NaN
        where the point is not visible (sin(elevation) >= xi).
        """
        return _project(_hyperbolic(self)[0], world_points, "world_points")


class UnifiedModel(Params):
    """The unified central catadioptric model exactly as OpenCV's ``cv::omnidir``:
    ``K`` (3x3, [fx s cx; 0 fy cy; 0 0 1]), ``D`` = (k1, k2, p1, p2), ``xi``.
    A calibration from ``cv2.omnidir.calibrate`` is used as it is;
    ``UnifiedModel.load(path)`` reads the file of OpenCV's omni_calibration
    sample (camera_matrix, distortion_coefficients, xi).

    Directions are in cv::omnidir's frame: x, y along the image axes, z the
    optical axis; azimuth theta from +x towards +y, elevation phi above the
    horizon: (cos phi cos theta, cos phi sin theta, -sin phi).
    """
    _type = "UnifiedModel"

    def __init__(self, K=None, D=(0.0, 0.0, 0.0, 0.0), xi=1.0):
        if K is None:
            raise TypeError("UnifiedModel needs K")
        if np.size(xi) != 1:
            raise TypeError(f"xi must be one number, got {xi!r}")
        if isinstance(xi, np.ndarray):  # cv2.omnidir.calibrate returns a 1x1 array
            xi = float(xi.reshape(-1)[0])
        Params.__init__(self, K=K, D=D, xi=xi)

    @property
    def centre(self):
        k = self.K
        return (float(k[0, 2]), float(k[1, 2]))

    @property
    def max_elevation(self):
        """Highest visible elevation in degrees: asin(min(xi, 1/xi))."""
        return math.degrees(math.asin(_unified(self).visibleSinLimit()))

    def project(self, directions):
        """Image points (..., 2) of directions (..., 3); NaN where not visible."""
        return _project(_unified(self)[0], directions, "directions")

    def unproject(self, points):
        """Unit directions (..., 3) of image points (..., 2); NaN where none."""
        cdef Points p
        arr, out = _points(points, 2, 3, "points", &p)
        cdef CUnifiedModel u = _unified(self)[0]
        with nogil:
            unifiedUnproject(u, p.src, p.dst, p.n)
        return out


class PolarUnwrap(Params):
    """Model-free unwrap for a camera without calibration: the annulus
    ``inner_radius <= |p - centre| <= outer_radius``; panorama rows go linearly
    in radius from ``outer_radius`` (top edge of row 0) to ``inner_radius``
    (bottom edge of the last row). Elevation parameters are not used.
    """
    _type = "PolarUnwrap"

    def __init__(self, centre=None, inner_radius=None, outer_radius=None):
        if centre is None or inner_radius is None or outer_radius is None:
            raise TypeError("PolarUnwrap needs centre, inner_radius and outer_radius")
        Params.__init__(self, centre=centre, inner_radius=inner_radius, outer_radius=outer_radius)

    @classmethod
    def from_region(cls, region):
        _region(region)
        return cls(region.centre, region.inner_radius, region.outer_radius)


cdef CMirrorModel _to_model(model) except *:
    if isinstance(model, HyperbolicMirror):
        return CMirrorModel(_hyperbolic(model)[0])
    if isinstance(model, UnifiedModel):
        return CMirrorModel(_unified(model)[0])
    if isinstance(model, PolarUnwrap):
        return CMirrorModel((<CPolarUnwrap*>params_struct(model, "PolarUnwrap", "model"))[0])
    raise TypeError("model must be a dpsym.HyperbolicMirror, dpsym.UnifiedModel or dpsym.PolarUnwrap, "
                    f"got {type(model).__name__}")


cdef object _wrap_model(const CMirrorModel& m):
    if m.type == Hyperbolic:
        return params_copy(&m.hyperbolic, "HyperbolicMirror")
    if m.type == Unified:
        return params_copy(&m.unified, "UnifiedModel")
    return params_copy(&m.polar, "PolarUnwrap")


cdef object _wrap_region(const CMirrorRegion& r):
    return params_copy(&r, "MirrorRegion")


cdef CMirrorRegion _to_region(region) except *:
    if not isinstance(region, MirrorRegion):
        raise TypeError(f"region must be a dpsym.MirrorRegion or None, got {type(region).__name__}")
    return _region(region)[0]


# ---------------------------------------------------------------- parameters

class PanoramaParams(Params):
    """Output geometry of the panorama, the same fields as C++ ``dpsym::PanoramaParams``.

    ``width``: columns = 360 degrees of azimuth; column u looks along the bearing
    ``(u + 0.5) * 360 / width - 180`` degrees, the seam at +-180. ``height``: rows,
    row 0 the highest elevation. ``min_elevation``, ``max_elevation``: degrees,
    the bottom edge of the last row and the top edge of row 0 (unused by a
    :class:`PolarUnwrap`). ``rows``: ``"equiangular"`` (equal steps of elevation)
    or ``"cylindrical"`` (equal steps of tan(elevation), as cv::omnidir's
    RECTIFY_CYLINDRICAL). ``azimuth_offset``: degrees, the image azimuth (from
    the image +x axis towards +y) at bearing 0. ``flip``: True (default) to read
    the world left to right (bearing = offset - image azimuth), False for the
    raw image's order. ``fill``: value of pixels that see no mirror.
    ``interpolation``: ``"nearest"``, ``"linear"`` or ``"cubic"``.
    """
    _type = "PanoramaParams"

    def bearings(self):
        """Bearing (degrees) of every column, (width,) float64."""
        return (np.arange(self.width) + 0.5) * 360.0 / self.width - 180.0

    def elevations(self):
        """Elevation (degrees) of every row, (height,) float64."""
        cdef CPanoramaParams* p = _panorama_params(self)
        return np.array([p.elevation(v) for v in range(p.height)])


class PreprocessParams(Params):
    """Pre-processing of raw frames, the paper's steps in its order, each
    switchable: ``grayscale`` (BGR -> grey first), ``extract_region`` (0 outside
    the mirror region), ``median`` with aperture ``median_ksize`` (odd, 3..255),
    ``equalize`` (histogram equalisation computed over the mirror region only):
    ``equalization="global"`` (the paper, one histogram) or ``"clahe"``
    (cv2.createCLAHE with ``clahe_clip`` in (0, 256], 256: no clipping, and a ``clahe_tiles`` x
    ``clahe_tiles`` grid on the region's bounding box, the outside set to the
    region's mean first; see docs/omnidirectional.md).
    """
    _type = "PreprocessParams"


cdef object _wrap_panorama_params(const CPanoramaParams& c):
    return params_copy(&c, "PanoramaParams")


cdef object _wrap_preprocess_params(const CPreprocessParams& c):
    return params_copy(&c, "PreprocessParams")


# ---------------------------------------------------------------- remapper

cdef class PanoramaRemapper:
    """The 360-degree panorama of raw catadioptric frames of ``image_size``
    (width, height), for a :class:`HyperbolicMirror`, :class:`UnifiedModel` or
    :class:`PolarUnwrap`. The remap tables are built once; ``remap(frame)``
    runs ``cv::remap`` on their fixed-point form with the GIL released.

    The geometry is a :class:`PanoramaParams` or its keywords (not both):
    ``PanoramaRemapper(model, (640, 480), width=720, height=120, ...)``.
    ``region``: a :class:`MirrorRegion`; panorama pixels whose image point is
    outside it, off the image or not visible get ``fill``.

    ``maps()`` returns the float32 tables, so
    ``cv2.remap(frame, *r.maps(), cv2.INTER_LINEAR, borderValue=fill)`` gives
    the same panorama; ``to_image`` / ``to_panorama`` convert points.
    """
    cdef CRemapper r

    def __init__(self, model, image_size, params=None, *, region=None, **geometry):
        params = PanoramaParams._given(params, geometry, "geometry")
        cdef CMirrorModel m = _to_model(model)
        w, h = _image_size(image_size)
        cdef CMirrorRegion reg
        cdef cbool has = region is not None
        if has:
            reg = _to_region(region)
        cdef CPanoramaParams pp = _panorama_params(params)[0]
        cdef int cw = w, ch = h
        with nogil:  # builds the tables
            self.r.create(m, cw, ch, pp, has, reg)

    @property
    def model(self):
        return _wrap_model(self.r.model())

    @property
    def params(self):
        return _wrap_panorama_params(self.r.params())

    @property
    def image_size(self):
        """(width, height) of the raw frames."""
        return (self.r.imageWidth(), self.r.imageHeight())

    @property
    def region(self):
        return _wrap_region(self.r.region()) if self.r.hasRegion() else None

    @property
    def footprint(self):
        """The smallest annulus around the model centre holding every used image point."""
        return _wrap_region(self.r.footprint())

    @property
    def shape(self):
        """(height, width) of the panorama."""
        cdef CPanoramaParams p = self.r.params()
        return (p.height, p.width)

    def remap(self, frame):
        """The panorama of ``frame`` ((H, W) or (H, W, 3); uint8, uint16 or float32), its dtype."""
        cdef View src, dst
        arr = image_arg(frame, "frame", &src)
        out = new_array(self.shape + arr.shape[2:], arr.dtype, &dst)
        with nogil:
            self.r.remap(src, dst)
        return out

    def __call__(self, frame):
        """The same as ``remap(frame)``."""
        return self.remap(frame)

    def maps(self):
        """(map_x, map_y): float32 (height, width), the image point of every
        panorama pixel centre; -1 (``OUTSIDE_MAP``) where it sees no mirror."""
        cdef View vx, vy
        hw = self.shape
        mx, my = new_array(hw, np.float32, &vx), new_array(hw, np.float32, &vy)
        with nogil:
            self.r.maps(vx, vy)
        return mx, my

    def fixed_maps(self):
        """(map1, map2): OpenCV's fixed-point tables, int16 (height, width, 2) and
        uint16 (height, width) (None for nearest), as cv2.convertMaps gives them."""
        cdef View v1, v2
        hw = self.shape
        m1, m2 = new_array(hw + (2,), np.int16, &v1), new_array(hw, np.uint16, &v2)
        with nogil:
            self.r.fixedMaps(v1, v2)
        return m1, (None if self.params.interpolation == "nearest" else m2)

    def valid_mask(self):
        """uint8 (height, width): 255 where the panorama pixel sees the mirror."""
        cdef View dst
        out = new_array(self.shape, np.uint8, &dst)
        with nogil:
            self.r.validMask(dst)
        return out

    def to_image(self, points):
        """Image points (..., 2) of panorama points (..., 2) (x = column, y = row,
        pixel centres at integers); NaN where the direction is not visible."""
        cdef Points p
        arr, out = _points(points, 2, 2, "points", &p)
        with nogil:
            self.r.toImage(p.src, p.dst, p.n)
        return out

    def to_panorama(self, points):
        """Panorama points (..., 2) of image points (..., 2); x wrapped into
        [-0.5, width - 0.5), y outside [-0.5, height - 0.5) when outside the
        elevation range; NaN where the point is the image of no direction."""
        cdef Points p
        arr, out = _points(points, 2, 2, "points", &p)
        with nogil:
            self.r.toPanorama(p.src, p.dst, p.n)
        return out

    def __repr__(self):
        return (f"PanoramaRemapper({self.model!r}, image_size={self.image_size!r}, "
                f"params={self.params!r}, region={self.region!r})")


cdef PanoramaRemapper _wrap_remapper(const CRemapper& r):
    cdef PanoramaRemapper out = PanoramaRemapper.__new__(PanoramaRemapper)
    out.r = r
    return out


# ---------------------------------------------------------------- pre-processing

def preprocess(frame, region, params=None, **steps):
    """The paper's pre-processing of a raw frame (uint8, (H, W) or (H, W, 3) BGR):
    (grey,) mirror region extraction, median filter, histogram equalisation
    over the region. ``params``: a :class:`PreprocessParams`, or its keywords.
    ``region``: a :class:`MirrorRegion` (used by extraction and equalisation;
    may be None when both are off)."""
    params = PreprocessParams._given(params, steps, "step")
    cdef CPreprocessParams p = _preprocess_params(params)[0]
    cdef CMirrorRegion reg
    if region is not None:
        reg = _to_region(region)
    elif p.extractRegion or p.equalize:
        raise TypeError("region is None but extract_region or equalize is on")
    cdef View src, dst
    arr = image_arg(frame, "frame", &src)
    out = new_array(arr.shape[:2] if p.grayscale else arr.shape, arr.dtype, &dst)
    with nogil:
        cppPreprocess(src, p, reg, dst)
    return out


def extract_mirror_region(image, region, fill=0.0):
    """Copy of ``image`` with the pixels outside ``region`` set to ``fill`` (a
    finite number, ValueError otherwise; saturated to the image's dtype)."""
    cdef View src, dst
    arr = image_arg(image, "image", &src)
    out = new_array(arr.shape, arr.dtype, &dst)
    cdef double f = as_float(fill, "fill")
    cdef CMirrorRegion reg = _region(region)[0]
    with nogil:
        extractRegion(src, reg, f, dst)
    return out


def equalize_hist_masked(image, mask=None):
    """Histogram equalisation (uint8, (H, W) or (H, W, 3) BGR on its luma)
    computed over the pixels where ``mask`` != 0 only and applied to them; the
    others are copied. ``mask``: uint8 or bool (H, W), or None (whole image).
    cv2.equalizeHist has no mask: the black outside a mirror would skew it.

    Level v becomes ``floor((cdf(v) - h[i0]) * 255 / (N - h[i0]) + 0.5)`` (h the
    histogram of the masked pixels, N their count, i0 the first non-empty
    level; a single level stays as it is), computed exactly and rounded half
    up. cv2.equalizeHist has the same formula in float, rounded half to even:
    without a mask the two differ by at most 1 level, only where the exact
    value is k + 0.5 (for even k: 42.5 is 43 here, 42 in cv2) or within float
    rounding of it."""
    cdef View src, vm, dst  # vm without data: no mask
    arr = image_arg(image, "image", &src)
    if mask is not None:
        m = np.asarray(mask)
        if m.dtype == np.bool_:
            m = m.astype(np.uint8) * 255
        m = image_arg(m, "mask", &vm)
    out = new_array(arr.shape, arr.dtype, &dst)
    with nogil:
        equalizeMasked(src, vm, dst)
    return out


def estimate_mirror_region(image, min_radius=0.0, max_radius=0.0):
    """Estimate the mirror disc of a raw catadioptric image (uint8, grey or BGR):
    a :class:`MirrorRegion` with the centre and ``outer_radius`` = the rim
    radius (``inner_radius`` 0). Hough circle, refined by a least-squares fit
    to the rim's edge points. Radii 0 = automatic (0.25 * the shorter side to
    0.75 * the longer side). Raises RuntimeError when no rim is found."""
    cdef View src
    arr = image_arg(image, "image", &src)
    cdef double lo = as_float(min_radius, "min_radius"), hi = as_float(max_radius, "max_radius")
    cdef CMirrorRegion r
    with nogil:
        r = estimateRegion(src, lo, hi)
    return _wrap_region(r)


# ---------------------------------------------------------------- front end

cdef class OmniFrontEnd:
    """Raw catadioptric frame -> panorama ready for DPS: pre-processing
    (:func:`preprocess`) then the panorama remap (:class:`PanoramaRemapper`),
    as C++ ``dpsym::OmniFrontEnd``. Callable: ``front_end(frame) -> panorama``
    (GIL released), so it plugs into the signature pipeline's ``front_end=``.

    ``region``: the :class:`MirrorRegion` for pre-processing and the remap;
    None = a :class:`PolarUnwrap`'s own annulus, or else the panorama's
    footprint on the image. ``panorama``: :class:`PanoramaParams`;
    ``preprocess``: :class:`PreprocessParams` (defaults when None).
    ``save(path)`` / ``OmniFrontEnd.load(path)``: an OpenCV FileStorage file
    with a ``frontend`` node, the format C++ ``OmniFrontEndParams`` reads.
    """
    cdef CFrontEnd fe

    def __init__(self, model, image_size, *, panorama=None, preprocess=None, region=None):
        cdef COmniFrontEndParams p
        p.model = _to_model(model)
        w, h = _image_size(image_size)
        setImageSize(p, w, h)
        if panorama is not None:
            p.panorama = _panorama_params(panorama, "panorama")[0]
        if preprocess is not None:
            p.preprocess = _preprocess_params(preprocess, "preprocess")[0]
        cdef CMirrorRegion reg
        if region is not None:
            reg = _to_region(region)
        setRegion(p, region is not None, reg)
        with nogil:  # builds the remap tables and the region's mask
            self.fe.create(p)

    @classmethod
    def load(cls, path):
        """Read a front end saved by ``save`` or written by C++ ``OmniFrontEndParams::write``."""
        cdef COmniFrontEndParams p
        loadFrontEnd(os.fsencode(path), p)
        cdef OmniFrontEnd out = OmniFrontEnd.__new__(OmniFrontEnd)
        with nogil:
            out.fe.create(p)
        return out

    def save(self, path):
        saveFrontEnd(os.fsencode(path), self.fe.params())

    @property
    def model(self):
        return _wrap_model(self.fe.params().model)

    @property
    def image_size(self):
        cdef COmniFrontEndParams p = self.fe.params()
        return (imageWidth(p), imageHeight(p))

    @property
    def panorama(self):
        return _wrap_panorama_params(self.fe.params().panorama)

    @property
    def preprocess_params(self):
        return _wrap_preprocess_params(self.fe.params().preprocess)

    @property
    def region(self):
        """The region in use (given or derived)."""
        return _wrap_region(self.fe.region())

    @property
    def remapper(self):
        """The :class:`PanoramaRemapper` (for maps, to_image, to_panorama)."""
        return _wrap_remapper(self.fe.remapper())

    def __call__(self, frame):
        """The panorama of a raw frame (uint8, (H, W) or (H, W, 3) BGR, image_size)."""
        cdef View src, dst
        arr = image_arg(frame, "frame", &src)
        cdef CPanoramaParams pp = self.fe.params().panorama
        out = self._output(arr, pp.height, pp.width, &dst)
        with nogil:
            self.fe.apply(src, dst)
        return out

    def apply(self, frame):
        """The same as calling the front end: ``front_end(frame)``."""
        return self(frame)

    def apply_with_plain(self, frame):
        """(panorama, plain): ``front_end(frame)`` and, from the same
        pre-processing, the panorama this front end gives with equalisation
        off (``preprocess.equalize`` False; the same values as a front end of
        those parameters), for the illumination-normalised detectors."""
        cdef View src, dst, dplain
        arr = image_arg(frame, "frame", &src)
        cdef CPanoramaParams pp = self.fe.params().panorama
        out = self._output(arr, pp.height, pp.width, &dst)
        plain = self._output(arr, pp.height, pp.width, &dplain)
        with nogil:
            self.fe.applyWithPlain(src, dst, dplain)
        return out, plain

    def preprocess(self, frame):
        """The pre-processed raw frame (before the remap)."""
        cdef View src, dst
        arr = image_arg(frame, "frame", &src)
        out = self._output(arr, src.rows, src.cols, &dst)
        with nogil:
            self.fe.preprocess(src, dst)
        return out

    cdef object _output(self, arr, int rows, int cols, View* dst):
        """A new rows x cols output for the frame `arr`: its dtype, the front end's channels."""
        cdef int cn = self.fe.outputChannels(1 if arr.ndim == 2 else arr.shape[2])
        return new_array((rows, cols) + (() if cn == 1 else (cn,)), arr.dtype, dst)

    def __repr__(self):
        return (f"OmniFrontEnd({self.model!r}, image_size={self.image_size!r}, "
                f"panorama={self.panorama!r}, preprocess={self.preprocess_params!r}, "
                f"region={self.region!r})")


OUTSIDE_MAP = float(kOutsideMap)  #: map value of panorama pixels that see no mirror
