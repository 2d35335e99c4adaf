"""Pre-processing of raw catadioptric frames (mirror region, median,
equalisation over the mirror region only) and the mirror-disc estimate,
against numpy references and compositions of cv2 calls."""

import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dpsym
from dpsym.data import sample_path


def ref_equalize(img, mask=None):
    """Equalisation over the masked pixels, the formula: h = histogram of the
    masked pixels, N their count, i0 the first non-empty bin;
    out = floor((cdf(v) - h[i0]) * 255 / (N - h[i0]) + 0.5); a constant region stays."""
    sel = np.ones(img.shape, bool) if mask is None else mask != 0
    vals = img[sel]
    out = img.copy()
    if vals.size == 0:
        return out
    h = np.bincount(vals, minlength=256).astype(float)
    i0 = int(np.nonzero(h)[0][0])
    N = vals.size
    if h[i0] == N:
        return out
    cdf = np.cumsum(h)
    lut = np.floor((cdf - h[i0]) * 255 / (N - h[i0]) + 0.5)
    lut[:i0] = 0
    out[sel] = lut[img[sel]].astype(np.uint8)
    return out


def skewed(rng, shape):
    return np.minimum(255, 20 + 180 * rng.uniform(0, 1, shape) ** 3).astype(np.uint8)


# --------------------------------------------------------------------------
# equalisation
# --------------------------------------------------------------------------

@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0, 20), st.floats(25, 60))
def test_masked_equalization_is_the_formula(seed, inner, outer):
    rng = np.random.default_rng(seed)
    img = skewed(rng, (71, 97))
    region = dpsym.MirrorRegion((48 + rng.uniform(-5, 5), 35 + rng.uniform(-5, 5)), inner, outer)
    mask = region.mask(img.shape)
    out = dpsym.equalize_hist_masked(img, mask)
    np.testing.assert_array_equal(out, ref_equalize(img, mask))
    np.testing.assert_array_equal(out[mask == 0], img[mask == 0])  # outside: unchanged
    np.testing.assert_array_equal(dpsym.equalize_hist_masked(img, mask != 0), out)  # bool mask


def test_unmasked_equalization_rounds_half_up_where_cv2_rounds_to_even():
    """The documented difference: level 1 of [0, 1, 2 x 5] maps to exactly
    1 * 255 / 6 = 42.5; dpsym rounds half up (43), cv2 half to even (42)."""
    img = np.array([[0, 1, 2, 2, 2, 2, 2]], np.uint8)
    ours = dpsym.equalize_hist_masked(img)
    np.testing.assert_array_equal(ours, [[0, 43, 255, 255, 255, 255, 255]])
    np.testing.assert_array_equal(cv2.equalizeHist(img), [[0, 42, 255, 255, 255, 255, 255]])
    np.testing.assert_array_equal(ours, ref_equalize(img))
    doc = " ".join(dpsym.equalize_hist_masked.__doc__.split())
    assert "rounded half up" in doc and "rounded half to even" in doc


def test_unmasked_equalization_is_cv2_equalize_hist():
    img = skewed(np.random.default_rng(1), (48, 64))
    out = dpsym.equalize_hist_masked(img)
    np.testing.assert_array_equal(out, ref_equalize(img))
    assert np.abs(out.astype(int) - cv2.equalizeHist(img).astype(int)).max() <= 1


def cdf_deviation(values):
    h = np.bincount(values, minlength=256) / values.size
    return np.abs(np.cumsum(h) - np.arange(256) / 255).max()


def test_histogram_inside_the_mirror_is_flat():
    rng = np.random.default_rng(2)
    img = skewed(rng, (240, 320))
    mask = dpsym.MirrorRegion((160, 120), 20, 110).mask(img.shape)
    img[mask == 0] = 0  # the black outside
    out = dpsym.equalize_hist_masked(img, mask)
    inside = out[mask != 0]
    max_bin = np.bincount(img[mask != 0], minlength=256).max() / inside.size
    assert cdf_deviation(inside) < max_bin + 2 / 255
    assert inside.min() == 0 and inside.max() == 255
    # cv2.equalizeHist over the whole image is skewed by the black outside
    assert cdf_deviation(cv2.equalizeHist(img)[mask != 0]) > 0.1


def test_outside_does_not_change_the_result():
    rng = np.random.default_rng(3)
    region = dpsym.MirrorRegion((100.5, 80), 15, 70)
    a = skewed(rng, (160, 200))
    mask = region.mask(a.shape)
    b, c = a.copy(), a.copy()
    b[mask == 0] = rng.integers(0, 256, int((mask == 0).sum()))
    c[mask == 0] = 255
    ea = dpsym.equalize_hist_masked(a, mask)
    for other in (b, c):
        np.testing.assert_array_equal(dpsym.equalize_hist_masked(other, mask)[mask != 0], ea[mask != 0])
    # the whole chain: extraction first, so the median sees the same zeros
    pa = dpsym.preprocess(a, region, median_ksize=5)
    for other in (b, c):
        np.testing.assert_array_equal(dpsym.preprocess(other, region, median_ksize=5), pa)


def test_colour_equalization_is_on_luma():
    rng = np.random.default_rng(4)
    img = rng.integers(0, 120, (80, 100, 3), np.uint8)
    mask = dpsym.MirrorRegion((50, 40), 0, 35).mask(img.shape)
    out = dpsym.equalize_hist_masked(img, mask)
    ycc = cv2.cvtColor(img, cv2.COLOR_BGR2YCrCb)
    ycc[..., 0] = ref_equalize(ycc[..., 0], mask)
    want = cv2.cvtColor(ycc, cv2.COLOR_YCrCb2BGR)
    want[mask == 0] = img[mask == 0]
    # cv2 (the wheel) and Debian's OpenCV may convert colours a level apart
    assert np.abs(out.astype(int) - want.astype(int)).max() <= 1


# --------------------------------------------------------------------------
# the chain
# --------------------------------------------------------------------------

@pytest.mark.parametrize("gray", [True, False])
@pytest.mark.parametrize("extract", [True, False])
@pytest.mark.parametrize("median", [True, False])
@pytest.mark.parametrize("equalize", [True, False])
def test_steps_in_the_papers_order_each_switchable(gray, extract, median, equalize):
    rng = np.random.default_rng(5)
    bgr = rng.integers(0, 200, (120, 160, 3), np.uint8)
    region = dpsym.MirrorRegion((80, 60), 10, 50)
    mask = region.mask(bgr.shape)
    params = dpsym.PreprocessParams(grayscale=gray, extract_region=extract, median=median,
                                    median_ksize=5, equalize=equalize)
    out = dpsym.preprocess(bgr, region, params)
    # the library's grey (Debian's OpenCV) is within a level of the wheel's cv2
    lib_gray = dpsym.preprocess(bgr, None, grayscale=True, extract_region=False, median=False,
                                equalize=False)
    assert np.abs(lib_gray.astype(int) - cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY).astype(int)).max() <= 1
    want = lib_gray.copy() if gray else bgr.copy()
    if extract:
        want[mask == 0] = 0
    if median:
        want = cv2.medianBlur(want, 5)
        if extract:
            want[mask == 0] = 0  # the outside stays 0
    if equalize:
        want = ref_equalize(want, mask) if want.ndim == 2 else dpsym.equalize_hist_masked(want, mask)
    assert out.shape == want.shape and out.dtype == np.uint8
    np.testing.assert_array_equal(out, want)


def test_the_order_matters():
    rng = np.random.default_rng(8)
    g = rng.integers(0, 200, (120, 160), np.uint8)
    region = dpsym.MirrorRegion((80, 60), 10, 50)
    mask = region.mask(g.shape)
    ours = dpsym.preprocess(g, region, equalize=False, median_ksize=5)
    other = cv2.medianBlur(g, 5)
    other[mask == 0] = 0  # median first, then extraction: not the paper's order
    assert (ours != other).any()


def outside_is_zero_cases():
    rng = np.random.default_rng(11)
    return [
        (np.full((21, 21), 200, np.uint8), dpsym.MirrorRegion((10, 10), 3, 8)),  # the reviewer's case
        (np.full((21, 21, 3), 200, np.uint8), dpsym.MirrorRegion((10, 10), 3, 8)),
        (rng.integers(1, 256, (120, 160, 3), np.uint8), dpsym.MirrorRegion((80.5, 60), 10, 50)),
    ]


@pytest.mark.parametrize("grayscale", [True, False])
@pytest.mark.parametrize("median", [True, False])
@pytest.mark.parametrize("equalize", [True, False])
@pytest.mark.parametrize("ksize", [3, 5, 9])
def test_outside_the_region_is_zero_for_every_switch_combination(grayscale, median, equalize, ksize):
    """The documented property directly: with extract_region, every pixel
    outside the region is 0 whatever runs after it (the median reaches across
    the rim), in preprocess and in OmniFrontEnd.preprocess."""
    params = dpsym.PreprocessParams(grayscale=grayscale, extract_region=True, median=median,
                                    median_ksize=ksize, equalize=equalize)
    for img, region in outside_is_zero_cases():
        outside = region.mask(img.shape) == 0
        out = dpsym.preprocess(img, region, params)
        assert (out[outside] == 0).all(), f"{int((out[outside] != 0).sum())} non-zero pixels outside"
        h, w = img.shape[:2]
        fe = dpsym.OmniFrontEnd(dpsym.PolarUnwrap(region.centre, region.inner_radius, region.outer_radius),
                                (w, h), preprocess=params, region=region)
        np.testing.assert_array_equal(fe.preprocess(img), out)


@pytest.mark.parametrize("grayscale", [True, False])
@pytest.mark.parametrize("equalize", [True, False])
def test_without_extraction_or_median_the_outside_is_the_input(grayscale, equalize):
    for img, region in outside_is_zero_cases():
        outside = region.mask(img.shape) == 0
        out = dpsym.preprocess(img, region, grayscale=grayscale, extract_region=False, median=False,
                               equalize=equalize)
        grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if grayscale and img.ndim == 3 else img
        np.testing.assert_array_equal(out[outside], grey[outside])


@pytest.mark.parametrize("name", ["grayscale", "extract_region", "median", "equalize"])
@pytest.mark.parametrize("value", ["False", "True", "", 0, 1, 1.0, None, [True]])
def test_preprocess_booleans_reject_non_bools(name, value):
    with pytest.raises(TypeError, match=f"{name} must be a bool"):
        dpsym.PreprocessParams(**{name: value})
    with pytest.raises(TypeError, match=f"{name} must be a bool"):
        dpsym.preprocess(np.zeros((20, 20), np.uint8), dpsym.MirrorRegion((10, 10), 0, 8), **{name: value})
    assert getattr(dpsym.PreprocessParams(**{name: np.bool_(False)}), name) is False


def test_keywords_and_params_are_exclusive():
    img = np.zeros((20, 20), np.uint8)
    region = dpsym.MirrorRegion((10, 10), 0, 8)
    with pytest.raises(TypeError, match="not both"):
        dpsym.preprocess(img, region, dpsym.PreprocessParams(), median=False)
    with pytest.raises(TypeError, match="unknown keyword"):
        dpsym.preprocess(img, region, medain=False)
    with pytest.raises(TypeError, match="region is None"):
        dpsym.preprocess(img, None)
    assert dpsym.preprocess(img, None, extract_region=False, equalize=False).shape == (20, 20)


def test_extract_mirror_region():
    rng = np.random.default_rng(6)
    img = rng.integers(0, 256, (60, 80, 3), np.uint8)
    region = dpsym.MirrorRegion((41.5, 28.25), 7, 25)
    out = dpsym.extract_mirror_region(img, region, fill=3)
    yy, xx = np.mgrid[0:60, 0:80]
    d = np.hypot(xx - 41.5, yy - 28.25)
    inside = (d >= 7) & (d <= 25)
    np.testing.assert_array_equal(out[inside], img[inside])
    assert (out[~inside] == 3).all()


@pytest.mark.parametrize("fill", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("dtype", [np.uint8, np.float32])
def test_extract_rejects_a_non_finite_fill(fill, dtype):
    """As PanoramaParams(fill=...): a NaN or infinite fill is a ValueError naming fill."""
    img = np.full((30, 40), 9, dtype)
    with pytest.raises(ValueError, match="fill must be a finite number"):
        dpsym.extract_mirror_region(img, dpsym.MirrorRegion((20, 15), 0, 10), fill=fill)
    with pytest.raises(ValueError, match="fill must be a finite number"):
        dpsym.PanoramaParams(fill=fill)


@pytest.mark.parametrize("call, exc, fragment", [
    (lambda img: dpsym.preprocess(img, dpsym.MirrorRegion((120, 50), 0, 30)), ValueError,
     "outside the 120x100 image"),
    (lambda img: dpsym.preprocess(img, dpsym.MirrorRegion((60, 50), 0, 30), median_ksize=4), ValueError,
     "median_ksize"),
    (lambda img: dpsym.preprocess(img.astype(np.uint16), dpsym.MirrorRegion((60, 50), 0, 30)), TypeError,
     "CV_8UC1 or CV_8UC3"),
    (lambda img: dpsym.equalize_hist_masked(img, np.zeros((99, 120), np.uint8)), TypeError, "mask is 120x99"),
    (lambda img: dpsym.equalize_hist_masked(img.astype(np.float32)), TypeError, "CV_8UC1 or CV_8UC3"),
])
def test_bad_input(call, exc, fragment):
    with pytest.raises(exc, match=fragment):
        call(np.full((100, 120), 5, np.uint8))


# --------------------------------------------------------------------------
# mirror disc estimate
# --------------------------------------------------------------------------

def synthetic_mirror(shape, centre, radius, rng):
    """Textured disc (anti-aliased edge) on a bright background, with noise."""
    h, w = shape
    tex = cv2.resize(rng.integers(40, 200, (h // 8 + 1, w // 8 + 1), np.uint8), (w, h),
                     interpolation=cv2.INTER_LINEAR).astype(float)
    yy, xx = np.mgrid[0:h, 0:w]
    cover = np.clip(radius - np.hypot(xx - centre[0], yy - centre[1]) + 0.5, 0, 1)
    img = cover * tex + (1 - cover) * 225 + rng.normal(0, 3, (h, w))
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("shape, centre, radius", [
    ((480, 640), (322.4, 236.7), 201.3),
    ((480, 640), (310.8, 221.2), 262.5),   # cut at the top and bottom, like the sample
    ((288, 340), (178.6, 146.1), 139.2),
])
def test_estimate_finds_a_synthetic_disc(shape, centre, radius):
    img = synthetic_mirror(shape, centre, radius, np.random.default_rng(7))
    est = dpsym.estimate_mirror_region(img)
    assert est.centre[0] == pytest.approx(centre[0], abs=1.0)
    assert est.centre[1] == pytest.approx(centre[1], abs=1.0)
    assert est.outer_radius == pytest.approx(radius, abs=1.0)
    assert est.inner_radius == 0


def test_estimate_on_the_embedded_sample():
    """The OpenCV ccalib sample: the rim read off the picture by eye spans
    x = 50..578 at mid height and its lowest point is at the bottom border
    (y ~ 480): centre ~ (314, 217), radius ~ 264."""
    img = cv2.imread(sample_path())
    est = dpsym.estimate_mirror_region(img)
    assert est.centre[0] == pytest.approx(314, abs=6)
    assert est.centre[1] == pytest.approx(217, abs=6)
    assert est.outer_radius == pytest.approx(264, abs=6)


@pytest.mark.parametrize("shape, kind", [((200, 300), "uniform"), ((480, 640), "uniform"),
                                         ((480, 640), "normal"), ((240, 320), "smooth")])
def test_estimate_fails_on_noise(shape, kind):
    """Noise has no rim: Hough finds some circle in it, which is no edge."""
    rng = np.random.default_rng(sum(shape))
    if kind == "uniform":
        img = rng.integers(0, 256, shape, np.uint8)
    else:
        img = np.clip(rng.normal(128, 40, shape), 0, 255).astype(np.uint8)
    if kind == "smooth":
        img = cv2.normalize(cv2.GaussianBlur(img, (0, 0), 3), None, 0, 255, cv2.NORM_MINMAX)
    with pytest.raises(RuntimeError, match="no mirror rim found"):
        dpsym.estimate_mirror_region(img)


def test_estimate_fails_clearly():
    with pytest.raises(RuntimeError, match="no mirror rim found"):
        dpsym.estimate_mirror_region(np.full((240, 320), 128, np.uint8))
    with pytest.raises(TypeError, match="too small"):
        dpsym.estimate_mirror_region(np.zeros((8, 8), np.uint8))
    with pytest.raises(ValueError, match="max_radius"):
        dpsym.estimate_mirror_region(np.zeros((240, 320), np.uint8), 100, 50)
