"""The inputs every measurement uses; measures nothing itself.

Workload (a): the first frames of the 360-degree video, unwarped to 1024x256
equalised panoramas by dpsym's front end with the centre and ring of the
video's settings.txt; (b): the 640x480 sample image shipped in the package.
prepare() writes both, and meta.json, into the folder the worker processes
read. CONFIGS: the four kernel/thread configurations, a worker process each.
bench/costs.py reads the panorama workload's constants and settings here.
"""

import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DRIVER = os.path.join(HERE, "run.py")  # the command line the worker and memory-probe processes run

DEFAULT_VIDEO = "/work/shared/data/bloggie-catadioptric/input.mp4"
PANO_W, PANO_H = 1024, 256
PANO_DPS = dict(threshold=60.0, band=2, max_radius=48, border="wrap")  # workload (a)

CONFIGS = [("scalar", "1"), ("scalar", "all"), ("fast", "1"), ("fast", "all")]


def cfg_name(kernel, threads):
    return f"{kernel}/{threads}"


def read_settings(path):
    out = {}
    with open(path) as f:
        for line in f:
            if "," in line:
                k, v = line.split(",", 1)
                out[k.strip()] = v.strip()
    return out


def read_frames(video, frames):
    """The first `frames` frames of `video` (cv2.VideoCapture; fewer where it ends or fails)."""
    import cv2
    cap = cv2.VideoCapture(video)
    raw = []
    while len(raw) < frames:
        ok, f = cap.read()
        if not ok:
            break
        raw.append(f)
    cap.release()
    return raw


def prepare(data_dir, video, frames, notes):
    """Raw frames and panoramas of workload (a), the sample of (b); meta.json for the workers."""
    import cv2
    import numpy as np
    import dpsym
    meta = {"video": None}
    sample_path = os.path.join(os.path.dirname(dpsym.__file__), "data", "catadioptric_sample.jpg")
    bgr = cv2.imread(sample_path, cv2.IMREAD_COLOR)
    if bgr is None:
        raise SystemExit(f"bench: cannot read the package sample {sample_path}")
    np.save(os.path.join(data_dir, "sample_bgr.npy"), bgr)
    np.save(os.path.join(data_dir, "sample.npy"), cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))
    meta["sample"] = dict(path=sample_path, size=[bgr.shape[1], bgr.shape[0]])

    settings_path = os.path.join(os.path.dirname(video), "settings.txt")
    if not os.path.isfile(video):
        notes.append(f"**Skipped workload (a)** (panoramas, pipeline, MOG2, frame differencing, numpy peer, "
                     f"profile): the video `{video}` is missing.")
    elif not os.path.isfile(settings_path):
        notes.append(f"**Skipped workload (a)**: `{settings_path}` (centre and ring of the mirror) is missing.")
    else:
        s = read_settings(settings_path)
        pano = None
        raw = read_frames(video, frames)
        if len(raw) < 2:
            notes.append(f"**Skipped workload (a)**: cv2.VideoCapture read {len(raw)} frames of `{video}`.")
        else:
            h, w = raw[0].shape[:2]
            ref = min(w, h) / 2.0  # radius reference: half the smaller image side
            centre = (float(s["OPTICAL_CENTER_X"]) * w, float(s["OPTICAL_CENTER_Y"]) * h)
            inner, outer = float(s["MIN_R_PERCENT"]) * ref, float(s["MAX_R_PERCENT"]) * ref
            try:
                fe = dpsym.OmniFrontEnd(dpsym.PolarUnwrap(centre, inner, outer), (w, h),
                                        panorama=dpsym.PanoramaParams(width=PANO_W, height=PANO_H))
                pano = np.stack([fe(f) for f in raw])
            except Exception as e:
                notes.append(f"**Skipped workload (a)**: dpsym's front end failed on the video frames: "
                             f"`{type(e).__name__}: {e}`.")
                pano = None
        if pano is not None:
            np.save(os.path.join(data_dir, "raw.npy"), np.stack(raw))
            np.save(os.path.join(data_dir, "pano.npy"), pano)
            meta["video"] = dict(path=video, settings_path=settings_path, frames=len(raw), raw_size=[w, h],
                                 centre=list(centre), inner_radius=inner, outer_radius=outer, radius_ref=ref,
                                 settings_size=[s.get("INPUT_WIDTH"), s.get("INPUT_HEIGHT")],
                                 settings={k: s[k] for k in ("OPTICAL_CENTER_X", "OPTICAL_CENTER_Y",
                                                             "MIN_R_PERCENT", "MAX_R_PERCENT")},
                                 angle_shift=s.get("ANGLE_SHIFT"), pano_shape=list(pano.shape[1:]),
                                 pano_dtype=str(pano.dtype))
    with open(os.path.join(data_dir, "meta.json"), "w") as f:
        json.dump(meta, f)
    return meta
