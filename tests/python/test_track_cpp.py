"""The C++ program dpsym-track against the Python library: the same frames
give the same rows (ROI columns exactly, bearings to 1e-9, errors exactly:
%.17g round-trips a double), and its exit codes. Skipped unless
DPSYM_TRACK_TOOL names the built program (make test sets it)."""

import csv
import io
import math
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

import dpsym
from dpsym.frontend import polar_front_end

TOOL = os.environ.get("DPSYM_TRACK_TOOL")
pytestmark = pytest.mark.skipif(not TOOL and not os.environ.get("CI"),
                                reason="set DPSYM_TRACK_TOOL to the built dpsym-track (make test does)")

HEADER = ["frame", "time", "reference", "roi_column", "roi_start", "roi_width", "bearing", "error"]


# ------------------------------------------------------------------ frames

def panorama(k, W=256, H=40, enter=2):
    """A textured 360-degree panorama; from frame `enter` on, a bright symmetric bar
    moving 25 columns a frame (across the seam). W = 256: every bearing
    (c + 0.5) * 360 / W - 180 has at most 6 decimals, so %.6f prints it exactly."""
    rng = np.random.default_rng(1)
    img = cv2.GaussianBlur(rng.normal(0, 25, (H, W)).astype(np.float32), (0, 0), 1.0) * 2 + 100
    img += np.random.default_rng(50 + k).normal(0, 2, (H, W)).astype(np.float32)
    if k >= enter:
        yy, xx = np.mgrid[0:H, 0:W]
        dx = (xx - (30 + 25 * k) + W // 2) % W - W // 2
        img[(np.abs(dx) <= 5) & (yy >= 5) & (yy < H - 5)] = 230
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def ring(k, shape=(240, 320), centre=(161.3, 118.6), radius=104.2, enter=2, speed=40.0):
    """A raw catadioptric frame: a textured mirror disc on a bright background
    (the rim estimate finds it); from frame `enter` on, a bright blob in the mirror
    moving `speed` degrees of azimuth a frame."""
    h, w = shape
    rng = np.random.default_rng(3)
    tex = cv2.resize(rng.integers(40, 200, (h // 8 + 1, w // 8 + 1), np.uint8), (w, h),
                     interpolation=cv2.INTER_LINEAR).astype(float)
    yy, xx = np.mgrid[0:h, 0:w]
    if k >= enter:
        a = math.radians(speed * k)
        tex[np.hypot(xx - centre[0] - 65 * math.cos(a), yy - centre[1] - 65 * math.sin(a)) <= 12] = 250
    cover = np.clip(radius - np.hypot(xx - centre[0], yy - centre[1]) + 0.5, 0, 1)
    img = cover * tex + (1 - cover) * 225 + np.random.default_rng(100 + k).normal(0, 3, (h, w))
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def write_folder(path, frames):
    os.makedirs(path, exist_ok=True)
    for k, f in enumerate(frames):
        assert cv2.imwrite(os.path.join(path, f"{k:04d}.png"), f)
    return str(path)


def read_back(folder, flag):
    """The frames as the tool reads them (sorted names; grey for --panorama, BGR otherwise)."""
    return [cv2.imread(os.path.join(folder, n), flag) for n in sorted(os.listdir(folder))]


def write_video(path, frames, fps=10):
    h, w = frames[0].shape[:2]
    vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (w, h))
    assert vw.isOpened()
    for f in frames:
        vw.write(cv2.cvtColor(f, cv2.COLOR_GRAY2BGR) if f.ndim == 2 else f)
    vw.release()
    return str(path)


# ------------------------------------------------------------------ running

@pytest.fixture
def tool():
    assert TOOL, "DPSYM_TRACK_TOOL must be set in CI"
    return TOOL


def run(tool, *args):
    return subprocess.run([tool, *map(str, args)], capture_output=True, text=True, timeout=300)


def rows_of(text, decides=False):
    lines = text.splitlines()
    assert lines and lines[0] == ",".join(HEADER + (["detected", "level"] if decides else []))
    return list(csv.DictReader(io.StringIO(text)))


def python_results(frames, params=None, motion=None, front_end=None):
    det = dpsym.MotionDetector(params, motion, front_end=front_end)
    return [det.apply(f) for f in frames]


def assert_rows_match(rows, results, fps=None):
    assert len(rows) == len(results)
    for k, (row, res) in enumerate(zip(rows, results)):
        assert int(row["frame"]) == k
        assert row["time"] == ("" if fps is None else f"{k / fps:.6f}")
        if res.is_reference:
            assert row["reference"] == "1"
            assert [row[c] for c in HEADER[3:]] == [""] * 5, row
            continue
        roi = res.roi
        assert row["reference"] == "0"
        assert (int(row["roi_column"]), int(row["roi_start"]), int(row["roi_width"])) == \
            (roi.center, roi.start, roi.width), k
        assert abs(float(row["bearing"]) - roi.bearing) <= 1e-9, k
        assert float(row["error"]) == roi.error, k  # %.17g: the same double
        if res.detected is not None:  # the detector decides: the same decision and level
            assert row["detected"] == ("1" if res.detected else "0") and float(row["level"]) == res.level, k


# ------------------------------------------------------------------ agreement with Python

def test_panorama_folder_matches_python(tool, tmp_path):
    folder = write_folder(tmp_path / "pano", [panorama(k) for k in range(10)])
    r = run(tool, folder, "--panorama", "--method", "symmetry", "--reference", 2, "--fps", 4)
    assert r.returncode == 0, r.stderr
    rows = rows_of(r.stdout)
    expected = python_results(read_back(folder, cv2.IMREAD_GRAYSCALE), motion=dpsym.MotionParams(reference_frames=2))
    assert_rows_match(rows, expected, fps=4)
    assert len({row["roi_column"] for row in rows[2:]}) > 3  # the bar is followed
    assert "10 frames (2 reference)" in r.stderr and "ms per frame" in r.stderr


def test_polar_front_end_on_raw_frames_matches_python(tool, tmp_path):
    folder = write_folder(tmp_path / "raw", [ring(k) for k in range(6)])
    out = tmp_path / "track.csv"
    r = run(tool, folder, "-o", out, "--method", "symmetry", "--reference", 2, "--quiet")
    assert r.returncode == 0, r.stderr
    assert r.stderr == "" and r.stdout == ""
    frames = read_back(folder, cv2.IMREAD_COLOR)
    fe = polar_front_end(frames[0])
    assert fe.panorama.width == 720
    rows = rows_of(out.read_text())
    assert_rows_match(rows, python_results(frames, motion=dpsym.MotionParams(reference_frames=2), front_end=fe))
    # the blob moves 40 degrees of image azimuth a frame: the bearing follows it
    bearings = [float(row["bearing"]) for row in rows[2:]]
    assert all(abs((b - a + 180) % 360 - 180 + 40) < 5 for a, b in zip(bearings, bearings[1:]))

    # the same front end from a file (as OmniFrontEnd.save writes it) gives the same rows
    fe.save(str(tmp_path / "fe.yml"))
    r2 = run(tool, folder, "--front-end", tmp_path / "fe.yml", "--method", "symmetry", "--reference", 2, "--quiet")
    assert r2.returncode == 0, r2.stderr
    assert r2.stdout == out.read_text()


def test_params_file_written_by_python(tool, tmp_path):
    folder = write_folder(tmp_path / "pano", [panorama(k) for k in range(8)])
    frames = read_back(folder, cv2.IMREAD_GRAYSCALE)
    pp = dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(threshold=60, max_radius=12, border="wrap"))
    mp = dpsym.MotionParams(reference_frames=2, smoothing=2, roi_width=9)
    pp.save(str(tmp_path / "p.yml"), motion=mp)
    r = run(tool, folder, "--panorama", "--method", "symmetry", "--params", tmp_path / "p.yml")
    assert r.returncode == 0, r.stderr
    rows = rows_of(r.stdout)
    assert_rows_match(rows, python_results(frames, pp, mp))
    assert {row["roi_width"] for row in rows[2:]} == {"9"}
    default = run(tool, folder, "--panorama", "--method", "symmetry", "--reference", 2)
    assert default.returncode == 0 and default.stdout != r.stdout  # the file's parameters are used


def test_reference_overrides_the_params_file(tool, tmp_path):
    folder = write_folder(tmp_path / "pano", [panorama(k) for k in range(7)])
    dpsym.PipelineParams().save(str(tmp_path / "p.yml"), motion=dpsym.MotionParams(reference_frames=1))
    r = run(tool, folder, "--panorama", "--method", "symmetry", "--params", tmp_path / "p.yml", "--reference", 3)
    assert r.returncode == 0, r.stderr
    rows = rows_of(r.stdout, decides=True)  # a reference of 3 frames: the detector decides
    assert [row["reference"] for row in rows] == ["1"] * 3 + ["0"] * 4
    assert_rows_match(rows, python_results(read_back(folder, cv2.IMREAD_GRAYSCALE),
                                           motion=dpsym.MotionParams(reference_frames=3)))


def test_write_params_round_trip(tool, tmp_path):
    pp = dpsym.PipelineParams(hysteresis=dpsym.HysteresisParams(low=5, high=11))
    pp.save(str(tmp_path / "in.yml"), motion=dpsym.MotionParams(update="running", update_rate=0.25))
    r = run(tool, "--method", "symmetry", "--params", tmp_path / "in.yml", "--reference", 4, "--write-params",
            tmp_path / "out.yml")
    assert r.returncode == 0, r.stderr
    assert dpsym.PipelineParams.load(str(tmp_path / "out.yml")) == pp
    mp = dpsym.MotionParams.load(str(tmp_path / "out.yml"))
    assert (mp.reference_frames, mp.update, mp.update_rate) == (4, "running", 0.25)


# ------------------------------------------------------------------ videos

def test_video_file(tool, tmp_path):
    video = write_video(tmp_path / "v.avi", [ring(k % 6) for k in range(12)], fps=10)
    r = run(tool, video, "--method", "symmetry", "--reference", 2)
    assert r.returncode == 0, r.stderr
    rows = rows_of(r.stdout)
    assert len(rows) == 12
    assert [row["time"] for row in rows] == [f"{k / 10:.6f}" for k in range(12)]  # the container's fps
    assert [row["reference"] for row in rows] == ["1"] * 2 + ["0"] * 10
    assert all(-180 <= float(row["bearing"]) <= 180 for row in rows[2:])


def test_truncated_video_fails_and_keeps_the_rows(tool, tmp_path):
    video = write_video(tmp_path / "v.avi", [ring(k % 6) for k in range(16)])
    data = open(video, "rb").read()
    cut = tmp_path / "cut.avi"
    cut.write_bytes(data[: len(data) // 2])
    out = tmp_path / "cut.csv"
    r = run(tool, cut, "-o", out, "--method", "symmetry")
    assert r.returncode == 1, r.stderr
    msg = r.stderr.strip().splitlines()[-1]
    assert "stopped at frame" in msg and "of 16" in msg, r.stderr
    k = int(msg.split("stopped at frame ")[1].split()[0])
    assert 0 < k < 16
    rows = rows_of(out.read_text())
    assert [int(row["frame"]) for row in rows] == list(range(k))


def test_unopenable_video_is_bad_usage(tool, tmp_path):
    for name, data in (("empty.avi", b""), ("junk.avi", b"not a video " * 50)):
        (tmp_path / name).write_bytes(data)
        r = run(tool, tmp_path / name)
        assert r.returncode == 2, r.stderr
        assert r.stderr.splitlines()[0] == f"dpsym-track: {tmp_path / name} is not a video OpenCV can decode"


# ------------------------------------------------------------------ failures mid-stream

def test_undecodable_frame_fails_and_keeps_the_rows(tool, tmp_path):
    folder = write_folder(tmp_path / "pano", [panorama(k) for k in range(6)])
    with open(os.path.join(folder, "0003.png"), "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + b"\0" * 40)  # a PNG signature and nothing decodable
    out = tmp_path / "o.csv"
    r = run(tool, folder, "--panorama", "-o", out, "--method", "symmetry")
    assert r.returncode == 1
    assert "frame 3" in r.stderr and "0003.png" in r.stderr
    assert [row["frame"] for row in rows_of(out.read_text())] == ["0", "1", "2"]


def test_frame_of_another_size_fails(tool, tmp_path):
    frames = [panorama(k) for k in range(4)] + [panorama(4, W=200)]
    folder = write_folder(tmp_path / "pano", frames)
    r = run(tool, folder, "--panorama", "--method", "symmetry")
    assert r.returncode == 1
    assert "frame 4 is 200x40x1, the frames before it 256x40x1" in r.stderr
    assert len(rows_of(r.stdout)) == 4


# ------------------------------------------------------------------ usage

@pytest.mark.parametrize("args, says", [
    ([], "no INPUT"),
    (["--bogus", "{dir}"], "unknown option --bogus"),
    (["{dir}", "{dir}"], "more than one INPUT"),
    (["{dir}", "--reference", "0"], "--reference must be an integer >= 1"),
    (["{dir}", "--reference", "2x"], "--reference must be an integer >= 1"),
    (["{dir}", "--fps", "-3"], "--fps must be a number > 0"),
    (["{dir}", "--panorama", "--front-end", "{dir}/0000.png"], "exclude each other"),
    (["{dir}", "--params"], "--params needs a value"),
    (["{dir}", "--params", "{dir}/missing.yml"], "missing.yml"),
    (["{dir}", "--method", "mog2"], "--method must be fused or symmetry, got 'mog2'"),
    (["{dir}", "--reference", "2"], "the default method, fused: "),
    (["{dir}", "--method", "fused", "--reference", "2"], "--method fused: "),
])
def test_bad_usage_exits_2_with_one_line(tool, tmp_path, args, says):
    folder = write_folder(tmp_path / "pano", [panorama(0)])
    r = run(tool, *[a.format(dir=folder) for a in args])
    assert r.returncode == 2
    lines = r.stderr.splitlines()
    assert lines[0].startswith("dpsym-track: ") and says in lines[0], r.stderr
    assert lines[1].startswith("usage: dpsym-track INPUT")
    assert r.stdout == ""


def test_missing_input_exits_2(tool, tmp_path):
    r = run(tool, tmp_path / "nowhere", "--panorama")
    assert r.returncode == 2
    assert r.stderr.splitlines()[0] == f"dpsym-track: cannot read INPUT {tmp_path / 'nowhere'}: No such file or directory"


def test_write_params_into_a_missing_folder_exits_1(tool, tmp_path):
    folder = write_folder(tmp_path / "pano", [panorama(0)])
    r = run(tool, folder, "--panorama", "--write-params", tmp_path / "no" / "p.yml")
    assert r.returncode == 1
    assert "cannot open" in r.stderr and str(tmp_path / "no" / "p.yml") in r.stderr
    assert r.stdout == ""  # nothing ran


def assert_same_decisions(rows, py, n):
    """dpsym-track's rows and dpsym track's (both CSVs as dicts): the same
    reference frames, ROI centres, decisions and levels."""
    assert len(rows) == len(py) == n
    for k, (c, q) in enumerate(zip(rows, py)):
        assert c["reference"] == q["reference"], k
        if c["reference"] == "1":
            assert c["detected"] == q["detected"] == "" and c["level"] == q["level"] == ""
            continue
        assert c["roi_column"] == q["roi_column"] and c["detected"] == q["detected"], (k, c, q)
        assert float(c["level"]) == pytest.approx(float(q["level"]), rel=1e-12, abs=1e-12), k


@pytest.mark.parametrize("raw", [False, True])
def test_method_fused_decides_as_dpsym_track_does(tool, tmp_path, raw):
    # the object enters after the fused detector's 8 reference frames; the blob in the mirror at 10 degrees a
    # frame stays within the confirmation radius over the fused detector's lag (docs/decision.md)
    frames = [ring(k, enter=9, speed=10.0) for k in range(14)] if raw else [panorama(k, enter=9) for k in range(14)]
    folder = write_folder(tmp_path / "in", frames)
    r = run(tool, folder, "--method", "fused", "--quiet", *([] if raw else ["--panorama"]))
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == ",".join(HEADER + ["detected", "level"])
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    p = subprocess.run([sys.executable, "-m", "dpsym", "track", folder, "-o", str(tmp_path / "py"), "--method",
                        "fused", "--no-video", "-q", *([] if raw else ["--panorama"])],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    with open(tmp_path / "py" / "track.csv", newline="") as f:
        py = list(csv.DictReader(f))
    assert_same_decisions(rows, py, 14)
    assert any(c["detected"] == "1" for c in rows[8:]), "the moving object is detected"


@pytest.mark.parametrize("error", ["paper", "symmetry_difference"])
def test_method_symmetry_decides_as_dpsym_track_does(tool, tmp_path, error):
    # a reference of 4 frames: the symmetry detector decides (docs/decision.md, "The symmetry detector's
    # decision"), in both programs alike; the object enters at frame 6 (zscore wants a larger reference)
    folder = write_folder(tmp_path / "in", [panorama(k, enter=6) for k in range(14)])
    dpsym.PipelineParams().save(str(tmp_path / "p.yml"), motion=dpsym.MotionParams(error=error, smoothing=2))
    args = [folder, "--panorama", "--method", "symmetry", "--params", tmp_path / "p.yml", "--reference", 4]
    r = run(tool, *args)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[0] == ",".join(HEADER + ["detected", "level"])
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    n = sum(row["detected"] == "1" for row in rows)
    assert r.stderr.strip().endswith(f", motion detected on {n} of 10 compared frames"), r.stderr
    p = subprocess.run([sys.executable, "-m", "dpsym", "track", str(folder), "-o", str(tmp_path / "py"),
                        "--method", "symmetry", "--params", str(tmp_path / "p.yml"), "--reference", "4",
                        "--no-video", "-q", "--panorama"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    with open(tmp_path / "py" / "track.csv", newline="") as f:
        py = list(csv.DictReader(f))
    assert_same_decisions(rows, py, 14)
    assert [c["detected"] for c in rows[4:6]] == ["0", "0"], "nothing moves before frame 6"
    assert n > 0, "the moving object is detected"
    # a reference of fewer than 3 frames: no decision, no columns
    small = run(tool, folder, "--panorama", "--method", "symmetry", "--reference", 2)
    assert small.returncode == 0 and small.stdout.splitlines()[0] == ",".join(HEADER)
    assert "motion detected" not in small.stderr


def test_the_default_method_is_fused(tool, tmp_path):
    # the object enters after the fused detector's 8 reference frames
    folder = write_folder(tmp_path / "in", [panorama(k, enter=9) for k in range(14)])
    r = run(tool, folder, "--panorama")
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[0] == ",".join(HEADER + ["detected", "level"])
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert [row["reference"] for row in rows] == ["1"] * 8 + ["0"] * 6
    n = sum(row["detected"] == "1" for row in rows)
    assert n > 0, "the moving object is detected"
    assert r.stderr.strip().endswith(f", motion detected on {n} of 6 compared frames"), r.stderr
    fused = run(tool, folder, "--panorama", "--method", "fused")
    assert fused.returncode == 0 and fused.stdout == r.stdout
    symmetry = run(tool, folder, "--panorama", "--method", "symmetry")
    assert symmetry.returncode == 0 and symmetry.stdout.splitlines()[0] == ",".join(HEADER)
    help_text = run(tool, "--help")
    assert help_text.returncode == 0 and "--method fused (the default)" in help_text.stdout


@pytest.mark.parametrize("motion, field", [(dict(error="zscore"), "error"), (dict(update="running"), "update")])
def test_a_params_file_of_the_symmetry_method_needs_method_symmetry(tool, tmp_path, motion, field):
    folder = write_folder(tmp_path / "pano", [panorama(k) for k in range(10)])
    dpsym.PipelineParams().save(str(tmp_path / "p.yml"), motion=dpsym.MotionParams(reference_frames=2, **motion))
    r = run(tool, folder, "--panorama", "--params", tmp_path / "p.yml")
    assert r.returncode == 2 and r.stdout == "", r.stderr
    line = r.stderr.splitlines()[0]
    assert line.startswith(f"dpsym-track: --params {tmp_path / 'p.yml'} sets motion.{field}, ") and \
        "--method symmetry" in line, r.stderr
    sym = run(tool, folder, "--panorama", "--params", tmp_path / "p.yml", "--method", "symmetry")
    assert sym.returncode == 0 and sym.stdout.splitlines()[0] == ",".join(HEADER), sym.stderr
    # said explicitly, the fused method uses the file's pipeline nodes and leaves its motion node
    fused = run(tool, folder, "--panorama", "--params", tmp_path / "p.yml", "--method", "fused")
    assert fused.returncode == 0 and fused.stdout.splitlines()[0] == ",".join(HEADER + ["detected", "level"])
    # a file with the default motion node (as --write-params writes one) is fine under the default
    dpsym.PipelineParams().save(str(tmp_path / "q.yml"), motion=dpsym.MotionParams(reference_frames=2))
    assert run(tool, folder, "--panorama", "--params", tmp_path / "q.yml").stdout == fused.stdout
