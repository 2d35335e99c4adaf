"""``dpsym symmetry IN -o S.png``: the DPS symmetry image and axes image of one picture.

    dpsym symmetry picture.png -o S.png                 # and S_axes.png
    dpsym symmetry raw.jpg -o S.png --polar             # of its panorama (border wrap)

A 16-bit PNG/TIFF keeps the raw values of S = PL + PR; other formats are
scaled to 0..255.
"""

from __future__ import annotations

import os
import sys
import time

import cv2

from .. import SignaturePipeline, row_maxima
from .. import symmetry as dps_symmetry
from ..frames import open_frames
from .errors import Invocation, UsageError
from .options import common, front_end_options, front_end_spec, imwrite, output_file, params_options, \
    pipeline_params

NAME = "symmetry"
SUMMARY = "DPS symmetry image and axes image of one picture"


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=SUMMARY,
                       description="The DPS symmetry image S (PL + PR per pixel) and the axes after non-maxima "
                                   "suppression of one picture, or of its panorama with a front-end option. A "
                                   "16-bit PNG/TIFF keeps the raw values, other formats are scaled to 0..255.")
    p.add_argument("input", metavar="IN", help="an image")
    p.add_argument("-o", "--output", required=True, metavar="S_IMAGE")
    p.add_argument("--axes", metavar="AXES_IMAGE", help="the axes image (default: S_IMAGE with _axes)")
    p.add_argument("--grey", action="store_true", help="convert a colour picture to grey first (default: DPS on "
                                                       "all channels)")
    params_options(p, motion=False)
    front_end_options(p, default_polar=False, panorama_flag=False)
    common(p)
    p.set_defaults(func=run)


def run(a, inv: Invocation) -> int:
    fes = front_end_spec(a, default_polar=False)
    pp, _ = pipeline_params(a)
    output_file(a.output, "-o", "image")
    axes_out = a.axes or "{0}_axes{1}".format(*os.path.splitext(a.output))
    output_file(axes_out, "--axes" if a.axes else "-o (its axes image)", "image")
    src = open_frames(a.input, limit=1, color=None)  # as it is: grey stays grey, colour stays colour
    if src.kind != "image":
        raise UsageError(f"{a.input}: symmetry takes one image (use signature or track for sequences)")
    with src:
        _, _, frame = next(iter(src))
    fe = fes.build(frame)
    t0 = time.perf_counter()
    if fe is not None:  # a panorama: the pipeline, border wrap
        res = SignaturePipeline(pp, front_end=fe).compute(frame)
        S, N = res.symmetry, res.axes
        image = res.panorama
    else:  # any picture: DPS as configured, the axes with the same border
        image = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if a.grey and frame.ndim == 3 else frame
        sym = pp.symmetry
        if a.params is None and a.border is None:
            sym.border = "clip"  # a picture, not a panorama: no wrap unless asked for
        S = dps_symmetry(image, sym).S
        N = row_maxima(S, pp.axes.radius, sym.border)
    elapsed = time.perf_counter() - t0
    for path, img in ((a.output, S), (axes_out, N)):
        if not path.lower().endswith((".png", ".tif", ".tiff")):  # 8-bit formats: scaled to 0..255
            imwrite(path, cv2.normalize(img, None, 0, 255, cv2.NORM_MINMAX, cv2.CV_8U))
        else:
            imwrite(path, img)
    if not a.quiet:
        print(f"symmetry: {a.input} ({image.shape[1]}x{image.shape[0]}) S in [0, {int(S.max())}], "
              f"{int((N > 0).sum())} axis pixels, {elapsed * 1e3:.1f} ms -> {a.output}, {axes_out}",
              file=sys.stderr)
    return 0
