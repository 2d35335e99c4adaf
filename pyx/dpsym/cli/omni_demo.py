"""``python -m dpsym.cli.omni_demo``: raw catadioptric image -> panorama -> signature.

Reads the catadioptric sample picture that ships with the package (OpenCV's
ccalib sample, Apache-2.0, see ``data/NOTICE``; a real 640x480 image of a
camera looking up into a mirror, with no calibration), or ``--input``. The
mirror rim is found with :func:`dpsym.estimate_mirror_region`; having no
calibration, the panorama is a :class:`dpsym.PolarUnwrap` (linear in radius)
of the largest annulus around the rim's centre that lies on the image, from
``--inner`` times the rim radius (hiding the camera's own reflection). The
front end (pre-processing + remap) and the signature pipeline then run with
their default parameters.

Writes to ``--output``:
``omni_raw.png`` (the raw image, half size, with the annulus and the bearings
0 / +90 / 180 / -90 marked), ``omni_panorama.png`` (the panorama DPS sees) and
``omni_signature.png`` (the panorama with its symmetry axes after hysteresis
in red, above the signature, column for column).
"""

import argparse
import os
import sys
import time

import cv2
import numpy as np

from .. import PanoramaParams, SignaturePipeline, estimate_mirror_region
from ..data import sample_path
from ..frontend import polar_front_end
from .errors import UsageError
from .options import finite, integer, output_folder

_PNG = [cv2.IMWRITE_PNG_COMPRESSION, 9]


def _bearing_ticks(img, remapper, radius_scale=1.0):
    """Marks bearings 0, +90, 180, -90 on the raw image (lines from the centre)."""
    m = remapper.model
    cx, cy = m.centre
    W = remapper.params.width
    for bearing, label in ((0, "0"), (90, "+90"), (180, "180"), (-90, "-90")):
        col = ((bearing + 180) * W / 360 - 0.5) % W
        top = remapper.to_image([col, -0.5])
        bottom = remapper.to_image([col, remapper.params.height - 0.5])
        p0 = tuple(int(round(v * radius_scale)) for v in bottom)
        p1 = tuple(int(round(v * radius_scale)) for v in top)
        cv2.line(img, p0, p1, (0, 255, 255), 1, cv2.LINE_AA)
        d = np.subtract(p1, p0).astype(float)
        d /= max(1e-9, np.linalg.norm(d))
        q = (int(p1[0] - d[0] * 14 - 8), int(p1[1] - d[1] * 14 + 4))
        cv2.putText(img, label, q, cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 255, 255), 1, cv2.LINE_AA)
    # the direction of increasing bearing: a short arc at 0..+30 degrees
    arc = [remapper.to_image([((b + 180) * W / 360 - 0.5) % W, remapper.params.height * 0.15])
           for b in np.linspace(0, 30, 12)]
    pts = (np.array(arc) * radius_scale).round().astype(np.int32)
    cv2.polylines(img, [pts], False, (0, 255, 255), 1, cv2.LINE_AA)
    cv2.circle(img, tuple(int(v) for v in pts[-1]), 3, (0, 255, 255), -1, cv2.LINE_AA)


def _signature_plot(signature, height=140):
    W = signature.size
    plot = np.full((height, W, 3), 255, np.uint8)
    top = max(float(signature.max()), 1.0)
    ys = (height - 8 - signature / top * (height - 16)).round().astype(np.int32)
    pts = np.stack([np.arange(W), ys], 1).astype(np.int32)
    for b in (-90, 0, 90):
        x = int(round((b + 180) * W / 360 - 0.5))
        cv2.line(plot, (x, 0), (x, height - 1), (200, 200, 200), 1)
        cv2.putText(plot, f"{b:+d}" if b else "0", (x + 3, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.35,
                    (120, 120, 120), 1, cv2.LINE_AA)
    cv2.polylines(plot, [pts], False, (40, 40, 40), 1, cv2.LINE_AA)
    return plot


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m dpsym.cli.omni_demo", description=__doc__.splitlines()[0])
    ap.add_argument("--input", default=sample_path(), help="raw catadioptric image (default: embedded sample)")
    ap.add_argument("--output", default="dpsym-omni-demo", help="output folder")
    ap.add_argument("--inner", type=finite, default=0.2,
                    help="inner radius of the unwrap as a fraction of the rim radius (default 0.2)")
    ap.add_argument("--width", type=integer, default=720, help="panorama width (default 720)")
    args = ap.parse_args(argv)
    if not 0 <= args.inner < 1:
        ap.error(f"argument --inner: expected a number in [0, 1), got {args.inner:g}")
    try:
        PanoramaParams(width=args.width)
    except ValueError as e:
        ap.error(f"argument --width: {e}")
    try:
        output_folder(args.output, "--output")
    except UsageError as e:
        ap.error(str(e))

    raw = cv2.imread(args.input, cv2.IMREAD_COLOR)
    if raw is None:
        ap.error(f"cannot read image {args.input}")
    rim = estimate_mirror_region(raw)
    fe = polar_front_end(raw, args.inner, args.width)
    pipeline = SignaturePipeline(front_end=fe)
    t0 = time.perf_counter()
    res = pipeline.compute(raw)
    elapsed = time.perf_counter() - t0

    os.makedirs(args.output, exist_ok=True)
    paths = []
    # raw, half size, with the mirror rim (thin), the annulus used and the bearings
    small = cv2.resize(raw, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
    region = fe.region
    c = tuple(int(round(v * 0.5)) for v in region.centre)
    cv2.circle(small, c, int(round(rim.outer_radius * 0.5)), (255, 160, 0), 1, cv2.LINE_AA)
    for r in (region.inner_radius, region.outer_radius):
        cv2.circle(small, c, int(round(r * 0.5)), (0, 200, 0), 1, cv2.LINE_AA)
    _bearing_ticks(small, fe.remapper, 0.5)
    paths.append(os.path.join(args.output, "omni_raw.png"))
    cv2.imwrite(paths[-1], small, _PNG)

    pano = res.panorama
    paths.append(os.path.join(args.output, "omni_panorama.png"))
    cv2.imwrite(paths[-1], pano, _PNG)

    overlay = cv2.cvtColor(pano, cv2.COLOR_GRAY2BGR) if pano.ndim == 2 else pano.copy()
    overlay[res.hysteresis > 0] = (0, 0, 255)
    sheet = np.vstack([overlay, np.full((4, pano.shape[1], 3), 255, np.uint8), _signature_plot(res.signature)])
    paths.append(os.path.join(args.output, "omni_signature.png"))
    cv2.imwrite(paths[-1], sheet, _PNG)

    h, w = raw.shape[:2]
    print(f"input      {args.input} ({w}x{h})")
    print(f"rim        centre ({rim.centre[0]:.1f}, {rim.centre[1]:.1f}), radius {rim.outer_radius:.1f}")
    print(f"model      {fe.model}")
    print(f"panorama   {pano.shape[1]}x{pano.shape[0]}")
    print(f"signature  {res.signature.size} columns, max {res.signature.max():g} at bearing "
          f"{(int(np.argmax(res.signature)) + 0.5) * 360 / res.signature.size - 180:.2f} deg")
    print(f"time       {elapsed * 1e3:.1f} ms (front end + DPS + axes + hysteresis + signature)")
    for p in paths:
        print(f"wrote      {os.path.abspath(p)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
