"""A bag's time in the track job: the bearing tracker steps by the
differences of the images' header stamps (irregular here, as a camera
driver that drops frames gives them), and the annotated video runs at the
topic's message rate over the bag."""

import csv
import subprocess
import sys

import cv2
import numpy as np
import pytest

pytest.importorskip("rosbags.highlevel", reason="rosbags is not installed (pip install dpsym[ros])")
pytest.importorskip("rosbags.image", reason="rosbags-image is not installed (pip install dpsym[ros])")

from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

import dpsym  # noqa: E402

from synthetic_scene import render  # noqa: E402

STORE = get_typestore(Stores.ROS2_HUMBLE)
IMAGE = "sensor_msgs/msg/Image"
T0 = 1_700_000_000
# header stamps (s after T0): 10 frames of 0.1 s, then steps of 0.3, 0.1, 0.5, 0.1, 0.2 ...
STEPS = [0.1] * 10 + [0.3, 0.1, 0.5, 0.1, 0.2, 0.1, 0.4, 0.1, 0.1, 0.3]
STAMPS = np.concatenate([[0.0], np.cumsum(STEPS)])
LOG_STEP_NS = 50_000_000  # the bag's log times: one message every 50 ms (20 Hz)


def seconds(i):
    """Stamp i as the time column gives it: sec + nanosec * 1e-9."""
    ns = int(round(STAMPS[i] * 1e9))
    return (T0 + ns // 10**9) + (ns % 10**9) * 1e-9


def frames():
    """A bar, then from frame 10 a figure walking 5 columns per 0.1 s of stamp time."""
    out = []
    for i, t in enumerate(STAMPS):
        objs = [("bar", 300, 230)] + ([("figure", int(round(40 + 50 * (t - STAMPS[10]))), 40)] if i >= 10 else [])
        out.append(render(objs, frame_seed=200 + i))
    return out


def write(path, imgs):
    Header, Time = STORE.types["std_msgs/msg/Header"], STORE.types["builtin_interfaces/msg/Time"]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c = w.add_connection("/pano", IMAGE, typestore=STORE)
        for i, (t, img) in enumerate(zip(STAMPS, imgs)):
            ns = int(round(t * 1e9))
            h = Header(stamp=Time(sec=T0 + ns // 10**9, nanosec=ns % 10**9), frame_id="camera")
            msg = STORE.types[IMAGE](header=h, height=img.shape[0], width=img.shape[1], encoding="mono8",
                                     is_bigendian=0, step=img.shape[1], data=img.reshape(-1))
            w.write(c, 5_000_000_000 + i * LOG_STEP_NS, STORE.serialize_cdr(msg, IMAGE))


def test_the_tracker_steps_by_the_stamps_and_the_video_runs_at_the_topics_rate(tmp_path):
    imgs = frames()
    write(tmp_path / "bag", imgs)
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-m", "dpsym", "track", str(tmp_path / "bag"), "--panorama", "--method",
                        "framediff", "--reference", "8", "--tracker", "-o", str(out), "-q"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    with open(out / "track.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["time"]) for r in rows] == pytest.approx(T0 + STAMPS, abs=1e-6)

    # the same frames straight into the library, the tracker stepped by the stamps' differences
    mp = dpsym.MotionParams()  # the job's ROI width and smoothing; --tracker asks for 3 peaks
    det = dpsym.IntensityMotionDetector(dpsym.IntensityMotionParams(
        kind="diff", reference_frames=8, roi_width=mp.roi_width, smoothing=mp.smoothing, peaks=3,
        peak_separation=mp.peak_separation))
    trk = dpsym.BearingTracker(dpsym.TrackerParams())
    uniform = dpsym.BearingTracker(dpsym.TrackerParams())  # what a fixed step would give
    differs = False
    for i, (r, img) in enumerate(zip(rows, imgs)):
        res = det.apply(img)
        if res.is_reference:
            continue
        meas = [(x.bearing, x.error) for x in res.rois] if res.detected else []
        tracks = trk.update(meas, seconds(i) - seconds(i - 1))  # the stamps as the time column has them
        fixed = uniform.update(meas, 1.0 / mp.frame_rate)
        conf = [t for t in tracks if t.confirmed]
        assert int(r["tracks"]) == len(conf)
        if conf:
            best = min(conf, key=lambda t: (-t.score, t.id))
            assert int(r["track_id"]) == best.id and float(r["track_bearing"]) == best.bearing
        differs |= [t.bearing for t in tracks] != [t.bearing for t in fixed]
    assert any(r["tracks"] not in ("", "0") for r in rows), "the walking figure is tracked"
    assert differs, "the irregular stamps must change the tracks (else this test shows nothing)"

    cap = cv2.VideoCapture(str(out / "track.mp4"))
    assert cap.isOpened()
    n = len(STAMPS)  # the topic's messages less one over the bag's duration (log times 50 ms apart)
    assert cap.get(cv2.CAP_PROP_FPS) == pytest.approx((n - 1) / ((n - 1) * LOG_STEP_NS * 1e-9 + 1e-9), rel=1e-3)
    cap.release()
