"""Memory: the peak resident set size of a child process that computes only
dpsym.symmetry of one long row (1x40001, max_radius 20000), and of a tiny
baseline row, read with getrusage(RUSAGE_CHILDREN) in an intermediate process
that starts only that child; under a timeout and an address-space cap.
"""

import json
import os
import resource
import subprocess
import sys
import time

from workload import DRIVER, HERE

RSS_WIDTH, RSS_RADIUS = 40001, 20000
RSS_TIMEOUT = 120.0
RSS_AS_LIMIT = 12 << 30  # address-space guard for the memory probe (shared machine)
TARGET_MB = 100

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
    cmd = [sys.executable, DRIVER, "--rss-probe", json.dumps([width, radius, timeout, RSS_AS_LIMIT])]
    try:
        cp = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout + 60)
        return json.loads(cp.stdout.strip().splitlines()[-1])
    except Exception as e:
        return dict(status=f"probe failed: {e}", maxrss_bytes=None, seconds=None, stderr="")
