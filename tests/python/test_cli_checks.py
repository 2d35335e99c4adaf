"""Issue 25 ("Hardening II"), class 4 and the big integers of class 8: every
command-line input is checked before the work (numbers for range and
finiteness, output paths for their folder and extension, CSV inputs whole
with the file, line and column named, frame numbers against the input's
frames, inputs without frames), and an integer too large for a double is a
ValueError naming the parameter and its range. Each test is one the code
before the fix failed: an exit 0, a failure after the work, or an error
that named nothing."""

import csv
import os
import re
import subprocess
import sys

import cv2
import pytest

import dpsym
import dpsym.simulate
from dpsym.cli import build_parser
from dpsym.cli.errors import UsageError
from dpsym.data import sample_path
from dpsym.localisation import read_poses
from dpsym.truth import read_truth

from synthetic_scene import panoramas
from cli_asserts import assert_usage

N = 5  # frames of the panorama folder and video


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """A folder of N grey panoramas, the same as a video, a video without
    frames that OpenCV opens, and a map of the folder."""
    d = tmp_path_factory.mktemp("checks")
    (d / "p").mkdir()
    frames = panoramas(N)
    for i, f in enumerate(frames):
        assert cv2.imwrite(str(d / "p" / f"f{i:03d}.png"), f)
    h, w = frames[0].shape[:2]
    vw = cv2.VideoWriter(str(d / "v.avi"), cv2.VideoWriter.fourcc(*"MJPG"), 15, (w, h), True)
    for f in frames:
        vw.write(cv2.cvtColor(f, cv2.COLOR_GRAY2BGR))
    vw.release()
    vw = cv2.VideoWriter(str(d / "zero.avi"), cv2.VideoWriter.fourcc(*"MJPG"), 15, (w, h), True)
    vw.release()
    cap = cv2.VideoCapture(str(d / "zero.avi"))
    assert cap.isOpened() and not cap.read()[0], "a video OpenCV opens and reads no frame from"
    cap.release()
    p = run("map", "build", d / "p", "--panorama", "-o", d / "map.yml", "-q")
    assert p.returncode == 0, p.stderr
    return d


def write(path, text):
    path.write_text(text)
    return path


def poses_csv(path, frames, extra=""):
    lines = ["frame,x,y,heading,label"] + [f"{i},{i}.0,0.5,{10 * i},place{i}" for i in frames]
    return write(path, "\n".join(lines) + "\n" + extra)


# ------------------------------------------------------------------ numbers, as the flags are parsed

@pytest.mark.parametrize("argv, flag", [
    (["track", "x", "--fps", "0"], "--fps"),
    (["track", "x", "--fps", "-5"], "--fps"),
    (["track", "x", "--fps", "nan"], "--fps"),
    (["track", "x", "--fps", "inf"], "--fps"),
    (["map", "locate", "x", "--map", "m", "-o", "o.csv", "--fps", "inf"], "--fps"),
    (["track", "x", "--sector", "nan"], "--sector"),
    (["track", "x", "--low", "inf"], "--low"),
    (["signature", "x", "-o", "s.csv", "--min-elevation", "nan", "--hyperbolic", "30,40,600", "--centre", "320,240"],
     "--min-elevation"),
    (["track", "x", "--annulus", "320,240,nan,200"], "--annulus"),
    (["track", "x", "--start", "nan"], "--start"),
    (["evaluate", "--heldout-seed", "-1"], "--heldout-seed"),
    (["evaluate", "--seed", "-3"], "--seed"),
    (["evaluate", "--frames", "1"], "--frames"),
    (["evaluate", "--illumination", "--frames", "-1"], "--frames"),
    (["demo", "--seed", "-1"], "--seed"),
    (["map", "evaluate", "--seed", "-1"], "--seed"),
    (["map", "evaluate", "-j", "0"], "-j"),
    (["map", "evaluate", "--timing-places", "0"], "--timing-places"),
    (["map", "evaluate", "--places", "1"], "--places"),
    (["map", "build", "x", "-o", "m.yml", "-j", "-2"], "-j"),
    (["track", "x", "--band", str(2**40)], "--band"),
])
def test_a_number_flag_out_of_range_or_not_finite_is_refused_as_it_is_parsed(argv, flag):
    value = argv[argv.index(flag) + 1]
    with pytest.raises(UsageError, match=rf"argument {flag}(/--\w+)?: expected .*, got '{re.escape(value)}'"):
        build_parser().parse_args(argv)


@pytest.mark.parametrize("args, words", [
    (["--fps", "0"], ["--fps", "> 0"]),
    (["--fps", "nan"], ["--fps", "finite"]),
    (["--width", "0"], ["--width 0", "width must be in [1, 32766]"]),   # was silently 720
    (["--annulus", "20,20,30,10"], ["--annulus 20,20,30,10", "outer_radius"]),
    (["--min-elevation", "-10", "--max-elevation", "-20", "--hyperbolic", "30,40,600", "--centre", "180,40"],
     ["--min-elevation -10", "--max-elevation -20"]),
])
def test_track_refuses_bad_numbers_before_it_writes_anything(data, tmp_path, args, words):
    out = tmp_path / "out"
    assert_usage(run("track", data / "p", "-o", out, *args), *words)
    assert not out.exists()


def test_evaluate_frames_too_few_to_score_is_refused_before_the_run(tmp_path):
    p = run("evaluate", "--scenarios", "walk", "--methods", "symmetry", "--frames", "3", "-o", tmp_path / "E.md")
    assert_usage(p, "--frames must be at least 4", "got 3")
    assert not (tmp_path / "E.md").exists()


def test_parameter_flags_name_the_flag_and_the_parameters_range(data, tmp_path):
    p = run("signature", data / "p", "-o", tmp_path / "s.csv", "--low", "500")
    assert_usage(p, "--low 500:", "low must be <= high")
    p = run("map", "build", data / "p", "--panorama", "-o", tmp_path / "m.yml", "--bands", "0")
    assert_usage(p, "--bands 0:", "bands must be in [1, 4096]")
    assert not (tmp_path / "s.csv").exists() and not (tmp_path / "m.yml").exists()


@pytest.mark.parametrize("args, says", [
    (["--width", "0"], "argument --width: width must be in [1, 32766], got 0"),
    (["--inner", "nan"], "argument --inner: expected a finite number, got 'nan'"),
    (["--inner", "1.5"], "argument --inner: expected a number in [0, 1), got 1.5"),
])
def test_the_omni_demo_checks_its_numbers_before_the_work(tmp_path, args, says):
    p = subprocess.run([sys.executable, "-m", "dpsym.cli.omni_demo", *args, "--output", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and says in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------ outputs

def test_a_plot_that_cannot_be_written_is_refused_before_the_work(data, tmp_path):
    p = run("signature", data / "p", "-o", tmp_path / "s.csv", "--plot", tmp_path / "s.txt")
    assert_usage(p, "--plot", "s.txt", "not an image file name", ".png")
    assert not (tmp_path / "s.csv").exists()


def test_an_axes_image_that_cannot_be_written_is_refused_before_the_work(tmp_path):
    p = run("symmetry", sample_path(), "-o", tmp_path / "S.png", "--axes", tmp_path / "N.txt")
    assert_usage(p, "--axes", "N.txt", "not an image file name")
    assert not (tmp_path / "S.png").exists()


def test_a_video_that_cannot_be_written_is_refused_before_the_work(data, tmp_path):
    p = run("track", data / "p", "--panorama", "-o", tmp_path / "out", "--video", tmp_path / "v.webm")
    assert_usage(p, "--video", "v.webm", "not a video file name", ".mp4")
    assert not (tmp_path / "out").exists()


def test_a_sequence_is_not_written_as_a_folder_named_like_an_image(data, tmp_path):
    p = run("panorama", data / "p", "-o", tmp_path / "pano.png", "--annulus", "180,40,5,30")
    assert_usage(p, "pano.png", "sequence")
    assert not (tmp_path / "pano.png").exists()


def test_a_map_file_that_cannot_be_saved_is_refused_before_the_work(data, tmp_path):
    p = run("map", "build", data / "p", "--panorama", "-o", tmp_path / "m.yml.gz")
    assert_usage(p, "-o", "m.yml.gz", ".gz")


def test_an_output_that_is_a_folder_is_refused_before_the_work(data, tmp_path):
    (tmp_path / "dir.png").mkdir()
    p = run("symmetry", sample_path(), "-o", tmp_path / "dir.png")
    assert_usage(p, "dir.png", "is a folder")
    (tmp_path / "report").mkdir()
    p = run("map", "evaluate", "-o", tmp_path / "report", "--places", "2", "--timing-places", "1")
    assert_usage(p, "report", "is a folder")


def test_evaluate_plot_is_checked_before_the_run(tmp_path):
    sim = dpsym.simulate.scenario("walk", frames=4)
    video = sim.write_video(tmp_path / "walk.mp4")
    p = run("evaluate", video, "--truth", tmp_path / "walk.csv", "--methods", "fused", "-o", tmp_path / "E.md",
            "--plot", tmp_path / "E.txt")
    assert_usage(p, "--plot", "E.txt", "not an image file name")
    assert not (tmp_path / "E.md").exists()


# ------------------------------------------------------------------ CSV inputs: the library readers

@pytest.mark.parametrize("body, where", [
    ("frame,x,y,heading\n0,0,0,0\n1,nan,0,0\n", "line 3, column x: 'nan' is not a finite number"),
    ("frame,x,y,heading\n0,0,0,0\n1,1,inf,0\n", "line 3, column y: 'inf' is not a finite number"),
    ("frame,x,y,heading\n0,0,0,0\n1,1,0\n", "line 3: 3 cells, the header has 4"),
    ("frame,x,y,heading\n0,0,0,0,7\n", "line 2: 5 cells, the header has 4"),
    ("frame,x,y,heading\n0,0,,0\n", "line 2, column y: empty, but x and heading are given"),
    ("frame,x,y,heading\n0,0,0,0\n0,1,1,1\n", "line 3, column frame: frame 0 is given again (first on line 2)"),
    ("frame,label\n-1,a\n", "line 2, column frame: -1 is not a frame number"),
    ("frame,label\n1.5,a\n", "line 2, column frame: '1.5' is not a frame number"),
    ("frame,x,y\n0,0,0\n", "line 1: a pose needs the columns x, y and heading; heading missing"),
    ("frame,label\n0,a\n\n1,b\n5,c\n", "line 5, column frame: frame 5 matches no frame of the input (5 frames"),
])
def test_read_poses_checks_every_row_naming_file_line_and_column(tmp_path, body, where):
    path = write(tmp_path / "poses.csv", body)
    with pytest.raises(ValueError) as e:
        read_poses(str(path), frames=5)
    assert str(e.value).startswith(f"{path}: {where}"), str(e.value)


def test_read_poses_gives_the_rows_it_checked(tmp_path):
    path = write(tmp_path / "poses.csv", "frame,x,y,heading,label\n0,1.5,-2,90,a\n\n2,,,,b\n4,0,0,0,\n")
    assert read_poses(str(path), frames=5) == {0: {"pose": (1.5, -2.0, 90.0), "label": "a"}, 2: {"label": "b"},
                                                4: {"pose": (0.0, 0.0, 0.0)}}


TRUTH = ["frame,time,people,person0_bearing,person0_width,gain,events",
         "0,0.0,0,,,1.0,", "1,0.1,1,10,5,1.0,exposure@1.50", "2,0.2,1,20,5,1.0,"]


@pytest.mark.parametrize("line3, where", [
    ("1,nan,1,10,5,1.0,", "line 3, column time: 'nan' is not a finite number"),
    ("1,0.1,1,10,inf,1.0,", "line 3, column person0_width: 'inf' is not a finite number"),
    ("1,0.1,1,10,5,1.0", "line 3: 6 cells, the header has 7"),
    ("1,0.1,1,10,5,1.0,,x", "line 3: 8 cells, the header has 7"),
    ("1,0.1,1,10,,1.0,", "line 3, column person0_width: empty, but person0_bearing is given"),
    ("1,0.1,1,10,-5,1.0,", "line 3, column person0_width: -5 is not a width"),
    ("1,0.1,1.5,10,5,1.0,", "line 3, column people: 1.5 is not a count"),
    ("1,0.1,1,10,5,1.0,\n2,0.2,1,20,5,1.0,\n3,0.3,1,30,5,1.0,",
     "line 5, column frame: frame 3 matches no frame of the input (3 frames"),
    (None, "line 3: the file ends after frame 1, the input has 3 frames: no row for frame 2"),
])
def test_read_truth_checks_every_row_naming_file_line_and_column(tmp_path, line3, where):
    lines = TRUTH[:2] + ([line3] if line3 is not None else [TRUTH[2]])
    if line3 is None or "\n" not in line3:
        lines += TRUTH[3:] if line3 is not None else []
    path = write(tmp_path / "truth.csv", "\n".join(lines) + "\n")
    with pytest.raises(ValueError) as e:
        read_truth(path, frames=3)
    assert str(e.value).startswith(f"{path}: {where}"), str(e.value)


def test_read_truth_gives_the_rows_it_checked(tmp_path):
    path = write(tmp_path / "truth.csv", "\n".join(TRUTH) + "\n")
    assert read_truth(path, frames=3) == [
        {"frame": 0, "time": 0.0, "people": 0, "person0_bearing": None, "person0_width": None, "gain": 1.0,
         "events": ""},
        {"frame": 1, "time": 0.1, "people": 1, "person0_bearing": 10.0, "person0_width": 5.0, "gain": 1.0,
         "events": "exposure@1.50"},
        {"frame": 2, "time": 0.2, "people": 1, "person0_bearing": 20.0, "person0_width": 5.0, "gain": 1.0,
         "events": ""}]


def test_read_truth_reads_what_the_simulator_writes(tmp_path):
    sim = dpsym.simulate.scenario("walk", frames=4)
    path = dpsym.truth.write_truth(tmp_path / "t.csv", sim.truth_rows())
    assert read_truth(path, frames=4) == read_truth(path) == sim.truth_rows()


# ------------------------------------------------------------------ CSV inputs on the command line

def test_map_build_poses_numbered_from_1_is_an_error_before_the_work(data, tmp_path):
    poses = poses_csv(tmp_path / "p1.csv", range(1, N + 1))
    p = run("map", "build", data / "p", "--panorama", "--poses", poses, "-o", tmp_path / "m.yml")
    assert_usage(p, f"--poses {poses}: line {N + 1}, column frame: frame {N} matches no frame of the input "
                    f"({N} frames, numbered 0..{N - 1})")
    assert not (tmp_path / "m.yml").exists()


@pytest.mark.parametrize("bad, where", [("1,nan,0,10,b", "line 3, column x"), ("1,1,0", "line 3: 3 cells")])
def test_map_build_bad_pose_rows_are_errors_before_the_work(data, tmp_path, bad, where):
    poses = write(tmp_path / "p.csv", f"frame,x,y,heading,label\n0,0,0,0,a\n{bad}\n")
    p = run("map", "build", data / "p", "--panorama", "--poses", poses, "-o", tmp_path / "m.yml")
    assert_usage(p, f"--poses {poses}: {where}")
    assert not (tmp_path / "m.yml").exists()


def test_map_build_poses_that_match_no_frame_read_fail_when_the_count_is_not_known(data, tmp_path):
    # --limit cuts the count: the check comes after the work, but it is not an exit 0 with no poses
    poses = poses_csv(tmp_path / "late.csv", range(3, N))
    p = run("map", "build", data / "p", "--panorama", "--poses", poses, "--limit", 3, "-o", tmp_path / "m.yml", "-q")
    assert p.returncode == 1, p.stderr
    assert f"--poses {poses}: none of its frames (3..{N - 1}) is a frame of" in p.stderr, p.stderr
    assert not (tmp_path / "m.yml").exists()
    p = run("map", "build", data / "p", "--panorama", "--poses", poses_csv(tmp_path / "ok.csv", range(N)),
            "--limit", 3, "-o", tmp_path / "m.yml", "-q")
    assert p.returncode == 0, p.stderr


def test_map_locate_truth_numbered_from_1_is_an_error_before_the_work(data, tmp_path):
    truth = poses_csv(tmp_path / "t1.csv", range(1, N + 1))
    p = run("map", "locate", data / "p", "--panorama", "--map", data / "map.yml", "--truth", truth,
            "-o", tmp_path / "loc.csv")
    assert_usage(p, f"--truth {truth}: line {N + 1}, column frame: frame {N} matches no frame")
    assert not (tmp_path / "loc.csv").exists()


def test_track_truth_is_checked_against_the_frames_before_the_work(data, tmp_path):
    rows = dpsym.simulate.scenario("walk", frames=N + 1).truth_rows()
    longer = dpsym.truth.write_truth(tmp_path / "long.csv", rows)
    shorter = dpsym.truth.write_truth(tmp_path / "short.csv", rows[:N - 1])
    out = tmp_path / "out"
    p = run("track", data / "p", "--panorama", "--truth", longer, "-o", out)
    assert_usage(p, f"--truth {longer}: line {N + 2}, column frame: frame {N} matches no frame of the input")
    p = run("track", data / "v.avi", "--panorama", "--truth", shorter, "-o", out)
    assert_usage(p, f"--truth {shorter}: line {N}: the file ends after frame {N - 2}, the input has {N} frames")
    assert not out.exists()
    # the first --limit frames need their rows only
    p = run("track", data / "p", "--panorama", "--truth", shorter, "--limit", N - 1, "-o", out, "--no-video", "-q")
    assert p.returncode == 0, p.stderr
    assert len(list(csv.DictReader(open(out / "track.csv")))) == N - 1


# ------------------------------------------------------------------ inputs without frames

@pytest.mark.parametrize("args", [
    ["signature", "{zero}", "-o", "{out}/s.csv"],
    ["track", "{zero}", "--panorama", "-o", "{out}/t"],
    ["panorama", "{zero}", "--annulus", "180,40,5,30", "-o", "{out}/p.mp4"],
    ["map", "build", "{zero}", "--panorama", "-o", "{out}/m.yml"],
    ["map", "locate", "{zero}", "--panorama", "--map", "{map}", "-o", "{out}/l.csv"],
])
def test_an_input_without_frames_is_an_error_before_the_work(data, tmp_path, args):
    out = tmp_path / "out"
    out.mkdir()
    argv = [a.format(zero=data / "zero.avi", out=out, map=data / "map.yml") for a in args]
    assert_usage(run(*argv), "zero.avi: no frames")
    assert os.listdir(out) == []


def test_track_of_several_inputs_with_one_without_frames_writes_nothing(data, tmp_path):
    p = run("track", data / "p", data / "zero.avi", "--panorama", "-o", tmp_path / "fleet", "-j", 1)
    assert_usage(p, "zero.avi: no frames")
    assert not (tmp_path / "fleet").exists()


def test_a_bag_whose_start_and_end_select_no_message_is_an_error(tmp_path):
    tb = pytest.importorskip("test_bags")
    frames = tb.grey_frames(4)
    bag = tb.write_bag(tmp_path / "b", "mcap", {"/cam": (tb.IMAGE, [lambda s, i, a=a: tb.image_msg(s, i, a, "mono8")
                                                                    for a in frames])})
    p = run("signature", bag, "--start", "0.15", "--end", "0.18", "-o", tmp_path / "s.csv")
    assert_usage(p, "no frames", "/cam")
    assert not (tmp_path / "s.csv").exists()


def test_the_track_job_refuses_a_source_without_frames(data, tmp_path):
    from dpsym.frames import InputError, open_frames
    from dpsym.track import run_track
    det = dpsym.MotionDetector()
    with pytest.raises(InputError, match="zero.avi: no frames"):
        run_track(open_frames(str(data / "zero.avi"), grey=True), det, lambda f: None,
                  csv_path=str(tmp_path / "t.csv"))


# ------------------------------------------------------------------ class 8: integers too large for a double

def _params_classes():
    from dpsym._params import Params, field_table
    seen = {}
    for name in dir(dpsym):
        cls = getattr(dpsym, name)
        if isinstance(cls, type) and issubclass(cls, Params) and getattr(cls, "_type", None):
            seen[cls.__name__] = cls
    out = []
    for cls in seen.values():
        for f in field_table(cls._type):
            if f["kind"] in ("float", "int", "point", "matrix", "vector"):
                out.append((cls, f))
    return out


FIELDS = _params_classes()


def _big_value(kind, big):
    if kind in ("float", "int"):
        return big
    if kind == "point":
        return (big, 1.0)
    if kind == "matrix":
        return [[big, 0, 0], [0, 1, 0], [0, 0, 1]]
    return [big, 0, 0, 0]


@pytest.mark.parametrize("big", [2**1100, -2**1100, 10**5000], ids=["2**1100", "-2**1100", "10**5000"])
@pytest.mark.parametrize("cls, field", FIELDS, ids=[f"{c.__name__}.{f['name']}" for c, f in FIELDS])
def test_an_integer_too_large_is_a_value_error_naming_the_field_and_its_range(cls, field, big):
    p = cls.__new__(cls)  # the defaults (some constructors need arguments)
    with pytest.raises(ValueError) as e:
        setattr(p, field["name"], _big_value(field["kind"], big))
    msg = str(e.value)
    assert msg.startswith(f"{field['name']} must "), msg
    assert "range of a double" in msg or "32 bits" in msg, msg
    if field["accepts"]:
        assert field["accepts"] in msg, msg
    assert len(msg) < 300, msg  # the integer is described, not printed


def test_the_issues_example_and_the_constructors():
    assert any(c is dpsym.SymmetryParams and f["name"] == "threshold" for c, f in FIELDS)
    with pytest.raises(ValueError, match=r"threshold must be a number >= 0, within the range of a double"):
        dpsym.SymmetryParams(threshold=2**1100)
    with pytest.raises(ValueError, match=r"^a must be a finite number > 0, within the range of a double"):
        dpsym.HyperbolicMirror(2**1100, 40, 600, (320, 240))
    with pytest.raises(ValueError, match=r"^inner_radius must .*within the range of a double"):
        dpsym.PolarUnwrap((320, 240), 2**1100, 200)
    with pytest.raises(ValueError, match=r"^weights must .*within the range of a double"):
        dpsym.SymmetryParams(weights=(2**1100, 1, 1))
