"""dpsym.signature, signature_error, smooth_error, motion_roi, column_bearing
and ReferenceSignature (spec sections 4 and 5) against the pure-Python
references (tests/python/reference_signature.py) and hand-checked vectors."""

import math
import pickle
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dpsym
import reference_signature as ref


# --------------------------------------------------------------- signature

@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
def test_signature_hand_checked(dtype):
    H = np.array([[1, 2, 0], [3, 4, 0], [0, 10, 7]], dtype)
    s = dpsym.signature(H)
    assert s.dtype == np.float64 and s.shape == (3,)
    assert s.tolist() == [4, 16, 7]
    assert ref.signature(H) == [4, 16, 7]


def test_signature_is_exact_for_large_sums():
    H = np.full((2000, 3), 65535, np.uint16)
    assert dpsym.signature(H).tolist() == [131070000.0] * 3


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 25), st.integers(1, 40), st.sampled_from([np.uint8, np.uint16, np.float32]),
       st.integers(0, 2**31 - 1))
def test_signature_matches_reference(h, w, dtype, seed):
    rng = np.random.default_rng(seed)
    if dtype == np.float32:
        H = (rng.integers(-400, 400, (h, w)) / 4).astype(np.float32)
    else:
        H = rng.integers(0, np.iinfo(dtype).max, (h, w), endpoint=True).astype(dtype)
    assert dpsym.signature(H).tolist() == ref.signature(H)


def test_signature_bad_input():
    with pytest.raises(TypeError, match="channel"):
        dpsym.signature(np.zeros((3, 4, 3), np.uint8))
    with pytest.raises(ValueError, match="empty"):
        dpsym.signature(np.zeros((0, 4), np.uint8))
    nan = np.zeros((2, 3), np.float32)
    nan[1, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        dpsym.signature(nan)


# --------------------------------------------------------------- error

def test_error_hand_checked_and_inputs():
    assert dpsym.signature_error([1, 2, 3], [3, 2, 0]).tolist() == [4, 0, 9]
    assert dpsym.signature_error(np.array([[0.5]]), np.array([-0.25], np.float32)).tolist() == [0.5625]
    assert ref.error([1, 2, 3], [3, 2, 0]) == [4, 0, 9]


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)), min_size=1, max_size=60))
def test_error_matches_reference(pairs):
    r = [a for a, _ in pairs]
    s = [b for _, b in pairs]
    assert dpsym.signature_error(r, s).tolist() == ref.error(r, s)


def test_error_bad_input():
    with pytest.raises(TypeError, match="length mismatch"):
        dpsym.signature_error([1, 2, 3], [1, 2])
    with pytest.raises(ValueError, match="reference is empty"):
        dpsym.signature_error([], [])
    with pytest.raises(ValueError, match="NaN"):
        dpsym.signature_error([1, np.nan], [1, 2])
    with pytest.raises(ValueError, match="signature"):
        dpsym.signature_error([1, 2], [np.inf, 2])
    with pytest.raises(TypeError, match="1-D"):
        dpsym.signature_error(np.zeros((2, 3)), np.zeros(3))
    with pytest.raises(TypeError, match="real numbers"):
        dpsym.signature_error(["a", "b"], [1, 2])
    with pytest.raises(TypeError, match="real numbers"):
        dpsym.signature_error(np.array([1j, 2]), [1, 2])


def test_error_overflow_is_a_value_error():
    with pytest.raises(ValueError, match=r"error \(reference - signature\)\^2 overflows at column 0"):
        dpsym.signature_error([1e300], [-1e300])
    with pytest.raises(ValueError, match="overflows at column 1"):
        dpsym.signature_error([0, sys.float_info.max], [0, -sys.float_info.max])
    big = sys.float_info.max
    assert dpsym.signature_error([big, 2.0**511], [big, 0]).tolist() == [0, 2.0**1022]


# --------------------------------------------------------------- smoothing and ROI

def test_smoothing_hand_checked():
    assert dpsym.smooth_error([3, 0, 0, 6, 9], 1).tolist() == [4, 1, 2, 5, 6]
    assert dpsym.smooth_error([3, 0, 0, 6, 9], 0).tolist() == [3, 0, 0, 6, 9]
    assert dpsym.smooth_error([3, 0, 0, 6, 9], 2).tolist() == [3.6] * 5
    with pytest.raises(ValueError, match="radius"):
        dpsym.smooth_error([3, 0, 0, 6, 9], 3)
    with pytest.raises(ValueError, match="radius"):
        dpsym.smooth_error([3, 0, 0, 6, 9], -1)


def periodic_error(rng, k, repeats, frames=3):
    """An error vector of period 2k+1, repeated: squared differences of a
    signature and a mean of `frames` signatures (not dyadic)."""
    mean = rng.integers(0, 5000, (frames, 2 * k + 1)).sum(axis=0) / frames
    e = (mean - rng.integers(0, 5000, 2 * k + 1)) ** 2
    return np.tile(e, repeats)


def test_smoothing_ties_of_a_periodic_error_go_to_column_0():
    # every window of 2k+1 columns holds the same values: every mean is the
    # same, and the ROI centre is column 0 (ties: the smallest column)
    rng = np.random.default_rng(7)
    not_tied = not_zero = 0
    for _ in range(1000):
        k = int(rng.integers(1, 6))
        e = periodic_error(rng, k, int(rng.integers(1, 12)), frames=int(rng.integers(3, 8)))
        got = dpsym.smooth_error(e, k)
        want = ref.smooth(e.tolist(), k)
        assert want == [want[0]] * len(want)
        assert got.tolist() == want
        not_tied += len(set(got.tolist())) > 1
        not_zero += dpsym.motion_roi(e, 1, k).center != 0
        assert ref.roi(e.tolist(), 1, k)[0] == 0
        # rotated: still tied, still column 0
        assert dpsym.motion_roi(np.roll(e, int(rng.integers(0, len(e)))), 1, k).center == 0
    assert (not_tied, not_zero) == (0, 0)


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_smoothing_is_bit_identical_to_fsum(data):
    e = data.draw(st.lists(st.floats(-1e300, 1e300) | st.floats(-1, 1), min_size=1, max_size=50))
    k = data.draw(st.integers(0, (len(e) - 1) // 2))
    got = dpsym.smooth_error(e, k).tolist()
    assert got == ref.smooth(e, k)
    W = len(e)
    for x in (0, W // 2, W - 1):
        assert got[x] == math.fsum(e[(x + d) % W] for d in range(-k, k + 1)) / (2 * k + 1)


def test_smoothing_overflow_is_a_value_error():
    with pytest.raises(ValueError, match=r"window sum of error \(smoothing\) overflows at column 0"):
        dpsym.smooth_error([1e308, 1e308, 1e308, 0], 1)
    with pytest.raises(OverflowError):
        ref.smooth([1e308, 1e308, 1e308, 0], 1)
    with pytest.raises(ValueError, match="overflows"):
        dpsym.motion_roi([1e308, 1e308, 1e308, 0], 1, smoothing=1)
    # sums that cancel exactly are fine in any order
    assert dpsym.smooth_error([1e308, -1e308, 1e308, -1e308, 3], 2).tolist() == [0.6] * 5


def test_roi_hand_checked():
    roi = dpsym.motion_roi([0, 5, 2, 5], 3)
    assert roi == dpsym.MotionROI(center=1, width=3, start=0, bearing=-45.0, error=5.0, extent_start=1,
                                  extent_end=1)
    # the fields of before, by name and as the first five
    assert (roi.center, roi.width, roi.start, roi.bearing, roi.error) == roi[:5] == (1, 3, 0, -45.0, 5.0)
    roi = dpsym.motion_roi([7, 1, 0, 0, 0, 0, 0, 0, 0, 1], 4)
    assert (roi.center, roi.start, roi.bearing) == (0, 8, -162.0)
    assert roi.columns(10).tolist() == [8, 9, 0, 1]
    # smoothing moves the argmax from the isolated 7 to the cluster across the seam
    e = [6, 5, 0, 0, 7, 0, 0, 0, 0, 5]
    assert dpsym.motion_roi(e, 1).center == 4
    roi = dpsym.motion_roi(e, 3, smoothing=1)
    assert roi.center == 0 and roi.start == 9
    assert roi.error == pytest.approx(16 / 3)


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_roi_matches_reference(data):
    W = data.draw(st.integers(1, 60))
    e = data.draw(st.lists(st.integers(0, data.draw(st.integers(1, 6))), min_size=W, max_size=W))
    width = data.draw(st.integers(1, W))
    k = data.draw(st.integers(0, (W - 1) // 2))
    c, w, start, bearing, err = ref.roi(e, width, k)
    roi = dpsym.motion_roi(np.array(e, np.int64), width, k)
    assert (roi.center, roi.width, roi.start) == (c, w, start)
    assert (roi.extent_start, roi.extent_end) == ref.extent(ref.smooth(e, k) if k else [float(v) for v in e], c)
    assert roi.bearing == bearing
    assert roi.error == pytest.approx(err, rel=1e-12, abs=1e-12)


def test_roi_bad_input():
    for width in (0, 5):
        with pytest.raises(ValueError, match="roi_width"):
            dpsym.motion_roi([1, 2, 3, 4], width)
    with pytest.raises(ValueError, match="NaN"):
        dpsym.motion_roi([1, np.nan], 1)
    with pytest.raises(ValueError, match="empty"):
        dpsym.motion_roi([], 1)
    with pytest.raises(TypeError, match="roi_width"):
        dpsym.motion_roi([1, 2], "2")


def test_column_bearing():
    assert dpsym.column_bearing(0, 360) == -179.5
    assert dpsym.column_bearing(359, 360) == 179.5
    assert dpsym.column_bearing(179.5, 360) == 0.0
    u = np.arange(0, 720, 8).reshape(2, -1)
    out = dpsym.column_bearing(u, 720)
    assert out.shape == u.shape and out.dtype == np.float64
    assert out.ravel().tolist() == [ref.bearing(float(x), 720) for x in u.ravel()]
    assert dpsym.column_bearing([], 8).shape == (0,)
    with pytest.raises(ValueError, match="width"):
        dpsym.column_bearing(3, 0)
    with pytest.raises(ValueError, match="width"):
        dpsym.column_bearing([], 0)
    with pytest.raises(ValueError, match="column"):
        dpsym.column_bearing([1, np.nan], 8)


# --------------------------------------------------------------- reference

@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7), st.integers(1, 40), st.integers(0, 2**31 - 1))
def test_reference_signature_mean_matches_reference(n, W, seed):
    rng = np.random.default_rng(seed)
    sigs = [rng.integers(0, 5000, W).astype(np.float64) for _ in range(n)]
    r = dpsym.ReferenceSignature()
    assert r.mean is None and r.count == 0 and r.width == 0 and len(r) == 0
    for i, s in enumerate(sigs):
        r.add(s)
        assert r.count == i + 1
        assert r.mean.tolist() == ref.mean(sigs[:i + 1])
    assert r.width == W
    r.reset()
    assert r.mean is None and r.count == 0


def test_reference_signature_blend_and_errors():
    r = dpsym.ReferenceSignature()
    with pytest.raises(RuntimeError, match="reference is empty"):
        r.blend([1, 2], 0.5)
    r.add([10, 0, 4])
    r.add([0, 0, 4])
    m = r.mean
    m[0] = 99  # a copy
    assert r.mean.tolist() == [5, 0, 4]
    r.blend([9, 8, 4], 0.25)
    np.testing.assert_allclose(r.mean, [0.75 * 5 + 0.25 * 9, 2, 4], rtol=1e-12)
    with pytest.raises(TypeError, match="length mismatch"):
        r.add([1, 2])
    for rate in (0, 1.5, float("nan")):
        with pytest.raises(ValueError, match="update_rate"):
            r.blend([1, 2, 3], rate)
    with pytest.raises(ValueError, match="NaN"):
        r.add([1, np.nan, 3])
    assert r.count == 2
    assert "count=2" in repr(r)


def test_reference_signature_overflow_is_a_value_error():
    r = dpsym.ReferenceSignature()
    r.add([1e308, 1])
    with pytest.raises(ValueError, match="sum of the reference signatures .*overflows at column 0"):
        r.add([1e308, 1])
    assert r.count == 1 and r.mean.tolist() == [1e308, 1]  # unchanged
    r.add([-1e308, 3])
    assert r.mean.tolist() == [0, 2]
    with pytest.raises(ValueError, match="blended reference .*overflows at column 0"):
        r.blend([sys.float_info.max, 0], 1.0)  # the mean fits, not mean * count
    assert r.count == 2 and r.mean.tolist() == [0, 2]


def _in_threads(target, n):
    """target(0) .. target(n-1), each in its own thread; re-raises their errors."""
    with ThreadPoolExecutor(n) as pool:
        list(pool.map(target, range(n)))


def test_reference_signature_shared_by_threads():
    r = dpsym.ReferenceSignature()
    ones = np.ones(100_000)

    def add(_):
        for _ in range(500):
            r.add(ones)

    _in_threads(add, 4)
    assert r.count == 2000
    m = r.mean
    assert m.min() == 1.0 and m.max() == 1.0

    # reset, mean, add of two widths and blend from other threads: every mean
    # read is a whole one
    r.reset()
    means = []

    def mixed(i):
        s = np.ones(50_000 if i == 2 else 70_000)
        for _ in range(300):
            try:
                if i == 0:
                    r.reset()
                elif i == 1:
                    m = r.mean
                    if m is not None:
                        means.append((m.shape, float(m.min()), float(m.max())))
                elif i == 4:
                    r.blend(s, 0.5)
                else:
                    r.add(s)
            except (TypeError, RuntimeError):  # the other width, or blend into an empty reference
                pass

    _in_threads(mixed, 5)
    assert all(shape in ((50_000,), (70_000,)) and lo == hi == 1.0 for shape, lo, hi in means)
