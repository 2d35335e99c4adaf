"""The cameras of the simulator and their per-pixel optics: ``dpsym.simulate.camera``.

:class:`Camera` is a calibrated catadioptric camera (a mirror model, the
mirror region of the front end, its pose and sensor) whose raw pixels look
into the rendered environment map; :class:`StillCamera` puts the people and
the lighting over a real raw still in the polar geometry of
``dpsym.frontend.polar_front_end``. ``_Optics`` / ``_StillOptics`` are their
per-pixel tables (raw pixel -> environment map and lighting grid), kept in a
small cache (:func:`_optics_for`); what of a Camera's tables does not depend
on its heading (the unprojection of every pixel, the masks, the vignetting)
is its ``_Geometry``, computed once per geometry (:func:`_geometry_for`), so
a new ``azimuth_offset`` only recomputes the map columns.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Union

import cv2
import numpy as np

from .. import HyperbolicMirror, MirrorRegion, OmniFrontEnd, PanoramaParams, PolarUnwrap, UnifiedModel
from ..angles import wrap_degrees
from ..data import sample_path
from .maps import E_MAX, E_MIN, LPAD, LRES, PAD, RES

Mirror = Union[HyperbolicMirror, UnifiedModel]


def _default_mirror() -> HyperbolicMirror:
    return HyperbolicMirror(30.0, 40.0, 600.0, (320.0, 240.0))


def _default_region() -> MirrorRegion:
    return MirrorRegion((320.0, 240.0), 40.0, 230.0)


@dataclass
class Camera:
    """The catadioptric camera: mirror model, raw image size, the mirror
    region the front end uses, how it stands in the room and its sensor.

    ``mirror`` is a :class:`dpsym.HyperbolicMirror` or a
    :class:`dpsym.UnifiedModel` (camera below, looking up into the mirror).
    The physical mirror rim lies ``rim_margin`` pixels outside
    ``region.outer_radius``; beyond it the raw frame shows the dark mirror
    housing, and inside elevation ``E_MIN`` (-62 degrees) the robot and the
    camera's own reflection. ``region=None`` takes the largest annulus
    around the model centre that lies on the image (inner radius 0.17 of it).
    ``noise`` is the standard deviation of the Gaussian sensor noise in grey
    levels; ``vignetting`` the relative brightness loss at the rim.
    ``min_elevation`` / ``max_elevation`` are the defaults of
    :meth:`front_end` (people at 1.5 to 3.5 m fill most of its rows).
    """

    mirror: Mirror = field(default_factory=_default_mirror)
    image_size: tuple[int, int] = (640, 480)
    region: MirrorRegion | None = field(default_factory=_default_region)
    height: float = 1.0
    azimuth_offset: float = 0.0
    flip: bool = True
    noise: float = 2.0
    vignetting: float = 0.2
    rim_margin: float = 6.0
    min_elevation: float = -30.0
    max_elevation: float = 25.0

    @classmethod
    def from_still(cls, image, **kwargs) -> "StillCamera":
        """A :class:`StillCamera`: the real raw still ``image`` (H x W x 3 uint8
        BGR, grey, or a path) as a static background with the polar geometry
        of ``dpsym.frontend.polar_front_end``; keywords as for StillCamera."""
        return StillCamera(background=image, **kwargs)

    def model(self) -> UnifiedModel:
        """The unified model of the mirror (``to_unified()`` of a hyperboloidal one)."""
        m = self.mirror
        return m.to_unified() if isinstance(m, HyperbolicMirror) else m

    def mirror_region(self) -> MirrorRegion:
        """``region``, or the default annulus when it is None."""
        if self.region is not None:
            return self.region
        cx, cy = self.model().centre
        w, h = self.image_size
        outer = min(cx, cy, w - 1 - cx, h - 1 - cy) - 4.0
        return MirrorRegion((cx, cy), 0.17 * outer, outer)

    def panorama_params(self, width: int = 720, height: int = 128, **kwargs) -> PanoramaParams:
        """The panorama geometry of :meth:`front_end` (same offset and flip as the simulator)."""
        kw: dict = dict(width=width, height=height, min_elevation=self.min_elevation,
                  max_elevation=self.max_elevation, azimuth_offset=self.azimuth_offset, flip=self.flip)
        kw.update(kwargs)
        return PanoramaParams(**kw)

    def front_end(self, width: int = 720, height: int = 128, preprocess=None, **panorama_kwargs) -> OmniFrontEnd:
        """A :class:`dpsym.OmniFrontEnd` for the simulated frames: the same mirror
        model and region, a panorama of ``width`` x ``height`` from
        ``min_elevation`` to ``max_elevation`` (keywords override any
        :class:`dpsym.PanoramaParams` field), ``preprocess`` a
        :class:`dpsym.PreprocessParams` or None for the defaults."""
        pano = self.panorama_params(width, height, **panorama_kwargs)
        kw = {} if preprocess is None else {"preprocess": preprocess}
        return OmniFrontEnd(self.mirror, self.image_size, panorama=pano, region=self.mirror_region(), **kw)

    def _key(self) -> tuple:
        m = self.model()
        r = self.mirror_region()
        return (tuple(np.asarray(m.K, float).ravel()), tuple(np.asarray(m.D, float).ravel()), float(m.xi),
                tuple(self.image_size), tuple(r.centre), r.inner_radius, r.outer_radius, self.azimuth_offset,
                bool(self.flip), self.vignetting, self.rim_margin)


class _Geometry:
    """The tables of a camera that do not depend on its heading
    (``azimuth_offset``), computed once per geometry: the model's azimuth
    ``theta`` and elevation of every raw pixel (and of the half-resolution
    lighting grid), the environment map's row table, the masks of the static
    layers, the vignetting. Read-only: every :class:`_Optics` of the same
    geometry shares them."""

    def __init__(self, cam: Camera):
        w, h = cam.image_size
        model = cam.model()
        region = cam.mirror_region()
        xs, ys = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        d = np.asarray(model.unproject(np.stack([xs, ys], -1).reshape(-1, 2)), dtype=np.float64).reshape(h, w, 3)
        self.theta = np.degrees(np.arctan2(d[..., 1], d[..., 0]))
        phi = np.degrees(np.arcsin(np.clip(-d[..., 2], -1.0, 1.0)))
        cx, cy = region.centre
        rho = np.hypot(xs - cx, ys - cy)
        rim = region.outer_radius + cam.rim_margin
        ok = np.isfinite(phi) & (rho <= rim)
        self.housing = ~ok                                   # outside the mirror
        self.inner = ok & (phi < E_MIN + RES)                # the robot and camera below the map
        env = ok & ~self.inner
        phi = np.where(np.isfinite(phi), phi, E_MIN)
        self.elevation, self.rho, self.rim = phi, rho, rim
        self.static = ~env
        # the pixels that see the map lie in a box (x0, y0, x1, y1), exclusive ends; outside it
        # every pixel is a static layer
        ys_, xs_ = np.nonzero(env)
        self.box = ((int(xs_.min()), int(ys_.min()), int(xs_.max()) + 1, int(ys_.max()) + 1) if xs_.size
                    else (0, 0, 1, 1))
        x0, y0, x1, y1 = self.box
        self.theta_box = np.ascontiguousarray(self.theta[y0:y1, x0:x1])
        self.theta_box_bad = ~np.isfinite(self.theta_box)
        self.my = ((E_MAX - np.clip(phi[y0:y1, x0:x1], E_MIN, E_MAX)) / RES - 0.5).astype(np.float32)
        # the lighting is smooth: its grid is remapped at half resolution, then resized
        hw, hh = (w + 1) // 2, (h + 1) // 2
        hx, hy = np.meshgrid(2.0 * np.arange(hw) + 0.5, 2.0 * np.arange(hh) + 0.5)
        dh = np.asarray(model.unproject(np.stack([hx, hy], -1).reshape(-1, 2)), dtype=np.float64).reshape(hh, hw, 3)
        self.theta_half = np.degrees(np.arctan2(dh[..., 1], dh[..., 0]))
        self.theta_half_bad = ~np.isfinite(self.theta_half)
        ph = np.degrees(np.arcsin(np.clip(-dh[..., 2], -1.0, 1.0)))
        ph = np.where(np.isfinite(ph), ph, E_MIN)
        self.lmy = ((E_MAX - np.clip(ph, E_MIN, E_MAX)) / LRES - 0.5).astype(np.float32)
        self.static_mask = self.static.astype(np.uint8)
        v = 1.0 - cam.vignetting * np.clip(rho / rim, 0.0, 1.0) ** 2
        self.vignette = np.repeat(v[..., None], 3, axis=2).astype(np.float32)
        self.size = (w, h)
        self.centre = (cx, cy)
        self.key = _geometry_key(cam)
        for a in (self.theta, self.theta_box, self.theta_box_bad, self.theta_half_bad, self.housing, self.inner, self.elevation, self.rho, self.my, self.static,
                  self.theta_half, self.lmy, self.static_mask, self.vignette):
            a.setflags(write=False)


def _column_table(theta: np.ndarray, bad: np.ndarray, offset: float, flip: bool, res: float,
                  pad: int) -> np.ndarray:
    """The map column (float32) of every pixel of model azimuth ``theta``
    (degrees) for the heading ``offset``: its bearing ``wrap_degrees(offset -
    theta)`` (``flip``; else ``theta - offset``), 0 where it is not finite
    (``bad``), at ``res`` degrees per column with ``pad`` wrapped columns;
    the float64 operations of :func:`dpsym.angles.wrap_degrees` and of the
    table in that order, in place."""
    b = np.subtract(offset, theta) if flip else np.subtract(theta, offset)
    b += 180.0
    if -180.0 <= offset <= 180.0:
        # b is in [-180, 540] (theta is an atan2 in [-180, 180]): b % 360 is b + 360 below 0
        # (rounded, as numpy's remainder adds the divisor to fmod's negative remainder), b - 360
        # from 360 on (exact) and b itself between; NaN stays NaN
        np.add(b, 360.0, out=b, where=b < 0.0)
        np.subtract(b, 360.0, out=b, where=b >= 360.0)
    else:
        np.remainder(b, 360.0, out=b)
    b -= 180.0                                   # the bearing, wrapped into [-180, 180)
    b[bad] = 0.0
    b += 180.0
    b /= res
    b -= 0.5
    b += pad
    return b.astype(np.float32)


class _Optics:
    """Per-pixel tables of a camera: raw pixel -> environment map
    (fixed-point tables ``map1``, ``map2`` over the ``box`` (x0, y0, x1, y1)
    that holds every pixel seeing the map; the rest of the image is static
    layers), -> lighting grid, the elevation, the masks of the static
    layers, the vignetting. Only the map columns depend on the
    heading (``azimuth_offset``): the rest is the shared :class:`_Geometry`
    of the camera (``geometry``, cached by :func:`_geometry_for`), and the
    columns are the same float64 arithmetic on its azimuths as when each
    camera computed everything (the same tables bit for bit,
    :func:`_column_table`)."""

    def __init__(self, cam: Camera, geometry: "_Geometry | None" = None):
        g = geometry if geometry is not None else _Geometry(cam)
        self.geometry = g
        a = float(cam.azimuth_offset)
        self.housing, self.inner, self.static, self.static_mask = g.housing, g.inner, g.static, g.static_mask
        self.elevation, self.rho, self.rim = g.elevation, g.rho, g.rim
        self.box = g.box
        mx = _column_table(g.theta_box, g.theta_box_bad, a, cam.flip, RES, PAD)
        self.map1, self.map2 = cv2.convertMaps(mx, g.my, cv2.CV_16SC2)
        self._offset, self._flip = a, bool(cam.flip)
        self._lmaps: tuple | None = None
        self.vignette = g.vignette
        self.size = g.size
        self.centre = g.centre

    def _lighting_maps(self) -> tuple:
        """(lmap1, lmap2), computed the first time a frame's lighting varies over the grid."""
        if self._lmaps is None:
            g = self.geometry
            lmx = _column_table(g.theta_half, g.theta_half_bad, self._offset, self._flip, LRES, LPAD)
            self._lmaps = cv2.convertMaps(lmx, g.lmy, cv2.CV_16SC2)
        return self._lmaps

    @property
    def lmap1(self) -> np.ndarray:
        """Raw pixel (half resolution) -> lighting grid: the fixed-point table's integer part."""
        return self._lighting_maps()[0]

    @property
    def lmap2(self) -> np.ndarray:
        """The fixed-point table's interpolation part."""
        return self._lighting_maps()[1]


# ----------------------------------------------------------------------------- a real still as the background

_RIMS: dict = {}


def _load_still(image) -> np.ndarray:
    """A still as a contiguous H x W x 3 uint8 BGR array (own copy); a path is read."""
    if isinstance(image, (str, os.PathLike)):
        img = cv2.imread(os.fspath(image), cv2.IMREAD_COLOR)
        if img is None:
            raise OSError(f"cannot read the still {os.fspath(image)!r}")
    else:
        img = np.asarray(image)
    if img.dtype != np.uint8:
        raise TypeError(f"the still must be uint8, got {img.dtype}")
    if img.ndim == 2:
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    elif img.ndim == 3 and img.shape[2] == 1:
        img = cv2.cvtColor(img[..., 0], cv2.COLOR_GRAY2BGR)
    elif img.ndim != 3 or img.shape[2] != 3:
        raise TypeError(f"the still must be H x W (grey) or H x W x 3 (BGR), got shape {img.shape}")
    if img.shape[0] < 16 or img.shape[1] < 16:
        raise TypeError(f"the still is too small: {img.shape}")
    return np.array(img, dtype=np.uint8, order="C", copy=True)


@dataclass(eq=False)
class StillCamera(Camera):
    """A real raw catadioptric still (``background``, H x W x 3 uint8 BGR, or
    grey, or a path) as the static background of a simulation, with a polar
    geometry instead of a mirror model: what :func:`dpsym.frontend.polar_front_end`
    assumes of an uncalibrated camera. Make one with
    :meth:`Camera.from_still` or :meth:`StillCamera.sample` (the packaged
    OpenCV sample).

    ``rim`` is the mirror rim (None: :func:`dpsym.estimate_mirror_region` of
    the still). The annulus (``region``, set from the rim and never to be
    given) is the polar front end's: from ``inner`` times the rim radius to
    the largest radius that lies on the image, at most ``outer`` times the
    rim radius. A raw pixel at azimuth theta (image +x towards +y) and
    radius rho from the rim's centre looks along the bearing
    ``azimuth_offset - theta`` (``flip``; else ``theta - azimuth_offset``),
    as a ``dpsym.PolarUnwrap`` panorama reads it, and at the elevation that
    is linear in rho: ``min_elevation`` at the annulus's inner radius,
    ``max_elevation`` at its outer radius (extrapolated beyond both).
    People are drawn over the still between the inner radius and the rim
    (``rim.outer_radius - 1.5``), up to elevation +34 degrees; inside the
    inner radius the still's camera and mount stay in front. ``height`` is
    the mirror's height above the floor the people stand on. The figures'
    colours are scaled by ``figure_gain`` to the still's exposure (None: the
    95th percentile of the still's grey levels in the annulus / 200, clipped
    to 0.2..1; 0.45 for the sample; the rendered rooms' bright walls are
    about 200). The still is static: only the lighting (as a gain on the
    whole frame), ``vignetting`` (default 0: the still has its own) and the
    sensor ``noise`` change it.
    ``mirror`` and ``rim_margin`` are not used (:meth:`model` raises).
    ``image_size`` is the still's. Give the arguments by keyword (the
    fields added to Camera's come after them)."""

    mirror: Mirror = field(default_factory=_default_mirror, repr=False)
    background: np.ndarray | None = field(default=None, repr=False)
    rim: MirrorRegion | None = None
    inner: float = 0.2
    outer: float = 0.97
    region: MirrorRegion | None = None
    min_elevation: float = -40.0
    max_elevation: float = 25.0
    vignetting: float = 0.0
    figure_gain: float | None = None
    digest: str = field(default="", init=False)

    def __post_init__(self) -> None:
        if self.background is None:
            raise ValueError("a StillCamera needs a background image (the raw still)")
        img = _load_still(self.background)
        img.setflags(write=False)
        self.background = img
        h, w = img.shape[:2]
        self.image_size = (w, h)
        import hashlib
        self.digest = hashlib.sha1(img.tobytes()).hexdigest()
        if self.rim is None:
            rim = _RIMS.get(self.digest)
            if rim is None:
                if len(_RIMS) > 8:
                    _RIMS.clear()
                from .. import estimate_mirror_region
                rim = _RIMS[self.digest] = estimate_mirror_region(img)
            self.rim = rim
        if not 0.0 <= self.inner < self.outer:
            raise ValueError(f"need 0 <= inner < outer, got inner={self.inner}, outer={self.outer}")
        if not self.min_elevation < self.max_elevation:
            raise ValueError(f"need min_elevation < max_elevation, got {self.min_elevation}, {self.max_elevation}")
        cx, cy = self.rim.centre
        R = float(self.rim.outer_radius)
        outer = min(self.outer * R, cx, cy, w - 1 - cx, h - 1 - cy)
        inner_r = self.inner * R
        if not outer > inner_r + 4:
            raise ValueError(f"the mirror rim (centre ({cx:.1f}, {cy:.1f}), radius {R:.1f}) leaves no annulus "
                             f"on the image")
        self.region = MirrorRegion((cx, cy), inner_r, outer)
        if self.figure_gain is None:
            grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)[self.region.mask((h, w)) > 0]
            self.figure_gain = float(np.clip(np.percentile(grey, 95) / 200.0, 0.2, 1.0)) if grey.size else 1.0
        if not self.figure_gain > 0:
            raise ValueError(f"figure_gain must be > 0, got {self.figure_gain}")

    @classmethod
    def sample(cls, **kwargs) -> "StillCamera":
        """The packaged real still (``dpsym.data.sample_path()``: OpenCV's
        ccalib sample, 640x480, a camera looking into a mirror, no
        calibration); keywords as for the class."""
        img = _SAMPLE.get("image")
        if img is None:
            img = _SAMPLE["image"] = _load_still(sample_path())
        return cls(background=img, **kwargs)

    def model(self) -> UnifiedModel:
        """Not available: a still has no calibrated mirror model (see :meth:`polar`)."""
        raise TypeError("a StillCamera has no mirror model; its geometry is polar() (a dpsym.PolarUnwrap)")

    def mirror_region(self) -> MirrorRegion:
        """The annulus of the polar front end."""
        assert self.region is not None
        return self.region

    def polar(self) -> PolarUnwrap:
        """The ``dpsym.PolarUnwrap`` of the annulus (what ``polar_front_end`` builds)."""
        r = self.mirror_region()
        return PolarUnwrap(r.centre, r.inner_radius, r.outer_radius)

    def panorama_params(self, width: int = 720, height: int | None = None, **kwargs) -> PanoramaParams:
        """``polar_front_end``'s panorama: ``width`` columns, one row per
        pixel of radius unless ``height`` is given, offset and flip of the
        camera. Its min/max_elevation fields are PanoramaParams' defaults and
        mean nothing for a polar unwrap: :meth:`row_elevations` gives the
        simulator's elevations of the rows."""
        r = self.mirror_region()
        rows = height or int(round(r.outer_radius - r.inner_radius))
        kw: dict = dict(width=width, height=rows, azimuth_offset=self.azimuth_offset, flip=self.flip)
        kw.update(kwargs)
        return PanoramaParams(**kw)

    def front_end(self, width: int = 720, height: int | None = None, preprocess=None,
                  **panorama_kwargs) -> OmniFrontEnd:
        """The ``dpsym.OmniFrontEnd`` with the ``PolarUnwrap`` of the annulus:
        the same as ``dpsym.frontend.polar_front_end(still)`` (with the default
        ``inner`` and ``outer``), whose panorama column u looks along the
        bearing ``(u + 0.5) * 360 / width - 180`` of the ground truth."""
        pano = self.panorama_params(width, height, **panorama_kwargs)
        kw = {} if preprocess is None else {"preprocess": preprocess}
        return OmniFrontEnd(self.polar(), self.image_size, panorama=pano, **kw)

    def elevation_at(self, radius):
        """Elevation (degrees) of image radius ``radius`` (pixels from the rim's centre)."""
        r = self.mirror_region()
        k = (self.max_elevation - self.min_elevation) / (r.outer_radius - r.inner_radius)
        return self.min_elevation + (np.asarray(radius, np.float64) - r.inner_radius) * k

    def radius_at(self, elevation):
        """Image radius (pixels) of ``elevation`` (degrees); the inverse of :meth:`elevation_at`."""
        r = self.mirror_region()
        k = (r.outer_radius - r.inner_radius) / (self.max_elevation - self.min_elevation)
        return r.inner_radius + (np.asarray(elevation, np.float64) - self.min_elevation) * k

    def row_elevations(self, height: int | None = None) -> np.ndarray:
        """The elevation at the centre of each row of the ``front_end(height=height)``
        panorama (rows are linear in radius, so in elevation: ``max_elevation``
        at the top edge of row 0, ``min_elevation`` at the bottom edge of the last)."""
        H = self.panorama_params(height=height).height
        return self.max_elevation - (np.arange(H) + 0.5) * (self.max_elevation - self.min_elevation) / H

    def directions(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(bearing, elevation) in degrees of raw image points (..., 2) (x, y)."""
        p = np.asarray(points, np.float64)
        cx, cy = self.mirror_region().centre
        dx, dy = p[..., 0] - cx, p[..., 1] - cy
        theta = np.degrees(np.arctan2(dy, dx))
        # wrapped as an array (0-d for one point): a numpy bearing, not a float
        bearing = wrap_degrees(np.asarray(self.azimuth_offset - theta if self.flip else theta - self.azimuth_offset))
        return bearing, self.elevation_at(np.hypot(dx, dy))

    def to_image(self, bearing, elevation) -> np.ndarray:
        """Raw image points (..., 2) of (bearing, elevation) in degrees."""
        cx, cy = self.mirror_region().centre
        b = np.asarray(bearing, np.float64)
        theta = np.radians(self.azimuth_offset - b if self.flip else b + self.azimuth_offset)
        rho = self.radius_at(elevation)
        return np.stack(np.broadcast_arrays(cx + rho * np.cos(theta), cy + rho * np.sin(theta)), -1)

    def _key(self) -> tuple:
        r = self.mirror_region()
        assert self.rim is not None
        return ("still", self.digest, tuple(self.image_size), tuple(r.centre), r.inner_radius, r.outer_radius,
                float(self.rim.outer_radius), self.min_elevation, self.max_elevation, self.azimuth_offset,
                bool(self.flip), self.vignetting)


_SAMPLE: dict = {}


class _StillOptics:
    """Per-pixel tables of a StillCamera: raw pixel -> the people layer over
    (bearing, elevation) (fixed-point tables), -> the lighting grid, the mask
    where people may be drawn, the vignetting."""

    def __init__(self, cam: StillCamera):
        w, h = cam.image_size
        region = cam.mirror_region()
        assert cam.rim is not None and cam.background is not None
        xs, ys = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        bearing, phi = cam.directions(np.stack([xs, ys], -1))
        cx, cy = region.centre
        rho = np.hypot(xs - cx, ys - cy)
        self.rim = float(cam.rim.outer_radius) - 1.5
        self.inner_radius = float(region.inner_radius)
        mx = ((bearing + 180.0) / RES - 0.5 + PAD).astype(np.float32)
        my = ((E_MAX - np.clip(phi, E_MIN - 4 * RES, E_MAX + 4 * RES)) / RES - 0.5).astype(np.float32)
        self.map1, self.map2 = cv2.convertMaps(mx, my, cv2.CV_16SC2)
        # people cover the still between the inner radius and the rim (1-pixel soft edges)
        draw = np.clip(rho - self.inner_radius + 0.5, 0, 1) * np.clip(self.rim - rho + 0.5, 0, 1)
        self.draw = draw.astype(np.float32)[..., None]
        hw, hh = (w + 1) // 2, (h + 1) // 2
        hx, hy = np.meshgrid(2.0 * np.arange(hw) + 0.5, 2.0 * np.arange(hh) + 0.5)
        bh, ph = cam.directions(np.stack([hx, hy], -1))
        lmx = ((bh + 180.0) / LRES - 0.5 + LPAD).astype(np.float32)
        lmy = ((E_MAX - np.clip(ph, E_MIN, E_MAX)) / LRES - 0.5).astype(np.float32)
        self.lmap1, self.lmap2 = cv2.convertMaps(lmx, lmy, cv2.CV_16SC2)
        v = 1.0 - cam.vignetting * np.clip(rho / cam.rim.outer_radius, 0.0, 1.0) ** 2
        self.vignette = np.repeat(v[..., None], 3, axis=2).astype(np.float32)
        self.size = (w, h)
        self.centre = (cx, cy)
        self.cam = cam

    def box(self, r0: int, r1: int, c0: int, c1: int) -> tuple[int, int, int, int] | None:
        """The raw image box (x0, y0, x1, y1), exclusive ends, holding every pixel
        that reads the layer's rows r0..r1, unwrapped columns c0..c1; None if off the image."""
        cam = self.cam
        b_lo, b_hi = c0 * RES - 180.0 - RES, c1 * RES - 180.0 + RES
        e_hi, e_lo = E_MAX - (r0 - 1) * RES, E_MAX - (r1 + 1) * RES
        rad = np.clip(cam.radius_at(np.array([e_lo, e_hi])), self.inner_radius - 1.0, self.rim + 1.0)
        n = int(math.ceil(b_hi - b_lo)) + 2
        b = np.linspace(b_lo, b_hi, n)
        cx, cy = self.centre
        theta = np.radians(cam.azimuth_offset - b if cam.flip else b + cam.azimuth_offset)
        rr = np.concatenate([np.full(n, rad[0]), np.full(n, rad[1])])
        tt = np.concatenate([theta, theta])
        xs, ys = cx + rr * np.cos(tt), cy + rr * np.sin(tt)
        w, h = self.size
        x0, x1 = max(0, int(math.floor(xs.min())) - 2), min(w, int(math.ceil(xs.max())) + 3)
        y0, y1 = max(0, int(math.floor(ys.min())) - 2), min(h, int(math.ceil(ys.max())) + 3)
        if x1 <= x0 or y1 <= y0:
            return None
        return x0, y0, x1, y1


def _merge_boxes(boxes: list[tuple[int, int, int, int]]) -> list[tuple[int, int, int, int]]:
    """Overlapping boxes merged into their bounding boxes until none overlap."""
    out = list(boxes)
    merged = True
    while merged:
        merged = False
        for a in range(len(out)):
            for b in range(a + 1, len(out)):
                p, q = out[a], out[b]
                if p[0] < q[2] and q[0] < p[2] and p[1] < q[3] and q[1] < p[3]:
                    out[a] = (min(p[0], q[0]), min(p[1], q[1]), max(p[2], q[2]), max(p[3], q[3]))
                    del out[b]
                    merged = True
                    break
            if merged:
                break
    return out


# ----------------------------------------------------------------------------- the cache

_OPTICS: dict = {}
_GEOMETRY: dict = {}


def _geometry_key(cam: Camera) -> tuple:
    """The key of a camera's :class:`_Geometry`: its optics key without the heading."""
    k = cam._key()
    return k[:7] + k[8:]


def _geometry_for(cam: Camera) -> _Geometry:
    """The heading-independent tables of ``cam``, computed once per geometry (a few are kept)."""
    key = _geometry_key(cam)
    g = _GEOMETRY.get(key)
    if g is None:
        if len(_GEOMETRY) > 4:
            _GEOMETRY.clear()
        g = _GEOMETRY[key] = _Geometry(cam)
    return g


def _optics_for(cam: Camera) -> _Optics | _StillOptics:
    """The optics of ``cam``, computed once per camera geometry and heading
    (the 10 used last are kept: a route's mapping heading stays while its
    revisits come and go; a new heading of a known geometry only recomputes
    the map columns)."""
    key = cam._key()
    o = _OPTICS.pop(key, None)
    if o is None:
        while len(_OPTICS) >= 10:                           # the least recently used goes
            del _OPTICS[next(iter(_OPTICS))]
        o = _StillOptics(cam) if isinstance(cam, StillCamera) else _Optics(cam, _geometry_for(cam))
    _OPTICS[key] = o
    return o
