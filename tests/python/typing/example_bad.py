"""Mistakes mypy --strict must find: test_typing.py expects an error on each
line marked as a mistake (a comment) and on no other."""

import numpy as np
from numpy.typing import NDArray

import dpsym
from dpsym import track

p = dpsym.SymmetryParams(threshold="sixty")     # mistake: a str for a float
n: str = dpsym.MotionParams().reference_frames  # mistake: an int is not a str
track.roi_overlaps("10", 32, 360, 0.0, 12.0)    # mistake: a str for an int
m = dpsym.MotionParams(peaks="3")               # mistake: a str for an int field
b = dpsym.SymmetryParams(border="warp")         # mistake: not one of the choices

det = dpsym.MotionDetector()
det.apply("x")                                  # mistake: a str where an array is expected
r = det.apply(np.zeros((64, 360), np.uint8))
r.level.upper()                                 # mistake: level is a float
print(r.roi.bearing)                            # mistake: roi is None for a reference frame
if r.roi is not None:
    c: str = r.roi.center                       # mistake: a column is an int

S: NDArray[np.float64] = dpsym.symmetry(np.zeros((8, 8), np.uint8)).S  # mistake: S is uint16
u = dpsym.column_bearing(3, 360).shape          # mistake: a scalar column gives a float

places = dpsym.PlaceMap()
for match in places.locate(np.zeros(360), k=3):
    match.label + 1                             # mistake: a label is a str
    match.score.conjugate()
kernels: list[int] = dpsym.available_kernels()  # mistake: kernel names are str
det.params = dpsym.PipelineParams()             # mistake: a detector's parameters are read-only
tracker = dpsym.BearingTracker()
tracker.params = dpsym.TrackerParams(gate=3.0)  # settable
tracker.params = dpsym.MotionParams()           # mistake: not a TrackerParams
