"""The demo job (``dpsym demo``): a person walking around a robot, found by
symmetry signatures, with the paper's figures as output.

    from dpsym.evaluate import demo
    result = demo.run_demo("dpsym-demo", scenario="walk", seed=0)
    print(result.text)                      # the hit rates beside OpenCV MOG2
    result.files                            # the paths written

1. :mod:`dpsym.simulate` renders raw frames of a hyperboloidal-mirror camera
   in a furnished room with a person walking round it (``--scenario``); the
   first three frames, of the empty room, are the reference.
2. The whole pipeline runs from the raw frames: front end (mirror region,
   median, equalisation, remap), DPS, axes, hysteresis, signature, motion ROI;
   OpenCV MOG2 runs on the same panoramas as the baseline.
3. Written to ``--output``: ``fig9_panel.png`` (panorama, symmetry image,
   axes after non-maxima suppression, signature: the paper's Fig. 9),
   ``fig9_sample.png`` (the same for the real catadioptric sample that ships
   with the package), ``fig10.mp4`` (the paper's Fig. 10: error bars, ROI,
   bearing; MOG2's ROI outlined in orange, the true person marked in yellow
   on top), ``contact_sheet.png`` (eight of those frames), ``error_plot.png``
   (reference and frame signatures, their squared error, the truth and the
   ROI), ``raw.mp4`` + ``raw.csv`` (the simulated input and its truth, for
   ``dpsym track raw.mp4 --truth raw.csv``), ``track.csv`` and ``summary.md``
   (the hit rates of both methods against the ground truth).

:func:`check_options` raises ``ValueError`` for an unknown scenario or fewer
than 4 frames (before anything is written); ``progress_factory(total,
desc)``, when given, makes an object with ``update(k)`` and ``close()`` for
each phase (rendering the raw video, then the track job).
"""

from __future__ import annotations

import os
import platform
from dataclasses import dataclass, field
from typing import Callable, Optional

import cv2
import numpy as np

from .. import MotionDetector, MotionParams, PipelineParams, SignaturePipeline
from .. import figures, simulate
from .. import track as track_mod
from ..data import sample_path
from ..frames import write_image, write_text
from ..frontend import polar_front_end
from ..truth import read_truth

__all__ = ["DemoResult", "check_options", "run_demo", "FILES"]

#: The files the demo writes into its folder.
FILES = ["fig9_panel.png", "fig9_sample.png", "fig10.mp4", "contact_sheet.png", "error_plot.png", "raw.mp4",
         "raw.csv", "track.csv", "summary.md"]


class _Frames:
    """Simulated frames as the track job's frame source."""

    kind = "simulation"

    def __init__(self, sim):
        self.sim, self.name = sim, "simulation"
        self.count, self.fps = len(sim), sim.fps

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        pass

    def __iter__(self):
        for f in self.sim:
            yield f.index, f.time, f.image


@dataclass
class DemoResult:
    """The summary's Markdown text and the paths written."""
    text: str
    files: list = field(default_factory=list)


def check_options(scenario: str, frames: Optional[int]) -> None:
    """ValueError for options the demo cannot run with."""
    if scenario not in simulate.SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; one of {', '.join(simulate.SCENARIOS)}")
    if frames is not None and frames < 4:
        raise ValueError(f"--frames must be at least 4, got {frames}")


def _phase(progress_factory, total: int, desc: str):
    return progress_factory(total, desc) if progress_factory is not None else None


def run_demo(output: str, scenario: str = "walk", seed: int = 0, frames: Optional[int] = None,
             progress_factory: Optional[Callable] = None) -> DemoResult:
    """Simulates ``scenario``, runs the track job on its raw frames and writes
    the figures and the summary into the folder ``output`` (created)."""
    check_options(scenario, frames)
    out = output
    os.makedirs(out, exist_ok=True)

    sim = simulate.scenario(scenario, seed=seed, frames=frames)
    cam = sim.camera
    fe = cam.front_end()
    raw_path = os.path.join(out, "raw.mp4")
    bar = _phase(progress_factory, len(sim), "raw.mp4")
    try:  # and its truth beside it, raw.csv
        sim.write_video(raw_path, progress=(lambda done, total: bar.update(1)) if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    truth = read_truth(os.path.join(out, "raw.csv"))

    pp = PipelineParams()
    mp = MotionParams(reference_frames=3, smoothing=4)  # the first frames are of the empty room
    det = MotionDetector(pp, mp)
    ref_pano = fe(sim.render(0).image)
    kept = {}
    picks = set(np.linspace(0, len(sim) - 1, 8).round().astype(int).tolist())

    def on_frame(i, frame, pano, res, img):
        if i in picks:
            kept[i] = img

    bar = _phase(progress_factory, len(sim), "track")
    try:
        res = track_mod.run_track(_Frames(sim), det, lambda frame: fe, csv_path=os.path.join(out, "track.csv"),
                                  video_path=os.path.join(out, "fig10.mp4"), truth=truth, baseline=True,
                                  progress=(lambda k: bar.update(k) if k else None) if bar is not None else None,
                                  on_frame=on_frame)
    finally:
        if bar is not None:
            bar.close()

    # Fig. 9: the frame of the run where person 0 is nearest the front (bearing 0) and visible
    rows = res["rows"]
    visible = [r for r in rows if r.get("truth_bearing") is not None]
    pick = min(visible, key=lambda r: abs(r["truth_bearing"]))["frame"] if visible else len(sim) // 2
    frame = sim.render(pick)
    pr = SignaturePipeline(pp, front_end=fe).compute(frame.image)
    title = f"simulated frame {pick}: person 0 at {rows[pick].get('truth_bearing') or 0:+.1f} deg"
    write_image(os.path.join(out, "fig9_panel.png"),
                figures.fig9_panel(pr.panorama, pr.symmetry, pr.axes, pr.signature, pr.hysteresis, title=title))

    # the error plot of the same frame: reference and frame signatures, error, truth and ROI
    ref_sig = det.reference
    assert ref_sig is not None  # the detector has its reference frames
    err = (ref_sig - pr.signature) ** 2
    W = pr.signature.size
    markers = []
    r = rows[pick]
    if r.get("truth_bearing") is not None:
        markers.append((r["truth_bearing"], "person 0", (0, 170, 230)))
    if r.get("bearing") is not None:
        markers.append((r["bearing"], "ROI", (0, 160, 0)))
    top = figures.plot([(ref_sig, "reference (empty room)", (120, 120, 120)),
                        (pr.signature, f"frame {pick}", (0, 0, 200))], W + 68, 190, y_label="signature",
                       title="signatures", markers=markers, plot_width=W)
    bottom = figures.plot([(err, "squared error", (0, 0, 220))], W + 68, 170, y_label="error",
                          title="error (reference - signature)^2", markers=markers, plot_width=W)
    write_image(os.path.join(out, "error_plot.png"), np.vstack([top, bottom]))

    # contact sheet of eight Fig. 10 frames
    sheet = figures.contact_sheet([kept[i] for i in sorted(kept)], columns=2,
                                  title=f"dpsym demo, scenario {scenario}: green ROI, red error, "
                                        f"yellow truth, orange MOG2")
    write_image(os.path.join(out, "contact_sheet.png"), sheet)

    # Fig. 9 of the real sample image (no calibration: polar unwrap of the rim found)
    sample = cv2.imread(sample_path(), cv2.IMREAD_COLOR)
    if sample is None:
        raise OSError(f"cannot read the embedded sample {sample_path()}")
    sfe = polar_front_end(sample)
    sr = SignaturePipeline(pp, front_end=sfe).compute(sample)
    write_image(os.path.join(out, "fig9_sample.png"),
                figures.fig9_panel(sr.panorama, sr.symmetry, sr.axes, sr.signature, sr.hysteresis,
                                   title="real catadioptric sample (OpenCV ccalib, Apache-2.0), polar unwrap"))
    write_image(os.path.join(out, "reference_panorama.png"), ref_pano)

    table = track_mod.summarise(res["summaries"])
    lines = [f"# dpsym demo: scenario {scenario} ({simulate.SCENARIOS[scenario]})", "",
             f"{len(sim)} simulated frames of {cam.image_size[0]}x{cam.image_size[1]} at {sim.fps:g} fps, seed "
             f"{seed}; panorama {fe.panorama.width}x{fe.panorama.height}; reference: the first 3 frames (the empty "
             f"room); motion smoothing {mp.smoothing}, ROI {mp.roi_width} columns. A hit: the ROI's columns "
             f"overlap the person's angular extent ({uname()}).", "", table, "",
             f"Time per frame: front end {res['ms_front_end']:.2f} ms, symmetry pipeline + ROI "
             f"{res['ms_dps']:.2f} ms, MOG2 {res['ms_mog2']:.2f} ms.", ""]
    write_text(os.path.join(out, "summary.md"), "\n".join(lines))
    return DemoResult("\n".join(lines), [os.path.abspath(os.path.join(out, name)) for name in FILES])


def uname() -> str:
    """The machine, as the summary names it."""
    return f"{platform.machine()}, {os.cpu_count()} cores"


