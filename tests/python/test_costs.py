"""The matching costs and the saturation cut (docs/costs.md) from Python:
bit for bit against the plain-Python reference (reference_costs.py) on every
kernel, the normalised image against a float64 numpy reference within a
tolerance, census invariant to strictly increasing maps (Hypothesis), the
fields through SymmetryParams, files and the pipeline, and bad input."""

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dpsym
from reference_costs import census_offsets, dps_image_cost, log_level, normalized_image

COSTS = ("absolute", "log", "normalized", "census")
KERNELS = dpsym.available_kernels()


@pytest.fixture
def kernel_env():
    """Sets DPSYM_KERNEL for one call at a time, restored afterwards."""
    old = os.environ.get("DPSYM_KERNEL")
    yield
    if old is None:
        os.environ.pop("DPSYM_KERNEL", None)
    else:
        os.environ["DPSYM_KERNEL"] = old


def _image(draw, dtype, channels):
    h = draw(st.integers(1, 4))
    w = draw(st.integers(1, 14))
    shape = (h, w) if channels == 1 else (h, w, channels)
    hi = {np.uint8: 255, np.uint16: 3000, np.float32: 40}[dtype]
    levels = draw(st.sampled_from([4, 16, hi]))  # few levels: ties and flat runs
    values = draw(st.lists(st.integers(0, levels), min_size=int(np.prod(shape)),
                           max_size=int(np.prod(shape))))
    img = (np.array(values, dtype=np.float64).reshape(shape) * (hi / levels))
    if dtype == np.float32 and draw(st.booleans()):
        img -= hi / 4  # negative pixels: log and normalized clamp them at 0
    return img.astype(dtype)


@st.composite
def cases(draw):
    dtype = draw(st.sampled_from([np.uint8, np.uint16, np.float32]))
    channels = draw(st.sampled_from([1, 3]))
    img = _image(draw, dtype, channels)
    cost = draw(st.sampled_from(COSTS))
    max_radius = draw(st.integers(0, 6))
    p = dict(cost=cost, mask=draw(st.sampled_from(["none", "band", "sector", "custom"])),
             band=draw(st.integers(0, 3)), sector=draw(st.sampled_from([0.0, 0.3, 0.5, 1.0])),
             max_radius=max_radius, border=draw(st.sampled_from(["clip", "wrap"])),
             orientation=draw(st.sampled_from(["vertical", "horizontal"])),
             weights=draw(st.sampled_from([(1, 1, 1), (2, 1, 3), (0, 1, 1), (0.3, 0.7, 1.1)])),
             log_epsilon=draw(st.sampled_from([4.0, 1.0, 10.5])),
             log_scale=draw(st.sampled_from([32.0, 8.0, 50.0])),
             normalize_sigma=draw(st.sampled_from([0.5, 1.5, 3.0])),
             census_radius=draw(st.integers(1, 2)),
             end_at_saturation=draw(st.booleans()),
             saturation_level={np.uint8: 200.0, np.uint16: 2500.0, np.float32: 30.0}[dtype])
    if p["mask"] == "custom":
        m = draw(st.lists(st.booleans(), min_size=(max_radius + 1) ** 2, max_size=(max_radius + 1) ** 2))
        p["custom_mask"] = np.array(m, np.uint8).reshape(max_radius + 1, max_radius + 1)
    # thresholds: early stops, and around the 16-bit bound T + max(w) t_max < 65535
    K = (2 * p["census_radius"] + 1) ** 2 - 1
    t_max = K * channels if cost == "census" else 255 * channels
    bound = 65535 - max(p["weights"]) * t_max
    p["threshold"] = draw(st.sampled_from([0.0, 3.0, 40.0, 300.0, bound - 1, bound, float("inf")]))
    return img, p


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cases())
def test_every_cost_matches_the_reference_on_every_kernel(kernel_env, case):
    img, p = case
    q = dpsym.cost_image(img, **p) if p["cost"] == "normalized" else None
    want = dps_image_cost(img, cost_image=q, **p)
    for k in KERNELS:
        os.environ["DPSYM_KERNEL"] = k
        got = dpsym.symmetry(img, **p)
        for name, a, b in zip(("S", "PL", "PR", "cost"), got, want):
            np.testing.assert_array_equal(a, b, err_msg=f"{name} kernel {k} {p}")


@settings(max_examples=60, deadline=None)
@given(img=st.integers(0, 2**32 - 1).map(lambda s: np.random.default_rng(s).integers(0, 256, (5, 17))),
       steps=st.lists(st.integers(1, 200), min_size=256, max_size=256),
       h=st.integers(1, 3), border=st.sampled_from(["clip", "wrap"]),
       orientation=st.sampled_from(["vertical", "horizontal"]), threshold=st.sampled_from([0, 2, 5, 20]))
def test_census_is_invariant_to_any_strictly_increasing_map(img, steps, h, border, orientation, threshold):
    lut = np.cumsum(steps).astype(np.float64)  # strictly increasing, up to 51200
    img8 = img.astype(np.uint8)
    mapped = [lut[img8].astype(np.uint16), (lut[img8] / 7.0 - 1000).astype(np.float32)]
    p = dict(cost="census", census_radius=h, border=border, orientation=orientation, threshold=threshold,
             max_radius=8)
    want = dpsym.symmetry(img8, **p)
    for m in mapped:
        got = dpsym.symmetry(m, **p)
        for a, b in zip(got, want):
            np.testing.assert_array_equal(a, b)


def test_census_compares_mirrored_windows():
    rng = np.random.default_rng(5)
    img = rng.integers(0, 256, (7, 31), dtype=np.uint8)
    c = 15
    img[:, c + 1:] = img[:, c - 1::-1]  # every row mirror-symmetric about column c
    for h in (1, 2, 3):
        r = dpsym.symmetry(img, cost="census", census_radius=h, threshold=0, max_radius=c)
        assert (r.S[:, c] == 2 * c).all() and (r.cost[:, c] == 0).all()
        # the same bits unmirrored: the pairs differ (the permutation is needed)
        q = dpsym.cost_image(img, cost="census", census_radius=h)
        assert (q[3, c - 5] != q[3, c + 5]).any()


def test_census_bits_follow_the_documented_order():
    rng = np.random.default_rng(9)
    img = rng.integers(0, 256, (6, 9, 3), dtype=np.uint8)
    for border in ("clip", "wrap"):
        for orientation in ("vertical", "horizontal"):
            q = dpsym.cost_image(img, cost="census", census_radius=2, border=border, orientation=orientation)
            assert q.shape == (6, 9, 72) and q.dtype == np.uint8
            P = img if orientation == "vertical" else img.transpose(1, 0, 2)
            Q = q if orientation == "vertical" else q.transpose(1, 0, 2)
            offs = census_offsets(2)
            for i in range(P.shape[0]):
                for j in range(P.shape[1]):
                    for c in range(3):
                        for k, (a, b) in enumerate(offs):
                            i2 = min(max(i + b, 0), P.shape[0] - 1)
                            j2 = (j + a) % P.shape[1] if border == "wrap" else min(max(j + a, 0), P.shape[1] - 1)
                            assert Q[i, j, c * 24 + k] == int(P[i2, j2, c] < P[i, j, c])


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
def test_log_image_is_the_documented_quantisation(dtype):
    rng = np.random.default_rng(2)
    hi = {np.uint8: 256, np.uint16: 65536, np.float32: 300}[dtype]
    img = rng.integers(0, hi, (4, 50)).astype(dtype)
    if dtype == np.float32:
        img -= 20  # negative pixels count as 0
    for e, s in ((4.0, 32.0), (0.5, 50.0), (20.0, 7.5)):
        q = dpsym.cost_image(img, cost="log", log_epsilon=e, log_scale=s)
        want = np.vectorize(lambda v: log_level(v, e, s))(img.astype(np.float64))
        np.testing.assert_array_equal(q, want.astype(np.uint8))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), dtype=st.sampled_from([np.uint8, np.uint16, np.float32]),
       channels=st.sampled_from([1, 3]), sigma=st.sampled_from([0.7, 2.0, 6.0]),
       scale=st.sampled_from([8.0, 32.0, 60.0]), border=st.sampled_from(["clip", "wrap"]),
       orientation=st.sampled_from(["vertical", "horizontal"]),
       size=st.sampled_from([(3, 5), (12, 40), (30, 64)]))
def test_normalized_image_matches_a_float64_reference(seed, dtype, channels, sigma, scale, border, orientation,
                                                      size):
    rng = np.random.default_rng(seed)
    shape = size if channels == 1 else size + (3,)
    hi = {np.uint8: 256, np.uint16: 4096, np.float32: 100}[dtype]
    img = rng.integers(0, hi, shape).astype(dtype)
    p = dict(cost="normalized", normalize_sigma=sigma, log_scale=scale, border=border, orientation=orientation)
    q = dpsym.cost_image(img, **p).astype(np.int64)
    want = normalized_image(img, **p)
    diff = np.abs(q - want)
    assert diff.max() <= 1  # float32 blur and rounding against float64
    # a few pixels off by one where float32 rounds the other way: 2 %, and at least one pixel of a tiny image
    assert (diff > 0).sum() <= max(1, 0.02 * diff.size)


def test_normalized_removes_a_smooth_gain():
    # a lamp: gain varying smoothly across the image changes few levels
    rng = np.random.default_rng(4)
    img = rng.integers(20, 120, (40, 200)).astype(np.float32)
    x = np.arange(200)
    lamp = (1.0 + 1.2 * np.exp(-((x - 100) / 60.0) ** 2)).astype(np.float32)
    a = dpsym.cost_image(img, cost="normalized", log_epsilon=0.5).astype(int)
    b = dpsym.cost_image(img * lamp, cost="normalized", log_epsilon=0.5).astype(int)
    assert np.abs(a - b)[5:-5, 20:-20].max() <= 2
    la = dpsym.cost_image(img, cost="log", log_epsilon=0.5).astype(int)
    lb = dpsym.cost_image(img * lamp, cost="log", log_epsilon=0.5).astype(int)
    assert np.abs(la - lb).max() > 20  # the log cost alone sees the lamp


def test_clipped_pixels_end_paths():
    img = np.full((1, 21), 255, np.uint8)
    img[0, 12:] = 100
    off = dpsym.symmetry(img, threshold=0, max_radius=10)
    assert off.S[0, 5] == 10  # flat and clipped: "symmetric"
    on = dpsym.symmetry(img, threshold=0, max_radius=10, end_at_saturation=True)
    assert (on.S[0, :12] == 0).all()
    assert list(on.S[0, 12:15]) == [0, 2, 4] and on.S[0, 16] == 8


def test_fields_everywhere(tmp_path):
    p = dpsym.SymmetryParams(cost="census", census_radius=2, end_at_saturation=True, saturation_level=250,
                             log_epsilon=2.0, log_scale=20.0, normalize_sigma=3.0)
    assert p.cost == "census" and p.census_radius == 2 and p.end_at_saturation
    img = np.random.default_rng(1).integers(0, 256, (6, 30), dtype=np.uint8)
    a = dpsym.symmetry(img, p)
    b = dpsym.symmetry(img, cost="census", census_radius=2, end_at_saturation=True, saturation_level=250)
    np.testing.assert_array_equal(a.S, b.S)
    path = tmp_path / "p.yml"
    p.save(str(path))
    assert "cost: census" in path.read_text()
    assert dpsym.SymmetryParams.load(str(path)) == p
    d = dpsym.SymmetryParams()
    assert (d.cost, d.log_epsilon, d.log_scale, d.normalize_sigma, d.census_radius, d.end_at_saturation,
            d.saturation_level) == ("absolute", 4.0, 32.0, 6.0, 1, False, 255.0)
    pp = dpsym.PipelineParams()
    assert pp.symmetry.cost == "absolute"
    pp.symmetry.cost = "log"
    assert pp.symmetry.cost == "log"
    np.testing.assert_array_equal(dpsym.cost_image(img, p), dpsym.cost_image(img, cost="census", census_radius=2))
    assert dpsym.cost_image(img).dtype == np.uint8
    np.testing.assert_array_equal(dpsym.cost_image(img.astype(np.float32)), img.astype(np.float32))


def test_bad_parameters_are_errors():
    img = np.zeros((3, 5), np.uint8)
    with pytest.raises(ValueError, match="cost must be one of"):
        dpsym.symmetry(img, cost="hamming")
    with pytest.raises(ValueError, match="normalize_sigma"):
        dpsym.symmetry(img, cost="normalized", normalize_sigma=0)
    with pytest.raises(ValueError, match="normalize_sigma"):
        dpsym.cost_image(img, cost="normalized", normalize_sigma=-1)
    with pytest.raises(ValueError, match=r"normalize_sigma must be in \[0.5, 1000\]"):  # fuzzing found 1e247
        dpsym.symmetry(img, cost="normalized", normalize_sigma=1e247)
    with pytest.raises(ValueError, match="log_epsilon"):
        dpsym.SymmetryParams(log_epsilon=0)
    with pytest.raises(ValueError, match="census_radius"):
        dpsym.symmetry(img, cost="census", census_radius=4)
    with pytest.raises(TypeError):
        dpsym.cost_image(img, dpsym.SymmetryParams(), cost="log")
    with pytest.raises(ValueError, match="saturation_level"):
        dpsym.SymmetryParams(saturation_level=float("nan"))
