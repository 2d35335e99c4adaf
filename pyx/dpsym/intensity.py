"""Intensity motion methods behind the track job: the peers a user would
pick instead of symmetry (OpenCV MOG2, frame differencing), deciding as
dpsym's detectors do.

    >>> import numpy as np
    >>> from dpsym import MotionParams
    >>> from dpsym.intensity import IntensityDetector
    >>> det = IntensityDetector("framediff", MotionParams(reference_frames=8))
    >>> rng = np.random.default_rng(0)
    >>> frames = [np.clip(100 + rng.normal(0, 2, (64, 360)), 0, 255).astype(np.uint8) for _ in range(12)]
    >>> for k, f in enumerate(frames[8:]):               # then something walks 5 columns a frame
    ...     f[:, 80 + 5 * k:100 + 5 * k] = 200
    >>> res = [det.apply(f, f) for f in frames]
    >>> [r.is_reference for r in res] == [True] * 8 + [False] * 4
    True
    >>> [r.detected for r in res[8:]]                    # confirmed by the frame after the first change
    [False, True, True, True]
    >>> 80 <= res[-1].roi.center < 120
    True

:class:`IntensityDetector` puts a :class:`dpsym.IntensityMotionDetector`
(the calibrated single-evidence decision of docs/decision.md,
"Single-evidence detectors") behind the calls the track job
(:func:`dpsym.track.run_track`) makes of a detector: ``apply(frame, pano)``
gives the library's :class:`dpsym.MotionResult` itself (``detected``,
``level``, ``error`` = ``score`` = the column evidence over its noise,
``roi``, ``rois``), with a reference of ``max(motion.reference_frames, 3)``
frames and the ROI width, smoothing and peaks of ``motion``. By method
(:data:`METHOD_KINDS`): ``mog2`` (OpenCV's MOG2 foreground counts),
``framediff`` (``|P_t - P_{t-1}|`` of the equalised grey panorama) and
``framediff_lognorm`` (the same of the illumination-normalised plain
panorama, log minus its blur: the unequalised panorama of the front end,
:class:`PlainPanorama`).

The evaluation's undecided peers (a fixed foreground fraction fires them)
are :mod:`dpsym.evaluate.motion`'s.
"""

from __future__ import annotations

from typing import Dict, Literal, Optional

import cv2
import numpy as np

from . import IntensityMotionDetector, IntensityMotionParams, MotionParams, MotionResult, OmniFrontEnd, PreprocessParams

__all__ = ["IntensityDetector", "PlainPanorama", "grey", "LABELS", "METHOD_KINDS"]

#: The track job's names of the intensity methods, and their kinds.
METHOD_KINDS: Dict[str, Literal["mog2", "diff", "lognorm"]] = {"mog2": "mog2", "framediff": "diff",
                                                               "framediff_lognorm": "lognorm"}

#: How reports and summaries name them.
LABELS = {
    "mog2": "intensity: OpenCV MOG2 foreground column sums",
    "framediff": "intensity: frame differencing of the equalised panoramas",
    "framediff_lognorm": "intensity: frame differencing, illumination-normalised (log - blur)",
}


def grey(image: np.ndarray) -> np.ndarray:
    """A grey image (BGR converted)."""
    return image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


class PlainPanorama:
    """The grey panorama without equalisation of a raw frame, by the
    unequalised twin of a :class:`dpsym.frontend.FrontEndSpec`'s front end
    (built at the first frame); for frames that are panoramas already (no
    spec, or a spec of kind None), the panorama itself.

    :meth:`panoramas` gives a raw frame's panorama by the job's front end
    and, when the twin is that front end without equalisation (the same
    model, image size, panorama, region and remap tables, and the default
    pre-processing), keeps the frame's plain panorama made by the same call
    (:meth:`dpsym.OmniFrontEnd.apply_with_plain`, the same values) for one
    call: the next call, when it is for that frame (the same array object),
    returns it instead of running the twin."""

    def __init__(self, front_end=None):
        self.front_end = front_end
        self._built = False
        self._fe: Optional[OmniFrontEnd] = None
        self._shared: Optional[bool] = None  # whether the job's front end gives the plain panorama
        self._frame: Optional[np.ndarray] = None
        self._plain: Optional[np.ndarray] = None

    def _build(self, frame: np.ndarray) -> None:
        if not self._built:
            self._fe = self.front_end.build_plain(frame) if self.front_end is not None else None
            self._built = True

    def __call__(self, frame: np.ndarray, pano: np.ndarray) -> np.ndarray:
        kept, plain, self._frame, self._plain = self._frame, self._plain, None, None  # kept for one call only
        if kept is not None and frame is kept and plain is not None:
            return grey(plain)
        self._build(frame)
        return grey(pano) if self._fe is None else grey(self._fe(frame))

    def panoramas(self, front_end: OmniFrontEnd, frame: np.ndarray) -> np.ndarray:
        """``front_end(frame)``, keeping the frame's plain panorama when the
        twin is ``front_end`` without equalisation (see the class)."""
        if self._shared is None:
            self._build(frame)
            self._shared = self._fe is not None and _is_unequalised(self._fe, front_end)
        if not self._shared:
            self._frame = self._plain = None
            return front_end(frame)
        pano, self._plain = front_end.apply_with_plain(frame)
        self._frame = frame
        return pano


def _is_unequalised(twin: OmniFrontEnd, fe: OmniFrontEnd) -> bool:
    """Whether ``twin`` gives what ``fe`` gives with equalisation off: its
    parameters those of ``fe`` with the default pre-processing unequalised
    (as :meth:`dpsym.frontend.FrontEndSpec.build_plain` makes it), ``fe``'s
    pre-processing the default, and the same remap tables."""
    if repr(fe.preprocess_params) != repr(PreprocessParams()):
        return False
    same = OmniFrontEnd(fe.model, fe.image_size, panorama=fe.panorama, region=fe.region,
                        preprocess=PreprocessParams(equalize=False))
    if repr(twin) != repr(same):
        return False
    a, b = twin.remapper, fe.remapper
    return all(np.array_equal(x, y) for x, y in zip(a.maps(), b.maps())) and \
        all((x is None and y is None) or (x is not None and y is not None and np.array_equal(x, y))
            for x, y in zip(a.fixed_maps(), b.fixed_maps()))


class IntensityDetector:
    """An intensity method (a key of :data:`METHOD_KINDS`) behind the detector
    calls of :func:`dpsym.track.run_track`: the result of a
    :class:`dpsym.IntensityMotionDetector` of the same kind (reference
    ``max(motion.reference_frames, 3)`` frames, the ROI width, smoothing and
    peaks of ``motion``). ``front_end`` (a
    :class:`dpsym.frontend.FrontEndSpec`) gives the unequalised panorama the
    illumination-normalised method needs."""

    own_tracker = False
    decides = True

    def __init__(self, method: str, motion: MotionParams, front_end=None):
        if method not in METHOD_KINDS:
            raise ValueError(f"unknown intensity method {method!r}; one of {', '.join(METHOD_KINDS)}")
        self.label = LABELS[method]
        self.motion = motion
        self.plain = PlainPanorama(front_end)
        self.lognorm = method == "framediff_lognorm"
        self.twin = self.plain if self.lognorm else None  # run_track: the plain panoramas from the front end's call
        self.detector = IntensityMotionDetector(IntensityMotionParams(
            kind=METHOD_KINDS[method], reference_frames=max(motion.reference_frames, 3), roi_width=motion.roi_width,
            smoothing=motion.smoothing, peaks=motion.peaks, peak_separation=motion.peak_separation))

    def add_reference(self, pano: np.ndarray) -> None:
        raise ValueError("a reference clip goes with the symmetry method")

    def apply(self, frame: np.ndarray, pano: np.ndarray) -> MotionResult:
        """The MotionResult of one frame: ``frame`` raw, ``pano`` its panorama."""
        return self.detector.apply(self.plain(frame, pano) if self.lognorm else grey(pano))
