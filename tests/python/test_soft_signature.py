"""Issue 12 from Python: soft signatures (SignatureParams), the noise-relative
DPS threshold (NoiseThresholdParams, estimate_noise) and CLAHE in the
pre-processing, against numpy references written from docs/signatures.md and
docs/omnidirectional.md."""

import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dpsym
import reference_signature as ref
from reference import dps_image


def small_params(kind="axes", level=0.0):
    return dpsym.PipelineParams(
        symmetry=dpsym.SymmetryParams(threshold=6, mask="band", band=1, max_radius=6, border="wrap"),
        axes=dpsym.AxesParams(radius=1),
        hysteresis=dpsym.HysteresisParams(low=3, high=6),
        signature=dpsym.SignatureParams(kind=kind, level=level))


def ref_S(pano, p):
    s = p.symmetry
    return dps_image(pano, s.threshold, s.weights, s.mask, s.band, s.sector, s.custom_mask,
                     s.max_radius, s.border, s.orientation)[0]


def ref_soft(S, level):
    """sum over rows of max(S - level, 0), exactly rounded per column (math.fsum)."""
    S = np.asarray(S, np.float64)
    return np.array([math.fsum(max(v - level, 0.0) for v in S[:, x]) for x in range(S.shape[1])])


def random_frame(seed, shape=(5, 24), levels=4):
    return np.random.default_rng(seed).integers(0, levels, shape).astype(np.uint8)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([np.uint8, np.uint16, np.float32]),
       st.one_of(st.integers(-50, 300).map(float), st.floats(-50, 300, allow_nan=False)))
def test_symmetry_signature_is_the_formula(seed, dtype, level):
    rng = np.random.default_rng(seed)
    S = (rng.uniform(0, 255, (rng.integers(1, 9), rng.integers(1, 30)))).astype(dtype)
    got = dpsym.symmetry_signature(S, level)
    assert got.dtype == np.float64 and got.shape == (S.shape[1],)
    assert np.array_equal(got, ref_soft(S, level))


def test_symmetry_signature_errors():
    with pytest.raises(ValueError, match="level"):
        dpsym.symmetry_signature(np.zeros((3, 3), np.uint16), float("nan"))
    with pytest.raises(TypeError):
        dpsym.symmetry_signature(np.zeros((3, 3), np.float64))


@pytest.mark.parametrize("kind,level", [("symmetry", 0.0), ("symmetry_above", 1.5), ("symmetry_above", 4.0)])
def test_pipeline_soft_kinds(kind, level):
    for seed in range(4):
        pano = random_frame(seed)
        p = small_params(kind, level)
        r = dpsym.SignaturePipeline(p).compute(pano)
        S = ref_S(pano, p)
        assert np.array_equal(r.symmetry, S)
        assert np.array_equal(r.signature, ref_soft(S, 0.0 if kind == "symmetry" else level))
        # the intermediates are still those of the paper's chain
        axes = small_params()
        assert np.array_equal(r.hysteresis, dpsym.SignaturePipeline(axes).compute(pano).hysteresis)
        assert np.array_equal(dpsym.SignaturePipeline(p).signature(pano), r.signature)


def test_motion_detector_on_soft_signatures():
    p = small_params("symmetry_above", 2.0)
    det = dpsym.MotionDetector(p, dpsym.MotionParams(roi_width=4))
    a, b = random_frame(10), random_frame(11)
    sa, sb = ref_soft(ref_S(a, p), 2.0), ref_soft(ref_S(b, p), 2.0)
    assert det.apply(a).is_reference
    r = det.apply(b)
    assert np.array_equal(r.signature, sb)
    e = np.asarray(ref.error(sa, sb), np.float64)
    assert np.array_equal(r.error, e)
    assert r.roi.center == ref.argmax(e)
    assert math.isnan(r.noise) and r.threshold == 6


def ref_noise(img):
    d = np.abs(np.diff(np.asarray(img, np.float64), axis=1)).ravel()
    return np.sort(d)[(d.size - 1) // 2] / (0.6745 * math.sqrt(2))


def test_estimate_noise_and_the_noise_threshold():
    for seed in range(6):
        pano = random_frame(seed, (4, 30), 3 if seed < 2 else 12)
        sigma = ref_noise(pano)
        assert dpsym.estimate_noise(pano) == sigma
        p = small_params()
        p.noise_threshold = dpsym.NoiseThresholdParams(factor=1.5, minimum=2.0)
        T = max(1.5 * sigma, 2.0)
        fixed = small_params()
        fixed.symmetry.threshold = T
        r = dpsym.SignaturePipeline(p).compute(pano)
        assert r.noise == sigma and r.threshold == T
        assert np.array_equal(r.signature, dpsym.SignaturePipeline(fixed).signature(pano))
        m = dpsym.MotionDetector(p).apply(pano)
        assert m.noise == sigma and m.threshold == T
    rgb = np.random.default_rng(1).integers(0, 200, (6, 20, 3)).astype(np.uint8)
    d = np.abs(np.diff(rgb.astype(np.float64), axis=1)).ravel()  # every channel
    assert dpsym.estimate_noise(rgb) == np.sort(d)[(d.size - 1) // 2] / (0.6745 * math.sqrt(2))
    r = dpsym.SignaturePipeline(small_params()).compute(random_frame(0))
    assert math.isnan(r.noise) and r.threshold == 6
    with pytest.raises(ValueError, match="factor"):
        dpsym.NoiseThresholdParams(factor=-1).validate()
    with pytest.raises(ValueError, match="minimum"):
        dpsym.NoiseThresholdParams(minimum=0).validate()
    with pytest.raises(TypeError, match="2 columns"):
        dpsym.estimate_noise(np.zeros((4, 1), np.uint8))


def test_parameter_file_round_trip(tmp_path):
    p = small_params("symmetry_above", 7.5)
    p.noise_threshold = dpsym.NoiseThresholdParams(factor=3.0, minimum=4.0)
    path = str(tmp_path / "p.yml")
    p.save(path)
    text = open(path).read()
    assert "kind: symmetry_above" in text and "noise_threshold:" in text
    q = dpsym.PipelineParams.load(path)
    assert q == p
    assert dpsym.SignatureParams.load(path) == p.signature
    det = dpsym.MotionDetector.load(path)
    assert det.params == p
    with pytest.raises(ValueError, match="kind"):
        dpsym.SignatureParams(kind="soft")


def test_clahe_in_the_preprocessing():
    rng = np.random.default_rng(3)
    img = rng.integers(0, 90, (60, 80)).astype(np.uint8)
    whole = dpsym.MirrorRegion((39.5, 29.5), 0.0, 200.0)
    pp = dpsym.PreprocessParams(extract_region=False, median=True, median_ksize=3, equalization="clahe",
                                clahe_clip=3.0, clahe_tiles=4)
    want = cv2.createCLAHE(3.0, (4, 4)).apply(cv2.medianBlur(img, 3))
    assert np.array_equal(dpsym.preprocess(img, whole, pp), want)
    # restricted to a region: the outside of the box keeps its values, the inside ignores them
    region = dpsym.MirrorRegion((40.0, 30.0), 5.0, 25.0)
    pp = dpsym.PreprocessParams(extract_region=False, median=False, equalization="clahe")
    a = dpsym.preprocess(img, region, pp)
    other = img.copy()
    yy, xx = np.mgrid[0:60, 0:80]
    rr = np.hypot(xx - 40.0, yy - 30.0)
    far = rr > 30
    other[far] = 250
    b = dpsym.preprocess(other, region, pp)
    assert np.array_equal(a[~far], b[~far])
    assert np.array_equal(b[far], other[far])
    with pytest.raises(ValueError, match="clahe_clip"):
        dpsym.PreprocessParams(clahe_clip=0).validate()
    assert dpsym.PreprocessParams().equalization == "global"


def test_clahe_through_the_front_end():
    rng = np.random.default_rng(4)
    frame = rng.integers(0, 120, (100, 120)).astype(np.uint8)
    region = dpsym.MirrorRegion((60.0, 50.0), 8.0, 45.0)
    pp = dpsym.PreprocessParams(equalization="clahe", clahe_clip=2.5, clahe_tiles=6)
    fe = dpsym.OmniFrontEnd(dpsym.PolarUnwrap((60.0, 50.0), 8.0, 45.0), (120, 100), preprocess=pp, region=region)
    assert fe.preprocess_params == pp
    assert np.array_equal(fe.preprocess(frame), dpsym.preprocess(frame, region, pp))
    glob = dpsym.OmniFrontEnd(dpsym.PolarUnwrap((60.0, 50.0), 8.0, 45.0), (120, 100), region=region)
    assert not np.array_equal(fe.preprocess(frame), glob.preprocess(frame))
