"""Per-frame cost of each matching cost (docs/costs.md) against the default
absolute difference, on 1024x256 panoramas of the catadioptric video (built
as bench/workload.py builds them for bench/run.py: the first frames, polar
unwrap from the video's settings.txt, dpsym's front end, equalised) or,
without the video, on the package's sample. Not a test: prints a Markdown
table for docs/BENCHMARKS.md.

    .venv/bin/python bench/costs.py [--frames 8] [--repeats 5] [--threads 0]

Each configuration is timed round-robin with the others (medians over
rounds), so a change of load on a shared machine hits all of them alike.
"""
import argparse
import os
import platform
import statistics
import sys
import time

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import workload  # noqa: E402  (the panorama workload's constants and settings reader)

import dpsym  # noqa: E402

# the panorama workload of bench/run.py, and each cost with a threshold of the
# same meaning per level: absolute T 60 grey levels; log and normalized T 8
# levels (0.25 natural-log units at log_scale 32); census T 4 bits of 8
CONFIGS = [
    ("absolute (default)", dict()),
    ("log", dict(cost="log", threshold=8.0)),
    ("normalized", dict(cost="normalized", threshold=8.0)),
    ("census h=1", dict(cost="census", threshold=4.0)),
    ("census h=2", dict(cost="census", census_radius=2, threshold=12.0)),
    ("absolute + end_at_saturation", dict(end_at_saturation=True)),
]


def panoramas(frames):
    video = workload.DEFAULT_VIDEO
    settings = os.path.join(os.path.dirname(video), "settings.txt")
    if os.path.isfile(video) and os.path.isfile(settings):
        s = workload.read_settings(settings)
        raw = workload.read_frames(video, frames)
        if raw:
            h, w = raw[0].shape[:2]
            ref = min(w, h) / 2.0
            centre = (float(s["OPTICAL_CENTER_X"]) * w, float(s["OPTICAL_CENTER_Y"]) * h)
            fe = dpsym.OmniFrontEnd(dpsym.PolarUnwrap(centre, float(s["MIN_R_PERCENT"]) * ref,
                                                      float(s["MAX_R_PERCENT"]) * ref), (w, h),
                                    panorama=dpsym.PanoramaParams(width=workload.PANO_W, height=workload.PANO_H))
            return [fe(f) for f in raw], f"{len(raw)} panoramas {workload.PANO_W}x{workload.PANO_H} of {video}"
    path = os.path.join(os.path.dirname(dpsym.__file__), "data", "catadioptric_sample.jpg")
    img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    return [img], f"the package sample {img.shape[1]}x{img.shape[0]} (video missing)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=5, help="rounds over all configurations")
    ap.add_argument("--threads", type=int, default=0, help="cv::setNumThreads for dpsym (0: OpenCV's default)")
    args = ap.parse_args()
    if args.threads:
        dpsym.set_num_threads(args.threads) if hasattr(dpsym, "set_num_threads") else cv2.setNumThreads(args.threads)
    images, what = panoramas(args.frames)
    base = dict(workload.PANO_DPS)
    params = [dpsym.SymmetryParams(**dict(base, **c)) for _, c in CONFIGS]
    times = [[] for _ in CONFIGS]
    transform = [[] for _ in CONFIGS]
    for p in params:  # warm up
        dpsym.symmetry(images[0], p)
    for _ in range(args.repeats):
        for i, p in enumerate(params):
            t0 = time.perf_counter()
            for img in images:
                dpsym.symmetry(img, p)
            times[i].append((time.perf_counter() - t0) * 1e3 / len(images))
            t0 = time.perf_counter()
            for img in images:
                dpsym.cost_image(img, p)
            transform[i].append((time.perf_counter() - t0) * 1e3 / len(images))
    mean_s = [float(np.mean([dpsym.symmetry(img, p).S.mean() for img in images])) for p in params]
    ms = [statistics.median(t) for t in times]
    print(f"Workload: {what}; DPS {base} plus the cost's fields; kernel "
          f"{os.environ.get('DPSYM_KERNEL', 'auto')} (available: {', '.join(dpsym.available_kernels())}); "
          f"{platform.machine()}, {os.cpu_count()} CPUs; median of {args.repeats} rounds.\n")
    print("| configuration | ms per frame | vs default | of which the cost image (ms) | mean S |")
    print("|---|---|---|---|---|")
    for (name, _), m, tr, s in zip(CONFIGS, ms, transform, mean_s):
        print(f"| {name} | {m:.1f} | {m / ms[0]:.2f}x | {statistics.median(tr):.1f} | {s:.1f} |")


if __name__ == "__main__":
    main()
