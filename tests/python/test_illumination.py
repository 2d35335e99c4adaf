"""The illumination benchmark's machinery (dpsym.evaluate.illumination) on tiny inputs:
the lighting changes against their definitions, the correlation against
numpy, the peer, the run's bookkeeping and the table writer. No accuracy is
asserted (the numbers are the benchmark's, docs/ILLUMINATION.md)."""

import math

import numpy as np
import pytest

import dpsym
from dpsym.evaluate import illumination as il


def frame(seed=0, shape=(12, 40)):
    return np.random.default_rng(seed).integers(0, 256, shape).astype(np.uint8)


def round8(v):
    return np.clip(np.floor(np.asarray(v, np.float64) + 0.5), 0, 255).astype(np.uint8)


def test_global_changes_are_their_formulas():
    img = frame(1)
    v = img.astype(np.float64)
    for name, expected in [("gain", 0.5 * v), ("gamma", 255 * (v / 255) ** 1.8), ("exposure", 1.6 * v)]:
        clean, changed = il.perturb(name, img)
        assert np.array_equal(clean, img), name
        assert changed.dtype == np.uint8
        assert np.array_equal(changed, round8(expected)), name
    assert il.perturb("exposure", img)[1].max() == 255  # the jump saturates


def test_dimming_with_noise():
    img = np.full((100, 200), 120, np.uint8)
    clean, a = il.perturb("dim_noise", img, seed=3)
    _, b = il.perturb("dim_noise", img, seed=3)
    _, c = il.perturb("dim_noise", img, seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)  # seeded
    resid = a.astype(np.float64) - 0.35 * 120
    assert abs(resid.mean()) < 0.2 and abs(resid.std() - 4.0) < 0.2  # std of the rounded noise ~ sqrt(16 + 1/12)


def lamp_field(h, w, peak, centre, sigma):
    g = np.empty((h, w))
    for y in range(h):
        for x in range(w):
            dx = min(abs(x - centre), w - abs(x - centre))
            dy = y - (h - 1) / 2
            g[y, x] = 1 + (peak - 1) * math.exp(-(dx * dx + dy * dy) / (2 * sigma * sigma))
    return g


def test_lamp_is_the_gain_field():
    h, w = 9, 64
    img = frame(2, (h, w))
    sigma = il.LAMP_SIGMA * w / il.PANO_W
    for name, peak in [("lamp1.5", 1.5), ("lamp2.2", 2.2)]:
        g = lamp_field(h, w, peak, w / 4, sigma)
        np.testing.assert_allclose(il.lamp_gain((h, w), peak), g, rtol=1e-12)
        clean, changed = il.perturb(name, img)
        assert np.array_equal(clean, img)
        assert np.array_equal(changed, round8(img * il.lamp_gain((h, w), peak)))
        # far from the lamp (the opposite side of the circle) nothing changes
        assert np.array_equal(changed[:, 3 * w // 4], img[:, 3 * w // 4])
    clean, changed = il.perturb("lamp2.2_noclip", img)
    assert np.array_equal(clean, round8(il.NOCLIP_SCALE * img.astype(np.float64)))
    assert changed.max() < 255  # nothing clips
    assert np.array_equal(changed, round8(il.NOCLIP_SCALE * img * il.lamp_gain((h, w), 2.2)))
    with pytest.raises(ValueError, match="unknown perturbation"):
        il.perturb("sunset", img)


def test_pearson_is_numpys():
    rng = np.random.default_rng(5)
    for _ in range(20):
        a, b = rng.normal(size=30), rng.normal(size=30)
        b = b + rng.uniform(0, 3) * a
        assert il.pearson(a, b) == pytest.approx(np.corrcoef(a, b)[0, 1], abs=1e-12)
    assert il.pearson([2, 2, 2], [2, 2, 2]) == 1.0
    assert il.pearson([2, 2, 2], [1, 2, 3]) == 0.0
    assert il.pearson([1, 2, 3], [3, 3, 3]) == 0.0
    assert il.pearson([1, 2, 3], [2, 4, 6]) == pytest.approx(1.0)


def test_bearing_difference_wraps():
    assert il.bearing_difference(-170, 170) == pytest.approx(20)
    assert il.bearing_difference(10, 40) == pytest.approx(30)
    assert il.bearing_difference(-90, 90) == pytest.approx(180)


def test_peer_is_equalised_column_means():
    img = frame(6, (20, 30)) // 3  # levels 0..85: equalisation spreads them
    h = np.bincount(img.ravel(), minlength=256).astype(np.float64)
    cdf = np.cumsum(h)
    i0 = np.flatnonzero(h)[0]
    lut = np.floor((cdf - h[i0]) * 255 / (img.size - h[i0]) + 0.5)  # the formula; OpenCV rounds half to even
    expected = lut[img].mean(axis=0)
    np.testing.assert_allclose(il.grey_column_means(img), expected, atol=1.0)


def tiny_sources():
    rng = np.random.default_rng(7)
    base = (np.tile(np.sin(np.arange(48) / 3.0) * 60 + 120, (10, 1)) + rng.normal(0, 3, (10, 48)))
    panos = [round8(np.roll(base, 4 * i, axis=1)) for i in range(3)]
    return {"tiny": ("three tiny panoramas", panos)}


def small_config(kind="axes"):
    c = il.make_config("absolute", "m3", "T100", kind)
    c.params.symmetry.threshold = 30
    c.params.symmetry.max_radius = 8
    return c


def test_run_measures_what_it_says():
    sources = tiny_sources()
    configs = [small_config("axes"), small_config("symmetry")]
    perts = ["gain", "lamp2.2_noclip"]
    steps = []
    out = il.run(sources, configs, perts, progress=steps.append)
    assert sum(steps) == il.total_steps(sources, configs, perts) == 3 * 2 * 3
    assert out.configs == [c.name for c in configs] + [il.PEER]
    panos = sources["tiny"][1]
    for c in configs:
        pipe = dpsym.SignaturePipeline(c.params)
        sig = lambda img: pipe.signature(il.preprocess_panorama(img, c.preprocess))  # noqa: E731
        for p in perts:
            cell = out.cells[("tiny", c.name, p)]
            pairs = [il.perturb(p, img, seed=1000 * i + perts.index(p)) for i, img in enumerate(panos)]
            want = [il.pearson(sig(a), sig(b)) for a, b in pairs]
            assert cell.corr == pytest.approx(want)
            assert len(cell.stays) <= 2 and len(cell.stays) == len(cell.shift)
        assert out.seconds[c.name] > 0
    # the peer from its definition
    cell = out.cells[("tiny", il.PEER, "gain")]
    want = [np.corrcoef(il.grey_column_means(img), il.grey_column_means(il.perturb("gain", img)[1]))[0, 1]
            for img in panos]
    assert cell.corr == pytest.approx(want)
    # the ROI of the clean frame against the first: a pure shift of a pattern moves it
    assert len(cell.stays) == 2


def test_preprocessing_of_a_panorama():
    img = frame(8, (16, 48))
    pp = dpsym.PreprocessParams(extract_region=False, median=True, median_ksize=3, equalize=True,
                                equalization="clahe")
    import cv2
    want = cv2.createCLAHE(2.0, (8, 8)).apply(cv2.medianBlur(img, 3))
    assert np.array_equal(il.preprocess_panorama(img, pp), want)
    none = dpsym.PreprocessParams(extract_region=False, median=False, equalize=False)
    assert np.array_equal(il.preprocess_panorama(img, none), img)


def test_configurations():
    cs = il.configurations(["absolute"])
    assert cs[0].is_default and cs[0].params == dpsym.PipelineParams()
    assert len(cs) == len(il.PREPROCESSING) * len(il.THRESHOLDS["absolute"]) * len(il.KINDS)
    assert len({c.name for c in cs}) == len(cs)
    noise = [c for c in cs if c.threshold == "40 sigma"]
    assert noise and all(c.params.noise_threshold.factor == 40 for c in noise)
    assert len(il.configurations(["absolute"], quick=True)) < len(cs)
    assert "absolute" in il.available_costs()


def test_table_writer():
    out = il.Outcome(cells={}, seconds={}, configs=[], sources={"s": "a source"}, notes=["a note"])
    default, other = "absolute, m3+eq, T100, axes", "absolute, m3, T100, symmetry"
    out.configs = [default, other, il.PEER]
    out.seconds = {default: 0.010, other: 0.005}
    out.cells[("s", default, "gain")] = il.Cell(corr=[0.5, 0.7], stays=[True, False], shift=[0.0, 90.0])
    out.cells[("s", other, "gain")] = il.Cell(corr=[1.0], stays=[], shift=[])
    out.cells[("s", il.PEER, "gain")] = il.Cell(corr=[0.25], stays=[False], shift=[30.0])
    t = il.table(out, "s", ["gain", "gamma"])
    lines = t.splitlines()
    assert lines[0] == "| configuration | gain 0.5 | ms/frame | vs default |"  # no cell for gamma: no column
    assert lines[1] == "|---|---|---|---|"
    assert lines[2] == f"| **{default}** (default) | 0.60 (50) | 10.00 | 1.00x |"
    assert lines[3] == f"| {other} | 1.00 | 5.00 | 0.50x |"
    assert lines[4] == f"| {il.PEER} | 0.25 (0) | - | - |"
    text = il.report(out, 1.0)
    assert "## s" in text and t in text and "*Note*: a note" in text


def test_cli_usage_errors(tmp_path):
    from dpsym import cli
    assert cli.main(["evaluate", "--quick"]) == 2
    assert cli.main(["evaluate", "--illumination", "--methods", "paper"]) == 2
    assert cli.main(["evaluate", "--illumination", "--video", str(tmp_path / "none.mp4")]) == 2


def test_a_threshold_entry_sets_further_symmetry_fields():
    # "T0.5 R16 s12": 0.5 natural-log units, max_radius 16, normalize_sigma 12 (issue 23's global-change gap)
    c = il.make_config("normalized", "m5", "T0.5 R16 s12", "symmetry")
    s = c.params.symmetry
    assert (s.max_radius, s.normalize_sigma, s.threshold) == (16, 12.0, 0.5 * s.log_scale)
    assert c.name == "normalized, m5, T0.5 R16 s12, symmetry"
    d = il.make_config("normalized", "m5", "T0.3", "symmetry").params.symmetry
    assert (d.max_radius, d.normalize_sigma) == (64, 6.0)  # the others keep the defaults
