"""The Python binding of DPS: argument handling, errors, memory, threads,
parameter files shared with C++."""

import os
import subprocess
import sys

import numpy as np
import pytest

import dpsym
from probes import run_in_threads, ticks_during

WORKED_ROW = np.array([[5, 3, 1, 4, 9, 4, 1, 3, 5, 7, 0, 0, 2]], np.uint8)
WORKED = dict(threshold=5, weights=(1, 1, 1), mask="band", band=2, sector=0.5,
              custom_mask=None, max_radius=64, border="clip", orientation="vertical")
# spec/DPS.md section 1, worked example
SPEC_PL = [0, 1, 2, 1, 4, 5, 4, 4, 2, 3, 0, 1, 0]
SPEC_PR = [0, 0, 1, 3, 4, 3, 4, 2, 3, 2, 2, 0, 0]
SPEC_COST = [0, 2, 2, 5, 0, 5, 8, 8, 6, 6, 2, 0, 0]


def random_image(seed, shape=(9, 31), dtype=np.uint8):
    rng = np.random.default_rng(seed)
    return rng.integers(0, 40, size=shape).astype(dtype)


def test_worked_example():
    r = dpsym.symmetry(WORKED_ROW, **WORKED)
    assert r.PL.tolist() == [SPEC_PL]
    assert r.PR.tolist() == [SPEC_PR]
    assert r.cost.tolist() == [SPEC_COST]
    assert r.S.tolist() == [[a + b for a, b in zip(SPEC_PL, SPEC_PR)]]
    assert (r.S.dtype, r.PL.dtype, r.PR.dtype, r.cost.dtype) == (np.uint16,) * 3 + (np.float32,)


def test_result_unpacks_and_params_object_equals_keywords():
    p = dpsym.SymmetryParams(**WORKED)
    S, PL, PR, cost = dpsym.symmetry(WORKED_ROW, p)
    assert PL.tolist() == [SPEC_PL] and cost.tolist() == [SPEC_COST]
    with pytest.raises(TypeError, match="not both"):
        dpsym.symmetry(WORKED_ROW, p, threshold=3)
    with pytest.raises(TypeError, match="SymmetryParams"):
        dpsym.symmetry(WORKED_ROW, {"threshold": 3})


def test_defaults_are_documented_values():
    p = dpsym.SymmetryParams()
    assert (p.threshold, p.weights, p.mask, p.band, p.sector, p.custom_mask, p.max_radius,
            p.border, p.orientation) == (100.0, (1.0, 1.0, 1.0), "band", 2, 0.5, None, 64,
                                         "clip", "vertical")
    img = random_image(1)
    assert np.array_equal(dpsym.symmetry(img).S, dpsym.symmetry(img, p).S)


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
def test_non_contiguous_and_read_only_inputs(dtype):
    img = random_image(2, (12, 40, 3), dtype)
    expected = dpsym.symmetry(np.ascontiguousarray(img[::2, ::3]), threshold=30, max_radius=6)
    view = img[::2, ::3]
    assert not view.flags.c_contiguous
    got = dpsym.symmetry(view, threshold=30, max_radius=6)
    assert np.array_equal(got.S, expected.S) and np.array_equal(got.cost, expected.cost)
    ro = np.ascontiguousarray(view)
    ro.setflags(write=False)
    got = dpsym.symmetry(ro, threshold=30, max_radius=6)
    assert np.array_equal(got.S, expected.S)
    fortran = np.asfortranarray(img[..., 0])
    assert np.array_equal(dpsym.symmetry(fortran, threshold=30).S,
                          dpsym.symmetry(np.ascontiguousarray(img[..., 0]), threshold=30).S)


def test_single_channel_third_axis_and_byte_order():
    img = random_image(3, (5, 17), np.uint16)
    base = dpsym.symmetry(img, threshold=20).S
    assert np.array_equal(dpsym.symmetry(img[..., None], threshold=20).S, base)
    assert np.array_equal(dpsym.symmetry(img.astype(">u2"), threshold=20).S, base)


def test_input_is_not_modified():
    img = random_image(4)
    before = img.copy()
    dpsym.symmetry(img, threshold=10)
    assert np.array_equal(img, before)


@pytest.mark.parametrize("image, match", [
    (np.zeros((4, 4), np.float64), "CV_64F"),
    (np.zeros((4, 4), np.int8), "CV_8S"),
    (np.zeros((4, 4), np.int64), "int64"),
    (np.zeros((4, 4), bool), "bool"),
    (np.zeros((4, 4, 2), np.uint8), "2 channels"),
    (np.zeros((4, 4, 4), np.uint8), "4 channels"),
    (np.zeros((4,), np.uint8), "shape"),
    (np.zeros((2, 2, 2, 2), np.uint8), "shape"),
])
def test_wrong_dtype_or_shape_is_type_error(image, match):
    with pytest.raises(TypeError, match=match):
        dpsym.symmetry(image)


@pytest.mark.parametrize("kwargs, match", [
    (dict(threshold=-1), "threshold"),
    (dict(threshold=float("nan")), "threshold"),
    (dict(weights=(1, -1, 1)), "w2"),
    (dict(weights=(1, 1, float("inf"))), "w3"),
    (dict(weights=(float("nan"), 1, 1)), "w1"),
    (dict(band=-1), "band"),
    (dict(mask="sector", sector=-0.5), "sector"),
    (dict(mask="sector", sector=float("nan")), "sector"),
    (dict(max_radius=-1), "max_radius"),
    (dict(max_radius=40000), "max_radius"),
    (dict(mask="diamond"), "mask must be one of 'none', 'band', 'sector', 'custom'"),
    (dict(border="mirror"), "border"),
    (dict(orientation="diagonal"), "orientation"),
    (dict(mask="custom"), "custom_mask"),
])
def test_bad_values_are_value_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        dpsym.symmetry(random_image(5), **kwargs)


def test_bad_custom_mask():
    with pytest.raises(TypeError, match=r"custom_mask is 3x3: expected .* 5x5"):
        dpsym.symmetry(random_image(6), mask="custom", custom_mask=np.ones((3, 3), np.uint8),
                       max_radius=4)
    with pytest.raises(TypeError, match="custom_mask"):
        dpsym.SymmetryParams(mask="custom", custom_mask=np.ones((5, 5), np.float32), max_radius=4)
    with pytest.raises(TypeError, match="custom_mask"):
        dpsym.SymmetryParams(mask="custom", custom_mask=np.ones((5, 5, 2), np.uint8), max_radius=4)


def test_non_finite_float_pixels():
    img = random_image(7, dtype=np.float32)
    img[3, 4] = np.nan
    with pytest.raises(ValueError, match=r"image has a NaN or infinite pixel at \(x=4, y=3\)"):
        dpsym.symmetry(img)
    img[3, 4] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite"):
        dpsym.symmetry(img)
    colour = random_image(7, (6, 9, 3), np.float32)
    colour[2, 5, 1] = -np.inf
    with pytest.raises(ValueError, match=r"\(x=5, y=2\)"):
        dpsym.symmetry(colour)


def test_empty_image():
    with pytest.raises(ValueError, match="empty"):
        dpsym.symmetry(np.zeros((0, 5), np.uint8))
    with pytest.raises(ValueError, match="empty"):
        dpsym.symmetry(np.zeros((5, 0), np.uint8))


def test_integer_fields_reject_non_integers():
    with pytest.raises(TypeError, match="band"):
        dpsym.SymmetryParams(band=2.5)
    with pytest.raises(TypeError, match="max_radius"):
        dpsym.SymmetryParams(max_radius="8")
    assert dpsym.SymmetryParams(band=np.int64(3), max_radius=8.0).band == 3
    with pytest.raises(TypeError, match="weights"):
        dpsym.SymmetryParams(weights=(1, 2))


def test_concurrent_calls_give_identical_results():
    imgs = [random_image(100 + i, (40, 90)) for i in range(4)]
    expected = [dpsym.symmetry(im, threshold=60, mask="none", max_radius=12).S for im in imgs]
    results = run_in_threads(
        lambda k: dpsym.symmetry(imgs[k % 4], threshold=60, mask="none", max_radius=12).S, 16)
    for k, r in enumerate(results):
        assert np.array_equal(r, expected[k % 4])


def test_gil_is_released_during_the_call(monkeypatch):
    # While one thread runs a long DPS call, another keeps running Python code.
    # The reference kernel keeps the call long enough to tell (the SIMD ones
    # take a few ms).
    monkeypatch.setenv("DPSYM_KERNEL", "scalar")
    img = random_image(9, (300, 400))
    ticks, seconds, _ = ticks_during(
        lambda: dpsym.symmetry(img, threshold=400, mask="none", max_radius=20))
    assert seconds > 0.03, f"the call took only {seconds * 1e3:.1f} ms: too short to tell"
    assert ticks > 5, f"{ticks} ticks in {seconds * 1e3:.0f} ms"


@pytest.mark.parametrize("order", ["cv2-first", "dpsym-first"])
def test_cv2_import_order(order):
    first, second = ("cv2", "dpsym") if order == "cv2-first" else ("dpsym", "cv2")
    code = f"""
import {first}, {second}
import numpy as np
img = cv2.medianBlur(np.arange(64 * 64, dtype=np.uint8).reshape(64, 64), 3)
img = cv2.equalizeHist(img)
r = dpsym.symmetry(img, threshold=20, max_radius=8)
print(r.S.shape, int(r.S.max()))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().startswith("(64, 64)")


# --- parameter files shared with C++ ---------------------------------------

def full_params():
    m = (np.add.outer(np.arange(6), np.arange(6)) % 3 != 0).astype(np.uint8)
    return dpsym.SymmetryParams(threshold=12.5, weights=(0.5, 2.0, 1.25), mask="custom", band=3,
                                sector=0.375, custom_mask=m, max_radius=5, border="wrap",
                                orientation="horizontal")


@pytest.mark.parametrize("ext", ["yml", "xml", "json"])
def test_params_round_trip(tmp_path, ext):
    p = full_params()
    path = tmp_path / f"p.{ext}"
    p.save(path)
    q = dpsym.SymmetryParams.load(str(path))
    assert q == p
    assert np.array_equal(q.custom_mask, p.custom_mask)


def test_params_file_is_plain_opencv_filestorage(tmp_path):
    import cv2
    p = full_params()
    path = str(tmp_path / "p.yml")
    p.save(path)
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    node = fs.getNode("symmetry")
    assert node.getNode("threshold").real() == 12.5
    assert node.getNode("mask").string() == "custom"
    assert node.getNode("border").string() == "wrap"
    assert np.array_equal(node.getNode("custom_mask").mat(), p.custom_mask)
    fs.release()


def test_params_load_errors(tmp_path):
    with pytest.raises(RuntimeError, match="cannot open"):
        dpsym.SymmetryParams.load(str(tmp_path / "missing.yml"))
    bad = tmp_path / "bad.yml"
    bad.write_text("%YAML:1.0\n---\nsymmetry:\n   mask: diamond\n")
    with pytest.raises(ValueError, match="mask must be one of"):
        dpsym.SymmetryParams.load(str(bad))
    partial = tmp_path / "partial.yml"
    partial.write_text("%YAML:1.0\n---\nsymmetry:\n   threshold: 7.\n")
    p = dpsym.SymmetryParams.load(str(partial))
    assert p.threshold == 7.0 and p == dpsym.SymmetryParams(threshold=7.0)


def test_params_pickle():
    import pickle
    p = full_params()
    assert pickle.loads(pickle.dumps(p)) == p


# The C++ program dpsym-symmetry reads a parameter file with
# SymmetryParams::read and writes it back with ::write.
TOOL = os.environ.get("DPSYM_SYMMETRY_TOOL")
needs_tool = pytest.mark.skipif(
    not TOOL and not os.environ.get("CI"),
    reason="set DPSYM_SYMMETRY_TOOL to the built dpsym-symmetry (make test does)")


@needs_tool
def test_python_file_read_by_cpp_and_back(tmp_path):
    assert TOOL, "DPSYM_SYMMETRY_TOOL must be set in CI"
    p = full_params()
    p.save(tmp_path / "py.yml")
    subprocess.run([TOOL, "--params", str(tmp_path / "py.yml"), "--write-params",
                    str(tmp_path / "cpp.yml")], check=True)
    assert dpsym.SymmetryParams.load(str(tmp_path / "cpp.yml")) == p


@needs_tool
def test_cpp_defaults_equal_python_defaults(tmp_path):
    assert TOOL, "DPSYM_SYMMETRY_TOOL must be set in CI"
    subprocess.run([TOOL, "--write-params", str(tmp_path / "cpp.yml")], check=True)
    assert dpsym.SymmetryParams.load(str(tmp_path / "cpp.yml")) == dpsym.SymmetryParams()


@needs_tool
def test_cpp_program_and_python_compute_the_same_image(tmp_path):
    import cv2
    assert TOOL, "DPSYM_SYMMETRY_TOOL must be set in CI"
    img = random_image(11, (30, 50))
    cv2.imwrite(str(tmp_path / "in.png"), img)
    p = dpsym.SymmetryParams(threshold=25, mask="sector", sector=0.25, max_radius=9, border="wrap")
    p.save(tmp_path / "p.yml")
    subprocess.run([TOOL, "--params", str(tmp_path / "p.yml"), str(tmp_path / "in.png"),
                    str(tmp_path / "S.png")], check=True, capture_output=True)
    S = cv2.imread(str(tmp_path / "S.png"), cv2.IMREAD_UNCHANGED)
    assert S.dtype == np.uint16
    assert np.array_equal(S, dpsym.symmetry(img, p).S)


def test_installed_distribution_carries_only_the_python_package():
    from importlib import metadata
    files = [str(f) for f in metadata.files("dpsym")]
    assert any(f.startswith("dpsym/_symmetry") for f in files)
    assert "dpsym/data/catadioptric_sample.jpg" in files
    script = "../../../bin/dpsym"  # the console script, the one file outside the package
    assert script in files
    leaked = [f for f in files if f != script and (
              f.endswith((".hpp", ".h", ".pc", ".cmake"))
              or f.startswith(("include/", "bin/", "share/", "../"))
              or "dpsym-symmetry" in f or "dpsym-track" in f or "test_" in f)]
    assert not leaked, leaked
