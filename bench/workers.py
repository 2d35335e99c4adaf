"""The worker processes, which run the measurements; measures nothing itself.

Every configuration runs in its own worker (environment set at its start);
the parent talks to it over stdin/stdout in JSON lines: Proc(...).call(task,
**args) runs the worker's task_<task>(**args). WorkerBase loads the inputs of
workload.prepare and has the helpers and tasks every worker shares (its
facts, the untimed warm-up); the measuring tasks are in dps.py, pipeline.py
and stages.py, and run.py puts them together. rounds() drives workers
round-robin, one repeat at a time, so that a change of load on a shared
machine hits all configurations alike.
"""

import json
import os
import subprocess
import sys
import time
import traceback

from machine import kernel_report, opencv_num_threads
from workload import DRIVER, HERE, PANO_DPS, PANO_H, PANO_W


# =========================================================================
# Worker process: one configuration, driven over stdin/stdout (JSON lines).
# =========================================================================

class WorkerBase:
    """The inputs of workload.prepare, the helpers and the tasks every worker has."""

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

    def _pipeline_params(self):
        p = self.dpsym.PipelineParams()
        p.symmetry.threshold = PANO_DPS["threshold"]
        p.symmetry.band = PANO_DPS["band"]
        p.symmetry.max_radius = PANO_DPS["max_radius"]
        p.symmetry.border = PANO_DPS["border"]
        return p

    def task_warm(self):
        """Untimed first calls (tables, thread pools, caches)."""
        if self.pano is not None:
            self.dpsym.symmetry(self.pano[0], self.pano_params)
            self._front_end()(self.raw[0])
        self.dpsym.symmetry(self.sample)
        return True


def worker_main(data_dir, worker_class):
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)  # library output goes to the log, stdout carries the protocol only
    sys.stdout = sys.stderr
    try:
        w = worker_class(data_dir)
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
        self.p = subprocess.Popen([sys.executable, DRIVER, "--worker", data_dir],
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
