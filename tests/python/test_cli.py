"""The `dpsym` command line: every subcommand on small generated inputs, its
outputs against the library's own answers, and its exit codes (0 done, 2 bad
usage with one line on stderr, 1 failure while running, keeping what was
written)."""

import csv
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

import dpsym
import dpsym.simulate
from dpsym.frontend import polar_front_end
from dpsym.data import sample_path

from synthetic_scene import panoramas, render
from cli_asserts import assert_usage as assert_usage_error

BIN = Path(sys.executable).parent / "dpsym"


def run(*args, cwd=None, check=None):
    """`python -m dpsym ARGS`; returns the CompletedProcess (text)."""
    p = subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                       cwd=cwd, timeout=300)
    if check is not None:
        assert p.returncode == check, f"exit {p.returncode}, stderr:\n{p.stderr}\nstdout:\n{p.stdout}"
    return p


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def write_folder(folder, frames):
    folder.mkdir()
    for i, f in enumerate(frames):
        assert cv2.imwrite(str(folder / f"f{i:03d}.png"), f)
    return folder


def raw_frames(n=6):
    """Raw catadioptric frames: the embedded sample with a bright symmetric
    block moving round the mirror ring (a real background, a known motion)."""
    base = cv2.imread(sample_path(), cv2.IMREAD_COLOR)
    rim = dpsym.estimate_mirror_region(base)
    cx, cy = rim.centre
    out = []
    for i in range(n):
        img = base.copy()
        if i >= 2:
            a = np.deg2rad(40 + 35 * i)
            r = 0.6 * rim.outer_radius
            c = (int(cx + r * np.cos(a)), int(cy + r * np.sin(a)))
            cv2.circle(img, c, 14, (250, 250, 250), -1)
        out.append(img)
    return out


def detector_rows(frames, params=None, motion=None, front_end=None):
    det = dpsym.MotionDetector(params, motion, front_end=front_end)
    return [det.apply(f) for f in frames]


def check_rows_equal(rows, results):
    assert len(rows) == len(results)
    for r, res in zip(rows, results):
        assert r["reference"] == ("1" if res.is_reference else "0")
        if res.is_reference:
            assert r["bearing"] == "" and r["roi_column"] == ""
        else:
            assert int(r["roi_column"]) == res.roi.center
            assert int(r["roi_start"]) == res.roi.start
            assert int(r["roi_width"]) == res.roi.width
            assert float(r["bearing"]) == res.roi.bearing
            assert float(r["error"]) == res.roi.error
            if res.detected is not None:  # the detector decides: the columns detected and level
                assert r["detected"] == ("1" if res.detected else "0") and float(r["level"]) == res.level


# ------------------------------------------------------------------ help and usage

@pytest.mark.parametrize("cmd", ["panorama", "symmetry", "signature", "track", "demo"])
def test_every_subcommand_has_help(cmd):
    p = run(cmd, "--help", check=0)
    assert p.stdout.startswith("usage: dpsym " + cmd)


def test_console_script_and_module_are_the_same_program():
    assert BIN.exists(), "the console script 'dpsym' is installed beside the interpreter"
    a = subprocess.run([str(BIN), "--version"], capture_output=True, text=True, check=True).stdout
    assert a.strip() == f"dpsym {dpsym.__version__}" == run("--version", check=0).stdout.strip()


def test_no_command_and_unknown_options_are_usage_errors():
    assert run().returncode == 2
    assert_usage_error(run("track", "x.mp4", "--no-such-flag"), "--no-such-flag")
    assert_usage_error(run("nonsense"), "nonsense")


@pytest.mark.parametrize("args,words", [
    (["track", "missing.mp4"], ["missing.mp4", "no such file"]),
    (["symmetry", "missing.png", "-o", "S.png"], ["missing.png"]),
    (["symmetry", "{sample}", "-o", "S.png", "--threshold", "-3"], ["threshold"]),
    (["symmetry", "{sample}", "-o", "S.png", "--band", "x"], ["--band"]),
    (["symmetry", "{sample}", "-o", "S.png", "--params", "nope.yml"], ["--params", "nope.yml"]),
    (["symmetry", "{sample}", "-o", "nofolder/S.png"], ["nofolder"]),
    (["symmetry", "{sample}", "-o", "S.png", "--write-params", "nofolder/p.yml"], ["--write-params"]),
    (["track", "{sample}", "--reference", "-1"], ["reference_frames"]),
    (["track", "{sample}", "--hyperbolic", "30,40,600"], ["--centre"]),
    (["track", "{sample}", "--limit", "0"], ["--limit"]),
    (["panorama", "{sample}", "-o", "out.txt"], ["image file name"]),
    (["demo", "--scenario", "nope"], ["nope"]),
])
def test_bad_usage_exits_2_with_one_line(tmp_path, args, words):
    args = [a.replace("{sample}", sample_path()) for a in args]
    assert_usage_error(run(*args, cwd=tmp_path), *words)


def test_bad_parameter_file_is_a_usage_error(tmp_path):
    (tmp_path / "bad.yml").write_text("%YAML:1.0\n---\nsymmetry: [1, 2\n")
    p = run("symmetry", sample_path(), "-o", tmp_path / "S.png", "--params", tmp_path / "bad.yml")
    assert p.returncode == 2 and "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1


# ------------------------------------------------------------------ panorama

def test_panorama_of_an_image_is_the_library_front_end(tmp_path):
    run("panorama", sample_path(), "-o", tmp_path / "p.png", check=0)
    img = cv2.imread(sample_path(), cv2.IMREAD_COLOR)
    expected = polar_front_end(img)(img)
    assert np.array_equal(cv2.imread(str(tmp_path / "p.png"), cv2.IMREAD_UNCHANGED), expected)


def test_panorama_of_a_folder_and_of_a_video(tmp_path):
    frames = raw_frames(4)
    write_folder(tmp_path / "raw", frames)
    run("panorama", tmp_path / "raw", "-o", tmp_path / "panos", "--width", 360, "--quiet", check=0)
    out = sorted((tmp_path / "panos").iterdir())
    fe = polar_front_end(frames[0], width=360)
    assert [cv2.imread(str(p), cv2.IMREAD_UNCHANGED).shape for p in out] == [fe(f).shape for f in frames]
    assert np.array_equal(cv2.imread(str(out[3]), cv2.IMREAD_UNCHANGED), fe(frames[3]))
    run("panorama", tmp_path / "raw", "-o", tmp_path / "panos.avi", "--width", 360, "--quiet", check=0)
    cap = cv2.VideoCapture(str(tmp_path / "panos.avi"))
    n = 0
    while cap.read()[0]:
        n += 1
    assert n == 4


def test_panorama_writes_the_front_end_it_used(tmp_path):
    run("panorama", sample_path(), "-o", tmp_path / "p.png", "--write-front-end", tmp_path / "fe.yml", check=0)
    fe = dpsym.OmniFrontEnd.load(str(tmp_path / "fe.yml"))
    img = cv2.imread(sample_path(), cv2.IMREAD_COLOR)
    assert np.array_equal(fe(img), cv2.imread(str(tmp_path / "p.png"), cv2.IMREAD_UNCHANGED))
    # and reads it back
    run("panorama", sample_path(), "-o", tmp_path / "q.png", "--front-end", tmp_path / "fe.yml", check=0)
    assert np.array_equal(cv2.imread(str(tmp_path / "q.png"), cv2.IMREAD_UNCHANGED), fe(img))


def test_hyperbolic_mirror_flags(tmp_path):
    run("panorama", sample_path(), "-o", tmp_path / "p.png", "--hyperbolic", "30,40,300", "--centre", "315,218",
        "--width", 400, "--height", 60, check=0)
    img = cv2.imread(sample_path(), cv2.IMREAD_COLOR)
    fe = dpsym.OmniFrontEnd(dpsym.HyperbolicMirror(30, 40, 300, (315, 218)), (640, 480),
                            panorama=dpsym.PanoramaParams(width=400, height=60))
    assert np.array_equal(cv2.imread(str(tmp_path / "p.png"), cv2.IMREAD_UNCHANGED), fe(img))


# ------------------------------------------------------------------ symmetry

def test_symmetry_image_and_axes_equal_the_library(tmp_path):
    img = render([("figure", 100, 40), ("bar", 250, 220)], frame_seed=3)
    cv2.imwrite(str(tmp_path / "in.png"), img)
    run("symmetry", tmp_path / "in.png", "-o", tmp_path / "S.png", "--threshold", 60, "--max-radius", 30,
        check=0)
    S = cv2.imread(str(tmp_path / "S.png"), cv2.IMREAD_UNCHANGED)
    N = cv2.imread(str(tmp_path / "S_axes.png"), cv2.IMREAD_UNCHANGED)
    ref = dpsym.symmetry(img, threshold=60, max_radius=30)  # a picture: border clip
    assert S.dtype == np.uint16 and np.array_equal(S, ref.S)
    assert np.array_equal(N, dpsym.row_maxima(ref.S, 1, "clip"))


def test_symmetry_of_the_panorama_with_a_front_end(tmp_path):
    run("symmetry", sample_path(), "-o", tmp_path / "S.tif", "--polar", "--axes", tmp_path / "N.png", check=0)
    img = cv2.imread(sample_path(), cv2.IMREAD_COLOR)
    res = dpsym.SignaturePipeline(front_end=polar_front_end(img)).compute(img)
    assert np.array_equal(cv2.imread(str(tmp_path / "S.tif"), cv2.IMREAD_UNCHANGED), res.symmetry)
    assert np.array_equal(cv2.imread(str(tmp_path / "N.png"), cv2.IMREAD_UNCHANGED), res.axes)


def test_symmetry_scales_eight_bit_outputs(tmp_path):
    run("symmetry", sample_path(), "-o", tmp_path / "S.jpg", "--grey", check=0)
    S = cv2.imread(str(tmp_path / "S.jpg"), cv2.IMREAD_UNCHANGED)
    assert S.dtype == np.uint8 and S.max() >= 250


# ------------------------------------------------------------------ signature

def test_signature_csv_rows_are_the_library_signatures(tmp_path):
    frames = panoramas(5)
    write_folder(tmp_path / "p", frames)
    run("signature", tmp_path / "p", "-o", tmp_path / "sig.csv", "--plot", tmp_path / "sig.png",
        "--threshold", 80, check=0)
    rows = read_csv(tmp_path / "sig.csv")
    pipe = dpsym.SignaturePipeline(dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(threshold=80,
                                                                                        border="wrap")))
    assert len(rows) == 5
    for r, f in zip(rows, frames):
        got = np.array([float(r[f"s{u}"]) for u in range(360)])
        assert np.array_equal(got, pipe.signature(f))
    plot = cv2.imread(str(tmp_path / "sig.png"))
    assert plot is not None and plot.shape[1] > 360


# ------------------------------------------------------------------ track

def test_track_panoramas_csv_equals_the_detector(tmp_path):
    frames = panoramas(8)
    write_folder(tmp_path / "p", frames)
    p = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "out", "--method", "symmetry", "--reference", 3,
            "--fps", 10, check=0)
    assert "frames: 8 (3 reference, 5 compared)" in p.stdout
    rows = read_csv(tmp_path / "out" / "track.csv")
    # a reference of 3 frames: the symmetry detector decides (docs/decision.md)
    assert list(rows[0]) == ["frame", "time", "reference", "roi_column", "roi_start", "roi_width", "bearing",
                             "error", "detected", "level"]
    check_rows_equal(rows, detector_rows(frames, motion=dpsym.MotionParams(reference_frames=3)))
    assert [float(r["time"]) for r in rows] == [i / 10 for i in range(8)]
    cap = cv2.VideoCapture(str(tmp_path / "out" / "track.mp4"))
    ok, img = cap.read()
    assert ok and img.shape[1] == 360 and img.shape[0] > 80  # the panorama and the error strip
    assert (tmp_path / "out" / "summary.md").read_text().startswith("# dpsym track")


def test_track_params_file_and_flags(tmp_path):
    frames = panoramas(7)
    write_folder(tmp_path / "p", frames)
    pp = dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(threshold=50, border="wrap", max_radius=20))
    mp = dpsym.MotionParams(reference_frames=2, smoothing=3, roi_width=10)
    pp.save(str(tmp_path / "params.yml"), motion=mp)
    run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "a", "--method", "symmetry", "--params",
        tmp_path / "params.yml", "--no-video", "--write-params", tmp_path / "used.yml", "-q", check=0)
    check_rows_equal(read_csv(tmp_path / "a" / "track.csv"), detector_rows(frames, pp, mp))
    assert dpsym.PipelineParams.load(str(tmp_path / "used.yml")) == pp
    assert dpsym.MotionParams.load(str(tmp_path / "used.yml")) == mp
    # a flag overrides the file
    run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "b", "--method", "symmetry", "--params",
        tmp_path / "params.yml", "--no-video", "--roi-width", 20, "-q", check=0)
    mp.roi_width = 20
    check_rows_equal(read_csv(tmp_path / "b" / "track.csv"), detector_rows(frames, pp, mp))


def test_track_raw_frames_through_the_default_front_end(tmp_path):
    frames = raw_frames(6)
    write_folder(tmp_path / "raw", frames)
    run("track", tmp_path / "raw", "-o", tmp_path / "out", "--method", "symmetry", "--reference", 2, "--no-video", "-q",
        check=0)
    fe = polar_front_end(frames[0])
    check_rows_equal(read_csv(tmp_path / "out" / "track.csv"),
                     detector_rows(frames, motion=dpsym.MotionParams(reference_frames=2), front_end=fe))


def test_track_reference_clip(tmp_path):
    frames = panoramas(8)
    write_folder(tmp_path / "ref", frames[:3])
    write_folder(tmp_path / "run", frames[3:])
    run("track", tmp_path / "run", "--panorama", "--method", "symmetry", "--reference-clip", tmp_path / "ref", "-o",
        tmp_path / "out", "--no-video", "-q", check=0)
    det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=0))
    for f in frames[:3]:
        det.add_reference(f)
    check_rows_equal(read_csv(tmp_path / "out" / "track.csv"), [det.apply(f) for f in frames[3:]])


def test_track_truth_and_baseline_columns(tmp_path):
    frames = panoramas(8, start=40, step=23)
    write_folder(tmp_path / "p", frames)
    # a hand-made truth in the simulator's format: person 0 is the figure, 12 degrees wide
    with open(tmp_path / "truth.csv", "w") as f:
        f.write("frame,time,people,person0_bearing,person0_width,person0_distance,gain,events\n")
        for i in range(8):
            if i >= 3:
                col = (40 + 23 * (i - 3)) % 360
                f.write(f"{i},{i / 10},1,{(col + 0.5) - 180},12,2.0,1.0,\n")
            else:
                f.write(f"{i},{i / 10},0,,,,1.0,\n")
    p = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "out", "--method", "symmetry", "--reference", 3,
            "--truth", tmp_path / "truth.csv", "--baseline", "--no-video", "--roi-width", 8, check=0)
    rows = read_csv(tmp_path / "out" / "track.csv")
    res = detector_rows(frames, motion=dpsym.MotionParams(reference_frames=3, roi_width=8))
    for i, (r, x) in enumerate(zip(rows, res)):
        if i < 3:
            assert r["hit"] == "" and r["people"] == "0"
            continue
        truth = (40 + 23 * (i - 3)) % 360 + 0.5 - 180
        # the ROI covers [start, start + 8) columns of one degree: a hit when within 4 + 6 degrees
        lo = x.roi.start - 180
        d = (lo + 4 - truth + 180) % 360 - 180
        assert r["hit"] == ("1" if abs(d) <= 10 else "0"), (i, r, truth)
        assert float(r["bearing_error"]) == pytest.approx(abs((x.roi.bearing - truth + 180) % 360 - 180))
        assert r["mog2_bearing"] != "" and r["mog2_hit"] in ("0", "1")
    assert "ROI on person 0" in p.stdout and "MOG2" in p.stdout


def test_track_video_file(tmp_path):
    frames = panoramas(6)
    w = cv2.VideoWriter(str(tmp_path / "in.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10, (360, 80), False)
    assert w.isOpened()
    for f in frames:
        w.write(f)
    w.release()
    run("track", tmp_path / "in.avi", "--panorama", "-o", tmp_path / "out", "--method", "symmetry", "--reference", 2,
        "-q", check=0)
    rows = read_csv(tmp_path / "out" / "track.csv")
    assert len(rows) == 6 and rows[3]["time"] == repr(0.3)


def test_truncated_video_exits_1_and_keeps_what_was_written(tmp_path):
    frames = panoramas(40)
    w = cv2.VideoWriter(str(tmp_path / "in.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10, (360, 80), False)
    for f in frames:
        w.write(f)
    w.release()
    data = (tmp_path / "in.avi").read_bytes()
    (tmp_path / "cut.avi").write_bytes(data[: len(data) // 2])
    p = run("track", tmp_path / "cut.avi", "--panorama", "-o", tmp_path / "out", "--method", "symmetry", "--reference",
            2, "-q")
    assert p.returncode == 1, p.stderr
    assert "frame" in p.stderr and "Traceback" not in p.stderr
    rows = read_csv(tmp_path / "out" / "track.csv")
    assert 2 < len(rows) < 40
    cap = cv2.VideoCapture(str(tmp_path / "out" / "track.mp4"))
    n = 0
    while cap.read()[0]:
        n += 1
    assert n == len(rows)  # the annotated video is finalised with every frame before the failure


def test_frame_of_another_size_exits_1_naming_it(tmp_path):
    frames = panoramas(5)
    frames[3] = cv2.resize(frames[3], (300, 80))
    write_folder(tmp_path / "p", frames)
    p = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "out", "--method", "symmetry", "--reference", 1,
            "-q")
    assert p.returncode == 1 and "frame 3" in p.stderr, p.stderr
    assert len(read_csv(tmp_path / "out" / "track.csv")) == 3


def test_progress_is_plain_lines_off_a_terminal_and_quiet_is_silent(tmp_path):
    frames = panoramas(4)
    write_folder(tmp_path / "p", frames)
    p = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "a", "--no-video", check=0)
    assert "\r" not in p.stderr and "track: 4/4 frames" in p.stderr
    q = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "b", "--no-video", "-q", check=0)
    assert q.stderr == "" and q.stdout == ""


def test_csv_to_stdout(tmp_path):
    frames = panoramas(4)
    write_folder(tmp_path / "p", frames)
    p = run("signature", tmp_path / "p", "-o", "-", "-q", check=0)
    assert p.stdout.splitlines()[0].startswith("frame,time,s0,s1,") and len(p.stdout.splitlines()) == 5


# ------------------------------------------------------------------ demo

def test_demo_writes_the_figures_and_the_accuracy_table(tmp_path):
    p = run("demo", "-o", tmp_path / "d", "--frames", 16, "-q", check=0)
    d = tmp_path / "d"
    for name in ("fig9_panel.png", "fig9_sample.png", "contact_sheet.png", "error_plot.png"):
        img = cv2.imread(str(d / name))
        assert img is not None and img.shape[0] > 100, name
    for name, n in (("fig10.mp4", 16), ("raw.mp4", 16)):
        cap = cv2.VideoCapture(str(d / name))
        k = 0
        while cap.read()[0]:
            k += 1
        assert k == n, name
    rows = read_csv(d / "track.csv")
    truth = dpsym.simulate.read_truth(d / "raw.csv")
    assert len(rows) == len(truth) == 16
    # the CSV's truth columns are the simulator's person 0
    for r, t in zip(rows, truth):
        assert (r["truth_bearing"] == "") == (t["person0_bearing"] is None)
        if t["person0_bearing"] is not None:
            assert float(r["truth_bearing"]) == t["person0_bearing"]
    assert "dpsym symmetry signatures" in p.stdout and "OpenCV MOG2" in p.stdout
    assert (d / "summary.md").read_text().startswith("# dpsym demo")


def test_demo_on_the_empty_room_scores_nothing_and_still_draws(tmp_path):
    p = run("demo", "-o", tmp_path / "d", "--scenario", "empty", "--frames", 8, "-q", check=0)
    assert "| 0 " in p.stdout  # no frame with a person to score
    assert cv2.imread(str(tmp_path / "d" / "fig9_panel.png")) is not None


def test_track_with_the_tracker_equals_a_tracker_fed_the_rois(tmp_path):
    frames = panoramas(14, start=40, step=4)
    write_folder(tmp_path / "p", frames)
    run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "out", "--method", "symmetry", "--reference", 3,
        "--fps", 10, "--tracker", "--no-video", "-q", check=0)
    rows = read_csv(tmp_path / "out" / "track.csv")
    assert "track_bearing" in rows[0]
    det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=3, peaks=3))
    trk = dpsym.BearingTracker()
    for r, f in zip(rows, frames):
        res = det.apply(f)
        if res.is_reference:
            assert r["tracks"] == ""
            continue
        # the detector decides (a reference of 3): only detected frames' ROIs are measurements
        assert res.detected is not None and r["detected"] == ("1" if res.detected else "0")
        tracks = trk.update([(x.bearing, x.error) for x in res.rois] if res.detected else [], 0.1)
        conf = [t for t in tracks if t.confirmed]
        assert int(r["tracks"]) == len(conf)
        if conf:
            best = min(conf, key=lambda t: (-t.score, t.id))
            assert int(r["track_id"]) == best.id and float(r["track_bearing"]) == best.bearing
        else:
            assert r["track_id"] == ""
    assert any(r["tracks"] not in ("", "0") for r in rows), "the moving figure is tracked at some point"


def intensity_scores(frames, method, reference=3):
    """Column scores of the intensity peers, written here from their
    definitions (docs/cli.md): MOG2 foreground counts, or the column sums of
    |frame - previous frame|; the first `reference` frames only train."""
    mog = cv2.createBackgroundSubtractorMOG2(history=500, varThreshold=16, detectShadows=False)
    out, prev = [], None
    for i, f in enumerate(frames):
        if method == "mog2":
            score = (mog.apply(f) > 0).sum(axis=0).astype(np.float64)
        else:
            cur = f.astype(np.float64)
            score = np.zeros(f.shape[1]) if prev is None else np.abs(cur - prev).sum(axis=0)
            prev = cur
        if i >= reference:
            out.append(score)
    return out


@pytest.mark.parametrize("method", ["mog2", "framediff", "framediff_lognorm"])
def test_track_offers_the_intensity_methods_labelled(tmp_path, method):
    frames = panoramas(8)
    write_folder(tmp_path / "p", frames)
    with open(tmp_path / "truth.csv", "w") as f:  # a truth, so the summary names the method
        f.write("frame,person0_bearing,person0_width\n" + "".join(f"{i},0.5,10\n" for i in range(8)))
    p = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "out", "--reference", 3, "--method", method,
            "--truth", tmp_path / "truth.csv", "--no-video", check=0)
    rows = read_csv(tmp_path / "out" / "track.csv")
    assert [r["reference"] for r in rows] == ["1"] * 3 + ["0"] * 5
    assert "| intensity: " in p.stdout


@pytest.mark.parametrize("method", ["mog2", "framediff"])
def test_the_evaluations_undecided_intensity_peers_score_as_defined(method):
    from dpsym.evaluate.motion import IntensityColumns
    frames = panoramas(8)
    cols = IntensityColumns({"mog2": "mog2", "framediff": "diff"}[method], 3, roi_width=32, smoothing=0, k=1,
                            separation=32)
    got = [cols.apply(f, f) for f in frames]
    assert got[:3] == [None] * 3
    for fs, score in zip(got[3:], intensity_scores(frames, method)):
        roi = dpsym.motion_roi(score, 32)
        assert np.array_equal(fs.score, score) and fs.rois[0].center == roi.center


def decided_as_rows(rows, frames, det):
    """Checks the track rows' decision against the frames straight into the
    binding `det` (panoramas: plain = pano); the number of detected frames."""
    n = 0
    for r, f in zip(rows, frames):
        res = det.apply(f if f.ndim == 2 else cv2.cvtColor(f, cv2.COLOR_BGR2GRAY))
        assert r["reference"] == ("1" if res.is_reference else "0")
        if res.is_reference:
            assert r["detected"] == "" and r["level"] == ""
            continue
        assert r["detected"] == ("1" if res.detected else "0") and float(r["level"]) == res.level
        assert int(r["roi_column"]) == res.roi.center
        n += bool(res.detected)
    return n


@pytest.mark.parametrize("method", ["mog2", "framediff", "framediff_lognorm"])
def test_track_intensity_methods_decide_like_the_library_detector(tmp_path, method):
    # 8 reference frames (3 would give a bound of t(0.99; 1)), then a figure walking 6 columns a frame
    frames = [render([("bar", 300, 230)] + ([("figure", 40 + 6 * (i - 8), 40)] if i >= 8 else []), frame_seed=100 + i)
              for i in range(20)]
    write_folder(tmp_path / "p", frames)
    p = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "out", "--reference", 8, "--method", method,
            "--no-video", check=0)
    rows = read_csv(tmp_path / "out" / "track.csv")
    assert list(rows[0])[8:10] == ["detected", "level"]
    assert [r["reference"] for r in rows] == ["1"] * 8 + ["0"] * 12
    mp = dpsym.MotionParams()  # the track job's ROI width, smoothing and peaks; panoramas: plain = pano
    det = dpsym.IntensityMotionDetector(dpsym.IntensityMotionParams(
        kind={"mog2": "mog2", "framediff": "diff", "framediff_lognorm": "lognorm"}[method], reference_frames=8,
        roi_width=mp.roi_width, smoothing=mp.smoothing, peaks=mp.peaks, peak_separation=mp.peak_separation))
    n = decided_as_rows(rows, frames, det)  # the detector's result itself: its decision and its ROI
    assert n > 0 and f"- motion detected on {n} of 12 compared frames" in p.stdout


def test_track_fused_decides_like_the_detector_and_counts_its_detections(tmp_path):
    frames = panoramas(16, start=40, step=6)
    write_folder(tmp_path / "p", frames)
    p = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "out", "--method", "fused", "--no-video",
            check=0)
    rows = read_csv(tmp_path / "out" / "track.csv")
    assert list(rows[0])[:10] == ["frame", "time", "reference", "roi_column", "roi_start", "roi_width", "bearing",
                                  "error", "detected", "level"]
    det = dpsym.FusedMotionDetector()  # the same frames straight into the binding (panoramas: plain = pano)
    n = decided_as_rows(rows, frames, det)
    assert f"- motion detected on {n} of 8 compared frames" in p.stdout
    assert_usage_error(run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "o2", "--method", "fused",
                           "--reference", 2), "reference_frames")


# ------------------------------------------------------------------ track: the default method

def test_track_default_is_the_fused_method(tmp_path):
    # the figure walks in after the fused detector's 8 calibration frames (nobody moving in them)
    frames = [render([("bar", 300, 230)] + ([("figure", 40 + 6 * (i - 9), 40)] if i >= 9 else []),
                     frame_seed=100 + i) for i in range(16)]
    write_folder(tmp_path / "p", frames)
    p = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "default", "--no-video", check=0)
    rows = read_csv(tmp_path / "default" / "track.csv")
    assert list(rows[0]) == ["frame", "time", "reference", "roi_column", "roi_start", "roi_width", "bearing",
                             "error", "detected", "level"]
    assert [r["reference"] for r in rows] == ["1"] * 8 + ["0"] * 8  # the fused detector's 8 calibration frames
    n = sum(r["detected"] == "1" for r in rows)
    assert n > 0, "the walking figure is detected"
    assert f"- motion detected on {n} of 8 compared frames" in p.stdout
    assert "- method: dpsym fused" in p.stdout
    # the same rows as --method fused, and other rows than --method symmetry
    run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "fused", "--method", "fused", "--no-video", "-q",
        check=0)
    assert read_csv(tmp_path / "fused" / "track.csv") == rows
    s = run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "sym", "--method", "symmetry", "--no-video",
            check=0)
    assert "detected" not in read_csv(tmp_path / "sym" / "track.csv")[0]
    assert "- method: dpsym symmetry" in s.stdout and "motion detected" not in s.stdout


def test_track_help_says_the_default_method_and_why():
    text = " ".join(run("track", "--help", check=0).stdout.split())
    assert "fused (the default)" in text and "held-out" in text and "no false alarm" in text


@pytest.mark.parametrize("flag", [["--error", "zscore"], ["--update", "running"], ["--update-rate", "0.2"],
                                  ["--reference-clip", "{ref}"]])
def test_track_options_of_the_symmetry_method_need_method_symmetry(tmp_path, flag):
    frames = panoramas(8)
    write_folder(tmp_path / "ref", frames[:3])
    write_folder(tmp_path / "p", frames[3:])
    flag = [f.replace("{ref}", str(tmp_path / "ref")) for f in flag]
    assert_usage_error(run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "a", *flag),
                       f"dpsym track: {flag[0]} goes with --method symmetry, not the default method, fused")
    for method in ("fused", "framediff"):
        assert_usage_error(run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "b", "--method", method,
                               *flag), f"{flag[0]} goes with --method symmetry, not --method {method}")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()  # refused before any output
    run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "c", "--method", "symmetry", *flag, "--no-video",
        "-q", check=0)
    # a reference of 1 frame gives no decision; the reference clip's 3 frames do (docs/decision.md)
    assert ("detected" in read_csv(tmp_path / "c" / "track.csv")[0]) == (flag[0] == "--reference-clip")


@pytest.mark.parametrize("motion, field", [(dict(error="symmetry_difference"), "error"),
                                           (dict(update="running"), "update")])
def test_track_params_file_of_the_symmetry_method_needs_method_symmetry(tmp_path, motion, field):
    frames = panoramas(10)
    write_folder(tmp_path / "p", frames)
    dpsym.PipelineParams().save(str(tmp_path / "p.yml"), motion=dpsym.MotionParams(reference_frames=2, **motion))
    assert_usage_error(run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "a", "--params",
                           tmp_path / "p.yml"), f"--params {tmp_path / 'p.yml'} sets motion.{field} ",
                       "--method symmetry")
    run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "s", "--params", tmp_path / "p.yml", "--method",
        "symmetry", "--no-video", "-q", check=0)
    check_rows_equal(read_csv(tmp_path / "s" / "track.csv"),
                     detector_rows(frames, motion=dpsym.MotionParams(reference_frames=2, **motion)))
    # said explicitly, fused takes the file's pipeline nodes and leaves its motion node
    run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "f", "--params", tmp_path / "p.yml", "--method",
        "fused", "--no-video", "-q", check=0)
    assert "detected" in read_csv(tmp_path / "f" / "track.csv")[0]
    # a file with the default motion node (what --write-params of a default run writes) is fine
    dpsym.PipelineParams().save(str(tmp_path / "q.yml"), motion=dpsym.MotionParams(reference_frames=2))
    run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "q", "--params", tmp_path / "q.yml", "--no-video",
        "-q", check=0)
    assert read_csv(tmp_path / "q" / "track.csv") == read_csv(tmp_path / "f" / "track.csv")


def test_track_default_reference_of_fewer_than_3_frames_names_the_default_method(tmp_path):
    write_folder(tmp_path / "p", panoramas(4))
    assert_usage_error(run("track", tmp_path / "p", "--panorama", "-o", tmp_path / "o", "--reference", 2),
                       "dpsym track (the default method, fused): ", "reference_frames")
