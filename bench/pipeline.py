"""The pipeline and its peers: ms per raw frame of MotionDetector.apply (raw
frame to ROI), and on the same frames OpenCV's MOG2 and frame differencing;
the numpy DPS peer (bench/numpy_dps.py), checked against dpsym.symmetry and
then timed beside it; imgsym's mirror-axis detectors and dpsym.symmetry on a
400x300 image.
"""

import os
import time

IMGSYM_SIZE = (400, 300)
IMGSYM_DETECTORS = ("xfeatures", "wavelets", "nxc")


class PeerTasks:
    """The worker's pipeline and peer tasks (a mix-in of the worker class, see workers.py)."""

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
