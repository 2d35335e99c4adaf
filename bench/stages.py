"""The stage profile: ms per raw frame of each pipeline stage called on its own
(the front end, DPS, axes, hysteresis, signature, error + ROI), to show where
MotionDetector.apply's time goes.
"""

import time


class StageTasks:
    """The worker's profile task (a mix-in of the worker class, see workers.py)."""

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
