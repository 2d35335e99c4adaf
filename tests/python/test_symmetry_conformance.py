"""Conformance of dpsym.symmetry against the pure-Python reference of spec
section 1 (tests/python/reference.py).

PL and PR must be exactly equal, S == PL + PR, and cost must equal
np.float32(reference cost) exactly.  Most random inputs use dyadic weights,
thresholds, slopes and float pixels so that the float64 arithmetic is exact on
both sides; the non-dyadic tests hold the module to the contract's rounding
(each product rounded, then added: no fused multiply-add on any platform),
which the pure-Python reference follows by construction.
"""

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dpsym
from reference import dps_image

MASKS = ("none", "band", "sector", "custom")
BORDERS = ("clip", "wrap")
ORIENTATIONS = ("vertical", "horizontal")

WORKED_ROW = [5, 3, 1, 4, 9, 4, 1, 3, 5, 7, 0, 0, 2]
WORKED_PL = [0, 1, 2, 1, 4, 5, 4, 4, 2, 3, 0, 1, 0]
WORKED_PR = [0, 0, 1, 3, 4, 3, 4, 2, 3, 2, 2, 0, 0]
WORKED_COST = [0, 2, 2, 5, 0, 5, 8, 8, 6, 6, 2, 0, 0]


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------

def run_module(image, p):
    """Call dpsym.symmetry with every parameter passed explicitly."""
    return dpsym.symmetry(
        image,
        None,
        threshold=p["threshold"],
        weights=p["weights"],
        mask=p["mask"],
        band=p["band"],
        sector=p["sector"],
        custom_mask=p["custom_mask"],
        max_radius=p["max_radius"],
        border=p["border"],
        orientation=p["orientation"],
    )


def describe(image, p):
    return "image=%r dtype=%s params=%r" % (image.tolist(), image.dtype, p)


def check_against_reference(image, p):
    original = image.copy()
    info = describe(original, p)
    s_ref, pl_ref, pr_ref, cost_ref = dps_image(original, **p)
    res = run_module(image, p)
    assert np.array_equal(image, original), (
        "dpsym.symmetry modified its input image in place: now %r; %s"
        % (image.tolist(), info))
    hw = image.shape[:2]
    for name, arr, dtype in (("S", res.S, np.uint16), ("PL", res.PL, np.uint16),
                             ("PR", res.PR, np.uint16),
                             ("cost", res.cost, np.float32)):
        arr = np.asarray(arr)
        assert arr.shape == hw, "%s shape %r != %r; %s" % (name, arr.shape, hw, info)
        assert arr.dtype == dtype, "%s dtype %s; %s" % (name, arr.dtype, info)
    pl = np.asarray(res.PL)
    pr = np.asarray(res.PR)
    s = np.asarray(res.S)
    cost = np.asarray(res.cost)
    bad = np.argwhere((pl != pl_ref) | (pr != pr_ref) | (cost != cost_ref))
    if bad.size:
        y, x = bad[0]
        raise AssertionError(
            "first mismatch at (y=%d, x=%d): module (PL,PR,cost)=(%d,%d,%r), "
            "reference=(%d,%d,%r); %d mismatching pixels; %s"
            % (y, x, pl[y, x], pr[y, x], float(cost[y, x]), pl_ref[y, x],
               pr_ref[y, x], float(cost_ref[y, x]), len(bad), info))
    assert np.array_equal(s.astype(np.int64), pl.astype(np.int64) + pr.astype(np.int64)), info
    assert np.array_equal(s, s_ref), info
    assert np.array_equal(cost, cost_ref), info


def make_params(threshold, weights, mask, band, sector, custom_mask, max_radius,
                border, orientation):
    return dict(threshold=float(threshold),
                weights=tuple(float(w) for w in weights),
                mask=mask, band=int(band), sector=float(sector),
                custom_mask=custom_mask if mask == "custom" else None,
                max_radius=int(max_radius), border=border,
                orientation=orientation)


# --------------------------------------------------------------------------
# strategies
# --------------------------------------------------------------------------

dyadic_weight = st.integers(0, 16).map(lambda k: k * 0.25)          # 0 .. 4
dyadic_threshold = st.one_of(st.integers(0, 40).map(lambda k: k * 0.5),  # 0 .. 20
                             st.sampled_from([0.0, 1e6]))
sector_slope = st.integers(0, 20).map(lambda k: k * 0.125)           # 0 .. 2.5


@st.composite
def images(draw, max_h=4, max_w=24):
    h = draw(st.integers(1, max_h))
    w = draw(st.integers(1, max_w))
    dtype = draw(st.sampled_from(["uint8", "uint16", "float32"]))
    channels = draw(st.sampled_from([1, 3]))
    shape = (h, w) if channels == 1 else (h, w, 3)
    size = h * w * channels
    if dtype == "float32":
        # small multiples of 1/8, may be negative
        lo, hi = draw(st.sampled_from([(0, 8), (-16, 48), (0, 2)]))
        vals = draw(st.lists(st.integers(lo, hi), min_size=size, max_size=size))
        arr = np.array(vals, dtype=np.float64).reshape(shape) / 8.0
        return arr.astype(np.float32)
    top = 255 if dtype == "uint8" else 65535
    vmax = draw(st.sampled_from([1, 3, 8, top]))
    vals = draw(st.lists(st.integers(0, vmax), min_size=size, max_size=size))
    return np.array(vals, dtype=np.int64).reshape(shape).astype(dtype)


@st.composite
def params(draw, max_r=12, masks=MASKS):
    mask = draw(st.sampled_from(masks))
    max_radius = draw(st.integers(0, max_r))
    custom = None
    if mask == "custom":
        density = draw(st.sampled_from([0.0, 0.3, 0.7, 1.0]))
        n = (max_radius + 1) ** 2
        bits = draw(st.lists(st.floats(0.0, 1.0, exclude_max=True),
                             min_size=n, max_size=n))
        vals = draw(st.lists(st.sampled_from([1, 2, 255]), min_size=n, max_size=n))
        custom = np.array([v if b < density else 0 for b, v in zip(bits, vals)],
                          dtype=np.uint8).reshape(max_radius + 1, max_radius + 1)
        # sometimes a diagonal-ish structure so that long paths exist
        if draw(st.booleans()):
            for i in range(max_radius + 1):
                custom[i, i] = 1
    return make_params(
        threshold=draw(dyadic_threshold),
        weights=(draw(dyadic_weight), draw(dyadic_weight), draw(dyadic_weight)),
        mask=mask,
        band=draw(st.integers(0, 5)),
        sector=draw(sector_slope),
        custom_mask=custom,
        max_radius=max_radius,
        border=draw(st.sampled_from(BORDERS)),
        orientation=draw(st.sampled_from(ORIENTATIONS)),
    )


# --------------------------------------------------------------------------
# property tests
# --------------------------------------------------------------------------

# DPSYM_CONFORMANCE_SCALE=20 multiplies the example counts for a stress run.
SCALE = max(1, int(os.environ.get("DPSYM_CONFORMANCE_SCALE", "1")))


def n_examples(n):
    return n * SCALE


SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                      HealthCheck.data_too_large])


@settings(max_examples=n_examples(500), **SETTINGS)
@given(image=images(), p=params())
def test_random_images_match_reference(image, p):
    check_against_reference(image, p)


@settings(max_examples=n_examples(250), **SETTINGS)
@given(image=images(max_h=3, max_w=24), p=params(masks=("custom",)))
def test_random_custom_masks_match_reference(image, p):
    check_against_reference(image, p)


@settings(max_examples=n_examples(250), **SETTINGS)
@given(image=images(max_h=6, max_w=6), p=params(max_r=12))
def test_tiny_images_large_radius_match_reference(image, p):
    # W (or H) small relative to R: exercises n = floor(W/2) under wrap and
    # patterns wrapping past each other.
    check_against_reference(image, p)


@settings(max_examples=n_examples(150), **SETTINGS)
@given(image=images(max_h=24, max_w=3), p=params())
def test_tall_images_match_reference(image, p):
    # long columns: horizontal orientation gets real radii
    check_against_reference(image, p)


NON_DYADIC_WEIGHTS = (0.3, 0.7, 1.1, 0.1, 1.0 / 3.0)


@st.composite
def non_dyadic_case(draw):
    """Inexact products (0.7 * 3 is not a double) and small integer or
    arbitrary float32 pixels: many near-equal paths, so a fused a*b + c
    (one rounding) would flip ties and threshold crossings."""
    h, w = draw(st.integers(1, 3)), draw(st.integers(1, 24))
    channels = draw(st.sampled_from([1, 3]))
    shape = (h, w) if channels == 1 else (h, w, 3)
    if draw(st.booleans()):
        vals = draw(st.lists(st.floats(-8.0, 8.0, width=32), min_size=int(np.prod(shape)),
                             max_size=int(np.prod(shape))))
        image = np.array(vals, dtype=np.float32).reshape(shape)
    else:
        vals = draw(st.lists(st.integers(0, 6), min_size=int(np.prod(shape)), max_size=int(np.prod(shape))))
        image = np.array(vals, dtype=np.uint8).reshape(shape)
    p = make_params(
        threshold=draw(st.floats(0.1, 15.0)),
        weights=tuple(draw(st.sampled_from(NON_DYADIC_WEIGHTS)) for _ in range(3)),
        mask=draw(st.sampled_from(("none", "band", "sector"))),
        band=draw(st.integers(0, 4)), sector=draw(st.sampled_from((0.3, 0.45, 0.7))),
        custom_mask=None, max_radius=draw(st.integers(1, 16)),
        border=draw(st.sampled_from(BORDERS)), orientation=draw(st.sampled_from(ORIENTATIONS)))
    return image, p


@settings(max_examples=n_examples(300), **SETTINGS)
@given(case=non_dyadic_case())
def test_non_dyadic_weights_and_float_pixels_match_reference(case):
    check_against_reference(*case)


def test_non_dyadic_weights_fixed_cases():
    # the same property on fixed draws, so every platform runs these exact cases
    rng = np.random.default_rng(7)
    for run in range(60):
        w = rng.integers(8, 40)
        if run % 2:
            image = rng.integers(0, 6, size=(2, w)).astype(np.uint8)
        else:
            image = rng.uniform(0.0, 6.0, size=(2, w)).astype(np.float32)
        p = make_params(threshold=float(rng.uniform(0.5, 12.0)),
                        weights=tuple(float(x) for x in rng.choice(NON_DYADIC_WEIGHTS, 3)),
                        mask=("none", "band", "sector")[run % 3], band=int(rng.integers(0, 4)),
                        sector=0.45, custom_mask=None, max_radius=int(rng.integers(2, 20)),
                        border=BORDERS[run % 2], orientation="vertical")
        check_against_reference(image, p)


def run_kernel(image, p, kernel):
    """dpsym.symmetry with DPSYM_KERNEL set to `kernel` (None: unset)."""
    old = os.environ.pop("DPSYM_KERNEL", None)
    try:
        if kernel is not None:
            os.environ["DPSYM_KERNEL"] = kernel
        return run_module(image, p)
    finally:
        os.environ.pop("DPSYM_KERNEL", None)
        if old is not None:
            os.environ["DPSYM_KERNEL"] = old


def assert_same_bits(a, b, info):
    for name in ("PL", "PR", "cost"):
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert np.array_equal(x.view(np.uint8), y.view(np.uint8)), (name, info)


def test_available_kernels():
    k = dpsym.available_kernels()
    assert k[:2] == ["scalar", "simd128"] and set(k) <= {"scalar", "simd128", "avx2", "avx512"}


@settings(max_examples=n_examples(300), **SETTINGS)
@given(image=images(max_h=3, max_w=48), p=params(max_r=30, masks=("none", "band", "sector")))
def test_every_kernel_is_the_scalar_kernel_bit_for_bit(image, p):
    # each lane width this machine has against the reference kernel
    ref = run_kernel(image, p, "scalar")
    for kernel in [None] + dpsym.available_kernels()[1:]:
        assert_same_bits(run_kernel(image, p, kernel), ref, (kernel, describe(image, p)))


@settings(max_examples=n_examples(100), **SETTINGS)
@given(case=non_dyadic_case())
def test_every_kernel_is_the_scalar_kernel_non_dyadic(case):
    image, p = case
    ref = run_kernel(image, p, "scalar")
    for kernel in dpsym.available_kernels()[1:]:
        assert_same_bits(run_kernel(image, p, kernel), ref, (kernel, describe(image, p)))


def test_unknown_kernel_name_is_an_error():
    with pytest.raises(ValueError, match="DPSYM_KERNEL must be 'scalar' or 'auto'"):
        run_kernel(np.zeros((1, 8), np.uint8), WORKED_PARAMS, "gpu")


# --------------------------------------------------------------------------
# deterministic tests
# --------------------------------------------------------------------------

WORKED_PARAMS = make_params(threshold=5.0, weights=(1.0, 1.0, 1.0), mask="band",
                            band=2, sector=0.5, custom_mask=None, max_radius=64,
                            border="clip", orientation="vertical")


def test_worked_example_vertical():
    img = np.array([WORKED_ROW], dtype=np.uint8)
    res = run_module(img, WORKED_PARAMS)
    assert np.asarray(res.PL).tolist() == [WORKED_PL]
    assert np.asarray(res.PR).tolist() == [WORKED_PR]
    assert np.asarray(res.S).tolist() == [[a + b for a, b in zip(WORKED_PL, WORKED_PR)]]
    assert np.asarray(res.cost).tolist() == [[float(c) for c in WORKED_COST]]
    check_against_reference(img, WORKED_PARAMS)


def test_worked_example_horizontal():
    img = np.array([WORKED_ROW], dtype=np.uint8).T.copy()   # 13 x 1
    p = dict(WORKED_PARAMS, orientation="horizontal")
    res = run_module(img, p)
    assert np.asarray(res.PL)[:, 0].tolist() == WORKED_PL
    assert np.asarray(res.PR)[:, 0].tolist() == WORKED_PR
    assert np.asarray(res.cost)[:, 0].tolist() == [float(c) for c in WORKED_COST]
    check_against_reference(img, p)


@pytest.mark.parametrize("dtype", ["uint8", "uint16", "float32"])
def test_worked_example_dtypes_and_channels(dtype):
    row = np.array([WORKED_ROW], dtype=dtype)
    check_against_reference(row, WORKED_PARAMS)
    rgb = np.stack([row, row, row], axis=-1)                 # 1 x 13 x 3
    check_against_reference(rgb, dict(WORKED_PARAMS, threshold=15.0))
    res = run_module(rgb, dict(WORKED_PARAMS, threshold=15.0))
    assert np.asarray(res.PL).tolist() == [WORKED_PL]
    assert np.asarray(res.PR).tolist() == [WORKED_PR]
    assert np.asarray(res.cost).tolist() == [[3.0 * c for c in WORKED_COST]]


def _large_image(seed, channels):
    rng = np.random.default_rng(seed)
    shape = (12, 40) if channels == 1 else (12, 40, 3)
    # smooth-ish content with repeats so that long symmetric runs exist
    base = rng.integers(0, 6, size=shape)
    return (base * 10).astype(np.uint8)


def _large_custom(R, seed):
    rng = np.random.default_rng(seed)
    m = (rng.random((R + 1, R + 1)) < 0.6).astype(np.uint8)
    for i in range(R + 1):
        m[i, i] = 1
    return m


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize("border", BORDERS)
@pytest.mark.parametrize("mask", MASKS)
def test_large_random_image_each_mask(mask, border, orientation):
    R = 10
    for seed, channels, threshold, weights in ((3, 1, 40.0, (1.0, 1.0, 1.0)),
                                               (4, 3, 120.0, (0.5, 1.25, 2.0))):
        img = _large_image(seed, channels)
        p = make_params(threshold=threshold, weights=weights, mask=mask,
                        band=3, sector=0.375,
                        custom_mask=_large_custom(R, seed), max_radius=R,
                        border=border, orientation=orientation)
        check_against_reference(img, p)


def test_large_float_image_no_threshold():
    rng = np.random.default_rng(7)
    img = (rng.integers(-8, 24, size=(12, 40)) / 8.0).astype(np.float32)
    for mask in MASKS:
        p = make_params(threshold=1e6, weights=(1.0, 1.0, 1.0), mask=mask,
                        band=2, sector=0.5, custom_mask=_large_custom(10, 8),
                        max_radius=10, border="wrap", orientation="vertical")
        check_against_reference(img, p)


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize("shape", [(3, 3), (2, 5), (4, 1), (3, 4, 3)])
def test_input_image_not_modified(shape, orientation):
    img = (np.arange(int(np.prod(shape))) % 11).astype(np.uint8).reshape(shape)
    mask = np.ones((3, 3), dtype=np.uint8)
    before = img.copy()
    p = make_params(threshold=3.0, weights=(1.0, 1.0, 1.0), mask="custom",
                    band=2, sector=0.5, custom_mask=mask, max_radius=2,
                    border="wrap", orientation=orientation)
    run_module(img, p)
    assert np.array_equal(img, before), "input modified in place: %r" % img.tolist()
    assert np.array_equal(mask, np.ones((3, 3), dtype=np.uint8))


def test_custom_all_invalid_except_origin():
    R = 6
    m = np.zeros((R + 1, R + 1), dtype=np.uint8)
    img = np.arange(5 * 17, dtype=np.uint8).reshape(5, 17) % 7
    for border in BORDERS:
        for orientation in ORIENTATIONS:
            p = make_params(threshold=100.0, weights=(1.0, 1.0, 1.0),
                            mask="custom", band=2, sector=0.5, custom_mask=m,
                            max_radius=R, border=border, orientation=orientation)
            res = run_module(img, p)
            assert not np.asarray(res.S).any()
            assert not np.asarray(res.PL).any()
            assert not np.asarray(res.PR).any()
            assert not np.asarray(res.cost).any()
