#!/usr/bin/env python3
"""dpsym benchmark suite: DPS kernels, thread counts, the signature pipeline and its peers.

    make bench                                   # what to run (sets up .venv first)
    .venv/bin/python bench/run.py --output docs/BENCHMARKS.md [--frames 20] [--quick]
    .venv/bin/python bench/run.py --only job,pipeline   # just those steps (see STEPS)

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

This file is the driver (the command line, the order of the measurements);
what is measured is in workload.py (the inputs), machine.py (machine and build
facts), workers.py (the worker processes), dps.py (DPS kernels and threads),
pipeline.py (the pipeline and its peers), stages.py (the stage profile), job.py (the whole track job),
memory.py (the long-row memory probe), and the Markdown in report.py.
"""

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from dps import DpsTasks, check_threads  # noqa: E402
from job import JobTasks  # noqa: E402
from machine import linked_threading, machine, reads_kernel_variable  # noqa: E402
from memory import RSS_RADIUS, RSS_TIMEOUT, RSS_WIDTH, rss_probe_main, run_rss  # noqa: E402
from pipeline import IMGSYM_DETECTORS, PeerTasks  # noqa: E402
from report import report  # noqa: E402
from stages import StageTasks  # noqa: E402
from workers import Proc, TaskError, WorkerBase, rounds, worker_main  # noqa: E402
from workload import CONFIGS, DEFAULT_VIDEO, cfg_name, prepare  # noqa: E402


class Worker(DpsTasks, PeerTasks, StageTasks, JobTasks, WorkerBase):
    """One configuration's worker process: every task_* of the measuring modules."""


#: The measurement steps --only picks from: the DPS kernels and threads (with the numpy peer's self-check and
#: the identity of the outputs), the pipeline beside MOG2, frame differencing, the numpy peer, the stage
#: profile, the whole track job, the imgsym comparison and the memory probe.
STEPS = ("dps", "pipeline", "framediff", "numpy", "profile", "job", "imgsym", "rss")


def log(msg):
    print(f"[bench {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def main():
    ap = argparse.ArgumentParser(description="dpsym benchmark suite")
    ap.add_argument("--output", help="write the Markdown report here (e.g. docs/BENCHMARKS.md)")
    ap.add_argument("--frames", type=int, default=20, help="video frames for the panorama workload (20)")
    ap.add_argument("--numpy-frames", type=int, default=3, help="panoramas the numpy peer times (3)")
    ap.add_argument("--video", default=DEFAULT_VIDEO, help="the 360-degree video (settings.txt beside it)")
    ap.add_argument("--quick", action="store_true", help="a smoke run: few frames and repeats, no nxc")
    ap.add_argument("--no-imgsym", action="store_true", help="skip the imgsym comparison")
    ap.add_argument("--no-rss", action="store_true", help="skip the memory probe")
    ap.add_argument("--only", help=f"run only these steps, comma-separated: {', '.join(STEPS)} (default: all)")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--rss-probe", help=argparse.SUPPRESS)
    a = ap.parse_args()
    only = set(STEPS) if a.only is None else {x.strip() for x in a.only.split(",") if x.strip()}
    if not only or only - set(STEPS):
        ap.error(f"--only: unknown step(s) {', '.join(sorted(only - set(STEPS))) or '(none given)'}; "
                 f"the steps are {', '.join(STEPS)}")
    if a.worker:
        return worker_main(a.worker, Worker)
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
        if only != set(STEPS):
            notes.append(f"Only the steps {', '.join(x for x in STEPS if x in only)} ran (--only).")

        if "dps" in only or "numpy" in only:
            log("numpy peer: self-check against dpsym.symmetry (scalar kernel)")
            chk = procs["scalar/1"].call("numpy_check")
            if chk["problems"]:
                msg = "\n  ".join(chk["problems"][:20])
                raise SystemExit(f"bench: FAIL: bench/numpy_dps.py disagrees with dpsym.symmetry:\n  {msg}")
            R["numpy_check"] = chk

        if "dps" in only:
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
        if have_video and "pipeline" in only:
            log("pipeline (raw frame -> ROI)")
            # MOG2 runs in the fast workers right after each pipeline repeat: pairs measured back to back.
            R["pipeline"] = step("pipeline + MOG2", lambda: rounds(
                plist, "pipeline", lambda p: {"with_mog2": p.name.startswith("fast")}, min(rmin, 2), 10, 75 * scale))
        if have_video and "framediff" in only:
            pf = [procs["fast/1"], procs["fast/all"]]
            log("frame differencing")
            R["framediff"] = step("frame differencing", lambda: rounds(pf, "framediff", {}, rmin, 50, 5 * scale))
        if have_video and "numpy" in only:
            log(f"numpy peer on {a.numpy_frames} panorama(s)")
            R["numpy_pano"] = step("numpy peer (panoramas)", lambda: rounds(
                [procs["fast/all"]], "numpy", {"workload": "pano", "frames": a.numpy_frames},
                min(rmin, 2), 5, 15 * scale))
        if have_video and "profile" in only:
            log("profile of the pipeline stages")
            R["profile"] = step("profile", lambda: rounds([procs["fast/all"]], "profile", {}, min(rmin, 2), 10,
                                                          25 * scale))
        if have_video and "job" in only:
            log("the whole track job (decoding included), every method, the video's size and 640x480")
            R["job"] = step("whole job", lambda: {
                "native": rounds([procs["fast/all"]], "job", {}, 1, 3, 60 * scale)["fast/all"],
                "640x480": rounds([procs["fast/all"]], "job", {"size": [640, 480]}, 1, 3, 90 * scale)["fast/all"]})
        if "numpy" in only:
            log("numpy peer on the sample")
            R["numpy_sample"] = step("numpy peer (sample)", lambda: rounds(
                [procs["fast/all"]], "numpy", {"workload": "sample", "frames": 1}, min(rmin, 2), 5, 10 * scale))
        for p in plist:
            p.close()
        procs.clear()

        if a.no_imgsym:
            notes.append("imgsym comparison skipped (--no-imgsym).")
        elif "imgsym" in only:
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
        elif "rss" in only:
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


if __name__ == "__main__":
    sys.exit(main())
