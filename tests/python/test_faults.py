"""Faults in the command line's input and output (issue 14): a camera that
stops delivering, a corrupt frame mid-stream, a resolution change, a full
disk under the CSV or the video. Each run reports the frame, keeps what was
written before it and exits 1; none ends in a traceback. (A truncated video
and a frame of another size in a folder: tests/python/test_cli.py.)"""

import csv
import subprocess
import sys

import cv2
import numpy as np

import dpsym.cli
from dpsym.frames import CsvSink, FrameSource, StreamError, VideoSink

from synthetic_scene import render


def panoramas(n):
    return [render([("bar", 300, 230)] + ([("figure", (40 + 23 * i) % 360, 40)] if i >= 2 else []),
                   frame_seed=200 + i) for i in range(n)]


def run(*args):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          timeout=300)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class StoppingCamera:
    """A VideoCapture that delivers `n` frames, then fails every read (unplugged, or timed out)."""

    def __init__(self, frames):
        self.frames, self.reads = list(frames), 0

    def read(self):
        self.reads += 1
        return (True, self.frames.pop(0)) if self.frames else (False, None)

    def release(self):
        pass

    def get(self, prop):
        return 0.0


def test_a_camera_that_stops_delivering_is_a_stream_error():
    src = FrameSource("camera", "0", capture=StoppingCamera(panoramas(3)))
    got = []
    try:
        for i, _, f in src:
            got.append(i)
        raise AssertionError("no error")
    except StreamError as e:
        assert e.frame == 3 and "stopped delivering at frame 3" in str(e)
    assert got == [0, 1, 2]


def test_track_on_a_camera_that_stops_exits_1_keeping_the_rows(tmp_path, monkeypatch, capsys):
    frames = [cv2.cvtColor(f, cv2.COLOR_GRAY2BGR) for f in panoramas(5)]
    monkeypatch.setattr(dpsym.cli, "open_frames",
                        lambda spec, **kw: FrameSource("camera", spec, capture=StoppingCamera(frames), **kw))
    rc = dpsym.cli.main(["track", "0", "--panorama", "-o", str(tmp_path / "out"), "--reference", "1", "-q"])
    err = capsys.readouterr().err
    assert rc == 1, err
    assert "stopped delivering at frame 5" in err and "Traceback" not in err
    assert len(rows(tmp_path / "out" / "track.csv")) == 5


def test_a_corrupt_frame_in_a_folder_exits_1_naming_it(tmp_path):
    folder = tmp_path / "p"
    folder.mkdir()
    for i, f in enumerate(panoramas(6)):
        assert cv2.imwrite(str(folder / f"f{i:03d}.png"), f)
    data = (folder / "f004.png").read_bytes()
    (folder / "f004.png").write_bytes(data[:40] + bytes(len(data) - 40))  # the header kept, the pixels gone
    p = run("track", folder, "--panorama", "-o", tmp_path / "out", "--reference", 1, "-q")
    assert p.returncode == 1 and "frame 4" in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert len(rows(tmp_path / "out" / "track.csv")) == 4


def test_a_video_damaged_in_the_middle_never_crashes(tmp_path):
    w = cv2.VideoWriter(str(tmp_path / "in.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10, (360, 80), False)
    for f in panoramas(30):
        w.write(f)
    w.release()
    data = bytearray((tmp_path / "in.avi").read_bytes())
    mid = len(data) // 2
    data[mid:mid + 4000] = bytes(4000)  # a burst of zeros: a frame or two undecodable
    (tmp_path / "bad.avi").write_bytes(bytes(data))
    p = run("track", tmp_path / "bad.avi", "--panorama", "-o", tmp_path / "out", "--reference", 2, "-q")
    assert p.returncode in (0, 1) and "Traceback" not in p.stderr, p.stderr
    n = len(rows(tmp_path / "out" / "track.csv"))
    if p.returncode == 1:  # stopped at a frame it names, with the rows before it
        assert f"frame {n}" in p.stderr, p.stderr
    else:
        assert n >= 28  # the decoder skipped the damage


def test_a_resolution_change_mid_stream_exits_1_naming_the_frame(tmp_path):
    frames = panoramas(6)
    frames[4] = cv2.resize(frames[4], (360, 60))
    folder = tmp_path / "p"
    folder.mkdir()
    for i, f in enumerate(frames):
        assert cv2.imwrite(str(folder / f"f{i:03d}.png"), f)
    p = run("track", folder, "--panorama", "-o", tmp_path / "out", "--reference", 1, "-q")
    assert p.returncode == 1 and "frame 4 is 360x60" in p.stderr, p.stderr
    assert len(rows(tmp_path / "out" / "track.csv")) == 4


def test_a_full_disk_under_the_csv_exits_1_naming_the_frame(tmp_path):
    folder = tmp_path / "p"
    folder.mkdir()
    for i, f in enumerate(panoramas(3)):
        assert cv2.imwrite(str(folder / f"f{i:03d}.png"), f)
    p = run("track", folder, "--panorama", "-o", tmp_path / "out", "--csv", "/dev/full", "--no-video",
            "--reference", 1, "-q")
    assert p.returncode == 1, p.stderr
    assert "/dev/full: cannot write the row of frame 0: No space left on device" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr
    p = run("signature", folder, "-o", "/dev/full")
    assert p.returncode == 1 and "No space left" in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_a_video_that_cannot_be_written_exits_1_keeping_the_csv(tmp_path):
    folder = tmp_path / "p"
    folder.mkdir()
    for i, f in enumerate(panoramas(3)):
        assert cv2.imwrite(str(folder / f"f{i:03d}.png"), f)
    p = run("track", folder, "--panorama", "-o", tmp_path / "out", "--video", "/dev/full", "--reference", 1, "-q")
    assert p.returncode == 1, p.stderr
    assert "cannot open a video writer at frame 0" in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert len(rows(tmp_path / "out" / "track.csv")) <= 1


def test_sinks_report_the_frame(tmp_path):
    sink = CsvSink("/dev/full", ["frame", "x"])
    try:
        sink.write({"frame": 7, "x": 1})
        raise AssertionError("no error")
    except StreamError as e:
        assert e.frame == 7 and "frame 7" in str(e)
    finally:
        try:
            sink.close()
        except OSError:
            pass
    v = VideoSink("/dev/full")
    try:
        v.write(np.zeros((8, 16), np.uint8))
        raise AssertionError("no error")
    except StreamError as e:
        assert e.frame == 0
