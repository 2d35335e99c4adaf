"""dpsym.PlaceMap, place_descriptor and LocalisationParams
(docs/localisation.md): scores, shifts and headings against an independent
numpy reference of the documented scoring (normalised circular correlation
summed over bands, parabolic peak; the Fourier signature's L1 distance and
first-harmonic phase), rolled descriptors across the seam (Hypothesis),
fractional rolls, the coarse ranking, save/load and bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import dpsym


# --------------------------------------------------------------- reference

def ref_wrap_shift(s, W):
    """[-W/2, W/2) by floor."""
    return s - W * math.floor((s + W / 2) / W)


def ref_normalise(d):
    d = np.asarray(d, np.float64)
    z = d - d.mean(axis=1, keepdims=True)
    n = math.sqrt(float((z * z).sum()))
    return z / n if n > 0 else z


def ref_correlation(q, m):
    """c[s] = sum_b sum_x q_b[x] m_b[(x - s) mod W], by explicit rolls."""
    a, b = ref_normalise(q), ref_normalise(m)
    return np.array([(a * np.roll(b, s, axis=1)).sum() for s in range(a.shape[1])])


def ref_correlate(q, m):
    c = ref_correlation(q, m)
    W = len(c)
    d = int(np.argmax(c))                   # the first of the largest
    a, b, e = c[(d - 1) % W], c[d], c[(d + 1) % W]
    den = a - 2 * b + e
    return b, ref_wrap_shift(d + (0.5 * (a - e) / den if den < 0 else 0.0), W)


def ref_fourier(q, m, K):
    Q, M = np.fft.fft(q, axis=1), np.fft.fft(m, axis=1)
    l1 = np.abs(np.abs(Q[:, :K]) - np.abs(M[:, :K])).sum()
    z = (Q[:, 1] * np.conj(M[:, 1])).sum()
    return -l1 / q.shape[1], ref_wrap_shift(-np.angle(z) * q.shape[1] / (2 * math.pi), q.shape[1])


def ref_heading(shift, W):
    h = -shift * 360.0 / W
    return h - 360.0 * math.floor((h + 180.0) / 360.0)


def smooth(rng, bands, W, harmonics=8):
    x = np.arange(W)
    d = np.full((bands, W), 5.0)
    for b in range(bands):
        for h in range(1, harmonics + 1):
            d[b] += rng.uniform(0.2, 1.0) / h * np.cos(2 * np.pi * h * x / W + rng.uniform(0, 2 * np.pi))
    return d


def roll_fractional(d, s):
    """d rolled by s columns (any real s), band-limited: out[x] = d[x - s]."""
    W = d.shape[1]
    k = np.fft.fftfreq(W) * W
    return np.real(np.fft.ifft(np.fft.fft(d, axis=1) * np.exp(-2j * np.pi * k * s / W), axis=1))


# --------------------------------------------------------------- descriptor

@pytest.mark.parametrize("kind", ["axes", "symmetry", "column_means", "fourier"])
@pytest.mark.parametrize("bands", [1, 4, 9])
def test_descriptor_is_band_sums_or_means(kind, bands):
    img = np.random.default_rng(1).integers(0, 65535, (9, 13), dtype=np.uint16)
    d = dpsym.place_descriptor(img, descriptor=kind, bands=bands)
    assert d.shape == (bands, 13) and d.dtype == np.float64
    for b in range(bands):
        rows = img[b * 9 // bands:(b + 1) * 9 // bands].astype(np.float64)
        want = rows.mean(axis=0) if kind in ("column_means", "fourier") else rows.sum(axis=0)
        np.testing.assert_array_equal(d[b], want)


def test_descriptor_bad_input():
    with pytest.raises(TypeError, match="bands = 5"):
        dpsym.place_descriptor(np.zeros((4, 8), np.uint8), bands=5)
    with pytest.raises(TypeError, match="image"):
        dpsym.place_descriptor(np.zeros((4, 8, 3), np.uint8))
    with pytest.raises(ValueError, match="descriptor"):
        dpsym.place_descriptor(np.zeros((4, 8), np.uint8), descriptor="sift")


# --------------------------------------------------------------- scores against the reference

@pytest.mark.parametrize("kind", ["axes", "symmetry", "column_means"])
@pytest.mark.parametrize("W,bands", [(16, 1), (33, 3), (90, 2)])
def test_correlation_scores_match_reference(kind, W, bands):
    rng = np.random.default_rng(W + bands)
    m = dpsym.PlaceMap(descriptor=kind, bands=bands, candidates=0)
    places = [rng.uniform(-2, 9, (bands, W)) for _ in range(7)]
    for i, p in enumerate(places):
        assert m.add(p, f"p{i}") == i
    q = rng.uniform(-2, 9, (bands, W))
    score, shift = m.scores(q)
    for i, p in enumerate(places):
        s, h = ref_correlate(q, p)
        assert score[i] == pytest.approx(s, abs=1e-12)
        assert shift[i] == pytest.approx(h, abs=1e-9)
    got = m.locate(q, k=3)
    order = sorted(range(7), key=lambda i: (-score[i], i))[:3]
    assert [g.index for g in got] == order
    for g in got:
        assert g.label == f"p{g.index}" and g.pose is None
        assert g.heading == pytest.approx(ref_heading(g.shift, W), abs=1e-9)


def test_fourier_scores_match_reference():
    rng = np.random.default_rng(4)
    W, B, K = 48, 3, 9
    m = dpsym.PlaceMap(descriptor="fourier", bands=B, fourier_coefficients=K)
    places = [rng.uniform(0, 255, (B, W)) for _ in range(6)]
    for p in places:
        m.add(p, "f")
    q = np.roll(places[4], -7, axis=1) * 0.9
    score, shift = m.scores(q)
    for i, p in enumerate(places):
        s, h = ref_fourier(q, p, K)
        assert score[i] == pytest.approx(s, rel=1e-9)
        assert shift[i] == pytest.approx(h, abs=1e-9)
    assert shift[4] == pytest.approx(-7.0, abs=1e-9)


# --------------------------------------------------------------- heading

@settings(max_examples=40, deadline=None)
@given(W=st.integers(8, 200), s=st.integers(-400, 400), bands=st.integers(1, 3), seed=st.integers(0, 2**32 - 1),
       kind=st.sampled_from(["axes", "symmetry", "column_means", "fourier"]))
def test_whole_rolls_give_the_shift_at_the_seam_too(W, s, bands, seed, kind):
    rng = np.random.default_rng(seed)
    m = dpsym.PlaceMap(descriptor=kind, bands=bands, candidates=2, fourier_coefficients=min(16, W // 2 + 1))
    places = [rng.uniform(0, 10, (bands, W)) for _ in range(4)]
    for i, p in enumerate(places):
        m.add(p, str(i), (i, 0.0, 0.0))
    best = m.locate(np.roll(places[2], s, axis=1), k=1)[0]
    assert best.index == 2 and best.pose == dpsym.PlacePose(2.0, 0.0, 0.0)
    want = ref_wrap_shift(s, W)
    assert ref_wrap_shift(best.shift - want, W) == pytest.approx(0.0, abs=1e-6)
    assert -W / 2 <= best.shift < W / 2
    assert -180.0 <= best.heading < 180.0
    assert abs(ref_wrap_shift((best.heading - ref_heading(want, W)) * W / 360.0, W)) < 1e-6
    if kind != "fourier":
        assert best.score == pytest.approx(1.0, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(W=st.integers(1, 2000), s=st.floats(-5000, 5000, allow_nan=False))
def test_shift_heading_is_the_wrapped_minus_shift_in_degrees(W, s):
    got = dpsym.shift_heading(s, W)
    assert isinstance(got, float) and -180.0 <= got < 180.0
    assert abs(ref_wrap_shift((got - ref_heading(s, W)) * W / 360.0, W)) < 1e-9


def test_shift_heading_of_arrays_and_bad_input():
    np.testing.assert_allclose(dpsym.shift_heading(np.array([[0.0, 90.0], [-90.0, 180.0]]), 360),
                               [[0.0, -90.0], [90.0, -180.0]])
    assert dpsym.shift_heading(np.array([]), 8).shape == (0,)
    with pytest.raises(ValueError, match="width"):
        dpsym.shift_heading(1.0, 0)
    with pytest.raises(ValueError, match="shift"):
        dpsym.shift_heading(float("nan"), 8)
    with pytest.raises(ValueError, match="shift"):
        dpsym.shift_heading(np.array([1.0, np.inf]), 8)


def test_locate_reports_the_shift_heading_of_its_shift():
    rng = np.random.default_rng(3)
    m = dpsym.PlaceMap(descriptor="column_means", bands=2)
    places = [rng.uniform(0, 10, (2, 90)) for _ in range(3)]
    for i, p in enumerate(places):
        m.add(p, str(i))
    for s in (0, 7, -30, 44):
        best = m.locate(np.roll(places[1], s, axis=1), k=1)[0]
        assert best.heading == dpsym.shift_heading(best.shift, 90)


@pytest.mark.parametrize("s", [0.3, -0.5, 12.75, 99.6, -127.2])
def test_fractional_rolls_within_a_tenth_of_a_column(s):
    rng = np.random.default_rng(8)
    W = 256
    m = dpsym.PlaceMap(descriptor="symmetry")
    places = [smooth(rng, 1, W) for _ in range(3)]
    for p in places:
        m.add(p, "p")
    best = m.locate(roll_fractional(places[0], s), 1)[0]
    assert best.index == 0
    assert abs(ref_wrap_shift(best.shift - s, W)) < 0.1


# --------------------------------------------------------------- coarse ranking

def test_coarse_ranking_finds_the_true_place():
    rng = np.random.default_rng(12)
    W = 128
    places = [smooth(rng, 2, W) for _ in range(300)]
    exact = dpsym.PlaceMap(bands=2, candidates=0)
    fast = dpsym.PlaceMap(bands=2, candidates=10)
    for p in places:
        exact.add(p, "p")
        fast.add(p, "p")
    for i in (0, 150, 299):
        q = np.roll(places[i], 40, axis=1) + rng.normal(0, 0.05, (2, W))
        a, b = exact.locate(q, 1)[0], fast.locate(q, 1)[0]
        assert a.index == b.index == i
        assert (a.score, a.shift) == (b.score, b.shift)


# --------------------------------------------------------------- files

@pytest.mark.parametrize("ext", [".yml", ".json"])
def test_save_load_round_trip(tmp_path, ext):
    rng = np.random.default_rng(2)
    m = dpsym.PlaceMap(descriptor="fourier", bands=2, fourier_coefficients=5, candidates=7)
    for i in range(5):
        m.add(rng.uniform(0, 1, (2, 40)), f"room {i}: é", (0.5 * i, -1.0, 45.0) if i % 2 else None)
    path = tmp_path / ("map" + ext)
    m.save(path)
    back = dpsym.PlaceMap.load(str(path))
    assert back.params == m.params and len(back) == 5 and back.width == 40
    assert back.labels == m.labels
    for i in range(5):
        np.testing.assert_array_equal(back.descriptor(i), m.descriptor(i))
        assert back.pose(i) == m.pose(i)
    q = m.descriptor(3)
    assert back.locate(q, 5) == m.locate(q, 5)


def test_load_refuses_other_files(tmp_path):
    p = tmp_path / "tracker.yml"
    dpsym.TrackerParams().save(p)
    with pytest.raises(ValueError, match="not a dpsym place map"):
        dpsym.PlaceMap.load(p)
    m = tmp_path / "map.yml"
    dpsym.PlaceMap().save(m)
    m.write_text(m.read_text().replace("dpsym_map_format: 2", "dpsym_map_format: 7"))
    with pytest.raises(ValueError, match="dpsym_map_format 7"):
        dpsym.PlaceMap.load(m)
    with pytest.raises(RuntimeError, match="cannot open"):
        dpsym.PlaceMap.load(tmp_path / "absent.yml")


# --------------------------------------------------------------- bad input

def test_bad_input_is_a_clear_error():
    m = dpsym.PlaceMap(bands=2)
    d = np.ones((2, 30))
    with pytest.raises(RuntimeError, match="empty"):
        m.locate(d)
    m.add(d, "a")
    with pytest.raises(TypeError, match="width 31: this map's places have width 30"):
        m.add(np.ones((2, 31)), "b")
    with pytest.raises(TypeError, match="width 29"):
        m.locate(np.ones((2, 29)))
    with pytest.raises(TypeError, match="bands = 2"):
        m.locate(np.ones(30))
    with pytest.raises(TypeError, match="label"):
        m.add(d, 3)
    with pytest.raises(TypeError, match="pose"):
        m.add(d, "b", (1.0, 2.0))
    with pytest.raises(ValueError, match="pose x"):
        m.add(d, "b", (float("nan"), 2.0, 0.0))
    with pytest.raises(ValueError, match="row 0, column 2"):
        m.add(np.array([[1, 2, np.inf] + [0] * 27, [0] * 30], float), "b")
    with pytest.raises(ValueError, match="k must be >= 1"):
        m.locate(d, k=0)
    with pytest.raises(ValueError, match="index"):
        m.pose(1)
    with pytest.raises(TypeError, match="real numbers"):
        m.locate(np.ones((2, 30), bool))
    assert len(m) == 1
    with pytest.raises(RuntimeError, match="not initialised"):
        dpsym.PlaceMap.__new__(dpsym.PlaceMap).locate(d)
