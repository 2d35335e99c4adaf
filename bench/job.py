"""The whole track job (issue 24 item 5): `dpsym track` and `dpsym-track`
on the raw catadioptric frames of workload (a), decoding included, as frames
per second beside OpenCV MOG2 and frame differencing doing the same job.

"The same job" is what `dpsym track IN --method M --no-video` does for every
method M: read and decode the video (cv2.VideoCapture through
dpsym.bags.open_source), unwarp each frame with the front end of the
video's settings.txt (`--annulus`, the CLI's default panorama size), decide
and write one CSV row per frame. Each method runs in-process through
dpsym.track.track_recording (what the CLI calls, without Python's start-up)
and the C++ program dpsym-track (fused and symmetry, the methods it has) as
a subprocess with the same front end saved to a file; one repeat runs every
method back to back, so a change of load hits them alike.
"""

import os
import shutil
import subprocess
import tempfile
import time

JOB_METHODS = ("fused", "symmetry", "mog2", "framediff", "framediff_lognorm")
CPP_METHODS = ("fused", "symmetry")


def track_tool():
    """The built dpsym-track: DPSYM_TRACK_TOOL, else the project's build folder; None if neither exists."""
    tool = os.environ.get("DPSYM_TRACK_TOOL")
    if tool and os.path.isfile(tool):
        return tool
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "cpp", "src", "dpsym-track")
    return os.path.abspath(here) if os.path.isfile(here) else None


class JobTasks:
    """The track job of every method; mixed into the worker (self.meta from workload.prepare)."""

    def _job_video(self, size, tmp):
        """The video and its ring (centre, inner, outer radius): the original, or at `size` (w, h): scaled
        uniformly to fit and centred on black (a raw frame of that size), written once with cv2's mp4v."""
        v = self.meta["video"]
        ring = (float(v["centre"][0]), float(v["centre"][1]), float(v["inner_radius"]), float(v["outer_radius"]))
        if size is None:
            return v["path"], ring
        key = tuple(size)
        cached = getattr(self, "_job_videos", {})
        if key in cached and os.path.isfile(cached[key][0]):
            return cached[key]
        cv2, np = self.cv2, self.np
        W, H = size
        cap = cv2.VideoCapture(v["path"])
        fps = cap.get(cv2.CAP_PROP_FPS) or 30.0
        path = os.path.join(getattr(self, "data_dir", None) or os.path.dirname(tmp), f"job-{W}x{H}-{os.getpid()}.mp4")
        writer = None
        while True:
            ok, f = cap.read()
            if not ok:
                break
            h, w = f.shape[:2]
            scale = min(W / w, H / h)
            sw, sh = int(round(w * scale)), int(round(h * scale))
            x0, y0 = (W - sw) // 2, (H - sh) // 2
            canvas = np.zeros((H, W, 3), np.uint8)
            canvas[y0:y0 + sh, x0:x0 + sw] = cv2.resize(f, (sw, sh), interpolation=cv2.INTER_LINEAR)
            if writer is None:
                writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"mp4v"), fps, (W, H))
                sx, sy = sw / w, sh / h
                ring = (x0 + (ring[0] + 0.5) * sx - 0.5, y0 + (ring[1] + 0.5) * sy - 0.5, ring[2] * scale,
                        ring[3] * scale)
            writer.write(canvas)
        cap.release()
        if writer is None:
            raise RuntimeError(f"cannot read {v['path']}")
        writer.release()
        cached[key] = (path, ring)
        self._job_videos = cached
        return path, ring

    def _job_spec(self, method, out, video, ring):
        from dpsym.frontend import FrontEndSpec
        from dpsym.track import TrackSpec
        return TrackSpec(input=video, output=out, csv_path=os.path.join(out, "track.csv"), video_path=None,
                         front_end=FrontEndSpec(annulus=ring), pipeline=self.dpsym.PipelineParams(),
                         motion=self.dpsym.MotionParams(), tracker=self.dpsym.TrackerParams(), method=method)

    def task_job(self, size=None):
        """One repeat over the whole video (``size``: upscaled to that raw frame size, see _job_video):
        frames per second of the job, per method (Python) and per C++ method."""
        from dpsym.track import track_recording
        out = {"python": {}, "cpp": {}, "frames": None, "tool": None}
        tmp = tempfile.mkdtemp(prefix="dpsym-job-")
        video, ring = self._job_video(size, tmp)
        out["size"] = list(size) if size else None
        try:
            fe_file = None
            for method in JOB_METHODS:
                d = os.path.join(tmp, method)
                os.makedirs(d)
                spec = self._job_spec(method, d, video, ring)
                t0 = time.perf_counter()
                res = track_recording(spec)
                wall = time.perf_counter() - t0
                with open(spec.csv_path) as f:
                    rows = sum(1 for _ in f) - 1
                out["python"][method] = rows / wall
                out["frames"] = rows
                if fe_file is None:  # the front end the Python job built, for the C++ program
                    src = spec.open()
                    try:
                        first = next(iter(src))[2]
                    finally:
                        src.close()
                    fe_file = os.path.join(tmp, "front_end.yml")
                    spec.front_end.build(first).save(fe_file)
                del res
            tool = track_tool()
            out["tool"] = tool
            if tool:
                for method in CPP_METHODS:
                    csv = os.path.join(tmp, f"cpp_{method}.csv")
                    t0 = time.perf_counter()
                    p = subprocess.run([tool, video, "--front-end", fe_file, "--method",
                                        method, "-o", csv, "--quiet"], capture_output=True, text=True)
                    wall = time.perf_counter() - t0
                    if p.returncode != 0:
                        raise RuntimeError(f"dpsym-track --method {method} failed ({p.returncode}): {p.stderr}")
                    with open(csv) as f:
                        rows = sum(1 for _ in f) - 1
                    out["cpp"][method] = rows / wall
                    out["cpp_frames"] = rows
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return out
