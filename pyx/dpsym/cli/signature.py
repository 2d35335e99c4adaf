"""``dpsym signature IN -o sig.csv``: the symmetry signature of every frame.

    dpsym signature pano.png -o sig.csv --plot sig.png
    dpsym signature raw.mp4 -o - --polar                # to stdout

One CSV row per frame: frame, time, s0 .. s{W-1}. Frames are taken as
panoramas (grey) unless a front-end option is given.
"""

from __future__ import annotations

import os
import sys

import numpy as np

from .. import SignaturePipeline, figures
from ..frames import CsvSink
from .errors import Invocation
from .options import bag_options, common, front_end_options, front_end_spec, imwrite, open_input, output_file, \
    params_options, pipeline_params

NAME = "signature"
SUMMARY = "symmetry signatures of an image or a sequence"


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=SUMMARY,
                       description="The symmetry signature (column sums of the axes kept by the hysteresis "
                                   "threshold) of every frame: a CSV with one row per frame (frame, time, s0.."
                                   "s{W-1}). Frames are taken as panoramas (grey) unless a front-end option "
                                   "is given.")
    p.add_argument("input", metavar="IN", help="image, video, image folder, camera index or ROS bag (--topic)")
    p.add_argument("-o", "--output", required=True, metavar="SIG_CSV", help="CSV file, or - for stdout")
    p.add_argument("--plot", metavar="PNG", help="plot the signature (sequences: the mean and the last frame)")
    params_options(p, motion=False)
    front_end_options(p, default_polar=False, panorama_flag=False)
    bag_options(p)
    common(p)
    p.set_defaults(func=run)


def run(a, inv: Invocation) -> int:
    fes = front_end_spec(a, default_polar=False)
    pp, _ = pipeline_params(a)
    output_file(a.output, "-o", "csv")
    if a.plot:
        output_file(a.plot, "--plot", "image")
    src = open_input(a, grey=fes.kind is None)
    sink = None
    fe, pipe = None, None
    sigs = []
    prog = inv.progress(src.count if src.kind != "image" else None, "signature", a.quiet or src.kind == "image")
    try:
        with src:
            for i, t, frame in src:
                if pipe is None:
                    fe = fes.build(frame)
                    pipe = SignaturePipeline(pp, front_end=fe)
                s = pipe.signature(frame)
                if sink is None:
                    sink = CsvSink(a.output, ["frame", "time"] + [f"s{u}" for u in range(s.size)])
                sink.write({"frame": i, "time": t, **{f"s{u}": float(v) for u, v in enumerate(s)}})
                sigs.append(s)
                prog.update()
    finally:
        prog.close()
        if sink is not None:
            sink.close()
    if a.plot and sigs:
        curves = [(sigs[-1], "signature" if len(sigs) == 1 else f"frame {len(sigs) - 1}", (0, 0, 200))]
        if len(sigs) > 1:
            curves.insert(0, (np.mean(sigs, axis=0), f"mean of {len(sigs)} frames", (40, 40, 40)))
        W = sigs[0].size
        imwrite(a.plot, figures.plot(curves, W + 68, 200, y_label="signature",
                                     title=f"symmetry signature of {os.path.basename(a.input)}"))
    if not a.quiet:
        print(f"signature: {len(sigs)} frame(s), {sigs[0].size} columns -> {a.output}"
              + (f", plot {a.plot}" if a.plot else ""), file=sys.stderr)
    return 0
