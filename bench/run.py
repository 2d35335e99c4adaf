#!/usr/bin/env python3
"""dpsym benchmark suite: DPS kernels, thread counts, the signature pipeline and its peers.

    make bench                                   # what to run (sets up .venv first)
    .venv/bin/python bench/run.py --output docs/BENCHMARKS.md [--frames 20] [--quick]

Prints the tables (Markdown) and, with --output, writes them to that file.
Every configuration runs in its own worker process (environment set at
start: DPSYM_KERNEL=scalar or unset, OPENCV_FOR_THREADS_NUM=1 or unset, see
"threads" below); the parent drives the workers round-robin, one repeat at a
time, so that a change of load on a shared machine hits all configurations
alike. Compare the ratios within one run, not absolute times across runs.

Workloads: (a) the first --frames frames of the 360-degree video
/work/shared/data/bloggie-catadioptric/input.mp4 (LGPL, read at run time and
never copied), unwarped to 1024x256 equalised panoramas by dpsym's front end
with the centre and ring of the video's settings.txt; (b) the 640x480 sample
image shipped in the dpsym package. Details in the generated file.
"""

import argparse
import datetime
import hashlib
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)

DEFAULT_VIDEO = "/work/shared/data/bloggie-catadioptric/input.mp4"
PANO_W, PANO_H = 1024, 256
PANO_DPS = dict(threshold=60.0, band=2, max_radius=48, border="wrap")  # workload (a)
IMGSYM_SIZE = (400, 300)
IMGSYM_DETECTORS = ("xfeatures", "wavelets", "nxc")
RSS_WIDTH, RSS_RADIUS = 40001, 20000
RSS_TIMEOUT = 120.0
RSS_AS_LIMIT = 12 << 30  # address-space guard for the memory probe (shared machine)
TARGET_MB = 100

CONFIGS = [("scalar", "1"), ("scalar", "all"), ("fast", "1"), ("fast", "all")]


def cfg_name(kernel, threads):
    return f"{kernel}/{threads}"


# =========================================================================
# Worker process: one configuration, driven over stdin/stdout (JSON lines).
# =========================================================================

class Worker:
    def __init__(self, data_dir):
        import numpy as np
        import dpsym
        self.np = np
        self.dpsym = dpsym
        self.data_dir = data_dir
        with open(os.path.join(data_dir, "meta.json")) as f:
            self.meta = json.load(f)
        self.raw = self.pano = None
        if self.meta.get("video"):
            self.raw = np.load(os.path.join(data_dir, "raw.npy"))
            self.pano = np.load(os.path.join(data_dir, "pano.npy"))
        self.sample = np.load(os.path.join(data_dir, "sample.npy"))
        self.pano_params = dpsym.SymmetryParams(**PANO_DPS)
        self.fe = None
        import cv2
        self.cv2 = cv2
        if os.environ.get("BENCH_THREADS") == "1":
            cv2.setNumThreads(1)  # the wheel's own OpenCV (MOG2, absdiff): one thread too

    # ---- helpers
    def _front_end(self):
        if self.fe is None:
            m = self.meta["video"]
            dp = self.dpsym
            self.fe = dp.OmniFrontEnd(dp.PolarUnwrap(tuple(m["centre"]), m["inner_radius"], m["outer_radius"]),
                                      tuple(m["raw_size"]), panorama=dp.PanoramaParams(width=PANO_W, height=PANO_H))
        return self.fe

    def _images(self, workload):
        if workload == "pano":
            return list(self.pano), self.pano_params
        return [self.sample], self.dpsym.SymmetryParams()

    # ---- tasks
    def task_info(self):
        import cv2
        return dict(pid=os.getpid(), affinity=sorted(os.sched_getaffinity(0)),
                    env={k: os.environ.get(k) for k in ("DPSYM_KERNEL", "OPENCV_FOR_THREADS_NUM")},
                    opencv_threads=opencv_num_threads(), cv2_threads=cv2.getNumThreads(),
                    cv2_version=cv2.__version__, dpsym_version=self.dpsym.__version__,
                    dpsym_file=self.dpsym.__file__, kernel_report=kernel_report(self.dpsym))

    def task_probe(self, repeats=3):
        """Thread check: wall and CPU time of DPS on the panoramas (or the sample)."""
        imgs = list(self.pano) if self.pano is not None else [self.sample] * 4
        params = self.pano_params if self.pano is not None else self.dpsym.SymmetryParams()
        self.dpsym.symmetry(imgs[0], params)
        walls, ratios = [], []
        for _ in range(repeats):
            c0, t0 = time.process_time(), time.perf_counter()
            for im in imgs:
                self.dpsym.symmetry(im, params)
            wall = time.perf_counter() - t0
            walls.append(wall / len(imgs) * 1e3)
            ratios.append((time.process_time() - c0) / wall)
        return dict(ms=min(walls), cpu_per_wall=max(ratios), os_threads=len(os.listdir("/proc/self/task")),
                    opencv_threads=opencv_num_threads())

    def task_dps_results(self, workload):
        """Hash of every output (to compare kernels) and the exact DP cell count per frame."""
        from cells import dp_cells
        imgs, params = self._images(workload)
        h = hashlib.sha1()
        cells = []
        for im in imgs:
            r = self.dpsym.symmetry(im, params)
            for a in (r.S, r.PL, r.PR, r.cost):
                h.update(self.np.ascontiguousarray(a).tobytes())
            cells.append(dp_cells(r.PL, r.PR, mask=params.mask, band=params.band, sector=params.sector,
                                  custom_mask=params.custom_mask))
        return dict(hash=h.hexdigest(), cells_per_frame=statistics.mean(cells), frames=len(imgs))

    def task_dps(self, workload):
        """One repeat: ms per frame of dpsym.symmetry over the workload's images."""
        imgs, params = self._images(workload)
        sym = self.dpsym.symmetry
        c0, t0 = time.process_time(), time.perf_counter()
        for im in imgs:
            sym(im, params)
        wall = time.perf_counter() - t0
        return dict(ms=wall / len(imgs) * 1e3, cpu=(time.process_time() - c0) / wall)

    def _pipeline_params(self):
        p = self.dpsym.PipelineParams()
        p.symmetry.threshold = PANO_DPS["threshold"]
        p.symmetry.band = PANO_DPS["band"]
        p.symmetry.max_radius = PANO_DPS["max_radius"]
        p.symmetry.border = PANO_DPS["border"]
        return p

    def task_pipeline(self, with_mog2=False):
        """One repeat: ms per raw frame of MotionDetector.apply (front end .. ROI), fresh detector;
        with_mog2: then one repeat of MOG2 on the panoramas (a pair measured back to back)."""
        det = self.dpsym.MotionDetector(self._pipeline_params(), self.dpsym.MotionParams(),
                                        front_end=self._front_end())
        c0, t0 = time.process_time(), time.perf_counter()
        for f in self.raw:
            r = det.apply(f)
        wall = time.perf_counter() - t0
        out = dict(ms=wall / len(self.raw) * 1e3, cpu=(time.process_time() - c0) / wall,
                   last_roi=None if r.roi is None else [int(r.roi.center), float(r.roi.bearing)])
        if with_mog2:
            out["mog2"] = self.task_mog2()
        return out

    def task_mog2(self):
        """One repeat: ms per panorama of MOG2 apply, a fresh subtractor over the sequence."""
        cv2 = self.cv2
        sub = cv2.createBackgroundSubtractorMOG2()
        c0, t0 = time.process_time(), time.perf_counter()
        for p in self.pano:
            sub.apply(p)
        wall = time.perf_counter() - t0
        return dict(ms=wall / len(self.pano) * 1e3, cpu=(time.process_time() - c0) / wall)

    def task_framediff(self):
        """One repeat: ms per panorama of |frame - previous| and its column sums."""
        cv2 = self.cv2
        t0 = time.perf_counter()
        for i in range(1, len(self.pano)):
            d = cv2.absdiff(self.pano[i], self.pano[i - 1])
            cv2.reduce(d, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32S)
        return (time.perf_counter() - t0) / (len(self.pano) - 1) * 1e3

    def task_numpy_check(self):
        """The numpy peer against dpsym.symmetry: the spec's worked example and random images."""
        from numpy_dps import numpy_symmetry
        np = self.np
        problems = []
        row = np.array([[5, 3, 1, 4, 9, 4, 1, 3, 5, 7, 0, 0, 2]], np.uint8)
        PL, PR, cost, _ = numpy_symmetry(row, threshold=5, band=2, max_radius=64, border="clip")
        want_pl = [0, 1, 2, 1, 4, 5, 4, 4, 2, 3, 0, 1, 0]
        want_pr = [0, 0, 1, 3, 4, 3, 4, 2, 3, 2, 2, 0, 0]
        if PL[0].tolist() != want_pl or PR[0].tolist() != want_pr:
            problems.append(f"worked example (docs/DPS.md): PL {PL[0].tolist()} PR {PR[0].tolist()}")
        rng = np.random.default_rng(12345)
        cases = 0
        for border in ("clip", "wrap"):
            for band in (0, 1, 2, 3):
                for T in (0.0, 7.0, 40.0, 300.0):
                    levels = int(rng.integers(2, 9))
                    img = (rng.integers(0, levels, (9, 57)) * (255 // levels)).astype(np.uint8)
                    w = tuple(float(x) for x in rng.choice([0.5, 1.0, 2.0], 3))
                    kw = dict(threshold=T, weights=w, band=band, max_radius=20, border=border)
                    ref = self.dpsym.symmetry(img, **kw)
                    PL, PR, cost, steps = numpy_symmetry(img, **kw)
                    cases += 1
                    for name, a, b in (("PL", PL, ref.PL), ("PR", PR, ref.PR), ("cost", cost, ref.cost)):
                        if a.shape != b.shape or not np.array_equal(a, b):
                            bad = np.argwhere(a != b)
                            problems.append(f"{name} differs ({border}, band {band}, T {T}, w {w}): "
                                            f"{len(bad)} pixels, first {bad[:3].tolist()}")
                    if not np.array_equal(steps, np.maximum(PL, PR)):
                        problems.append(f"last step != max(PL, PR) ({border}, band {band}, T {T})")
        return dict(cases=cases, problems=problems)

    def task_numpy(self, workload, frames):
        """One repeat: ms per frame of the numpy peer, then of dpsym.symmetry on the same frames (a pair)."""
        from numpy_dps import numpy_symmetry
        imgs, params = self._images(workload)
        imgs = imgs[:frames]
        kw = dict(threshold=params.threshold, weights=params.weights, band=params.band,
                  max_radius=params.max_radius, border=params.border)
        t0 = time.perf_counter()
        for im in imgs:
            numpy_symmetry(im, **kw)
        ms = (time.perf_counter() - t0) / len(imgs) * 1e3
        reps = 5
        t0 = time.perf_counter()
        for _ in range(reps):
            for im in imgs:
                self.dpsym.symmetry(im, params)
        return dict(ms=ms, dps_ms=(time.perf_counter() - t0) / (reps * len(imgs)) * 1e3)

    def task_profile(self):
        """One repeat: ms per frame of each pipeline stage, called one by one."""
        dp = self.dpsym
        fe = self._front_end()
        p = self._pipeline_params()
        border = p.symmetry.border
        ab = border if p.axes.border == "follow_symmetry" else p.axes.border
        hb = border if p.hysteresis.border == "follow_symmetry" else p.hysteresis.border
        motion = dp.MotionParams()
        stages = dict.fromkeys(("front end", "DPS", "axes", "hysteresis", "signature", "error + ROI"), 0.0)
        ref = None
        clock = time.perf_counter
        for f in self.raw:
            t0 = clock(); pano = fe(f)
            t1 = clock(); S = dp.symmetry(pano, p.symmetry).S
            t2 = clock(); N = dp.row_maxima(S, p.axes.radius, ab)
            t3 = clock(); H = dp.hysteresis(N, p.hysteresis.low, p.hysteresis.high, hb, p.hysteresis.binary)
            t4 = clock(); s = dp.signature(H)
            t5 = clock()
            if ref is None:
                ref = s
            dp.motion_roi(dp.signature_error(ref, s), motion.roi_width, motion.smoothing)
            t6 = clock()
            for k, dt in zip(stages, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5)):
                stages[k] += dt
        return {k: v / len(self.raw) * 1e3 for k, v in stages.items()}

    def task_imgsym(self, detector, repeats):
        """ms per call of one imgsym mirror-axis detector on the 400x300 image; dpsym beside it."""
        import imgsym  # noqa: F401  (ImportError -> reported as skipped)
        cv2, np = self.cv2, self.np
        bgr = np.load(os.path.join(self.data_dir, "sample_bgr.npy"))
        small = cv2.resize(bgr, IMGSYM_SIZE, interpolation=cv2.INTER_AREA)
        times = []
        axes = None
        for _ in range(repeats):
            t0 = time.perf_counter()
            axes = imgsym.detect_axes(small, detector=detector)
            times.append((time.perf_counter() - t0) * 1e3)
        return dict(ms=times, axes=len(axes[0]))

    def task_dps_small(self, repeats):
        """dpsym.symmetry (defaults) on the same 400x300 image, grey: ms per call."""
        cv2, np = self.cv2, self.np
        bgr = np.load(os.path.join(self.data_dir, "sample_bgr.npy"))
        grey = cv2.cvtColor(cv2.resize(bgr, IMGSYM_SIZE, interpolation=cv2.INTER_AREA), cv2.COLOR_BGR2GRAY)
        self.dpsym.symmetry(grey)
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            self.dpsym.symmetry(grey)
            times.append((time.perf_counter() - t0) * 1e3)
        return dict(ms=times)

    def task_warm(self):
        """Untimed first calls (tables, thread pools, caches)."""
        if self.pano is not None:
            self.dpsym.symmetry(self.pano[0], self.pano_params)
            self._front_end()(self.raw[0])
        self.dpsym.symmetry(self.sample)
        return True


def opencv_num_threads():
    """cv::getNumThreads() of the Debian libopencv_core dpsym links (not the cv2 wheel's copy)."""
    import ctypes
    try:
        with open("/proc/self/maps") as f:
            paths = {line.split()[-1] for line in f if "libopencv_core.so" in line}
        if not paths:
            return None
        lib = ctypes.CDLL(sorted(paths)[0])
        return int(lib._ZN2cv13getNumThreadsEv())
    except Exception:
        return None


def kernel_report(dpsym):
    """Whatever the module says about its DPS kernels (names containing 'kernel')."""
    out = {}
    for mod in (dpsym, getattr(dpsym, "_symmetry", None)):
        if mod is None:
            continue
        for name in dir(mod):
            if "kernel" not in name.lower() or name.startswith("__"):
                continue
            v = getattr(mod, name)
            if callable(v):
                try:
                    v = v()
                except Exception:
                    continue
            out[name] = repr(v)[:200]
    return out


def worker_main(data_dir):
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # library output goes to the log, stdout carries the protocol only
    sys.stdout = sys.stderr
    try:
        w = Worker(data_dir)
        proto.write(json.dumps({"ok": True, "value": w.task_info()}) + "\n")
    except Exception:
        proto.write(json.dumps({"ok": False, "error": traceback.format_exc()}) + "\n")
        return
    for line in sys.stdin:
        req = json.loads(line)
        try:
            resp = {"ok": True, "value": getattr(w, "task_" + req["task"])(**req.get("args", {}))}
        except Exception as e:
            resp = {"ok": False, "error": traceback.format_exc(), "type": type(e).__name__, "msg": str(e)}
        proto.write(json.dumps(resp) + "\n")


# =========================================================================
# Parent side
# =========================================================================

class TaskError(RuntimeError):
    def __init__(self, resp):
        super().__init__(resp.get("msg") or resp.get("error"))
        self.resp = resp


class Proc:
    """A worker process with its environment; call(task, **args) -> value."""

    def __init__(self, name, data_dir, env_set, env_unset=(), pin=None):
        self.name = name
        env = dict(os.environ)
        for k in env_unset:
            env.pop(k, None)
        env.update(env_set)
        self.log_path = os.path.join(data_dir, f"worker-{name.replace('/', '-')}.log")
        self.log = open(self.log_path, "w")
        pre = (lambda: os.sched_setaffinity(0, pin)) if pin else None
        self.p = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--worker", data_dir],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log,
                                  env=env, text=True, bufsize=1, preexec_fn=pre, cwd=HERE)
        self.info = self._read()

    def _read(self):
        line = self.p.stdout.readline()
        if not line:
            self.log.flush()
            raise RuntimeError(f"worker {self.name} died; its log:\n{tail(self.log_path)}")
        resp = json.loads(line)
        if not resp["ok"]:
            raise TaskError(resp)
        return resp["value"]

    def call(self, task, **args):
        self.p.stdin.write(json.dumps({"task": task, "args": args}) + "\n")
        self.p.stdin.flush()
        return self._read()

    def close(self):
        try:
            self.p.stdin.close()
            self.p.wait(timeout=30)
        except Exception:
            self.p.kill()
            self.p.wait()
        self.log.close()


def tail(path, n=30):
    try:
        with open(path) as f:
            return "".join(f.readlines()[-n:])
    except OSError:
        return ""


def rounds(procs, task, args, min_rounds, max_rounds, budget_s, value=lambda v: v):
    """Round-robin repeats: each round asks every worker for one repeat."""
    out = {p.name: [] for p in procs}
    t0 = time.perf_counter()
    n = 0
    while True:
        order = procs if n % 2 == 0 else procs[::-1]
        for p in order:
            out[p.name].append(value(p.call(task, **(args(p) if callable(args) else args))))
        n += 1
        el = time.perf_counter() - t0
        if n >= max_rounds or (n >= min_rounds and el + el / n > budget_s):
            return out


def med(xs):
    return statistics.median(xs) if xs else float("nan")


def log(msg):
    print(f"[bench {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


# ----------------------------------------------------------------- inputs

def read_settings(path):
    out = {}
    with open(path) as f:
        for line in f:
            if "," in line:
                k, v = line.split(",", 1)
                out[k.strip()] = v.strip()
    return out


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
        cap = cv2.VideoCapture(video)
        raw = []
        while len(raw) < frames:
            ok, f = cap.read()
            if not ok:
                break
            raw.append(f)
        cap.release()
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


# ----------------------------------------------------------------- threads

def linked_threading():
    """TBB / OpenMP libraries the dpsym extension modules load (ldd)."""
    import glob
    import dpsym
    found = {}
    for so in sorted(glob.glob(os.path.join(os.path.dirname(dpsym.__file__), "*.so"))):
        try:
            out = subprocess.run(["ldd", so], capture_output=True, text=True, timeout=30).stdout
        except Exception:
            continue
        libs = [ln.split()[0] for ln in out.splitlines()
                if any(k in ln for k in ("libtbb", "libgomp", "libomp", "libiomp"))]
        found[os.path.basename(so)] = libs
        for ln in out.splitlines():
            if "libopencv_core.so" in ln and "=>" in ln:
                core = ln.split("=>")[1].split("(")[0].strip()
                found.setdefault("_core", core)
    core = found.pop("_core", None)
    info = {"modules": found, "core": core, "core_libs": [], "framework": None}
    if core:
        out = subprocess.run(["ldd", core], capture_output=True, text=True, timeout=30).stdout
        info["core_libs"] = [ln.split()[0] for ln in out.splitlines()
                             if any(k in ln for k in ("libtbb", "libgomp", "libomp", "libiomp"))]
        import re
        with open(core, "rb") as f:
            mt = re.search(rb"Parallel framework:\s*([^\n]+)", f.read())
        if mt:
            info["framework"] = mt.group(1).decode(errors="replace").strip()
    return info


def reads_kernel_variable():
    """Whether any dpsym extension module contains the string DPSYM_KERNEL (i.e. can read it)."""
    import glob
    import dpsym
    hits = []
    for so in glob.glob(os.path.join(os.path.dirname(dpsym.__file__), "*.so")):
        with open(so, "rb") as f:
            if b"DPSYM_KERNEL" in f.read():
                hits.append(os.path.basename(so))
    return sorted(hits)


def check_threads(data_dir):
    """Does the Debian OpenCV honour OPENCV_FOR_THREADS_NUM=1? If not, what does."""
    res = {"rows": []}
    all_p = Proc("probe-all", data_dir, {}, ("OPENCV_FOR_THREADS_NUM", "DPSYM_KERNEL"))
    var_p = Proc("probe-var", data_dir, {"OPENCV_FOR_THREADS_NUM": "1"}, ("DPSYM_KERNEL",))
    cpu0 = min(os.sched_getaffinity(0))
    aff_p = Proc("probe-affinity", data_dir, {"OPENCV_FOR_THREADS_NUM": "1"}, ("DPSYM_KERNEL",), pin={cpu0})
    procs = [all_p, var_p, aff_p]
    try:
        for p in procs:
            p.call("warm")
        probes = rounds(procs, "probe", {}, 2, 2, 0)
        labels = {"probe-all": "unset (all cores)", "probe-var": "OPENCV_FOR_THREADS_NUM=1",
                  "probe-affinity": f"OPENCV_FOR_THREADS_NUM=1 + CPU affinity {{{cpu0}}} (as `taskset -c {cpu0}`)"}
        for p in procs:
            rs = probes[p.name]
            res["rows"].append(dict(label=labels[p.name], ms=min(r["ms"] for r in rs),
                                    cpu=max(r["cpu_per_wall"] for r in rs), threads=rs[-1]["opencv_threads"],
                                    os_threads=rs[-1]["os_threads"], cv2_threads=p.info["cv2_threads"]))
        r_all, r_var, r_aff = res["rows"]
        if r_var["threads"] is not None:
            honoured = r_var["threads"] == 1
            how = "cv::getNumThreads() of the linked libopencv_core (ctypes) in the worker"
        else:  # no symbol: decide by concurrency
            honoured = r_var["cpu"] < 1.15 and r_all["cpu"] >= 1.3
            how = "CPU time / wall time during DPS"
        res["honoured"] = honoured
        res["how"] = how
        if honoured:
            res["method"] = "OPENCV_FOR_THREADS_NUM=1"
            res["pin"] = None
        elif (r_aff["threads"] == 1) if r_aff["threads"] is not None else r_aff["cpu"] < 1.15:
            res["method"] = f"OPENCV_FOR_THREADS_NUM=1 and CPU affinity {{{cpu0}}}"
            res["pin"] = {cpu0}
        else:
            res["method"] = "none found (1-thread rows are NOT single-threaded)"
            res["pin"] = None
        res["timing_ratio"] = r_var["ms"] / r_all["ms"]
        res["timing_ratio_aff"] = r_aff["ms"] / r_all["ms"]
    finally:
        for p in procs:
            p.close()
    return res


# ----------------------------------------------------------------- memory

RSS_CHILD = r"""
import sys, numpy as np, dpsym
W, R = int(sys.argv[1]), int(sys.argv[2])
img = np.random.default_rng(0).integers(0, 256, (1, W), dtype=np.uint8)
r = dpsym.symmetry(img, band=2, max_radius=R, border="clip")
print(int(r.S.max()))
"""


def rss_probe_main(args):
    """Runs in its own process: starts ONE child (the DPS call), so RUSAGE_CHILDREN is that child's."""
    width, radius, timeout, limit = args
    env = dict(os.environ)
    env.pop("DPSYM_KERNEL", None)
    env.pop("OPENCV_FOR_THREADS_NUM", None)

    def pre():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    t0 = time.perf_counter()
    status = "ok"
    rc = None
    err = ""
    try:
        cp = subprocess.run([sys.executable, "-c", RSS_CHILD, str(width), str(radius)], env=env,
                            capture_output=True, text=True, timeout=timeout, preexec_fn=pre, cwd=HERE)
        rc = cp.returncode
        err = cp.stderr[-600:]
        if rc < 0:
            status = f"killed by signal {-rc}"
        elif rc:
            status = "failed" + (" (memory: address-space guard hit)" if "emory" in err or "alloc" in err else "")
    except subprocess.TimeoutExpired:
        status = f"exceeded the {timeout:.0f} s timeout (killed)"
    secs = time.perf_counter() - t0
    kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss  # KiB on Linux
    print(json.dumps(dict(status=status, rc=rc, maxrss_bytes=kb * 1024, seconds=secs, stderr=err)))


def run_rss(width, radius, timeout):
    cmd = [sys.executable, os.path.abspath(__file__), "--rss-probe", json.dumps([width, radius, timeout, RSS_AS_LIMIT])]
    try:
        cp = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout + 60)
        return json.loads(cp.stdout.strip().splitlines()[-1])
    except Exception as e:
        return dict(status=f"probe failed: {e}", maxrss_bytes=None, seconds=None, stderr="")


# ----------------------------------------------------------------- machine

def machine():
    model = None
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
        for ln in out.splitlines():
            if ln.startswith("Model name:"):
                model = ln.split(":", 1)[1].strip()
                break
    except Exception:
        pass
    if not model:
        try:
            with open("/proc/cpuinfo") as f:
                for ln in f:
                    if ln.lower().startswith(("model name", "hardware")):
                        model = ln.split(":", 1)[1].strip()
                        break
        except OSError:
            pass
    commit = "?"
    try:
        commit = subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, timeout=10).stdout.strip() or "?"
        dirty = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        if dirty:
            commit += " + uncommitted changes"
    except Exception:
        pass
    return dict(cpu=model or platform.processor() or "unknown CPU", arch=platform.machine(),
                cores=os.cpu_count(), usable=len(os.sched_getaffinity(0)),
                date=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                kernel=platform.release(), python=platform.python_version(), commit=commit,
                load=os.getloadavg())


# ----------------------------------------------------------------- report

def fms(x):
    if x is None or x != x:
        return "–"
    return f"{x:.3g}" if x < 10 else f"{x:.0f}" if x >= 100 else f"{x:.1f}"


def fx(x):
    if x is None or x != x:
        return "–"
    return f"{x:.2g}x" if x < 10 else f"{x:.0f}x"


def table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def label(kernel, threads, thread_method):
    k = "scalar (`DPSYM_KERNEL=scalar`)" if kernel == "scalar" else "fast (`DPSYM_KERNEL` unset)"
    t = "1 thread" if threads == "1" else "all cores"
    return k, t


def main():
    ap = argparse.ArgumentParser(description="dpsym benchmark suite")
    ap.add_argument("--output", help="write the Markdown report here (e.g. docs/BENCHMARKS.md)")
    ap.add_argument("--frames", type=int, default=20, help="video frames for the panorama workload (20)")
    ap.add_argument("--numpy-frames", type=int, default=3, help="panoramas the numpy peer times (3)")
    ap.add_argument("--video", default=DEFAULT_VIDEO, help="the 360-degree video (settings.txt beside it)")
    ap.add_argument("--quick", action="store_true", help="a smoke run: few frames and repeats, no nxc")
    ap.add_argument("--no-imgsym", action="store_true", help="skip the imgsym comparison")
    ap.add_argument("--no-rss", action="store_true", help="skip the memory probe")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--rss-probe", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        return worker_main(a.worker)
    if a.rss_probe:
        return rss_probe_main(json.loads(a.rss_probe))
    if a.quick:
        a.frames, a.numpy_frames = min(a.frames, 4), 1
    rmin = 1 if a.quick else 3
    scale = 0.2 if a.quick else 1.0

    t_start = time.perf_counter()
    mach = machine()
    notes, problems = [], []
    data_dir = tempfile.mkdtemp(prefix="dpsym-bench-")
    R = {"results": {}, "imgsym": None}
    procs = {}
    meta = {"video": None, "sample": None}

    def step(what, fn):
        """Runs one measurement; a failure is reported and the run goes on."""
        try:
            return fn()
        except SystemExit:
            raise
        except TaskError as e:
            problems.append(f"{what}: failed in a worker:\n\n```\n{e.resp.get('error', '').strip()}\n```")
        except Exception:
            problems.append(f"{what}: failed:\n\n```\n{traceback.format_exc().strip()}\n```")
        return None

    try:
        log(f"inputs -> {data_dir}")
        meta = prepare(data_dir, a.video, a.frames, notes)
        have_video = meta["video"] is not None

        log("threads: does the linked OpenCV honour OPENCV_FOR_THREADS_NUM?")
        R["linked"] = step("ldd of the extension modules", linked_threading)
        R["kernel_strings"] = step("kernel variable", reads_kernel_variable)
        thr = R["threads"] = step("thread check", lambda: check_threads(data_dir))
        pin = thr["pin"] if thr else {min(os.sched_getaffinity(0))}

        log("workers: " + ", ".join(cfg_name(*c) for c in CONFIGS))
        for kernel, threads in CONFIGS:
            env_set, env_unset = {"BENCH_THREADS": threads}, ["DPSYM_KERNEL", "OPENCV_FOR_THREADS_NUM"]
            if kernel == "scalar":
                env_set["DPSYM_KERNEL"] = "scalar"
            if threads == "1":
                env_set["OPENCV_FOR_THREADS_NUM"] = "1"
            name = cfg_name(kernel, threads)
            procs[name] = Proc(name, data_dir, env_set, env_unset, pin=pin if threads == "1" else None)
        plist = [procs[cfg_name(*c)] for c in CONFIGS]
        R["worker_info"] = {p.name: p.info for p in plist}
        for p in plist:
            p.call("warm")

        log("numpy peer: self-check against dpsym.symmetry (scalar kernel)")
        chk = procs["scalar/1"].call("numpy_check")
        if chk["problems"]:
            msg = "\n  ".join(chk["problems"][:20])
            raise SystemExit(f"bench: FAIL: bench/numpy_dps.py disagrees with dpsym.symmetry:\n  {msg}")
        R["numpy_check"] = chk

        # Identity of the outputs across kernels and threads, and the exact cell counts.
        for wl in (["pano"] if have_video else []) + ["sample"]:
            r = step(f"DPS outputs ({wl})", lambda: {p.name: p.call("dps_results", workload=wl) for p in plist})
            if r:
                R["results"][wl] = r

        if have_video:
            log("DPS on the panoramas")
            R["dps_pano"] = step("DPS on the panoramas",
                                 lambda: rounds(plist, "dps", {"workload": "pano"}, rmin, 15, 100 * scale))
        log("DPS on the sample")
        R["dps_sample"] = step("DPS on the sample",
                               lambda: rounds(plist, "dps", {"workload": "sample"}, rmin, 30, 25 * scale))
        if have_video:
            log("pipeline (raw frame -> ROI)")
            # MOG2 runs in the fast workers right after each pipeline repeat: pairs measured back to back.
            R["pipeline"] = step("pipeline + MOG2", lambda: rounds(
                plist, "pipeline", lambda p: {"with_mog2": p.name.startswith("fast")}, min(rmin, 2), 10, 75 * scale))
            pf = [procs["fast/1"], procs["fast/all"]]
            log("frame differencing")
            R["framediff"] = step("frame differencing", lambda: rounds(pf, "framediff", {}, rmin, 50, 5 * scale))
            log(f"numpy peer on {a.numpy_frames} panorama(s)")
            R["numpy_pano"] = step("numpy peer (panoramas)", lambda: rounds(
                [procs["fast/all"]], "numpy", {"workload": "pano", "frames": a.numpy_frames},
                min(rmin, 2), 5, 15 * scale))
            log("profile of the pipeline stages")
            R["profile"] = step("profile", lambda: rounds([procs["fast/all"]], "profile", {}, min(rmin, 2), 10,
                                                          25 * scale))
        log("numpy peer on the sample")
        R["numpy_sample"] = step("numpy peer (sample)", lambda: rounds(
            [procs["fast/all"]], "numpy", {"workload": "sample", "frames": 1}, min(rmin, 2), 5, 10 * scale))
        for p in plist:
            p.close()
        procs.clear()

        if a.no_imgsym:
            notes.append("imgsym comparison skipped (--no-imgsym).")
        else:
            log("imgsym detectors on the 400x300 image")
            R["imgsym"] = {}
            ip = procs["imgsym"] = Proc("imgsym", data_dir, {}, ("DPSYM_KERNEL", "OPENCV_FOR_THREADS_NUM"))
            R["imgsym_dps"] = step("dpsym on the 400x300 image", lambda: ip.call("dps_small", repeats=max(rmin, 5)))
            for det in IMGSYM_DETECTORS:
                if a.quick and det == "nxc":
                    R["imgsym"][det] = {"skipped": "--quick"}
                    continue
                try:
                    reps = 1 if det == "nxc" else (1 if a.quick else 3)
                    if det != "nxc":
                        ip.call("imgsym", detector=det, repeats=1)  # warm-up (imports, first call)
                    R["imgsym"][det] = ip.call("imgsym", detector=det, repeats=reps)
                except TaskError as e:
                    R["imgsym"][det] = {"skipped": f"{e.resp.get('type')}: {e.resp.get('msg')}"}
                    if e.resp.get("type") in ("ImportError", "ModuleNotFoundError") and "imgsym" in str(
                            e.resp.get("msg")):
                        for d in IMGSYM_DETECTORS:
                            R["imgsym"].setdefault(d, R["imgsym"][det])
                        break

        if a.no_rss:
            notes.append("Memory probe skipped (--no-rss).")
        else:
            log(f"memory: 1x{RSS_WIDTH}, max_radius={RSS_RADIUS} (timeout {RSS_TIMEOUT:.0f} s)")
            R["rss_base"] = run_rss(41, 20, RSS_TIMEOUT)
            R["rss"] = run_rss(RSS_WIDTH, RSS_RADIUS, RSS_TIMEOUT)
    except SystemExit:
        raise
    except Exception:
        problems.append("The run stopped:\n\n```\n" + traceback.format_exc().strip() + "\n```")
    finally:
        for p in procs.values():
            try:
                p.close()
            except Exception:
                pass
        shutil.rmtree(data_dir, ignore_errors=True)

    mach["load_end"] = os.getloadavg()
    mach["elapsed"] = time.perf_counter() - t_start
    text = report(a, mach, meta, R, notes, problems)
    print(text)
    if a.output:
        with open(a.output, "w") as f:
            f.write(text)
        log(f"wrote {a.output} ({mach['elapsed']:.0f} s)")
    return 1 if problems else 0


def report(a, mach, meta, R, notes, problems):
    L = []
    add = L.append
    add("# Benchmarks\n")
    add("Generated by `bench/run.py`; do not edit by hand. To regenerate (from the repository root, "
        "Debian 12):\n")
    add("    make bench\n")
    add("which builds and installs dpsym into `.venv` (`make python`), installs the benchmark-only packages "
        "(`bench/requirements.txt`, then `bench/requirements-nodeps.txt` without dependencies: imgsym pins "
        "`opencv-python-headless<5`, which must not replace the `.venv`'s OpenCV), and runs "
        "`.venv/bin/python bench/run.py --output docs/BENCHMARKS.md` (options: `--frames N`, "
        "`--numpy-frames N`, `--video PATH`, `--quick`, `--no-imgsym`, `--no-rss`).\n")
    load = mach["load"]
    add(f"**Machine:** {mach['cpu']}, `{mach['arch']}`, {mach['cores']} cores ({mach['usable']} usable), "
        f"Linux {mach['kernel']}, Python {mach['python']}, {mach['date']}; dpsym commit {mach['commit']}. "
        f"Load average {load[0]:.1f} at the start, {mach['load_end'][0]:.1f} at the end; "
        f"the run took {mach['elapsed']:.0f} s.\n")
    add("Each configuration runs in its own worker process and the workers take turns, one repeat at a "
        "time; *ms/frame* is the median over the repeats (min beside it); *CPU/wall* is the worker's CPU "
        "time over wall time during a repeat (median): about 2 means both cores worked, about 1 on an "
        "all-cores row means the second core was busy with something else. On a shared machine absolute "
        "times drift: **compare the ratios of one run**.\n")
    if problems:
        add("## Errors\n")
        add("The run did not complete:\n")
        L.extend(problems)
        add("")

    def split(d):
        """{config: [{ms, cpu}, ...]} -> {config: [ms, ...]}, {config: median CPU time / wall time}."""
        if not d:
            return None, {}
        return ({k: [x["ms"] for x in v] for k, v in d.items()},
                {k: med([x["cpu"] for x in v]) for k, v in d.items()})

    dp, dp_cpu = split(R.get("dps_pano"))
    ds, ds_cpu = split(R.get("dps_sample"))
    pipe, pipe_cpu = split(R.get("pipeline"))
    mog_raw = {k: [x["mog2"] for x in v] for k, v in (R.get("pipeline") or {}).items() if v and "mog2" in v[0]}
    mog, mog_cpu = split(mog_raw or None)

    def paired(a, b):
        """Median over rounds of a[i] / b[i]: two measurements taken back to back in each round."""
        rs = [x / y for x, y in zip(a, b) if x and y]
        return med(rs) if rs else None

    def numpy_split(d):
        if not d:
            return None, None
        v = d["fast/all"]
        return {"fast/all": [x["ms"] for x in v]}, paired([x["ms"] for x in v], [x["dps_ms"] for x in v])

    npp, npp_pair = numpy_split(R.get("numpy_pano"))
    nps, nps_pair = numpy_split(R.get("numpy_sample"))
    res = R.get("results", {})
    thr = R.get("threads")

    def m(d, k):
        return med(d[k]) if d and k in d else None

    def ratio(x, y):
        return x / y if x and y else None

    pano_fast = m(dp, "fast/all")
    differ = {}
    for wl, per in res.items():
        hashes = {v["hash"] for v in per.values()}
        differ[wl] = len(hashes) > 1

    # ---------------------------------------------------------- targets
    add("## Targets of the performance issue\n")
    tg = []

    def target(ok, text, measured):
        if ok is None:
            tg.append(f"- [ ] {text}: **not measured** ({measured})")
        else:
            tg.append(f"- [{'x' if ok else ' '}] {text}: **{'met' if ok else 'not met'}**, measured {measured}")

    invalid = " (but the fast kernel's results differ from the scalar kernel's)" if differ.get("pano") else ""
    if pano_fast:
        target(pano_fast <= 4.0, "DPS on the 1024x256 panorama <= 4 ms per frame on 2 cores (fast kernel, all cores)",
               f"{fms(pano_fast)} ms{invalid}")
        rn = npp_pair
        target(rn >= 60 if rn else None, "DPS >= 60x the numpy version (bench/numpy_dps.py, same panoramas)",
               f"{fx(rn)} (fast kernel all cores; median of per-round pairs, see section 1){invalid}"
               if rn else "numpy peer not timed")
        rs = paired(dp["scalar/all"], dp["fast/all"])
        rs1 = paired(dp["scalar/1"], dp["fast/1"])
        target(rs >= 20 if rs else None, "DPS >= 20x the scalar kernel (both on all cores)",
               f"{fx(rs)} (1 thread each: {fx(rs1)}; median of per-round ratios){invalid}")
    else:
        for t in ("DPS on the 1024x256 panorama <= 4 ms per frame on 2 cores", "DPS >= 60x the numpy version",
                  "DPS >= 20x the scalar kernel"):
            target(None, t, "no panorama workload")
    pf, mg = m(pipe, "fast/all"), m(mog, "fast/all")
    if pf and mg:
        rp = paired(pipe["fast/all"], mog["fast/all"])
        target(rp <= 4, "Full pipeline (raw frame -> ROI) <= 4x MOG2's per-frame time (all cores)",
               f"{fms(pf)} ms vs MOG2 {fms(mg)} ms: {fx(rp)} (median of per-round pairs)")
    else:
        target(None, "Full pipeline <= 4x MOG2's per-frame time", "no panorama workload")
    sf = m(ds, "fast/all")
    target(sf <= 30 if sf else None, "640x480 sample, default parameters <= 30 ms (fast kernel, all cores)",
           f"{fms(sf)} ms" + (" (but the kernels' results differ)" if differ.get("sample") else ""))
    rss = R.get("rss")
    if rss and rss.get("maxrss_bytes"):
        mb = rss["maxrss_bytes"] / 1e6
        ok = rss["status"] == "ok" and mb < TARGET_MB
        target(ok, f"1x{RSS_WIDTH} image, max_radius={RSS_RADIUS} (band 2, clip, random uint8) under "
               f"{TARGET_MB} MB resident", f"peak RSS {mb:.0f} MB, {rss['status']}, {rss['seconds']:.1f} s")
    else:
        target(None, f"1x{RSS_WIDTH} image, max_radius={RSS_RADIUS} under {TARGET_MB} MB resident",
               (rss or {}).get("status", "skipped"))
    L.extend(tg)
    add("")

    # ---------------------------------------------------------- threads & kernels
    add("## Threads and kernels\n")
    if thr:
        linked = R.get("linked", {})
        libs = sorted({l for v in linked.get("modules", {}).values() for l in v})
        omp = any("omp" in l for l in libs + linked.get("core_libs", []))
        add(f"ldd: dpsym's extension modules load {', '.join('`' + l + '`' for l in libs) or 'no TBB/OpenMP library'}; "
            f"OpenCV core is `{linked.get('core')}` (it links {', '.join('`' + l + '`' for l in linked.get('core_libs', [])) or 'no TBB/OpenMP'}; "
            f"build information: parallel framework {linked.get('framework') or 'unknown'}). "
            + ("OpenMP is linked: `OMP_NUM_THREADS` may matter. " if omp else
               "No OpenMP, so `OMP_NUM_THREADS` has no effect; ")
            + "oneTBB has no thread-count environment variable (its default concurrency is the process's "
            "CPU affinity mask; programs limit it with `tbb::global_control` / `task_arena`).\n")
        add(table(["environment of the worker", "DPS ms/frame (min)", "CPU time / wall time",
                   "cv::getNumThreads()", "OS threads", "cv2 wheel threads"],
                  [[r["label"], fms(r["ms"]), f"{r['cpu']:.2f}", r["threads"], r["os_threads"], r["cv2_threads"]]
                   for r in thr["rows"]]))
        add("")
        if thr["honoured"]:
            add(f"OpenCV honours `OPENCV_FOR_THREADS_NUM=1` (checked by {thr['how']}); "
                "the 1-thread workers use it.\n")
        else:
            add(f"**OpenCV does not honour `OPENCV_FOR_THREADS_NUM=1`** (checked by {thr['how']}: still "
                f"{thr['rows'][1]['threads']} threads; timing with it / without it: "
                f"{thr['timing_ratio']:.2f}; with the affinity mask / without: {thr['timing_ratio_aff']:.2f}). With TBB, OpenCV 4.x uses the variable only as the default of "
                "`cv::setNumThreads(-1)` (core/src/parallel.cpp), which nothing calls here; its TBB arena "
                "starts with TBB's default concurrency. What works: the CPU affinity mask, which TBB follows (`taskset -c 0`, here "
                f"`os.sched_setaffinity` before the worker starts). The 1-thread workers use: "
                f"**{thr['method']}**. In C++ or via the module, `cv::setNumThreads(1)` does the same.\n")
        r_all = thr["rows"][0]
        if r_all["cpu"] < 1.3:
            add(f"**Timing is inconclusive in this run**: the all-cores probe got CPU/wall {r_all['cpu']:.2f} "
                "(the second core was busy with other work), so 1 and 2 threads take the same wall time; the "
                "decision rests on cv::getNumThreads() and the OS thread count.\n")
        else:
            add("On a loaded machine the two cores may not both be free: the CPU/wall column shows how much "
                "parallelism the all-cores worker actually got.\n")
    ks = R.get("kernel_strings")
    winfo = R.get("worker_info", {})
    kr = {n: i.get("kernel_report") for n, i in winfo.items() if i.get("kernel_report")}
    if ks is not None:
        if ks:
            add(f"Kernels: `DPSYM_KERNEL` appears in {', '.join(ks)}; `scalar` forces the reference kernel, "
                "unset gives the fastest available.\n")
        else:
            add("Kernels: **this build of dpsym does not read `DPSYM_KERNEL`** (the string is in none of its "
                "extension modules), so the *fast* rows run the same scalar reference kernel as the *scalar* "
                "rows until the fast kernel lands.\n")
    if kr:
        add("The module reports: " + "; ".join(f"{n}: " + ", ".join(f"`{k}` = {v}" for k, v in d.items())
                                              for n, d in kr.items()) + "\n")
    for wl, d in differ.items():
        add(f"Outputs (S, PL, PR, cost) of all four configurations on the {'panoramas' if wl == 'pano' else 'sample'}: "
            + ("**DIFFER** (a kernel disagrees with the reference: its times do not count)." if d else
               "identical.") )
    add("")

    # ---------------------------------------------------------- workload a
    def mcells(cells, ms):
        if not (cells and ms):
            return "–"
        v = cells / (ms / 1e3) / 1e6
        return f"{v:,.0f}" if v >= 100 else f"{v:.3g}"

    def dps_table(d, cells, numpy_ms, numpy_min, cpu):
        rows = []
        for kernel, threads in CONFIGS:
            n = cfg_name(kernel, threads)
            if n not in d:
                continue
            x, lo = med(d[n]), min(d[n])
            same = cfg_name("scalar", threads)
            rows.append([*label(kernel, threads, None), fms(x), fms(lo), f"{cpu.get(n, float('nan')):.2f}",
                         mcells(cells, x),
                         fx(ratio(med(d["scalar/1"]), x)), fx(ratio(med(d[same]), x)),
                         fx(ratio(numpy_ms, x)) if numpy_ms else "–"])
        if numpy_ms:
            rows.append(["numpy peer (bench/numpy_dps.py)", "1 (numpy)", fms(numpy_ms), fms(numpy_min), "",
                         mcells(cells, numpy_ms), fx(ratio(med(d["scalar/1"]), numpy_ms)), "", "1x"])
        return table(["kernel", "threads", "ms/frame", "min", "CPU/wall", "M cells/s", "vs scalar 1 thread",
                      "vs scalar, same threads", "vs numpy"], rows)

    if dp:
        v = meta["video"]
        cells = res.get("pano", {}).get("scalar/1", {}).get("cells_per_frame")
        add("## 1. DPS on the 1024x256 panorama sequence\n")
        add(f"The first {v['frames']} frames of `{v['path']}` ({v['raw_size'][0]}x{v['raw_size'][1]}, read with "
            f"cv2.VideoCapture; LGPL, read at run time, not copied), through "
            f"`OmniFrontEnd(PolarUnwrap(centre, inner, outer), ({v['raw_size'][0]}, {v['raw_size'][1]}), "
            f"panorama=PanoramaParams(width=1024, height=256))` (grey, mirror region, median 3, equalisation, "
            f"remap). From `settings.txt`: optical centre {v['settings']['OPTICAL_CENTER_X']}, "
            f"{v['settings']['OPTICAL_CENTER_Y']} of width, height -> ({v['centre'][0]:.2f}, {v['centre'][1]:.2f}) px; "
            f"ring {v['settings']['MIN_R_PERCENT']}..{v['settings']['MAX_R_PERCENT']} of the radius, the radius "
            f"reference being **half the smaller image side** ({v['radius_ref']:.1f} px) -> inner "
            f"{v['inner_radius']:.2f} px, outer {v['outer_radius']:.2f} px. (ANGLE_SHIFT = {v['angle_shift']} "
            f"is not applied: a rotation of the panorama, immaterial to timing.) "
            f"DPS: `dpsym.symmetry(pano, threshold=60, band=2, max_radius=48, border=\"wrap\")` "
            f"(all four outputs), {len(dp['scalar/1'])} repeats of the {v['frames']} frames; the numpy peer on the "
            f"first {a.numpy_frames} panorama(s), {len(npp['fast/all']) if npp else 0} repeat(s), each followed in the "
            f"same worker by dpsym (fast, all cores) on the same frames: numpy / dpsym of those pairs, median "
            f"{fx(npp_pair)}.\n")
        if cells:
            add(f"DP cells: {cells:,.0f} per frame ({cells / (PANO_W * PANO_H):.1f} per pixel), counted exactly "
                "from PL, PR (Notes).\n")
        add(dps_table(dp, cells, m(npp, "fast/all"), min(npp["fast/all"]) if npp else None, dp_cpu))
        add("")

    # ---------------------------------------------------------- workload b
    if ds:
        cells = res.get("sample", {}).get("scalar/1", {}).get("cells_per_frame")
        sm = meta["sample"]
        add("## 2. DPS on the 640x480 sample, default parameters\n")
        add(f"`{os.path.relpath(sm['path'], os.path.dirname(os.path.dirname(os.path.dirname(sm['path']))))}` of the installed package "
            f"({sm['size'][0]}x{sm['size'][1]}), grey (`cv2.IMREAD_COLOR` then `COLOR_BGR2GRAY`), "
            f"`dpsym.symmetry(img)` (threshold 100, weights 1, band 2, max_radius 64, clip), "
            f"{len(ds['scalar/1'])} repeat(s)"
            + (f"; {cells:,.0f} DP cells ({cells / (sm['size'][0] * sm['size'][1]):.1f} per pixel)" if cells else "")
            + (f"; the numpy peer {len(nps['fast/all'])} repeat(s), each followed by dpsym (fast, all cores): "
               f"numpy / dpsym of those pairs, median {fx(nps_pair)}" if nps else "")
            + ".\n")
        add(dps_table(ds, cells, m(nps, "fast/all"), min(nps["fast/all"]) if nps else None, ds_cpu))
        add("")

    # ---------------------------------------------------------- pipeline & peers
    if pipe:
        fd = R.get("framediff")
        add("## 3. Full pipeline and its peers, same frames\n")
        add(f"Pipeline: `dpsym.MotionDetector(params, dpsym.MotionParams(), front_end=fe).apply(raw_frame)` on "
            f"the {meta['video']['frames']} raw frames (a fresh detector per repeat: the first frame is the "
            f"reference), params = `PipelineParams()` with symmetry threshold 60, band 2, max_radius 48 "
            f"(wrap); {len(pipe['scalar/1'])} repeats. Peers on the same 1024x256 panoramas (the wheel's cv2 "
            f"{winfo.get('fast/all', {}).get('cv2_version', '?')}): `cv2.createBackgroundSubtractorMOG2()` "
            "(defaults, a fresh one per repeat) `.apply(pano)`, run in the fast workers right after each of "
            "their pipeline repeats, and frame differencing "
            "(`cv2.absdiff` with the previous panorama + column sums by `cv2.reduce`).\n")
        rows = []
        for kernel, threads in CONFIGS:
            n = cfg_name(kernel, threads)
            x = med(pipe[n])
            mg_same = m(mog, cfg_name("fast", threads))
            rows.append([*label(kernel, threads, None), fms(x), fms(min(pipe[n])), f"{pipe_cpu[n]:.2f}",
                         f"{1e3 / x:.1f}", fx(ratio(x, mg_same))])
        for name, d in (("MOG2 apply", mog), ("frame differencing", fd)):
            for threads in ("1", "all"):
                n = cfg_name("fast", threads)
                if d and n in d:
                    x = med(d[n])
                    c = mog_cpu.get(n) if d is mog else None
                    rows.append([name, label("fast", threads, None)[1], fms(x), fms(min(d[n])),
                                 f"{c:.2f}" if c else "", f"{1e3 / x:,.0f}", fx(ratio(x, m(mog, n)))])
        add(table(["what", "threads", "ms/frame", "min", "CPU/wall", "frames/s", "vs MOG2, same threads"], rows))
        add("")

    # ---------------------------------------------------------- profile
    prof = R.get("profile")
    if prof:
        reps = prof["fast/all"]
        stages = list(reps[0])
        meds = {s: med([r[s] for r in reps]) for s in stages}
        tot = sum(meds.values())
        add("## 4. Where the pipeline's time goes\n")
        add("Each stage called on its own with dpsym's stage functions (fast kernel, all cores), per raw frame: "
            "the front end call `fe(raw)`, `dpsym.symmetry`, `dpsym.row_maxima`, `dpsym.hysteresis`, "
            "`dpsym.signature`, then `signature_error` + `motion_roi` against the first frame's signature; "
            f"median of {len(reps)} repeats over the {meta['video']['frames']} frames.\n")
        rows = [[s, fms(meds[s]), f"{100 * meds[s] / tot:.1f} %"] for s in stages]
        rows.append(["sum of the stages", fms(tot), "100 %"])
        if pipe:
            rows.append(["MotionDetector.apply, measured (section 3)", fms(m(pipe, "fast/all")), ""])
        add(table(["stage", "ms/frame", "share"], rows))
        add("")

    # ---------------------------------------------------------- imgsym
    ims = R.get("imgsym")
    if ims is not None and (ims or R.get("imgsym_dps")):
        add("## 5. imgsym's mirror-axis detectors, 400x300 image\n")
        dps_small = med(R["imgsym_dps"]["ms"]) if R.get("imgsym_dps") else None
        add("The sample resized to 400x300 (`cv2.INTER_AREA`), BGR, `imgsym.detect_axes(img, detector=...)` "
            "(imgsym rescales internally: xfeatures to 600 px, wavelets to 400 px, nxc to 200 px); dpsym.symmetry "
            "(defaults, fast kernel, all cores) on the same image in grey. They answer different questions (a few "
            "global axes vs a symmetry value per pixel): this is the cost of the tools a user would compare, "
            "not of the same computation. All cores; 3 timed calls after a warm-up, nxc 1 call "
            "(several seconds each).\n")
        rows = [["dpsym.symmetry (DPS, per-pixel)", fms(dps_small), "", "1x"]] if dps_small else []
        for det in IMGSYM_DETECTORS:
            r = ims.get(det)
            if not r:
                continue
            if "skipped" in r:
                rows.append([f"imgsym `{det}`", "skipped", r["skipped"], ""])
            else:
                x = med(r["ms"])
                rows.append([f"imgsym `{det}`", fms(x), f"{r['axes']} axes, {len(r['ms'])} call(s)",
                             fx(ratio(x, dps_small))])
        add(table(["method", "ms per image", "", "vs dpsym"], rows))
        add("")
        if all("skipped" in ims.get(d, {"skipped": 1}) for d in IMGSYM_DETECTORS):
            notes.append("imgsym was not run: " + str(next(iter(ims.values()), {}).get("skipped", "not requested"))
                         + " (make bench installs it from bench/requirements*.txt).")

    # ---------------------------------------------------------- memory
    if rss:
        base = R.get("rss_base") or {}
        add("## 6. Memory: one long row\n")
        add(f"A child process computes just `dpsym.symmetry` of a 1x{RSS_WIDTH} random uint8 image "
            f"(`numpy.random.default_rng(0)`), max_radius={RSS_RADIUS}, band 2, clip, other parameters default "
            f"(fast kernel, all cores); its peak resident set size is read with "
            f"`resource.getrusage(RUSAGE_CHILDREN)` in an intermediate process that starts only that child. "
            f"Timeout {RSS_TIMEOUT:.0f} s; address space capped at {RSS_AS_LIMIT >> 30} GiB to protect the "
            f"shared machine (hitting it is reported as a failure). MB = 10^6 bytes.\n")
        rows = []
        for lbl, r in ((f"1x41, max_radius 20 (baseline: Python + numpy + dpsym)", base),
                       (f"1x{RSS_WIDTH}, max_radius {RSS_RADIUS}", rss)):
            if r:
                rows.append([lbl, f"{r['maxrss_bytes'] / 1e6:.0f}" if r.get("maxrss_bytes") else "–",
                             r["status"], f"{r['seconds']:.1f}" if r.get("seconds") is not None else "–"])
        add(table(["image", "peak RSS (MB)", "status", "seconds"], rows))
        if rss.get("status") != "ok" and rss.get("stderr"):
            add("\nIts error output ends with:\n\n```\n" + rss["stderr"].strip()[-400:] + "\n```")
        add("")

    # ---------------------------------------------------------- notes
    add("## Notes\n")
    chk = R.get("numpy_check")
    if chk:
        add(f"- The numpy peer (`bench/numpy_dps.py`: every pixel in lockstep over the step k, band mask, clip "
            f"and wrap, one channel) was checked before timing against `dpsym.symmetry` with the scalar kernel: "
            f"the worked example of docs/DPS.md and {chk['cases']} random images (both borders, bands 0-3, "
            "thresholds 0-300, weights 0.5-2): PL, PR and cost identical, and its last step is max(PL, PR).")
    add("- **DP cells** (`bench/cells.py`, `dp_cells(PL, PR, mask, band, ...)`): a pixel computes (0,0) and "
        "the borders B_k for k = 1..max(PL, PR); B_k has 2 min(b, k) + 1 valid cells under band(b). "
        "**Exact for the masks none, band and sector** (the diagonal cell (k, k) is always valid, so every "
        "step has a reachable cell and the last step is max(PL, PR)); for a custom mask a step can be "
        "unreachable and the count is a lower bound (`exact=False`). M cells/s = the contract's cells per "
        "frame / time per frame, the same numerator for every implementation (the numpy peer and a kernel "
        "that does extra work are not credited for it).")
    add("- ms/frame includes the binding: input checks, output allocation, all four outputs (S, PL, PR, cost) "
        "of `dpsym.symmetry`. Times are wall-clock (`time.perf_counter`).")
    for n in notes:
        add(f"- {n}")
    add("")
    return "\n".join(L)


if __name__ == "__main__":
    sys.exit(main())
