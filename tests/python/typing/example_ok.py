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

# the types the stub gives, as a user relies on them
from numpy.typing import NDArray

res = dpsym.symmetry(panorama, dpsym.SymmetryParams(border="wrap"))
S16: NDArray[np.uint16] = res.S
cost: NDArray[np.float32] = res.cost
one: float = dpsym.column_bearing(3, 360)
many: NDArray[np.float64] = dpsym.column_bearing(np.arange(360), 360)
kernels: list[str] = dpsym.available_kernels()
pr = dpsym.SignaturePipeline(params).compute(panorama)
sig: NDArray[np.float64] = pr.signature
level: float = result.level
decided: bool | None = result.detected
if result.tracks is not None:
    ids = [t.id + 1 for t in result.tracks if t.confirmed]
places = dpsym.PlaceMap(descriptor="column_means")
index: int = places.add(dpsym.place_descriptor(panorama, places.params), "hall", (0.0, 0.0, 90.0))
for match in places.locate(dpsym.place_descriptor(panorama, places.params), k=3):
    name: str = match.label.upper()
    turn: float = match.heading + match.shift
    if match.pose is not None:
        x: float = match.pose.x
tracker = dpsym.BearingTracker(gate=3.0)
tracker.params = dpsym.TrackerParams(max_tracks=4)
live = tracker.update([(-30.0, 1.0), (45.0, 0.5)], dt=0.1)
fe = dpsym.OmniFrontEnd(dpsym.HyperbolicMirror(30, 40, 600, (320, 240)), (640, 480))
pano8: NDArray[np.uint8] = fe(np.zeros((480, 640), np.uint8))
map_x, map_y = fe.remapper.maps()
