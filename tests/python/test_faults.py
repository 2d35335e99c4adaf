"""Faults in the command line's input and output (issue 14): a camera that
stops delivering, a corrupt frame mid-stream, a resolution change, a full
disk under the CSV or the video (a real one: a small tmpfs, and a file size
limit). Each run reports the frame, keeps what was written before it and
exits 1; none ends in a traceback. (A truncated video and a frame of another
size in a folder: tests/python/test_cli.py.)"""

import csv
import os
import resource
import shutil
import subprocess
import sys

import cv2
import numpy as np
import pytest

import dpsym.bags
import dpsym.cli
import dpsym.cli.track
import dpsym.frames
from dpsym.frames import CsvSink, FrameSource, StreamError, VideoSink

from synthetic_scene import render


def panoramas(n):
    return [render([("bar", 300, 230)] + ([("figure", (40 + 23 * i) % 360, 40)] if i >= 2 else []),
                   frame_seed=200 + i) for i in range(n)]


def run(*args, **kw):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          timeout=300, **kw)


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
    monkeypatch.setattr(dpsym.bags, "open_frames",  # what dpsym.cli.options.open_input opens IN with
                        lambda spec, **kw: FrameSource("camera", spec, capture=StoppingCamera(frames), **kw))
    rc = dpsym.cli.main(["track", "0", "--panorama", "-o", str(tmp_path / "out"), "--method", "symmetry",
                         "--reference", "1", "-q"])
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
    p = run("track", folder, "--panorama", "-o", tmp_path / "out", "--method", "symmetry", "--reference", 1, "-q")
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
    p = run("track", tmp_path / "bad.avi", "--panorama", "-o", tmp_path / "out", "--method", "symmetry",
            "--reference", 2, "-q")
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
    p = run("track", folder, "--panorama", "-o", tmp_path / "out", "--method", "symmetry", "--reference", 1, "-q")
    assert p.returncode == 1 and "frame 4 is 360x60" in p.stderr, p.stderr
    assert len(rows(tmp_path / "out" / "track.csv")) == 4


def test_a_full_disk_under_the_csv_exits_1_naming_the_frame(tmp_path):
    folder = tmp_path / "p"
    folder.mkdir()
    for i, f in enumerate(panoramas(3)):
        assert cv2.imwrite(str(folder / f"f{i:03d}.png"), f)
    p = run("track", folder, "--panorama", "-o", tmp_path / "out", "--csv", "/dev/full", "--no-video",
            "--method", "symmetry", "--reference", 1, "-q")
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
    video = tmp_path / "full.mp4"  # a video file name (checked before the work) on a device that takes nothing
    video.symlink_to("/dev/full")
    p = run("track", folder, "--panorama", "-o", tmp_path / "out", "--video", video, "--method", "symmetry",
            "--reference", 1, "-q")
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


# ---------------------------------------------------------------- a disk that fills up in the middle of a video

def panorama_folder(path, n):
    path.mkdir()
    for i, f in enumerate(panoramas(n)):
        assert cv2.imwrite(str(path / f"f{i:03d}.png"), f)
    return path


def frames_in(video):
    """(the container's frame count, the frames that decode from the start)."""
    cap = cv2.VideoCapture(str(video))
    count, n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT)), 0
    while cap.read()[0]:
        n += 1
    cap.release()
    return count, n


def stopped_at(stderr, video, command="track"):
    """The frame the one line of stderr names for the video: it keeps frames 0..N-1."""
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert lines[0].startswith(f"dpsym {command}: {video}: "), stderr
    import re
    m = re.search(r"at frame (\d+):.*; the video keeps frames 0\.\.(\d+);", lines[0])
    assert m and int(m.group(2)) == int(m.group(1)) - 1, stderr
    return int(m.group(1))


def file_size_limit(n):
    return lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (n, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))


# Blind the sink's check (as a quota or a network file system can be): only the read-back at close sees the fault.
BLIND = ("import sys, dpsym.frames, dpsym.cli; dpsym.frames.VideoSink.room = lambda self: (None, None); "
         "sys.exit(dpsym.cli.main(sys.argv[1:]))")


def test_a_file_size_limit_mid_video_exits_1_keeping_a_playable_video(tmp_path):
    folder = panorama_folder(tmp_path / "p", 60)
    out = tmp_path / "out"
    # 60 annotated frames make a video of about 0.7 MB: the limit is passed half-way (EFBIG; Python ignores SIGXFSZ)
    p = run("track", folder, "--panorama", "-o", out, "--method", "symmetry", "--reference", 1, "-q",
            preexec_fn=file_size_limit(1_000_000))
    assert p.returncode == 1, p.stderr
    n = stopped_at(p.stderr, out / "track.mp4")
    assert 0 < n < 60 and "file size limit nearly reached" in p.stderr, p.stderr
    assert frames_in(out / "track.mp4") == (n, n)
    assert len(rows(out / "track.csv")) == n + 1  # the CSV row of frame n came before its video frame


def test_panorama_to_a_video_under_a_file_size_limit_exits_1_keeping_a_playable_video(tmp_path):
    from dpsym.data import sample_path
    img = cv2.imread(sample_path(), cv2.IMREAD_COLOR)
    rng = np.random.default_rng(3)
    (tmp_path / "raw").mkdir()
    for i in range(40):  # noise, so that the frames do not compress to nothing
        assert cv2.imwrite(str(tmp_path / "raw" / f"r{i:03d}.png"), cv2.add(img, rng.integers(0, 40, img.shape,
                                                                                               dtype=np.uint8)))
    out = tmp_path / "pano.mp4"
    p = run("panorama", tmp_path / "raw", "-o", out, "--width", 360, "-q", preexec_fn=file_size_limit(1_000_000))
    assert p.returncode == 1, p.stderr
    n = stopped_at(p.stderr, out, "panorama")
    assert 0 < n < 40 and "file size limit nearly reached" in p.stderr, p.stderr
    assert frames_in(out) == (n, n)


def test_a_fault_the_check_cannot_see_is_found_when_the_video_is_read_back(tmp_path):
    folder = panorama_folder(tmp_path / "p", 60)
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, "-c", BLIND, "track", str(folder), "--panorama", "-o", str(out),
                        "--method", "symmetry", "--reference", "1", "-q"], capture_output=True, text=True, timeout=300,
                       preexec_fn=file_size_limit(300_000))
    assert p.returncode == 1 and "Traceback" not in p.stderr, p.stderr
    last = p.stderr.strip().splitlines()[-1]  # before it OpenCV's and FFmpeg's own warnings of the failed writes
    assert last.startswith(f"dpsym track: {out / 'track.mp4'}: ") and "of the 60 written can be read back" in last \
        and "file size limit or quota" in last, p.stderr
    assert sum(line.startswith("dpsym") for line in p.stderr.splitlines()) == 1, p.stderr
    assert len(rows(out / "track.csv")) == 60


def can_mount_tmpfs(where):
    if os.geteuid() != 0 or not shutil.which("unshare"):
        return False
    probe = subprocess.run(["unshare", "--mount", "sh", "-c", 'mount -t tmpfs -o size=64k tmpfs "$1"', "sh",
                            str(where)], capture_output=True, timeout=60)
    return probe.returncode == 0


def test_a_full_file_system_mid_video_exits_1_keeping_a_playable_video(tmp_path):
    out, kept = tmp_path / "out", tmp_path / "kept"
    out.mkdir()
    kept.mkdir()
    if not can_mount_tmpfs(out):
        pytest.skip("mounting a tmpfs (unshare --mount, as root) is not permitted here")
    folder = panorama_folder(tmp_path / "p", 60)
    # a 1000 KiB file system of its own under the output folder (in a mount namespace: gone when it ends);
    # what is left on it is copied out before
    script = ('mount -t tmpfs -o size=1000k tmpfs "$1" || exit 99; "$2" -m dpsym track "$3" --panorama -o "$1" '
              '--method symmetry --reference 1 -q; rc=$?; df -B1 "$1" >&2; cp "$1"/track.mp4 "$1"/track.csv "$4"/; '
              'exit $rc')
    p = subprocess.run(["unshare", "--mount", "sh", "-c", script, "sh", str(out), sys.executable, str(folder),
                        str(kept)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 1, p.stderr
    line, df = p.stderr.split("\n", 1)
    assert "tmpfs" in df, p.stderr
    n = stopped_at(line, out / "track.mp4")
    assert 0 < n < 60 and "disk nearly full" in line and f"free on {out}" in line, p.stderr
    assert frames_in(kept / "track.mp4") == (n, n)
    assert len(rows(kept / "track.csv")) == n + 1
    assert not (out / "track.mp4").exists()  # it was written on the tmpfs, not beneath it


class FakeStatvfs:
    """os.statvfs of a file system with `free(call)` bytes free at each call."""

    def __init__(self, free):
        self.free, self.calls = free, 0

    def __call__(self, path):
        self.calls += 1
        return os.statvfs_result((4096, 1, 0, 0, self.free(self.calls - 1), 0, 0, 0, 0, 255))


def test_the_space_check_stops_before_the_frame_that_would_not_fit(tmp_path, monkeypatch):
    frame = cv2.cvtColor(panoramas(1)[0], cv2.COLOR_GRAY2BGR)
    path = tmp_path / "v.mp4"
    sink = VideoSink(str(path), 10)
    # exactly the margin free for frames 0..6, one byte less at frame 7
    fake = FakeStatvfs(lambda k: sink.margin(frame) - (k == 7))
    monkeypatch.setattr(dpsym.frames.os, "statvfs", fake)
    for k in range(7):
        sink.write(frame)
    try:
        sink.write(frame)
        raise AssertionError("no error")
    except StreamError as e:
        assert e.frame == 7 and f"{path}: disk nearly full at frame 7: " in str(e), e
        assert f"free on {tmp_path}" in str(e) and str(e).endswith("the video keeps frames 0..6"), e
    assert fake.calls == 8 and sink.frames == 7
    assert frames_in(path) == (7, 7)
    try:
        sink.write(frame)
        raise AssertionError("no error")
    except StreamError as e:
        assert e.frame == 7 and "closed" in str(e)
    sink.close()  # finalised already: nothing more to say
    # nearly full before the first frame: no file at all
    monkeypatch.setattr(dpsym.frames.os, "statvfs", FakeStatvfs(lambda k: 1000))
    sink = VideoSink(str(tmp_path / "w.avi"))
    with pytest.raises(StreamError, match="at frame 0: 0.00 MB free .*; no video was written"):
        sink.write(frame)
    assert not (tmp_path / "w.avi").exists()


def test_close_reads_the_video_back_and_never_masks_the_first_error(tmp_path, monkeypatch):
    """A real fault the space check cannot see (it is blinded, as a quota would
    blind it): the file size limit of this process, for the time of the test."""
    monkeypatch.setattr(VideoSink, "room", lambda self: (None, None))
    frames = [np.random.default_rng(k).integers(0, 256, (80, 360, 3), dtype=np.uint8) for k in range(3)]
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (100_000, hard))
    try:
        sink = VideoSink(str(tmp_path / "a.mp4"))
        for k in range(20):
            sink.write(frames[k % 3])
        with pytest.raises(StreamError, match=r"a.mp4: .*of the 20 written can be read back \(the disk may be full, "
                                              r"or a file size limit or quota was hit\)") as e:
            sink.close()
        assert e.value.frame == frames_in(tmp_path / "a.mp4")[1] < 20
        # inside `with`, during another error: that error is raised, the video's added as a note
        with pytest.raises(KeyError) as e:
            with VideoSink(str(tmp_path / "b.avi")) as sink:
                for k in range(20):
                    sink.write(frames[k % 3])
                raise KeyError("the first error")
        assert any("b.avi: " in n and "can be read back" in n for n in e.value.__notes__), e.value.__notes__
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))


def test_track_keeps_the_first_error_when_the_video_fails_too(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(VideoSink, "room", lambda self: (None, None))
    frames = [cv2.cvtColor(f, cv2.COLOR_GRAY2BGR) for f in panoramas(5)]
    monkeypatch.setattr(dpsym.bags, "open_frames",  # what dpsym.cli.options.open_input opens IN with
                        lambda spec, **kw: FrameSource("camera", spec, capture=StoppingCamera(frames), **kw))
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, hard))  # the CSV fits, the video does not
    try:
        rc = dpsym.cli.main(["track", "0", "--panorama", "-o", str(tmp_path / "out"), "--method", "symmetry",
                             "--reference", "1", "-q"])
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
    err = capsys.readouterr().err
    assert rc == 1 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("dpsym track: camera 0: stopped delivering at frame 5"), err
    assert "track.mp4: no frame of the 5 written can be read back" in err, err
    assert "and video keep" not in err, err
    assert len(rows(tmp_path / "out" / "track.csv")) == 5


def test_the_simulator_writing_a_video_under_a_file_size_limit_stops_keeping_a_playable_video(tmp_path):
    # Simulation.write_video goes through VideoSink: the same check (it used cv2.VideoWriter alone)
    out = tmp_path / "walk.avi"
    p = subprocess.run([sys.executable, "-c", f"""
import sys
from dpsym import simulate
from dpsym.frames import StreamError
try:
    simulate.scenario("walk", seed=0, frames=80).write_video({str(out)!r})
except StreamError as e:
    print(e.frame, e)
    sys.exit(1)
"""], capture_output=True, text=True, timeout=300, preexec_fn=file_size_limit(4_000_000))
    assert p.returncode == 1, p.stdout + p.stderr
    n = int(p.stdout.split()[0])
    assert 0 < n < 80 and "file size limit nearly reached" in p.stdout, p.stdout
    assert f"the video keeps frames 0..{n - 1}" in p.stdout, p.stdout
    assert frames_in(out) == (n, n)
