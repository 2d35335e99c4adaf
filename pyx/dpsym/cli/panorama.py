"""``dpsym panorama IN -o OUT``: raw catadioptric image, video or folder -> panorama(s).

    dpsym panorama raw.jpg -o pano.png
    dpsym panorama raw.mp4 -o panos.mp4 --hyperbolic 30,20,400 --centre 320,240

OUT is an image for an image, a video (.mp4/.avi) or a folder
(``panorama_00000.png`` ...) for a sequence; the front end is the polar
unwrap of the rim found on the first frame unless a model is given.
"""

from __future__ import annotations

import os
import sys
from typing import Optional

import cv2

from .. import OmniFrontEnd
from ..frames import IMAGE_EXTENSIONS, VIDEO_EXTENSIONS, VideoSink, close_all
from .errors import Invocation, UsageError
from .options import VIDEO_OUTPUTS, bag_options, common, front_end_options, front_end_spec, imwrite, open_input, \
    output_file, output_folder

NAME = "panorama"
SUMMARY = "raw catadioptric image, video or folder -> panorama(s)"


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=SUMMARY,
                       description="Unwarp raw catadioptric frames to 360-degree panoramas (pre-processing: "
                                   "mirror region, median, equalisation). OUT: an image for an image, a video "
                                   "(.mp4/.avi) or a folder for a sequence.")
    p.add_argument("input", metavar="IN", help="image, video, image folder, camera index or ROS bag (--topic)")
    p.add_argument("-o", "--output", required=True, metavar="OUT")
    front_end_options(p, default_polar=True, panorama_flag=False)
    bag_options(p)
    common(p)
    p.set_defaults(func=run)


def run(a, inv: Invocation) -> int:
    fes = front_end_spec(a, default_polar=True)
    out = a.output
    ext = os.path.splitext(out)[1].lower()
    src = open_input(a)
    if src.kind == "image":
        output_file(out, "-o", "image")  # an image for an image
    elif ext in VIDEO_EXTENSIONS or ext in VIDEO_OUTPUTS:
        output_file(out, "-o", "video")
    elif ext in IMAGE_EXTENSIONS or (os.path.exists(out) and not os.path.isdir(out)):
        raise UsageError(f"-o {out}: {src.name} is a sequence: give a video file name ({', '.join(VIDEO_OUTPUTS)}) "
                         f"or a folder")
    else:  # a folder of PNGs
        output_folder(out, "-o")
        os.makedirs(out, exist_ok=True)
    fe: Optional[OmniFrontEnd] = None
    sink = VideoSink(out, src.fps) if src.kind != "image" and out.lower().endswith(VIDEO_EXTENSIONS) else None
    prog = inv.progress(src.count if src.kind != "image" else None, "panorama", a.quiet or src.kind == "image")
    n = 0
    try:
        with src:
            for i, _, frame in src:
                if fe is None:
                    fe = fes.required(frame)
                pano = fe(frame)
                if src.kind == "image":
                    imwrite(out, pano)
                elif sink is not None:
                    sink.write(pano if pano.ndim == 3 else cv2.cvtColor(pano, cv2.COLOR_GRAY2BGR))
                else:
                    imwrite(os.path.join(out, f"panorama_{i:05d}.png"), pano)
                n += 1
                prog.update()
    except BaseException as e:  # a failure of the video's own does not replace e
        prog.close()
        close_all([sink], e)
        raise
    prog.close()
    close_all([sink])
    if not a.quiet and fe is not None:
        print(f"panorama: {n} frame(s) of {src.name} -> {out} ({fe.panorama.width}x{fe.panorama.height}, "
              f"{fe.model!r})", file=sys.stderr)
    return 0
