"""Synthetic raw catadioptric video with ground truth: ``dpsym.simulate``.

A camera looking up into a hyperboloidal mirror stands in a room. The room
(walls, doors, windows, shelves, cabinets, desks, sofas, pictures; floor and
ceiling; all generated from the seed and textured) is rendered once as an
equirectangular environment map over (bearing, elevation); people
(bilaterally symmetric textured figures with some asymmetry: a logo, a bag,
the swing of their arms and legs) walk through it at known bearings and
distances, nearer people occluding farther ones, and the lighting changes the
way a robot meets it (global dimming, a lamp switched on in one sector,
flicker, moving shadows and sun patches, slow daylight drift, auto-exposure
jumps, vignetting and sensor noise). The raw frame is the environment map
seen through the mirror model: one ``cv2.remap`` with tables computed once
from :meth:`dpsym.UnifiedModel.unproject` of every raw pixel, in exactly the
front end's geometry (``docs/omnidirectional.md``): the panorama of
:meth:`Camera.front_end` shows a person whose true bearing is ``b`` in the
column ``u`` with ``(u + 0.5) * 360 / W - 180 == b``.

The same people and lighting can go over a real raw still instead of a
rendered room (:class:`StillCamera`, :meth:`Camera.from_still`, the
``real_`` scenarios): a static real background in the polar geometry of
``dpsym.cli.polar_front_end``, whose panorama shows a person of true
bearing ``b`` in the same column ``u``.

Everything is deterministic from the seed (a non-negative integer): the same
seed gives the same frames, byte for byte, in any order of rendering; the
room, each person's look, the noise and every frame draw from separate
streams, so the same seed with other people or other lighting keeps the same
room and the same noise.

Example::

    import dpsym
    from dpsym import simulate

    sim = simulate.scenario("lamp", seed=3)        # or simulate.Simulation(...)
    fe = sim.camera.front_end()                    # the matching OmniFrontEnd
    for frame in sim:
        pano = fe(frame.image)                     # raw BGR 640x480 -> panorama
        for p in frame.people:
            if p.visible:
                print(frame.index, p.id, p.bearing, p.width)
        print(frame.gain, frame.events)            # e.g. 1.0 ['lamp_on@90']
    sim.write_video("lamp.mp4")                    # + lamp.csv, the ground truth

    custom = simulate.Simulation(
        people=[simulate.Person.walking(bearing=150, distance=2.2, speed=25, enter=0.5)],
        lighting=[simulate.Dimming(gain=0.5, start=4.0, duration=1.0)],
        frames=120, fps=15.0, seed=0)

World coordinates (metres): the mirror's viewpoint is the origin, at
``Camera.height`` above the floor; a point at bearing ``b`` and horizontal
distance ``d`` is ``(d cos b, d sin b)``: x along bearing 0, y along bearing
+90 (to the right of a viewer at the camera looking along bearing 0). Times
are seconds; frame ``i`` is taken at ``i / fps`` and an event at time ``T``
belongs to the first frame at or after it.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterator, Sequence, Union

import cv2
import numpy as np

from . import HyperbolicMirror, MirrorRegion, OmniFrontEnd, PanoramaParams, PolarUnwrap, UnifiedModel

__all__ = [
    "Camera", "StillCamera", "Person", "Prop", "Room", "Dimming", "Lamp", "Flicker", "Drift", "ExposureJump", "Patch",
    "PersonTruth", "Frame", "Simulation", "SCENARIOS", "scenario", "read_truth",
]

# Environment map: RES degrees per pixel in bearing and elevation, from E_MAX
# (top edge of row 0) down to E_MIN; PAD wrapped columns on either side.
RES = 0.25
E_MAX, E_MIN = 34.0, -62.0
ENV_W = int(round(360 / RES))
ENV_H = int(round((E_MAX - E_MIN) / RES))
PAD = 2
# Lighting grid: LRES degrees per cell, LPAD wrapped columns.
LRES = 1.0
L_W = int(round(360 / LRES))
L_H = int(round((E_MAX - E_MIN) / LRES))
LPAD = 1
SPRITE_RES = 0.01     # person / prop sprites and wall canvases: metres per pixel
N_PHASES = 8          # walking phases drawn per person
STRIDE = 1.4          # metres walked per full gait cycle
_EPS = 1e-6

Mirror = Union[HyperbolicMirror, UnifiedModel]


def _wrap(b):
    """Bearing(s) wrapped into [-180, 180)."""
    return (np.asarray(b, dtype=np.float64) + 180.0) % 360.0 - 180.0


def _fmt(v: float) -> str:
    return format(round(float(v), 1) + 0.0, "g")


def _frame_of(t: float, fps: float) -> int:
    """The first frame at or after time t."""
    return int(math.ceil(t * fps - _EPS))


# ----------------------------------------------------------------------------- camera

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
        of ``dpsym.cli.polar_front_end``; keywords as for StillCamera."""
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


class _Optics:
    """Per-pixel tables of a camera, computed once: raw pixel -> environment map
    (fixed-point tables), -> lighting grid, bearing and elevation, the masks
    of the static layers, the vignetting."""

    def __init__(self, cam: Camera):
        w, h = cam.image_size
        model = cam.model()
        region = cam.mirror_region()
        xs, ys = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        d = np.asarray(model.unproject(np.stack([xs, ys], -1).reshape(-1, 2)), dtype=np.float64).reshape(h, w, 3)
        theta = np.degrees(np.arctan2(d[..., 1], d[..., 0]))
        phi = np.degrees(np.arcsin(np.clip(-d[..., 2], -1.0, 1.0)))
        bearing = _wrap(cam.azimuth_offset - theta) if cam.flip else _wrap(theta - cam.azimuth_offset)
        cx, cy = region.centre
        rho = np.hypot(xs - cx, ys - cy)
        rim = region.outer_radius + cam.rim_margin
        ok = np.isfinite(phi) & (rho <= rim)
        self.housing = ~ok                                   # outside the mirror
        self.inner = ok & (phi < E_MIN + RES)                # the robot and camera below the map
        env = ok & ~self.inner
        bearing = np.where(np.isfinite(bearing), bearing, 0.0)
        phi = np.where(np.isfinite(phi), phi, E_MIN)
        self.bearing, self.elevation, self.rho, self.rim = bearing, phi, rho, rim
        mx = ((bearing + 180.0) / RES - 0.5 + PAD).astype(np.float32)
        my = ((E_MAX - np.clip(phi, E_MIN, E_MAX)) / RES - 0.5).astype(np.float32)
        self.map1, self.map2 = cv2.convertMaps(mx, my, cv2.CV_16SC2)
        self.static = ~env
        # the lighting is smooth: its grid is remapped at half resolution, then resized
        hw, hh = (w + 1) // 2, (h + 1) // 2
        hx, hy = np.meshgrid(2.0 * np.arange(hw) + 0.5, 2.0 * np.arange(hh) + 0.5)
        dh = np.asarray(model.unproject(np.stack([hx, hy], -1).reshape(-1, 2)), dtype=np.float64).reshape(hh, hw, 3)
        th = np.degrees(np.arctan2(dh[..., 1], dh[..., 0]))
        ph = np.degrees(np.arcsin(np.clip(-dh[..., 2], -1.0, 1.0)))
        bh = _wrap(cam.azimuth_offset - th) if cam.flip else _wrap(th - cam.azimuth_offset)
        bh = np.where(np.isfinite(bh), bh, 0.0)
        ph = np.where(np.isfinite(ph), ph, E_MIN)
        lmx = ((bh + 180.0) / LRES - 0.5 + LPAD).astype(np.float32)
        lmy = ((E_MAX - np.clip(ph, E_MIN, E_MAX)) / LRES - 0.5).astype(np.float32)
        self.lmap1, self.lmap2 = cv2.convertMaps(lmx, lmy, cv2.CV_16SC2)
        self.static_mask = self.static.astype(np.uint8)
        v = 1.0 - cam.vignetting * np.clip(rho / rim, 0.0, 1.0) ** 2
        self.vignette = np.repeat(v[..., None], 3, axis=2).astype(np.float32)
        self.size = (w, h)
        self.centre = (cx, cy)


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
    geometry instead of a mirror model: what :func:`dpsym.cli.polar_front_end`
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
                from . import estimate_mirror_region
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
        """The packaged real still (``dpsym.demo.sample_path()``: OpenCV's
        ccalib sample, 640x480, a camera looking into a mirror, no
        calibration); keywords as for the class."""
        from .data import sample_path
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
        the same as ``dpsym.cli.polar_front_end(still)`` (with the default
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
        bearing = _wrap(self.azimuth_offset - theta) if self.flip else _wrap(theta - self.azimuth_offset)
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


# ----------------------------------------------------------------------------- textures

def _noise(rng, shape, sigma, amp=1.0):
    """Blurred Gaussian noise of standard deviation ~amp (float32)."""
    n = rng.standard_normal(shape).astype(np.float32)
    if sigma > 0:
        n = cv2.GaussianBlur(n, (0, 0), sigma)
        s = float(n.std()) or 1.0
        n *= 1.0 / s
    return n * amp


def _colour(rng, base, spread=20.0):
    return np.clip(np.asarray(base, np.float32) + rng.normal(0, spread, 3), 5, 250).astype(np.float32)


class _Canvas:
    """A metric canvas (1 cm per pixel, BGR float32): x to the right, z up,
    z = 0 at the bottom row."""

    def __init__(self, width_m: float, height_m: float, colour, rng):
        self.h = int(math.ceil(height_m / SPRITE_RES))
        self.w = int(math.ceil(width_m / SPRITE_RES))
        self.img = np.empty((self.h, self.w, 3), np.float32)
        self.img[:] = colour
        self.rng = rng

    def _box(self, x0, z0, x1, z1):
        c0 = int(round(x0 / SPRITE_RES)); c1 = int(round(x1 / SPRITE_RES))
        r0 = int(round(self.h - z1 / SPRITE_RES)); r1 = int(round(self.h - z0 / SPRITE_RES))
        return max(r0, 0), min(r1, self.h), max(c0, 0), min(c1, self.w)

    def rect(self, x0, z0, x1, z1, colour, grain=0.0, grain_sigma=(1.0, 1.0)):
        r0, r1, c0, c1 = self._box(x0, z0, x1, z1)
        if r1 <= r0 or c1 <= c0:
            return
        col = np.asarray(colour, np.float32)
        if grain > 0:
            n = self.rng.standard_normal((r1 - r0, c1 - c0)).astype(np.float32)
            n = cv2.GaussianBlur(n, (0, 0), sigmaX=grain_sigma[0], sigmaY=grain_sigma[1])
            n *= grain / (float(n.std()) or 1.0)
            self.img[r0:r1, c0:c1] = col * (1.0 + n[..., None])
        else:
            self.img[r0:r1, c0:c1] = col

    def circle(self, x, z, r, colour):
        cv2.circle(self.img, (int(round(x / SPRITE_RES)), int(round(self.h - z / SPRITE_RES))),
                   max(1, int(round(r / SPRITE_RES))), tuple(float(c) for c in colour), -1, cv2.LINE_AA)

    def frame(self, x0, z0, x1, z1, t, colour):
        self.rect(x0, z0, x1, z0 + t, colour)
        self.rect(x0, z1 - t, x1, z1, colour)
        self.rect(x0, z0, x0 + t, z1, colour)
        self.rect(x1 - t, z0, x1, z1, colour)


# Wall items: each draws itself at position x (left edge) on a wall canvas.

def _door(c, x, rng, wall):
    w, h = 0.9, 2.05
    wood = rng.random() < 0.5
    leaf = _colour(rng, (60, 100, 150) if wood else (215, 215, 210), 15)
    trim = _colour(rng, (230, 230, 228), 5)
    c.rect(x - 0.07, 0, x + w + 0.07, h + 0.07, trim)
    c.rect(x, 0, x + w, h, leaf, grain=0.06 if wood else 0.02, grain_sigma=(0.6, 12.0))
    shade = leaf * 0.82
    for (z0, z1) in ((0.2, 0.95), (1.1, 1.9)):
        c.frame(x + 0.12, z0, x + w - 0.12, z1, 0.025, shade)
    knob_x = x + (w - 0.09 if rng.random() < 0.5 else 0.09)
    c.circle(knob_x, 1.0, 0.03, (60, 140, 170))
    c.rect(knob_x - 0.012, 1.04, knob_x + 0.012, 1.12, (60, 120, 150))
    sx = x + w + 0.22 if knob_x > x + w / 2 else x - 0.30
    c.rect(sx, 1.0, sx + 0.08, 1.1, (235, 235, 235))        # light switch
    return w


def _window(c, x, rng, wall):
    w = float(rng.uniform(1.0, 1.8)); sill = float(rng.uniform(0.85, 0.95)); h = float(rng.uniform(1.2, 1.45))
    frame = _colour(rng, (238, 238, 236), 4)
    # curtains, left and right
    cur = _colour(rng, rng.choice([(70, 90, 160), (140, 120, 80), (90, 140, 100), (180, 180, 190)]), 15)
    cw = float(rng.uniform(0.25, 0.4))
    for cx0 in (x - cw - 0.05, x + w + 0.05):
        c.rect(cx0, sill - 0.15, cx0 + cw, sill + h + 0.2, cur, grain=0.15, grain_sigma=(2.5, 40.0))
    c.rect(x, sill, x + w, sill + h, frame)
    panes = 2 if w < 1.4 else 3
    pw = (w - 0.05 * (panes + 1)) / panes
    for k in range(panes):
        px0 = x + 0.05 + k * (pw + 0.05)
        r0, r1, c0, c1 = c._box(px0, sill + 0.05, px0 + pw, sill + h - 0.05)
        if r1 <= r0 or c1 <= c0:
            continue
        rows = np.linspace(0.0, 1.0, r1 - r0, dtype=np.float32)[:, None, None]
        sky = np.array([250, 235, 215], np.float32) * (1 - rows) + np.array([235, 230, 220], np.float32) * rows
        out = np.broadcast_to(sky, (r1 - r0, c1 - c0, 3)).copy()
        trees = _noise(rng, (r1 - r0, c1 - c0), 6.0)
        mask = (trees + 2.2 * rows[..., 0] - 1.3) > 0
        out[mask] = np.array([60, 120, 80], np.float32) * (1 + 0.15 * trees[mask, None])
        c.img[r0:r1, c0:c1] = out
        c.rect(px0 + pw / 2 - 0.012, sill + 0.05, px0 + pw / 2 + 0.012, sill + h - 0.05, frame)   # muntin
    c.rect(x - 0.06, sill - 0.05, x + w + 0.06, sill, frame * 0.95)        # sill
    if rng.random() < 0.7:                                                  # radiator
        rw = min(w, 1.0); rx = x + (w - rw) / 2
        c.rect(rx, 0.15, rx + rw, 0.65, (225, 225, 225))
        for k in range(int(rw / 0.06)):
            fx = rx + 0.02 + k * 0.06
            c.rect(fx, 0.18, fx + 0.015, 0.62, (190, 190, 190))
    return w


def _shelf(c, x, rng, wall):
    w = float(rng.uniform(0.8, 1.2)); h = float(rng.uniform(1.8, 2.1))
    wood = _colour(rng, (50, 90, 130), 20)
    c.rect(x, 0, x + w, h, wood * 0.55)
    t = 0.025
    n = int(rng.integers(4, 7))
    step = (h - 0.1) / n
    for k in range(n):
        z0 = 0.08 + k * step
        bx = x + t
        while bx < x + w - t - 0.02:
            bw = float(rng.uniform(0.018, 0.055))
            if rng.random() < 0.08:
                bx += float(rng.uniform(0.05, 0.15))
                continue
            bh = float(rng.uniform(0.55, 0.9)) * (step - t)
            col = rng.uniform(30, 220, 3)
            c.rect(bx, z0 + t, min(bx + bw, x + w - t), z0 + t + bh, col, grain=0.05)
            bx += bw + 0.003
        c.rect(x, z0, x + w, z0 + t, wood, grain=0.08, grain_sigma=(8.0, 0.5))
    c.rect(x, 0, x + t, h, wood, grain=0.08, grain_sigma=(0.5, 8.0))
    c.rect(x + w - t, 0, x + w, h, wood, grain=0.08, grain_sigma=(0.5, 8.0))
    c.rect(x, h - t, x + w, h, wood)
    return w


def _cabinet(c, x, rng, wall):
    w = float(rng.uniform(0.8, 1.3)); h = float(rng.uniform(0.8, 0.95))
    body = _colour(rng, rng.choice([(200, 200, 198), (60, 100, 140), (110, 110, 115)]), 12)
    c.rect(x, 0.05, x + w, h, body, grain=0.03)
    c.rect(x - 0.02, h, x + w + 0.02, h + 0.03, body * 0.8)
    c.rect(x + 0.02, 0, x + w - 0.02, 0.05, body * 0.4)
    c.rect(x + w / 2 - 0.004, 0.08, x + w / 2 + 0.004, h - 0.03, body * 0.6)
    for hx in (x + w / 2 - 0.06, x + w / 2 + 0.045):
        c.rect(hx, h - 0.3, hx + 0.015, h - 0.12, (40, 40, 40))
    if rng.random() < 0.5:                                                  # a television
        tw = min(w - 0.1, float(rng.uniform(0.7, 1.0)))
        tx = x + (w - tw) / 2
        c.rect(tx + tw / 2 - 0.1, h + 0.03, tx + tw / 2 + 0.1, h + 0.07, (30, 30, 30))
        c.rect(tx, h + 0.07, tx + tw, h + 0.07 + 0.56 * tw, (25, 25, 28))
        c.rect(tx + 0.015, h + 0.085, tx + tw - 0.015, h + 0.055 + 0.56 * tw, (45, 40, 38), grain=0.1)
    elif rng.random() < 0.6:                                                # a plant
        pot = _colour(rng, (60, 80, 160), 15)
        px = x + float(rng.uniform(0.2, w - 0.2))
        c.rect(px - 0.1, h + 0.03, px + 0.1, h + 0.25, pot)
        for _ in range(25):
            c.circle(px + float(rng.normal(0, 0.1)), h + 0.35 + float(rng.normal(0, 0.12)),
                     float(rng.uniform(0.03, 0.07)), _colour(rng, (50, 130, 60), 20))
    return w


def _desk(c, x, rng, wall):
    w = float(rng.uniform(1.2, 1.6))
    top = _colour(rng, (120, 150, 170), 20)
    c.rect(x, 0.72, x + w, 0.76, top, grain=0.05, grain_sigma=(10.0, 0.5))
    for lx in (x + 0.03, x + w - 0.07):
        c.rect(lx, 0, lx + 0.04, 0.72, top * 0.6)
    mw = float(rng.uniform(0.45, 0.6)); mx = x + w / 2 - mw / 2 + float(rng.uniform(-0.15, 0.15))
    c.rect(mx + mw / 2 - 0.03, 0.76, mx + mw / 2 + 0.03, 0.88, (30, 30, 30))
    c.rect(mx, 0.88, mx + mw, 0.88 + 0.6 * mw, (20, 20, 22))
    c.rect(mx + 0.012, 0.892, mx + mw - 0.012, 0.868 + 0.6 * mw, (110, 90, 70), grain=0.2, grain_sigma=(3, 3))
    chx = x + w / 2 + float(rng.uniform(-0.3, 0.3))
    seat = _colour(rng, (40, 40, 45), 10)
    c.rect(chx - 0.22, 0.42, chx + 0.22, 0.48, seat)
    c.rect(chx - 0.2, 0.48, chx + 0.2, 1.0, seat * 1.2, grain=0.05)
    c.rect(chx - 0.02, 0.1, chx + 0.02, 0.42, (60, 60, 60))
    c.rect(chx - 0.25, 0.05, chx + 0.25, 0.09, (60, 60, 60))
    return w


def _sofa(c, x, rng, wall):
    w = float(rng.uniform(1.8, 2.3))
    cloth = _colour(rng, rng.choice([(80, 70, 60), (120, 60, 50), (60, 90, 60), (150, 150, 155)]), 15)
    c.rect(x, 0.1, x + w, 0.85, cloth * 0.85, grain=0.06)
    c.rect(x, 0.1, x + 0.18, 0.62, cloth * 0.75, grain=0.06)
    c.rect(x + w - 0.18, 0.1, x + w, 0.62, cloth * 0.75, grain=0.06)
    n = 2 if w < 2.0 else 3
    cw = (w - 0.36) / n
    for k in range(n):
        c.rect(x + 0.18 + k * cw + 0.01, 0.42, x + 0.18 + (k + 1) * cw - 0.01, 0.52, cloth, grain=0.05)
    for lx in (x + 0.05, x + w - 0.09):
        c.rect(lx, 0, lx + 0.04, 0.1, (30, 30, 30))
    return w


def _picture(c, x, rng, wall):
    w = float(rng.uniform(0.4, 0.9)); h = w * float(rng.uniform(0.6, 1.3)); z0 = float(rng.uniform(1.25, 1.6))
    c.rect(x, z0, x + w, z0 + h, _colour(rng, (40, 50, 60), 20))
    r0, r1, c0, c1 = c._box(x + 0.03, z0 + 0.03, x + w - 0.03, z0 + h - 0.03)
    if r1 > r0 and c1 > c0:
        art = np.stack([_noise(rng, (r1 - r0, c1 - c0), float(rng.uniform(2, 12))) for _ in range(3)], -1)
        c.img[r0:r1, c0:c1] = np.clip(rng.uniform(60, 190, 3) + 45 * art, 0, 255)
    return w


def _whiteboard(c, x, rng, wall):
    w = float(rng.uniform(1.2, 1.8))
    c.rect(x, 0.9, x + w, 2.0, (200, 200, 200))
    c.rect(x + 0.02, 0.92, x + w - 0.02, 1.98, (240, 242, 242))
    for _ in range(int(rng.integers(4, 10))):
        sx = x + float(rng.uniform(0.1, w - 0.5)); sz = float(rng.uniform(1.1, 1.9))
        c.rect(sx, sz, sx + float(rng.uniform(0.1, 0.4)), sz + 0.015, rng.choice([(160, 60, 40), (40, 40, 170), (40, 40, 40)]))
    c.rect(x, 0.88, x + w, 0.9, (150, 150, 150))
    return w


_ITEMS = {"door": _door, "window": _window, "shelf": _shelf, "cabinet": _cabinet, "desk": _desk,
          "sofa": _sofa, "picture": _picture, "whiteboard": _whiteboard}
_ITEM_P = {"shelf": 3, "cabinet": 3, "desk": 2, "sofa": 1.5, "picture": 2.5, "whiteboard": 1, "window": 2, "door": 0.7}


@dataclass
class Room:
    """A rectangular room around the camera: ``depth`` (along bearing 0) and
    ``width`` (along bearing 90) in metres, the camera at ``offset`` (x, y)
    from the room's centre, ``ceiling`` height. ``Room.generate(seed)`` picks
    them; the furniture is generated from the simulation's seed."""

    depth: float = 9.0
    width: float = 8.0
    offset: tuple[float, float] = (0.0, 0.0)
    ceiling: float = 2.7

    @classmethod
    def generate(cls, seed: int = 0) -> "Room":
        rng = np.random.default_rng([seed, 10])
        return cls(depth=float(rng.uniform(8.0, 10.0)), width=float(rng.uniform(7.0, 9.0)),
                   offset=(float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-0.4, 0.4))),
                   ceiling=float(rng.uniform(2.6, 2.9)))

    def bounds(self) -> tuple[float, float, float, float]:
        """(x_back, x_front, y_left, y_right) relative to the camera (x_back, y_left < 0)."""
        ox, oy = self.offset
        return (-self.depth / 2 - ox, self.depth / 2 - ox, -self.width / 2 - oy, self.width / 2 - oy)

    def wall_distance(self, bearing) -> np.ndarray:
        """Horizontal distance from the camera to the wall along ``bearing`` (degrees)."""
        xb, xf, yl, yr = self.bounds()
        b = np.radians(np.asarray(bearing, np.float64))
        cb, sb = np.cos(b), np.sin(b)
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(cb > 1e-12, xf / cb, np.where(cb < -1e-12, xb / cb, np.inf))
            ty = np.where(sb > 1e-12, yr / sb, np.where(sb < -1e-12, yl / sb, np.inf))
        return np.minimum(tx, ty)


def _build_room(room: Room, cam_height: float, rng) -> tuple[np.ndarray, list[dict]]:
    """The room's environment map (float32 ENV_H x ENV_W x 3) and its item list."""
    xb, xf, yl, yr = room.bounds()
    Wy, Wx = yr - yl, xf - xb
    lengths = [Wy, Wx, Wy, Wx]                 # front, right, back, left (clockwise from above)
    Hc = room.ceiling
    paint = _colour(rng, rng.choice([(200, 205, 210), (180, 200, 215), (205, 200, 185), (190, 205, 195)]), 8)
    walls, items = [], []
    door_wall = int(rng.integers(4)); window_wall = (door_wall + int(rng.integers(1, 4))) % 4
    kinds = list(_ITEM_P); weights = np.array([_ITEM_P[k] for k in kinds], float); weights /= weights.sum()
    for k, L in enumerate(lengths):
        c = _Canvas(L, Hc, paint * float(rng.uniform(0.88, 1.04)), rng)
        c.img *= 1.0 + 0.03 * _noise(rng, (c.h, c.w), 25.0)[..., None] + 0.015 * _noise(rng, (c.h, c.w), 1.0)[..., None]
        x = float(rng.uniform(0.3, 0.9))
        forced = ["door"] if k == door_wall else []
        if k == window_wall:
            forced.append("window")
        while x < L - 0.5:
            kind = forced.pop(0) if forced else str(rng.choice(kinds, p=weights))
            fn = _ITEMS[kind]
            seed_item = int(rng.integers(1 << 62))
            probe = _Canvas(3.0, Hc, paint, np.random.default_rng(0))    # measure the width first
            w = fn(probe, 0.5, np.random.default_rng(seed_item), k)
            if x + w + 0.45 > L:
                if kind in ("door", "window") and w < L - 0.9:
                    x = max(0.45, L - 0.45 - w)
                else:
                    break
            fn(c, x, np.random.default_rng(seed_item), k)
            items.append({"kind": kind, "wall": k, "s": x, "width": w})
            x += w + float(rng.uniform(0.25, 1.2))
        c.rect(0, 0, L, 0.08, paint * 0.7)                          # skirting board
        c.rect(0, Hc - 0.04, L, Hc, paint * 1.05)                   # cornice
        for _ in range(int(rng.integers(0, 3))):                    # sockets
            sx = float(rng.uniform(0.2, L - 0.2))
            c.rect(sx, 0.28, sx + 0.08, 0.36, (238, 238, 238))
        c.img[:, :2] *= 0.75                                         # the corner
        walls.append(c.img)
    strip = np.concatenate(walls, axis=1)
    strip = np.asarray(cv2.GaussianBlur(strip, (0, 0), 0.6), np.float32)
    starts = np.cumsum([0.0] + lengths[:-1])

    # floor and ceiling canvases over the room's rectangle (column = y - yl, row = xf - x)
    fw, fh = int(math.ceil(Wy / SPRITE_RES)), int(math.ceil(Wx / SPRITE_RES))
    wood = rng.random() < 0.6
    if wood:
        plank = _colour(rng, (70, 110, 150), 15)
        floor = np.empty((fh, fw, 3), np.float32); floor[:] = plank
        pw = int(round(0.15 / SPRITE_RES))
        var = 1.0 + 0.08 * rng.standard_normal(fw // pw + 1).astype(np.float32)
        floor *= np.repeat(var, pw)[:fw][None, :, None]
        floor *= 1.0 + 0.06 * _noise(rng, (fh, fw), 0.0)[..., None]
        floor = np.asarray(cv2.GaussianBlur(floor, (0, 0), sigmaX=0.5, sigmaY=6.0), np.float32)
        floor[:, ::pw] *= 0.75
    else:
        tile = _colour(rng, (150, 150, 150), 25)
        floor = np.empty((fh, fw, 3), np.float32); floor[:] = tile
        floor *= 1.0 + 0.05 * _noise(rng, (fh, fw), 2.0)[..., None]
        tp = int(round(0.4 / SPRITE_RES))
        floor[:, ::tp] *= 0.55; floor[::tp, :] *= 0.55
    if rng.random() < 0.6:                                           # a rug with a symmetric border
        rw, rh = int(rng.integers(150, 250)), int(rng.integers(100, 200))
        r0, c0 = int(rng.integers(0, max(1, fh - rh))), int(rng.integers(0, max(1, fw - rw)))
        rc = _colour(rng, (60, 60, 140), 30)
        floor[r0:r0 + rh, c0:c0 + rw] = rc
        floor[r0 + 10:r0 + rh - 10, c0 + 10:c0 + rw - 10] = rc * 1.5
        floor[r0 + 20:r0 + rh - 20, c0 + 20:c0 + rw - 20] = rc
    floor = np.clip(floor, 0, 255)
    ceil = np.empty_like(floor); ceil[:] = 232.0
    ceil *= 1.0 + 0.02 * _noise(rng, (fh, fw), 15.0)[..., None]
    for _ in range(int(rng.integers(2, 5))):                         # light panels
        pr, pc = int(rng.integers(0, max(1, fh - 60))), int(rng.integers(0, max(1, fw - 120)))
        ceil[pr:pr + 60, pc:pc + 120] = 200.0
        ceil[pr + 4:pr + 56, pc + 4:pc + 116] = 250.0

    # per pixel of the map: which surface, where on it
    bcol = (np.arange(ENV_W) + 0.5) * RES - 180.0
    erow = E_MAX - (np.arange(ENV_H) + 0.5) * RES
    B, E = np.meshgrid(np.radians(bcol), np.radians(erow))
    cb, sb = np.cos(B), np.sin(B)
    D = room.wall_distance(np.degrees(B))
    Z = cam_height + D * np.tan(E)
    px, py = D * cb, D * sb
    # wall coordinate s (clockwise from above)
    s = np.where(np.isclose(px, xf), (py - yl),
        np.where(np.isclose(py, yr), starts[1] + (xf - px),
        np.where(np.isclose(px, xb), starts[2] + (yr - py), starts[3] + (px - xb))))
    wx = (s / SPRITE_RES - 0.5).astype(np.float32)
    wy = ((Hc - Z) / SPRITE_RES - 0.5).astype(np.float32)
    env = cv2.remap(strip, wx, wy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    with np.errstate(divide="ignore", invalid="ignore"):
        tE = np.tan(E)
        Df = np.where(tE < 0, cam_height / -tE, np.inf)
        Dc = np.where(tE > 0, (Hc - cam_height) / tE, np.inf)
    fx, fy = Df * cb, Df * sb
    fmx = np.nan_to_num((fy - yl) / SPRITE_RES - 0.5, nan=-10, posinf=-10, neginf=-10).astype(np.float32)
    fmy = np.nan_to_num((xf - fx) / SPRITE_RES - 0.5, nan=-10, posinf=-10, neginf=-10).astype(np.float32)
    f_img = cv2.remap(floor, fmx, fmy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    cx_, cy_ = Dc * cb, Dc * sb
    cmx = np.nan_to_num((cy_ - yl) / SPRITE_RES - 0.5, nan=-10, posinf=-10, neginf=-10).astype(np.float32)
    cmy = np.nan_to_num((xf - cx_) / SPRITE_RES - 0.5, nan=-10, posinf=-10, neginf=-10).astype(np.float32)
    c_img = cv2.remap(ceil, cmx, cmy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    env = np.where((Z < 0)[..., None], f_img, env)
    env = np.where((Z > Hc)[..., None], c_img, env)
    # soft shading: darker low on the walls and towards the far corners
    env *= (0.92 + 0.08 * np.clip((Z / Hc), 0, 1))[..., None].astype(np.float32)
    # the robot's top plate below about -50 degrees
    robot = E < math.radians(-50.0)
    plate = np.float32(70.0) * (1.0 + 0.05 * _noise(rng, env.shape[:2], 3.0))
    env = np.where(robot[..., None], plate[..., None] * np.array([1.0, 1.0, 1.05], np.float32), env)
    bolt = (np.abs(((np.degrees(B) + 180) % 45) - 22.5) < 0.6) & (np.abs(np.degrees(E) + 56) < 0.8)
    env[bolt] = 170.0
    for it in items:                                                 # item bearings, for reference
        s_mid = it["s"] + it["width"] / 2
        k = it["wall"]
        u = s_mid
        if k == 0:
            p = (xf, yl + u)
        elif k == 1:
            p = (xf - (u), yr)
        elif k == 2:
            p = (xb, yr - u)
        else:
            p = (xb + u, yl)
        it["bearing"] = float(_wrap(math.degrees(math.atan2(p[1], p[0]))))
        it["distance"] = float(math.hypot(*p))
        it["s"] += starts[k]
    return np.clip(env, 0, 255).astype(np.float32), items


# ----------------------------------------------------------------------------- people and props

class _Sprite:
    """A flat figure (billboard) facing the camera, drawn at 1 cm per pixel:
    premultiplied BGRA float32, x = 0 (the figure's axis) at the middle column,
    z = 0 (the floor) at the bottom edge."""

    def __init__(self, bgra: np.ndarray, top: float):
        self.bgra = bgra
        self.top = top
        self.half = bgra.shape[1] * SPRITE_RES / 2


def _composite(env: np.ndarray, sprite: _Sprite, bearing: float, distance: float,
               cam_height: float) -> tuple[int, int, int, int] | None:
    """Draws `sprite` into the (padded, uint8 or float) map at `bearing`, `distance`.
    A 4-channel (float, premultiplied BGRA) map gets the alpha too (a layer to
    put over a still). Returns the rows r0..r1 and unwrapped columns c0..c1
    (column c is map column ``c % ENV_W + PAD``) it touched, None if nothing."""
    half = math.degrees(math.atan(sprite.half / distance))
    c0 = int(math.floor((bearing - half + 180.0) / RES - 0.5))
    c1 = int(math.ceil((bearing + half + 180.0) / RES - 0.5)) + 1
    cols = np.arange(c0, c1)
    alpha = np.radians((cols + 0.5) * RES - 180.0 - bearing)
    x = distance * np.tan(alpha)
    r = distance / np.cos(alpha)
    e_hi = math.degrees(math.atan2(sprite.top - cam_height, distance))
    e_lo = math.degrees(math.atan2(-cam_height, distance))
    r0 = max(0, int(math.floor((E_MAX - e_hi) / RES - 0.5)))
    r1 = min(ENV_H, int(math.ceil((E_MAX - e_lo) / RES - 0.5)) + 1)
    if r1 <= r0:
        return None
    e = np.radians(E_MAX - (np.arange(r0, r1) + 0.5) * RES)
    z = cam_height + r[None, :] * np.tan(e)[:, None]
    mx = np.broadcast_to(((x + sprite.half) / SPRITE_RES - 0.5)[None, :], z.shape).astype(np.float32)
    my = ((sprite.top - z) / SPRITE_RES - 0.5).astype(np.float32)
    patch = cv2.remap(sprite.bgra, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    a = patch[..., 3:4]
    dst_cols: slice | np.ndarray = slice(c0 + PAD, c1 + PAD) if 0 <= c0 and c1 <= ENV_W else (cols % ENV_W) + PAD
    dst = env[r0:r1, dst_cols].astype(np.float32)
    if env.shape[2] == 4:
        out = patch + (1.0 - a) * dst
    else:
        out = patch[..., :3] + (1.0 - a) * dst
    if env.dtype == np.uint8:
        out = np.clip(out + 0.5, 0, 255).astype(np.uint8)
    env[r0:r1, dst_cols] = out
    return r0, r1, c0, c1


def _finish_sprite(labels: np.ndarray, palette: dict, textures: dict, top: float, shade_w: float) -> _Sprite:
    """Supersampled label image -> premultiplied BGRA sprite at 1 cm."""
    h, w = labels.shape
    col = np.zeros((h, w, 3), np.float32)
    for lab, rgb in palette.items():
        m = labels == lab
        if m.any():
            t = textures.get(lab)
            col[m] = rgb * (1.0 + t[m][:, None]) if t is not None else rgb
    xs = (np.arange(w) + 0.5) / w * 2 - 1                    # -1..1 over the sprite
    xm = np.clip(np.abs(xs) * (w * SPRITE_RES / 4) / max(shade_w / 2, 1e-3), 0, 1)
    col *= (1.0 - 0.22 * xm ** 2)[None, :, None].astype(np.float32)   # round body: darker sides
    a = (labels > 0).astype(np.float32)
    pm = np.concatenate([col * a[..., None], a[..., None]], axis=-1)
    small = cv2.resize(pm, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
    return _Sprite(np.ascontiguousarray(small, dtype=np.float32), top)


def _person_sprites(rng, height: float, width: float) -> list[_Sprite]:
    """N_PHASES sprites of one person (walking phases); the look is drawn from rng."""
    ss = 2
    scale = ss / SPRITE_RES                                  # pixels per metre, supersampled
    SW = max(1.0, width + 0.4)
    top = height + 0.03
    W = int(round(SW * scale)); H = int(round(top * scale))
    X = lambda x: int(round((x + SW / 2) * scale))
    Z = lambda z: int(round((top - z) * scale))
    skin = _colour(rng, rng.choice([(150, 180, 220), (110, 140, 190), (70, 95, 140), (50, 70, 100)]), 10)
    hair = _colour(rng, rng.choice([(20, 25, 30), (40, 60, 90), (30, 40, 50), (150, 170, 190)]), 10)
    shirt = rng.uniform(30, 230, 3).astype(np.float32)
    trousers = _colour(rng, rng.choice([(120, 70, 40), (40, 40, 40), (100, 120, 130), (60, 90, 110)]), 15)
    shoes = _colour(rng, (30, 30, 35), 10)
    logo = rng.uniform(20, 240, 3).astype(np.float32)
    bag = _colour(rng, rng.choice([(30, 60, 90), (20, 20, 20), (60, 40, 120)]), 10)
    palette = {1: skin, 2: hair, 3: shirt, 4: trousers, 5: shoes, 6: bag, 7: logo, 8: np.array([30, 30, 30], np.float32)}
    tex = {3: 0.06 * _noise(rng, (H, W), 1.5), 4: 0.08 * _noise(rng, (H, W), 0.0),
           6: 0.05 * _noise(rng, (H, W), 2.0), 2: 0.1 * _noise(rng, (H, W), 1.0)}
    if rng.random() < 0.4:                                  # horizontal stripes (symmetric)
        period = float(rng.uniform(0.04, 0.1)) * scale
        tex[3] = tex[3] + 0.25 * (np.sin(np.arange(H) * 2 * np.pi / period) > 0)[:, None].astype(np.float32)
    has_bag = rng.random() < 0.5
    bag_side = 1 if rng.random() < 0.5 else -1
    logo_x = float(rng.choice([-1, 1])) * float(rng.uniform(0.05, 0.1))
    arm = 0.085
    ws = width / 2 - arm                                     # half width of the torso at the shoulders
    zs = height - 0.26                                       # shoulders
    zh = 0.52 * height                                       # hips
    zhand = 0.43 * height
    sprites = []
    for k in range(N_PHASES):
        ph = 2 * math.pi * k / N_PHASES
        lab = np.zeros((H, W), np.uint8)
        poly = lambda pts, v: cv2.fillPoly(lab, [np.array([(X(x), Z(z)) for x, z in pts], np.int32)], int(v))
        for side in (-1, 1):                                 # legs: the lifted foot swings
            lift = 0.07 * max(0.0, side * math.sin(ph))
            zf = 0.07 + lift
            poly([(0.0, zh + 0.02), (side * 0.88 * ws, zh + 0.02), (side * 0.15, zf), (side * 0.035, zf),
                  (side * 0.006, zh - 0.1), (0.0, zh - 0.1)], 4)
            cv2.ellipse(lab, (X(side * 0.095), Z(zf - 0.035)), (int(0.075 * scale), int(0.04 * scale)), 0, 0, 360, 5, -1)
        poly([(-ws + 0.03, zs + 0.03), (ws - 0.03, zs + 0.03), (ws, zs - 0.05), (0.88 * ws, zh - 0.05),
              (-0.88 * ws, zh - 0.05), (-ws, zs - 0.05)], 3)
        poly([(-0.04, zs + 0.06), (0.04, zs + 0.06), (0.04, zs), (-0.04, zs)], 1)      # neck
        for side in (-1, 1):                                 # arms: swing changes their apparent length
            zhd = zhand + 0.06 * max(0.0, -side * math.sin(ph))
            poly([(side * (ws - 0.02), zs + 0.02), (side * (ws + arm - 0.005), zs - 0.05),
                  (side * (ws + arm - 0.01), zhd + 0.08), (side * (ws + 0.005), zhd + 0.08)], 3)
            cv2.ellipse(lab, (X(side * (ws + arm / 2)), Z(zhd + 0.04)), (int(0.04 * scale), int(0.055 * scale)),
                        0, 0, 360, 1, -1)
        cv2.ellipse(lab, (X(0), Z(height - 0.115)), (int(0.085 * scale), int(0.115 * scale)), 0, 0, 360, 2, -1)
        cv2.ellipse(lab, (X(0), Z(height - 0.13)), (int(0.075 * scale), int(0.095 * scale)), 0, 0, 360, 1, -1)
        for side in (-1, 1):
            cv2.circle(lab, (X(side * 0.03), Z(height - 0.11)), int(0.011 * scale), 8, -1)
        cv2.rectangle(lab, (X(logo_x - 0.035), Z(zs - 0.06)), (X(logo_x + 0.035), Z(zs - 0.12)), 7, -1)
        if has_bag:
            bx = bag_side * (ws + arm * 0.3)
            poly([(bx - 0.09, zh + 0.12), (bx + 0.09, zh + 0.12), (bx + 0.09, zh - 0.12), (bx - 0.09, zh - 0.12)], 6)
            cv2.line(lab, (X(bx), Z(zh + 0.12)), (X(-bag_side * ws * 0.6), Z(zs + 0.02)), 6, max(1, int(0.02 * scale)))
        sprites.append(_finish_sprite(lab, palette, tex, top, width))
    return sprites


def _prop_sprite(kind: str, rng, height: float, width: float) -> _Sprite:
    """A strongly symmetric static object: 'vase' (an amphora on a pedestal),
    'column' or 'lamp' (a standard lamp)."""
    ss = 2
    scale = ss / SPRITE_RES
    SW = width + 0.2
    top = height + 0.02
    W = int(round(SW * scale)); H = int(round(top * scale))
    zz, xx = np.meshgrid(top - (np.arange(H) + 0.5) / scale, np.abs((np.arange(W) + 0.5) / scale - SW / 2),
                         indexing="ij")
    lab = np.zeros((H, W), np.uint8)
    c1 = _colour(rng, (90, 130, 180), 30); c2 = _colour(rng, (40, 60, 110), 20); c3 = _colour(rng, (220, 220, 215), 10)
    if kind == "vase":
        ped = height * 0.35
        lab[(zz < ped) & (xx < width * 0.3)] = 3
        lab[(zz < ped) & (zz > ped - 0.04) & (xx < width * 0.36)] = 3
        u = np.clip((zz - ped) / (height - ped), 0, 1)
        prof = width / 2 * (0.35 + 0.65 * np.sin(np.pi * np.clip(u * 1.1, 0, 1)) ** 1.5)
        prof = np.where(u > 0.85, width * 0.2, prof)
        body = (zz >= ped) & (xx < prof)
        lab[body] = 1
        bands = body & ((np.floor(u * 9) % 2) == 0)
        lab[bands] = 2
    elif kind == "column":
        lab[xx < width * 0.35] = 3
        lab[((zz < 0.12) | (zz > height - 0.12)) & (xx < width / 2)] = 2
        lab[(xx < width * 0.35) & (np.abs(((xx / (width * 0.35) * 5) % 1) - 0.5) < 0.12)] = 1
    else:  # a standard lamp
        lab[(zz < 0.04) & (xx < width * 0.3)] = 2
        lab[(xx < 0.015)] = 2
        shade = (zz > height - 0.35) & (xx < width / 2 * (0.6 + 0.4 * (height - zz) / 0.35))
        lab[shade] = 1
        lab[zz > height] = 0
    lab[zz > height] = 0
    palette = {1: c1, 2: c2, 3: c3}
    tex = {1: 0.04 * _noise(rng, (H, W), 2.0), 3: 0.04 * _noise(rng, (H, W), 1.0)}
    return _finish_sprite(lab, palette, tex, top, width)


@dataclass
class Person:
    """A person walking through the room.

    ``path``: keyframes ``(time s, bearing deg, distance m)``, linearly
    interpolated (bearings are not wrapped, so 100 -> 370 walks 270 degrees
    clockwise through the seam), held before the first and after the last.
    The person is in the room for ``enter <= t < leave`` (None: always).
    ``height`` and ``width`` (full width at the shoulders, arms included) in
    metres; the angular width in the ground truth is ``2 atan(width / 2d)``.
    ``look`` seeds the clothes and the asymmetries (a logo off the axis, a bag
    on one side, the swing of arms and legs); None: from the simulation's seed
    and the person's index.
    """

    path: Sequence[tuple[float, float, float]] = ((0.0, 0.0, 2.5),)
    height: float = 1.75
    width: float = 0.5
    enter: float | None = None
    leave: float | None = None
    look: int | None = None

    @classmethod
    def walking(cls, bearing: float, distance: float, speed: float = 20.0, radial_speed: float = 0.0,
                start: float = 0.0, duration: float = 3600.0, **kwargs) -> "Person":
        """Walking round the camera from ``bearing`` at ``speed`` degrees per second
        (positive: increasing bearing) and ``radial_speed`` metres per second,
        from time ``start`` for ``duration`` seconds (then standing)."""
        end_d = max(0.5, distance + radial_speed * duration)
        return cls(path=((start, bearing, distance), (start + duration, bearing + speed * duration, end_d)), **kwargs)

    @classmethod
    def standing(cls, bearing: float, distance: float, **kwargs) -> "Person":
        return cls(path=((0.0, bearing, distance),), **kwargs)

    @classmethod
    def line(cls, start: tuple[float, float], end: tuple[float, float], t0: float, t1: float,
             step: float = 0.05, **kwargs) -> "Person":
        """Walking in a straight line between two floor points (x, y) in metres
        (see the module's world coordinates) from time t0 to t1."""
        n = max(2, int(math.ceil((t1 - t0) / step)) + 1)
        ts = np.linspace(t0, t1, n)
        xs = np.linspace(start[0], end[0], n); ys = np.linspace(start[1], end[1], n)
        b = np.degrees(np.unwrap(np.arctan2(ys, xs)))
        d = np.hypot(xs, ys)
        return cls(path=tuple((float(t), float(bb), float(dd)) for t, bb, dd in zip(ts, b, d)), **kwargs)

    def state(self, t: float) -> tuple[float, float]:
        """(bearing wrapped into [-180, 180), distance) at time t."""
        p = np.asarray(self.path, np.float64).reshape(-1, 3)
        if len(p) == 1:
            return float(_wrap(p[0, 1])), float(p[0, 2])
        order = np.argsort(p[:, 0], kind="stable")
        p = p[order]
        return float(_wrap(np.interp(t, p[:, 0], p[:, 1]))), float(np.interp(t, p[:, 0], p[:, 2]))

    def present(self, t: float) -> bool:
        return (self.enter is None or t >= self.enter - _EPS) and (self.leave is None or t < self.leave - _EPS)


@dataclass
class Prop:
    """A static, strongly symmetric object standing in the room (part of the
    background, not in the ground truth): ``kind`` 'vase', 'column' or 'lamp'."""

    bearing: float
    distance: float
    kind: str = "vase"
    height: float = 1.4
    width: float = 0.5


# ----------------------------------------------------------------------------- lighting

@dataclass
class Dimming:
    """The room light (not the lamps) goes to ``gain`` from time ``start``,
    linearly over ``duration`` seconds. Events ``dim_start@gain`` and
    ``dim_end@gain`` (the same frame when duration is 0)."""

    gain: float = 0.5
    start: float = 4.0
    duration: float = 0.0


@dataclass
class Lamp:
    """A lamp at ``bearing`` switched on at ``on`` and off at ``off`` (None:
    stays on): the light in its sector rises by ``gain`` times the room light
    at its centre, falling off as a Gaussian of ``spread`` degrees in bearing;
    ``colour`` (B, G, R) multiplies it (default warm); ``glow`` draws the lamp
    itself as a bright spot at ``elevation``. Events ``lamp_on@bearing``,
    ``lamp_off@bearing``."""

    bearing: float = 90.0
    on: float = 4.0
    off: float | None = None
    gain: float = 0.8
    spread: float = 30.0
    elevation: float = 15.0
    colour: tuple[float, float, float] = (0.8, 0.95, 1.15)
    glow: bool = True


@dataclass
class Flicker:
    """Mains flicker from ``start`` to ``end`` (None: to the end): the light
    varies by up to ``depth`` (relative) at ``frequency`` Hz, sampled at the
    frame times with a random phase jitter (``jitter`` of a period) per frame,
    so at 15 fps 100 Hz aliases into a few Hz. ``bearing`` None: all the room
    light (it enters ``Frame.gain``); a bearing: only the sector around it
    (Gaussian of ``spread`` degrees), a flickering lamp. Events
    ``flicker_start`` / ``flicker_end`` (``@bearing`` for a sector)."""

    depth: float = 0.3
    frequency: float = 100.0
    start: float = 2.0
    end: float | None = None
    bearing: float | None = None
    spread: float = 30.0
    jitter: float = 0.15


@dataclass
class Drift:
    """Slow daylight drift from ``start`` to ``end`` (None: the end of the
    run): the room light goes smoothly to ``gain`` and its colour by the
    (B, G, R) factors ``colour``. Events ``drift_start`` / ``drift_end``."""

    gain: float = 0.6
    start: float = 0.0
    end: float | None = None
    colour: tuple[float, float, float] = (0.9, 1.0, 1.1)


@dataclass
class ExposureJump:
    """The camera's auto exposure changes its gain by the factor ``gain`` at
    ``time`` (everything, lamps included). Event ``exposure@gain``."""

    time: float = 4.0
    gain: float = 1.5


@dataclass
class Patch:
    """A moving shadow (``gain`` < 0) or sun patch (``gain`` > 0): a soft
    elliptical change of the light by the factor ``1 + gain`` at its centre,
    ``size`` = (bearing, elevation) standard deviations in degrees, centred at
    ``elevation`` and at ``bearing + speed * (t - start)``, from ``start`` to
    ``end``. Events ``shadow_on@b`` / ``shadow_off@b`` (``sun_...`` for
    gain > 0) with the bearing at that time."""

    bearing: float = 0.0
    speed: float = 10.0
    gain: float = -0.5
    elevation: float = -10.0
    size: tuple[float, float] = (12.0, 20.0)
    start: float = 0.0
    end: float | None = None


Lighting = Union[Dimming, Lamp, Flicker, Drift, ExposureJump, Patch]


def _bump(grid_b, grid_e, bearing, elevation, sb, se):
    """A Gaussian bump on the lighting grid (separable: grid_b[0] and grid_e[:, 0]
    are its bearings and elevations); elevation None: constant in elevation."""
    db = _wrap(grid_b[0] - bearing)
    out = np.exp(-0.5 * (db / sb) ** 2).astype(np.float32)[None, :]
    if elevation is None:
        return np.repeat(out, grid_e.shape[0], axis=0)
    ev = np.exp(-0.5 * ((grid_e[:, 0] - elevation) / se) ** 2).astype(np.float32)
    return ev[:, None] * out


# ----------------------------------------------------------------------------- ground truth

@dataclass
class PersonTruth:
    """One person in one frame: ``bearing`` of the figure's axis (degrees,
    -180..180), angular ``width`` (degrees), ``distance`` (m), ``present`` (in
    the room), ``occlusion`` (fraction of its angular width hidden by nearer
    people) and ``visible`` (present and occlusion < 0.5)."""

    id: int
    bearing: float
    width: float
    distance: float
    visible: bool
    present: bool = True
    occlusion: float = 0.0


@dataclass
class Frame:
    """A rendered frame: ``image`` (H x W x 3 uint8 BGR raw camera frame),
    ``people`` (one PersonTruth per person of the simulation, in order),
    ``gain`` (the global gain on the room light: exposure x dimming x drift x
    global flicker), ``events`` (the lighting events of this frame)."""

    index: int
    time: float
    image: np.ndarray
    people: list[PersonTruth]
    gain: float
    events: list[str]

    @property
    def empty(self) -> bool:
        """No person visible."""
        return not any(p.visible for p in self.people)


def _interval_cover(lo: float, hi: float, others: list[tuple[float, float]]) -> float:
    """Length of [lo, hi] covered by the union of `others` (all unwrapped near lo..hi)."""
    segs = []
    for a, b in others:
        for k in (-360.0, 0.0, 360.0):
            s, e = max(lo, a + k), min(hi, b + k)
            if e > s:
                segs.append((s, e))
    segs.sort()
    total, cur_s, cur_e = 0.0, 0.0, None
    for s, e in segs:
        if cur_e is None or s > cur_e:
            if cur_e is not None:
                total += cur_e - cur_s
            cur_s, cur_e = s, e
        else:
            cur_e = max(cur_e, e)
    if cur_e is not None:
        total += cur_e - cur_s
    return total


# ----------------------------------------------------------------------------- simulation

class Simulation:
    """A run of ``frames`` frames at ``fps`` of ``camera`` in a generated
    room with ``people``, ``props`` and ``lighting`` (see the module
    docstring). ``render(i)`` gives frame i (any order, always the same);
    iterating gives them all. ``room`` None: ``Room.generate(seed)``."""

    def __init__(self, camera: Camera | None = None, people: Sequence[Person] = (),
                 lighting: Sequence[Lighting] = (), frames: int = 120, fps: float = 15.0, seed: int = 0,
                 props: Sequence[Prop] = (), room: Room | None = None, name: str = "") -> None:
        if int(frames) < 0 or fps <= 0:
            raise ValueError(f"frames must be >= 0 and fps > 0, got frames={frames}, fps={fps}")
        if int(seed) < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed}")
        self.camera = camera if camera is not None else Camera()
        self.people = list(people)
        self.lighting = list(lighting)
        self.props = list(props)
        self.frames = int(frames)
        self.fps = float(fps)
        self.seed = int(seed)
        self.name = name
        self.room = room if room is not None else Room.generate(self.seed)
        cam = self.camera
        self._optics = _optics_for(cam)
        self._still: np.ndarray | None = None
        if isinstance(cam, StillCamera):
            # a real still: no room; props and people go over it as a layer
            self.items: list[dict] = []
            self._still = self._still_background()
            self._env = self._static = np.zeros((1, 1, 3), np.uint8)
        else:
            env, self.items = _room_env(self.room, cam.height, self.seed)
            env = env.copy()
            for k, prop in enumerate(self.props):
                sp = _prop_sprite(prop.kind, np.random.default_rng([self.seed, 4, k]), prop.height, prop.width)
                padded = _pad(env)
                _composite(padded, sp, float(_wrap(prop.bearing)), prop.distance, cam.height)
                env = padded[:, PAD:-PAD]
            self._env = _pad(np.clip(env + 0.5, 0, 255).astype(np.uint8))
            self._static = self._static_layers()
        self._sprites = []
        for k, p in enumerate(self.people):
            look = p.look if p.look is not None else None
            rng = np.random.default_rng([self.seed, 2, k] if look is None else [look, 2])
            self._sprites.append(_person_sprites(rng, p.height, p.width))
        self._people_states = self._track_people()
        # the lighting grid and the static parts of the lighting
        lb = (np.arange(-LPAD, L_W + LPAD) + 0.5) * LRES - 180.0
        le = E_MAX - (np.arange(L_H) + 0.5) * LRES
        self._lb, self._le = np.meshgrid(lb, le)
        self._light_static = []
        for L in self.lighting:
            if isinstance(L, Lamp):
                prof = _bump(self._lb, self._le, L.bearing, None, L.spread, 0)
                prof = prof * (0.55 + 0.45 * np.exp(-0.5 * ((self._le - L.elevation) / 25.0) ** 2)).astype(np.float32)
                if L.glow:
                    prof = prof + 6.0 * _bump(self._lb, self._le, L.bearing, L.elevation, 2.0, 2.0)
                self._light_static.append(prof[..., None] * np.asarray(L.colour, np.float32) * L.gain)
            elif isinstance(L, Flicker) and L.bearing is not None:
                self._light_static.append(_bump(self._lb, self._le, L.bearing, None, L.spread, 0))
            else:
                self._light_static.append(None)
        self._events = self._list_events()
        w, h = cam.image_size
        bank_rng = np.random.default_rng([self.seed, 3])
        # sensor noise: a bank of independent Gaussian samples; frame i takes the
        # h x w x 3 block starting at a random pixel (contiguous, no copy)
        self._bank = bank_rng.standard_normal((h * w * 3 * 3) // 2, dtype=np.float32)
        self._bank_offsets = (self._bank.size - h * w * 3) // 3
        self._field_cache: tuple = (None, None)

    # -- set-up helpers
    def _still_background(self) -> np.ndarray:
        """The still (float32) with the props drawn over it."""
        o = self._optics
        cam = self.camera
        assert isinstance(o, _StillOptics) and isinstance(cam, StillCamera) and cam.background is not None
        still = cam.background.astype(np.float32)
        if self.props:
            layer = np.zeros((ENV_H, ENV_W + 2 * PAD, 4), np.float32)
            for k, prop in enumerate(self.props):
                sp = _prop_sprite(prop.kind, np.random.default_rng([self.seed, 4, k]), prop.height, prop.width)
                _composite(layer, sp, float(_wrap(prop.bearing)), prop.distance, cam.height)
            layer[:, :PAD] = layer[:, ENV_W:ENV_W + PAD]
            layer[:, ENV_W + PAD:] = layer[:, PAD:2 * PAD]
            lay = cv2.remap(layer, o.map1, o.map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
            still = still * (1.0 - lay[..., 3:4] * o.draw) + lay[..., :3] * (o.draw * np.float32(cam.figure_gain))
        return np.ascontiguousarray(still, dtype=np.float32)

    def _over_still(self, i: int, order: list[tuple[int, float, float]]) -> list[tuple[tuple[int, int, int, int], np.ndarray]]:
        """The people of frame i over the still: (box, float32 pixels of the box)."""
        o = self._optics
        assert isinstance(o, _StillOptics) and self._still is not None
        # a fresh layer per frame (calloc'd: only the pages drawn on are touched)
        layer = np.zeros((ENV_H, ENV_W + 2 * PAD, 4), np.float32)
        assert isinstance(self.camera, StillCamera) and self.camera.figure_gain is not None
        gain = np.float32(self.camera.figure_gain)
        touched = []
        for k, b, d in order:
            phase = self._people_states[k][i][3]
            t = _composite(layer, self._sprites[k][phase], b, d, self.camera.height)
            if t is not None:
                touched.append(t)
        if not touched:
            return []
        ra, rb = min(t[0] for t in touched), max(t[1] for t in touched)
        layer[ra:rb, :PAD] = layer[ra:rb, ENV_W:ENV_W + PAD]
        layer[ra:rb, ENV_W + PAD:] = layer[ra:rb, PAD:2 * PAD]
        boxes = _merge_boxes([bx for bx in (o.box(*t) for t in touched) if bx is not None])
        out = []
        for x0, y0, x1, y1 in boxes:
            m1 = np.ascontiguousarray(o.map1[y0:y1, x0:x1])
            m2 = np.ascontiguousarray(o.map2[y0:y1, x0:x1])
            lay = cv2.remap(layer, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
            m = o.draw[y0:y1, x0:x1]
            cover = lay[..., 3:4] * m
            px = self._still[y0:y1, x0:x1] * (1.0 - cover) + lay[..., :3] * (m * gain)
            out.append(((x0, y0, x1, y1), px))
        return out

    def _static_layers(self) -> np.ndarray:
        """Raw-image layers outside the map: the mirror housing and rim, the robot and camera."""
        o = self._optics
        assert isinstance(o, _Optics)
        w, h = o.size
        rng = np.random.default_rng([self.seed, 5])
        img = np.empty((h, w, 3), np.float32)
        rho = o.rho
        img[:] = (28.0 + 10.0 * _noise(rng, (h, w), 4.0))[..., None]
        ring = np.abs(rho - o.rim - 2.5) < 2.5
        img[ring] = 150.0
        img[o.inner] = 60.0
        lens = o.inner & (rho < 0.4 * (float(rho[o.inner].max()) if o.inner.any() else 0.0))
        img[lens] = 12.0
        return np.clip(img + 0.5, 0, 255).astype(np.uint8)

    def _track_people(self) -> list[list[tuple[bool, float, float, int]]]:
        """Per person, per frame: (present, bearing, distance, phase index)."""
        out = []
        for p in self.people:
            rows = []
            walked = 0.0
            prev = None
            for i in range(self.frames):
                t = i / self.fps
                b, d = p.state(t)
                if prev is not None:
                    pb, pd = prev
                    db = math.radians(float(_wrap(b - pb)))
                    walked += math.sqrt(max(0.0, d * d + pd * pd - 2 * d * pd * math.cos(db)))
                prev = (b, d)
                ph = int(round(walked / STRIDE * N_PHASES)) % N_PHASES
                rows.append((p.present(t), b, d, ph))
            out.append(rows)
        return out

    def _list_events(self) -> dict[int, list[str]]:
        ev: dict[int, list[str]] = {}
        fps = self.fps

        def add(t, text):
            k = _frame_of(t, fps)
            if 0 <= k < self.frames:
                ev.setdefault(k, []).append(text)

        for L in self.lighting:
            if isinstance(L, Dimming):
                add(L.start, f"dim_start@{L.gain:.2f}")
                add(_frame_of(L.start, fps) / fps + L.duration, f"dim_end@{L.gain:.2f}")
            elif isinstance(L, Lamp):
                add(L.on, f"lamp_on@{_fmt(L.bearing)}")
                if L.off is not None:
                    add(L.off, f"lamp_off@{_fmt(L.bearing)}")
            elif isinstance(L, Flicker):
                tag = "" if L.bearing is None else f"@{_fmt(L.bearing)}"
                add(L.start, "flicker_start" + tag)
                if L.end is not None:
                    add(L.end, "flicker_end" + tag)
            elif isinstance(L, Drift):
                add(L.start, "drift_start")
                add(L.end if L.end is not None else (self.frames - 1) / fps, "drift_end")
            elif isinstance(L, ExposureJump):
                add(L.time, f"exposure@{L.gain:.2f}")
            elif isinstance(L, Patch):
                kind = "sun" if L.gain > 0 else "shadow"
                add(L.start, f"{kind}_on@{_fmt(_wrap(L.bearing))}")
                if L.end is not None:
                    k = _frame_of(L.end, fps)
                    add(L.end, f"{kind}_off@{_fmt(_wrap(L.bearing + L.speed * (k / fps - _frame_of(L.start, fps) / fps)))}")
        return ev

    # -- per frame
    def __len__(self) -> int:
        return self.frames

    def __iter__(self) -> Iterator[Frame]:
        for i in range(self.frames):
            yield self.render(i)

    def truth(self, i: int) -> tuple[list[PersonTruth], list[tuple[int, float, float]]]:
        """The people's ground truth at frame i, and the drawing order
        (index, bearing, distance), far first."""
        states = [rows[i] for rows in self._people_states]
        present = [(k, s[1], s[2]) for k, s in enumerate(states) if s[0]]
        order = sorted(present, key=lambda x: (-x[2], x[0]))
        truth = []
        for k, (pr, b, d, _) in enumerate(states):
            p = self.people[k]
            wdeg = 2.0 * math.degrees(math.atan(p.width / (2.0 * d)))
            occ = 0.0
            if pr:
                nearer = []
                for j, bj, dj in present:
                    if j != k and (dj < d or (dj == d and j > k)):
                        wj = 2.0 * math.degrees(math.atan(self.people[j].width / (2.0 * dj)))
                        c = b + float(_wrap(bj - b))
                        nearer.append((c - wj / 2, c + wj / 2))
                occ = _interval_cover(b - wdeg / 2, b + wdeg / 2, nearer) / wdeg
            truth.append(PersonTruth(id=k, bearing=round(b, 4), width=round(wdeg, 4), distance=round(d, 4),
                                     visible=bool(pr and occ < 0.5), present=bool(pr), occlusion=round(occ, 4)))
        return truth, order

    def _light(self, i: int, rng) -> tuple[np.ndarray | None, np.ndarray, float]:
        """(spatial gain grid (L_H x L_W+2 x 3) or None, per-channel global gain, Frame.gain)."""
        t = i / self.fps
        fps = self.fps
        ambient = 1.0
        colour = np.ones(3, np.float32)
        exposure = 1.0
        grid_mul = None      # multiplies the room light
        grid_add = None      # lamps, added to the room light
        grid_all = None      # multiplies everything (sector flicker)
        for L, static in zip(self.lighting, self._light_static):
            if isinstance(L, Dimming):
                k = _frame_of(L.start, fps)
                if i >= k:
                    u = 1.0 if L.duration <= 0 else min(1.0, (t - k / fps) / L.duration)
                    ambient *= 1.0 + (L.gain - 1.0) * u
            elif isinstance(L, Drift):
                k0 = _frame_of(L.start, fps)
                k1 = _frame_of(L.end, fps) if L.end is not None else self.frames - 1
                if i >= k0:
                    u = 1.0 if k1 <= k0 else min(1.0, (i - k0) / (k1 - k0))
                    u = u * u * (3 - 2 * u)
                    ambient *= 1.0 + (L.gain - 1.0) * u
                    colour = colour * (1.0 + (np.asarray(L.colour, np.float32) - 1.0) * u)
            elif isinstance(L, ExposureJump):
                if i >= _frame_of(L.time, fps):
                    exposure *= L.gain
            elif isinstance(L, Flicker):
                active = i >= _frame_of(L.start, fps) and (L.end is None or i < _frame_of(L.end, fps))
                jit = float(rng.uniform(-0.5, 0.5)) * L.jitter       # always drawn: same stream
                if active:
                    m = 0.5 * (1.0 + math.sin(2 * math.pi * (L.frequency * t + jit)))
                    f = 1.0 - L.depth * m
                    if L.bearing is None:
                        ambient *= f
                    else:
                        g = 1.0 - L.depth * m * static
                        grid_all = g if grid_all is None else grid_all * g
            elif isinstance(L, Lamp):
                if i >= _frame_of(L.on, fps) and (L.off is None or i < _frame_of(L.off, fps)):
                    grid_add = static if grid_add is None else grid_add + static
            elif isinstance(L, Patch):
                k0 = _frame_of(L.start, fps)
                if i >= k0 and (L.end is None or i < _frame_of(L.end, fps)):
                    b = L.bearing + L.speed * (t - k0 / fps)
                    g = 1.0 + L.gain * _bump(self._lb, self._le, b, L.elevation, L.size[0], L.size[1])
                    grid_mul = g if grid_mul is None else grid_mul * g
        base = (ambient * colour).astype(np.float32)
        gain = exposure * ambient
        if grid_mul is None and grid_add is None and grid_all is None:
            return None, base * exposure, gain
        grid = np.ones((L_H, L_W + 2 * LPAD, 3), np.float32) * base
        if grid_mul is not None:
            grid *= grid_mul[..., None]
        if grid_add is not None:
            grid += grid_add
        if grid_all is not None:
            grid *= grid_all[..., None]
        return grid * np.float32(exposure), base * exposure, gain

    def render(self, i: int) -> Frame:
        """Frame i (0 <= i < len(self))."""
        if not 0 <= i < self.frames:
            raise IndexError(f"frame {i} outside 0..{self.frames - 1}")
        o = self._optics
        cam = self.camera
        rng = np.random.default_rng([self.seed, 1, i])
        w, h = o.size
        start = 3 * int(rng.integers(0, self._bank_offsets + 1))
        truth, order = self.truth(i)
        patches: list[tuple[tuple[int, int, int, int], np.ndarray]] = []
        if self._still is not None:
            raw = self._still
            patches = self._over_still(i, order)
        else:
            assert isinstance(o, _Optics)
            env = self._env
            if order:
                env = env.copy()
                for k, b, d in order:
                    phase = self._people_states[k][i][3]
                    _composite(env, self._sprites[k][phase], b, d, cam.height)
                env[:, :PAD] = env[:, ENV_W:ENV_W + PAD]
                env[:, ENV_W + PAD:] = env[:, PAD:2 * PAD]
            raw = cv2.remap(env, o.map1, o.map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            cv2.copyTo(self._static, o.static_mask, raw)
        grid, base, gain = self._light(i, np.random.default_rng([self.seed, 6, i]))
        if grid is None:
            key = tuple(base.tolist())
            if self._field_cache[0] != key:
                self._field_cache = (key, o.vignette * base)
            field_ = self._field_cache[1]
        else:
            half = cv2.remap(grid, o.lmap1, o.lmap2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            field_ = cv2.multiply(cv2.resize(half, (w, h), interpolation=cv2.INTER_LINEAR), o.vignette)
        out = cv2.multiply(raw, field_, dtype=cv2.CV_32F)
        for (x0, y0, x1, y1), px in patches:               # the people over a still, lit the same way
            out[y0:y1, x0:x1] = cv2.multiply(px, field_[y0:y1, x0:x1], dtype=cv2.CV_32F)
        if cam.noise > 0:
            noise = self._bank[start:start + h * w * 3].reshape(h, w, 3)
            out = cv2.scaleAdd(noise, float(cam.noise), out)
        out = cv2.convertScaleAbs(cv2.max(out, 0.0))
        return Frame(index=i, time=round(i / self.fps, 6), image=out, people=truth, gain=round(float(gain), 5),
                     events=list(self._events.get(i, [])))

    # -- ground truth files
    def _columns(self) -> list[str]:
        cols = ["frame", "time", "people"]
        for k in range(len(self.people)):
            cols += [f"person{k}_bearing", f"person{k}_width", f"person{k}_distance"]
        return cols + ["gain", "events"]

    def truth_rows(self) -> list[dict]:
        """One dict per frame with the CSV's columns (person values None when
        not visible, events as ';'-separated text); no rendering needed."""
        rows = []
        for i in range(self.frames):
            truth, _ = self.truth(i)
            _, _, gain = self._light(i, np.random.default_rng([self.seed, 6, i]))
            row: dict = {"frame": i, "time": round(i / self.fps, 6), "people": sum(p.visible for p in truth)}
            for p in truth:
                row[f"person{p.id}_bearing"] = p.bearing if p.visible else None
                row[f"person{p.id}_width"] = p.width if p.visible else None
                row[f"person{p.id}_distance"] = p.distance if p.visible else None
            row["gain"] = round(float(gain), 5)
            row["events"] = ";".join(self._events.get(i, []))
            rows.append(row)
        return rows

    def write_truth(self, path: str | os.PathLike) -> Path:
        """Writes the ground truth CSV (one row per frame); returns its path."""
        path = Path(path)
        cols = self._columns()
        with open(path, "w", newline="") as f:
            wr = csv.writer(f)
            wr.writerow(cols)
            for row in self.truth_rows():
                wr.writerow(["" if row[c] is None else (repr(row[c]) if isinstance(row[c], float) else row[c])
                             for c in cols])
        return path

    def write_video(self, path: str | os.PathLike, progress: bool = True, fourcc: str | None = None) -> Path:
        """Writes the frames as a video (``.mp4``: 'mp4v', ``.avi``: 'MJPG',
        or ``fourcc``) and the ground truth beside it (same name, ``.csv``);
        returns the video's path. OSError when the folder is missing;
        :class:`dpsym.frames.StreamError` when the writer cannot be opened or
        the disk fills up (the video is finalised with the frames before:
        :class:`dpsym.frames.VideoSink`)."""
        from .frames import InputError, VideoSink
        from tqdm import tqdm  # type: ignore[import-untyped]
        path = Path(path)
        suffix = path.suffix.lower()
        if fourcc is None:
            if suffix == ".mp4":
                fourcc = "mp4v"
            elif suffix == ".avi":
                fourcc = "MJPG"
            else:
                raise ValueError(f"video path must end in .mp4 or .avi (or give fourcc), got {str(path)!r}")
        if len(fourcc) != 4:
            raise ValueError(f"fourcc must be 4 characters, got {fourcc!r}")
        try:
            sink = VideoSink(str(path), self.fps, fourcc=fourcc)
        except InputError as e:
            raise OSError(str(e)) from None
        with sink:
            for frame in tqdm(self, total=len(self), disable=not progress, desc=path.name, unit="frame"):
                sink.write(frame.image)
        self.write_truth(path.with_suffix(".csv"))
        return path

    def write_frames(self, folder: str | os.PathLike, progress: bool = True) -> Path:
        """Writes frame_00000.png ... and truth.csv into ``folder`` (created); returns it."""
        from tqdm import tqdm  # type: ignore[import-untyped]
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for frame in tqdm(self, total=len(self), disable=not progress, desc=str(folder), unit="frame"):
            p = folder / f"frame_{frame.index:05d}.png"
            if not cv2.imwrite(str(p), frame.image, [cv2.IMWRITE_PNG_COMPRESSION, 1]):
                raise OSError(f"cannot write {str(p)!r}")
        self.write_truth(folder / "truth.csv")
        return folder

    def __repr__(self) -> str:
        return (f"Simulation({self.name + ', ' if self.name else ''}frames={self.frames}, fps={self.fps}, "
                f"seed={self.seed}, people={len(self.people)}, lighting={len(self.lighting)})")


def read_truth(path: str | os.PathLike) -> list[dict]:
    """Reads a ground truth CSV back: one dict per row, ``frame`` and
    ``people`` int, the other numbers float, empty cells None, ``events``
    text (split it on ';'); equal to :meth:`Simulation.truth_rows`. The
    parser (with its checks) is the one ``dpsym track --truth`` uses."""
    from .truth import read_truth as parse
    return parse(os.fspath(path))


# ----------------------------------------------------------------------------- caches

_OPTICS: dict = {}
_ROOMS: dict = {}


def _optics_for(cam: Camera) -> _Optics | _StillOptics:
    key = cam._key()
    o = _OPTICS.get(key)
    if o is None:
        if len(_OPTICS) > 8:
            _OPTICS.clear()
        o = _OPTICS[key] = _StillOptics(cam) if isinstance(cam, StillCamera) else _Optics(cam)
    return o


def _room_env(room: Room, cam_height: float, seed: int):
    key = (room.depth, room.width, tuple(room.offset), room.ceiling, cam_height, seed)
    r = _ROOMS.get(key)
    if r is None:
        if len(_ROOMS) > 8:
            _ROOMS.clear()
        env, items = _build_room(room, cam_height, np.random.default_rng([seed, 0]))
        env.setflags(write=False)
        r = _ROOMS[key] = (env, items)
    return r[0], [dict(it) for it in r[1]]


def _pad(env: np.ndarray) -> np.ndarray:
    return np.concatenate([env[:, -PAD:], env, env[:, :PAD]], axis=1)


# ----------------------------------------------------------------------------- scenarios

SCENARIOS: dict[str, str] = {
    "walk": "one person walks round the camera (about 260 degrees, crossing the seam), constant light",
    "constant": "the same as walk",
    "dimming": "one person walking; the room light dims to 0.5 over 1 s at 45 % of the run",
    "lamp": "one person walking; a lamp at bearing -90 switched on at 45 % of the run",
    "flicker": "one person walking; global mains flicker (depth 0.3) from 30 % to 80 % of the run",
    "lamp_flicker": "one person walking; a lamp at -90 on from the start, flickering in its sector from 30 %",
    "shadows": "one person walking; two moving shadows and a drifting sun patch from 20 % of the run",
    "drift": "one person walking; daylight drifts smoothly to 0.6 and warmer over the whole run",
    "exposure": "one person walking; auto-exposure jumps to 1.5x at 50 % of the run",
    "two_people": "two people walking in opposite directions, the nearer one occluding the other, one crossing the seam",
    "three_people": "three people: two walking round in opposite directions, one crossing the room in a line",
    "symmetric_object": "no people; a strongly symmetric vase on a pedestal at bearing 60, 2 m; sensor noise 6",
    "empty": "no people, constant light",
}
# the same people and lighting over the real still (StillCamera.sample())
_REAL = ("walk", "dimming", "lamp", "flicker", "lamp_flicker", "shadows", "drift", "exposure", "two_people",
         "three_people", "symmetric_object", "empty")
SCENARIOS.update({"real_" + k: SCENARIOS[k] + "; over the real catadioptric still (the packaged OpenCV sample)"
                  for k in _REAL})


def _walker(T: float, fps: float, **kw) -> Person:
    """person0 of the one-person scenarios: enters after the first 10 frames
    (the reference), walks from bearing 110 to 370 (= 10), 2.6 m to 2.0 m."""
    t0 = min(10 / fps, 0.25 * T)
    return Person(path=((t0, 110.0, 2.6), (T, 370.0, 2.0)), enter=t0, **kw)


def scenario(name: str, seed: int = 0, frames: int | None = None, fps: float = 15.0,
             camera: Camera | None = None) -> Simulation:
    """The preset ``name`` (see ``SCENARIOS``) with ``frames`` frames
    (default 120) at ``fps``; event times scale with the run's length.
    ``real_<name>`` is preset ``<name>`` over a real still: ``camera`` a
    :class:`StillCamera`, default :meth:`StillCamera.sample`."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose one of {', '.join(SCENARIOS)}")
    real = name.startswith("real_")
    full, name = name, name[len("real_"):] if real else name
    n = 120 if frames is None else int(frames)
    T = n / fps
    at = lambda frac: round(frac * n) / fps            # a time on a frame
    if real:
        if camera is not None and not isinstance(camera, StillCamera):
            raise ValueError(f"scenario {full!r} needs a StillCamera (Camera.from_still), got {type(camera).__name__}")
        cam: Camera = camera if camera is not None else StillCamera.sample()
    else:
        cam = camera if camera is not None else Camera()
    people: list[Person] = []
    lighting: list[Lighting] = []
    props: list[Prop] = []
    if name not in ("two_people", "three_people", "symmetric_object", "empty"):
        people = [_walker(T, fps)]
    if name == "dimming":
        lighting = [Dimming(gain=0.5, start=at(0.45), duration=1.0)]
    elif name == "lamp":
        lighting = [Lamp(bearing=-90.0, on=at(0.45), gain=0.8)]
    elif name == "flicker":
        lighting = [Flicker(depth=0.3, start=at(0.3), end=at(0.8))]
    elif name == "lamp_flicker":
        lighting = [Lamp(bearing=-90.0, on=0.0, gain=0.8), Flicker(depth=0.5, start=at(0.3), bearing=-90.0, spread=30.0)]
    elif name == "shadows":
        t0 = at(0.2)
        lighting = [Patch(bearing=-150.0, speed=15.0, gain=-0.45, elevation=-5.0, size=(10.0, 25.0), start=t0),
                    Patch(bearing=40.0, speed=-10.0, gain=-0.35, elevation=0.0, size=(15.0, 30.0), start=t0),
                    Patch(bearing=-60.0, speed=3.0, gain=0.8, elevation=-30.0, size=(6.0, 4.0), start=t0)]
    elif name == "drift":
        lighting = [Drift(gain=0.6, start=0.0, end=None, colour=(0.85, 1.0, 1.1))]
    elif name == "exposure":
        lighting = [ExposureJump(time=at(0.5), gain=1.5)]
    elif name == "two_people":
        t0 = min(10 / fps, 0.25 * T)
        people = [Person(path=((t0, 120.0, 2.0), (T, 330.0, 2.0)), enter=t0),
                  Person(path=((t0, 20.0, 3.0), (T, -120.0, 3.0)), enter=t0)]
    elif name == "three_people":
        t0 = min(10 / fps, 0.25 * T)
        people = [Person(path=((t0, 120.0, 2.0), (T, 330.0, 2.0)), enter=t0),
                  Person(path=((t0, 20.0, 3.0), (T, -120.0, 3.0)), enter=t0),
                  Person.line((-1.5, -2.5), (-1.0, 2.5), t0=t0 + 0.2 * T, t1=T, enter=t0 + 0.2 * T, height=1.65,
                              width=0.46)]
    elif name == "symmetric_object":
        props = [Prop(bearing=60.0, distance=2.0, kind="vase")]
        cam = replace(cam, noise=6.0)
    return Simulation(camera=cam, people=people, lighting=lighting, frames=n, fps=fps, seed=seed, props=props,
                      name=full)
