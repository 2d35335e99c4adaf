"""Facts about the machine and the build, no timing: the CPU, cores, load and
commit (machine); the TBB / OpenMP libraries the extension modules and
OpenCV core link, and OpenCV's parallel framework (linked_threading); whether
dpsym reads DPSYM_KERNEL (reads_kernel_variable); inside a worker, the thread
count of the libopencv_core dpsym links (opencv_num_threads) and what the
module says about its kernels (kernel_report).
"""

import datetime
import os
import platform
import subprocess

from workload import REPO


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
