"""DPS kernels and threads: ms per frame of dpsym.symmetry on the panoramas
and on the sample in each kernel/thread configuration (task_dps), a hash of
every output and the exact DP cell count per frame (task_dps_results), and
whether the linked OpenCV honours OPENCV_FOR_THREADS_NUM=1 or what limits it to
one thread instead (check_threads, from the probe task's wall and CPU time).
"""

import hashlib
import os
import statistics
import time

from machine import opencv_num_threads
from workers import Proc, rounds


class DpsTasks:
    """The worker's DPS tasks (a mix-in of the worker class, see workers.py)."""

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
