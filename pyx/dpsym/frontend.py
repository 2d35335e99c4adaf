"""The front-end choice: how raw catadioptric frames become panoramas.

    >>> import cv2
    >>> from dpsym.data import sample_path
    >>> from dpsym.frontend import FrontEndSpec, polar_front_end
    >>> raw = cv2.imread(sample_path())
    >>> spec = FrontEndSpec(polar=True, width=360)          # the rim found on the first frame
    >>> fe = spec.build(raw)                                 # a dpsym.OmniFrontEnd
    >>> fe(raw).shape[1]
    360
    >>> FrontEndSpec(panorama=True).build(raw) is None      # frames that are panoramas already
    True

:class:`FrontEndSpec` is one picklable value (plain keyword arguments, all
optional) naming one way to get panoramas, the same ways the command line's
front-end flags name:

- ``front_end``: a front-end file (:meth:`dpsym.OmniFrontEnd.save`); its
  panorama geometry is the file's;
- ``hyperbolic=(a, b, f)`` with ``centre=(cx, cy)``: a hyperboloidal mirror
  (:class:`dpsym.HyperbolicMirror`, pixels);
- ``omnidir``: a cv::omnidir calibration file, or the
  :class:`dpsym.UnifiedModel` itself;
- ``annulus=(cx, cy, r_in, r_out)``: no calibration, a known ring unwrapped
  linearly in radius (:class:`dpsym.PolarUnwrap`);
- ``polar=True``: no calibration, :func:`polar_front_end` of the first frame;
- ``panorama=True`` (or nothing at all with ``default_polar=False``): the
  frames are panoramas, no front end.

``default_polar=True`` makes ``polar`` the choice when none is given (the
command line's ``panorama`` and ``track``). ``width`` (default 720),
``height``, ``min_elevation`` and ``max_elevation`` set the panorama
geometry of a model (only width and height for the polar kinds); ``inner``
(default 0.2) is the polar unwrap's inner radius as a fraction of the rim
radius; ``write_front_end`` saves the front end in effect when it is built.
More than one kind, a ``centre`` without ``hyperbolic``, geometry for a
front-end file or for panoramas, elevations for a polar unwrap, an ``inner``
outside [0, 1), a geometry or an annulus their classes refuse
(:class:`dpsym.PanoramaParams`, :class:`dpsym.PolarUnwrap`), a missing
file or a file that does not parse raise ``ValueError`` at construction,
before any frame is read; the messages name
the parameters as the command line spells them (``--min-elevation`` for
``min_elevation``), since most of them reach a user through it.

A place map stores the front end its descriptors were made with
(:class:`dpsym.MapFrontEndParams`, docs/localisation.md):
:meth:`FrontEndSpec.map_front_end` gives it, with every default resolved
(a width of None is 720, the geometry of a model its
:class:`dpsym.PanoramaParams`), and :meth:`FrontEndSpec.from_map` the spec
back, which builds the same front ends. A front-end file is not stored:
``from_map`` of the kind 'file' needs its path again.

:meth:`FrontEndSpec.build` gives the :class:`dpsym.OmniFrontEnd` for frames
like the one given (None for panoramas); a front end whose image size is not
the frame's raises :class:`dpsym.frames.InputError`. The C++ program
``dpsym-track`` builds the same front ends from the same options.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Optional, Tuple, Union

import cv2
import numpy as np

from . import (HyperbolicMirror, MapFrontEndParams, OmniFrontEnd, PanoramaParams, PolarUnwrap, PreprocessParams,
               UnifiedModel, estimate_mirror_region)
from .frames import InputError, need_file, need_folder

__all__ = ["FrontEndSpec", "polar_front_end", "KINDS"]

#: The kinds of front end a spec names (None: the frames are panoramas).
KINDS = ("file", "hyperbolic", "omnidir", "annulus", "polar")

_GEOMETRY = ("width", "height", "min_elevation", "max_elevation")


def polar_front_end(frame: np.ndarray, inner: float = 0.2, width: int = 720,
                    height: Optional[int] = None) -> OmniFrontEnd:
    """The front end for an uncalibrated raw frame: the rim found by
    :func:`dpsym.estimate_mirror_region`, then a :class:`dpsym.PolarUnwrap` of
    the largest annulus around its centre that lies on the image, from
    ``inner`` times the rim radius out to 0.97 of it; one panorama row per
    pixel of radius unless ``height`` is given. RuntimeError when no rim is
    found or it leaves no annulus on the image. The C++ program dpsym-track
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


def _load(cls, path: str, option: str):
    try:
        return cls.load(path)
    except (RuntimeError, ValueError, TypeError, cv2.error) as e:
        raise ValueError(f"{option} {path}: {' '.join(str(e).split())}") from None


@dataclass
class FrontEndSpec:
    """One way to turn raw frames into panoramas (see the module's contract)."""

    front_end: Optional[str] = None
    hyperbolic: Optional[Tuple[float, float, float]] = None
    omnidir: Optional[Union[str, UnifiedModel]] = None
    annulus: Optional[Tuple[float, float, float, float]] = None
    polar: bool = False
    panorama: bool = False
    centre: Optional[Tuple[float, float]] = None
    width: Optional[int] = None
    height: Optional[int] = None
    min_elevation: Optional[float] = None
    max_elevation: Optional[float] = None
    inner: float = 0.2
    write_front_end: Optional[str] = None
    default_polar: bool = True

    def __post_init__(self) -> None:
        chosen = [k for k, on in (("front_end", self.front_end), ("hyperbolic", self.hyperbolic),
                                  ("omnidir", self.omnidir), ("annulus", self.annulus), ("polar", self.polar),
                                  ("panorama", self.panorama)) if on]
        if len(chosen) > 1:
            raise ValueError(f"give one front end, not {' and '.join('--' + c.replace('_', '-') for c in chosen)}")
        self._fixed: Optional[OmniFrontEnd] = None
        self._model: Optional[Union[HyperbolicMirror, UnifiedModel]] = None
        self._check()

    @property
    def kind(self) -> Optional[str]:
        """One of :data:`KINDS`, or None when the frames are panoramas."""
        if self.front_end:
            return "file"
        if self.hyperbolic:
            return "hyperbolic"
        if self.omnidir:
            return "omnidir"
        if self.annulus:
            return "annulus"
        if self.polar or (self.default_polar and not self.panorama):
            return "polar"
        return None

    def _check(self) -> None:
        kind = self.kind
        if self.centre is not None and kind != "hyperbolic":
            raise ValueError("--centre goes with --hyperbolic")
        if kind == "hyperbolic" and self.centre is None:
            raise ValueError("--hyperbolic needs --centre CX,CY")
        if self.front_end:
            need_file(self.front_end, "--front-end")
            self._fixed = _load(OmniFrontEnd, self.front_end, "--front-end")
        elif isinstance(self.omnidir, UnifiedModel):
            self._model = self.omnidir.copy()
        elif self.omnidir:
            need_file(self.omnidir, "--omnidir")
            self._model = _load(UnifiedModel, self.omnidir, "--omnidir")
        elif kind == "hyperbolic":
            assert self.hyperbolic is not None and self.centre is not None
            A, B, F = self.hyperbolic
            self._model = HyperbolicMirror(A, B, F, self.centre)
        if not 0 <= self.inner < 1:
            raise ValueError(f"--inner must be in [0, 1), got {self.inner}")
        geometry = any(getattr(self, f) is not None for f in _GEOMETRY)
        if kind is None and geometry:
            raise ValueError("panorama geometry flags need a front end (--polar, --hyperbolic, --omnidir)")
        if kind == "file" and geometry:
            raise ValueError("the panorama geometry comes from the --front-end file; edit it there")
        if kind in ("polar", "annulus") and (self.min_elevation is not None or self.max_elevation is not None):
            raise ValueError("a polar unwrap has no elevations: use --height and --inner")
        if kind is None and self.write_front_end:
            raise ValueError("--write-front-end needs a front end")
        if self.write_front_end:
            need_folder(self.write_front_end, "--write-front-end")
        self._check_geometry(kind)

    def _check_geometry(self, kind: Optional[str]) -> None:
        """The panorama geometry and the annulus, built once here so that a
        value they refuse is an error before any frame is read."""
        flags = {"width": "--width", "height": "--height", "min_elevation": "--min-elevation",
                 "max_elevation": "--max-elevation"}
        try:
            if kind in ("hyperbolic", "omnidir"):
                self._geometry()
            elif kind in ("polar", "annulus"):
                PanoramaParams(width=720 if self.width is None else self.width,
                               height=1 if self.height is None else self.height)
            if kind == "annulus":
                assert self.annulus is not None
                cx, cy, r0, r1 = self.annulus
                PolarUnwrap((cx, cy), r0, r1)
        except (ValueError, TypeError) as e:
            given = [f"{flag} {getattr(self, f)}" for f, flag in flags.items() if getattr(self, f) is not None]
            if self.annulus is not None:
                given.append("--annulus " + ",".join(f"{v:g}" for v in self.annulus))
            raise ValueError(f"{', '.join(given)}: {' '.join(str(e).split())}" if given else str(e)) from None

    # pickling: the loaded models are rebuilt from the spec's own fields
    def __getstate__(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._fixed, self._model = None, None
        self._check()

    def replace(self, **changes) -> "FrontEndSpec":
        """A copy with ``changes`` (checked like a new spec)."""
        state = self.__getstate__()
        state.update(changes)
        return FrontEndSpec(**state)

    def _geometry(self) -> PanoramaParams:
        kw = {f: getattr(self, f) for f in _GEOMETRY if getattr(self, f) is not None}
        return PanoramaParams(**kw)

    def map_front_end(self) -> MapFrontEndParams:
        """The front end as a place map stores it (every default resolved;
        the fields of other kinds left at their defaults)."""
        kind = self.kind
        m = MapFrontEndParams()  # the kind set last: the constructor validates the defaults with it
        if kind in ("polar", "annulus"):
            m.width = 720 if self.width is None else self.width
            m.height = 0 if self.height is None else self.height
        if kind == "polar":
            m.inner = self.inner
        if kind == "annulus":
            assert self.annulus is not None
            cx, cy, r0, r1 = self.annulus
            m.annulus = PolarUnwrap(centre=(cx, cy), inner_radius=r0, outer_radius=r1)
        if kind in ("hyperbolic", "omnidir"):
            g = self._geometry()
            m.width, m.height, m.min_elevation, m.max_elevation = g.width, g.height, g.min_elevation, \
                g.max_elevation
            if isinstance(self._model, HyperbolicMirror):
                m.hyperbolic = self._model.copy()
            else:
                assert isinstance(self._model, UnifiedModel)
                m.omnidir = self._model.copy()
        m.kind = "panorama" if kind is None else kind  # type: ignore[assignment]  # one of KINDS
        m.validate()
        return m

    def panorama_width(self, frame: Optional[np.ndarray] = None) -> int:
        """The columns of the panoramas this spec makes: the ``width`` given
        (720 when None) of the polar kinds, the geometry's of a model, the
        file's of a front-end file, and for panoramas the width of ``frame``
        (ValueError without one)."""
        kind = self.kind
        if kind is None:
            if frame is None:
                raise ValueError("the frames are panoramas: their width needs a frame")
            return int(frame.shape[1])
        if kind == "file":
            assert self._fixed is not None
            return int(self._fixed.panorama.width)
        if kind in ("polar", "annulus"):
            return 720 if self.width is None else int(self.width)
        return int(self._geometry().width)

    @classmethod
    def from_map(cls, m: MapFrontEndParams, front_end: Optional[str] = None,
                 write_front_end: Optional[str] = None) -> "FrontEndSpec":
        """The spec of a map's front end (:meth:`map_front_end`), which builds
        the same front ends; the kind 'file' takes the front-end file
        ``front_end`` (ValueError without it: a map does not store the file)."""
        kind = m.kind
        kw: dict = {"write_front_end": write_front_end}
        if kind == "file":
            if not front_end:
                raise ValueError("the map was built with a front-end file (--front-end), which it does not store: "
                                 "give --front-end FILE again")
            return cls(front_end=front_end, **kw)
        if front_end:
            raise ValueError(f"--front-end: the map was built with the front end '{kind}', not a front-end file")
        if kind == "panorama":
            return cls(panorama=True, **kw)
        kw.update(width=m.width, height=m.height or None)
        if kind == "polar":
            return cls(polar=True, inner=m.inner, **kw)
        if kind == "annulus":
            a = m.annulus
            return cls(annulus=(a.centre[0], a.centre[1], a.inner_radius, a.outer_radius), **kw)
        kw.update(min_elevation=m.min_elevation, max_elevation=m.max_elevation)
        if kind == "hyperbolic":
            h = m.hyperbolic
            return cls(hyperbolic=(h.a, h.b, h.f), centre=(h.centre[0], h.centre[1]), **kw)
        return cls(omnidir=m.omnidir.copy(), **kw)

    def build(self, frame: np.ndarray) -> Optional[OmniFrontEnd]:
        """The front end for frames like ``frame``; None when the frames are panoramas."""
        kind = self.kind
        if kind is None:
            return None
        h, w = frame.shape[:2]
        if kind == "file":
            assert self._fixed is not None
            fe = self._fixed
        elif kind == "polar":
            fe = polar_front_end(frame, self.inner, self.width or 720, self.height)
        elif kind == "annulus":
            assert self.annulus is not None
            cx, cy, r0, r1 = self.annulus
            fe = OmniFrontEnd(PolarUnwrap((cx, cy), r0, r1), (w, h),
                              panorama=PanoramaParams(width=self.width or 720,
                                                      height=self.height or int(round(r1 - r0))))
        else:
            assert self._model is not None
            fe = OmniFrontEnd(self._model, (w, h), panorama=self._geometry())
        if tuple(fe.image_size) != (w, h):
            raise InputError(f"the front end is for {fe.image_size[0]}x{fe.image_size[1]} frames, "
                             f"the input's are {w}x{h}")
        if self.write_front_end:
            fe.save(self.write_front_end)
        return fe

    def build_plain(self, frame: np.ndarray) -> Optional[OmniFrontEnd]:
        """The same front end without equalisation (the plain panorama the
        illumination-normalised methods read); None for panoramas. It does
        not write ``write_front_end``."""
        fe = (self.replace(write_front_end=None) if self.write_front_end else self).build(frame)
        if fe is None:
            return None
        return OmniFrontEnd(fe.model, fe.image_size, panorama=fe.panorama, region=fe.region,
                            preprocess=PreprocessParams(equalize=False))

    def required(self, frame: np.ndarray) -> OmniFrontEnd:
        """:meth:`build`, for a job that needs a front end (ValueError for panoramas)."""
        fe = self.build(frame)
        if fe is None:
            raise ValueError("this command needs a front end")
        return fe
