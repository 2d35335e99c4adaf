"""The noise-aware motion options (issue 11): the reference variance, the
z-score error, the signature and symmetry differences, and several ROIs
(dpsym.motion_rois, MotionResult.rois), each against the plain references of
reference_signature.py written from docs/signatures.md."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dpsym
import reference_signature as ref


def small_params():
    return dpsym.PipelineParams(
        symmetry=dpsym.SymmetryParams(threshold=6, mask="band", band=1, max_radius=6, border="wrap"),
        axes=dpsym.AxesParams(radius=1),
        hysteresis=dpsym.HysteresisParams(low=3, high=6))


def frames(seed, n, shape=(6, 24), levels=5):
    rng = np.random.default_rng(seed)
    return [rng.integers(0, levels, shape).astype(np.uint8) for _ in range(n)]


def close(got, want):
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-9)


# --------------------------------------------------------------- reference variance

@settings(max_examples=80, deadline=None)
@given(st.integers(1, 8), st.integers(1, 30), st.sampled_from([0.0, 1e9]), st.integers(0, 2**31 - 1))
def test_variance_of_a_fixed_reference_is_the_population_variance(n, W, offset, seed):
    rng = np.random.default_rng(seed)
    sigs = [rng.integers(0, 5000, W) + offset for _ in range(n)]
    r = dpsym.ReferenceSignature()
    assert r.variance is None
    for i, s in enumerate(sigs):
        r.add(s)
        # the contract's update, bit for bit
        assert r.variance.tolist() == ref.welford_variance(sigs[:i + 1])
    # the population variance (ddof 0), to rounding: Welford's error follows
    # ulp(mean) * deviation, not mean^2
    np.testing.assert_allclose(r.variance, np.var(np.array(sigs), axis=0), rtol=1e-9,
                               atol=1e-9 + 1e-15 * offset * 5000)
    np.testing.assert_allclose(r.variance, ref.population_variance(sigs), rtol=1e-9,
                               atol=1e-9 + 1e-15 * offset * 5000)


def test_variance_hand_checked_and_a_copy():
    r = dpsym.ReferenceSignature()
    r.add([0, 3, 4])
    assert r.variance.tolist() == [0, 0, 0]
    r.add([2, 3, 0])
    assert r.variance.tolist() == [1, 0, 4]
    v = r.variance
    v[0] = 99
    assert r.variance.tolist() == [1, 0, 4]
    r.reset()
    assert r.variance is None


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 4), st.integers(1, 20), st.lists(st.floats(0.01, 1.0), min_size=1, max_size=6),
       st.integers(0, 2**31 - 1))
def test_variance_under_blend_is_exponentially_weighted(n, W, rates, seed):
    rng = np.random.default_rng(seed)
    sigs = [rng.integers(0, 1000, W).astype(np.float64) for _ in range(n)]
    r = dpsym.ReferenceSignature()
    for s in sigs:
        r.add(s)
    mean, var = ref.mean(sigs), ref.population_variance(sigs)
    for rate in rates:
        s = rng.integers(0, 1000, W).astype(np.float64)
        r.blend(s, rate)
        mean, var = ref.blend(mean, var, s, rate)
        close(r.variance, var)
        close(r.mean, mean)


def test_variance_overflow_is_a_value_error_of_variance_only():
    r = dpsym.ReferenceSignature()
    r.add([1e200, 1])
    r.add([-1e200, 3])
    assert r.mean.tolist() == [0, 2]
    with pytest.raises(ValueError, match="variance of the reference signatures overflows at column 0"):
        r.variance


# --------------------------------------------------------------- z-score

@pytest.mark.parametrize("floor", [1.0, 50.0])
def test_zscore_with_a_fixed_reference(floor):
    p = small_params()
    pipe = dpsym.SignaturePipeline(p)
    det = dpsym.MotionDetector(p, dpsym.MotionParams(reference_frames=3, error="zscore", variance_floor=floor,
                                                     roi_width=5))
    fs = frames(1, 7)
    refs = [pipe.signature(f) for f in fs[:3]]
    for f in fs[:3]:
        assert det.apply(f).is_reference
    mean, var = ref.mean(refs), ref.population_variance(refs)
    assert max(var) > floor  # some columns are normalised by their variance, others by the floor
    for f in fs[3:]:
        r = det.apply(f)
        want = ref.zscore(mean, var, pipe.signature(f), floor)
        close(r.error, want)
        assert r.score.tolist() == r.error.tolist()
        assert r.roi.center == ref.argmax(r.score.tolist())


def test_zscore_of_one_reference_frame_with_the_default_floor_is_the_paper_error():
    p = small_params()
    z = dpsym.MotionDetector(p, dpsym.MotionParams(error="zscore", roi_width=5))
    paper = dpsym.MotionDetector(p, dpsym.MotionParams(roi_width=5))
    for f in frames(2, 5):
        a, b = z.apply(f), paper.apply(f)
        assert a.is_reference == b.is_reference
        if not a.is_reference:
            assert a.error.tolist() == b.error.tolist() and a.roi == b.roi


def test_zscore_with_a_running_reference_and_smoothing():
    p = small_params()
    pipe = dpsym.SignaturePipeline(p)
    m = dpsym.MotionParams(reference_frames=2, update="running", update_rate=0.25, smoothing=1, error="zscore",
                           variance_floor=3, roi_width=5)
    det = dpsym.MotionDetector(p, m)
    fs = frames(3, 8)
    refs = [pipe.signature(f) for f in fs[:2]]
    for f in fs[:2]:
        det.apply(f)
    mean, var = ref.mean(refs), ref.population_variance(refs)
    for f in fs[2:]:
        s = pipe.signature(f)
        r = det.apply(f)
        want = ref.zscore(mean, var, s, 3.0)   # the reference before this frame
        close(r.error, want)
        close(r.score, ref.smooth(want, 1))
        mean, var = ref.blend(mean, var, s, 0.25)
        close(det.reference, mean)


# --------------------------------------------------------------- differences

@pytest.mark.parametrize("update", ["fixed", "running"])
def test_signature_difference_over_several_frames(update):
    p = small_params()
    pipe = dpsym.SignaturePipeline(p)
    det = dpsym.MotionDetector(p, dpsym.MotionParams(reference_frames=2, update=update,
                                                     error="signature_difference", roi_width=5))
    fs = frames(4, 8)
    for f in fs[:2]:
        assert det.apply(f).is_reference
    prev = pipe.signature(fs[1]).tolist()  # the last reference frame is the first previous
    for f in fs[2:]:
        s = pipe.signature(f).tolist()
        r = det.apply(f)
        want = ref.error(prev, s)
        assert max(want) > 0
        assert r.error.tolist() == want
        prev = s
    # an explicit signature becomes the previous one; reset_reference forgets it
    extra = np.arange(24.0)
    det.add_reference_signature(extra)
    f = frames(5, 1)[0]
    assert det.apply(f).error.tolist() == ref.error(extra.tolist(), pipe.signature(f).tolist())
    det.reset_reference()
    g, h, k = frames(6, 3)
    assert det.apply(g).is_reference and det.apply(h).is_reference
    assert det.apply(k).error.tolist() == ref.error(pipe.signature(h).tolist(), pipe.signature(k).tolist())


def test_symmetry_difference_over_several_frames():
    p = small_params()
    pipe = dpsym.SignaturePipeline(p)
    det = dpsym.MotionDetector(p, dpsym.MotionParams(error="symmetry_difference", smoothing=1, roi_width=5))
    fs = frames(7, 6)
    assert det.apply(fs[0]).is_reference
    prev = pipe.compute(fs[0]).symmetry
    for f in fs[1:]:
        S = pipe.compute(f).symmetry
        r = det.apply(f)
        want = ref.symmetry_difference(prev, S)
        assert max(want) > 0
        assert r.error.tolist() == want
        assert r.error.tolist() == np.abs(S.astype(np.int64) - prev).sum(axis=0).tolist()
        close(r.score, ref.smooth(want, 1))
        prev = S
    # the frames keep their height; the failed frame changes nothing
    with pytest.raises(TypeError, match="frame is 24x7 CV_8UC1 but the detector has taken 24x6"):
        det.apply(frames(8, 1, shape=(7, 24))[0])
    f = frames(9, 1)[0]
    assert det.apply(f).error.tolist() == ref.symmetry_difference(prev, pipe.compute(f).symmetry)


def test_symmetry_difference_needs_a_frame():
    p = small_params()
    det = dpsym.MotionDetector(p, dpsym.MotionParams(reference_frames=0, error="symmetry_difference", roi_width=5))
    det.add_reference_signature(np.ones(24))
    f0, f1 = frames(10, 2)
    with pytest.raises(RuntimeError, match="symmetry_difference.*add_reference"):
        det.apply(f1)
    det.add_reference(f0)
    pipe = dpsym.SignaturePipeline(p)
    assert det.apply(f1).error.tolist() == ref.symmetry_difference(pipe.compute(f0).symmetry,
                                                                   pipe.compute(f1).symmetry)


# --------------------------------------------------------------- several ROIs

def as_tuples(rois):
    return [tuple(r) for r in rois]


@settings(max_examples=400, deadline=None)
@given(st.data())
def test_motion_rois_match_the_reference(data):
    W = data.draw(st.integers(1, 36))
    score = data.draw(st.lists(st.integers(0, data.draw(st.integers(1, 5))), min_size=W, max_size=W))
    width = data.draw(st.integers(1, W))
    k = data.draw(st.integers(1, 8))
    separation = data.draw(st.integers(0, W + 1))
    got = dpsym.motion_rois(np.array(score, np.float64), width, k, separation)
    assert as_tuples(got) == ref.motion_rois(score, width, k, separation)
    assert all(isinstance(r, dpsym.MotionROI) for r in got)
    assert got[0] == dpsym.motion_roi(score, width)


def test_motion_rois_hand_checked():
    # the seam: the peak 5 at column 5 has the run 4, 5, 0 (3 and 4 >= 2.5)
    (r,) = dpsym.motion_rois([4, 0, 0, 0, 3, 5], 1)
    assert (r.center, r.extent_start, r.extent_end) == (5, 4, 0)
    assert r.extent_columns(6).tolist() == [4, 5, 0]
    # ties: the smallest column; exactly half counts; a peak of 0 spans the circle (every score >= 0);
    # k beyond the separable peaks
    rois = dpsym.motion_rois([1, 2, 0, 2, 1, 0], 1, 5, 2)
    assert [(r.center, r.extent_start, r.extent_end) for r in rois] == [(1, 0, 1), (3, 3, 4), (5, 0, 5)]
    assert len(dpsym.motion_rois([1, 2, 0, 2, 1, 0], 1, 10, 4)) == 1
    # separation 0 (the default) is the width: the ROIs do not overlap
    rois = dpsym.motion_rois([9, 8, 7, 6, 5, 4, 3, 2], 3, 3)
    assert [r.center for r in rois] == [0, 3]
    assert not set(rois[0].columns(8)) & set(rois[1].columns(8))
    # every column >= half: the whole circle
    (r,) = dpsym.motion_rois([3, 4, 2, 3], 1)
    assert (r.extent_start, r.extent_end) == (0, 3) and r.extent_columns(4).tolist() == [0, 1, 2, 3]


def test_motion_roi_of_five_fields_still_constructs():
    r = dpsym.MotionROI(3, 5, 1, 10.0, 2.0)
    assert (r.extent_start, r.extent_end) == (-1, -1)
    assert r.columns(8).tolist() == [1, 2, 3, 4, 5]
    with pytest.raises(ValueError, match="no extent"):
        r.extent_columns(8)


def test_motion_rois_bad_input():
    with pytest.raises(ValueError, match="peaks"):
        dpsym.motion_rois([1, 2, 3], 1, 0)
    with pytest.raises(ValueError, match="peak_separation"):
        dpsym.motion_rois([1, 2, 3], 1, 2, -1)
    with pytest.raises(ValueError, match="roi_width"):
        dpsym.motion_rois([1, 2, 3], 4)
    with pytest.raises(ValueError, match="score"):
        dpsym.motion_rois([1, np.nan, 3], 1)
    with pytest.raises(TypeError, match="peaks"):
        dpsym.motion_rois([1, 2, 3], 1, 1.5)


def test_motion_result_rois():
    p = small_params()
    det = dpsym.MotionDetector(p, dpsym.MotionParams(peaks=3, roi_width=4, smoothing=1))
    fs = frames(11, 5, shape=(6, 30))
    assert det.apply(fs[0]).rois is None
    for f in fs[1:]:
        r = det.apply(f)
        assert r.rois == dpsym.motion_rois(r.score, 4, 3, 4)
        assert r.rois[0] == r.roi
        assert 1 <= len(r.rois) <= 3
    # the default: one ROI, the paper's
    one = dpsym.MotionDetector(p, dpsym.MotionParams(roi_width=4))
    one.apply(fs[0])
    r = one.apply(fs[1])
    assert r.rois == [r.roi]


# --------------------------------------------------------------- parameter files

def test_new_fields_in_a_parameter_file(tmp_path):
    m = dpsym.MotionParams(error="zscore", variance_floor=0.5, peaks=4, peak_separation=7)
    for ext in ("yml", "json", "xml"):
        path = tmp_path / f"m.{ext}"
        dpsym.PipelineParams().save(path, motion=m)
        assert dpsym.MotionParams.load(path) == m
        assert dpsym.MotionDetector.load(path).motion == m
    path = tmp_path / "hand.yml"
    path.write_text("%YAML:1.0\n---\nmotion:\n   error: symmetry_difference\n   peaks: 2\n")
    assert dpsym.MotionParams.load(path) == dpsym.MotionParams(error="symmetry_difference", peaks=2)
    for text, word in (("error: squared", "error"), ("variance_floor: 0", "variance_floor"),
                       ("peaks: 0", "peaks"), ("peak_separation: -3", "peak_separation")):
        path.write_text(f"%YAML:1.0\n---\nmotion:\n   {text}\n")
        with pytest.raises(ValueError, match=word):
            dpsym.MotionParams.load(path)
