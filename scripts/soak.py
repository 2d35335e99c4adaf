"""Soak: many frames through the whole pipeline (front end, DPS, axes,
hysteresis, signature, motion, bearing tracker), resident memory sampled
every --every frames from /proc/self/statm, in three set-ups:

  sequential  one MotionDetector, frames in order;
  shared      4 threads sharing one detector, each apply under one lock
              (the detector is not thread-safe; the lock also hands out the
              frames in order, so the results are those of `sequential`);
  per-thread  4 threads, each with its own detector on its own run of
              frames 0..N/4-1 (results: those of `sequential` on them).

A fresh run on the same frames must give identical results (a digest of every
frame's signature, error, ROI and tracks); memory must stay flat after the
warm-up (growth below --max-growth-mb). Frames are synthetic, 320x240 raw
(a textured disc, a figure walking round, noise: the same for a frame index
in every run) -> 360x64 panorama. `make soak` runs 10,000 frames and writes
docs/img/soak_memory.png; tests/python/test_soak.py a short run.

    python scripts/soak.py --frames 10000 --plot docs/img/soak_memory.png
"""

import argparse
import hashlib
import json
import os
import sys
import threading
import time

import cv2
import numpy as np

import dpsym

RAW = (240, 320)  # rows, columns
PANO = (64, 360)
THREADS = 4


def rss_mb() -> float:
    """Resident memory of this process (MB)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def frame(i: int) -> np.ndarray:
    """Raw frame i: a textured mirror disc with a bright figure walking round
    it after frame 20, plus noise; a function of i alone."""
    rng = np.random.default_rng(i)
    img = np.full(RAW, 30, np.uint8)
    cy, cx = RAW[0] // 2, RAW[1] // 2
    for k in range(12):  # fixed texture: spokes of the scene round the mirror
        a = k * np.pi / 6
        cv2.line(img, (cx, cy), (int(cx + 110 * np.cos(a)), int(cy + 110 * np.sin(a))), 60 + 12 * k, 5)
    if i >= 20:
        a = 0.05 * i
        cv2.circle(img, (int(cx + 70 * np.cos(a)), int(cy + 70 * np.sin(a))), 12, 230, -1)
    noise = rng.integers(0, 6, RAW, dtype=np.uint8)
    return cv2.add(img, noise)


def make_detector() -> dpsym.MotionDetector:
    fe = dpsym.OmniFrontEnd(dpsym.PolarUnwrap((RAW[1] / 2, RAW[0] / 2), 20.0, 115.0), (RAW[1], RAW[0]),
                            panorama=dpsym.PanoramaParams(width=PANO[1], height=PANO[0]))
    motion = dpsym.MotionParams(reference_frames=10, tracker=True, peaks=3, update="running")
    return dpsym.MotionDetector(dpsym.PipelineParams(), motion, dpsym.TrackerParams(), front_end=fe)


def digest(r) -> str:
    """A frame's results: signature, error, ROI and tracks."""
    h = hashlib.sha256(np.ascontiguousarray(r.signature).tobytes())
    if not r.is_reference:
        h.update(np.ascontiguousarray(r.error).tobytes())
        h.update(repr((r.roi, r.rois, r.tracks)).encode())
    return h.hexdigest()[:16]


def run_sequential(n: int, every: int, frames=None):
    d = make_detector()
    digests, samples = [], []
    for i in range(n):
        digests.append(digest(d.apply(frames[i] if frames is not None else frame(i))))
        if (i + 1) % every == 0:
            samples.append((i + 1, rss_mb()))
    return digests, samples


def run_shared(n: int, every: int):
    """4 threads, one detector; the lock serialises apply and hands out frames in order."""
    d = make_detector()
    lock = threading.Lock()
    digests = [None] * n
    samples = []
    state = {"next": 0}

    def work():
        while True:
            with lock:
                i = state["next"]
                if i >= n:
                    return
                state["next"] = i + 1
                digests[i] = digest(d.apply(frame(i)))
                if (i + 1) % every == 0:
                    samples.append((i + 1, rss_mb()))

    threads = [threading.Thread(target=work) for _ in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return digests, samples


def run_per_thread(n: int, every: int):
    """4 threads, a detector each, each on frames 0..n/4-1."""
    m = n // THREADS
    out = [None] * THREADS
    samples = []
    done = [0]
    lock = threading.Lock()

    def work(k):
        d = make_detector()
        mine = []
        for i in range(m):
            mine.append(digest(d.apply(frame(i))))
            with lock:
                done[0] += 1
                if done[0] % every == 0:
                    samples.append((done[0], rss_mb()))
        out[k] = mine

    threads = [threading.Thread(target=work, args=(k,)) for k in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return out, samples


def growth(samples, warmup: int) -> float:
    """RSS at the end minus the RSS at the first sample after the warm-up (MB)."""
    after = [mb for f, mb in samples if f >= warmup]
    return (after[-1] - after[0]) if len(after) > 1 else 0.0


def soak(n: int, every: int, warmup_fraction: float = 0.1) -> dict:
    warmup = max(every, int(n * warmup_fraction))
    report = {"frames": n, "every": every, "warmup": warmup, "machine": os.uname().machine}
    t0 = time.perf_counter()
    seq, seq_mem = run_sequential(n, every)
    report["sequential_s"] = time.perf_counter() - t0
    fresh, _ = run_sequential(n, every)
    report["fresh_identical"] = fresh == seq
    t0 = time.perf_counter()
    shared, shared_mem = run_shared(n, every)
    report["shared_s"] = time.perf_counter() - t0
    report["shared_identical"] = shared == seq
    t0 = time.perf_counter()
    per, per_mem = run_per_thread(n, every)
    report["per_thread_s"] = time.perf_counter() - t0
    report["per_thread_identical"] = all(p == seq[:n // THREADS] for p in per)
    report["memory"] = {"sequential": seq_mem, "shared": shared_mem, "per_thread": per_mem}
    report["growth_mb"] = {k: growth(v, warmup) for k, v in report["memory"].items()}
    report["distinct_results"] = len(set(seq))
    return report


def plot(report: dict, path: str) -> None:
    """The memory curves (RSS over frames), drawn with OpenCV."""
    W, H, left, right, top, bottom = 900, 360, 70, 20, 40, 50
    img = np.full((H, W, 3), 255, np.uint8)
    curves = [("sequential", (200, 80, 20)), ("shared", (30, 140, 30)), ("per_thread", (30, 30, 200))]
    pts = [mb for k, _ in curves for _, mb in report["memory"][k]]
    lo, hi = np.floor(min(pts) - 1), np.ceil(max(pts) + 1)
    n = report["frames"]
    X = lambda f: int(left + (W - left - right) * f / n)  # noqa: E731
    Y = lambda mb: int(H - bottom - (H - top - bottom) * (mb - lo) / (hi - lo))  # noqa: E731
    cv2.rectangle(img, (left, top), (W - right, H - bottom), (0, 0, 0), 1)
    for k in range(6):
        f = n * k / 5
        cv2.line(img, (X(f), H - bottom), (X(f), H - bottom + 5), (0, 0, 0), 1)
        cv2.putText(img, f"{int(f)}", (X(f) - 18, H - bottom + 20), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 1,
                    cv2.LINE_AA)
        mb = lo + (hi - lo) * k / 5
        cv2.line(img, (left - 5, Y(mb)), (left, Y(mb)), (0, 0, 0), 1)
        cv2.putText(img, f"{mb:.1f}", (8, Y(mb) + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.line(img, (X(report["warmup"]), top), (X(report["warmup"]), H - bottom), (160, 160, 160), 1)
    for k, (name, colour) in enumerate(curves):
        p = np.array([(X(f), Y(mb)) for f, mb in report["memory"][name]], np.int32)
        if len(p) > 1:
            cv2.polylines(img, [p], False, colour, 2, cv2.LINE_AA)
        label = f"{name.replace('_', '-')}: +{report['growth_mb'][name]:.2f} MB after warm-up"
        cv2.line(img, (left + 15, top + 18 + 18 * k), (left + 40, top + 18 + 18 * k), colour, 2)
        cv2.putText(img, label, (left + 48, top + 22 + 18 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1,
                    cv2.LINE_AA)
    cv2.putText(img, f"dpsym soak: resident memory (MB) over {n} frames per run "
                     f"(320x240 raw -> 360x64 panorama, {report['machine']})", (left, 24),
                cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "frames (per-thread: all 4 threads' frames)", (W // 2 - 150, H - 12),
                cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    if not cv2.imwrite(path, img):
        raise OSError(f"cannot write {path}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=10000)
    ap.add_argument("--every", type=int, default=100, help="sample RSS every N frames")
    ap.add_argument("--max-growth-mb", type=float, default=8.0)
    ap.add_argument("--plot", help="write the memory curves to this PNG")
    ap.add_argument("--json", help="write the report to this file")
    a = ap.parse_args(argv)
    report = soak(a.frames, a.every)
    if a.plot:
        plot(report, a.plot)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=1)
    print(json.dumps({k: v for k, v in report.items() if k != "memory"}, indent=1))
    ok = (report["fresh_identical"] and report["shared_identical"] and report["per_thread_identical"]
          and all(g < a.max_growth_mb for g in report["growth_mb"].values()))
    print("soak:", "passed" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
