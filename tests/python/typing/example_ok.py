"""A user's script, type-checked by test_typing.py with mypy against the
installed package's stubs: the compiled API, the params classes and the
pure-Python modules (simulate, track, figures, frames)."""

import numpy as np

import dpsym
from dpsym import figures, track
from dpsym.frames import open_frames

params = dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(threshold=60.0, band=2, border="wrap"))
motion = dpsym.MotionParams(reference_frames=3, smoothing=4)
detector = dpsym.MotionDetector(params, motion)
threshold: float = params.symmetry.threshold
mask: str = params.symmetry.mask

panorama = np.zeros((64, 360), np.uint8)
result = detector.apply(panorama)
if not result.is_reference and result.roi is not None:
    bearing = result.roi.bearing
    row = track.row(0, 0.0, result)
    img: np.ndarray = figures.fig10_frame(panorama, result.error, result.roi, label="frame 0")

S = dpsym.symmetry(panorama, threshold=40.0, max_radius=16).S
plot = figures.plot([(np.zeros(360), "signature", None)], 440, y_label="signature")
hit: bool = track.roi_overlaps(10, 32, 360, 0.0, 12.0)
src = open_frames("frames/", grey=True)
n: int = src.count or 0
