"""Intensity motion methods over panoramas: the peers a user would pick
instead of symmetry (OpenCV MOG2, frame differencing), as column scores.

    >>> import numpy as np
    >>> from dpsym.intensity import IntensityColumns
    >>> cols = IntensityColumns("diff", reference=1, roi_width=32, smoothing=4, k=3, separation=32)
    >>> empty = np.full((64, 360), 100, np.uint8)
    >>> moved = empty.copy(); moved[:, 90:110] = 200
    >>> cols.apply(empty, empty) is None                   # a reference frame: trains, not scored
    True
    >>> fs = cols.apply(moved, moved)
    >>> fs.fires, 90 <= fs.rois[0].center < 110
    (True, True)

:class:`IntensityColumns` turns each panorama into a per-pixel motion value
and a foreground mask, by ``kind``:

- ``"mog2"``: OpenCV's ``BackgroundSubtractorMOG2`` (history 500, variance
  threshold 16, no shadows) on the panorama; value = foreground (0 or 1);
- ``"diff"``: ``|pano - previous pano|`` in grey levels, foreground above 20;
- ``"lognorm"``: the same on the illumination-normalised image
  ``L = log(median5(plain) + 4)`` minus its Gaussian blur (sigma 6), where
  ``plain`` is the panorama without equalisation; foreground above 0.15.

Its score is the column sum of the value, circularly smoothed over
``smoothing`` columns each side (:func:`dpsym.smooth_error`, as dpsym's
error); the ROIs are the ``k`` strongest peaks at least ``separation``
columns apart (:func:`dpsym.motion_rois`); the frame *fires* when the
smoothed foreground count of some column reaches ``fire_fraction`` (10 %)
of the rows. The first ``reference`` frames train the method and give None.

:class:`IntensityDetector` puts one of these behind the calls the track job
(:func:`dpsym.track.run_track`) makes of a detector, returning a
:class:`dpsym.MotionResult` whose ``detected`` and ``level`` are the
decision of the library's :class:`dpsym.IntensityMotionDetector` of the
same kind (docs/decision.md, "Single-evidence detectors"), the ROIs those of
the column score above.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, Literal, Optional

import cv2
import numpy as np

from . import IntensityMotionDetector, IntensityMotionParams, MotionParams, MotionResult, motion_rois, smooth_error

__all__ = ["FrameScore", "IntensityColumns", "IntensityDetector", "PlainPanorama", "grey", "LABELS", "METHOD_KINDS"]

#: The track job's names of the intensity methods, and their kinds.
METHOD_KINDS: Dict[str, Literal["mog2", "diff", "lognorm"]] = {"mog2": "mog2", "framediff": "diff",
                                                               "framediff_lognorm": "lognorm"}

#: How reports and summaries name them.
LABELS = {
    "mog2": "intensity: OpenCV MOG2 foreground column sums",
    "framediff": "intensity: frame differencing of the equalised panoramas",
    "framediff_lognorm": "intensity: frame differencing, illumination-normalised (log - blur)",
}


@dataclass
class FrameScore:
    """One frame of one method: the score, its peaks and whether it fires.
    ``bearings`` overrides the ROIs' bearings (the tracker's tracks)."""
    score: np.ndarray
    rois: list
    fires: bool
    bearings: Optional[list] = None


class IntensityColumns:
    """An intensity method's column score per frame (see the module's contract)."""

    def __init__(self, kind: str, reference: int, roi_width: int, smoothing: int, k: int, separation: int,
                 fire_fraction: float = 0.1):
        if kind not in ("mog2", "diff", "lognorm"):
            raise ValueError(f"unknown intensity method {kind!r}; one of mog2, diff, lognorm")
        self.kind, self.reference, self.n = kind, reference, 0
        self.roi_width, self.smoothing, self.k, self.separation = roi_width, smoothing, k, separation
        self.fire_fraction = fire_fraction
        self.prev: Optional[np.ndarray] = None
        self.mog = cv2.createBackgroundSubtractorMOG2(history=500, varThreshold=16, detectShadows=False) \
            if kind == "mog2" else None

    def _image(self, pano: np.ndarray, plain: np.ndarray) -> tuple:
        """(the per-pixel motion value, the pixels that count as foreground)."""
        if self.kind == "mog2":
            assert self.mog is not None
            fg = self.mog.apply(pano) > 0
            return fg.astype(np.float64), fg
        if self.kind == "diff":
            cur = pano.astype(np.float64)
            thr = 20.0
        else:  # illumination-normalised: log of the median-filtered image minus its blur
            lg = np.log(cv2.medianBlur(plain, 5).astype(np.float64) + 4.0)
            cur = lg - cv2.GaussianBlur(lg, (0, 0), 6.0)
            thr = 0.15
        prev, self.prev = self.prev, cur
        if prev is None:
            return np.zeros_like(cur), np.zeros(cur.shape, bool)
        d = np.abs(cur - prev)
        return d, d > thr

    def apply(self, pano: np.ndarray, plain: np.ndarray) -> Optional[FrameScore]:
        """The frame's score (None while training): ``pano`` the equalised
        grey panorama, ``plain`` the same without equalisation (``lognorm``)."""
        value, fg = self._image(pano, plain)
        self.n += 1
        if self.n <= self.reference:
            return None
        score = smooth_error(value.sum(axis=0), self.smoothing)
        rois = list(motion_rois(score, self.roi_width, self.k, self.separation))
        count = smooth_error(fg.sum(axis=0).astype(np.float64), self.smoothing)
        fires = bool(count.max() >= self.fire_fraction * fg.shape[0])
        return FrameScore(score, rois, fires)


def grey(image: np.ndarray) -> np.ndarray:
    """A grey image (BGR converted)."""
    return image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


class PlainPanorama:
    """The grey panorama without equalisation of a raw frame, by the
    unequalised twin of a :class:`dpsym.frontend.FrontEndSpec`'s front end
    (built at the first frame); for frames that are panoramas already (no
    spec, or a spec of kind None), the panorama itself."""

    def __init__(self, front_end=None):
        self.front_end = front_end
        self._built = False
        self._fe: Optional[Callable[[np.ndarray], np.ndarray]] = None

    def __call__(self, frame: np.ndarray, pano: np.ndarray) -> np.ndarray:
        if not self._built:
            self._fe = self.front_end.build_plain(frame) if self.front_end is not None else None
            self._built = True
        return grey(pano) if self._fe is None else grey(self._fe(frame))


class IntensityDetector:
    """An intensity method (a key of :data:`METHOD_KINDS`) behind the detector
    calls of :func:`dpsym.track.run_track`: the first
    ``motion.reference_frames`` frames (at least one) train it, then its
    score's strongest peaks are the ROIs. It decides: ``detected`` and
    ``level`` come from a :class:`dpsym.IntensityMotionDetector` of the same
    kind (reference ``max(motion.reference_frames, 3)`` frames, the ROI
    width, smoothing and peaks of ``motion``), given the same image.
    ``front_end`` (a :class:`dpsym.frontend.FrontEndSpec`) gives the
    unequalised panorama the illumination-normalised method needs."""

    own_tracker = False
    decides = True

    def __init__(self, method: str, motion: MotionParams, front_end=None):
        if method not in METHOD_KINDS:
            raise ValueError(f"unknown intensity method {method!r}; one of {', '.join(METHOD_KINDS)}")
        self.label = LABELS[method]
        self.motion = motion
        n = max(motion.reference_frames, 1)
        self.inner = IntensityColumns(METHOD_KINDS[method], n, motion.roi_width, motion.smoothing, motion.peaks,
                                      motion.peak_separation or motion.roi_width)
        self.plain = PlainPanorama(front_end)
        self.lognorm = method == "framediff_lognorm"
        self.decision = IntensityMotionDetector(IntensityMotionParams(
            kind=METHOD_KINDS[method], reference_frames=max(n, 3), roi_width=motion.roi_width,
            smoothing=motion.smoothing, peaks=motion.peaks, peak_separation=motion.peak_separation))

    def add_reference(self, pano: np.ndarray) -> None:
        raise ValueError("a reference clip goes with the symmetry method")

    def apply(self, frame: np.ndarray, pano: np.ndarray) -> MotionResult:
        """The MotionResult of one frame: ``frame`` raw, ``pano`` its panorama."""
        g = grey(pano)
        plain = self.plain(frame, pano) if self.lognorm else g
        fs = self.inner.apply(g, plain)
        d = self.decision.apply(plain)
        empty: dict[str, Any] = {**dict.fromkeys(MotionResult._fields), "level": d.level}
        if fs is None:
            return MotionResult(**{**empty, "is_reference": True})
        return MotionResult(**{**empty, "is_reference": False, "error": fs.score, "score": fs.score,
                               "roi": fs.rois[0], "rois": fs.rois, "detected": d.detected})
