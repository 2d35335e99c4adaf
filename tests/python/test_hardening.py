"""Issue 14's "Found" list, Python and command-line side: every example ends in
a clear error naming what is wrong (or the right answer), kept as a
regression test. The C++ side is tests/cpp/test_hardening.cpp."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import dpsym
from dpsym.data import sample_path

import reference as ref
import reference_signature as refsig

TAGGED = '%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: "SymmetryParams"\nsymmetry:\n'

# every loader of a parameter or model file
LOADERS = [dpsym.SymmetryParams.load, dpsym.PipelineParams.load, dpsym.MotionParams.load,
           dpsym.MotionDetector.load, dpsym.OmniFrontEnd.load, dpsym.UnifiedModel.load,
           dpsym.HyperbolicMirror.load, dpsym.TrackerParams.load]


def cli(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def deep_files(tmp_path, n=50000):
    """The crash of the issue: 50,000 levels of sequences, a 100 KB file, in each format."""
    files = {
        "deep.yml": "%YAML:1.0\n---\nfoo: " + "[" * n + "]" * n + "\n",
        "deep.json": '{"foo": ' + "[" * n + "]" * n + "}\n",
        "deep.xml": '<?xml version="1.0"?>\n<opencv_storage>' + "<a>" * n + "</a>" * n + "</opencv_storage>\n",
    }
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    return [tmp_path / name for name in files]


@pytest.mark.parametrize("load", LOADERS, ids=lambda f: f.__qualname__)
def test_deep_nesting_is_refused_by_every_loader(tmp_path, load):
    for path in deep_files(tmp_path):
        with pytest.raises(RuntimeError, match=r"nests 50001 levels of maps or sequences, at most 64"):
            load(path)


def test_deep_nesting_is_refused_by_the_cli(tmp_path):
    for path in deep_files(tmp_path):
        p = cli("symmetry", sample_path(), "-o", tmp_path / "S.png", "--params", path)
        assert p.returncode == 2, p.stderr
        assert "at most 64" in p.stderr and "Traceback" not in p.stderr
        assert not (tmp_path / "S.png").exists()


CPP_TOOLS = [os.environ.get("DPSYM_SYMMETRY_TOOL"), os.environ.get("DPSYM_TRACK_TOOL")]


@pytest.mark.skipif(not all(CPP_TOOLS) and not os.environ.get("CI"),
                    reason="set DPSYM_SYMMETRY_TOOL and DPSYM_TRACK_TOOL (make test does)")
def test_deep_nesting_is_refused_by_the_cpp_programs(tmp_path):
    assert all(CPP_TOOLS), "the C++ programs must be given in CI"
    for path in deep_files(tmp_path):
        for args in ([CPP_TOOLS[0], "--params", path, sample_path(), tmp_path / "S.png"],
                     [CPP_TOOLS[1], sample_path(), "--params", path, "-o", tmp_path / "t.csv"]):
            p = subprocess.run(list(map(str, args)), capture_output=True, text=True, timeout=120)
            assert p.returncode in (1, 2) and "at most 64" in p.stderr, (args, p.returncode, p.stderr)


@pytest.mark.parametrize("body, words", [
    ("threshold: abc", ["symmetry.threshold must be a number", "'abc'"]),
    ("threshold: [1,2]", ["symmetry.threshold must be a number", "sequence"]),
    ('threshold: "12"', ["symmetry.threshold must be a number", "'12'"]),
    ("max_radius: 40.6", ["symmetry.max_radius must be an integer"]),
    ("treshold: 5", ["symmetry.treshold is not a known key", "threshold"]),
])
def test_wrong_values_in_files_are_errors_naming_file_and_key(tmp_path, body, words):
    path = tmp_path / "p.yml"
    path.write_text(TAGGED + "   " + body + "\n")
    with pytest.raises(ValueError) as e:
        dpsym.SymmetryParams.load(path)
    for w in words + [str(path)]:
        assert w in str(e.value)


def test_values_of_other_structs_in_files(tmp_path):
    path = tmp_path / "p.yml"
    for node, body, words in [
        ("motion", "reference_frames: abc", "motion.reference_frames must be an integer"),
        ("frontend", "panorama:\n      flip: abc", "frontend.panorama.flip must be 0, 1, true or false"),
    ]:
        path.write_text(f"%YAML:1.0\n---\n{node}:\n   {body}\n")
        cls = dpsym.MotionParams if node == "motion" else dpsym.OmniFrontEnd
        with pytest.raises(ValueError, match=words):
            cls.load(path)
    path.write_text("%YAML:1.0\n---\nxi: abc\n")  # the cv::omnidir sample's layout, at the root
    with pytest.raises(ValueError, match="xi must be a number"):
        dpsym.UnifiedModel.load(path)


def test_integers_outside_32_bits_are_refused(tmp_path):
    path = tmp_path / "p.yml"
    path.write_text(TAGGED + "   band: 4294967298\n")  # was read as 2
    with pytest.raises(RuntimeError, match=r"line 6: key band: the integer 4294967298 is outside the 32-bit range"):
        dpsym.SymmetryParams.load(path)


def test_a_file_of_nothing_dpsym_is_an_error(tmp_path):
    path = tmp_path / "p.yml"
    path.write_text("%YAML:1.0\n---\nfoo: 1\n")
    for cls in (dpsym.SymmetryParams, dpsym.PipelineParams):
        with pytest.raises(ValueError, match=f"holds no dpsym {cls.__name__} parameters"):
            cls.load(path)


def test_declared_matrix_sizes_are_checked_before_allocation(tmp_path):
    path = tmp_path / "m.yml"  # 120 bytes declaring 4.9 G cells
    path.write_text(TAGGED + "   mask: custom\n   custom_mask: !!opencv-matrix\n      rows: 70000\n"
                    "      cols: 70000\n      dt: u\n      data: [ 1 ]\n")
    with pytest.raises(TypeError, match="custom_mask declares 70000x70000"):
        dpsym.SymmetryParams.load(path)
    path.write_text("%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n"
                    "   dt: d\n   data: [ 1. ]\n")
    with pytest.raises(TypeError, match="camera_matrix must be 3x3, got 100000x100000"):
        dpsym.UnifiedModel.load(path)


def test_parse_errors_name_the_file_and_line(tmp_path):
    path = tmp_path / "p.yml"
    path.write_text(TAGGED + "   threshold: [1,\n")
    with pytest.raises(RuntimeError, match=r"p\.yml: line 6: Missing , between the elements"):
        dpsym.SymmetryParams.load(path)
    with pytest.raises(RuntimeError, match="is a directory"):
        dpsym.SymmetryParams.load(tmp_path)
    (tmp_path / "empty.yml").write_text("")
    with pytest.raises(RuntimeError, match="empty.yml: the file is empty"):
        dpsym.SymmetryParams.load(tmp_path / "empty.yml")


def test_a_key_starting_with_a_colon_is_a_parse_error(tmp_path):
    # found by fuzz_params: std::length_error ('basic_string::_M_create') out of OpenCV's YAML parser
    path = tmp_path / "colon.yml"
    path.write_text("%YAML:1.0\n---\nfrontend:\n   image_width: 320\n   :image_height: 240\n")
    for load in (dpsym.OmniFrontEnd.load, dpsym.SymmetryParams.load):
        with pytest.raises(RuntimeError, match="colon.yml: OpenCV's parser failed"):
            load(path)


def test_a_line_left_of_the_first_key_is_refused(tmp_path):
    # found by fuzz_params: OpenCV's YAML parser looped forever on this file
    path = tmp_path / "dedent.yml"
    path.write_text("%YAML:1.0\n   a: 3\n. --\n    '0.")
    with pytest.raises(RuntimeError, match="line 3 is indented less than the first key"):
        dpsym.HyperbolicMirror.load(path)
    path.write_text("%YAML:1.0\n---m:0\n-x--\n2")  # and text after a document marker
    with pytest.raises(RuntimeError, match="line 2 .* after a '---'"):
        dpsym.SymmetryParams.load(path)


def test_non_utf8_bytes_never_raise_unicode_errors(tmp_path):
    name = os.fsencode(tmp_path) + b"/bad\xff.yml"
    with open(name, "wb") as f:
        f.write(TAGGED.encode() + b'   threshold: "\xfe"\n   w1: abc\n')
    with pytest.raises(ValueError) as e:
        dpsym.SymmetryParams.load(name)
    msg = str(e.value)
    msg.encode("utf-8")  # valid text
    assert "bad\\xff.yml" in msg and "'\\xfe'" in msg
    with pytest.raises(RuntimeError, match="cannot open"):  # a str path with an undecodable byte
        dpsym.SymmetryParams.load(os.fsdecode(os.fsencode(tmp_path) + b"/missing\xff.yml"))
    with pytest.raises(ValueError, match="mask must be one of"):  # a name that is not valid UTF-8
        dpsym.SymmetryParams(mask="\udcff")


def test_nul_bytes_in_paths_and_names_are_refused(tmp_path):
    p = dpsym.SymmetryParams()
    target = tmp_path / "a.yml"
    with pytest.raises(ValueError, match="NUL"):
        p.save(str(target) + "\0.txt")
    assert not target.exists()  # not cut at the NUL
    p.save(target)
    with pytest.raises(ValueError, match="NUL"):
        dpsym.SymmetryParams.load(str(target) + "\0x")
    with pytest.raises(ValueError, match="NUL"):
        dpsym.SymmetryParams(mask="band\0")


def test_save_validates_and_reports_write_errors(tmp_path):
    p = dpsym.SymmetryParams()
    with pytest.raises(RuntimeError, match="cannot write /dev/full: No space left"):
        p.save("/dev/full")
    p.threshold = -1.0  # setters type-check; validate() checks values
    with pytest.raises(ValueError, match="threshold"):
        p.save(tmp_path / "bad.yml")
    assert not (tmp_path / "bad.yml").exists()
    with pytest.raises(RuntimeError, match="/dev/full"):
        dpsym.PipelineParams().save("/dev/full", motion=dpsym.MotionParams())


def test_cli_write_params_into_a_missing_folder_or_a_full_disk_fails(tmp_path):
    p = cli("symmetry", sample_path(), "-o", tmp_path / "S.png", "--write-params", tmp_path / "no" / "p.yml")
    assert p.returncode == 2 and "does not exist" in p.stderr, p.stderr
    p = cli("symmetry", sample_path(), "-o", tmp_path / "S.png", "--write-params", "/dev/full")
    assert p.returncode != 0 and "No space left" in p.stderr, p.stderr


# ------------------------------------------------------------------ arguments

def test_errors_name_the_callers_argument():
    with pytest.raises(TypeError, match=r"weights must be three numbers \(w1, w2, w3\), got 5"):
        dpsym.SymmetryParams(weights=5)
    with pytest.raises(TypeError, match="weights must be three numbers"):
        dpsym.SymmetryParams(weights="abc")
    with pytest.raises(TypeError, match="radius must be an integer, got 2.5"):
        dpsym.smooth_error([1.0, 2.0, 3.0], radius=2.5)
    with pytest.raises(ValueError, match=r"radius must be in \[0, 1\]"):
        dpsym.smooth_error([1.0, 2.0, 3.0], radius=2)
    with pytest.raises(TypeError, match="K must be a 3x3 matrix, got 'abc'"):
        dpsym.UnifiedModel("abc")
    with pytest.raises(TypeError, match="D must be 4 numbers"):
        dpsym.UnifiedModel(np.eye(3), D=["a", "b", "c", "d"])


def test_centres_are_numbers():
    for bad in ("34", ("3", "4"), (3, "4")):
        with pytest.raises(TypeError, match="centre"):
            dpsym.HyperbolicMirror(centre=bad)
    with pytest.raises(TypeError):
        dpsym.HyperbolicMirror(a="3")


def test_a_hyperbolic_mirror_without_a_finite_model_is_refused():
    with pytest.raises(ValueError, match="no finite unified model"):
        dpsym.HyperbolicMirror(a=1e200, b=1e200)
    h = dpsym.HyperbolicMirror(a=1e100, b=1e100)  # large but finite
    assert all(math.isfinite(v) for v in h.to_unified().K.ravel())


def test_column_bearing_refuses_columns_past_the_panorama():
    with pytest.raises(ValueError, match=r"column must be in \[-0.5, 3.5\] .*, got 5"):
        dpsym.column_bearing(5, 4)
    assert dpsym.column_bearing(3.5, 4) == 180.0
    with pytest.raises(ValueError, match="column"):
        dpsym.column_bearing([0, 1, 4], 4)


def test_costs_that_would_overflow_are_refused():
    img = (np.arange(9, dtype=np.uint8) * 20).reshape(1, 9)
    with pytest.raises(ValueError, match="scale the weights and the threshold down together"):
        dpsym.symmetry(img, weights=(1e306, 1e306, 1e306), threshold=math.inf)
    w = math.ldexp(1.0, 996)  # a power of two scales every cost exactly
    big = dpsym.symmetry(img, weights=(w, w, w), threshold=math.ldexp(310.0, 996)).S
    assert big.tolist() == ref.dps_image(img, 310)[0].tolist()


def test_row_maxima_with_a_radius_beyond_the_width_is_the_whole_row():
    rng = np.random.default_rng(3)
    S = rng.integers(0, 6, size=(7, 40)).astype(np.uint16)
    for border in ("clip", "wrap"):
        expected = refsig.row_maxima(S, 40, border)
        assert np.array_equal(dpsym.row_maxima(S, radius=2**31 - 1, border=border), expected)
        assert np.array_equal(dpsym.row_maxima(S, radius=41, border=border), expected)


# ------------------------------------------------------------------ streams

def test_a_detector_refuses_frames_of_another_size_or_type():
    rng = np.random.default_rng(0)
    a = rng.integers(0, 255, (8, 64), dtype=np.uint8)
    d = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=1))
    assert d.apply(a).is_reference
    for other, words in [(np.zeros((16, 64), np.uint8), "frame is 64x16 CV_8UC1"),
                         (a.astype(np.uint16) * 257, "CV_16UC1"),
                         (np.dstack([a, a, a]), "CV_8UC3")]:
        with pytest.raises(TypeError, match=words) as e:
            d.apply(other)
        assert "64x8 CV_8UC1" in str(e.value) and "reset_reference()" in str(e.value)
    assert not d.apply(a).is_reference  # the refused frames changed nothing
    d.reset_reference()  # a new stream
    assert d.apply(np.zeros((16, 64), np.uint8)).is_reference
    with pytest.raises(TypeError, match="frame is 64x8"):
        d.add_reference(a)


def test_a_pipeline_takes_each_frame_on_its_own():
    pipe = dpsym.SignaturePipeline()
    assert pipe.compute(np.zeros((8, 64), np.uint8)).signature.shape == (64,)
    assert pipe.compute(np.zeros((16, 32), np.uint16)).signature.shape == (32,)
