"""Mistakes mypy must find (test_typing.py counts them)."""

import dpsym
from dpsym import track

p = dpsym.SymmetryParams(threshold="sixty")     # a str for a float
n: str = dpsym.MotionParams().reference_frames  # an int is not a str
track.roi_overlaps("10", 32, 360, 0.0, 12.0)    # a str for an int
